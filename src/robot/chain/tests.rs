use super::*;
use crate::robot::dh::DhLink;

fn two_link_planar() -> Chain {
    let link = |a_mm| DhLink {
        a_mm,
        b_mm: 0.0,
        alpha_deg: 0.0,
        theta_offset_deg: 0.0,
    };
    Chain::from_dh(&DhTable {
        links: vec![link(100.0), link(50.0)],
    })
}

#[test]
fn a_planar_arm_reaches_where_trigonometry_says() {
    let chain = two_link_planar();
    let flange = chain.link_pose("flange", &[30.0, 60.0]).expect("flange");
    let (t1, t12) = (30f64.to_radians(), 90f64.to_radians());
    let expected = Vector3::new(
        100.0 * t1.cos() + 50.0 * t12.cos(),
        100.0 * t1.sin() + 50.0 * t12.sin(),
        0.0,
    );
    assert!((flange.translation.vector - expected).norm() < 1e-12);
    assert_eq!(chain.link_pose("tool0", &[30.0, 60.0]), Some(flange));
    assert_eq!(chain.link_pose("elbow", &[]), None);
}

#[test]
fn axes_sit_at_the_joint_frames() {
    let chain = two_link_planar();
    let axes = chain.axes(&[90.0, 0.0]);
    assert_eq!(axes[0].0, 1);
    assert!(axes[0].1.point.norm() < 1e-12);
    assert!((axes[1].1.point - Vector3::new(0.0, 100.0, 0.0)).norm() < 1e-12);
    assert!((axes[1].1.direction - Vector3::z()).norm() < 1e-12);
}

#[test]
fn moved_nominal_axes_are_the_axes_at_the_new_configuration() {
    let chain = two_link_planar();
    let home = [10.0, 20.0];
    let q = [-35.0, 50.0];
    let moved = chain.moved_axes(&home, &q, &chain.axes(&home));
    for ((_, a), (_, b)) in moved.iter().zip(chain.axes(&q)) {
        assert!((a.direction - b.direction).norm() < 1e-12);
        assert!((a.nearest_point(&b.point) - b.point).norm() < 1e-9);
    }
}

#[test]
fn the_tip_motion_over_nominal_axes_is_forward_kinematics() {
    let chain = two_link_planar();
    let home = [10.0, 20.0];
    let q = [-35.0, 50.0];
    let moved = chain.tip_motion(&home, &q, &[]) * chain.tip_pose(&home);
    let expected = chain.link_pose("link_2", &q).expect("the last link");
    assert!((moved.translation.vector - expected.translation.vector).norm() < 1e-9);
    assert!(moved.rotation.angle_to(&expected.rotation) < 1e-12);
}
