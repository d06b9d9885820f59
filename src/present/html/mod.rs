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

mod sections;

use super::cells::{cell, sigma_cell};
use super::report_tables::DhParameter;
use crate::calibration::accuracy::Validation;
use crate::calibration::report::{DhReport, Report};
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
    /// The validation's error histogram (`present::plots::error_histograms`' SVG).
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

/// A DH parameter's symbol as people write it.
fn symbol(p: &DhParameter) -> &'static str {
    match p.symbol {
        "alpha" => "α",
        "beta" => "β",
        "theta" => "θ",
        other => other,
    }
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
fn calibrated_cells(row: &mut Row, dh: &DhReport, parameters: &[&DhParameter], decimals: usize) {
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
}

#[cfg(test)]
mod tests;
