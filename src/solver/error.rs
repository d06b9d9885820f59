//! Why a joint cannot be calibrated from its data. The messages say what is wrong in the
//! data and what to measure instead; the command line adds which of its options to try.

use super::RejectedPose;

/// A joint that cannot be calibrated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("joint {joint}: {}\n  hint: {}", problem.message(), problem.hint())]
pub struct SolveError {
    pub joint: u32,
    pub problem: JointProblem,
}

/// What is wrong with a joint's data.
#[derive(Debug, Clone, PartialEq)]
pub enum JointProblem {
    /// Fewer markers in the reference pose than the method needs.
    TooFewMarkers { found: usize, needed: usize },
    /// The paper's method: the markers are nearly in one plane (or on one line).
    FlatCloud {
        condition: f64,
        singular_values: [f64; 3],
        max_condition: f64,
    },
    /// The optimal rotation: the markers are nearly on one line.
    LineCloud {
        singular_values: [f64; 3],
        max_condition: f64,
    },
    /// No two poses agree on the inter-marker distances.
    NotRigid { rejected: Vec<RejectedPose> },
    /// Every pose was rejected.
    NoUsablePose { rejected: Vec<RejectedPose> },
    /// The per-pose directions sum to zero.
    DirectionsCancel,
    /// The stacked system for the axis point is singular.
    SingularAxisPoint,
    /// The maximum-likelihood fit has more unknowns than the data determine.
    Underdetermined,
    /// An iterative fit was still moving at its iteration bound.
    NotConverged {
        /// Which loop of the fit.
        fit: &'static str,
        iterations: usize,
        /// The constant of `axiscal::limits` that bounds it.
        limit: &'static str,
    },
    /// The whole-chain fit: a sweep pose without a commanded angle.
    NoCommandedAngles { pose: u32 },
    /// The joint turned less than the minimum rotation over all the data.
    NotMoved { range_deg: f64, min_deg: f64 },
    /// The data leave the joint's axis undetermined (a marker on it, or no motion that shows it).
    Unobservable { direction: String },
    /// The whole-chain fit has no start for a joint seen only in general configurations.
    NoStart,
}

impl JointProblem {
    /// What is wrong.
    pub fn message(&self) -> String {
        match self {
            JointProblem::TooFewMarkers { found, needed } => format!(
                "only {found} marker(s) in the reference pose 0; this method needs at least {needed} markers not in one {}",
                if *needed == 4 { "plane" } else { "line" }
            ),
            JointProblem::FlatCloud {
                condition,
                singular_values: s,
                max_condition,
            } => format!(
                "the markers are nearly in one plane (or on one line): the centred marker cloud has condition {condition:.1} \
                 (singular values {:.2}, {:.2}, {:.3} mm), above max_condition {max_condition}; least squares for Q amplifies \
                 noise in the thin direction by about this factor (the failure of the paper's flat 12-LED plate)",
                s[0], s[1], s[2]
            ),
            JointProblem::LineCloud {
                singular_values: s,
                max_condition,
            } => format!(
                "the markers are nearly on one line: the centred marker cloud has singular values {:.2}, {:.3}, {:.3} mm \
                 (ratio of the two largest above max_condition {max_condition}); a rotation about that line is not observable",
                s[0], s[1], s[2]
            ),
            JointProblem::NotRigid { rejected } => format!(
                "no two poses agree on the distances between the markers:\n    {}",
                pose_reasons(rejected)
            ),
            JointProblem::NoUsablePose { rejected } => {
                format!("no pose could be used:\n    {}", pose_reasons(rejected))
            }
            JointProblem::DirectionsCancel => "the per-pose axis directions cancel out".to_string(),
            JointProblem::SingularAxisPoint => "the axis point system is singular".to_string(),
            JointProblem::Underdetermined => "the maximum-likelihood fit has no unique solution (too few observations for its unknowns)".to_string(),
            JointProblem::NotConverged {
                fit,
                iterations,
                limit,
            } => format!(
                "the maximum-likelihood fit did not converge: its {fit} was still moving after {iterations} iterations (limits::{limit}), so its last iterate is no answer"
            ),
            JointProblem::NoCommandedAngles { pose } => format!(
                "pose {pose} has no commanded angle (angle_deg): the whole-chain fit predicts every configuration from its angles"
            ),
            JointProblem::NotMoved { range_deg, min_deg } => format!(
                "the joint turned only {range_deg:.3} deg over all the data, less than min_rotation_deg {min_deg}: its axis is not determined, so it was not solved"
            ),
            JointProblem::Unobservable { direction } => format!(
                "the data do not determine this joint's axis, so it was not solved: {direction}"
            ),
            JointProblem::NoStart => "the joint has no sweep that fixes a start (a circle of at least 3 angles) and no nominal model to start from".to_string(),
        }
    }

    /// What to do about it.
    pub fn hint(&self) -> &'static str {
        match self {
            JointProblem::TooFewMarkers { .. } => {
                "mount more markers on the bracket, or check that pose 0 of this joint saw them all; the paper's method needs 4 markers not in one plane, while kabsch and ml take 3 (a laser tracker's three reflectors); with 1 or 2 markers solve with --method chain, which fits each marker's circle with the commanded angles"
            }
            JointProblem::FlatCloud { .. } | JointProblem::LineCloud { .. } => {
                "use a bracket with depth, like the paper's bent T-bracket, or raise the max_condition limit if you accept the noise"
            }
            JointProblem::NotRigid { .. } => {
                "check the marker labels of every pose; the bracket must not move on the flange; a camera that sees depth worse than across needs its noise model (the rigidity check scales each distance by it)"
            }
            JointProblem::NoUsablePose { .. } => {
                "see the reasons above; each joint needs pose 0 and at least one pose turned from it"
            }
            JointProblem::DirectionsCancel => {
                "check the angle_deg column: poses commanded in both directions must be signed"
            }
            JointProblem::SingularAxisPoint => {
                "the poses must turn about the axis by a measurable angle"
            }
            JointProblem::Underdetermined => {
                "measure more poses or more markers, or use a per-pose estimator (kabsch)"
            }
            JointProblem::NotConverged { .. } => {
                "the data fit no single rotation axis well: check the marker labels and the angle_deg column, try --robust cauchy against outliers, or solve with --method kabsch, which does not iterate"
            }
            JointProblem::NoCommandedAngles { .. } => {
                "give every pose its angle_deg, or solve with --method ml, which fits each pose's angle"
            }
            JointProblem::NotMoved { .. } => {
                "turn the joint further in the measurements, or lower --min-rotation-deg"
            }
            JointProblem::Unobservable { .. } => {
                "mount a marker off this joint's axis (a marker on the axis does not move when it turns), or measure configurations that move it"
            }
            JointProblem::NoStart => {
                "sweep the joint alone (one joint at a time), or give the nominal model with --model FILE.urdf"
            }
        }
    }
}

fn pose_reasons(rejected: &[RejectedPose]) -> String {
    rejected
        .iter()
        .map(|r| format!("pose {}: {}", r.pose, r.reason))
        .collect::<Vec<_>>()
        .join("\n    ")
}

/// Why distances between markers show a swapped or moved marker.
pub(crate) fn rigidity_reason(
    markers: &[String],
    largest_change_mm: f64,
    change_std_mm: f64,
    disagrees_with: usize,
    compared_with: usize,
) -> String {
    format!(
        "distances from marker(s) {} differ from {disagrees_with} of the {compared_with} consistent poses by up to \
         {largest_change_mm:.3} mm ({:.1} times that change's standard deviation of {change_std_mm:.3} mm under the noise model): \
         a swapped, moved or misidentified marker",
        markers.join(", "),
        largest_change_mm / change_std_mm.max(f64::MIN_POSITIVE)
    )
}
