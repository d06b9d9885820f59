//! winit's window events, as the viewer's inputs.

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::{Key as WinitKey, ModifiersState, NamedKey};
use winit::window::WindowId;

use std::time::Instant;

use super::App;
use crate::viewer::controls::{Button, Input, Key};

/// A mouse press that moves less than this many pixels before its release is a click.
const CLICK_SLOP_PX: f64 = 3.0;

/// Where the mouse is, what it holds, and the modifier keys.
#[derive(Default)]
pub(super) struct Pointer {
    pub cursor: Option<(f64, f64)>,
    pub held: Option<Button>,
    /// How far the mouse has moved since the left button went down, in pixels: a click when
    /// it is released within [`CLICK_SLOP_PX`].
    pub pressed_travel: Option<f64>,
    pub modifiers: ModifiersState,
}

fn key_of(key: &WinitKey) -> Option<Key> {
    match key {
        WinitKey::Named(named) => Some(match named {
            NamedKey::ArrowLeft => Key::Left,
            NamedKey::ArrowRight => Key::Right,
            NamedKey::ArrowUp => Key::Up,
            NamedKey::ArrowDown => Key::Down,
            NamedKey::PageUp => Key::PageUp,
            NamedKey::PageDown => Key::PageDown,
            NamedKey::Home => Key::Home,
            NamedKey::Escape => Key::Escape,
            NamedKey::F1 => Key::F1,
            NamedKey::F12 => Key::F12,
            _ => return None,
        }),
        WinitKey::Character(text) => Key::from_name(text),
        _ => None,
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_none()
            && let Err(e) = self.open_window(event_loop)
        {
            self.fail(e, event_loop);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        if self.offer_to_panels(&event) {
            return;
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(gpu) = &mut self.gpu {
                    gpu.surface.resize(&gpu.renderer, size.width, size.height);
                    self.state.size = gpu.surface.size();
                    self.request_redraw();
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.fail(e, event_loop);
                }
            }
            WindowEvent::ModifiersChanged(modifiers) => self.pointer.modifiers = modifiers.state(),
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                // Scripts drive the viewer alone, so that their screenshots are reproducible.
                if self.options.script.is_some() {
                    return;
                }
                if let Some(key) = key_of(&event.logical_key) {
                    let shift = self.pointer.modifiers.shift_key();
                    self.handle(Input::Key { key, shift }, event_loop);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let button = match button {
                    MouseButton::Left => Some(Button::Left),
                    MouseButton::Middle => Some(Button::Middle),
                    MouseButton::Right => Some(Button::Right),
                    _ => None,
                };
                self.pointer.held = match state {
                    ElementState::Pressed => button.or(self.pointer.held),
                    ElementState::Released => None,
                };
                match (state, button) {
                    (ElementState::Pressed, Some(Button::Left)) => {
                        self.pointer.pressed_travel = Some(0.0)
                    }
                    (ElementState::Released, Some(Button::Left)) => {
                        // Pressed and released without dragging: a click, which picks.
                        if let (Some(travel), Some((x, y))) =
                            (self.pointer.pressed_travel.take(), self.pointer.cursor)
                            && travel < CLICK_SLOP_PX
                            && self.options.script.is_none()
                        {
                            let (x, y) = (x as f32, y as f32);
                            self.handle(Input::Click { x, y }, event_loop);
                        }
                    }
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                let now = (position.x, position.y);
                if let (Some(button), Some(last)) = (self.pointer.held, self.pointer.cursor)
                    && self.options.script.is_none()
                {
                    let (dx, dy) = ((now.0 - last.0) as f32, (now.1 - last.1) as f32);
                    if let Some(travel) = &mut self.pointer.pressed_travel {
                        *travel += f64::from(dx.abs() + dy.abs());
                    }
                    self.handle(Input::Drag { button, dx, dy }, event_loop);
                }
                self.pointer.cursor = Some(now);
            }
            WindowEvent::CursorLeft { .. } => self.pointer.cursor = None,
            WindowEvent::MouseWheel { delta, .. } if self.options.script.is_none() => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.handle(Input::Scroll { lines }, event_loop);
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_files();
        let still_due = self.still_frame_due();
        if still_due.is_some_and(|due| Instant::now() >= due) {
            // The camera has settled: the still frame, at 4x MSAA.
            self.request_redraw();
        }
        event_loop.set_control_flow(if self.automated() {
            ControlFlow::Poll
        } else {
            ControlFlow::WaitUntil(
                still_due.map_or(self.watch.next_poll, |due| due.min(self.watch.next_poll)),
            )
        });
    }
}

impl App {
    /// Gives a window event to the panels first (not in scripted runs, which drive the viewer
    /// alone); true when they take it. The keys stay the viewer's: the panels are worked with
    /// the mouse, and a checkbox clicked last must not swallow the next key.
    ///
    /// A press or the wheel is the panels' where the pointer is over one now. egui's own
    /// verdict (`consumed`) cannot say so: it is taken from where its last pass saw the
    /// pointer, and no pass runs for a move over the figure, so a press just after moving off
    /// the panel onto an axis was taken for the panel's, and picked nothing. A move is the
    /// panels' while egui drags with it (a slider, the panel's edge); a release always
    /// reaches the viewer too, which ends its own drag or click only. A mouse move redraws
    /// only where it can change a panel (over one, or just off one), and a press or the
    /// wheel only over one, so that working the figure with the mouse draws no frame for the
    /// panels.
    fn offer_to_panels(&mut self, event: &WindowEvent) -> bool {
        if self.options.script.is_some()
            || !self.panels_active()
            || matches!(
                event,
                WindowEvent::RedrawRequested | WindowEvent::KeyboardInput { .. }
            )
        {
            return false;
        }
        let Some(gpu) = &mut self.gpu else {
            return false;
        };
        let (consumed, repaint) = gpu.panels.on_event(&gpu.window, event);
        let over = |at: Option<(f64, f64)>| at.is_some_and(|c| gpu.panels.covers(&gpu.window, c));
        let (theirs, matters) = match event {
            WindowEvent::CursorMoved { position, .. } => (
                consumed,
                consumed || over(Some((position.x, position.y))) || over(self.pointer.cursor),
            ),
            WindowEvent::MouseInput {
                state: ElementState::Released,
                ..
            } => (false, consumed || over(self.pointer.cursor)),
            WindowEvent::MouseInput { .. } | WindowEvent::MouseWheel { .. } => {
                let theirs = over(self.pointer.cursor);
                (theirs, theirs)
            }
            _ => (consumed, true),
        };
        if repaint && matters {
            gpu.window.request_redraw();
        }
        if !theirs {
            return false;
        }
        // The panel has the pointer: keep track of it, but neither orbit nor click.
        match event {
            WindowEvent::CursorMoved { position, .. } => {
                self.pointer.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseInput { .. } => {
                self.pointer.held = None;
                self.pointer.pressed_travel = None;
            }
            _ => {}
        }
        true
    }
}
