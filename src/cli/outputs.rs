//! A command's output files, checked before it starts and written atomically; `-` writes
//! one of them to standard output instead (the README's command-line section lists which).

use std::borrow::Cow;
use std::path::Path;

use anyhow::{Result, bail};
use axiscal::io::lines::is_standard_stream;
use axiscal::io::output::{refuse_overwrite, refuse_replacing_inputs, write_atomic};

use super::console;

/// Fails before a run starts, so that a refused run writes nothing: if more than one of
/// `outputs` is `-`, if an output file exists (without `force`) or is no regular file, if two
/// outputs name one file, or if an output is one of `inputs` (`--force` or not). Where one
/// output is `-`, every human-readable line goes to standard error from here on.
pub fn check<'a>(
    outputs: impl IntoIterator<Item = &'a Path>,
    inputs: impl IntoIterator<Item = &'a Path> + Clone,
    force: bool,
) -> Result<()> {
    let (streams, files): (Vec<&Path>, Vec<&Path>) =
        outputs.into_iter().partition(|p| is_standard_stream(p));
    if streams.len() > 1 {
        bail!("only one output can be - (standard output); name files for the others");
    }
    refuse_overwrite(files.iter().copied(), force)?;
    refuse_replacing_inputs(files.iter().copied(), inputs)?;
    if !streams.is_empty() {
        console::stdout_carries_data();
    }
    Ok(())
}

/// Writes one output: `-` to standard output, a file atomically (see
/// [`axiscal::io::output`]).
pub fn write(path: &Path, bytes: &[u8], force: bool) -> Result<()> {
    if is_standard_stream(path) {
        console::write_data(bytes)
            .map_err(|error| anyhow::anyhow!("cannot write to standard output: {error}"))
    } else {
        Ok(write_atomic(path, bytes, force)?)
    }
}

/// An output's name in messages: `-` is "standard output".
pub fn named(path: &Path) -> Cow<'_, str> {
    if is_standard_stream(path) {
        Cow::Borrowed("standard output")
    } else {
        path.to_string_lossy()
    }
}

/// Refuses `-` for an output that is no single file: `flag` names `what` it writes.
pub fn refuse_stream(path: &Path, flag: &str, what: &str) -> Result<()> {
    if is_standard_stream(path) {
        bail!("{flag} writes {what}: it cannot be - (standard output)");
    }
    Ok(())
}
