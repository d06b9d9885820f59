//! The sections of the report page, each written onto the [`Page`].

use std::fmt::Write as _;

use base64::Engine as _;

use super::{HtmlInputs, Image, ImageContent, Page, Row, STYLE, StudySection, ValidationSection};
use super::{calibrated_cells, calibrated_heads, escape, start, symbol};
use crate::calibration::accuracy::iso9283_summary;
use crate::calibration::report::{AxisReport, RejectedReport, Report};
use crate::present::cells::{cell, joint_list_or_none, polar_cell, sigma_cell};
use crate::present::report_tables::{
    ALONE_DECIMALS, CALIBRATED_DECIMALS, DH_PARAMETERS, DhParameter, NOMINAL_DECIMALS,
    NOMINAL_TABLE_PARAMETERS, dh_lines,
};

impl Page {
    pub(super) fn head(&mut self, inputs: &HtmlInputs) {
        let report = inputs.report;
        let _ = write!(
            self.out,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\" />\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\" />\n\
             <meta name=\"generator\" content=\"axiscal {}\" />\n\
             <title>Calibration report: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
            escape(&report.axiscal_version),
            escape(&report.measurements)
        );
        let _ = writeln!(
            self.out,
            "<header>\n<h1>Joint axis calibration</h1>\n<p class=\"subtitle\">Method <b>{}</b>, \
             from the measurements in {}</p>\n<dl class=\"meta\">",
            escape(&report.method),
            escape(&report.measurements)
        );
        let mut meta = |name: &str, value: String| {
            let _ = writeln!(self.out, "<dt>{name}</dt><dd>{value}</dd>");
        };
        meta("Report", escape(inputs.report_name));
        if let Some(nominal) = &report.nominal {
            meta("Nominal model", escape(&nominal.model));
            meta(
                "Home configuration",
                format!(
                    "{} deg",
                    escape(
                        &nominal
                            .home_deg
                            .iter()
                            .map(|q| format!("{q}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                ),
            );
        }
        let noise = &report.options.noise;
        meta(
            "Camera noise",
            match (noise.model.as_str(), noise.sigma_mm) {
                ("isotropic", None) => {
                    "isotropic, sigma estimated from the fit's residuals".to_string()
                }
                ("isotropic", Some(s)) => format!("isotropic, sigma {s:.3} mm (given)"),
                (model, _) => match noise.rms_sigma_mm {
                    Some(s) => {
                        format!("{}, {s:.3} mm (RMS of its principal sigmas)", escape(model))
                    }
                    None => escape(model),
                },
            },
        );
        if let Some(v) = &inputs.validation {
            meta("Validation", escape(v.name));
        }
        if let Some(study) = &inputs.study {
            meta("Study", escape(&study.folder));
        }
        meta("axiscal", escape(&report.axiscal_version));
        self.out.push_str("</dl>\n</header>\n");
    }

    pub(super) fn cards(&mut self, inputs: &HtmlInputs) {
        let report = inputs.report;
        let rejected: usize = report.axes.iter().map(|a| a.rejected_poses.len()).sum();
        let used: usize = report.axes.iter().map(|a| a.poses.len()).sum();
        self.out.push_str("<div class=\"cards\">\n");
        let mut card = |warn: bool, label: &str, value: String| {
            let _ = writeln!(
                self.out,
                "<div class=\"card{}\"><div class=\"label\">{label}</div><div class=\"value\">{value}</div></div>",
                if warn { " warn" } else { "" }
            );
        };
        card(
            false,
            "Joints calibrated",
            joint_list_or_none(report.axes.iter().map(|a| a.joint)),
        );
        if !report.failed_joints.is_empty() {
            card(
                true,
                "Joints not calibrated",
                joint_list_or_none(report.failed_joints.iter().map(|f| f.joint)),
            );
        }
        card(
            rejected > 0,
            "Poses used / rejected",
            format!("{used} / {rejected}"),
        );
        if let Some(v) = &inputs.validation {
            let o = &v.validation.overall;
            card(
                false,
                "Validation RMS error",
                format!("{:.2} → {:.3} mm", o.nominal.rms_mm, o.calibrated.rms_mm),
            );
            card(false, "Improvement", format!("{:.1} ×", o.improvement));
        }
        self.out.push_str("</div>\n");
    }

    pub(super) fn dh_table(&mut self, report: &Report) {
        self.h2("dh", "Denavit-Hartenberg parameters");
        let lines = dh_lines(report);
        self.out
            .push_str("<div class=\"scroll\"><table>\n<thead>\n");
        match &report.nominal {
            Some(nominal) => {
                let _ = writeln!(
                    self.out,
                    "<tr class=\"group\"><th></th><th colspan=\"4\" class=\"nominal start\">nominal</th>\
                     <th colspan=\"8\" class=\"calibrated start\">calibrated ± 1 σ</th>\
                     <th colspan=\"4\" class=\"start\">difference (calibrated − nominal)</th></tr>"
                );
                let mut head = Row::new();
                head.th("", "joint");
                for (i, p) in NOMINAL_TABLE_PARAMETERS.iter().enumerate() {
                    head.th(start(i), format_args!("{} {}", symbol(p), p.unit));
                }
                calibrated_heads(&mut head, &NOMINAL_TABLE_PARAMETERS);
                for (i, p) in NOMINAL_TABLE_PARAMETERS.iter().enumerate() {
                    head.th(start(i), format_args!("Δ{} {}", symbol(p), p.unit));
                }
                self.row(&head);
                self.out.push_str("</thead>\n<tbody>\n");
                for line in &lines {
                    let mut row = Row::with_id(&format!("dh-joint-{}", line.joint()));
                    row.td("", line.joint());
                    for (i, p) in NOMINAL_TABLE_PARAMETERS.iter().enumerate() {
                        row.td(start(i), cell(line.nominal_value(p), NOMINAL_DECIMALS));
                    }
                    calibrated_cells(
                        &mut row,
                        line.calibrated,
                        &NOMINAL_TABLE_PARAMETERS,
                        CALIBRATED_DECIMALS,
                    );
                    for (i, p) in NOMINAL_TABLE_PARAMETERS.iter().enumerate() {
                        row.td(
                            start(i),
                            cell(line.difference_value(p), CALIBRATED_DECIMALS),
                        );
                    }
                    self.row(&row);
                }
                self.table_end(true);
                let _ = writeln!(
                    self.out,
                    "<p class=\"note\">Nominal from {}. * = not determined by the measured axes. \
                     θ is DH theta at the home configuration; its difference is the joint's \
                     zero offset.</p>",
                    escape(&nominal.model)
                );
            }
            None => {
                let all: Vec<&DhParameter> = DH_PARAMETERS.iter().collect();
                let mut head = Row::new();
                head.th("", "joint");
                calibrated_heads(&mut head, &all);
                self.row(&head);
                self.out.push_str("</thead>\n<tbody>\n");
                for line in &lines {
                    let mut row = Row::with_id(&format!("dh-joint-{}", line.joint()));
                    row.td("", line.joint());
                    calibrated_cells(&mut row, line.calibrated, &all, ALONE_DECIMALS);
                    self.row(&row);
                }
                self.table_end(true);
                self.out.push_str(
                    "<p class=\"note\">Solved without a nominal model (<code>solve --model</code> \
                     adds it). * = not determined by the measured axes.</p>\n",
                );
            }
        }
        let notes: Vec<String> = report
            .dh
            .iter()
            .flat_map(|row| {
                row.notes
                    .iter()
                    .map(move |n| format!("<li>joint {}: {}</li>", row.joint, escape(n)))
            })
            .collect();
        if !notes.is_empty() {
            let _ = writeln!(
                self.out,
                "<ul class=\"reasons note\">{}</ul>",
                notes.join("")
            );
        }
    }

    pub(super) fn image(&mut self, image: &Image) {
        self.out.push_str("<figure>\n");
        match &image.content {
            ImageContent::DrawnSvg(svg) => {
                let _ = writeln!(
                    self.out,
                    "<div role=\"img\" aria-label=\"{}\">{svg}</div>",
                    escape(&image.caption)
                );
            }
            ImageContent::Encoded { mime, bytes } => {
                let _ = writeln!(
                    self.out,
                    "<img alt=\"{}\" src=\"data:{mime};base64,{}\" />",
                    escape(&image.caption),
                    base64::engine::general_purpose::STANDARD.encode(bytes)
                );
            }
        }
        let _ = writeln!(
            self.out,
            "<figcaption>{}</figcaption>\n</figure>",
            escape(&image.caption)
        );
    }

    pub(super) fn axes(&mut self, report: &Report) {
        self.h2("axes", "Joint axes");
        let _ = writeln!(
            self.out,
            "<p>Each axis in the measurement frame: its unit direction and the point of it \
             nearest the frame's origin, with 1 σ uncertainties (the expected RMS angle \
             to the true direction, and the RMS miss of the point across the axis).</p>"
        );
        self.table_start(
            true,
            Some(&Row::head(&[
                ("", "joint"),
                ("text", "direction"),
                ("text", "point mm"),
                ("", "σ direction deg"),
                ("", "σ point mm"),
                ("", "noise σ mm"),
                ("", "gain"),
            ])),
        );
        for axis in &report.axes {
            let [dx, dy, dz] = axis.direction;
            let [px, py, pz] = axis.point;
            let gain = axis.gain.as_ref().map_or_else(
                || "–".to_string(),
                |g| {
                    format!(
                        "{:.5} ± {:.5}{}",
                        g.scale,
                        g.scale_std,
                        if g.significant { " (significant)" } else { "" }
                    )
                },
            );
            let fit = if axis.sigma_estimated == Some(true) {
                " (fit)"
            } else {
                ""
            };
            self.row(
                Row::new()
                    .td("", axis.joint)
                    .td("vector", format_args!("({dx:+.6}, {dy:+.6}, {dz:+.6})"))
                    .td("vector", format_args!("({px:.3}, {py:.3}, {pz:.3})"))
                    .td("", sigma_cell(axis.direction_std_deg, 4))
                    .td("", sigma_cell(axis.point_std_mm, 3))
                    .td("", format_args!("{}{fit}", sigma_cell(axis.sigma_mm, 3)))
                    .td("", gain),
            );
        }
        self.table_end(true);
        self.out.push_str(
            "<p class=\"note\">Noise σ is the camera noise per \
             coordinate and sample behind the uncertainties, (fit) where it was estimated from the \
             fit's residuals. Gain is the fitted over the commanded angle, ± 1 σ.</p>\n\
             <div class=\"joints\">\n",
        );
        for axis in &report.axes {
            self.axis_poses(axis);
        }
        self.out.push_str("</div>\n");
        for failed in &report.failed_joints {
            let _ = writeln!(
                self.out,
                "<h3 class=\"warn-text\">Joint {}: not calibrated</h3>\n<p>{}</p>\n<p class=\"note\">Hint: {}</p>",
                failed.joint,
                escape(&failed.reason),
                escape(&failed.hint)
            );
            self.rejections(&failed.rejected_poses);
        }
    }

    /// One joint's poses with their residuals, then its rejected poses and outliers.
    fn axis_poses(&mut self, axis: &AxisReport) {
        let _ = writeln!(
            self.out,
            "<section>\n<h3>Joint {}</h3>\n<p class=\"note\">{} poses used, {} rejected. {} markers in the \
             reference pose {}, marker cloud condition {:.1}, {}–{} samples per marker (spread \
             {:.3} mm RMS), inter-marker distance noise {:.3} mm.</p>",
            axis.joint,
            axis.poses.len(),
            axis.rejected_poses.len(),
            axis.reference_markers,
            axis.reference_pose,
            axis.marker_cloud_condition,
            axis.samples.min_per_marker,
            axis.samples.max_per_marker,
            axis.samples.rms_spread_mm,
            axis.distance_noise_mm
        );
        self.table_start(
            false,
            Some(&Row::head(&[
                ("", "pose"),
                ("", "angle deg"),
                ("", "commanded deg"),
                ("", "polar error"),
                ("", "RMS residual mm"),
                ("", "markers"),
            ])),
        );
        for pose in &axis.poses {
            self.row(
                Row::new()
                    .td("", pose.pose)
                    .td("", format_args!("{:.3}", pose.angle_deg))
                    .td("", cell(pose.commanded_deg, 3))
                    .td("", polar_cell(pose.polar_error))
                    .td("", format_args!("{:.4}", pose.rms_residual_mm))
                    .td("", pose.markers),
            );
        }
        self.table_end(false);
        self.rejections(&axis.rejected_poses);
        if !axis.outliers.is_empty() {
            let items: Vec<String> = axis
                .outliers
                .iter()
                .map(|o| {
                    format!(
                        "<li>pose {} marker {}: off by {:.3} mm (weight {:.2})</li>",
                        o.pose,
                        escape(&o.marker),
                        o.residual_mm,
                        o.weight
                    )
                })
                .collect();
            let _ = writeln!(
                self.out,
                "<p>Outliers:</p><ul class=\"reasons\">{}</ul>",
                items.join("")
            );
        }
        self.out.push_str("</section>\n");
    }

    fn rejections(&mut self, rejected: &[RejectedReport]) {
        if rejected.is_empty() {
            return;
        }
        let items: Vec<String> = rejected
            .iter()
            .map(|r| format!("<li>pose {}: {}</li>", r.pose, escape(&r.reason)))
            .collect();
        let _ = writeln!(
            self.out,
            "<p class=\"warn-text\">Rejected poses:</p><ul class=\"reasons\">{}</ul>",
            items.join("")
        );
    }

    pub(super) fn base_fit(&mut self, report: &Report) {
        self.h2("base", "Robot base in the measurement frame");
        let Some(nominal) = &report.nominal else {
            self.out
                .push_str("<p>Not fitted: the report was solved without a nominal model.</p>\n");
            return;
        };
        let Some(m) = nominal.base_to_measurement else {
            self.out.push_str(
                "<p>Not fitted: that takes at least two non-parallel measured axes.</p>\n",
            );
            return;
        };
        let _ = writeln!(
            self.out,
            "<p>The rigid transform from the robot base to the measurement frame that best lays \
             the nominal axes of {} on the measured ones (<code>base_to_measurement</code>: \
             rotation, then translation in mm).</p>",
            escape(&nominal.model)
        );
        self.table_start(false, None);
        for row in &m[..3] {
            self.row(
                Row::new()
                    .td("", format_args!("{:.6}", row[0]))
                    .td("", format_args!("{:.6}", row[1]))
                    .td("", format_args!("{:.6}", row[2]))
                    .td("start", format_args!("{:.3}", row[3])),
            );
        }
        self.table_end(false);
        self.out.push_str(
            "<p>How far each measured axis stays from its nominal one after the fit:</p>\n",
        );
        self.table_start(
            false,
            Some(&Row::head(&[
                ("", "joint"),
                ("", "angle deg"),
                ("", "distance mm"),
            ])),
        );
        for r in &nominal.base_fit_residuals {
            self.row(
                Row::new()
                    .td("", r.joint)
                    .td("", format_args!("{:.3}", r.angle_deg))
                    .td("", format_args!("{:.3}", r.distance_mm)),
            );
        }
        self.table_end(false);
    }

    pub(super) fn validation(&mut self, section: &ValidationSection) {
        let v = section.validation;
        let o = &v.overall;
        self.h2("validation", "Validation");
        let _ = writeln!(
            self.out,
            "<p>{} markers in {} poses of {}, predicted by the calibrated model (the measured axes \
             of joints {}) and by the nominal model ({} placed by the base fit), against where \
             they were measured.</p>",
            o.markers,
            v.poses.len(),
            escape(&v.validation),
            joint_list_or_none(v.calibrated_joints.iter().copied()),
            escape(&v.model)
        );
        if let Some(note) = &v.home_note {
            let _ = writeln!(self.out, "<p class=\"note\">{}</p>", escape(note));
        }
        if let Some(warning) = v.unknown_markers_warning() {
            let _ = writeln!(self.out, "<p class=\"note\">{}</p>", escape(&warning));
        }
        self.table_start(
            false,
            Some(&Row::head(&[
                ("text", "position error"),
                ("", "RMS mm"),
                ("", "mean mm"),
                ("", "p95 mm"),
                ("", "max mm"),
            ])),
        );
        for (name, s) in [("nominal", &o.nominal), ("calibrated", &o.calibrated)] {
            let mut row = Row::new();
            row.th(&format!("text {name}"), name);
            for value in [s.rms_mm, s.mean_mm, s.p95_mm, s.max_mm] {
                row.td("", format_args!("{value:.3}"));
            }
            self.row(&row);
        }
        self.table_end(false);
        let _ = writeln!(
            self.out,
            "<p>Improvement: <b>{:.1} ×</b> (nominal RMS / calibrated RMS). Expected \
             calibrated RMS from the report's covariances{}: {}.</p>",
            o.improvement,
            v.sigma_mm
                .map(|s| format!(" and {s:.3} mm noise"))
                .unwrap_or_default(),
            o.expected_rms_mm
                .map_or_else(|| "not known".to_string(), |e| format!("{e:.3} mm"))
        );
        if let Some([nominal, calibrated, rp]) = iso9283_summary(v) {
            let _ = writeln!(
                self.out,
                "<p>ISO 9283 over {} repeated poses (mean / max): AP nominal {:.3} / {:.3} mm, \
                 AP calibrated {:.3} / {:.3} mm, RP {:.3} / {:.3} mm.</p>",
                v.iso9283.len(),
                nominal.0,
                nominal.1,
                calibrated.0,
                calibrated.1,
                rp.0,
                rp.1
            );
        }
        if let Some(histogram) = &section.histogram {
            self.image(histogram);
        }
        self.out.push_str("<h3>Per pose</h3>\n");
        self.table_start(
            true,
            Some(&Row::head(&[
                ("", "pose"),
                ("", "markers"),
                ("start", "nominal RMS mm"),
                ("", "max mm"),
                ("start", "calibrated RMS mm"),
                ("", "max mm"),
                ("", "expected mm"),
                ("text start", "nominal axes for"),
            ])),
        );
        for p in &v.poses {
            let e = &p.errors;
            let nominal_axes = if p.nominal_joints.is_empty() {
                "–".to_string()
            } else {
                format!(
                    "joints {} (not calibrated)",
                    joint_list_or_none(p.nominal_joints.iter().copied())
                )
            };
            self.row(
                Row::new()
                    .td("", p.pose)
                    .td("", e.markers)
                    .td("start", format_args!("{:.3}", e.nominal.rms_mm))
                    .td("", format_args!("{:.3}", e.nominal.max_mm))
                    .td("start", format_args!("{:.3}", e.calibrated.rms_mm))
                    .td("", format_args!("{:.3}", e.calibrated.max_mm))
                    .td("", cell(e.expected_rms_mm, 3))
                    .td("text start", nominal_axes),
            );
        }
        self.table_end(true);
    }

    pub(super) fn study(&mut self, study: &StudySection) {
        self.h2("study", "Study");
        let _ = writeln!(
            self.out,
            "<p>The Monte Carlo study in {}: every estimator's RMS axis errors as one factor of \
             the paper's experiment changes.</p>\n<pre>{}</pre>",
            escape(&study.folder),
            escape(study.findings.trim_end())
        );
        for plot in &study.plots {
            self.image(plot);
        }
    }
}
