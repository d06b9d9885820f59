//! `axiscal demo`: the paper's experiment simulated, solved by every estimator, set beside the
//! paper's tables, with its data, reports, calibrated URDF and figures in a folder.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use axiscal::experiment::demo::{FILES, MANIFEST};
use axiscal::io::output::OwnedFolder;
use axiscal::present::html::{HtmlInputs, ValidationSection, report_html};
use axiscal::robot::{XacroInputs, load_model_or_bundled};
use clap::Args;

use super::{console, outputs};

/// The figures' files, where the renderer is built in.
#[cfg(feature = "render")]
const FIGURES: &[&str] = &axiscal::figure::demo::FIGURES;
#[cfg(not(feature = "render"))]
const FIGURES: &[&str] = &[];

/// The validation's error histograms, where the plots are built in.
#[cfg(feature = "plots")]
const PLOTS: &[&str] = &["validation_errors.png", "validation_errors.svg"];
#[cfg(not(feature = "plots"))]
const PLOTS: &[&str] = &[];

/// The HTML page of the ml report, with the validation and the figures.
const REPORT_HTML: &str = "report.html";

#[derive(Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "captures/demo")]
    out: PathBuf,
    /// Random seed of the simulated camera noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Overwrite files in the folder that the demo did not write.
    #[arg(long)]
    force: bool,
}

pub fn run(args: DemoArgs) -> Result<ExitCode> {
    outputs::refuse_stream(&args.out, "--out", "a folder")?;
    let model = load_model_or_bundled(None, &XacroInputs::default())?;
    let names: Vec<String> = FILES
        .iter()
        .chain(FIGURES)
        .chain(PLOTS)
        .chain(&[REPORT_HTML])
        .map(|n| n.to_string())
        .collect();
    let mut out = OwnedFolder::open(&args.out, MANIFEST, &names, args.force)?;
    let demo = axiscal::experiment::demo::run(&model, &args.out, args.seed)?;
    #[cfg(feature = "render")]
    let figures = {
        let renderer = axiscal::render::Renderer::new()?;
        let (width, height) = axiscal::figure::demo::SIZE;
        axiscal::figure::demo::figures(&model, &demo.reports[0].1, &demo.measurements)
            .into_iter()
            .map(|f| {
                let png = renderer
                    .render(&f.scene, &f.camera, width, height)?
                    .to_png()?;
                Ok((f.name, png))
            })
            .collect::<Result<Vec<_>>>()?
    };
    #[cfg(feature = "plots")]
    let (histogram_png, histogram_svg) =
        axiscal::present::plots::error_histograms(&demo.validation)?;
    let html = {
        #[cfg(feature = "render")]
        let figures = figures
            .iter()
            .map(|(name, png)| axiscal::present::html::Image {
                caption: name.to_string(),
                content: axiscal::present::html::ImageContent::Encoded {
                    mime: "image/png",
                    bytes: png.clone(),
                },
            })
            .collect();
        #[cfg(not(feature = "render"))]
        let figures = Vec::new();
        #[cfg(feature = "plots")]
        let histogram = Some(axiscal::present::html::Image::validation_histogram(
            histogram_svg.clone(),
        ));
        #[cfg(not(feature = "plots"))]
        let histogram = None;
        report_html(&HtmlInputs {
            report: &demo.reports[0].1,
            report_name: FILES[1],
            validation: Some(ValidationSection {
                validation: &demo.validation,
                name: FILES[6],
                histogram,
            }),
            study: None,
            figures,
        })
    };
    // Write everything only once all of it has been computed.
    for (name, bytes) in &demo.files {
        out.write(name, bytes)?;
    }
    #[cfg(feature = "render")]
    for (name, png) in &figures {
        out.write(name, png)?;
    }
    #[cfg(feature = "plots")]
    {
        out.write(PLOTS[0], &histogram_png)?;
        out.write(PLOTS[1], histogram_svg.as_bytes())?;
    }
    out.write(REPORT_HTML, html.as_bytes())?;
    let files = out.finish()?;
    console::print_text(&axiscal::present::demo_text::demo_text(&demo));
    say!();
    for file in &files {
        say!("wrote {}", file.display());
    }
    Ok(ExitCode::SUCCESS)
}
