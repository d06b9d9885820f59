//! Scripted input: a text file of key and mouse events that the viewer plays one a frame, for
//! tests and for making the same views again. One event a line; `#` starts a comment.
//!
//! ```text
//! key right            # a key press (names: see controls::Key::from_name)
//! key j shift          # with shift held
//! drag left 120 -40    # the mouse moved 120 px right, 40 px up with the left button held
//! scroll 2             # two wheel lines towards the screen (zoom in)
//! wait 3               # three frames with no input
//! click 640 360        # a left click at that pixel: selects the joint whose axis is there
//! screenshot out.png   # the window's frame as it is now (the scene alone), to a PNG
//! screenshot all.png panels   # the same with the panels over it
//! ```

use std::path::{Path, PathBuf};

use crate::io::InputError;

use super::controls::{Button, Input, Key};

/// One line of a script.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    Input(Input),
    Wait(u32),
    /// The still frame (waiting for the camera to settle), the scene alone, as `render`
    /// draws it. Relative paths are relative to the script's folder.
    Screenshot(PathBuf),
    /// The same with the panels drawn over it, as the window shows it.
    ScreenshotWithPanels(PathBuf),
}

fn number<T: std::str::FromStr>(
    path: &Path,
    line: u64,
    word: Option<&str>,
    what: &str,
) -> Result<T, InputError> {
    let word = word.ok_or_else(|| {
        InputError::new(
            path,
            format!("{what} is missing"),
            "see the script format of `view` in docs/cli.md",
        )
        .at_line(line)
    })?;
    word.parse().map_err(|_| {
        InputError::new(
            path,
            format!("'{word}' is not a number ({what})"),
            "write it as a plain number, e.g. 40 or -12.5",
        )
        .at_line(line)
    })
}

/// Reads a script; errors name the file and line.
pub fn parse(text: &str, path: &Path) -> Result<Vec<Step>, InputError> {
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut steps = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i as u64 + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let mut words = content.split_whitespace();
        let command = words.next().unwrap_or("");
        let step = match command {
            "key" => {
                let name = words.next().unwrap_or("");
                let key = Key::from_name(name).ok_or_else(|| {
                    InputError::new(
                        path,
                        format!("'{name}' is not a key the viewer knows"),
                        "use a letter, a digit, one of + - [ ] , . or left, right, up, down, pageup, pagedown, \
                         home, escape, f1, f12",
                    )
                    .at_line(line)
                })?;
                let shift = match words.next() {
                    None => false,
                    Some("shift") => true,
                    Some(other) => {
                        return Err(InputError::new(
                            path,
                            format!("'{other}' after the key: only 'shift' may follow it"),
                            "write e.g. `key j shift`",
                        )
                        .at_line(line));
                    }
                };
                Step::Input(Input::Key { key, shift })
            }
            "drag" => {
                let button = match words.next() {
                    Some("left") => Button::Left,
                    Some("middle") => Button::Middle,
                    Some("right") => Button::Right,
                    other => {
                        return Err(InputError::new(
                            path,
                            format!("'{}' is not a mouse button", other.unwrap_or("")),
                            "write `drag left|middle|right DX DY`",
                        )
                        .at_line(line));
                    }
                };
                let dx = number(path, line, words.next(), "the drag's DX in pixels")?;
                let dy = number(path, line, words.next(), "the drag's DY in pixels")?;
                Step::Input(Input::Drag { button, dx, dy })
            }
            "scroll" => Step::Input(Input::Scroll {
                lines: number(path, line, words.next(), "the wheel lines")?,
            }),
            "click" => Step::Input(Input::Click {
                x: number(path, line, words.next(), "the click's X in pixels")?,
                y: number(path, line, words.next(), "the click's Y in pixels")?,
            }),
            "wait" => Step::Wait(number(path, line, words.next(), "the frames to wait")?),
            "screenshot" => {
                let file = words.next().ok_or_else(|| {
                    InputError::new(
                        path,
                        "screenshot needs a file",
                        "write `screenshot FILE.png`",
                    )
                    .at_line(line)
                })?;
                match words.next() {
                    None => Step::Screenshot(folder.join(file)),
                    Some("panels") => Step::ScreenshotWithPanels(folder.join(file)),
                    Some(other) => {
                        return Err(InputError::new(
                            path,
                            format!("'{other}' after the file: only 'panels' may follow it"),
                            "write `screenshot FILE.png` or `screenshot FILE.png panels`",
                        )
                        .at_line(line));
                    }
                }
            }
            other => {
                return Err(InputError::new(
                    path,
                    format!("'{other}' is not a script command"),
                    "use key, drag, scroll, click, wait or screenshot",
                )
                .at_line(line));
            }
        };
        if let Some(extra) = words.next() {
            return Err(InputError::new(
                path,
                format!("'{extra}' is one word too many"),
                "put one event on a line",
            )
            .at_line(line));
        }
        steps.push(step);
    }
    Ok(steps)
}
