//! What the coming frames are to do besides drawing: the script's steps, played one a frame,
//! and the screenshots asked for.

use std::collections::VecDeque;
use std::path::PathBuf;

use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::render::window::Capture;
use crate::viewer::script::Step;

/// The script still to play, and a window capture waiting for its frame.
#[derive(Default)]
pub(super) struct Playback {
    pub steps: VecDeque<Step>,
    /// Frames still to wait before the next step.
    pub waiting: u32,
    /// The next frame goes to this file as the window shows it, panels included (shift+S).
    pub window_capture: Option<PathBuf>,
}

impl App {
    /// Plays the script's next step; returns a path when this frame is to be captured. A
    /// screenshot waits for the still frame: while the camera moves it stays the next step.
    pub(super) fn play_step(&mut self, event_loop: &ActiveEventLoop) -> Option<(PathBuf, Capture)> {
        if self.playback.waiting > 0 {
            self.playback.waiting -= 1;
            return None;
        }
        let step = self.playback.steps.pop_front()?;
        let capture = match step {
            Step::Input(input) => {
                self.handle(input, event_loop);
                return None;
            }
            Step::Wait(frames) => {
                self.playback.waiting = frames;
                return None;
            }
            Step::Screenshot(ref path) => (path.clone(), Capture::Scene),
            Step::ScreenshotWithPanels(ref path) => (path.clone(), Capture::Window),
        };
        if self.moving() {
            self.playback.steps.push_front(step);
            return None;
        }
        Some(capture)
    }
}
