//! The Motoman AID 810 of the paper as DH tables: the nominal robot of its Table 1 and the
//! calibrated wrist of its Table 2. The URDF of the same arm is `models/motoman_aid810.urdf`.

use super::dh::{DhLink, DhTable};

/// The Motoman AID 810 whose wrist is the paper's Table 2 robot; the rest is Table 1 (nominal).
/// theta offsets: +90 deg at joint 2 (upper arm up at zero), 180 deg at joint 5 (flange forward),
/// as in `models/motoman_aid810.urdf`.
pub fn table2() -> DhTable {
    let link = |a_mm, b_mm, alpha_deg, theta_offset_deg| DhLink {
        a_mm,
        b_mm,
        alpha_deg,
        theta_offset_deg,
    };
    DhTable {
        links: vec![
            link(0.0, 785.0, 90.0, 0.0),
            link(670.0, 0.0, 0.0, 90.0),
            link(0.0, 0.0, 89.6, 0.0),
            link(5.9, 962.1, 93.7, 0.0),
            link(9.3, 97.3, 93.2, 180.0),
            link(0.0, 0.0, 0.0, 0.0),
        ],
    }
}

/// The nominal AID 810 of the paper's Table 1, with the theta offsets of the bundled URDF.
pub fn nominal() -> DhTable {
    let mut table = table2();
    for (link, (a_mm, b_mm, alpha_deg)) in table.links.iter_mut().zip([
        (0.0, 785.0, 90.0),
        (670.0, 0.0, 0.0),
        (0.0, 0.0, 90.0),
        (0.0, 950.0, 90.0),
        (0.0, 90.0, 90.0),
        (0.0, 0.0, 0.0),
    ]) {
        (link.a_mm, link.b_mm, link.alpha_deg) = (a_mm, b_mm, alpha_deg);
    }
    table
}
