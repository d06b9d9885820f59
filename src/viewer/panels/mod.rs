//! The viewer's panels, in egui: the calibration's numbers (the DH table nominal against
//! calibrated with sigmas, each joint's residuals and rejected poses, the selected joint's
//! axis), the layers, the exaggeration and every joint's angle as controls, and the files'
//! reload state. egui 0.38 is the release on wgpu 30 and winit 0.30, so the panels are drawn
//! by egui-wgpu on the renderer's own device, into the window's frame after the scene
//! ([`Overlay`](crate::render::window::Overlay)); captures of the scene leave them out. [`content`] is the panels'
//! content; [`paint`] runs egui and paints it.

mod content;
mod paint;

pub use content::PanelView;
pub use paint::Panels;
