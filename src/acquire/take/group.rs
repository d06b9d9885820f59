//! Still poses grouped into joints' sweeps: consecutive poses that turn about one axis (the
//! axis of the rigid motion between them, a line: direction and place) belong to one joint,
//! and a change of axis starts the next.

use nalgebra::{Matrix3, Vector3};

use super::{GroupOptions, Segmentation, StillPose, TakeError, span, take_error};
use crate::geometry::{Line, angle_between, proper_rotation};
use crate::io::recordings::Recording;
use crate::solver::rotation::axis_angle;

/// The rotation between two still poses as a line and an angle.
struct Step {
    axis: Line,
    angle_deg: f64,
}

/// The rigid motion from pose `a` to pose `b` over the markers both see: the axis line and
/// angle of its rotation; `None` with fewer than three shared markers or no rotation.
fn step(a: &StillPose, b: &StillPose) -> Option<Step> {
    let pairs: Vec<(Vector3<f64>, Vector3<f64>)> = a
        .positions
        .iter()
        .zip(&b.positions)
        .filter_map(|(a, b)| Some(((*a)?, (*b)?)))
        .collect();
    if pairs.len() < 3 {
        return None;
    }
    let n = pairs.len() as f64;
    let ca: Vector3<f64> = pairs.iter().map(|p| p.0).sum::<Vector3<f64>>() / n;
    let cb: Vector3<f64> = pairs.iter().map(|p| p.1).sum::<Vector3<f64>>() / n;
    let h: Matrix3<f64> = pairs
        .iter()
        .map(|(pa, pb)| (pb - cb) * (pa - ca).transpose())
        .sum();
    let rotation = proper_rotation(&h)?;
    let turn = axis_angle(&rotation)?;
    // x' = R x + t with t = cb - R ca; a point s of the axis has (I - R) s = t. Of those, the
    // one level with the markers' centroid along the axis.
    let t = cb - rotation * ca;
    let a_matrix = Matrix3::identity() - rotation;
    let e = turn.axis;
    let mut normal = a_matrix.transpose() * a_matrix + e * e.transpose();
    let rhs = a_matrix.transpose() * t + e * e.dot(&((ca + cb) * 0.5));
    if !normal.try_inverse_mut() {
        return None;
    }
    Some(Step {
        axis: Line::new(normal * rhs, e),
        angle_deg: turn.angle.to_degrees(),
    })
}

/// The angle of the rotation from pose `a` to pose `b`, degrees (see [`step`]).
pub(super) fn turn_deg(a: &StillPose, b: &StillPose) -> Option<f64> {
    step(a, b).map(|step| step.angle_deg)
}

/// Whether two steps turn about one axis: directions within the tolerance (either sign) and
/// the lines near each other where the second passes.
fn same_axis(a: &Line, b: &Line, options: &GroupOptions) -> bool {
    let turn = angle_between(&a.direction, &b.direction).to_degrees();
    let turn = turn.min(180.0 - turn);
    turn <= options.axis_tol_deg
        && (a.nearest_point(&b.point) - b.point).norm() <= options.axis_tol_mm
}

/// Groups the still poses into sweeps by their rotation axes. A pose where the axis changes
/// ends one sweep and starts the next; where it coincides with the sweep's pose 0 (the robot
/// went back home) it is the next sweep's pose 0 only.
pub(super) fn group(
    recording: &Recording,
    segmentation: &Segmentation,
    options: &GroupOptions,
    notes: &mut Vec<String>,
) -> Result<Vec<Vec<usize>>, TakeError> {
    let poses = &segmentation.poses;
    if poses.len() < 2 {
        return Err(take_error(
            "the whole take".into(),
            format!("{} still pose(s) found", poses.len()),
            "a pose 0 and at least one step of each joint, each still for the minimum time".into(),
        ));
    }
    let mut sweeps: Vec<Vec<usize>> = vec![vec![0]];
    let mut axis: Option<Line> = None;
    let mut smallest_step = f64::INFINITY;
    for i in 0..poses.len() - 1 {
        let Some(step) = step(&poses[i], &poses[i + 1]) else {
            return Err(take_error(
                format!(
                    "still poses {} and {} ({} and {})",
                    i + 1,
                    i + 2,
                    span(recording, &poses[i].frames),
                    span(recording, &poses[i + 1].frames)
                ),
                "they share fewer than three markers, or do not turn".into(),
                "three or more markers seen in both, the bracket turned between them".into(),
            ));
        };
        let current = sweeps.last_mut().expect("one sweep at least");
        match &axis {
            Some(line) if !same_axis(line, &step.axis, options) => {
                close_sweep(
                    recording,
                    segmentation,
                    current,
                    smallest_step,
                    false,
                    notes,
                );
                sweeps.push(vec![i, i + 1]);
                smallest_step = step.angle_deg;
                axis = Some(step.axis);
            }
            Some(_) => {
                current.push(i + 1);
                smallest_step = smallest_step.min(step.angle_deg);
            }
            None => {
                current.push(i + 1);
                smallest_step = step.angle_deg;
                axis = Some(step.axis);
            }
        }
    }
    let last = sweeps.last_mut().expect("one sweep at least");
    close_sweep(recording, segmentation, last, smallest_step, true, notes);
    Ok(sweeps)
}

/// Drops a sweep's last pose where it is back at pose 0 (within a quarter of its smallest
/// step), and notes what that pose is used for.
fn close_sweep(
    recording: &Recording,
    segmentation: &Segmentation,
    sweep: &mut Vec<usize>,
    smallest_step_deg: f64,
    at_end: bool,
    notes: &mut Vec<String>,
) {
    let poses = &segmentation.poses;
    let (Some(&first), Some(&last)) = (sweep.first(), sweep.last()) else {
        return;
    };
    if sweep.len() < 3 {
        return;
    }
    let back_home = step(&poses[first], &poses[last])
        .is_none_or(|step| step.angle_deg < smallest_step_deg / 4.0);
    let at = span(recording, &poses[last].frames);
    if back_home {
        sweep.pop();
        notes.push(if at_end {
            format!(
                "still pose {} ({at}) is back home at the end: not used",
                last + 1
            )
        } else {
            format!(
                "still pose {} ({at}) is back home: it closes one sweep and is pose 0 of the next",
                last + 1
            )
        });
    } else if !at_end {
        notes.push(format!(
            "still pose {} ({at}) ends one sweep and is pose 0 of the next (no return home between them)",
            last + 1
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation_about;

    /// Four markers (not coplanar) 150-300 mm from the origin.
    const MARKERS: [[f64; 3]; 4] = [
        [200.0, 0.0, 0.0],
        [250.0, 80.0, 10.0],
        [180.0, -60.0, 90.0],
        [300.0, 40.0, -50.0],
    ];

    /// A still pose of the markers turned by `rotation` about a line through `centre`.
    fn pose(rotation: &Matrix3<f64>, centre: Vector3<f64>, at: usize) -> StillPose {
        let positions = MARKERS
            .iter()
            .map(|m| Some(rotation * (Vector3::from(*m) - centre) + centre))
            .collect();
        StillPose {
            frames: at * 100..at * 100 + 50,
            positions,
            seen: vec![50; 4],
            covariance_mm2: vec![nalgebra::Matrix3::zeros(); 4],
            correlation_frames: 1.0,
        }
    }

    fn recording() -> Recording {
        Recording {
            format: "test".into(),
            rate_hz: 100.0,
            first_frame: 1,
            start_time_s: 0.0,
            labels: (0..4).map(|m| format!("M{m}")).collect(),
            points: vec![[0.0; 3]; 4 * 1000],
            warnings: Vec::new(),
        }
    }

    fn segmentation(poses: Vec<StillPose>) -> Segmentation {
        Segmentation {
            sigma_mm: 0.1,
            poses,
            dropped: Vec::new(),
        }
    }

    #[test]
    fn a_step_gives_the_axis_line_and_angle() {
        let centre = Vector3::new(10.0, 20.0, 0.0);
        let axis = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let identity = Matrix3::identity();
        let step = step(
            &pose(&identity, centre, 0),
            &pose(&rotation_about(&axis, 0.2), centre, 1),
        )
        .expect("a rotation");
        assert!((step.angle_deg - 0.2f64.to_degrees()).abs() < 1e-9);
        assert!((step.axis.direction - axis).norm() < 1e-9);
        let line = Line::new(centre, axis);
        assert!((line.nearest_point(&step.axis.point) - step.axis.point).norm() < 1e-6);
    }

    #[test]
    fn a_change_of_axis_starts_the_next_joint_and_home_is_its_pose_0() {
        let (z, x) = (Vector3::z(), Vector3::x());
        let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 100.0));
        let r = |axis: &Vector3<f64>, deg: f64| rotation_about(axis, deg.to_radians());
        // Home, z 10 and 20, back home, then x 10 and 20 about another line.
        let returning = segmentation(vec![
            pose(&r(&z, 0.0), a, 0),
            pose(&r(&z, 10.0), a, 1),
            pose(&r(&z, 20.0), a, 2),
            pose(&r(&z, 0.0), a, 3),
            pose(&r(&x, 10.0), b, 4),
            pose(&r(&x, 20.0), b, 5),
        ]);
        let mut notes = Vec::new();
        let groups = group(
            &recording(),
            &returning,
            &GroupOptions::default(),
            &mut notes,
        )
        .unwrap();
        assert_eq!(groups, [vec![0, 1, 2], vec![3, 4, 5]]);
        assert!(
            notes[0].contains("still pose 4") && notes[0].contains("back home"),
            "{notes:?}"
        );
        // Without the return home, the last pose of one sweep is pose 0 of the next.
        let rz20 = r(&z, 20.0);
        let straight_on = segmentation(vec![
            pose(&r(&z, 0.0), a, 0),
            pose(&r(&z, 10.0), a, 1),
            pose(&rz20, a, 2),
            pose(&(r(&x, 10.0) * rz20), a, 3),
            pose(&(r(&x, 20.0) * rz20), a, 4),
        ]);
        let mut notes = Vec::new();
        let groups = group(
            &recording(),
            &straight_on,
            &GroupOptions::default(),
            &mut notes,
        )
        .unwrap();
        assert_eq!(groups, [vec![0, 1, 2], vec![2, 3, 4]]);
        assert!(notes[0].contains("no return home"), "{notes:?}");
    }

    #[test]
    fn too_few_poses_or_shared_markers_are_errors_that_say_where() {
        let one = segmentation(vec![pose(&Matrix3::identity(), Vector3::zeros(), 0)]);
        let error = group(
            &recording(),
            &one,
            &GroupOptions::default(),
            &mut Vec::new(),
        )
        .unwrap_err();
        assert!(
            error.to_string().contains("1 still pose(s) found"),
            "{error}"
        );
        let mut hidden = pose(&rotation_about(&Vector3::z(), 0.2), Vector3::zeros(), 1);
        hidden.positions[0] = None;
        hidden.positions[1] = None;
        let two = segmentation(vec![
            pose(&Matrix3::identity(), Vector3::zeros(), 0),
            hidden,
        ]);
        let error = group(
            &recording(),
            &two,
            &GroupOptions::default(),
            &mut Vec::new(),
        )
        .unwrap_err();
        assert!(
            error
                .to_string()
                .starts_with("still poses 1 and 2 (0.00-0.49 s and 1.00-1.49 s)"),
            "{error}"
        );
    }
}
