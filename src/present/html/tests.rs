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
    let text = crate::present::report_tables::report_text(&report);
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
