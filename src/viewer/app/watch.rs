//! The files the window shows, looked at every [`POLL_INTERVAL`] and all reloaded when one
//! changed; a reload that fails keeps the last good files on screen.

use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

use super::App;
use crate::figure::sources::{Sources, Stamp, stamp};
use crate::viewer::controls::FileState;

/// How often the files are looked at for changes.
const POLL_INTERVAL: Duration = Duration::from_millis(500);

/// The files shown and what was last seen of them.
pub(super) struct FileWatch {
    /// Each file, with its stamp when it was last looked at.
    pub watched: Vec<(PathBuf, Stamp)>,
    pub next_poll: Instant,
    /// When the files were loaded, how often since, and a reload that failed (shown until the
    /// files are right again).
    pub files: FileState,
}

impl FileWatch {
    /// The files of `sources`, loaded now.
    pub fn new(sources: &Sources) -> Self {
        FileWatch {
            watched: sources
                .watched()
                .into_iter()
                .map(|p| {
                    let s = stamp(&p);
                    (p, s)
                })
                .collect(),
            next_poll: Instant::now() + POLL_INTERVAL,
            files: FileState {
                loaded_at: SystemTime::now(),
                reloads: 0,
                error: None,
            },
        }
    }
}

impl App {
    /// Looks at the files; reloads everything when one changed.
    pub(super) fn poll_files(&mut self) {
        let now = Instant::now();
        if now < self.watch.next_poll {
            return;
        }
        self.watch.next_poll = now + POLL_INTERVAL;
        let mut changed = self.watch.files.error.is_some();
        for (path, seen) in &mut self.watch.watched {
            let current = stamp(path);
            if current != *seen {
                *seen = current;
                changed = true;
            }
        }
        if !changed {
            return;
        }
        match Sources::load(&self.options.paths) {
            Ok(sources) => {
                let was_failing = self.watch.files.error.take().is_some();
                self.watch.files.reloads += 1;
                self.watch.files.loaded_at = SystemTime::now();
                let files = sources.watched();
                self.sources = sources;
                // Newly named files (a report naming other measurements) are watched too.
                for file in files {
                    if !self.watch.watched.iter().any(|(p, _)| *p == file) {
                        let s = stamp(&file);
                        self.watch.watched.push((file, s));
                    }
                }
                // A changed model may have other joints: keep the angles of those it still has.
                self.state.home_deg = self.sources.home_deg();
                self.state.q_deg = self.sources.per_joint(&self.state.q_deg);
                self.state.joint = self
                    .state
                    .joint
                    .min(self.state.q_deg.len().saturating_sub(1));
                self.rebuild();
                println!(
                    "reloaded{}",
                    if was_failing {
                        " (the files are right again)"
                    } else {
                        ""
                    }
                );
            }
            Err(e) => {
                let text = e.to_string();
                if self.watch.files.error.as_ref() != Some(&text) {
                    eprintln!("reload failed, showing the last good files: {text}");
                    self.watch.files.error = Some(text);
                } else {
                    return;
                }
            }
        }
        self.request_redraw();
    }
}
