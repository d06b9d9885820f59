//! Random clouds, matrices and rotations for the solver's unit tests.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

pub fn random_vector(rng: &mut ChaCha8Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ) * scale
}

/// `count` random points within `scale` of the origin, centred on their centroid.
pub fn random_centred_cloud(rng: &mut ChaCha8Rng, count: usize, scale: f64) -> Vec<Vector3<f64>> {
    let points: Vec<Vector3<f64>> = (0..count).map(|_| random_vector(rng, scale)).collect();
    super::checks::centred(&points).1
}

pub fn random_matrix(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    Matrix3::from_fn(|_, _| rng.random_range(-1.0..1.0))
}

pub fn random_rotation(rng: &mut ChaCha8Rng) -> Rotation3<f64> {
    let axis = Unit::new_normalize(random_vector(rng, 1.0));
    Rotation3::from_axis_angle(&axis, rng.random_range(-3.1..3.1))
}
