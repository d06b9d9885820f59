//! What the data determine: the singular values of the whitened Jacobian at the solution (the
//! square roots of the eigenvalues of J^T Info J), with the angles scaled to mm at the markers'
//! reach so that every parameter is a length. A direction whose singular value is below the
//! noise floor is named by the parameters it mixes.

use nalgebra::{DMatrix, Vector3};

use super::model::{ChainState, JointKind, Layout};
use super::problem::ChainProblem;
use crate::geometry::normal_basis;

/// A direction that all the data together determine worse than one sample of one marker
/// determines a coordinate (its whitened singular value below 1) is not determined.
pub const NOISE_FLOOR: f64 = 1.0;
/// Below this fraction of the largest singular value a direction is numerically null,
/// whatever the noise (exact data).
const NULL_FRACTION: f64 = 1e-9;
/// A parameter is named in a direction it carries at least this share of (squared).
const NAMED_SHARE: f64 = 0.1;

/// One parameter, in words.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The joint it belongs to (`None` for a marker's).
    pub joint: Option<u32>,
    pub words: String,
}

/// A direction in parameter space the data do not determine.
#[derive(Debug, Clone, PartialEq)]
pub struct WeakDirection {
    pub singular_value: f64,
    /// Each parameter it mixes, with its share (squared component, largest first).
    pub parameters: Vec<(Parameter, f64)>,
}

impl WeakDirection {
    /// The direction in a sentence.
    pub fn words(&self) -> String {
        let mixed: Vec<String> = self
            .parameters
            .iter()
            .map(|(p, share)| format!("{} ({:.0}%)", p.words, 100.0 * share))
            .collect();
        format!(
            "{} is not determined (singular value {:.3e} of the whitened Jacobian, below the noise floor {NOISE_FLOOR})",
            mixed.join(" mixed with "),
            self.singular_value
        )
    }

    /// The joint carrying the largest share of this direction, if joints carry any of it.
    pub fn main_joint(&self) -> Option<u32> {
        let mut shares: Vec<(u32, f64)> = Vec::new();
        for (p, share) in &self.parameters {
            if let Some(joint) = p.joint {
                match shares.iter_mut().find(|(j, _)| *j == joint) {
                    Some(slot) => slot.1 += share,
                    None => shares.push((joint, *share)),
                }
            }
        }
        shares
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(j, _)| j)
    }
}

/// The identifiability of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Identifiability {
    /// Largest first, of the whitened Jacobian with angles as mm at `reach_mm`.
    pub singular_values: Vec<f64>,
    /// Largest over smallest singular value.
    pub condition: f64,
    /// The RMS distance of the observations from their centre: the length an angle is
    /// scaled by.
    pub reach_mm: f64,
    pub weak: Vec<WeakDirection>,
}

fn vector_words(v: &Vector3<f64>) -> String {
    format!("({:.2}, {:.2}, {:.2})", v.x, v.y, v.z)
}

/// Every parameter of `layout`, in words, in order.
pub fn parameters(problem: &ChainProblem, state: &ChainState, layout: &Layout) -> Vec<Parameter> {
    let mut names = vec![
        Parameter {
            joint: None,
            words: String::new(),
        };
        layout.len
    ];
    for (j, joint) in state.joints.iter().enumerate() {
        let number = problem.joints[j].joint;
        let basis = normal_basis(&joint.direction);
        if let Some(first) = layout.line[j] {
            for (i, w) in basis.iter().enumerate() {
                names[first + i] = Parameter {
                    joint: Some(number),
                    words: format!(
                        "joint {number}'s axis direction tilted towards {}",
                        vector_words(w)
                    ),
                };
                if joint.kind == JointKind::Revolute {
                    names[first + 2 + i] = Parameter {
                        joint: Some(number),
                        words: format!("joint {number}'s axis position along {}", vector_words(w)),
                    };
                }
            }
        }
        if let Some(gain) = layout.gain[j] {
            names[gain] = Parameter {
                joint: Some(number),
                words: format!("joint {number}'s gain"),
            };
        }
    }
    for (i, name) in problem.marker_names.iter().enumerate() {
        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
            names[layout.markers + 3 * i + c] = Parameter {
                joint: None,
                words: format!("marker {name}'s home {axis}"),
            };
        }
    }
    names
}

/// The scale of each parameter that makes it a length: 1/reach for angles and gains.
pub fn length_scales(layout: &Layout, reach_mm: f64) -> Vec<f64> {
    let mut scales = vec![1.0; layout.len];
    for (line, gain) in layout.line.iter().zip(&layout.gain) {
        if let Some(first) = line {
            scales[*first] = 1.0 / reach_mm;
            scales[first + 1] = 1.0 / reach_mm;
        }
        if let Some(gain) = gain {
            scales[*gain] = 1.0 / reach_mm;
        }
    }
    scales
}

/// The RMS distance of the observed positions from their mean (at least 1 mm).
pub fn reach_mm(problem: &ChainProblem) -> f64 {
    let n = problem.observations.len().max(1) as f64;
    let centre: Vector3<f64> = problem
        .observations
        .iter()
        .map(|o| o.position)
        .sum::<Vector3<f64>>()
        / n;
    let spread = problem
        .observations
        .iter()
        .map(|o| (o.position - centre).norm_squared())
        .sum::<f64>()
        / n;
    spread.sqrt().max(1.0)
}

/// The identifiability of the fit whose normal matrix (absolute information) is `normal`.
pub fn identifiability(
    normal: &DMatrix<f64>,
    parameters: &[Parameter],
    scales: &[f64],
    reach_mm: f64,
) -> Identifiability {
    let scaled = DMatrix::from_fn(normal.nrows(), normal.ncols(), |i, j| {
        normal[(i, j)] * scales[i] * scales[j]
    });
    let eigen = scaled.symmetric_eigen();
    let mut order: Vec<usize> = (0..eigen.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let singular_values: Vec<f64> = order
        .iter()
        .map(|&k| eigen.eigenvalues[k].max(0.0).sqrt())
        .collect();
    let largest = singular_values.first().copied().unwrap_or(0.0);
    let smallest = singular_values.last().copied().unwrap_or(0.0);
    let weak = order
        .iter()
        .zip(&singular_values)
        .filter(|(_, s)| **s < NOISE_FLOOR || **s < NULL_FRACTION * largest)
        .map(|(&k, &s)| {
            let v = eigen.eigenvectors.column(k);
            let mut mixed: Vec<(Parameter, f64)> = (0..v.len())
                .map(|i| (parameters[i].clone(), v[i] * v[i]))
                .filter(|(_, share)| *share >= NAMED_SHARE)
                .collect();
            mixed.sort_by(|a, b| b.1.total_cmp(&a.1));
            WeakDirection {
                singular_value: s,
                parameters: mixed,
            }
        })
        .collect();
    Identifiability {
        condition: if smallest > 0.0 {
            largest / smallest
        } else {
            f64::INFINITY
        },
        singular_values,
        reach_mm,
        weak,
    }
}
