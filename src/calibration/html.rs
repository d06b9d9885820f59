//! The report as one self-contained HTML page, for people and for the lab's records: the DH
//! table nominal, calibrated and their difference with sigmas, every joint's poses, residuals
//! and rejections, the base fit, and where given the validation, a study and figures.
//!
//! Everything is in the one file: the style sheet, the plots (inline SVG where axiscal drew
//! them in this process, data URIs otherwise) and the figures (PNG data URIs). It fetches
//! nothing, runs no script, and prints on paper as it shows on screen. Every text that comes
//! from an input (file names, joint and marker names, reasons) is escaped. The page is also
//! well-formed XML (void elements closed, characters instead of named entities), so that a
//! test can parse it whole.

use std::fmt::Write as _;
use std::path::Path;

use base64::Engine as _;

use super::report::{AxisReport, Report};
use super::text::{
    ALONE_DECIMALS, CALIBRATED_DECIMALS, DH_PARAMETERS, DhParameter, NOMINAL_DECIMALS,
    NOMINAL_TABLE_PARAMETERS, cell, dh_lines, polar_cell,
};
use super::validation::{Validation, iso9283_summary};
use crate::io::InputError;
use crate::io::lines::{MAX_FILE_BYTES, Shape, read_shaped};

/// A picture in the report.
pub struct Image {
    /// What it shows, printed under it.
    pub caption: String,
    pub content: ImageContent,
}

/// How a picture is embedded.
pub enum ImageContent {
    /// An SVG that axiscal drew in this process (plotters escapes its text), put inline so
    /// that its text can be found and selected. Never a file's content: an inline SVG may run
    /// script, so files are embedded as [`ImageContent::Encoded`].
    DrawnSvg(String),
    /// An image file's bytes (`mime` is `image/png` or `image/svg+xml`), as a data URI of an
    /// `<img>`, which shows it without running anything in it.
    Encoded { mime: &'static str, bytes: Vec<u8> },
}

impl Image {
    /// The validation's error histogram (`experiment::plots::error_histograms`' SVG).
    pub fn validation_histogram(svg: String) -> Image {
        Image {
            caption: "Position errors of the nominal and the calibrated model at every \
                      validation marker (log scale)"
                .to_string(),
            content: ImageContent::DrawnSvg(svg),
        }
    }

    /// A figure file (PNG or SVG, told by its content) to embed, captioned with its name.
    /// The kind is told from the file's first bytes, so that anything else (`/dev/zero`) is
    /// refused before the rest is read.
    pub fn from_file(path: &Path) -> Result<Image, InputError> {
        let mut mime = "";
        let bytes = read_shaped(path, "figure", MAX_FILE_BYTES, |head| {
            let text = String::from_utf8_lossy(&head[..head.len().min(256)]);
            let text = text.trim_start();
            mime = if head.starts_with(b"\x89PNG\r\n\x1a\n") {
                "image/png"
            } else if text.starts_with("<svg") || text.starts_with("<?xml") {
                "image/svg+xml"
            } else {
                return Err(InputError::new(
                    path,
                    "not a PNG or SVG image",
                    "pass a figure that `axiscal render -o FIG.png` wrote",
                ));
            };
            Ok(Shape::Binary)
        })?;
        Ok(Image {
            caption: path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            ),
            content: ImageContent::Encoded { mime, bytes },
        })
    }
}

/// A study's results for the report: what it found, as text, and its plots.
pub struct StudySection {
    /// The study's folder, as the user named it.
    pub folder: String,
    pub findings: String,
    pub plots: Vec<Image>,
}

/// Everything a report page shows besides the report itself.
pub struct HtmlInputs<'a> {
    pub report: &'a Report,
    /// The report's file, as the user named it.
    pub report_name: &'a str,
    /// A validation of this report (`validate -o`), its file's name, and its error histogram.
    pub validation: Option<ValidationSection<'a>>,
    pub study: Option<StudySection>,
    /// Figures of the robot (`render`, `demo`), shown after the DH table.
    pub figures: Vec<Image>,
}

/// A validation for the report page.
pub struct ValidationSection<'a> {
    pub validation: &'a Validation,
    pub name: &'a str,
    /// The histogram of both models' errors, where the plots are built in.
    pub histogram: Option<Image>,
}

/// Text as HTML: `&`, `<`, `>`, `"` and `'` escaped, so that it is text in an element or an
/// attribute whatever it holds.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The page's style: system fonts only (nothing to fetch), numbers in tabular figures, and a
/// print layout without the screen's margins that keeps tables and figures whole.
const STYLE: &str = r#"
:root { --nominal: #4d0a8c; --calibrated: #f24705; --ink: #1d2330; --muted: #5f6878;
        --line: #dde2ea; --band: #f4f6f9; --warn: #9a3412; --warn-band: #fff4ed; }
* { box-sizing: border-box; }
body { margin: 0 auto; max-width: 1180px; padding: 28px 36px 56px; color: var(--ink);
       font: 15px/1.45 system-ui, "Segoe UI", "DejaVu Sans", Helvetica, Arial, sans-serif;
       background: #fff; }
header { border-bottom: 3px solid var(--calibrated); padding-bottom: 14px; margin-bottom: 18px; }
h1 { font-size: 27px; margin: 0 0 4px; letter-spacing: -0.01em; }
h2 { font-size: 20px; margin: 38px 0 10px; padding-bottom: 5px; border-bottom: 1px solid var(--line); }
h3 { font-size: 16px; margin: 24px 0 6px; }
p { margin: 6px 0 10px; max-width: 72em; }
.subtitle { color: var(--muted); margin: 0; }
dl.meta { display: grid; grid-template-columns: max-content 1fr; gap: 2px 18px; margin: 12px 0 0; }
dl.meta dt { color: var(--muted); }
dl.meta dd { margin: 0; overflow-wrap: anywhere; }
.cards { display: flex; flex-wrap: wrap; gap: 12px; margin: 18px 0 6px; }
.card { flex: 1 1 200px; border: 1px solid var(--line); border-radius: 8px; padding: 10px 14px;
        background: var(--band); }
.card .label { color: var(--muted); font-size: 13px; }
.card .value { font-size: 21px; font-weight: 600; font-variant-numeric: tabular-nums; }
.card.warn { background: var(--warn-band); border-color: #f3c7ab; }
.card.warn .value { color: var(--warn); }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; margin: 8px 0 14px; font-variant-numeric: tabular-nums; }
th, td { padding: 4px 9px; text-align: right; white-space: nowrap; border-bottom: 1px solid var(--line); }
thead th { background: var(--band); font-weight: 600; border-bottom: 1px solid #c6ccd6;
           white-space: normal; vertical-align: bottom; }
thead tr.group th { border-bottom: 0; text-align: center; }
th.text, td.text { text-align: left; white-space: normal; }
td.sigma, th.sigma { color: var(--muted); padding-left: 2px; }
th.nominal { color: var(--nominal); }
th.calibrated { color: var(--calibrated); }
.start { border-left: 1px solid #c6ccd6; }
tbody tr:hover { background: #fafbfc; }
.note, figcaption, .muted { color: var(--muted); font-size: 13.5px; }
.reasons { margin: 4px 0 12px; padding-left: 20px; }
.warn-text { color: var(--warn); }
figure { margin: 16px 0 22px; }
figure svg, figure img { display: block; max-width: 100%; height: auto; border: 1px solid var(--line); }
pre { background: var(--band); border: 1px solid var(--line); padding: 12px 14px; overflow-x: auto;
      font-size: 12.5px; line-height: 1.4; white-space: pre-wrap; }
.joints { display: grid; grid-template-columns: repeat(auto-fill, minmax(440px, 1fr)); gap: 0 32px; }
.joints section { min-width: 0; overflow-x: auto; }
td.vector { font-size: 13.5px; text-align: left; }
footer { margin-top: 44px; color: var(--muted); font-size: 13px; border-top: 1px solid var(--line);
         padding-top: 8px; }
@media print {
  body { max-width: none; padding: 0; font-size: 10.5px; }
  h2 { break-after: avoid; margin-top: 22px; }
  table, figure, .card { break-inside: avoid; }
  .scroll { overflow: visible; }
  tbody tr:hover { background: none; }
}
"#;

/// The HTML page of `inputs`: one self-contained, valid HTML5 document.
pub fn report_html(inputs: &HtmlInputs) -> String {
    let report = inputs.report;
    let mut page = Page::default();
    page.head(inputs);
    page.cards(inputs);
    page.dh_table(report);
    if !inputs.figures.is_empty() {
        page.h2("figures", "Figures");
        for figure in &inputs.figures {
            page.image(figure);
        }
    }
    page.axes(report);
    page.base_fit(report);
    if let Some(v) = &inputs.validation {
        page.validation(v);
    }
    if let Some(study) = &inputs.study {
        page.study(study);
    }
    let _ = write!(
        page.out,
        "<footer>Written by axiscal {} from {}.</footer>\n</body>\n</html>\n",
        escape(&report.axiscal_version),
        escape(inputs.report_name)
    );
    page.out
}

/// The page as it is written.
#[derive(Default)]
struct Page {
    out: String,
}

/// Joint numbers as a list: "3, 4, 5, 6", or "none".
fn joints(joints: impl IntoIterator<Item = u32>) -> String {
    let list: Vec<String> = joints.into_iter().map(|j| j.to_string()).collect();
    if list.is_empty() {
        "none".to_string()
    } else {
        list.join(", ")
    }
}

/// A DH parameter's symbol as people write it.
fn symbol(p: &DhParameter) -> &'static str {
    match p.symbol {
        "alpha" => "α",
        "beta" => "β",
        "theta" => "θ",
        other => other,
    }
}

/// A standard deviation's cell: its value, or a dash for a method that gives none.
fn sigma_cell(std: Option<f64>, decimals: usize) -> String {
    std.map_or_else(|| "–".to_string(), |s| format!("{s:.decimals$}"))
}

/// The class of a column group's `i`th cell: the first starts the group (a rule on its left).
fn start(i: usize) -> &'static str {
    if i == 0 { "start" } else { "" }
}

/// The calibrated columns' headers, each followed by its sigma's, onto `head`.
fn calibrated_heads(head: &mut Row, parameters: &[&DhParameter]) {
    for (i, p) in parameters.iter().enumerate() {
        head.th(start(i), format_args!("{} {}", symbol(p), p.unit))
            .th("sigma", "σ");
    }
}

/// A calibrated row's values, each followed by its sigma, onto `row`.
fn calibrated_cells(
    row: &mut Row,
    dh: &super::report::DhReport,
    parameters: &[&DhParameter],
    decimals: usize,
) {
    for (i, p) in parameters.iter().enumerate() {
        row.td(start(i), cell((p.value)(dh), decimals))
            .td("sigma", sigma_cell((p.std)(dh), decimals));
    }
}

/// One table row, written cell by cell: `<th>` or `<td>`, each with a class attribute where
/// its class is not empty. [`Page::row`] and [`Page::table_start`] close it.
struct Row(String);

impl Row {
    fn new() -> Row {
        Row("<tr>".to_string())
    }

    /// A row that links and tests can find by `id`.
    fn with_id(id: &str) -> Row {
        Row(format!("<tr id=\"{id}\">"))
    }

    /// A header row of `(class, text)` cells.
    fn head(cells: &[(&str, &str)]) -> Row {
        let mut row = Row::new();
        for (class, text) in cells {
            row.th(class, text);
        }
        row
    }

    fn th(&mut self, class: &str, content: impl std::fmt::Display) -> &mut Row {
        self.cell("th", class, content)
    }

    fn td(&mut self, class: &str, content: impl std::fmt::Display) -> &mut Row {
        self.cell("td", class, content)
    }

    fn cell(&mut self, tag: &str, class: &str, content: impl std::fmt::Display) -> &mut Row {
        let _ = if class.is_empty() {
            write!(self.0, "<{tag}>{content}</{tag}>")
        } else {
            write!(self.0, "<{tag} class=\"{class}\">{content}</{tag}>")
        };
        self
    }
}

impl Page {
    /// Opens a table with `head` as its header row (none where `None`), ready for body rows;
    /// a wide one (`scroll`) in a block that scrolls sideways on a narrow screen.
    fn table_start(&mut self, scroll: bool, head: Option<&Row>) {
        if scroll {
            self.out.push_str("<div class=\"scroll\">");
        }
        self.out.push_str("<table>\n");
        if let Some(head) = head {
            let _ = writeln!(self.out, "<thead>{}</tr></thead>", head.0);
        }
        self.out.push_str("<tbody>\n");
    }

    /// One row on a line of its own.
    fn row(&mut self, row: &Row) {
        let _ = writeln!(self.out, "{}</tr>", row.0);
    }

    /// Closes the table [`Page::table_start`] opened with the same `scroll`.
    fn table_end(&mut self, scroll: bool) {
        self.out.push_str("</tbody>\n</table>");
        if scroll {
            self.out.push_str("</div>");
        }
        self.out.push('\n');
    }

    fn h2(&mut self, id: &str, title: &str) {
        let _ = writeln!(self.out, "<h2 id=\"{id}\">{title}</h2>");
    }

    fn head(&mut self, inputs: &HtmlInputs) {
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

    fn cards(&mut self, inputs: &HtmlInputs) {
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
            joints(report.axes.iter().map(|a| a.joint)),
        );
        if !report.failed_joints.is_empty() {
            card(
                true,
                "Joints not calibrated",
                joints(report.failed_joints.iter().map(|f| f.joint)),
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

    fn dh_table(&mut self, report: &Report) {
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

    fn image(&mut self, image: &Image) {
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

    fn axes(&mut self, report: &Report) {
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

    fn rejections(&mut self, rejected: &[super::report::RejectedReport]) {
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

    fn base_fit(&mut self, report: &Report) {
        self.h2("base", "Robot base in the measurement frame");
        let Some(nominal) = &report.nominal else {
            self.out
                .push_str("<p>Not fitted: the report was solved without a nominal model.</p>\n");
            return;
        };
        let Some(m) = nominal.measurement_from_base else {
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

    fn validation(&mut self, section: &ValidationSection) {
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
            joints(v.calibrated_joints.iter().copied()),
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
                    joints(p.nominal_joints.iter().copied())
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

    fn study(&mut self, study: &StudySection) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::report::{OutlierReport, RejectedReport};
    use crate::calibration::{CalibrationOptions, Method, calibrate};
    use crate::io::measurements::read_measurements;
    use crate::robot::{XacroInputs, load_model_or_bundled};

    const HOSTILE: &str = "<script>alert('x')</script> & \"quoted\"";

    fn bundled_report() -> Report {
        let data = read_measurements(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/aid810_wrist.csv"),
        )
        .expect("the bundled data");
        let model = load_model_or_bundled(None, &XacroInputs::default()).expect("the model");
        calibrate(
            &data,
            Method::Ml,
            Some(&model),
            &CalibrationOptions::default(),
        )
        .expect("solves")
    }

    fn page(report: &Report) -> String {
        report_html(&HtmlInputs {
            report,
            report_name: HOSTILE,
            validation: None,
            study: None,
            figures: vec![Image {
                caption: HOSTILE.to_string(),
                content: ImageContent::Encoded {
                    mime: "image/png",
                    bytes: b"\x89PNG\r\n\x1a\n".to_vec(),
                },
            }],
        })
    }

    /// The page as XML (its `<!DOCTYPE html>` allowed), which it must be.
    fn parse(html: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse_with_options(
            html,
            roxmltree::ParsingOptions {
                allow_dtd: true,
                ..roxmltree::ParsingOptions::default()
            },
        )
        .expect("well-formed")
    }

    /// The texts of every element of `html`, which must parse as XML.
    fn texts(html: &str) -> Vec<String> {
        let doc = parse(html);
        assert!(
            doc.descendants().all(|n| !n.has_tag_name("script")),
            "no script element"
        );
        doc.descendants()
            .filter_map(|n| n.text())
            .map(str::to_string)
            .collect()
    }

    #[test]
    fn escape_leaves_no_markup() {
        assert_eq!(
            escape(r#"<script>alert("x") & 'y'</script>"#),
            "&lt;script&gt;alert(&quot;x&quot;) &amp; &#39;y&#39;&lt;/script&gt;"
        );
        assert_eq!(escape("J4 L1 ü"), "J4 L1 ü");
    }

    #[test]
    fn every_input_text_is_escaped_and_the_page_parses() {
        let mut report = bundled_report();
        report.measurements = HOSTILE.to_string();
        report.axes[0].rejected_poses.push(RejectedReport {
            pose: 9,
            reason: HOSTILE.to_string(),
        });
        report.axes[1].outliers.push(OutlierReport {
            pose: 2,
            marker: HOSTILE.to_string(),
            residual_mm: 3.0,
            weight: 0.1,
        });
        report.nominal.as_mut().expect("nominal").model = HOSTILE.to_string();
        report.dh[0].notes.push(HOSTILE.to_string());
        let html = page(&report);
        let texts = texts(&html);
        // Each hostile text is there as text, whole: in the subtitle, the rejections, the
        // outliers, the nominal model's name, the notes.
        let holding = texts.iter().filter(|t| t.contains(HOSTILE)).count();
        assert!(holding >= 5, "{holding} texts hold it");
        // The figure's caption is an attribute too, escaped there.
        let doc = parse(&html);
        let img = doc
            .descendants()
            .find(|n| n.has_tag_name("img"))
            .expect("an img");
        assert_eq!(img.attribute("alt"), Some(HOSTILE));
        assert!(
            img.attribute("src")
                .is_some_and(|s| s.starts_with("data:image/png;base64,iVBORw0KGgo"))
        );
    }

    #[test]
    fn the_dh_table_shows_the_text_tables_numbers_with_sigmas() {
        let report = bundled_report();
        let html = page(&report);
        let doc = parse(&html);
        let row4 = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("dh-joint-4"))
            .expect("joint 4's row");
        let cells: Vec<&str> = row4
            .children()
            .filter(|n| n.has_tag_name("td"))
            .filter_map(|n| n.text())
            .collect();
        // joint, 4 nominal, 4 calibrated with their sigmas, 4 differences.
        assert_eq!(cells.len(), 1 + 4 + 8 + 4, "{cells:?}");
        let dh = report.dh.iter().find(|r| r.joint == 4).expect("row 4");
        let b = format!("{:.2}", dh.b_mm.expect("b4"));
        let b_std = format!("{:.2}", dh.b_std_mm.expect("sigma b4"));
        assert_eq!((cells[7], cells[8]), (b.as_str(), b_std.as_str()));
        // The text table has the same numbers.
        let text = super::super::text::report_text(&report);
        assert!(text.contains(&format!("{b} +-{b_std}")), "{text}");
        // Without a nominal model: the calibrated parameters alone, beta among them.
        let mut alone = report.clone();
        alone.nominal = None;
        let html = page(&alone);
        let doc = parse(&html);
        let row4 = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("dh-joint-4"))
            .expect("joint 4's row");
        assert_eq!(
            row4.children().filter(|n| n.has_tag_name("td")).count(),
            1 + 2 * 5
        );
        assert!(html.contains("solved without a nominal model"));
    }
}
