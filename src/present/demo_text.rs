//! The demo's text: the paper's tables beside every estimator's and the truth, and the
//! validation's before/after table.

use std::fmt::Write as _;

use super::cells::cell;
use super::validation_table::validation_table;
use crate::calibration::Method;
use crate::calibration::report::{DhReport, Report};
use crate::experiment::demo::{Demo, PAPER_TABLE_2};
use crate::geometry::wrap_deg;
use crate::robot::dh::DhRow;

/// A DH parameter of a report row and its standard deviation.
type Parameter = fn(&DhReport) -> (Option<f64>, Option<f64>);

/// The comparison with the paper's tables, and the validation's before/after table, for
/// people.
pub fn demo_text(demo: &Demo) -> String {
    let mut text = format!(
        "axiscal demo: the paper's experiment simulated on the Motoman AID 810 whose wrist is its Table 2 robot\n\
         (T-bracket with 5 LEDs, joints 3-6 turned 6 x 10 deg, camera noise 0.3 mm, 50 samples per pose, seed {}),\n\
         solved by every estimator. The full ml report is in report.json; `axiscal solve` prints it.\n",
        demo.seed
    );
    text.push_str(&comparison(&demo.reports, &demo.truth));
    text.push('\n');
    text.push_str(&validation_table(&demo.validation, false));
    text
}

/// The side-by-side table: Table 1, Table 2, the truth, then every estimator with its standard
/// deviation and its error against the truth.
fn comparison(reports: &[(Method, Report)], truth: &[DhRow]) -> String {
    let mut out = String::new();
    let nominal = reports[0]
        .1
        .nominal
        .as_ref()
        .map(|n| n.dh.clone())
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "\nThe paper's tables beside axiscal (estimate +- 1 sigma as reported [error against the simulated truth])"
    );
    let parameters: [(&str, Parameter, usize); 4] = [
        ("a mm", |r| (r.a_mm, r.a_std_mm), 0),
        ("b mm", |r| (r.b_mm, r.b_std_mm), 1),
        ("alpha deg", |r| (r.alpha_deg, r.alpha_std_deg), 2),
        ("theta deg", |r| (r.theta_deg, r.theta_std_deg), 3),
    ];
    for (joint, table2) in PAPER_TABLE_2 {
        let _ = writeln!(out, "  joint {joint}");
        for (name, get, index) in &parameters {
            let nominal_value = nominal
                .iter()
                .find(|r| r.joint == joint)
                .and_then(|r| get(r).0);
            let truth_row = truth.iter().find(|r| r.joint == joint);
            let truth_value =
                truth_row.and_then(|r| [r.a_mm, r.b_mm, r.alpha_deg, r.theta_deg][*index]);
            let mut line = format!(
                "    {name:>9}: Table 1 {:>7}  Table 2 {:>7}  truth {:>8}",
                cell(nominal_value, 1),
                cell(table2.get(*index).copied().flatten(), 1),
                cell(truth_value, 2)
            );
            for (method, report) in reports {
                let row = report.dh.iter().find(|r| r.joint == joint);
                let (value, std) = row.map(get).unwrap_or((None, None));
                let error = value
                    .zip(truth_value)
                    .map(|(v, t)| if *index >= 2 { wrap_deg(v - t) } else { v - t });
                let estimate = match (value, std, error) {
                    (Some(v), Some(s), Some(e)) => format!("{v:>8.2} +-{s:<5.2} [{e:>+6.2}]"),
                    (Some(v), _, _) => format!("{v:>8.2}"),
                    _ => format!("{:>8}", "*"),
                };
                let _ = write!(line, " | {:<6} {estimate:<27}", method.name());
            }
            let _ = writeln!(out, "{}", line.trim_end());
        }
    }
    out
}
