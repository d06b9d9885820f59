//! The Monte Carlo study: axis and DH errors of every estimator as one factor of the paper's
//! experiment changes (noise, marker count, arc, samples, bracket shape), and the paper's own
//! claims measured: its software test and its flat-plate experiment.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use serde::Serialize;

use super::ExperimentError;
use super::montecarlo::{Scenario, axis_errors, rms};
use crate::geometry::{Line, wrap_deg};
use crate::io::markers::load_marker_set;
use crate::robot::dh::{DhOptions, DhRow, dh_from_axes};
use crate::solver::checks::centred;
use crate::solver::lsq::ThinQr;
use crate::solver::per_pose::least_squares_map;
use crate::solver::polar::polar_decomposition;
use crate::solver::{AxisEstimate, Method, MlOptions, SolveOptions, solve_each};

/// What a study varies, one at a time, from the paper's experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factor {
    /// Camera noise per coordinate, mm.
    Noise,
    /// Markers on a 12-LED bracket with depth, using the first k.
    Markers,
    /// Total arc of each joint's 6 steps, degrees.
    Arc,
    /// Samples averaged per pose.
    Samples,
    /// The bracket: T-bracket, flat 12-LED plate, cube.
    Bracket,
}

impl Factor {
    pub const ALL: [Factor; 5] = [
        Factor::Noise,
        Factor::Markers,
        Factor::Arc,
        Factor::Samples,
        Factor::Bracket,
    ];

    /// What the factor is, for plot titles and axes.
    pub fn description(self) -> &'static str {
        match self {
            Factor::Noise => "camera noise per coordinate (mm)",
            Factor::Markers => "markers on a bracket with depth",
            Factor::Arc => "arc of the 6 steps (deg)",
            Factor::Samples => "samples averaged per pose",
            Factor::Bracket => "bracket",
        }
    }

    /// The factor's name in the study's CSVs and file names.
    pub fn name(self) -> &'static str {
        match self {
            Factor::Noise => "noise_mm",
            Factor::Markers => "markers",
            Factor::Arc => "arc_deg",
            Factor::Samples => "samples",
            Factor::Bracket => "bracket",
        }
    }

    /// The name the command line takes.
    pub fn choice_name(self) -> &'static str {
        match self {
            Factor::Noise => "noise",
            Factor::Markers => "markers",
            Factor::Arc => "arc",
            Factor::Samples => "samples",
            Factor::Bracket => "bracket",
        }
    }
}

impl crate::Choice for Factor {
    const ALL: &'static [Self] = &Factor::ALL;
    fn name(self) -> &'static str {
        self.choice_name()
    }
    fn description(self) -> &'static str {
        Factor::description(self)
    }
}

/// Twelve LEDs spread over a 180 x 160 x 80 mm bracket with depth, flange frame, mm, in an
/// order whose every prefix of 4 or more is spread in 3D (the marker-count levels take the
/// first k).
pub fn bracket_with_depth() -> Vec<(String, Vector3<f64>)> {
    [0, 7, 9, 2, 5, 10, 3, 8, 1, 11, 4, 6]
        .into_iter()
        .map(|i| {
            let p = Vector3::new(
                (i % 4) as f64 * 60.0 - 90.0,
                (i / 4) as f64 * 80.0 - 80.0,
                60.0 + ((i * 7) % 5) as f64 * 20.0,
            );
            (format!("M{}", i + 1), p)
        })
        .collect()
}

/// One level of a factor: its label, its value on the plot's x axis, and the experiment.
pub struct Level {
    pub label: String,
    pub x: f64,
    pub scenario: Scenario,
}

/// The levels of a factor, each a change of the paper's experiment (`Scenario::paper`).
pub fn levels(factor: Factor) -> Result<Vec<Level>, ExperimentError> {
    let base = Scenario::paper();
    let level = |label: String, x: f64, scenario: Scenario| Level { label, x, scenario };
    Ok(match factor {
        Factor::Noise => [0.05, 0.1, 0.3, 1.0]
            .into_iter()
            .map(|sigma| {
                let mut s = base.clone();
                s.noise.sigma_mm = sigma;
                level(format!("{sigma}"), sigma, s)
            })
            .collect(),
        Factor::Markers => [4usize, 6, 8, 12]
            .into_iter()
            .map(|k| {
                let mut s = base.clone();
                s.markers = bracket_with_depth().into_iter().take(k).collect();
                level(format!("{k}"), k as f64, s)
            })
            .collect(),
        Factor::Arc => [20.0, 40.0, 60.0, 90.0]
            .into_iter()
            .map(|arc| {
                let mut s = base.clone();
                s.protocol.step_deg = arc / s.protocol.steps as f64;
                level(format!("{arc}"), arc, s)
            })
            .collect(),
        Factor::Samples => [1usize, 5, 20, 50]
            .into_iter()
            .map(|n| {
                let mut s = base.clone();
                s.noise.samples = n;
                level(format!("{n}"), n as f64, s)
            })
            .collect(),
        Factor::Bracket => {
            let mut out = Vec::new();
            for (i, name) in ["t-bracket", "flat-plate", "cube"].into_iter().enumerate() {
                let mut s = base.clone();
                s.markers = load_marker_set(name)?.markers;
                out.push(level(name.to_string(), i as f64, s));
            }
            out
        }
    })
}

/// One estimate of one joint in one trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialRecord {
    pub factor: &'static str,
    pub level: String,
    pub x: f64,
    pub estimator: &'static str,
    pub trial: u64,
    pub joint: u32,
    /// NaN where the estimator failed on this trial (see `failure`).
    pub direction_error_deg: f64,
    pub point_error_mm: f64,
    /// Errors of the DH row of this joint against the truth (where both define them).
    pub a_error_mm: Option<f64>,
    pub b_error_mm: Option<f64>,
    pub alpha_error_deg: Option<f64>,
    pub failure: Option<String>,
}

/// The study's solve options: every method run as it is, without its acceptance thresholds
/// (the flat plate and single samples would otherwise be refused), and without the costly
/// delta-method covariances.
fn study_options() -> SolveOptions {
    SolveOptions {
        max_polar_error: f64::INFINITY,
        max_condition: f64::INFINITY,
        uncertainties: false,
        ..SolveOptions::default()
    }
}

fn dh_rows(axes: &[(u32, Line)], nominal: &[DhRow]) -> Vec<DhRow> {
    dh_from_axes(axes, Some(nominal), None, &[], &DhOptions::default())
}

/// Runs `trials` seeded trials of every level of `factors` with every estimator, in parallel.
/// `on_trial` is called after each trial; when `cancel` is set the study stops early and
/// returns `None`.
pub fn run_study(
    factors: &[Factor],
    trials: u64,
    seed: u64,
    on_trial: &(dyn Fn() + Sync),
    cancel: &AtomicBool,
) -> Result<Option<Vec<TrialRecord>>, ExperimentError> {
    let mut tasks = Vec::new();
    for &factor in factors {
        for level in levels(factor)? {
            tasks.push((factor, level));
        }
    }
    let options = study_options();
    let work: Vec<(usize, u64)> = (0..tasks.len())
        .flat_map(|t| (0..trials).map(move |k| (t, k)))
        .collect();
    let records: Vec<Option<Vec<TrialRecord>>> = work
        .par_iter()
        .map(|&(t, trial)| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let (factor, level) = &tasks[t];
            let truth = level.scenario.true_axes();
            let nominal = dh_from_axes(&truth, None, None, &[], &DhOptions::default());
            let data = level.scenario.measure(seed.wrapping_add(trial));
            let mut out = Vec::new();
            for method in Method::ALL {
                let name = method.name();
                let record = |joint: u32| TrialRecord {
                    factor: factor.name(),
                    level: level.label.clone(),
                    x: level.x,
                    estimator: name,
                    trial,
                    joint,
                    direction_error_deg: f64::NAN,
                    point_error_mm: f64::NAN,
                    a_error_mm: None,
                    b_error_mm: None,
                    alpha_error_deg: None,
                    failure: None,
                };
                // Each joint on its own: one joint's failure leaves the others' errors.
                let results = solve_each(&data, method.estimator(MlOptions::default()), &options);
                let axes: Vec<AxisEstimate> = results
                    .iter()
                    .filter_map(|r| r.as_ref().ok())
                    .cloned()
                    .collect();
                let lines: Vec<(u32, Line)> = axes
                    .iter()
                    .map(|a| (a.joint, Line::new(a.point, a.direction)))
                    .collect();
                let estimated_dh = dh_rows(&lines, &nominal);
                let errors = axis_errors(&axes, &truth);
                for result in &results {
                    match result {
                        Err(e) => out.push(TrialRecord {
                            failure: Some(
                                e.problem
                                    .message()
                                    .split_whitespace()
                                    .collect::<Vec<_>>()
                                    .join(" "),
                            ),
                            ..record(e.joint)
                        }),
                        Ok(axis) => {
                            let Some(error) = errors.iter().find(|e| e.joint == axis.joint) else {
                                continue;
                            };
                            let row = estimated_dh.iter().find(|r| r.joint == error.joint);
                            let want = nominal.iter().find(|r| r.joint == error.joint);
                            let diff = |got: Option<f64>, want: Option<f64>| {
                                got.zip(want).map(|(g, w)| g - w)
                            };
                            out.push(TrialRecord {
                                direction_error_deg: error.direction_deg,
                                point_error_mm: error.point_mm,
                                a_error_mm: diff(
                                    row.and_then(|r| r.a_mm),
                                    want.and_then(|r| r.a_mm),
                                ),
                                b_error_mm: diff(
                                    row.and_then(|r| r.b_mm),
                                    want.and_then(|r| r.b_mm),
                                ),
                                alpha_error_deg: diff(
                                    row.and_then(|r| r.alpha_deg),
                                    want.and_then(|r| r.alpha_deg),
                                )
                                .map(wrap_deg),
                                ..record(error.joint)
                            });
                        }
                    }
                }
            }
            on_trial();
            Some(out)
        })
        .collect();
    if cancel.load(Ordering::Relaxed) {
        return Ok(None);
    }
    Ok(records
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .map(|v| v.into_iter().flatten().collect()))
}

/// RMS errors of one estimator at one level of one factor, over trials and joints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    pub factor: &'static str,
    pub level: String,
    pub x: f64,
    pub estimator: &'static str,
    pub rms_direction_deg: f64,
    pub rms_point_mm: f64,
    pub rms_a_mm: f64,
    pub rms_b_mm: f64,
    pub rms_alpha_deg: f64,
    /// Joint estimates that failed.
    pub failures: usize,
    pub estimates: usize,
}

/// Summarises the records, in the order they first appear.
pub fn summarize(records: &[TrialRecord]) -> Vec<SummaryRow> {
    let mut keys: Vec<(&'static str, String, f64, &'static str)> = Vec::new();
    for r in records {
        let key = (r.factor, r.level.clone(), r.x, r.estimator);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .map(|(factor, level, x, estimator)| {
            let group: Vec<&TrialRecord> = records
                .iter()
                .filter(|r| r.factor == factor && r.level == level && r.estimator == estimator)
                .collect();
            let ok: Vec<&&TrialRecord> = group.iter().filter(|r| r.failure.is_none()).collect();
            SummaryRow {
                factor,
                x,
                estimator,
                rms_direction_deg: rms(ok.iter().map(|r| r.direction_error_deg)),
                rms_point_mm: rms(ok.iter().map(|r| r.point_error_mm)),
                rms_a_mm: rms(ok.iter().filter_map(|r| r.a_error_mm)),
                rms_b_mm: rms(ok.iter().filter_map(|r| r.b_error_mm)),
                rms_alpha_deg: rms(ok.iter().filter_map(|r| r.alpha_error_deg)),
                failures: group.len() - ok.len(),
                estimates: group.len(),
                level,
            }
        })
        .collect()
}

/// The paper's software test, measured: a random rigid cloud rotated, noise added, the rotation
/// estimated by least squares alone and after the polar step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoftwareTestRow {
    /// Noise per coordinate relative to the cloud's RMS radius.
    pub relative_noise: f64,
    /// RMS over trials of the largest entry of |Q - R|.
    pub least_squares_error: f64,
    /// The same after the polar decomposition.
    pub polar_error: f64,
}

/// Runs the software test at several noise levels (`markers` points, `trials` each).
pub fn software_test(markers: usize, trials: u64, seed: u64) -> Vec<SoftwareTestRow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).expect("unit normal");
    [0.0, 1e-3, 1e-2, 0.1]
        .into_iter()
        .map(|noise| {
            let mut ls = Vec::new();
            let mut polar = Vec::new();
            for _ in 0..trials {
                let points: Vec<Vector3<f64>> = (0..markers)
                    .map(|_| Vector3::from_fn(|_, _| unit.sample(&mut rng)))
                    .collect();
                let (_, reference) = centred(&points);
                let radius = rms(reference.iter().map(|r| r.norm()));
                let axis = Unit::new_normalize(Vector3::from_fn(|_, _| unit.sample(&mut rng)));
                let rotation: Matrix3<f64> =
                    Rotation3::from_axis_angle(&axis, rng.random_range(0.1..3.0)).into_inner();
                let moved: Vec<Vector3<f64>> = reference
                    .iter()
                    .map(|r| {
                        rotation * r
                            + Vector3::from_fn(|_, _| unit.sample(&mut rng)) * (noise * radius)
                    })
                    .collect();
                let (_, moved) = centred(&moved);
                let Some(q) = ThinQr::new(&reference).and_then(|qr| least_squares_map(&qr, &moved))
                else {
                    continue;
                };
                let Ok(p) = polar_decomposition(&q) else {
                    continue;
                };
                ls.push((q - rotation).abs().max());
                polar.push((p.orthogonal - rotation).abs().max());
            }
            SoftwareTestRow {
                relative_noise: noise,
                least_squares_error: rms(ls),
                polar_error: rms(polar),
            }
        })
        .collect()
}

/// The files a study writes into its folder: the CSVs, the findings and (where plots are
/// built in) one plot per factor as PNG and as SVG.
pub fn file_names(factors: &[Factor]) -> Vec<String> {
    let mut names: Vec<String> = [
        "trials.csv",
        SUMMARY,
        SUMMARY_JSON,
        "software_test.csv",
        FINDINGS,
    ]
    .map(String::from)
    .to_vec();
    if cfg!(feature = "plots") {
        for factor in factors {
            names.extend(plot_names(*factor));
        }
    }
    names
}

/// The plot files of one factor: its PNG, then its SVG.
pub fn plot_names(factor: Factor) -> [String; 2] {
    ["png", "svg"].map(|extension| format!("{}.{extension}", factor.name()))
}

/// The findings' file in a study's folder.
pub const FINDINGS: &str = "findings.txt";
/// The summary's file: RMS errors per factor, level and estimator.
pub const SUMMARY: &str = "summary.csv";
/// The summary as JSON, with the study's settings: [`StudySummary`].
pub const SUMMARY_JSON: &str = "summary.json";

/// A study's `summary.json`: what was run, and the rows of `summary.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudySummary<'a> {
    /// "axiscal-study-summary", and the format's major version (see
    /// [`crate::calibration::format`]).
    pub format: &'static str,
    pub format_version: u32,
    pub axiscal_version: &'static str,
    pub factors: Vec<&'static str>,
    pub trials: u64,
    pub seed: u64,
    /// RMS errors per factor, level and estimator (NaN, where nothing succeeded, is null).
    pub rows: &'a [SummaryRow],
}
