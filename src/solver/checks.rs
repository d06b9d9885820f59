//! Cheap checks that catch degenerate or corrupted data before any fit.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::limits::MAX_ITERATIONS;

/// Centroid of a set of points.
pub fn centroid(points: &[Vector3<f64>]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / points.len() as f64
}

/// The centroid of a set of points and the points relative to it.
pub fn centred(points: &[Vector3<f64>]) -> (Vector3<f64>, Vec<Vector3<f64>>) {
    let c = centroid(points);
    (c, points.iter().map(|p| p - c).collect())
}

/// Singular values (largest first) of the m x 3 matrix of centred points: the cloud's extent
/// along its principal directions. The smallest is sqrt(m) times the RMS distance from the
/// best-fit plane, so near-planar markers show as one small value.
pub fn cloud_singular_values(centred: &[Vector3<f64>]) -> [f64; 3] {
    let scatter: Matrix3<f64> = centred.iter().map(|r| r * r.transpose()).sum();
    // nalgebra's `new` iterates without a bound (for ever on a NaN): a cloud whose
    // decomposition does not converge has no extent to report, all NaN.
    let Some(eigen) = SymmetricEigen::try_new(scatter, f64::EPSILON, MAX_ITERATIONS) else {
        return [f64::NAN; 3];
    };
    let mut s: [f64; 3] = std::array::from_fn(|i| eigen.eigenvalues[i].max(0.0).sqrt());
    s.sort_by(|a, b| b.total_cmp(a));
    s
}

/// Condition number s_max / s_min of the centred cloud; infinite for a planar or collinear one.
pub fn condition_number(singular_values: &[f64; 3]) -> f64 {
    if singular_values[2] == 0.0 {
        f64::INFINITY
    } else {
        singular_values[0] / singular_values[2]
    }
}

/// A marker seen in a pose: its averaged position and that position's covariance (mm^2, or
/// in units of an unknown noise scale squared).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenMarker {
    pub position: Vector3<f64>,
    pub covariance: Matrix3<f64>,
}

/// A pose left out because its inter-marker distances disagree with the consistent poses'.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidityViolation {
    /// Index of the pose (into the slice given to [`rigidity_check`]).
    pub pose_index: usize,
    /// The fewest markers that every failing distance involves (one moved marker, or both of a
    /// swapped pair), as indices into the marker list, increasing.
    pub markers: Vec<usize>,
    /// The largest change of a distance from a consistent pose, mm ...
    pub largest_change_mm: f64,
    /// ... and that change's standard deviation under the noise model, mm.
    pub change_std_mm: f64,
    /// How many of the consistent poses it disagrees with, out of how many.
    pub disagrees_with: usize,
    pub compared_with: usize,
}

/// The outcome of the rigid-body check over a joint's poses.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidityReport {
    /// Robust (MAD) standard deviation of one distance, from the changes between poses, mm.
    pub noise_mm: f64,
    /// The factor on the given covariances: 1 when they are absolute, else estimated robustly
    /// from the changes.
    pub scale: f64,
    /// The largest set of poses whose distances all agree: indices, increasing.
    pub consistent: Vec<usize>,
    /// The reference: pose 0 when it is consistent, else the first consistent pose.
    pub reference: usize,
    /// Every pose left out, and why.
    pub violations: Vec<RigidityViolation>,
}

/// One distance in one pose, and its variance.
#[derive(Debug, Clone, Copy)]
struct Distance {
    length: f64,
    variance: f64,
}

/// The distance between two seen markers; its variance u^T (S_a + S_b) u along the unit
/// vector u between them (to first order).
fn distance(a: &SeenMarker, b: &SeenMarker) -> Distance {
    let between = a.position - b.position;
    let length = between.norm();
    let u = between / length.max(f64::MIN_POSITIVE);
    Distance {
        length,
        variance: u.dot(&((a.covariance + b.covariance) * u)).max(0.0),
    }
}

/// Distances between markers are invariant under rigid motion: a change of a distance between
/// two poses beyond `sigmas` of its own standard deviation (the sum of both poses' variances
/// under the noise model) shows a swapped, moved or misidentified marker in one of them.
///
/// Poses that disagree are left out one at a time, the one that disagrees with the most others
/// first, until the rest agree; the reference (index 0) goes only when it is the odd one.
/// `poses[k][j]` is marker j in pose k, `None` where unseen. With `known_scale` false the
/// covariances are relative and their scale is estimated from the changes themselves.
pub fn rigidity_check(
    poses: &[Vec<Option<SeenMarker>>],
    sigmas: f64,
    known_scale: bool,
) -> RigidityReport {
    let markers = poses.first().map_or(0, Vec::len);
    let pairs: Vec<(usize, usize)> = (0..markers)
        .flat_map(|j| ((j + 1)..markers).map(move |l| (j, l)))
        .collect();
    let distances: Vec<Vec<Option<Distance>>> = poses
        .iter()
        .map(|pose| {
            pairs
                .iter()
                .map(|&(j, l)| match (&pose[j], &pose[l]) {
                    (Some(a), Some(b)) => Some(distance(a, b)),
                    _ => None,
                })
                .collect()
        })
        .collect();
    let size = distances
        .iter()
        .flatten()
        .flatten()
        .map(|d| d.length)
        .fold(0.0, f64::max);
    // Every change between two poses: (k, l, pair, change, its standard deviation at scale 1).
    let mut changes = Vec::new();
    for k in 0..poses.len() {
        for l in (k + 1)..poses.len() {
            for (pair, (a, b)) in distances[k].iter().zip(&distances[l]).enumerate() {
                if let (Some(a), Some(b)) = (a, b) {
                    let std = (a.variance + b.variance).sqrt();
                    changes.push((k, l, pair, a.length - b.length, std));
                }
            }
        }
    }
    let robust = |values: Vec<f64>| {
        if values.is_empty() {
            0.0
        } else {
            1.4826 * median_in_place(&mut values.clone())
        }
    };
    let noise_mm = robust(changes.iter().map(|c| c.3.abs()).collect()) / std::f64::consts::SQRT_2;
    let scale = if known_scale {
        1.0
    } else {
        robust(
            changes
                .iter()
                .filter(|c| c.4 > 0.0)
                .map(|c| (c.3 / c.4).abs())
                .collect(),
        )
    };
    // Noise-free data still carry rounding: never flag below a relative 1e-9 of the cloud size.
    let floor = 1e-9 * size;
    let n = poses.len();
    // Per pose pair: the failing changes, as (pair, change, std).
    let mut failures: Vec<Vec<Vec<(usize, f64, f64)>>> = vec![vec![Vec::new(); n]; n];
    for &(k, l, pair, change, std) in &changes {
        let std = scale * std;
        if change.abs() > (sigmas * std).max(floor) {
            failures[k][l].push((pair, change.abs(), std));
            failures[l][k].push((pair, change.abs(), std));
        }
    }
    let mut consistent: Vec<usize> = (0..n).collect();
    let mut left_out = Vec::new();
    loop {
        let disagreements = |k: usize| {
            consistent
                .iter()
                .filter(|&&l| !failures[k][l].is_empty())
                .count()
        };
        let excess = |k: usize| -> f64 {
            consistent
                .iter()
                .flat_map(|&l| failures[k][l].iter())
                .map(|&(_, change, std)| change / std.max(f64::MIN_POSITIVE))
                .sum()
        };
        // The most disagreeing pose, the larger excess on a tie, the reference last.
        let Some(&worst) =
            consistent
                .iter()
                .filter(|&&k| disagreements(k) > 0)
                .max_by(|&&a, &&b| {
                    disagreements(a)
                        .cmp(&disagreements(b))
                        .then(excess(a).total_cmp(&excess(b)))
                        .then((a != 0).cmp(&(b != 0)))
                })
        else {
            break;
        };
        left_out.push(worst);
        consistent.retain(|&k| k != worst);
    }
    // A pose left out early for disagreeing with poses left out later may agree with the rest.
    for k in left_out.clone().into_iter().rev() {
        if consistent.iter().all(|&l| failures[k][l].is_empty()) {
            consistent.push(k);
            consistent.sort_unstable();
            left_out.retain(|&j| j != k);
        }
    }
    left_out.sort_unstable();
    let violations = left_out
        .into_iter()
        .map(|k| {
            let disagrees_with = consistent
                .iter()
                .filter(|&&l| !failures[k][l].is_empty())
                .count();
            let mut failing = Vec::new();
            let (mut largest, mut largest_std) = (0.0, 0.0);
            for &l in &consistent {
                for &(pair, change, std) in &failures[k][l] {
                    failing.push(pairs[pair]);
                    if change > largest {
                        (largest, largest_std) = (change, std);
                    }
                }
            }
            RigidityViolation {
                pose_index: k,
                markers: covering_markers(failing, markers),
                largest_change_mm: largest,
                change_std_mm: largest_std,
                disagrees_with,
                compared_with: consistent.len(),
            }
        })
        .collect();
    RigidityReport {
        noise_mm,
        scale,
        reference: consistent.first().copied().unwrap_or(0),
        consistent,
        violations,
    }
}

/// A small set of markers that every failing pair involves, picked greedily: the marker in
/// the most pairs not yet covered, until every pair is.
fn covering_markers(mut failing: Vec<(usize, usize)>, markers: usize) -> Vec<usize> {
    let mut cover = Vec::new();
    while !failing.is_empty() {
        let mut count = vec![0usize; markers];
        for &(j, l) in &failing {
            count[j] += 1;
            count[l] += 1;
        }
        let most = (0..markers)
            .max_by_key(|&j| (count[j], std::cmp::Reverse(j)))
            .expect("a failing pair has markers");
        cover.push(most);
        failing.retain(|&(j, l)| j != most && l != most);
    }
    cover.sort_unstable();
    cover
}

/// The median (0 for no values); sorts `values`.
pub fn median_in_place(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n == 0 {
        0.0
    } else if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::solver::test_support::{random_rotation, random_vector};

    #[test]
    fn cloud_condition_separates_a_bent_bracket_from_a_flat_plate() {
        let bent: Vec<Vector3<f64>> = crate::experiment::paper::bracket()
            .into_iter()
            .map(|(_, p)| p)
            .collect();
        let s = cloud_singular_values(&centred(&bent).1);
        assert!(s[0] >= s[1] && s[1] >= s[2] && s[2] > 0.0);
        assert!(condition_number(&s) < 10.0, "{s:?}");
        // 12 LEDs on a flat 150 x 150 plate, 0.1 mm out of plane.
        let flat: Vec<Vector3<f64>> = (0..12)
            .map(|i| {
                Vector3::new(
                    (i % 4) as f64 * 50.0,
                    (i / 4) as f64 * 75.0,
                    if i % 2 == 0 { 0.1 } else { -0.1 },
                )
            })
            .collect();
        assert!(condition_number(&cloud_singular_values(&centred(&flat).1)) > 100.0);
        // Singular values of a cube's corners (side 2) centred: each sqrt(8).
        let cube: Vec<Vector3<f64>> = (0..8)
            .map(|i| {
                Vector3::new(
                    (i & 1) as f64 * 2.0 - 1.0,
                    ((i >> 1) & 1) as f64 * 2.0 - 1.0,
                    ((i >> 2) & 1) as f64 * 2.0 - 1.0,
                )
            })
            .collect();
        for v in cloud_singular_values(&cube) {
            assert!((v - 8f64.sqrt()).abs() < 1e-12);
        }
    }

    fn seen(points: Vec<Vector3<f64>>, variance: f64) -> Vec<Option<SeenMarker>> {
        points
            .into_iter()
            .map(|position| {
                Some(SeenMarker {
                    position,
                    covariance: Matrix3::identity() * variance,
                })
            })
            .collect()
    }

    #[test]
    fn rigidity_check_names_the_swapped_markers() {
        let mut rng = ChaCha8Rng::seed_from_u64(20);
        let markers: Vec<Vector3<f64>> = (0..6).map(|_| random_vector(&mut rng, 100.0)).collect();
        let mut poses: Vec<Vec<Option<SeenMarker>>> = (0..7)
            .map(|_| {
                let r = random_rotation(&mut rng);
                let t = random_vector(&mut rng, 500.0);
                let points = markers
                    .iter()
                    .map(|m| r * m + t + random_vector(&mut rng, 0.05))
                    .collect();
                // Uniform in +-0.05: variance 0.05^2 / 3 per coordinate.
                seen(points, 0.05f64.powi(2) / 3.0)
            })
            .collect();
        for known_scale in [true, false] {
            let clean = rigidity_check(&poses, 8.0, known_scale);
            assert!(clean.violations.is_empty(), "{clean:?}");
            assert_eq!(clean.consistent, (0..7).collect::<Vec<_>>());
            assert!(clean.noise_mm > 0.0 && clean.noise_mm < 0.2);
            if !known_scale {
                // The estimated scale of roughly right covariances is near 1.
                assert!((0.7..1.4).contains(&clean.scale), "{}", clean.scale);
            }
        }
        poses[4].swap(1, 3);
        poses[2][5] = None;
        for known_scale in [true, false] {
            let report = rigidity_check(&poses, 8.0, known_scale);
            assert_eq!(report.violations.len(), 1, "{report:?}");
            assert_eq!(report.violations[0].pose_index, 4);
            assert_eq!(report.violations[0].markers, vec![1, 3]);
            assert_eq!(report.violations[0].disagrees_with, 6);
            assert_eq!(report.reference, 0);
        }
        // A swap in the reference: it is the odd one, and pose 1 becomes the reference.
        poses[0].swap(0, 2);
        let report = rigidity_check(&poses, 8.0, true);
        let left_out: Vec<usize> = report.violations.iter().map(|v| v.pose_index).collect();
        assert_eq!(left_out, vec![0, 4], "{report:?}");
        assert_eq!(report.reference, 1);
        assert_eq!(report.violations[0].markers, vec![0, 2]);
    }

    #[test]
    fn each_distance_is_tested_against_its_own_variance() {
        // Two markers along z, seen by a camera whose depth (z) noise is 0.8 mm and lateral
        // 0.2 mm; a third 100 mm away along x. A 2.5 mm change of the z distance is 1.6 of its
        // standard deviation (0.8 sqrt(4) = 1.6 mm); the same change along x is 6.25 of its
        // (0.2 sqrt(4) = 0.4 mm).
        let covariance = Matrix3::from_diagonal(&Vector3::new(0.04, 0.04, 0.64));
        let pose = |z: f64, x: f64| -> Vec<Option<SeenMarker>> {
            [
                Vector3::zeros(),
                Vector3::new(0.0, 0.0, 100.0 + z),
                Vector3::new(100.0 + x, 0.0, 0.0),
            ]
            .into_iter()
            .map(|position| {
                Some(SeenMarker {
                    position,
                    covariance,
                })
            })
            .collect()
        };
        let along_depth = [pose(0.0, 0.0), pose(2.5, 0.0), pose(0.0, 0.0)];
        assert!(
            rigidity_check(&along_depth, 5.0, true)
                .violations
                .is_empty()
        );
        let across = [pose(0.0, 0.0), pose(0.0, 2.5), pose(0.0, 0.0)];
        let report = rigidity_check(&across, 5.0, true);
        assert_eq!(report.violations.len(), 1, "{report:?}");
        assert_eq!(report.violations[0].pose_index, 1);
        // One failing distance: either of its markers explains it, and the first is named.
        assert_eq!(report.violations[0].markers, vec![0]);
        assert!((report.violations[0].change_std_mm - 0.4).abs() < 1e-9);
    }
}
