//! Cheap checks that catch degenerate or corrupted data before any fit.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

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
    let eigen = SymmetricEigen::new(scatter);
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

/// Where one pose's inter-marker distances disagree with the other poses'.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidityViolation {
    /// Index of the pose (into the slice given to [`rigidity_check`]).
    pub pose_index: usize,
    /// The markers most involved, as indices into the marker list.
    pub markers: Vec<usize>,
    /// Largest change of a distance from its median over the poses, mm.
    pub largest_change_mm: f64,
}

/// The outcome of the rigid-body check over a joint's poses.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidityReport {
    /// Robust (MAD) standard deviation of a distance about its median over poses, mm.
    pub noise_mm: f64,
    /// The change beyond which a distance is flagged, mm.
    pub threshold_mm: f64,
    pub violations: Vec<RigidityViolation>,
}

/// Distances between markers are invariant under rigid motion: a pose whose distances differ
/// from the median over all poses by more than `sigmas` robust standard deviations holds a
/// swapped, moved or misidentified marker.
///
/// `poses[k][j]` is marker j in pose k, `None` where unseen. The median over poses makes one
/// bad pose, the reference included, stand out instead of spoiling the noise estimate.
pub fn rigidity_check(poses: &[Vec<Option<Vector3<f64>>>], sigmas: f64) -> RigidityReport {
    let markers = poses.first().map_or(0, Vec::len);
    // deviation[k] holds (j, l, change) for every pair seen in pose k and in at least 2 poses.
    let mut deviations: Vec<Vec<(usize, usize, f64)>> = vec![Vec::new(); poses.len()];
    let mut all_changes = Vec::new();
    let mut scale: f64 = 0.0;
    let mut distances = Vec::with_capacity(poses.len());
    for j in 0..markers {
        for l in (j + 1)..markers {
            distances.clear();
            for (k, pose) in poses.iter().enumerate() {
                if let (Some(a), Some(b)) = (pose[j], pose[l]) {
                    distances.push((k, (a - b).norm()));
                }
            }
            if distances.len() < 2 {
                continue;
            }
            let mut sorted: Vec<f64> = distances.iter().map(|d| d.1).collect();
            let median = median_in_place(&mut sorted);
            scale = scale.max(median);
            for &(k, d) in &distances {
                let change = d - median;
                deviations[k].push((j, l, change));
                all_changes.push(change.abs());
            }
        }
    }
    let noise_mm = if all_changes.is_empty() {
        0.0
    } else {
        1.4826 * median_in_place(&mut all_changes)
    };
    // Noise-free data still carry rounding: never flag below a relative 1e-9 of the cloud size.
    let threshold_mm = (sigmas * noise_mm).max(1e-9 * scale);
    let mut violations = Vec::new();
    for (k, pairs) in deviations.iter().enumerate() {
        let mut count = vec![0usize; markers];
        let mut largest: f64 = 0.0;
        for &(j, l, change) in pairs {
            if change.abs() > threshold_mm {
                count[j] += 1;
                count[l] += 1;
                largest = largest.max(change.abs());
            }
        }
        let most = count.iter().copied().max().unwrap_or(0);
        if most > 0 {
            violations.push(RigidityViolation {
                pose_index: k,
                markers: (0..markers).filter(|&j| count[j] == most).collect(),
                largest_change_mm: largest,
            });
        }
    }
    RigidityReport {
        noise_mm,
        threshold_mm,
        violations,
    }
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

    #[test]
    fn rigidity_check_names_the_swapped_markers() {
        let mut rng = ChaCha8Rng::seed_from_u64(20);
        let markers: Vec<Vector3<f64>> = (0..6).map(|_| random_vector(&mut rng, 100.0)).collect();
        let mut poses: Vec<Vec<Option<Vector3<f64>>>> = (0..7)
            .map(|_| {
                let r = random_rotation(&mut rng);
                let t = random_vector(&mut rng, 500.0);
                markers
                    .iter()
                    .map(|m| Some(r * m + t + random_vector(&mut rng, 0.05)))
                    .collect()
            })
            .collect();
        let clean = rigidity_check(&poses, 8.0);
        assert!(clean.violations.is_empty(), "{clean:?}");
        assert!(clean.noise_mm > 0.0 && clean.noise_mm < 0.2);
        poses[4].swap(1, 3);
        poses[2][5] = None;
        let report = rigidity_check(&poses, 8.0);
        assert_eq!(report.violations.len(), 1, "{report:?}");
        assert_eq!(report.violations[0].pose_index, 4);
        assert_eq!(report.violations[0].markers, vec![1, 3]);
    }
}
