//! The nominal model placed in the measurement frame by measured points alone: the pose of
//! the robot base (6 parameters) and the measured point on the mount link (3), fitted by
//! least squares to one point measured at each of several known configurations. This is the
//! "registration only" model of published calibration comparisons (FIGAROH's baseline): what
//! the nominal kinematics predict once nothing but the two frames is known.
//!
//! The point is `base_to_measurement * mount_pose(q) * point_in_mount`; the fit is
//! Levenberg-Marquardt on the 9 parameters, started from a Kabsch fit of the mount link's
//! origins and from 8 turns of that start about the measurement z axis, keeping the best.

use nalgebra::{Isometry3, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

use super::{Chain, RobotError};

/// Levenberg-Marquardt iterations of the registration (9 parameters): from a Kabsch start
/// it converges in under 20.
const MAX_REGISTRATION_ITERATIONS: usize = 200;

/// The two frames that place a nominal model in the measurement frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Registration {
    /// The robot base in the measurement frame (mm).
    pub base_to_measurement: Isometry3<f64>,
    /// The measured point in the mount link's frame (mm).
    pub point_in_mount: Vector3<f64>,
    /// The root mean square distance between the measured and the predicted points, mm.
    pub rms_mm: f64,
    /// Levenberg-Marquardt iterations of the best start.
    pub iterations: usize,
}

impl Registration {
    /// Where the model puts the point at configuration `q`, in the measurement frame; `None`
    /// for a link the chain does not have.
    pub fn predict(&self, chain: &Chain, mount: &str, q: &[f64]) -> Option<Vector3<f64>> {
        let pose = chain.link_pose(mount, q)?;
        Some(self.parameters().predict(&pose))
    }

    /// The root mean square distance (mm) between `points` and the prediction at
    /// `configurations`: the error on data the registration was not fitted to.
    pub fn rms_mm_on(
        &self,
        chain: &Chain,
        mount: &str,
        configurations: &[Vec<f64>],
        points: &[Vector3<f64>],
    ) -> Result<f64, RobotError> {
        let poses = mount_poses(chain, mount, configurations, points)?;
        Ok(rms(&poses, points, &self.parameters()))
    }

    fn parameters(&self) -> Parameters {
        Parameters {
            rotation: self.base_to_measurement.rotation,
            translation: self.base_to_measurement.translation.vector,
            point: self.point_in_mount,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Parameters {
    rotation: UnitQuaternion<f64>,
    translation: Vector3<f64>,
    point: Vector3<f64>,
}

impl Parameters {
    fn predict(&self, mount: &Isometry3<f64>) -> Vector3<f64> {
        self.rotation * (mount.rotation * self.point + mount.translation.vector) + self.translation
    }

    /// The parameters moved by `step`: a rotation vector applied on the left, then the
    /// translation and the point.
    fn stepped(&self, step: &SVector<f64, 9>) -> Parameters {
        let turn = Vector3::new(step[0], step[1], step[2]);
        Parameters {
            rotation: UnitQuaternion::from_scaled_axis(turn) * self.rotation,
            translation: self.translation + Vector3::new(step[3], step[4], step[5]),
            point: self.point + Vector3::new(step[6], step[7], step[8]),
        }
    }
}

fn cost(poses: &[Isometry3<f64>], points: &[Vector3<f64>], p: &Parameters) -> f64 {
    poses
        .iter()
        .zip(points)
        .map(|(pose, y)| (p.predict(pose) - y).norm_squared())
        .sum()
}

fn rms(poses: &[Isometry3<f64>], points: &[Vector3<f64>], p: &Parameters) -> f64 {
    (cost(poses, points, p) / points.len().max(1) as f64).sqrt()
}

/// The mount link's pose at every configuration, checking the counts.
fn mount_poses(
    chain: &Chain,
    mount: &str,
    configurations: &[Vec<f64>],
    points: &[Vector3<f64>],
) -> Result<Vec<Isometry3<f64>>, RobotError> {
    if configurations.len() != points.len() {
        return Err(RobotError::Registration {
            message: format!(
                "{} configurations for {} points: give one configuration per point",
                configurations.len(),
                points.len()
            ),
        });
    }
    let mut poses = Vec::with_capacity(configurations.len());
    for q in configurations {
        chain.check_angles(q)?;
        poses.push(
            chain
                .link_pose(mount, q)
                .ok_or_else(|| RobotError::UnknownLink {
                    link: mount.to_string(),
                    model: "the model".to_string(),
                })?,
        );
    }
    Ok(poses)
}

/// The rotation and translation that best carry `from` onto `to` (Kabsch, least squares).
fn kabsch(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> (UnitQuaternion<f64>, Vector3<f64>) {
    let n = from.len() as f64;
    let (cf, ct) = (
        from.iter().sum::<Vector3<f64>>() / n,
        to.iter().sum::<Vector3<f64>>() / n,
    );
    let h: Matrix3<f64> = from
        .iter()
        .zip(to)
        .map(|(a, b)| (a - cf) * (b - ct).transpose())
        .sum();
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u.expect("asked for u"), svd.v_t.expect("asked for v"));
    let mut d = Matrix3::identity();
    d[(2, 2)] = (v_t.transpose() * u.transpose()).determinant().signum();
    let r = v_t.transpose() * d * u.transpose();
    let rotation = UnitQuaternion::from_matrix(&r);
    (rotation, ct - rotation * cf)
}

/// Levenberg-Marquardt from `start`: the parameters and the iterations taken.
fn refine(
    poses: &[Isometry3<f64>],
    points: &[Vector3<f64>],
    start: Parameters,
) -> (Parameters, usize) {
    let mut p = start;
    let mut current = cost(poses, points, &p);
    let mut lambda = 1e-3;
    for iteration in 1..=MAX_REGISTRATION_ITERATIONS {
        let mut h = SMatrix::<f64, 9, 9>::zeros();
        let mut g = SVector::<f64, 9>::zeros();
        for (pose, y) in poses.iter().zip(points) {
            let on_mount = pose.rotation * p.point + pose.translation.vector;
            let r = p.rotation * on_mount + p.translation - y;
            let mut j = SMatrix::<f64, 3, 9>::zeros();
            j.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-(p.rotation * on_mount).cross_matrix()));
            j.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&Matrix3::identity());
            j.fixed_view_mut::<3, 3>(0, 6).copy_from(
                &(p.rotation * pose.rotation)
                    .to_rotation_matrix()
                    .into_inner(),
            );
            h += j.transpose() * j;
            g += j.transpose() * r;
        }
        let mut improved = false;
        while lambda < 1e12 {
            let mut damped = h;
            for k in 0..9 {
                damped[(k, k)] += lambda * h[(k, k)].max(1e-9);
            }
            let Some(step) = damped.cholesky().map(|c| c.solve(&(-g))) else {
                lambda *= 10.0;
                continue;
            };
            let next = p.stepped(&step);
            let next_cost = cost(poses, points, &next);
            if next_cost < current {
                let converged =
                    current - next_cost <= 1e-15 * current.max(1e-300) || step.norm() < 1e-12;
                p = next;
                current = next_cost;
                lambda = (lambda / 10.0).max(1e-12);
                improved = true;
                if converged {
                    return (p, iteration);
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            return (p, iteration);
        }
    }
    (p, MAX_REGISTRATION_ITERATIONS)
}

/// Registers the nominal `chain` to `points` (mm, measurement frame), the point fixed on link
/// `mount`, measured at `configurations` (one value per chain joint each: deg, or mm for a
/// prismatic joint). Needs at least 3 points, at configurations that move the mount link.
pub fn register_point(
    chain: &Chain,
    mount: &str,
    configurations: &[Vec<f64>],
    points: &[Vector3<f64>],
) -> Result<Registration, RobotError> {
    if points.len() < 3 {
        return Err(RobotError::Registration {
            message: format!(
                "{} measured points: the base frame and the tool point (9 parameters) need at least 3",
                points.len()
            ),
        });
    }
    let poses = mount_poses(chain, mount, configurations, points)?;
    let origins: Vec<Vector3<f64>> = poses.iter().map(|p| p.translation.vector).collect();
    let (rotation, translation) = kabsch(&origins, points);
    let centroid = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let mut best: Option<(Parameters, usize, f64)> = None;
    for turn in 0..8 {
        // Start 0 is Kabsch's; the others turn it about the measurement z axis through the
        // points' centroid, in case the origins' fit is far off.
        let about = UnitQuaternion::from_axis_angle(
            &Vector3::z_axis(),
            turn as f64 * std::f64::consts::TAU / 8.0,
        );
        let shift = Translation3::from(centroid);
        let start_frame = shift
            * about
            * shift.inverse()
            * Isometry3::from_parts(Translation3::from(translation), rotation);
        let start = Parameters {
            rotation: start_frame.rotation,
            translation: start_frame.translation.vector,
            point: Vector3::zeros(),
        };
        let (fitted, iterations) = refine(&poses, points, start);
        let c = cost(&poses, points, &fitted);
        if best.as_ref().is_none_or(|b| c < b.2) {
            best = Some((fitted, iterations, c));
        }
    }
    let (p, iterations, _) = best.expect("at least one start");
    Ok(Registration {
        base_to_measurement: Isometry3::from_parts(Translation3::from(p.translation), p.rotation),
        point_in_mount: p.point,
        rms_mm: rms(&poses, points, &p),
        iterations,
    })
}
