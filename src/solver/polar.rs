//! Polar decomposition Q = O U of a 3 x 3 matrix by Higham's scaled Newton iteration (1986).
//!
//! The paper uses O, the orthogonal factor, as the filtered rotation, and U = I + E as the
//! estimate of what the filter removed.

use nalgebra::Matrix3;

/// Stop when successive iterates differ by at most this, relative to the iterate.
const RELATIVE_TOLERANCE: f64 = 1e-15;
/// Below this update size the next step is the last useful one: Newton converges quadratically.
const QUADRATIC_REGIME: f64 = 1e-9;
/// Below this update size scaling only disturbs the quadratic convergence (Higham's advice).
const UNSCALED_REGIME: f64 = 1e-2;
/// A safety net; any 3 x 3 of condition below 1e16 converges in about 10 iterations.
const MAX_ITERATIONS: usize = 100;

/// The factors of Q = O U.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polar {
    /// The orthogonal factor: the nearest orthogonal matrix to Q in the Frobenius norm.
    pub orthogonal: Matrix3<f64>,
    /// The symmetric positive definite factor U = O^T Q.
    pub symmetric: Matrix3<f64>,
    /// Newton iterations used.
    pub iterations: usize,
}

impl Polar {
    /// E = U - I, the paper's estimate of the error filtered out.
    pub fn error_matrix(&self) -> Matrix3<f64> {
        self.symmetric - Matrix3::identity()
    }

    /// The largest entry of |E|: the paper accepts a pose when this is below 1%.
    pub fn max_error(&self) -> f64 {
        self.error_matrix().abs().max()
    }

    /// Whether O is a proper rotation (det +1) rather than a reflection.
    pub fn is_rotation(&self) -> bool {
        self.orthogonal.determinant() > 0.0
    }
}

/// The polar decomposition of a nonsingular matrix; `None` when `q` is singular or not finite.
pub fn polar_decomposition(q: &Matrix3<f64>) -> Option<Polar> {
    if !q.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut x = *q;
    let mut scaled = true;
    let mut iterations = 0;
    let mut previous_update = f64::INFINITY;
    while iterations < MAX_ITERATIONS {
        let inverse = x.try_inverse()?;
        let gamma = if scaled {
            (inverse.norm() / x.norm()).sqrt()
        } else {
            1.0
        };
        let next = (x * gamma + inverse.transpose() / gamma) * 0.5;
        let update = (next - x).norm();
        x = next;
        iterations += 1;
        if update <= RELATIVE_TOLERANCE * x.norm() || previous_update <= QUADRATIC_REGIME {
            break;
        }
        if update <= UNSCALED_REGIME {
            scaled = false;
        }
        previous_update = update;
    }
    let u = x.transpose() * q;
    Some(Polar {
        orthogonal: x,
        symmetric: (u + u.transpose()) * 0.5,
        iterations,
    })
}
