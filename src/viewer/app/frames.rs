//! Drawing a frame into the window, the screenshots taken of it, and the frame statistics
//! an automated run prints at its end.

use std::path::{Path, PathBuf};
use std::time::Instant;

use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::io::output::{refuse_overwrite, write_atomic};
use crate::render::Image;
use crate::render::window::{Capture, FrameKind, Overlay, Presented};
use crate::viewer::script::Step;
use crate::viewer::{Shown, ViewerError};

/// When the camera last moved, and the frames drawn.
#[derive(Default)]
pub(super) struct FrameStats {
    /// When the camera last moved, until the still frame after it is drawn.
    pub moved_at: Option<Instant>,
    pub drawn: u32,
    /// When each frame was done, and whether it was drawn at 4x MSAA (still) or 1x (moving).
    pub ends: Vec<(Instant, bool)>,
}

impl App {
    /// The screenshot key: the PNG `axiscal render` writes for this camera and the figure's
    /// part of the window, under the next free number in the screenshot folder.
    pub(super) fn numbered_screenshot(&self) -> Result<(), ViewerError> {
        let Some(gpu) = &self.gpu else {
            return Ok(());
        };
        let (w, h) = self.figure_size;
        let image = gpu.renderer.render(&self.shown, &self.state.camera, w, h)?;
        let path = self.next_numbered_path();
        write_atomic(&path, &image.to_png()?, false)?;
        self.announce(&path, (w, h));
        Ok(())
    }

    /// The next free `axiscal-view-NNN.png` in the screenshot folder.
    pub(super) fn next_numbered_path(&self) -> PathBuf {
        let dir = &self.options.screenshot_dir;
        (1..)
            .map(|n| dir.join(format!("axiscal-view-{n:03}.png")))
            .find(|p| !p.exists())
            .expect("some number is free")
    }

    fn announce(&self, path: &Path, size: (u32, u32)) {
        println!("screenshot written to {}", path.display());
        let shown = Shown {
            layers: &self.state.layers,
            pose: self.state.pose,
            exaggerate: self.state.exaggerate,
            q_deg: &self.state.q_deg,
            camera: &self.state.camera,
            size,
            output: path,
        };
        println!("the same figure: {}", (self.options.render_command)(&shown));
    }

    pub(super) fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let mut capture = None;
        if self.options.script.is_some() {
            capture = self.play_step(event_loop);
        }
        let last_frame = self.options.frames == Some(self.frames.drawn + 1);
        if last_frame {
            capture = self.options.screenshot.clone().map(|p| (p, Capture::Scene));
        }
        let numbered = capture.is_none() && self.playback.window_capture.is_some();
        if numbered {
            capture = self
                .playback
                .window_capture
                .take()
                .map(|p| (p, Capture::Window));
        }
        // The panels first: what they change (a slider, a checkbox) is in this very frame.
        self.run_panels();
        self.update_figure_size();
        let multisampled = !self.moving();
        let overlay_on = self.panels_active();
        let Some(gpu) = &mut self.gpu else {
            return Ok(());
        };
        let Some(draw) = &self.draw else {
            return Ok(());
        };
        if let Some((path, _)) = &capture {
            refuse_overwrite([path.as_path()], self.options.force && !numbered)?;
        }
        let overlay: Option<&mut dyn Overlay> = if overlay_on {
            Some(&mut gpu.panels)
        } else {
            None
        };
        let presented = gpu.surface.present(
            &gpu.renderer,
            draw,
            &self.shown,
            &self.state.camera,
            overlay,
            FrameKind {
                multisampled,
                capture: capture.as_ref().map(|(_, kind)| *kind),
                figure: self.figure_size,
            },
        )?;
        let Presented::Shown(image) = presented else {
            // Nothing reached the window: a screenshot waits for the next frame.
            match capture {
                Some((path, _)) if numbered => self.playback.window_capture = Some(path),
                Some((path, kind)) if !last_frame => self.playback.steps.push_front(match kind {
                    Capture::Scene => Step::Screenshot(path),
                    Capture::Window => Step::ScreenshotWithPanels(path),
                }),
                _ => {}
            }
            if self.automated() {
                self.request_redraw();
            }
            return Ok(());
        };
        self.frames.drawn += 1;
        self.frames.ends.push((Instant::now(), multisampled));
        if multisampled {
            self.frames.moved_at = None;
        }
        if let Some((path, _)) = capture {
            let size = self.figure_size;
            let image: Image = match image {
                Some(image) => image,
                None => {
                    eprintln!(
                        "warning: this window's surface cannot be read back; the screenshot is drawn offscreen"
                    );
                    gpu.renderer
                        .render(&self.shown, &self.state.camera, size.0, size.1)?
                }
            };
            write_atomic(&path, &image.to_png()?, self.options.force && !numbered)?;
            self.announce(&path, size);
        }
        let script_done = self.options.script.is_some()
            && self.playback.steps.is_empty()
            && self.playback.waiting == 0;
        if last_frame || script_done {
            event_loop.exit();
        } else if self.automated() {
            self.request_redraw();
        }
        Ok(())
    }

    /// After the loop: the error that ended it, or the frame rate of an automated run.
    pub(in crate::viewer) fn finish(self) -> Result<(), ViewerError> {
        if let Some(error) = self.failure {
            return Err(error);
        }
        let moving = self.frames.ends.iter().filter(|(_, still)| !still).count();
        if !self.automated() {
            // Frames come on demand here: their count shows what drew, a rate would not.
            println!("drew {} frames", self.frames.drawn);
        } else if self.frames.ends.len() >= 2 {
            // From the end of the first frame: device start and first-use costs are not frames.
            let mut gaps: Vec<f64> = self
                .frames
                .ends
                .windows(2)
                .map(|w| (w[1].0 - w[0].0).as_secs_f64() * 1e3)
                .collect();
            let total: f64 = gaps.iter().sum();
            gaps.sort_by(f64::total_cmp);
            let (w, h) = self.state.size;
            let median = gaps[gaps.len() / 2];
            println!(
                "drew {} frames at {w} x {h}: {:.1} frames per second after the first (median frame {median:.1} ms, \
                 {:.1} frames per second; slowest {:.1} ms)",
                self.frames.drawn,
                gaps.len() as f64 / total * 1e3,
                1e3 / median,
                gaps[gaps.len() - 1],
            );
        }
        println!(
            "{moving} frames at 1x MSAA while the camera moved, {} still at 4x",
            self.frames.ends.len() - moving
        );
        // Frames that only moved the camera add to neither.
        println!(
            "the panels were laid out {} times and uploaded {} times",
            self.panel_passes.count(),
            self.gpu.as_ref().map_or(0, |gpu| gpu.panels.uploads())
        );
        Ok(())
    }
}
