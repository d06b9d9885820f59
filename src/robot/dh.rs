//! Denavit-Hartenberg parameters from joint axis lines (paper section 5, docs/method.md conventions).
//!
//! Distal DH in Angeles' notation: frame i to i+1 is Rz(theta_i) Tz(b_i) Tx(a_i) Rx(alpha_i).
//! a_i and alpha_i come from axes i and i+1; b_i needs axes i-1, i and i+1. For nearly parallel
//! neighbours the common perpendicular is not unique, so b is undefined and Hayati's beta (a
//! rotation about Y) is given instead. theta_i, the angle about axis i from the common normal
//! of (i-1, i) to that of (i, i+1), needs axes i-1, i and i+1 too: at the home configuration
//! its difference from the nominal one is how far the joint's zero is off.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::geometry::{Line, UncertainLine, feet_of_common_perpendicular, normal_basis, wrap_deg};

/// One link of a distal DH chain (mm, degrees): frame i to i+1 is
/// Rz(theta_offset + q_i) Tz(b) Tx(a) Rx(alpha).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhLink {
    pub a_mm: f64,
    pub b_mm: f64,
    pub alpha_deg: f64,
    pub theta_offset_deg: f64,
}

impl DhLink {
    /// The transform from frame i to frame i+1 at joint angle `q_deg`.
    pub fn transform(&self, q_deg: f64) -> Isometry3<f64> {
        let rz = UnitQuaternion::from_axis_angle(
            &Vector3::z_axis(),
            (self.theta_offset_deg + q_deg).to_radians(),
        );
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha_deg.to_radians());
        Isometry3::from_parts(
            Translation3::from(rz * Vector3::new(self.a_mm, 0.0, self.b_mm)),
            rz * rx,
        )
    }
}

/// A serial robot of revolute joints numbered 1..n as DH links; frame 1 is the robot base.
/// [`crate::robot::Chain::from_dh`] gives its kinematics.
#[derive(Debug, Clone, PartialEq)]
pub struct DhTable {
    pub links: Vec<DhLink>,
}

/// Tolerances of the line geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhOptions {
    /// Neighbouring axes closer than this to parallel (degrees) have no usable common perpendicular.
    pub parallel_tol_deg: f64,
    /// Neighbouring axes closer than this (mm) are taken as intersecting: the sign of X_{i+1} is
    /// then chosen to bring alpha_i nearest its nominal value.
    pub intersect_tol_mm: f64,
}

impl Default for DhOptions {
    fn default() -> Self {
        DhOptions {
            parallel_tol_deg: 1.0,
            intersect_tol_mm: 2.0,
        }
    }
}

/// Axes whose distance a is within this many standard deviations of zero are taken as
/// intersecting: for truly intersecting axes a is half-normal, beyond 4 sigma once in 16000.
pub const INTERSECT_SIGMAS: f64 = 4.0;

/// One row of a DH table. `None` is a parameter the axes do not determine (the paper's asterisk).
#[derive(Debug, Clone, PartialEq)]
pub struct DhRow {
    pub joint: u32,
    pub a_mm: Option<f64>,
    pub b_mm: Option<f64>,
    pub alpha_deg: Option<f64>,
    /// Hayati's tilt for nearly parallel neighbours; `None` otherwise.
    pub beta_deg: Option<f64>,
    /// The angle about axis i from X_i (the normal shared with axis i-1) to X_{i+1} (the one
    /// shared with axis i+1), right-handed about z_i, at the configuration of the axes: `None`
    /// without both neighbours or where either pair is parallel (no unique normal).
    pub theta_deg: Option<f64>,
    /// a with a sign: the gap between the axes along the fixed normal z_i x z_i+1 (along
    /// Hayati's X for parallel axes). |a_signed| = a; unlike a it stays smooth through zero,
    /// so it is what a's standard deviation is taken from.
    pub a_signed_mm: Option<f64>,
    /// How conventions were applied to this row.
    pub notes: Vec<String>,
}

/// The geometry of two neighbouring axes i and i+1.
struct Pair {
    a: f64,
    a_signed: f64,
    alpha: f64,
    beta: Option<f64>,
    /// X_{i+1}: the unit normal from axis i towards axis i+1 (Hayati's X when parallel).
    x: Vector3<f64>,
    /// Where the common perpendicular (or Hayati's plane) meets axis i and axis i+1.
    foot_on_first: Vector3<f64>,
    foot_on_second: Vector3<f64>,
    parallel: bool,
    note: Option<String>,
}

/// The angle from z_i to z_next, right-handed about x.
fn signed_angle(z_i: &Vector3<f64>, z_next: &Vector3<f64>, x: &Vector3<f64>) -> f64 {
    z_i.cross(z_next).dot(x).atan2(z_i.dot(z_next))
}

fn pair_geometry(
    first: &Line,
    second: &Line,
    origin_on_first: &Vector3<f64>,
    nominal_alpha_deg: Option<f64>,
    intersect_tol_mm: f64,
    options: &DhOptions,
) -> Pair {
    let (zi, zn) = (first.direction, second.direction);
    let normal = zi.cross(&zn);
    let sin = normal.norm();
    if sin < options.parallel_tol_deg.to_radians().sin() {
        // Hayati: measure in the plane normal to axis i through the origin on axis i.
        let along = zn.dot(&zi);
        let u = (origin_on_first - second.point).dot(&zi) / along;
        let on_second = second.point + zn * u;
        let offset = on_second - origin_on_first;
        let a = offset.norm();
        let x = offset
            .try_normalize(1e-12)
            .unwrap_or_else(|| normal_basis(&zi)[0]);
        let y = zi.cross(&x);
        return Pair {
            a,
            a_signed: a,
            alpha: (-zn.dot(&y)).atan2(zn.dot(&zi)),
            beta: Some(zn.dot(&x).clamp(-1.0, 1.0).asin()),
            x,
            foot_on_first: *origin_on_first,
            foot_on_second: on_second,
            parallel: true,
            note: Some(format!(
                "axes {} deg from parallel (within {} deg): b undefined, Hayati's beta given, a measured in the plane normal to the axis",
                sin.asin().to_degrees(),
                options.parallel_tol_deg
            )),
        };
    }
    let (foot_on_first, foot_on_second) = feet_of_common_perpendicular(first, second);
    let gap = foot_on_second - foot_on_first;
    let a = gap.norm();
    let n = normal / sin;
    let (x, note) = if a < intersect_tol_mm {
        match nominal_alpha_deg {
            Some(nominal) => {
                let plus = signed_angle(&zi, &zn, &n).to_degrees();
                let minus = signed_angle(&zi, &zn, &-n).to_degrees();
                let x = if wrap_deg(plus - nominal).abs() <= wrap_deg(minus - nominal).abs() {
                    n
                } else {
                    -n
                };
                (
                    x,
                    Some(format!(
                        "axes intersect (a < {intersect_tol_mm:.3} mm): X sign chosen to bring alpha nearest its nominal {nominal} deg"
                    )),
                )
            }
            None => (
                n,
                Some(format!(
                    "axes intersect (a < {intersect_tol_mm:.3} mm): X = z_i x z_i+1, so alpha is in (0, 180) deg"
                )),
            ),
        }
    } else if gap.dot(&n) >= 0.0 {
        (n, None)
    } else {
        (-n, None)
    };
    Pair {
        a,
        a_signed: gap.dot(&n),
        alpha: signed_angle(&zi, &zn, &x),
        beta: None,
        x,
        foot_on_first,
        foot_on_second,
        parallel: false,
        note,
    }
}

/// DH rows from joint axes, sorted by joint number; neighbours are joints numbered i and i+1.
///
/// `nominal` supplies the alpha used to sign X when axes intersect. `base_origin`, when known,
/// stands in for the perpendicular from a previous axis on the first joint (b_1 is measured
/// from the foot of the base origin on axis 1, as in the paper's Table 1). `a_std_mm` gives,
/// per joint, the standard deviation of a where known: axes closer than [`INTERSECT_SIGMAS`] of them count as
/// intersecting too, since the direction of their perpendicular is then noise.
pub fn dh_from_axes(
    axes: &[(u32, Line)],
    nominal: Option<&[DhRow]>,
    base_origin: Option<Vector3<f64>>,
    a_std_mm: &[(u32, f64)],
    options: &DhOptions,
) -> Vec<DhRow> {
    let mut sorted: Vec<(u32, Line)> = axes.to_vec();
    sorted.sort_by_key(|(joint, _)| *joint);
    let nominal_alpha = |joint: u32| {
        nominal
            .and_then(|rows| rows.iter().find(|r| r.joint == joint))
            .and_then(|r| r.alpha_deg)
    };
    let mut rows = Vec::new();
    // The foot on the current axis of the perpendicular shared with the previous axis, and
    // whether it came from a parallel pair.
    let mut incoming: Option<(Vector3<f64>, bool)> = base_origin
        .zip(sorted.first())
        .map(|(origin, (_, line))| (line.nearest_point(&origin), false));
    // X of the current axis: the normal shared with the previous axis, where unique.
    let mut incoming_x: Option<Vector3<f64>> = None;
    for (index, (joint, line)) in sorted.iter().enumerate() {
        let next = sorted.get(index + 1).filter(|(n, _)| *n == joint + 1);
        let mut row = DhRow {
            joint: *joint,
            a_mm: None,
            b_mm: None,
            alpha_deg: None,
            beta_deg: None,
            theta_deg: None,
            a_signed_mm: None,
            notes: Vec::new(),
        };
        let mut outgoing = None;
        let mut outgoing_x = None;
        if let Some((_, next_line)) = next {
            let origin = incoming.map_or(line.point, |(foot, _)| foot);
            let tolerance = a_std_mm
                .iter()
                .find(|(j, _)| j == joint)
                .map_or(options.intersect_tol_mm, |(_, std)| {
                    options.intersect_tol_mm.max(INTERSECT_SIGMAS * std)
                });
            let pair = pair_geometry(
                line,
                next_line,
                &origin,
                nominal_alpha(*joint),
                tolerance,
                options,
            );
            row.a_mm = Some(pair.a);
            row.a_signed_mm = Some(pair.a_signed);
            row.alpha_deg = Some(pair.alpha.to_degrees());
            row.beta_deg = pair.beta.map(f64::to_degrees);
            row.notes.extend(pair.note.clone());
            if let (false, Some((foot, _))) = (pair.parallel, incoming) {
                row.b_mm = Some((pair.foot_on_first - foot).dot(&line.direction));
            }
            if row.b_mm.is_some() && matches!(incoming, Some((_, true))) {
                row.notes.push(
                    "b measured from the foot in Hayati's plane of the previous, parallel axis"
                        .to_string(),
                );
            }
            if let (false, Some(x_i)) = (pair.parallel, incoming_x) {
                row.theta_deg = Some(signed_angle(&x_i, &pair.x, &line.direction).to_degrees());
            }
            outgoing = Some((pair.foot_on_second, pair.parallel));
            outgoing_x = (!pair.parallel).then_some(pair.x);
        }
        incoming = outgoing;
        incoming_x = outgoing_x;
        if row.a_mm.is_some() || row.b_mm.is_some() || row.alpha_deg.is_some() {
            rows.push(row);
        }
    }
    rows
}

/// One standard deviation of each parameter of a DH row, to first order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DhStd {
    pub a_mm: Option<f64>,
    pub b_mm: Option<f64>,
    pub alpha_deg: Option<f64>,
    pub beta_deg: Option<f64>,
    pub theta_deg: Option<f64>,
}

/// Central-difference steps: small against any real uncertainty, large against rounding.
const TILT_STEP_RAD: f64 = 1e-6;
const SHIFT_STEP_MM: f64 = 1e-4;

/// DH rows with their standard deviations, propagated to first order from the axes'
/// covariances (axes independent of each other: each comes from its own joint's data).
/// Derivatives are taken by central differences of the same line geometry. A first pass gives
/// the standard deviation of each a, and axes within [`INTERSECT_SIGMAS`] of them of intersecting are signed as
/// intersecting (see [`dh_from_axes`]).
pub fn dh_with_std(
    axes: &[UncertainLine],
    nominal: Option<&[DhRow]>,
    base_origin: Option<Vector3<f64>>,
    options: &DhOptions,
) -> Vec<(DhRow, DhStd)> {
    let first = dh_std(axes, nominal, base_origin, &[], options);
    let a_std: Vec<(u32, f64)> = first
        .iter()
        .filter_map(|(row, std)| std.a_mm.map(|s| (row.joint, s)))
        .collect();
    dh_std(axes, nominal, base_origin, &a_std, options)
}

fn dh_std(
    axes: &[UncertainLine],
    nominal: Option<&[DhRow]>,
    base_origin: Option<Vector3<f64>>,
    a_std_mm: &[(u32, f64)],
    options: &DhOptions,
) -> Vec<(DhRow, DhStd)> {
    let lines: Vec<(u32, Line)> = axes.iter().map(|a| (a.joint, a.line)).collect();
    // Parameters 2 and on are angles (degrees), differenced across the wrap.
    let values = |rows: &[DhRow]| -> Vec<[Option<f64>; 5]> {
        rows.iter()
            .map(|r| [r.a_signed_mm, r.b_mm, r.alpha_deg, r.beta_deg, r.theta_deg])
            .collect()
    };
    let centre = dh_from_axes(&lines, nominal, base_origin, a_std_mm, options);
    let mut variance: Vec<[f64; 5]> = vec![[0.0; 5]; centre.len()];
    for (index, axis) in axes.iter().enumerate() {
        // d(parameter of row) / d(unknown of this axis), by unknown, row and parameter.
        let derivatives: Vec<Vec<[f64; 5]>> = (0..4)
            .map(|unknown| {
                let w = axis.basis[unknown % 2];
                let step = if unknown < 2 {
                    TILT_STEP_RAD
                } else {
                    SHIFT_STEP_MM
                };
                let perturbed = |sign: f64| {
                    let mut moved = lines.clone();
                    let line = &mut moved[index].1;
                    if unknown < 2 {
                        line.direction = (line.direction + w * (sign * step)).normalize();
                    } else {
                        line.point += w * (sign * step);
                    }
                    values(&dh_from_axes(
                        &moved,
                        nominal,
                        base_origin,
                        a_std_mm,
                        options,
                    ))
                };
                let (plus, minus) = (perturbed(1.0), perturbed(-1.0));
                plus.iter()
                    .zip(&minus)
                    .map(|(p, m)| {
                        std::array::from_fn(|parameter| match (p[parameter], m[parameter]) {
                            (Some(p), Some(m)) if parameter >= 2 => wrap_deg(p - m) / (2.0 * step),
                            (Some(p), Some(m)) => (p - m) / (2.0 * step),
                            _ => 0.0,
                        })
                    })
                    .collect()
            })
            .collect();
        for (row, row_variance) in variance.iter_mut().enumerate() {
            for (parameter, v) in row_variance.iter_mut().enumerate() {
                let g =
                    nalgebra::Vector4::from_fn(|unknown, _| derivatives[unknown][row][parameter]);
                *v += (g.transpose() * axis.covariance * g)[(0, 0)];
            }
        }
    }
    centre
        .into_iter()
        .zip(&variance)
        .map(|(row, v)| {
            let std = |value: Option<f64>, var: f64| value.map(|_| var.max(0.0).sqrt());
            let std = DhStd {
                a_mm: std(row.a_mm, v[0]),
                b_mm: std(row.b_mm, v[1]),
                alpha_deg: std(row.alpha_deg, v[2]),
                beta_deg: std(row.beta_deg, v[3]),
                theta_deg: std(row.theta_deg, v[4]),
            };
            (row, std)
        })
        .collect()
}
