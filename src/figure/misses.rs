//! The validation layer: every validation marker where it was measured (a small sphere), and
//! where the calibrated and the nominal model put it as short rods from there, drawn
//! `exaggerate` times their length so that millimetres show at the scale of the arm. The
//! predictions come computed in the validation; this only places them.

use glam::{Mat4, Quat, Vec3};
use nalgebra::{Isometry3, Point3, Vector3};

use super::scene::{Geometry, Layer, LegendEntry, Primitive, Scene, Shading, along};
use super::style::{CALIBRATED, ERROR_RADIUS_M, MARKER_RADIUS_M, NOMINAL, VALIDATION_MARKER};
use super::units::mm_to_m;
use crate::calibration::accuracy::Validation;

/// The markers of `validation` (measurement frame) and both models' misses, in the robot
/// base frame.
pub fn add_misses(
    scene: &mut Scene,
    validation: &Validation,
    measurement_to_base: &Isometry3<f64>,
    exaggerate: f64,
) {
    let place = |p: &Vector3<f64>| mm_to_m(&(measurement_to_base * Point3::from(*p)).coords);
    for m in &validation.markers {
        let measured = Vector3::from(m.measured);
        let at = place(&measured);
        scene.add(
            Geometry::Primitive(Primitive::SmallSphere),
            Mat4::from_scale_rotation_translation(Vec3::splat(MARKER_RADIUS_M), Quat::IDENTITY, at),
            VALIDATION_MARKER,
            Shading::Lit,
            Layer::Errors,
        );
        for (predicted, colour) in [(m.nominal, NOMINAL), (m.calibrated, CALIBRATED)] {
            let miss = (Vector3::from(predicted) - measured) * exaggerate;
            if miss.norm() > 0.0 {
                scene.add(
                    Geometry::Primitive(Primitive::Rod),
                    along(at, place(&(measured + miss)), ERROR_RADIUS_M, true),
                    colour,
                    Shading::Flat,
                    Layer::Errors,
                );
            }
        }
    }
    let scale = if exaggerate == 1.0 {
        String::new()
    } else {
        format!(", x {exaggerate}")
    };
    for (colour, text) in [
        (
            VALIDATION_MARKER,
            "validation markers, measured".to_string(),
        ),
        (NOMINAL, format!("to the nominal prediction{scale}")),
        (CALIBRATED, format!("to the calibrated prediction{scale}")),
    ] {
        scene.legend.push(LegendEntry {
            colour,
            text,
            layer: Layer::Errors,
        });
    }
}
