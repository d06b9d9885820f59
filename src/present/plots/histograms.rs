//! A validation's position errors as two histograms on one log axis.

use super::*;
use crate::calibration::accuracy::Validation;

/// The nominal and calibrated models' colours: those of their axes in the figures (figure::style).
const NOMINAL: RGBColor = RGBColor(77, 10, 140);
const CALIBRATED: RGBColor = RGBColor(242, 71, 5);

/// A validation's errors as two histograms on one log axis (nominal purple, calibrated
/// orange), each model's RMS and the calibrated model's expected RMS marked: PNG and SVG.
pub fn error_histograms(validation: &Validation) -> Result<(Vec<u8>, String), PresentError> {
    png_and_svg(&Histograms(validation))
}

struct Histograms<'a>(&'a Validation);

/// Bins per decade of error.
const BINS_PER_DECADE: f64 = 12.0;
/// The decades spared beyond the outermost bins' edges, before widening to a labelled tick.
const BIN_MARGIN: f64 = 0.02;

/// Two models' errors binned on one log scale: bin `first + i` spans `edge(first + i)` to
/// `edge(first + i + 1)`, and `x_range` holds every bin whole with a labelled tick at or
/// beyond each end.
struct Bins {
    first: i32,
    nominal: Vec<usize>,
    calibrated: Vec<usize>,
    x_range: (f64, f64),
}

/// A bin's lower edge.
fn edge(i: i32) -> f64 {
    10f64.powf(i as f64 / BINS_PER_DECADE)
}

impl Bins {
    /// The histograms of the positive errors of either model (a zero error has no place on a
    /// log axis).
    fn new(nominal: &[f64], calibrated: &[f64]) -> Self {
        let positive = || {
            nominal
                .iter()
                .chain(calibrated)
                .copied()
                .filter(|e| *e > 0.0)
        };
        let low = positive().fold(f64::INFINITY, f64::min).max(1e-6);
        let high = positive().fold(f64::NEG_INFINITY, f64::max).max(low * 10.0);
        let (first, last) = (
            (low.log10() * BINS_PER_DECADE).floor() as i32,
            (high.log10() * BINS_PER_DECADE).floor() as i32 + 1,
        );
        let counts = |errors: &[f64]| {
            let mut counts = vec![0usize; (last - first) as usize];
            for e in errors.iter().filter(|e| **e > 0.0) {
                let bin = ((e.log10() * BINS_PER_DECADE).floor() as i32 - first)
                    .clamp(0, counts.len() as i32 - 1);
                counts[bin as usize] += 1;
            }
            counts
        };
        Bins {
            first,
            nominal: counts(nominal),
            calibrated: counts(calibrated),
            x_range: log_range(edge(first), edge(last), BIN_MARGIN),
        }
    }

    /// The occupied bins of `counts` as (lower edge, upper edge, count).
    fn bars(&self, counts: &[usize]) -> Vec<(f64, f64, usize)> {
        counts
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0)
            .map(|(i, c)| {
                let i = self.first + i as i32;
                (edge(i), edge(i + 1), *c)
            })
            .collect()
    }
}

impl Plot for Histograms<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), PresentError>
    where
        DB::ErrorType: 'static,
    {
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
        let bins = Bins::new(&nominal, &calibrated);
        let top = bins
            .nominal
            .iter()
            .chain(&bins.calibrated)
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
        let (legend, plot) = root.split_vertically(LEGEND_HEIGHT);
        let (x_min, x_max) = bins.x_range;
        let mut chart = ChartBuilder::on(&plot)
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
            .x_label_formatter(&|v| two_significant(*v))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .light_line_style(RGBColor(238, 238, 238))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(plot_error)?;
        let mut entries = Vec::new();
        for (counts, colour, name, rms) in [
            (&bins.nominal, NOMINAL, "nominal model", o.nominal.rms_mm),
            (
                &bins.calibrated,
                CALIBRATED,
                "calibrated model",
                o.calibrated.rms_mm,
            ),
        ] {
            chart
                .draw_series(bins.bars(counts).into_iter().map(|(low, high, c)| {
                    Rectangle::new([(low, 0.0), (high, c as f64)], colour.mix(0.6).filled())
                }))
                .map_err(plot_error)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(rms, 0.0), (rms, top)],
                    colour.stroke_width(3),
                )))
                .map_err(plot_error)?;
            entries.push((
                format!("{name} (RMS {} mm)", two_significant(rms)),
                Swatch::BarAndLine(colour),
            ));
        }
        if let Some(expected) = o.expected_rms_mm {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(expected, 0.0), (expected, top)],
                    8,
                    6,
                    BLACK.stroke_width(2),
                ))
                .map_err(plot_error)?;
            entries.push((
                format!(
                    "calibrated RMS expected from the covariances ({} mm)",
                    two_significant(expected)
                ),
                Swatch::Dashed(BLACK),
            ));
        }
        draw_legend(&legend, &entries)?;
        root.present().map_err(plot_error)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_histograms_range_holds_every_bin_whole() {
        // Errors on bin edges that are labelled ticks (1 and 10 mm) and far apart.
        let nominal = [4.1, 10.0, 21.0, 46.0];
        let calibrated = [0.0178, 0.1, 0.19, 0.38, 1.0, 0.0];
        let bins = Bins::new(&nominal, &calibrated);
        let (start, end) = bins.x_range;
        let spare = 10f64.powf(BIN_MARGIN) * (1.0 - 1e-9);
        let bars: Vec<_> = [&bins.nominal, &bins.calibrated]
            .into_iter()
            .flat_map(|c| bins.bars(c))
            .collect();
        assert_eq!(
            bars.iter().map(|b| b.2).sum::<usize>(),
            nominal.len() + calibrated.len() - 1,
            "every positive error in a bar"
        );
        for (low, high, _) in bars {
            assert!(
                start * spare < low && high * spare < end,
                "{low}..{high} in {start}..{end}"
            );
        }
        for e in nominal.iter().chain(&calibrated).filter(|e| **e > 0.0) {
            let (low, high, _) = bins
                .bars(&bins.nominal)
                .into_iter()
                .chain(bins.bars(&bins.calibrated))
                .find(|(l, h, _)| (*l..*h).contains(e))
                .unwrap_or_else(|| panic!("{e} is in no bar"));
            assert!(low <= *e && *e < high);
        }
    }
}
