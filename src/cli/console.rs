//! What the commands print, and the output they write to standard output (`-o -`).
//!
//! Human-readable lines go to standard output, or to standard error while standard output
//! carries a command's data. A reader that goes away (`axiscal solve ... | head -1`) cuts
//! only what is printed: SIGPIPE is left ignored (as Rust starts programs), the first write
//! that finds the pipe closed stops the printing, and the command goes on to write every one
//! of its files complete and exits with its own status. `println!` would panic there instead,
//! and a SIGPIPE left at its default would kill the run between two of its files.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether standard output carries data (`-o -`), so that human lines go to standard error.
static STDOUT_IS_DATA: AtomicBool = AtomicBool::new(false);
/// Whether a write to standard output found its reader gone: nothing more is printed there.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
/// The same for standard error.
static STDERR_CLOSED: AtomicBool = AtomicBool::new(false);

/// From now on, standard output carries data and human lines go to standard error.
pub fn stdout_carries_data() {
    STDOUT_IS_DATA.store(true, Ordering::Relaxed);
}

/// Writes `text` to standard output (or standard error, see [`stdout_carries_data`]), or
/// nothing once its reader is gone.
pub fn print_text(text: &str) {
    if STDOUT_IS_DATA.load(Ordering::Relaxed) {
        print_error_text(text);
    } else {
        write_to(&mut std::io::stdout().lock(), text, &STDOUT_CLOSED);
    }
}

/// Writes `text` to standard error, or nothing once its reader is gone.
pub fn print_error_text(text: &str) {
    write_to(&mut std::io::stderr().lock(), text, &STDERR_CLOSED);
}

/// Writes `text` unless `closed`; a failed write sets `closed`, as the stream's reader is gone
/// (or it cannot take more: a full disk), and printing is never worth stopping a run for.
fn write_to(stream: &mut impl Write, text: &str, closed: &AtomicBool) {
    if closed.load(Ordering::Relaxed) {
        return;
    }
    if stream
        .write_all(text.as_bytes())
        .and_then(|()| stream.flush())
        .is_err()
    {
        closed.store(true, Ordering::Relaxed);
    }
}

/// Writes a command's data (`-o -`) to standard output: an error where it could not be
/// written, except where the reader went away (a closed pipe: it took what it wanted).
pub fn write_data(bytes: &[u8]) -> std::io::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(bytes).and_then(|()| stdout.flush()) {
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        result => result,
    }
}

/// `println!` for the commands' human-readable lines: see [`print_text`].
macro_rules! say {
    () => {
        $crate::cli::console::print_text("\n")
    };
    ($($arg:tt)*) => {
        $crate::cli::console::print_text(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that never panics on a closed standard error: see [`print_error_text`].
macro_rules! tell {
    ($($arg:tt)*) => {
        $crate::cli::console::print_error_text(&format!("{}\n", format_args!($($arg)*)))
    };
}
