//! Polar decomposition Q = O U of a 3 x 3 matrix by Higham's scaled Newton iteration (1986).
//!
//! The paper uses O, the orthogonal factor, as the filtered rotation, and U = I + E as the
//! estimate of what the filter removed.

use nalgebra::Matrix3;

use crate::limits::MAX_POLAR_ITERATIONS;

/// Stop when successive iterates differ by at most this, relative to the iterate.
const RELATIVE_TOLERANCE: f64 = 1e-15;
/// Below this update size the next step is the last useful one: Newton converges quadratically.
const QUADRATIC_REGIME: f64 = 1e-9;
/// Below this update size scaling only disturbs the quadratic convergence (Higham's advice).
const UNSCALED_REGIME: f64 = 1e-2;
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

/// Why a matrix has no polar decomposition here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolarFailure {
    /// Singular or not finite.
    Singular,
    /// Newton still moving after this many iterations ([`MAX_POLAR_ITERATIONS`]): only a
    /// matrix singular to rounding gets there.
    NotConverged { iterations: usize },
}

/// The polar decomposition of a nonsingular matrix.
pub fn polar_decomposition(q: &Matrix3<f64>) -> Result<Polar, PolarFailure> {
    polar_decomposition_within(q, MAX_POLAR_ITERATIONS)
}

/// [`polar_decomposition`] in at most `max_iterations` Newton steps.
fn polar_decomposition_within(
    q: &Matrix3<f64>,
    max_iterations: usize,
) -> Result<Polar, PolarFailure> {
    if !q.iter().all(|v| v.is_finite()) {
        return Err(PolarFailure::Singular);
    }
    let mut x = *q;
    let mut scaled = true;
    let mut iterations = 0;
    let mut previous_update = f64::INFINITY;
    loop {
        if iterations == max_iterations {
            return Err(PolarFailure::NotConverged { iterations });
        }
        let inverse = x.try_inverse().ok_or(PolarFailure::Singular)?;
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
    Ok(Polar {
        orthogonal: x,
        symmetric: (u + u.transpose()) * 0.5,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3, Vector3};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::solver::test_support::{random_matrix, random_rotation};

    #[test]
    fn higham_polar_factor_agrees_with_svd_to_1e14() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut worst: f64 = 0.0;
        let mut most_iterations = 0;
        for trial in 0..500 {
            let mut q = random_matrix(&mut rng);
            if trial % 5 == 0 {
                // Near-orthogonal, like the paper's least-squares estimates.
                q = random_rotation(&mut rng).into_inner() + random_matrix(&mut rng) * 1e-3;
            }
            let polar = polar_decomposition(&q).expect("nonsingular");
            let svd = q.svd(true, true);
            let reference = svd.u.expect("u") * svd.v_t.expect("v_t");
            worst = worst.max((polar.orthogonal - reference).abs().max());
            most_iterations = most_iterations.max(polar.iterations);
            // Q = O U with U symmetric positive definite.
            assert!((polar.orthogonal * polar.symmetric - q).abs().max() < 1e-12);
            assert!(polar.symmetric.symmetric_eigenvalues().min() > 0.0);
            assert!(
                (polar.orthogonal.transpose() * polar.orthogonal - Matrix3::identity())
                    .abs()
                    .max()
                    < 1e-14
            );
        }
        assert!(
            worst < 1e-14,
            "largest deviation from the SVD polar factor: {worst:e}"
        );
        assert!(most_iterations <= 10, "{most_iterations} iterations");
    }

    #[test]
    fn higham_converges_fast_on_ill_conditioned_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for exponent in [4, 8, 12, 15] {
            let u = random_rotation(&mut rng).into_inner();
            let v = random_rotation(&mut rng).into_inner();
            let s = Matrix3::from_diagonal(&Vector3::new(1.0, 0.5, 10f64.powi(-exponent)));
            let polar = polar_decomposition(&(u * s * v)).expect("nonsingular");
            assert!(
                polar.iterations <= 12,
                "cond 1e{exponent}: {} iterations",
                polar.iterations
            );
            assert!((polar.orthogonal - u * v).abs().max() < 1e-10);
        }
    }

    #[test]
    fn polar_of_a_rotation_is_itself_with_zero_error() {
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        let r = random_rotation(&mut rng).into_inner();
        let polar = polar_decomposition(&r).expect("nonsingular");
        assert!((polar.orthogonal - r).abs().max() < 1e-15);
        assert!(polar.max_error() < 1e-15);
        assert!(polar.is_rotation());
        // A reflection is orthogonal too, but not a rotation.
        let mirror = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)) * r;
        assert!(
            !polar_decomposition(&mirror)
                .expect("nonsingular")
                .is_rotation()
        );
        assert_eq!(
            polar_decomposition(&Matrix3::zeros()),
            Err(PolarFailure::Singular)
        );
        assert_eq!(
            polar_decomposition(&Matrix3::from_element(f64::NAN)),
            Err(PolarFailure::Singular)
        );
    }

    #[test]
    fn newton_still_moving_at_its_bound_is_not_converged() {
        // A scaled rotation needs a few steps: bounded to one, it has not converged.
        let q = Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner() * 3.0
            + Matrix3::from_element(0.4);
        assert_eq!(
            polar_decomposition_within(&q, 1),
            Err(PolarFailure::NotConverged { iterations: 1 })
        );
        assert!(polar_decomposition_within(&q, MAX_POLAR_ITERATIONS).is_ok());
    }

    #[test]
    fn polar_error_of_a_scaled_rotation_is_the_scale() {
        // Q = 1.02 R: O = R, U = 1.02 I, E = 0.02 I.
        let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner();
        let polar = polar_decomposition(&(r * 1.02)).expect("nonsingular");
        assert!((polar.max_error() - 0.02).abs() < 1e-14);
    }
}
