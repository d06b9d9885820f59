//! The Cramer-Rao plans of an experiment as people read them: the bounds on every axis and
//! DH parameter, one column per marker set.

use std::fmt::Write as _;

use super::cells::cell;
use crate::experiment::plan::{Experiment, Plan};

/// The plans side by side: one column per marker set.
pub fn plan_table(plans: &[Plan], experiment: &Experiment) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Cramer-Rao bounds (1 sigma; no unbiased estimator does better): joints {:?} turned {} x {} deg from home {:?} deg, \
         {} noise of {} mm per coordinate (RMS of the principal sigmas), {} sample(s) per pose",
        experiment.joints,
        experiment.steps,
        experiment.step_deg,
        experiment.home_deg,
        experiment.noise.kind(),
        experiment.noise.rms_sigma_mm(),
        experiment.samples
    );
    let header: String = plans
        .iter()
        .map(|p| format!(" | {:>22}", format!("{} ({})", p.marker_set, p.markers)))
        .collect();
    let _ = writeln!(out, "\naxis: direction deg, point mm\n  {:>12}{header}", "");
    for (i, axis) in plans[0].axes.iter().enumerate() {
        let cells: String = plans
            .iter()
            .map(|p| {
                let b = &p.axes[i];
                format!(" | {:>10.4} {:>11.3}", b.direction_std_deg, b.point_std_mm)
            })
            .collect();
        let _ = writeln!(out, "  joint {:>6}{cells}", axis.joint);
    }
    let _ = writeln!(
        out,
        "\nDH parameters: a mm, b mm, alpha deg, theta deg (the joint's zero; * = not determined)"
    );
    for (i, row) in plans[0].dh.iter().enumerate() {
        let cells: String = plans
            .iter()
            .map(|p| {
                let r = &p.dh[i];
                format!(
                    " | {:>6} {:>7} {:>7} {:>7}",
                    cell(r.a_std_mm, 3),
                    cell(r.b_std_mm, 3),
                    cell(r.alpha_std_deg, 3),
                    cell(r.theta_std_deg, 3)
                )
            })
            .collect();
        let _ = writeln!(out, "  joint {:>6}{cells}", row.joint);
    }
    out
}
