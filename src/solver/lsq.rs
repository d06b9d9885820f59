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
