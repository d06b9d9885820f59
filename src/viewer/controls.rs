//! What the viewer's keys and mouse do, apart from any window: a state (camera, layers, pose,
//! exaggeration, joint angles, help) and the inputs that change it. The window turns winit's
//! events into [`Input`]s, and scripted input files are read into the same ones, so a script
//! drives exactly what a user does.

use std::time::SystemTime;

use glam::Vec3;

use crate::figure::EXAGGERATION;
use crate::figure::framing::View;
use crate::figure::scene::{Camera, Layer};

/// The keys the viewer knows, by the names scripts use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    Char(char),
    Left,
    Right,
    Up,
    Down,
    PageUp,
    PageDown,
    Home,
    Escape,
    F1,
    F12,
}

impl Key {
    /// A key by its script name: a letter, digit or one of `+ - [ ] , .`, or `left`, `right`,
    /// `up`, `down`, `pageup`, `pagedown`, `home`, `escape`, `f1`, `f12`.
    pub fn from_name(name: &str) -> Option<Key> {
        let mut chars = name.chars();
        if let (Some(c), None) = (chars.next(), chars.next()) {
            let c = c.to_ascii_lowercase();
            return (c.is_ascii_alphanumeric() || "+-=[],.".contains(c)).then_some(Key::Char(c));
        }
        Some(match name.to_ascii_lowercase().as_str() {
            "left" => Key::Left,
            "right" => Key::Right,
            "up" => Key::Up,
            "down" => Key::Down,
            "pageup" => Key::PageUp,
            "pagedown" => Key::PageDown,
            "home" => Key::Home,
            "escape" | "esc" => Key::Escape,
            "f1" => Key::F1,
            "f12" => Key::F12,
            _ => return None,
        })
    }
}

/// Mouse buttons that drag: left orbits, right or middle pans.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Button {
    Left,
    Middle,
    Right,
}

/// One thing the user did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    Key {
        key: Key,
        shift: bool,
    },
    /// The mouse moved by (dx, dy) pixels (y down) with `button` held.
    Drag {
        button: Button,
        dx: f32,
        dy: f32,
    },
    /// Wheel lines; positive zooms in.
    Scroll {
        lines: f32,
    },
    /// A left click (pressed and released without dragging) at pixel (x, y) of the view:
    /// selects the joint whose axis is there.
    Click {
        x: f32,
        y: f32,
    },
}

/// What the window has to do after an input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Effect {
    /// Nothing changed.
    None,
    /// Draw again (the camera moved, the help was toggled).
    Redraw,
    /// The shown layers or pose changed: filter the scene again.
    Refilter,
    /// The exaggeration or a joint angle changed: build the scene again.
    Rebuild,
    /// Frame the scene with this preset (the window knows the scene and its size).
    Frame(View),
    /// Write the PNG `render` would write for this camera and size.
    Screenshot,
    /// Write the window's next frame as it shows it, panels included.
    WindowScreenshot,
    /// Select the joint whose axis is under this pixel (the window knows the scene).
    Pick {
        x: f32,
        y: f32,
    },
    Quit,
}

/// Degrees a key press orbits, and a pixel of drag.
const ORBIT_KEY_DEG: f32 = 5.0;
const ORBIT_PIXEL_DEG: f32 = 0.3;
/// How far a key press pans, as a share of the view's height.
const PAN_KEY_SHARE: f32 = 0.05;
/// Each wheel line or zoom key moves the eye this much closer.
const ZOOM_STEP: f32 = 0.9;
/// Degrees a joint key turns a joint (with shift: a tenth).
const JOINT_KEY_DEG: f64 = 5.0;
/// Elevation stays short of straight up or down while orbiting, where azimuth is undefined.
const MAX_ELEVATION_DEG: f32 = 89.0;

/// The keys, as the help overlay lists them.
pub const HELP: &[&str] = &[
    "mouse: left drag orbit, right or middle drag pan, wheel zoom",
    "arrows orbit; shift+arrows pan; + and - zoom",
    "1 iso  2 front  3 side  4 top  5 wrist (framed)",
    "r robot  n nominal  c calibrated  m markers",
    "b cube  g grid  l labels  e errors  o ghost",
    ", and . markers of one pose / all poses",
    "] and [ exaggerate deviations x2 / /2",
    "j and shift+j select a joint",
    "pageup and pagedown turn it 5 deg (shift: 0.5)",
    "home: all joints back to the measured pose",
    "click an axis: select its joint; p show or hide the panels",
    "s or f12 screenshot (shift+s: the window, panels too)",
    "h or f1 this help   q or esc quit",
];

/// Everything the inputs change.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewState {
    pub camera: Camera,
    /// Window size in pixels (pans move by pixels).
    pub size: (u32, u32),
    pub layers: Vec<Layer>,
    /// Only the markers of this pose, or all.
    pub pose: Option<usize>,
    /// How many poses there are to step through.
    pub poses: usize,
    pub exaggerate: f64,
    pub q_deg: Vec<f64>,
    /// The joint angles the report was measured at.
    pub home_deg: Vec<f64>,
    /// The selected joint, an index into `q_deg`.
    pub joint: usize,
    pub help: bool,
    /// The side panel (calibration tables, layers, sliders, files) is shown.
    pub panels: bool,
}

impl ViewState {
    pub fn apply(&mut self, input: Input) -> Effect {
        match input {
            Input::Drag {
                button: Button::Left,
                dx,
                dy,
            } => {
                self.orbit(-dx * ORBIT_PIXEL_DEG, dy * ORBIT_PIXEL_DEG);
                Effect::Redraw
            }
            Input::Drag { dx, dy, .. } => {
                self.pan(dx, dy);
                Effect::Redraw
            }
            Input::Scroll { lines } => {
                self.zoom(ZOOM_STEP.powf(lines));
                Effect::Redraw
            }
            Input::Click { x, y } => Effect::Pick { x, y },
            Input::Key { key, shift } => self.key(key, shift),
        }
    }

    /// Selects joint `number` (1 at the base) of the model, if it has it.
    pub fn select(&mut self, number: u32) -> Effect {
        match (number as usize).checked_sub(1) {
            Some(index) if index < self.q_deg.len() => {
                self.joint = index;
                Effect::Redraw
            }
            _ => Effect::None,
        }
    }

    fn key(&mut self, key: Key, shift: bool) -> Effect {
        let pan_pixels = self.size.1 as f32 * PAN_KEY_SHARE;
        match key {
            Key::Left | Key::Right | Key::Up | Key::Down if shift => {
                let (dx, dy) = match key {
                    Key::Left => (pan_pixels, 0.0),
                    Key::Right => (-pan_pixels, 0.0),
                    Key::Up => (0.0, pan_pixels),
                    _ => (0.0, -pan_pixels),
                };
                self.pan(dx, dy);
                Effect::Redraw
            }
            Key::Left => self.orbited(-ORBIT_KEY_DEG, 0.0),
            Key::Right => self.orbited(ORBIT_KEY_DEG, 0.0),
            Key::Up => self.orbited(0.0, ORBIT_KEY_DEG),
            Key::Down => self.orbited(0.0, -ORBIT_KEY_DEG),
            Key::PageUp | Key::PageDown => {
                let step = if shift {
                    JOINT_KEY_DEG / 10.0
                } else {
                    JOINT_KEY_DEG
                };
                let sign = if key == Key::PageUp { 1.0 } else { -1.0 };
                match self.q_deg.get_mut(self.joint) {
                    Some(q) => {
                        *q = crate::geometry::wrap_deg(*q + sign * step);
                        Effect::Rebuild
                    }
                    None => Effect::None,
                }
            }
            Key::Home => {
                if self.q_deg == self.home_deg {
                    return Effect::None;
                }
                self.q_deg = self.home_deg.clone();
                Effect::Rebuild
            }
            Key::Escape => Effect::Quit,
            Key::F1 => self.toggle_help(),
            Key::F12 => Effect::Screenshot,
            Key::Char(c) => self.char_key(c, shift),
        }
    }

    fn char_key(&mut self, c: char, shift: bool) -> Effect {
        let layer = match c {
            'r' => Some(Layer::Robot),
            'n' => Some(Layer::Nominal),
            'c' => Some(Layer::Calibrated),
            'm' => Some(Layer::Markers),
            'b' => Some(Layer::Cube),
            'g' => Some(Layer::Grid),
            'l' => Some(Layer::Labels),
            'e' => Some(Layer::Errors),
            'o' => Some(Layer::Ghost),
            _ => None,
        };
        if let Some(layer) = layer {
            match self.layers.iter().position(|l| *l == layer) {
                Some(i) => {
                    self.layers.remove(i);
                }
                None => self.layers.push(layer),
            }
            return Effect::Refilter;
        }
        match c {
            '1' => Effect::Frame(View::Iso),
            '2' => Effect::Frame(View::Front),
            '3' => Effect::Frame(View::Side),
            '4' => Effect::Frame(View::Top),
            '5' => Effect::Frame(View::Wrist),
            '+' | '=' => {
                self.zoom(ZOOM_STEP);
                Effect::Redraw
            }
            '-' => {
                self.zoom(1.0 / ZOOM_STEP);
                Effect::Redraw
            }
            '.' | ',' if self.poses == 0 => Effect::None,
            // Cycle all -> 0 -> 1 -> ... -> last -> all (',' the other way).
            '.' => {
                self.pose = match self.pose {
                    None => Some(0),
                    Some(p) if p + 1 < self.poses => Some(p + 1),
                    Some(_) => None,
                };
                Effect::Refilter
            }
            ',' => {
                self.pose = match self.pose {
                    None => Some(self.poses - 1),
                    Some(0) => None,
                    Some(p) => Some(p - 1),
                };
                Effect::Refilter
            }
            ']' => self.exaggerated(2.0),
            '[' => self.exaggerated(0.5),
            'j' if !self.q_deg.is_empty() => {
                let n = self.q_deg.len();
                self.joint = if shift {
                    (self.joint + n - 1) % n
                } else {
                    (self.joint + 1) % n
                };
                Effect::Redraw
            }
            's' if shift => Effect::WindowScreenshot,
            's' => Effect::Screenshot,
            'p' => {
                self.panels = !self.panels;
                Effect::Redraw
            }
            'h' => self.toggle_help(),
            'q' => Effect::Quit,
            _ => Effect::None,
        }
    }

    fn toggle_help(&mut self) -> Effect {
        self.help = !self.help;
        Effect::Redraw
    }

    /// Deviations scaled by `factor`, kept within [`EXAGGERATION`] (1 is true size).
    fn exaggerated(&mut self, factor: f64) -> Effect {
        let next = (self.exaggerate * factor).clamp(*EXAGGERATION.start(), *EXAGGERATION.end());
        if next == self.exaggerate {
            return Effect::None;
        }
        self.exaggerate = next;
        Effect::Rebuild
    }

    fn orbited(&mut self, azimuth_deg: f32, elevation_deg: f32) -> Effect {
        self.orbit(azimuth_deg, elevation_deg);
        Effect::Redraw
    }

    /// Turns the eye about the target: azimuth about z, elevation towards z.
    pub fn orbit(&mut self, azimuth_deg: f32, elevation_deg: f32) {
        let offset = self.camera.eye - self.camera.target;
        let distance = offset.length();
        if distance <= 0.0 {
            return;
        }
        let elevation = (offset.z / distance).clamp(-1.0, 1.0).asin().to_degrees();
        let azimuth = offset.y.atan2(offset.x).to_degrees();
        let elevation = (elevation + elevation_deg).clamp(-MAX_ELEVATION_DEG, MAX_ELEVATION_DEG);
        let (azimuth, elevation) = ((azimuth + azimuth_deg).to_radians(), elevation.to_radians());
        self.camera.eye = self.camera.target
            + Vec3::new(
                elevation.cos() * azimuth.cos(),
                elevation.cos() * azimuth.sin(),
                elevation.sin(),
            ) * distance;
    }

    /// Moves eye and target together so that what was under the cursor at the target's depth
    /// follows the cursor by (dx, dy) pixels.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let distance = (self.camera.eye - self.camera.target).length();
        let metres_per_pixel = 2.0 * distance * (self.camera.fov_y_deg.to_radians() * 0.5).tan()
            / self.size.1.max(1) as f32;
        let right = self.camera.right();
        let forward = (self.camera.target - self.camera.eye).normalize_or_zero();
        let up = right.cross(forward);
        let shift = (-right * dx + up * dy) * metres_per_pixel;
        self.camera.eye += shift;
        self.camera.target += shift;
    }

    /// Moves the eye towards the target to `factor` times its distance.
    pub fn zoom(&mut self, factor: f32) {
        let offset = self.camera.eye - self.camera.target;
        let distance = (offset.length() * factor).clamp(0.01, 1e4);
        self.camera.eye = self.camera.target + offset.normalize_or_zero() * distance;
    }

    /// The joint selection and angles, for the window's title.
    pub fn status(&self) -> String {
        let mut parts = Vec::new();
        if let Some(q) = self.q_deg.get(self.joint) {
            parts.push(format!("J{} {q:+.1} deg", self.joint + 1));
        }
        if self.exaggerate != 1.0 {
            parts.push(format!("deviations x{}", self.exaggerate));
        }
        if let Some(p) = self.pose {
            parts.push(format!("markers of pose {p}"));
        }
        parts.join(", ")
    }
}

/// What the files on disk are doing, for the panels.
#[derive(Debug, Clone, PartialEq)]
pub struct FileState {
    /// When the files on screen were loaded.
    pub loaded_at: SystemTime,
    /// How often they were reloaded since the viewer started.
    pub reloads: u32,
    /// A reload that failed: the last good files stay on screen until it is fixed.
    pub error: Option<String>,
}

/// When the panels must be laid out again, and how often they were. The panels show all of
/// the state but the camera, and the files: an orbit, a pan or a zoom changes neither, so its
/// frames reuse the panels' last drawing instead of running egui's layout, tessellation and
/// upload again (on lavapipe they cost more than the figure itself).
#[derive(Debug, Default)]
pub struct PanelPasses {
    /// What the last pass showed: the state with its camera left out, and the files.
    shown: Option<(ViewState, FileState)>,
    passes: u32,
}

impl PanelPasses {
    /// Whether a pass is due for `state` and `files`: they changed since the last pass, or
    /// there is `input` for the panels (a pointer over them, or a pass egui asked for).
    pub fn due(&self, state: &ViewState, files: &FileState, input: bool) -> bool {
        input
            || self.shown.as_ref().is_none_or(|(shown, shown_files)| {
                shown_files != files || !same_but_camera(shown, state)
            })
    }

    /// Notes a pass that showed `state` and `files`.
    pub fn ran(&mut self, state: &ViewState, files: &FileState) {
        self.shown = Some((state.clone(), files.clone()));
        self.passes += 1;
    }

    /// How many passes ran.
    pub fn count(&self) -> u32 {
        self.passes
    }
}

/// Whether `a` and `b` differ at most in their camera.
fn same_but_camera(a: &ViewState, b: &ViewState) -> bool {
    let ViewState {
        camera: _,
        size,
        layers,
        pose,
        poses,
        exaggerate,
        q_deg,
        home_deg,
        joint,
        help,
        panels,
    } = a;
    (
        size, layers, pose, poses, exaggerate, q_deg, home_deg, joint, help, panels,
    ) == (
        &b.size,
        &b.layers,
        &b.pose,
        &b.poses,
        &b.exaggerate,
        &b.q_deg,
        &b.home_deg,
        &b.joint,
        &b.help,
        &b.panels,
    )
}
