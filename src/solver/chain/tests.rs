use nalgebra::{DVector, Vector3};

use super::model::{ChainState, JointKind, JointState, Layout};
use super::problem::{ChainJoint, ChainObservation, ChainProblem, Configuration, Source};
use super::{ChainOptions, solve_chain};
use crate::geometry::{Line, angle_between};
use crate::solver::JointProblem;

/// Three revolute joints and a prismatic one, none at the origin, none parallel.
fn joints() -> Vec<JointState> {
    let revolute = |direction: Vector3<f64>, point: Vector3<f64>| JointState {
        kind: JointKind::Revolute,
        direction: direction.normalize(),
        point,
        gain: 1.0,
    };
    vec![
        revolute(
            Vector3::new(0.1, 0.05, 1.0),
            Vector3::new(100.0, -20.0, 0.0),
        ),
        JointState {
            kind: JointKind::Prismatic,
            direction: Vector3::new(0.2, 1.0, -0.1).normalize(),
            point: Vector3::zeros(),
            gain: 1.0,
        },
        revolute(
            Vector3::new(1.0, -0.1, 0.2),
            Vector3::new(50.0, 300.0, 400.0),
        ),
        revolute(
            Vector3::new(-0.05, 1.0, 0.3),
            Vector3::new(80.0, 320.0, 600.0),
        ),
    ]
}

const MARKERS: [[f64; 3]; 2] = [[150.0, 330.0, 700.0], [60.0, 400.0, 720.0]];

/// Pseudo-random configurations (radians; mm for the prismatic joint), exact observations.
fn exact_problem(configurations: usize) -> (ChainProblem, ChainState) {
    let state = ChainState {
        joints: joints(),
        markers: MARKERS.iter().map(|m| Vector3::from(*m)).collect(),
    };
    let kinds = state.joints.iter().map(|j| j.kind);
    let mut problem = ChainProblem {
        joints: kinds
            .enumerate()
            .map(|(i, kind)| ChainJoint {
                joint: i as u32 + 1,
                kind,
            })
            .collect(),
        marker_names: vec!["A".into(), "B".into()],
        configurations: Vec::new(),
        observations: Vec::new(),
        left_out: Vec::new(),
    };
    for k in 0..configurations {
        let turns: Vec<f64> = (0..4)
            .map(|j| {
                let wave = ((k * 7 + j * 3) as f64 * 1.3).sin();
                if j == 1 { 80.0 * wave } else { 0.8 * wave }
            })
            .collect();
        for marker in 0..2 {
            problem.observations.push(ChainObservation {
                configuration: k,
                marker,
                position: state.position(&turns, marker),
                effective_samples: 1.0,
            });
        }
        problem.configurations.push(Configuration {
            source: Source::General { pose: k as u32 },
            turns,
        });
    }
    (problem, state)
}

#[test]
fn the_analytic_jacobian_matches_central_differences() {
    let (problem, mut state) = exact_problem(5);
    for joint in &mut state.joints {
        joint.gain = 1.03;
    }
    let layout = Layout::new(&state.joints, &[true; 4], true, 2);
    assert_eq!(layout.len, 5 + 3 + 5 + 5 + 6);
    for configuration in &problem.configurations {
        for marker in 0..2 {
            let analytic = state.predict(&layout, &configuration.turns, marker);
            for index in 0..layout.len {
                let h = 1e-6;
                let mut delta = DVector::zeros(layout.len);
                delta[index] = h;
                let plus = state
                    .stepped(&layout, &delta)
                    .position(&configuration.turns, marker);
                delta[index] = -h;
                let minus = state
                    .stepped(&layout, &delta)
                    .position(&configuration.turns, marker);
                let numeric = (plus - minus) / (2.0 * h);
                let column = analytic
                    .columns
                    .iter()
                    .find(|(i, _)| *i == index)
                    .map_or_else(Vector3::zeros, |(_, c)| *c);
                assert!(
                    (column - numeric).norm() < 1e-5 * (1.0 + numeric.norm()),
                    "parameter {index}: analytic {column} numeric {numeric}"
                );
            }
            assert!(
                (analytic.position - state.position(&configuration.turns, marker)).norm() < 1e-12
            );
        }
    }
}

#[test]
fn exact_general_configurations_give_revolute_and_prismatic_joints_exactly() {
    let (problem, truth) = exact_problem(30);
    let starts: Vec<Result<Line, JointProblem>> = truth
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let tilt = Vector3::new(0.02, -0.03, 0.01) * (i as f64 + 1.0);
            Ok(Line::new(
                j.point + Vector3::new(2.0, -1.0, 1.5),
                j.direction + tilt,
            ))
        })
        .collect();
    let fit = solve_chain(&problem, &starts, &ChainOptions::default()).expect("solves");
    assert!(fit.failed.is_empty(), "{:?}", fit.failed);
    for (solved, true_joint) in fit.joints.iter().zip(&truth.joints) {
        assert!(angle_between(&solved.direction, &true_joint.direction) < 1e-9);
        if true_joint.kind == JointKind::Revolute {
            let line = Line::new(true_joint.point, true_joint.direction);
            assert!((line.nearest_point(&solved.point) - solved.point).norm() < 1e-8);
        }
    }
    for (solved, truth) in fit.markers.iter().zip(&truth.markers) {
        assert!((solved - truth).norm() < 1e-8);
    }
}

#[test]
fn a_joint_never_turned_enough_is_listed_not_solved() {
    let (mut problem, truth) = exact_problem(30);
    for c in &mut problem.configurations {
        c.turns[3] *= 0.001;
    }
    for o in &mut problem.observations {
        o.position = truth.position(&problem.configurations[o.configuration].turns, o.marker);
    }
    let starts: Vec<Result<Line, JointProblem>> = truth
        .joints
        .iter()
        .map(|j| Ok(Line::new(j.point, j.direction)))
        .collect();
    let fit = solve_chain(&problem, &starts, &ChainOptions::default()).expect("the others solve");
    assert_eq!(fit.joints.len(), 3);
    assert!(
        matches!(
            fit.failed[..],
            [crate::solver::SolveError {
                joint: 4,
                problem: JointProblem::NotMoved { .. }
            }]
        ),
        "{:?}",
        fit.failed
    );
}
