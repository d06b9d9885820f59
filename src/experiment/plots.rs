//! Study plots (plotters, drawn into memory, written as PNG): RMS axis errors of every
//! estimator against one factor of the experiment.

use std::io::Cursor;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::ExperimentError;
use super::study::SummaryRow;
use crate::assets::FONT;
use crate::solver::Method;

pub const WIDTH: u32 = 1200;
pub const HEIGHT: u32 = 500;

/// The colour of an estimator, the same in every plot.
fn estimator_colour(method: Method) -> RGBColor {
    let [r, g, b] = method.colour();
    RGBColor(r, g, b)
}

/// A drawing failure of plotters, as this layer's error.
fn plot_error(e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Plot {
        message: e.to_string(),
    }
}

/// 1, 2 and 5 times every power of ten within the range: labels for a log axis of any span.
fn key_points(low: f64, high: f64) -> Vec<f64> {
    let mut points = Vec::new();
    let mut decade = 10f64.powf(low.log10().floor());
    while decade <= high {
        for m in [1.0, 2.0, 5.0] {
            let v = m * decade;
            if (low..=high).contains(&v) {
                points.push(v);
            }
        }
        decade *= 10.0;
    }
    points
}

/// Two significant digits, without float noise: 0.7, 12, 0.035.
fn significant(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (1 - v.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

fn register() -> Result<(), ExperimentError> {
    register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| ExperimentError::Plot {
        message: "the bundled font does not load".to_string(),
    })
}

/// One PNG: RMS direction error (left) and RMS position error (right) against the factor,
/// one line per estimator, log scale. `rows` are one factor's summary rows.
pub fn plot_factor(
    rows: &[SummaryRow],
    title: &str,
    x_label: &str,
) -> Result<Vec<u8>, ExperimentError> {
    register()?;
    let mut pixels = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(plot_error)?;
        // One legend for both panels, in a strip of its own so that it hides no data.
        let (legend, panels) = root.split_vertically(34);
        for (i, method) in Method::ALL.into_iter().enumerate() {
            let x = WIDTH as i32 / 2 - 150 + 110 * i as i32;
            let colour = estimator_colour(method);
            legend
                .draw(&PathElement::new(
                    vec![(x, 17), (x + 30, 17)],
                    colour.stroke_width(4),
                ))
                .map_err(plot_error)?;
            legend
                .draw(&Text::new(method.name(), (x + 38, 8), ("sans-serif", 17)))
                .map_err(plot_error)?;
        }
        let (left, right) = panels.split_horizontally(WIDTH / 2);
        // The levels in order, evenly spaced: each plotted at its index, labelled by name.
        let mut labels: Vec<String> = Vec::new();
        for r in rows {
            if !labels.contains(&r.level) {
                labels.push(r.level.clone());
            }
        }
        let position =
            |r: &SummaryRow| labels.iter().position(|l| *l == r.level).unwrap_or(0) as f64;
        let (x_min, x_max) = (-0.3, labels.len() as f64 - 0.7);
        for (area, y_label, value) in [
            (
                &left,
                "RMS direction error, deg",
                (|r: &SummaryRow| r.rms_direction_deg) as fn(&SummaryRow) -> f64,
            ),
            (&right, "RMS axis position error, mm", |r: &SummaryRow| {
                r.rms_point_mm
            }),
        ] {
            let values: Vec<f64> = rows
                .iter()
                .map(value)
                .filter(|v| v.is_finite() && *v > 0.0)
                .collect();
            let y_min = values.iter().copied().fold(f64::INFINITY, f64::min) * 0.7;
            let y_max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max) * 1.4;
            if !(y_min.is_finite() && y_max.is_finite()) {
                continue;
            }
            let mut chart = ChartBuilder::on(area)
                .margin(18)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(
                    x_min..x_max,
                    (y_min..y_max)
                        .log_scale()
                        .with_key_points(key_points(y_min, y_max)),
                )
                .map_err(plot_error)?;
            let label_of = |x: &f64| {
                let index = x.round();
                if (x - index).abs() < 1e-6 && index >= 0.0 {
                    labels.get(index as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_labels(labels.len() * 10)
                .disable_x_mesh()
                .y_labels(8)
                .y_label_formatter(&|v| significant(*v))
                .light_line_style(RGBColor(238, 238, 238))
                .x_label_formatter(&label_of)
                .label_style(("sans-serif", 15))
                .axis_desc_style(("sans-serif", 16))
                .draw()
                .map_err(plot_error)?;
            for method in Method::ALL {
                let colour = estimator_colour(method);
                let points: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.estimator == method.name())
                    .map(|r| (position(r), value(r)))
                    .filter(|(_, v)| v.is_finite() && *v > 0.0)
                    .collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), colour.stroke_width(3)))
                    .map_err(plot_error)?;
                chart
                    .draw_series(points.iter().map(|p| Circle::new(*p, 5, colour.filled())))
                    .map_err(plot_error)?;
            }
        }
        root.present().map_err(plot_error)?;
    }
    let image = image::RgbImage::from_raw(WIDTH, HEIGHT, pixels)
        .ok_or_else(|| plot_error("the plot buffer has the wrong size"))?;
    let mut png = Cursor::new(Vec::new());
    image
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| plot_error(format!("cannot encode the plot as PNG: {e}")))?;
    Ok(png.into_inner())
}
