//! Plots (plotters, drawn into memory): the study's RMS axis errors of every estimator
//! against one factor of the experiment, and a validation's error histograms. Each is drawn
//! twice by one drawing function, as PNG for the screen and as SVG for papers.

use std::io::Cursor;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use plotters::coord::Shift;

use super::ExperimentError;
use super::study::SummaryRow;
use crate::assets::FONT;
use crate::calibration::validation::Validation;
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

/// A plot that draws itself on any plotters backend, so that its PNG and its SVG are one
/// drawing and cannot drift apart.
trait Plot {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>)
    -> Result<(), ExperimentError>;
}

/// `plot` drawn as a WIDTH x HEIGHT PNG and as an SVG of the same size.
fn png_and_svg(plot: &impl Plot) -> Result<(Vec<u8>, String), ExperimentError> {
    register()?;
    let mut pixels = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    plot.draw(BitMapBackend::with_buffer(&mut pixels, (WIDTH, HEIGHT)).into_drawing_area())?;
    let mut svg = String::new();
    plot.draw(SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area())?;
    Ok((png_of(pixels)?, svg))
}

/// One factor's summary rows, with the plot's title and the factor's axis label.
struct FactorPlot<'a> {
    rows: &'a [SummaryRow],
    title: &'a str,
    x_label: &'a str,
}

/// RMS direction error (left) and RMS position error (right) against the factor, one line
/// per estimator with a marker at each level, log scale: PNG and SVG. `rows` are one
/// factor's summary rows.
pub fn plot_factor(
    rows: &[SummaryRow],
    title: &str,
    x_label: &str,
) -> Result<(Vec<u8>, String), ExperimentError> {
    png_and_svg(&FactorPlot {
        rows,
        title,
        x_label,
    })
}

impl Plot for FactorPlot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), ExperimentError> {
        let FactorPlot {
            rows,
            title,
            x_label,
        } = *self;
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
        Ok(())
    }
}

/// RGB pixels of a WIDTH x HEIGHT plot as PNG.
fn png_of(pixels: Vec<u8>) -> Result<Vec<u8>, ExperimentError> {
    let image = image::RgbImage::from_raw(WIDTH, HEIGHT, pixels)
        .ok_or_else(|| plot_error("the plot buffer has the wrong size"))?;
    let mut png = Cursor::new(Vec::new());
    image
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| plot_error(format!("cannot encode the plot as PNG: {e}")))?;
    Ok(png.into_inner())
}

/// The nominal and calibrated models' colours: those of their axes in the figures (figure::style).
const NOMINAL: RGBColor = RGBColor(77, 10, 140);
const CALIBRATED: RGBColor = RGBColor(242, 71, 5);

/// A validation's errors as two histograms on one log axis (nominal purple, calibrated
/// orange), each model's RMS and the calibrated model's expected RMS marked: PNG and SVG.
pub fn error_histograms(validation: &Validation) -> Result<(Vec<u8>, String), ExperimentError> {
    png_and_svg(&Histograms(validation))
}

struct Histograms<'a>(&'a Validation);

/// Bins per decade of error.
const BINS_PER_DECADE: f64 = 12.0;

impl Plot for Histograms<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), ExperimentError> {
        let validation = self.0;
        let nominal: Vec<f64> = validation
            .markers
            .iter()
            .map(|m| m.nominal_error_mm())
            .collect();
        let calibrated: Vec<f64> = validation
            .markers
            .iter()
            .map(|m| m.calibrated_error_mm())
            .collect();
        let positive = || {
            nominal
                .iter()
                .chain(&calibrated)
                .copied()
                .filter(|e| *e > 0.0)
        };
        let low = positive().fold(f64::INFINITY, f64::min).max(1e-6);
        let high = positive().fold(f64::NEG_INFINITY, f64::max).max(low * 10.0);
        let (first, last) = (
            (low.log10() * BINS_PER_DECADE).floor() as i32,
            (high.log10() * BINS_PER_DECADE).ceil() as i32,
        );
        let edge = |i: i32| 10f64.powf(i as f64 / BINS_PER_DECADE);
        let counts = |errors: &[f64]| {
            let mut counts = vec![0usize; (last - first).max(1) as usize];
            for e in errors.iter().filter(|e| **e > 0.0) {
                let bin = ((e.log10() * BINS_PER_DECADE).floor() as i32 - first)
                    .clamp(0, counts.len() as i32 - 1);
                counts[bin as usize] += 1;
            }
            counts
        };
        let (nominal_counts, calibrated_counts) = (counts(&nominal), counts(&calibrated));
        let top = nominal_counts
            .iter()
            .chain(&calibrated_counts)
            .copied()
            .max()
            .unwrap_or(1) as f64
            * 1.15;
        root.fill(&WHITE).map_err(plot_error)?;
        let o = &validation.overall;
        let title = format!(
            "Position errors at {} validation markers: nominal RMS {:.2} mm, calibrated RMS {:.3} mm ({:.0} x better)",
            o.markers, o.nominal.rms_mm, o.calibrated.rms_mm, o.improvement
        );
        let root = root
            .titled(&title, ("sans-serif", 20))
            .map_err(plot_error)?;
        let (x_min, x_max) = (edge(first), edge(last));
        let mut chart = ChartBuilder::on(&root)
            .margin(18)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (x_min..x_max)
                    .log_scale()
                    .with_key_points(key_points(x_min, x_max)),
                0.0..top,
            )
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("position error, mm (log scale)")
            .y_desc("markers")
            .x_label_formatter(&|v| significant(*v))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .light_line_style(RGBColor(238, 238, 238))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(plot_error)?;
        for (counts, colour, name, rms) in [
            (&nominal_counts, NOMINAL, "nominal model", o.nominal.rms_mm),
            (
                &calibrated_counts,
                CALIBRATED,
                "calibrated model",
                o.calibrated.rms_mm,
            ),
        ] {
            chart
                .draw_series(
                    counts
                        .iter()
                        .enumerate()
                        .filter(|(_, c)| **c > 0)
                        .map(|(i, c)| {
                            let i = first + i as i32;
                            Rectangle::new(
                                [(edge(i), 0.0), (edge(i + 1), *c as f64)],
                                colour.mix(0.6).filled(),
                            )
                        }),
                )
                .map_err(plot_error)?
                .label(format!("{name} (RMS {})", significant(rms)))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 20, y + 6)], colour.filled())
                });
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(rms, 0.0), (rms, top)],
                    colour.stroke_width(3),
                )))
                .map_err(plot_error)?;
        }
        if let Some(expected) = o.expected_rms_mm {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(expected, 0.0), (expected, top)],
                    8,
                    6,
                    BLACK.stroke_width(2),
                ))
                .map_err(plot_error)?
                .label(format!(
                    "calibrated RMS expected from the covariances ({})",
                    significant(expected)
                ))
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            // Between the two models' errors, which lie a decade or more apart, so that it
            // hides neither histogram.
            .position(SeriesLabelPosition::UpperMiddle)
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
        Ok(())
    }
}
