//! The study reproduces the paper's findings honestly.

use std::sync::atomic::AtomicBool;

#[cfg(feature = "plots")]
use crate::common;

use axiscal::experiment::study::{Factor, bracket_with_depth, run_study, software_test, summarize};
use axiscal::solver::checks::{centred, cloud_singular_values, condition_number};

#[test]
fn the_papers_software_test_measured() {
    let rows = software_test(5, 300, 1);
    let exact = &rows[0];
    assert_eq!(exact.relative_noise, 0.0);
    assert!(exact.least_squares_error < 1e-14 && exact.polar_error < 1e-14);
    let ten_percent = rows
        .iter()
        .find(|r| r.relative_noise == 0.1)
        .expect("10% row");
    // The claimed 1e-3 for least squares and 1e-8 after the polar step do not hold: with 10%
    // noise least squares is off by tenths, and the polar step helps by a small factor.
    assert!(ten_percent.least_squares_error > 1e-2, "{ten_percent:?}");
    assert!(ten_percent.polar_error > 1e-3, "{ten_percent:?}");
    let gain = ten_percent.least_squares_error / ten_percent.polar_error;
    assert!((1.2..3.0).contains(&gain), "polar gain {gain}");
    // At every noise level the polar factor is the better rotation, by that same small factor.
    for row in &rows[1..] {
        let gain = row.least_squares_error / row.polar_error;
        assert!((1.2..3.0).contains(&gain), "{row:?}");
    }
}

#[test]
fn the_flat_plate_ruins_the_papers_method_but_not_kabsch_or_ml() {
    let records = run_study(&[Factor::Bracket], 40, 1, &|| {}, &AtomicBool::new(false))
        .expect("runs")
        .expect("not cancelled");
    let summary = summarize(&records);
    let rms = |estimator: &str, level: &str| {
        summary
            .iter()
            .find(|r| r.estimator == estimator && r.level == level)
            .map(|r| r.rms_direction_deg)
            .expect("row")
    };
    assert!(
        rms("paper", "flat-plate") > 10.0 * rms("paper", "t-bracket"),
        "paper: {} vs {}",
        rms("paper", "flat-plate"),
        rms("paper", "t-bracket")
    );
    for estimator in ["kabsch", "ml"] {
        let ratio = rms(estimator, "flat-plate") / rms(estimator, "t-bracket");
        assert!(
            ratio < 2.5,
            "{estimator}: flat plate {ratio} times the T-bracket"
        );
    }
    // The cube is the best bracket of the three for every method.
    for estimator in ["paper", "kabsch", "ml"] {
        assert!(
            rms(estimator, "cube") < rms(estimator, "t-bracket"),
            "{estimator}"
        );
    }
    // Kabsch and ml solve every trial; the paper's method, run without its acceptance
    // thresholds, sometimes finds every pose of the flat plate mirrored (det Q < 0).
    for r in &summary {
        assert_eq!(r.estimates, 40 * 4);
        if !(r.estimator == "paper" && r.level == "flat-plate") {
            assert_eq!(r.failures, 0, "{} {}", r.estimator, r.level);
        }
    }
}

#[test]
fn a_cancelled_study_returns_nothing() {
    let cancelled =
        run_study(&[Factor::Noise], 5, 1, &|| {}, &AtomicBool::new(true)).expect("runs");
    assert!(cancelled.is_none());
}

#[test]
fn every_marker_count_level_is_a_3d_cloud() {
    let markers = bracket_with_depth();
    for k in 4..=12 {
        let points: Vec<_> = markers.iter().take(k).map(|(_, p)| *p).collect();
        let condition = condition_number(&cloud_singular_values(&centred(&points).1));
        assert!(condition < 10.0, "first {k}: condition {condition}");
    }
}

#[cfg(feature = "plots")]
#[test]
fn study_plots_draw_every_estimator_as_png_and_svg() {
    use axiscal::present::plots::{HEIGHT, WIDTH, plot_factor};
    use axiscal::solver::Method;
    let records = run_study(&[Factor::Samples], 5, 1, &|| {}, &AtomicBool::new(false))
        .expect("runs")
        .expect("not cancelled");
    let (png, svg) =
        plot_factor(&summarize(&records), "samples", "samples averaged per pose").expect("plots");
    let image = image::load_from_memory(&png).expect("a PNG").to_rgb8();
    assert_eq!(image.dimensions(), (WIDTH, HEIGHT));
    let white = image.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    assert!(white > (WIDTH * HEIGHT) as usize / 2, "mostly background");
    for method in Method::ALL {
        let c = method.colour();
        let count = image.pixels().filter(|p| p.0 == c).count();
        assert!(
            count > 500,
            "{}: {count} pixels of its colour",
            method.name()
        );
    }

    // The SVG is the same plot: XML of the same size, with one marker per estimator, level
    // and panel in the estimator's colour, and the levels, axes and legend as text.
    let doc = roxmltree::Document::parse(&svg).expect("the SVG parses as XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some(WIDTH.to_string().as_str()));
    assert_eq!(root.attribute("height"), Some(HEIGHT.to_string().as_str()));
    let levels = ["1", "5", "20", "50"];
    for method in Method::ALL {
        let [r, g, b] = method.colour();
        let colour = format!("#{r:02X}{g:02X}{b:02X}");
        let markers = doc
            .descendants()
            .filter(|n| n.has_tag_name("circle") && n.attribute("fill") == Some(colour.as_str()))
            .count();
        assert_eq!(markers, levels.len() * 2, "{}: markers", method.name());
    }
    assert_eq!(
        doc.descendants()
            .filter(|n| n.has_tag_name("circle"))
            .count(),
        levels.len() * 2 * Method::ALL.len(),
        "no other markers"
    );
    let texts: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect();
    let count = |s: &str| texts.iter().filter(|t| **t == s).count();
    for label in levels {
        // Each level labels the x axis of both panels.
        assert_eq!(count(label), 2, "level {label} in {texts:?}");
    }
    for text in [
        "samples",
        "RMS direction error, deg",
        "RMS axis position error, mm",
    ] {
        assert_eq!(count(text), 1, "{text} in {texts:?}");
    }
    assert_eq!(count("samples averaged per pose"), 2, "{texts:?}");
    for method in Method::ALL {
        assert_eq!(count(method.name()), 1, "legend {}", method.name());
    }
    // The legend hides no marker and no line (stroke 3; its own swatches are 4 wide).
    let (_, frame) = common::legend_frame(&doc);
    let drawn: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle") || n.attribute("stroke-width") == Some("3"))
        .filter_map(common::svg_box)
        .collect();
    assert_eq!(
        drawn.len(),
        levels.len() * 2 * Method::ALL.len() + 2 * Method::ALL.len()
    );
    for b in drawn {
        assert!(!b.overlaps(&frame), "{b:?} under the legend {frame:?}");
    }
}
