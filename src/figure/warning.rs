//! What a figure could not draw, said once per thing; the figure is drawn without it.

use super::meshes::MeshError;
use super::scene::Layer;

/// Something a figure could not draw; it is drawn without it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Warning {
    #[error(
        "link '{link}': mesh '{filename}' not drawn ({reason}); a 50 mm placeholder box stands in"
    )]
    MeshNotDrawn {
        link: String,
        filename: String,
        reason: MeshError,
    },
    #[error(
        "link '{link}': mesh '{filename}': {empty} of its {parts} parts have no triangles and are not drawn"
    )]
    MeshPartsEmpty {
        link: String,
        filename: String,
        empty: usize,
        parts: usize,
    },
    #[error(
        "link '{link}': mesh '{filename}': its binary STL header claims {claimed} triangles but the file holds {held}; \
         the {held} are drawn (is the file truncated or damaged? export it again)"
    )]
    StlCountMismatch {
        link: String,
        filename: String,
        claimed: u32,
        held: u64,
    },
    #[error(
        "link '{link}': mesh '{filename}': its material file was not read ({reason}); the mesh is drawn without it"
    )]
    MeshMaterialNotRead {
        link: String,
        filename: String,
        reason: String,
    },
    #[error(
        "link '{link}': its visual spans {size_m:.3e} m and leaves the {reach_m:.0} m box around the robot's links: \
         the figure is framed without it (is its mesh scale right?)"
    )]
    VisualOutlier {
        link: String,
        size_m: f32,
        reach_m: f32,
    },
    #[error(
        "the report of {measurements} has no base_to_measurement (it was solved without the nominal model): its axes and markers are not drawn"
    )]
    NoBaseFit { measurements: String },
    #[error("the ghost of the calibrated robot is not drawn: {reason}")]
    GhostNotDrawn { reason: String },
}

impl Warning {
    /// The one layer a warning is about, if it is about one: it matters only where that layer
    /// is shown (the ghost, hidden by default, must not warn a figure without it).
    pub fn layer(&self) -> Option<Layer> {
        match self {
            Warning::GhostNotDrawn { .. } => Some(Layer::Ghost),
            _ => None,
        }
    }
}
