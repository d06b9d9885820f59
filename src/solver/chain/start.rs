//! Where the chain fit starts. A swept joint: the circle-point method, which needs one marker
//! (with the commanded angles known, every marker's circle fixes the axis). A joint seen only
//! in general configurations: the nominal model's axis, placed in the measurement frame by a
//! linear fit of the base and of one marker on the last link.

use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use super::problem::ChainProblem;
use crate::geometry::{Line, normal_basis, rotation_about};
use crate::solver::JointProblem;

/// The axis of joint `index` of `problem` from its sweep alone by the circle-point method:
/// the plane of the markers' circles gives the direction (signed by the commanded turns),
/// then every marker's home position and the axis point follow linearly from the known
/// angles. Markers that do not move (on the axis) leave it unobservable; a sweep that fixes
/// no plane otherwise (fewer than 3 distinct angles) gives no start.
pub fn circle_point_line(problem: &ChainProblem, index: usize) -> Result<Line, JointProblem> {
    let joint = problem.joints[index].joint;
    let configurations: Vec<usize> = problem.sweep_of(joint).collect();
    let per_marker: Vec<Vec<(f64, Vector3<f64>)>> = (0..problem.marker_names.len())
        .map(|marker| {
            problem
                .observations
                .iter()
                .filter(|o| o.marker == marker && configurations.contains(&o.configuration))
                .map(|o| {
                    (
                        problem.configurations[o.configuration].turns[index],
                        o.position,
                    )
                })
                .collect()
        })
        .collect();
    let mut scatter = Matrix3::zeros();
    let mut orientation = Vector3::zeros();
    for seen in per_marker.iter().filter(|s| s.len() >= 3) {
        let centre = seen.iter().map(|(_, x)| x).sum::<Vector3<f64>>() / seen.len() as f64;
        for (_, x) in seen {
            scatter += (x - centre) * (x - centre).transpose();
        }
        let mut sorted = seen.clone();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in sorted.windows(2) {
            orientation += (pair[0].1 - centre).cross(&(pair[1].1 - centre));
        }
    }
    let reach = super::identify::reach_mm(problem);
    let eigen = scatter.symmetric_eigen();
    let smallest = eigen.eigenvalues.imin();
    let mut direction: Vector3<f64> = eigen.eigenvectors.column(smallest).into_owned();
    let values = eigen.eigenvalues;
    let middle = values.sum() - values.max() - values.min();
    if values.max().max(0.0).sqrt() <= 1e-9 * reach {
        return Err(JointProblem::Unobservable {
            direction: format!(
                "no marker moves when joint {joint} turns: every marker lies on its axis"
            ),
        });
    }
    // Circles span a plane: two spreads well above the third.
    if !(middle > 0.0 && values.min() < 0.25 * middle) {
        return Err(JointProblem::NoStart);
    }
    if direction.dot(&orientation) < 0.0 {
        direction = -direction;
    }
    // x = R_k p + (I - R_k) s, s = b0 a + b1 b: linear in every p and (a, b).
    let basis = normal_basis(&direction);
    let markers: Vec<usize> = (0..per_marker.len())
        .filter(|&m| per_marker[m].len() >= 2)
        .collect();
    let rows: usize = markers.iter().map(|&m| 3 * per_marker[m].len()).sum();
    let unknowns = 2 + 3 * markers.len();
    if rows < unknowns {
        return Err(JointProblem::NoStart);
    }
    let mut a = DMatrix::zeros(rows, unknowns);
    let mut b = DVector::zeros(rows);
    let mut row = 0;
    for (slot, &m) in markers.iter().enumerate() {
        for (turn, x) in &per_marker[m] {
            let rotation = rotation_about(&direction, *turn);
            for (i, w) in basis.iter().enumerate() {
                let column = w - rotation * w;
                for c in 0..3 {
                    a[(row + c, i)] = column[c];
                }
            }
            for c in 0..3 {
                for d in 0..3 {
                    a[(row + c, 2 + 3 * slot + d)] = rotation[(c, d)];
                }
                b[row + c] = x[c];
            }
            row += 3;
        }
    }
    let solution = a
        .svd(true, true)
        .solve(&b, 1e-12)
        .map_err(|_| JointProblem::NoStart)?;
    let point = basis[0] * solution[0] + basis[1] * solution[1];
    Ok(Line::new(point, direction))
}

/// A nominal model, as far as the start needs it.
pub struct Nominal<'a> {
    /// Joints in the model (joint 1 at the base).
    pub joints: usize,
    /// Every joint's axis at home, in the model's base frame.
    pub axes: Vec<(u32, Line)>,
    /// The base-frame pose of the link the markers sit on at a configuration (degrees,
    /// joint 1 first).
    pub mount_pose: &'a dyn Fn(&[f64]) -> Isometry3<f64>,
}

/// The measurement frame's pose of the nominal model's base, from general configurations:
/// one marker m fixed to the mount link is seen at `x_k = R F_k m + t` with `F_k` the link's
/// nominal pose at configuration k. `R F_k m` is linear in the nine products `R_ca m_b`, so
/// with `R t_k + t` the 13 unknowns per coordinate are one least-squares solve; R is then the
/// nearest rotation. `seen` holds `(q_deg, position)` of that marker; `None` with fewer than
/// 13 configurations or a degenerate set.
pub fn nominal_placement(
    nominal: &Nominal,
    seen: &[(Vec<f64>, Vector3<f64>)],
) -> Option<Isometry3<f64>> {
    if seen.len() < 13 {
        return None;
    }
    let mut a = DMatrix::zeros(seen.len(), 13);
    let mut b = DMatrix::zeros(seen.len(), 3);
    for (k, (q_deg, x)) in seen.iter().enumerate() {
        let tip = (nominal.mount_pose)(q_deg);
        let rotation = tip.rotation.to_rotation_matrix();
        for i in 0..3 {
            for j in 0..3 {
                a[(k, 3 * i + j)] = rotation[(i, j)];
            }
            a[(k, 9 + i)] = tip.translation.vector[i];
        }
        a[(k, 12)] = 1.0;
        for c in 0..3 {
            b[(k, c)] = x[c];
        }
    }
    let solution = a.svd(true, true).solve(&b, 1e-12).ok()?;
    let linear = Matrix3::from_fn(|c, i| solution[(9 + i, c)]);
    let svd = linear.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let mut rotation = u * v_t;
    if rotation.determinant() < 0.0 {
        let mut fixed = u;
        fixed.column_mut(2).neg_mut();
        rotation = fixed * v_t;
    }
    let rotation =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation));
    let translation = Vector3::new(solution[(12, 0)], solution[(12, 1)], solution[(12, 2)]);
    Some(Isometry3::from_parts(
        Translation3::from(translation),
        rotation,
    ))
}

/// A start for every joint of `problem` from the `nominal` model: its axes at home,
/// placed in the measurement frame by [`nominal_placement`] from the general configurations
/// of the marker seen in most of them; a joint the chain does not have gets `NoStart`.
pub fn nominal_starts(
    problem: &ChainProblem,
    nominal: &Nominal,
    home_deg: &[f64],
) -> Vec<Result<Line, JointProblem>> {
    let general: Vec<usize> = (0..problem.configurations.len())
        .filter(|&k| {
            matches!(
                problem.configurations[k].source,
                super::problem::Source::General { .. }
            )
        })
        .collect();
    let busiest = (0..problem.marker_names.len()).max_by_key(|&m| {
        problem
            .observations
            .iter()
            .filter(|o| o.marker == m && general.contains(&o.configuration))
            .count()
    });
    let configuration_deg = |k: usize| -> Vec<f64> {
        (0..nominal.joints)
            .map(|i| {
                let home = home_deg.get(i).copied().unwrap_or(0.0);
                let turn = problem
                    .joints
                    .iter()
                    .position(|j| j.joint as usize == i + 1)
                    .map_or(0.0, |j| problem.configurations[k].turns[j].to_degrees());
                home + turn
            })
            .collect()
    };
    let seen: Vec<(Vec<f64>, Vector3<f64>)> = problem
        .observations
        .iter()
        .filter(|o| Some(o.marker) == busiest && general.contains(&o.configuration))
        .map(|o| (configuration_deg(o.configuration), o.position))
        .collect();
    let placement = nominal_placement(nominal, &seen);
    problem
        .joints
        .iter()
        .map(|joint| {
            let placement = placement.ok_or(JointProblem::NoStart)?;
            nominal
                .axes
                .iter()
                .find(|(j, _)| *j == joint.joint)
                .map(|(_, line)| line.transformed(&placement))
                .ok_or(JointProblem::NoStart)
        })
        .collect()
}
