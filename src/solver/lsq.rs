//! Householder QR of a tall m x 3 matrix, for the small least-squares problems of the solver.
//!
//! Both of the paper's linear systems have three unknowns per right-hand side: the rows of the
//! unconstrained map Q (eq. 1-4) share one m x 3 matrix of centred marker vectors, and the axis
//! point (eq. 9-10) is a (3n+1) x 3 system. One factorisation serves every right-hand side.

use nalgebra::{Matrix3, Vector3};

/// The Householder QR factorisation of an m x 3 matrix (m >= 3).
#[derive(Debug, Clone)]
pub struct ThinQr {
    rows: usize,
    /// The Householder vector of each step with its squared norm; empty where the column was
    /// already zero below the diagonal.
    reflectors: [(Vec<f64>, f64); 3],
    /// The upper-triangular factor R.
    r: Matrix3<f64>,
}

impl ThinQr {
    /// Factorises the matrix whose rows are `rows`. Returns `None` for fewer than 3 rows.
    pub fn new(rows: &[Vector3<f64>]) -> Option<Self> {
        let m = rows.len();
        if m < 3 {
            return None;
        }
        let mut cols: [Vec<f64>; 3] = std::array::from_fn(|c| rows.iter().map(|r| r[c]).collect());
        let mut reflectors: [(Vec<f64>, f64); 3] = Default::default();
        let mut r = Matrix3::zeros();
        for k in 0..3 {
            let (done, rest) = cols.split_at_mut(k + 1);
            let x = &done[k][k..];
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            // v = x - alpha e1 with alpha = -sign(x0) |x|: no cancellation in v[0].
            let alpha = if x[0] >= 0.0 { -norm } else { norm };
            let mut v: Vec<f64> = x.to_vec();
            v[0] -= alpha;
            let vnorm2: f64 = v.iter().map(|a| a * a).sum();
            r[(k, k)] = alpha;
            if vnorm2 > 0.0 {
                for col in rest.iter_mut() {
                    apply_reflector(&v, vnorm2, &mut col[k..]);
                }
            }
            for (j, col) in rest.iter().enumerate() {
                r[(k, k + 1 + j)] = col[k];
            }
            reflectors[k] = if vnorm2 > 0.0 {
                (v, vnorm2)
            } else {
                (Vec::new(), 0.0)
            };
        }
        Some(ThinQr {
            rows: m,
            reflectors,
            r,
        })
    }

    /// Solves min |A x - b| for one right-hand side `b` of length m, overwriting `b` with Q^T b.
    /// Returns `None` when R is singular.
    pub fn solve_in_place(&self, b: &mut [f64]) -> Option<Vector3<f64>> {
        debug_assert_eq!(b.len(), self.rows);
        for (k, (v, vnorm2)) in self.reflectors.iter().enumerate() {
            if !v.is_empty() {
                apply_reflector(v, *vnorm2, &mut b[k..]);
            }
        }
        self.r
            .solve_upper_triangular(&Vector3::new(b[0], b[1], b[2]))
    }
}

/// y <- (I - 2 v v^T / v^T v) y
fn apply_reflector(v: &[f64], vnorm2: f64, y: &mut [f64]) {
    let dot: f64 = v.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
    let scale = 2.0 * dot / vnorm2;
    for (yi, vi) in y.iter_mut().zip(v) {
        *yi -= scale * vi;
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector, Vector3};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::solver::test_support::random_vector;

    #[test]
    fn householder_least_squares_matches_svd() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for m in [3usize, 4, 5, 12, 40] {
            for _ in 0..20 {
                let rows: Vec<Vector3<f64>> =
                    (0..m).map(|_| random_vector(&mut rng, 100.0)).collect();
                let b: Vec<f64> = (0..m).map(|_| rng.random_range(-50.0..50.0)).collect();
                let qr = ThinQr::new(&rows).expect("m >= 3");
                let mut rhs = b.clone();
                let x = qr.solve_in_place(&mut rhs).expect("full rank");
                let a = DMatrix::from_fn(m, 3, |i, j| rows[i][j]);
                // nalgebra's own Householder QR as the reference.
                let decomposition = a.clone().qr();
                let mut qtb = DVector::from_vec(b.clone());
                decomposition.q_tr_mul(&mut qtb);
                let reference = decomposition
                    .r()
                    .solve_upper_triangular(&qtb.rows(0, 3).into_owned())
                    .expect("full rank");
                // And the defining property: the residual is orthogonal to the columns of A.
                let residual = &a * DVector::from_column_slice(x.as_slice()) - DVector::from_vec(b);
                assert!(
                    (a.transpose() * residual).amax() < 1e-9,
                    "normal equations violated"
                );
                for i in 0..3 {
                    assert!(
                        (x[i] - reference[i]).abs() <= 1e-12 * (1.0 + reference[i].abs()),
                        "m={m}: {x} vs {reference}"
                    );
                }
            }
        }
    }

    #[test]
    fn householder_needs_three_rows_and_full_rank() {
        assert!(ThinQr::new(&[Vector3::x(), Vector3::y()]).is_none());
        let rank_two = [Vector3::x(), Vector3::y(), Vector3::x() + Vector3::y()];
        let qr = ThinQr::new(&rank_two).expect("three rows");
        assert!(qr.solve_in_place(&mut [1.0, 2.0, 3.0]).is_none());
    }
}
