//! The whole chain as a product of exponentials in the measurement frame, and its analytic
//! Jacobian. A marker at home `p` is seen at configuration q at
//! `x(q) = T_1(t_1) T_2(t_2) ... T_J(t_J) p`, with `t_j = g_j (q_j - q0_j)` and `T_j` the
//! motion of joint j about (revolute) or along (prismatic) its line at home, joint 1 nearest
//! the base. Directions live on the sphere: each step moves them in the plane normal to them
//! (two parameters, [`normal_basis`]) and normalises again (a retraction); a revolute line's
//! point moves in that plane too (its position along the line is no parameter).

use nalgebra::{DVector, Matrix3, Vector3};

use crate::geometry::{normal_basis, rotation_about};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about its line; its turn is in radians.
    Revolute,
    /// Slides along its direction; its travel is in mm.
    Prismatic,
}

impl JointKind {
    /// Parameters of the joint's line: 4 for a line, 2 for a direction.
    pub fn line_parameters(self) -> usize {
        match self {
            JointKind::Revolute => 4,
            JointKind::Prismatic => 2,
        }
    }
}

/// One joint of the model at home.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    pub kind: JointKind,
    /// Unit direction; a positive turn is right-handed about it (or travels along it).
    pub direction: Vector3<f64>,
    /// A point of the line (revolute joints; unused for prismatic ones), mm.
    pub point: Vector3<f64>,
    /// Actual over commanded motion.
    pub gain: f64,
}

impl JointState {
    /// The rotation and the image of `y` under this joint turned by `turn` (gain applied).
    fn motion(&self, turn: f64, y: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
        let theta = self.gain * turn;
        match self.kind {
            JointKind::Revolute => {
                let rotation = rotation_about(&self.direction, theta);
                (rotation, rotation * (y - self.point) + self.point)
            }
            JointKind::Prismatic => (Matrix3::identity(), y + self.direction * theta),
        }
    }
}

/// Where each joint's and each marker's parameters sit in the parameter vector: held joints
/// have none.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Per joint: the first of its line parameters, `None` for a held joint.
    pub line: Vec<Option<usize>>,
    /// Per joint: its gain's index, when gains are fitted and the joint is free.
    pub gain: Vec<Option<usize>>,
    /// Index of marker 0's x; markers follow, 3 each.
    pub markers: usize,
    pub len: usize,
}

impl Layout {
    pub fn new(joints: &[JointState], free: &[bool], gains: bool, markers: usize) -> Layout {
        let mut next = 0;
        let mut line = Vec::with_capacity(joints.len());
        let mut gain = Vec::with_capacity(joints.len());
        for (joint, &free) in joints.iter().zip(free) {
            if free {
                line.push(Some(next));
                next += joint.kind.line_parameters();
                gain.push(gains.then(|| {
                    next += 1;
                    next - 1
                }));
            } else {
                line.push(None);
                gain.push(None);
            }
        }
        Layout {
            line,
            gain,
            markers: next,
            len: next + 3 * markers,
        }
    }
}

/// The current estimate of every joint and every marker's home position.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainState {
    pub joints: Vec<JointState>,
    pub markers: Vec<Vector3<f64>>,
}

/// The model's position of one marker at one configuration, and the derivatives of that
/// position: one `(parameter index, column)` per parameter it depends on.
pub struct Prediction {
    pub position: Vector3<f64>,
    pub columns: Vec<(usize, Vector3<f64>)>,
}

impl ChainState {
    /// Where marker `marker` is at the configuration with joint turns `turns` (commanded,
    /// before the gains), without derivatives.
    pub fn position(&self, turns: &[f64], marker: usize) -> Vector3<f64> {
        self.joints
            .iter()
            .zip(turns)
            .rev()
            .fold(self.markers[marker], |y, (joint, &turn)| {
                if turn == 0.0 {
                    y
                } else {
                    joint.motion(turn, &y).1
                }
            })
    }

    /// The rigid motion of the whole chain at `turns` applied backwards to `x`: the home
    /// position of a point seen at `x`.
    pub fn home_of(&self, turns: &[f64], x: &Vector3<f64>) -> Vector3<f64> {
        self.joints
            .iter()
            .zip(turns)
            .fold(*x, |y, (joint, &turn)| joint.inverse(turn, &y))
    }

    /// [`ChainState::position`] with its analytic derivatives under `layout`.
    pub fn predict(&self, layout: &Layout, turns: &[f64], marker: usize) -> Prediction {
        let count = self.joints.len();
        // The point entering each joint's motion, from the tip down.
        let mut entering = vec![Vector3::zeros(); count];
        let mut rotations = vec![Matrix3::identity(); count];
        let mut y = self.markers[marker];
        for j in (0..count).rev() {
            entering[j] = y;
            if turns[j] != 0.0 {
                let (rotation, image) = self.joints[j].motion(turns[j], &y);
                rotations[j] = rotation;
                y = image;
            }
        }
        let mut columns = Vec::with_capacity(layout.len.min(5 * count + 3));
        // The rotation of the joints before j (nearer the base).
        let mut before = Matrix3::identity();
        for j in 0..count {
            let turn = turns[j];
            let joint = &self.joints[j];
            if let (Some(first), true) = (layout.line[j], turn != 0.0) {
                let theta = joint.gain * turn;
                let basis = normal_basis(&joint.direction);
                match joint.kind {
                    JointKind::Revolute => {
                        let (sin, cos) = theta.sin_cos();
                        let e = joint.direction;
                        let q = entering[j] - joint.point;
                        for (i, w) in basis.iter().enumerate() {
                            let tilt =
                                w.cross(&q) * sin + (w * e.dot(&q) + e * w.dot(&q)) * (1.0 - cos);
                            columns.push((first + i, before * tilt));
                            columns.push((first + 2 + i, before * (w - rotations[j] * w)));
                        }
                        if let Some(gain) = layout.gain[j] {
                            let turned = rotations[j] * q;
                            columns.push((gain, before * e.cross(&turned) * turn));
                        }
                    }
                    JointKind::Prismatic => {
                        for (i, w) in basis.iter().enumerate() {
                            columns.push((first + i, before * w * theta));
                        }
                        if let Some(gain) = layout.gain[j] {
                            columns.push((gain, before * joint.direction * turn));
                        }
                    }
                }
            }
            before *= rotations[j];
        }
        let m = layout.markers + 3 * marker;
        for c in 0..3 {
            columns.push((m + c, before.column(c).into_owned()));
        }
        Prediction {
            position: y,
            columns,
        }
    }

    /// The state moved by the step `delta` under `layout`: directions and points along their
    /// normal basis, then normalised; gains and markers added.
    pub fn stepped(&self, layout: &Layout, delta: &DVector<f64>) -> ChainState {
        let mut next = self.clone();
        for (j, joint) in next.joints.iter_mut().enumerate() {
            let Some(first) = layout.line[j] else {
                continue;
            };
            let [b0, b1] = normal_basis(&joint.direction);
            let tilted = joint.direction + b0 * delta[first] + b1 * delta[first + 1];
            if joint.kind == JointKind::Revolute {
                joint.point += b0 * delta[first + 2] + b1 * delta[first + 3];
            }
            joint.direction = tilted.normalize();
            if let Some(gain) = layout.gain[j] {
                joint.gain += delta[gain];
            }
        }
        for (i, marker) in next.markers.iter_mut().enumerate() {
            let m = layout.markers + 3 * i;
            *marker += Vector3::new(delta[m], delta[m + 1], delta[m + 2]);
        }
        next
    }
}

impl JointState {
    /// The point that this joint turned by `turn` takes to `x`.
    fn inverse(&self, turn: f64, x: &Vector3<f64>) -> Vector3<f64> {
        let theta = self.gain * turn;
        match self.kind {
            JointKind::Revolute => {
                rotation_about(&self.direction, -theta) * (x - self.point) + self.point
            }
            JointKind::Prismatic => x - self.direction * theta,
        }
    }
}
