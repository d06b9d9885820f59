//! What the panels show, and what their controls change: [`show`] lays out one pass of
//! egui over the viewer's state.

use std::time::SystemTime;

use egui::{Color32, RichText, Ui};

use crate::Choice;
use crate::calibration::report::{DhReport, Report};
use crate::figure::EXAGGERATION;
use crate::figure::scene::Layer;
use crate::figure::sources::Sources;
use crate::figure::style::ALERT;
use crate::viewer::controls::{FileState, HELP, ViewState};

/// How wide the side panel starts, in points.
const PANEL_WIDTH: f32 = 360.0;
/// The narrowest the side panel is dragged to, in points: its sliders stay usable.
const PANEL_MIN_WIDTH: f32 = 240.0;
/// The widest the side panel gets, as a share of the window: the figure keeps the rest (at
/// 1280 x 720, at least 832 pixels), and tables wider than the panel scroll sideways.
const PANEL_MAX_SHARE: f32 = 0.35;

/// Everything the panels show and change.
pub struct PanelView<'a> {
    pub state: &'a mut ViewState,
    pub sources: &'a Sources,
    pub files: &'a FileState,
}

/// A linear RGB style colour as egui's (sRGB) colour.
fn colour(linear: glam::Vec3) -> Color32 {
    egui::Rgba::from_rgb(linear.x, linear.y, linear.z).into()
}

/// The time of day (UTC) of `time`, hh:mm:ss.
fn clock(time: SystemTime) -> String {
    let seconds = time
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
        % 86_400;
    format!(
        "{:02}:{:02}:{:02} UTC",
        seconds / 3600,
        seconds / 60 % 60,
        seconds % 60
    )
}

/// `value` with `decimals`, "-" where there is none.
fn number(value: Option<f64>, decimals: usize) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.decimals$}"))
}

/// `value` +- `sigma`, as the report gives them.
fn with_sigma(value: Option<f64>, sigma: Option<f64>, decimals: usize) -> String {
    match (value, sigma) {
        (Some(v), Some(s)) => format!("{v:.decimals$} ±{s:.decimals$}"),
        (v, _) => number(v, decimals),
    }
}

/// The panels' content: the side panel when shown, the help window when asked for, and a
/// failed reload even with the panels hidden. Returns where the side panel is.
pub fn show(ui: &mut Ui, view: &mut PanelView) -> Option<egui::Rect> {
    let ctx = ui.ctx().clone();
    if view.state.help {
        egui::Window::new("Keys")
            .collapsible(false)
            .resizable(false)
            .default_pos([16.0, 16.0])
            .show(&ctx, |ui| {
                for line in HELP {
                    ui.label(*line);
                }
            });
    }
    if !view.state.panels {
        if let Some(error) = &view.files.error {
            egui::Window::new("Reload failed")
                .collapsible(false)
                .anchor(egui::Align2::RIGHT_TOP, [-16.0, 16.0])
                .show(&ctx, |ui| reload_error(ui, error));
        }
        return None;
    }
    let widest = (ctx.content_rect().width() * PANEL_MAX_SHARE).max(PANEL_MIN_WIDTH);
    let panel = egui::Panel::right("axiscal panels")
        .resizable(true)
        .default_size(PANEL_WIDTH)
        .size_range(PANEL_MIN_WIDTH..=widest)
        .show(ui, |ui| {
            egui::ScrollArea::both().show(ui, |ui| side_panel(ui, view));
        });
    Some(panel.response.rect)
}

fn reload_error(ui: &mut Ui, error: &str) {
    ui.colored_label(
        colour(ALERT),
        "reload failed (the last good files are shown):",
    );
    ui.colored_label(colour(ALERT), error);
}

fn side_panel(ui: &mut Ui, view: &mut PanelView) {
    let sources = view.sources;
    let report = sources.report.as_ref();
    ui.heading(match (&sources.report_path, report) {
        (Some(path), Some(report)) => format!(
            "{} ({})",
            path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into_owned()
            ),
            report.method
        ),
        _ => format!("{} (no report)", sources.model.urdf.name),
    });
    egui::CollapsingHeader::new("Files")
        .default_open(true)
        .show(ui, |ui| files(ui, sources, view.files));
    egui::CollapsingHeader::new("View")
        .default_open(true)
        .show(ui, |ui| layers_and_exaggeration(ui, view.state));
    egui::CollapsingHeader::new("Joints")
        .default_open(true)
        .show(ui, |ui| joints(ui, view.state, sources));
    if let Some(report) = report {
        let joint = view.state.joint as u32 + 1;
        egui::CollapsingHeader::new(format!("Selected joint J{joint}"))
            .default_open(true)
            .show(ui, |ui| selected_joint(ui, report, joint));
        egui::CollapsingHeader::new("DH table: nominal and calibrated (±1 sigma)")
            .default_open(true)
            .show(ui, |ui| dh_table(ui, report, joint));
        egui::CollapsingHeader::new("Residuals per joint")
            .default_open(true)
            .show(ui, |ui| residuals(ui, report, view.state));
    }
}

fn files(ui: &mut Ui, sources: &Sources, files: &FileState) {
    let mut row = |what: &str, path: Option<&std::path::Path>| {
        ui.label(format!(
            "{what}: {}",
            path.map_or_else(|| "-".to_string(), |p| p.display().to_string())
        ));
    };
    row("report", sources.report_path.as_deref());
    row("measurements", sources.measurements_path.as_deref());
    row("validation", sources.validation_path.as_deref());
    if sources.model.source.is_file() {
        row("model", Some(&sources.model.source));
    } else {
        ui.label(format!("model: {} (bundled)", sources.model.urdf.name));
    }
    ui.label(format!(
        "loaded at {}{}; watched twice a second",
        clock(files.loaded_at),
        match files.reloads {
            0 => String::new(),
            1 => ", reloaded once".to_string(),
            n => format!(", reloaded {n} times"),
        }
    ));
    if let Some(error) = &files.error {
        reload_error(ui, error);
    }
}

fn layers_and_exaggeration(ui: &mut Ui, state: &mut ViewState) {
    egui::Grid::new("layers").num_columns(2).show(ui, |ui| {
        for (i, layer) in Layer::ALL.into_iter().enumerate() {
            let mut shown = state.layers.contains(&layer);
            if ui
                .checkbox(&mut shown, layer.name())
                .on_hover_text(layer.description())
                .changed()
            {
                if shown {
                    state.layers.push(layer);
                } else {
                    state.layers.retain(|l| *l != layer);
                }
            }
            if i % 2 == 1 {
                ui.end_row();
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("deviations x");
        ui.add(
            egui::Slider::new(
                &mut state.exaggerate,
                *EXAGGERATION.start()..=*EXAGGERATION.end(),
            )
            .logarithmic(true),
        );
    });
    ui.label(match state.pose {
        Some(p) => format!("markers of pose {p} only (. and , step)"),
        None => "markers of all poses (. and , step through them)".to_string(),
    });
}

fn joints(ui: &mut Ui, state: &mut ViewState, sources: &Sources) {
    let names = sources.model.chain.joints();
    egui::Grid::new("joints").num_columns(2).show(ui, |ui| {
        for (i, q) in state.q_deg.iter_mut().enumerate() {
            let name = names.get(i).map_or("", |j| j.name.as_str());
            if ui
                .selectable_label(state.joint == i, format!("J{}", i + 1))
                .on_hover_text(name)
                .clicked()
            {
                state.joint = i;
            }
            ui.add(egui::Slider::new(q, -180.0..=180.0).suffix(" deg"));
            ui.end_row();
        }
    });
    if ui
        .add_enabled(
            state.q_deg != state.home_deg,
            egui::Button::new("back to the measured pose"),
        )
        .clicked()
    {
        state.q_deg = state.home_deg.clone();
    }
}

fn selected_joint(ui: &mut Ui, report: &Report, joint: u32) {
    if let Some(failed) = report.failed_joints.iter().find(|f| f.joint == joint) {
        ui.colored_label(colour(ALERT), format!("not calibrated: {}", failed.reason));
        ui.label(failed.hint.as_str());
        rejected(ui, &failed.rejected_poses);
        return;
    }
    let Some(axis) = report.axes.iter().find(|a| a.joint == joint) else {
        ui.label("not measured");
        return;
    };
    let [dx, dy, dz] = axis.direction;
    let [px, py, pz] = axis.point;
    ui.label(format!(
        "direction ({dx:.5}, {dy:.5}, {dz:.5}){}",
        axis.direction_std_deg
            .map_or_else(String::new, |s| format!(" ±{s:.4} deg"))
    ));
    ui.label(format!(
        "point ({px:.2}, {py:.2}, {pz:.2}) mm{}",
        axis.point_std_mm
            .map_or_else(String::new, |s| format!(" ±{s:.3} mm"))
    ));
    ui.label(format!(
        "noise sigma {} mm{}; {} outliers",
        number(axis.sigma_mm, 3),
        if axis.sigma_estimated == Some(true) {
            " (estimated)"
        } else {
            ""
        },
        axis.outliers.len()
    ));
    egui::Grid::new("poses").striped(true).show(ui, |ui| {
        for title in ["pose", "angle deg", "polar error", "RMS mm", "markers"] {
            ui.strong(title);
        }
        ui.end_row();
        for pose in &axis.poses {
            ui.label(pose.pose.to_string());
            ui.label(format!("{:.3}", pose.angle_deg));
            ui.label(number(pose.polar_error, 5));
            ui.label(format!("{:.3}", pose.rms_residual_mm));
            ui.label(pose.markers.to_string());
            ui.end_row();
        }
    });
    rejected(ui, &axis.rejected_poses);
}

fn rejected(ui: &mut Ui, poses: &[crate::calibration::report::RejectedReport]) {
    if poses.is_empty() {
        ui.label("no pose rejected");
    }
    for pose in poses {
        ui.colored_label(
            colour(ALERT),
            format!("pose {} rejected: {}", pose.pose, pose.reason),
        );
    }
}

fn dh_table(ui: &mut Ui, report: &Report, selected: u32) {
    let nominal = report.nominal.as_ref().map_or(&[][..], |n| &n.dh[..]);
    egui::Grid::new("dh").striped(true).show(ui, |ui| {
        for title in ["", "a mm", "b mm", "alpha deg", "theta deg"] {
            ui.strong(title);
        }
        ui.end_row();
        let row = |ui: &mut Ui, label: RichText, dh: &DhReport, sigmas: bool| {
            ui.label(label);
            let s = |sigma: Option<f64>| sigma.filter(|_| sigmas);
            ui.label(with_sigma(dh.a_mm, s(dh.a_std_mm), 2));
            ui.label(with_sigma(dh.b_mm, s(dh.b_std_mm), 2));
            ui.label(with_sigma(dh.alpha_deg, s(dh.alpha_std_deg), 3));
            ui.label(with_sigma(dh.theta_deg, s(dh.theta_std_deg), 3));
            ui.end_row();
        };
        for dh in &report.dh {
            let name = RichText::new(format!("J{}", dh.joint));
            let name = if dh.joint == selected {
                name.strong()
            } else {
                name
            };
            if let Some(n) = nominal.iter().find(|n| n.joint == dh.joint) {
                row(ui, name.clone().weak(), n, false);
                row(ui, RichText::new("  calibrated"), dh, true);
            } else {
                row(ui, name, dh, true);
            }
        }
    });
    if nominal.is_empty() {
        ui.label("no nominal table: the report was solved without --model");
    }
}

fn residuals(ui: &mut Ui, report: &Report, state: &mut ViewState) {
    egui::Grid::new("residuals").striped(true).show(ui, |ui| {
        for title in ["joint", "poses", "rejected", "worst RMS mm", "outliers"] {
            ui.strong(title);
        }
        ui.end_row();
        for axis in &report.axes {
            let index = (axis.joint as usize).checked_sub(1);
            if ui
                .selectable_label(index == Some(state.joint), format!("J{}", axis.joint))
                .clicked()
            {
                state.select(axis.joint);
            }
            ui.label(axis.poses.len().to_string());
            ui.label(axis.rejected_poses.len().to_string());
            let worst = axis
                .poses
                .iter()
                .map(|p| p.rms_residual_mm)
                .fold(0.0, f64::max);
            ui.label(format!("{worst:.3}"));
            ui.label(axis.outliers.len().to_string());
            ui.end_row();
        }
        for failed in &report.failed_joints {
            ui.label(format!("J{}", failed.joint));
            ui.colored_label(colour(ALERT), "failed");
            ui.label(failed.rejected_poses.len().to_string());
            ui.end_row();
        }
    });
}
