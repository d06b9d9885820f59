//! Plots (plotters, drawn into memory): the study's RMS axis errors of every estimator
//! against one factor of the experiment, and a validation's error histograms. Each is drawn
//! twice by one drawing function, as PNG for the screen and as SVG for papers.

use std::io::Cursor;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use plotters::coord::Shift;

mod histograms;

pub use histograms::error_histograms;

use super::PresentError;
use super::cells::two_significant;
use crate::assets::FONT;
use crate::experiment::study::SummaryRow;
use crate::solver::Method;

pub const WIDTH: u32 = 1200;
pub const HEIGHT: u32 = 500;

/// The colour of an estimator, the same in every plot.
fn estimator_colour(method: Method) -> RGBColor {
    let [r, g, b] = method.colour();
    RGBColor(r, g, b)
}

/// A drawing failure of plotters, kept as the source of this layer's error.
fn plot_error<E: std::error::Error + Send + Sync + 'static>(e: E) -> PresentError {
    PresentError::Draw(Box::new(e))
}

/// The powers of ten are computed by `powi` from their exponent everywhere in this file (never
/// by repeated multiplication), so that `log_range`'s ends are exactly `key_points` values.
fn decade(exponent: i32) -> f64 {
    10f64.powi(exponent)
}

/// The exponent of the power of ten at or below `v`.
fn exponent_of(v: f64) -> i32 {
    v.log10().floor() as i32
}

/// 1, 2 and 5 times every power of ten within the range: labels for a log axis of any span.
fn key_points(low: f64, high: f64) -> Vec<f64> {
    let mut points = Vec::new();
    for exponent in exponent_of(low)..=exponent_of(high) {
        for m in [1.0, 2.0, 5.0] {
            let v = m * decade(exponent);
            if (low..=high).contains(&v) {
                points.push(v);
            }
        }
    }
    points
}

/// A log axis' range that holds `low..=high` with `margin` decades to spare at each end,
/// widened out to the 1-2-5 values around that, so that a labelled tick (`key_points`) lies at
/// or beyond each end of the data and nothing drawn touches the axis' ends.
fn log_range(low: f64, high: f64, margin: f64) -> (f64, f64) {
    let spare = 10f64.powf(margin);
    let (low, high) = (low / spare, high * spare);
    let below = exponent_of(low);
    let start = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade(below))
        .find(|k| *k <= low)
        .unwrap_or(5.0 * decade(below - 1));
    let above = decade(exponent_of(high));
    let end = [1.0, 2.0, 5.0]
        .into_iter()
        .map(|m| m * above)
        .find(|k| *k >= high)
        .unwrap_or(10.0 * above);
    (start, end)
}

fn register() -> Result<(), PresentError> {
    register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| PresentError::Font)
}

/// A plot that draws itself on any plotters backend, so that its PNG and its SVG are one
/// drawing and cannot drift apart.
trait Plot {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PresentError>
    where
        DB::ErrorType: 'static;
}

/// `plot` drawn as a WIDTH x HEIGHT PNG and as an SVG of the same size.
fn png_and_svg(plot: &impl Plot) -> Result<(Vec<u8>, String), PresentError> {
    register()?;
    let mut pixels = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    plot.draw(BitMapBackend::with_buffer(&mut pixels, (WIDTH, HEIGHT)).into_drawing_area())?;
    let mut svg = String::new();
    plot.draw(SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area())?;
    Ok((png_of(pixels)?, svg))
}

/// How a legend entry shows its series.
#[derive(Clone, Copy)]
enum Swatch {
    /// A line, for a series drawn as a line with markers.
    Line(RGBColor),
    /// A shaded bar crossed by a line: a histogram and its RMS line, of one colour.
    BarAndLine(RGBColor),
    /// A dashed line, for a reference value.
    Dashed(RGBColor),
}

/// The legend strip's height, its swatches' width and the gaps between swatch, text and entries.
const LEGEND_HEIGHT: u32 = 36;
const SWATCH_WIDTH: i32 = 30;
const SWATCH_GAP: i32 = 8;
const ENTRY_GAP: i32 = 36;
/// The frame's padding around the entries.
const LEGEND_PAD: i32 = 10;

/// Where a row of legend entries with texts `text_widths` wide starts in a strip `width`
/// wide, centred: the left end of each entry, and the frame around them all (left, right).
fn legend_row(text_widths: &[u32], width: u32) -> (Vec<i32>, (i32, i32)) {
    let entry = |w: u32| SWATCH_WIDTH + SWATCH_GAP + w as i32;
    let total = text_widths.iter().map(|w| entry(*w)).sum::<i32>()
        + ENTRY_GAP * (text_widths.len() as i32 - 1).max(0);
    let mut x = (width as i32 - total) / 2;
    let starts = text_widths
        .iter()
        .map(|w| {
            let start = x;
            x += entry(*w) + ENTRY_GAP;
            start
        })
        .collect();
    let left = (width as i32 - total) / 2;
    (starts, (left - LEGEND_PAD, left + total + LEGEND_PAD))
}

/// The colour of every legend's frame (and of nothing else), by which a test finds it.
pub const LEGEND_FRAME: [u8; 3] = [180, 180, 180];

/// One framed row of legend entries in `area`, a strip of its own above the plot area: a
/// legend inside the plot area hides data wherever the data happen to fall, one outside it
/// never does, and vertical reference lines end at the plot area's top, below it.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
) -> Result<(), PresentError>
where
    DB::ErrorType: 'static,
{
    let font = ("sans-serif", 17).into_font();
    let style = TextStyle::from(font.clone());
    let widths = entries
        .iter()
        .map(|(text, _)| area.estimate_text_size(text, &style).map(|(w, _)| w))
        .collect::<Result<Vec<_>, _>>()
        .map_err(plot_error)?;
    let (starts, (left, right)) = legend_row(&widths, area.dim_in_pixel().0);
    let (top, bottom, y) = (2, LEGEND_HEIGHT as i32 - 2, LEGEND_HEIGHT as i32 / 2);
    area.draw(&Rectangle::new(
        [(left, top), (right, bottom)],
        RGBColor(LEGEND_FRAME[0], LEGEND_FRAME[1], LEGEND_FRAME[2]).stroke_width(1),
    ))
    .map_err(plot_error)?;
    for ((text, swatch), x) in entries.iter().zip(starts) {
        let middle = x + SWATCH_WIDTH / 2;
        match *swatch {
            Swatch::Line(colour) => area.draw(&PathElement::new(
                vec![(x, y), (x + SWATCH_WIDTH, y)],
                colour.stroke_width(4),
            )),
            Swatch::BarAndLine(colour) => area
                .draw(&Rectangle::new(
                    [(x, y - 8), (x + SWATCH_WIDTH, y + 8)],
                    colour.mix(0.6).filled(),
                ))
                .and_then(|_| {
                    area.draw(&PathElement::new(
                        vec![(middle, y - 11), (middle, y + 11)],
                        colour.stroke_width(3),
                    ))
                }),
            Swatch::Dashed(colour) => [0, 11, 22].into_iter().try_for_each(|dx| {
                area.draw(&PathElement::new(
                    vec![(x + dx, y), (x + dx + 8, y)],
                    colour.stroke_width(2),
                ))
            }),
        }
        .map_err(plot_error)?;
        area.draw(&Text::new(
            text.as_str(),
            (x + SWATCH_WIDTH + SWATCH_GAP, y - 9),
            font.clone(),
        ))
        .map_err(plot_error)?;
    }
    Ok(())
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
) -> Result<(Vec<u8>, String), PresentError> {
    png_and_svg(&FactorPlot {
        rows,
        title,
        x_label,
    })
}

/// The decades spared at each end of a study plot's log axis, so that no marker (5 px) touches it.
const MARKER_MARGIN: f64 = 0.1;

impl Plot for FactorPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PresentError>
    where
        DB::ErrorType: 'static,
    {
        let FactorPlot {
            rows,
            title,
            x_label,
        } = *self;
        root.fill(&WHITE).map_err(plot_error)?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(plot_error)?;
        let (legend, panels) = root.split_vertically(LEGEND_HEIGHT);
        let entries: Vec<(String, Swatch)> = Method::ALL
            .into_iter()
            .map(|m| (m.name().to_string(), Swatch::Line(estimator_colour(m))))
            .collect();
        draw_legend(&legend, &entries)?;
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
            let (y_min, y_max) = log_range(
                values.iter().copied().fold(f64::INFINITY, f64::min),
                values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                MARKER_MARGIN,
            );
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
                .y_label_formatter(&|v| two_significant(*v))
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
fn png_of(pixels: Vec<u8>) -> Result<Vec<u8>, PresentError> {
    let image = image::RgbImage::from_raw(WIDTH, HEIGHT, pixels).ok_or(PresentError::PlotBuffer)?;
    let mut png = Cursor::new(Vec::new());
    image
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(PresentError::Png)?;
    Ok(png.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ranges_end_at_labelled_ticks_beyond_the_data_with_a_margin() {
        for (low, high) in [
            (0.0178, 46.4),
            (1.0, 10.0),
            (0.08, 37.8),
            (0.6, 220.0),
            (2e-5, 3e4),
        ] {
            let margin = 0.02;
            let (start, end) = log_range(low, high, margin);
            let spare = 10f64.powf(margin);
            assert!(
                start * spare <= low * (1.0 + 1e-12),
                "{low}: starts at {start}"
            );
            assert!(end >= high * spare * (1.0 - 1e-12), "{high}: ends at {end}");
            // Within one 1-2-5 step of the margin, not decades wide.
            assert!(start * spare * 2.5 > low && end / spare < high * 2.5);
            let ticks = key_points(start, end);
            assert_eq!(ticks.first(), Some(&start), "{low}..{high}: {ticks:?}");
            assert_eq!(ticks.last(), Some(&end), "{low}..{high}: {ticks:?}");
        }
    }

    #[test]
    fn legend_entries_sit_side_by_side_inside_their_frame() {
        let widths = [180, 200, 390];
        let (starts, (left, right)) = legend_row(&widths, WIDTH);
        assert!(left >= 0 && right <= WIDTH as i32, "{left}..{right}");
        assert_eq!(left + right, WIDTH as i32, "centred");
        for (i, (x, w)) in starts.iter().zip(widths).enumerate() {
            let end = x + SWATCH_WIDTH + SWATCH_GAP + w as i32;
            assert!(*x > left && end < right, "entry {i} in the frame");
            if let Some(next) = starts.get(i + 1) {
                assert!(end + ENTRY_GAP <= *next, "entry {i} clear of the next");
            }
        }
    }
}
