//! The errors of the input and output layer. An input error always says where (the file, the
//! line and column as a text editor shows them) and what to do; an output error says which
//! file and why it was not written.

use std::path::{Path, PathBuf};

/// A problem in an input file, located as precisely as the format allows.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}{}{}: {message}{}",
    path.display(),
    line.map(|l| format!(":{l}")).unwrap_or_default(),
    byte.map(|b| format!(", byte {b}")).unwrap_or_default(),
    column.as_ref().map(|c| format!(", column '{c}'")).unwrap_or_default(),
    if hint.is_empty() { String::new() } else { format!("\n  hint: {hint}") })]
pub struct InputError {
    pub path: PathBuf,
    /// 1-based line number, when the problem has one.
    pub line: Option<u64>,
    /// The byte offset (0-based) at fault in a binary file, when there is one. 32 bits keep
    /// the error small; the readers' limits keep files far below 4 GiB.
    pub byte: Option<u32>,
    /// The column (by header name, or field number) at fault, when there is one.
    pub column: Option<String>,
    /// What was wrong.
    pub message: String,
    /// What the user can do about it.
    pub hint: String,
}

impl InputError {
    pub fn new(path: &Path, message: impl Into<String>, hint: impl Into<String>) -> Self {
        InputError {
            path: path.to_path_buf(),
            line: None,
            byte: None,
            column: None,
            message: message.into(),
            hint: hint.into(),
        }
    }

    pub fn at_line(mut self, line: u64) -> Self {
        self.line = Some(line);
        self
    }

    pub fn at_byte(mut self, byte: u64) -> Self {
        self.byte = Some(u32::try_from(byte).unwrap_or(u32::MAX));
        self
    }

    pub fn in_column(mut self, column: impl Into<String>) -> Self {
        self.column = Some(column.into());
        self
    }
}

/// Why an output file was not written. Nothing is ever half-written: see [`super::output`].
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file is there and replacing it was not allowed.
    #[error("{} already exists", path.display())]
    Exists { path: PathBuf },
    /// The file is in an output folder but was not written there by axiscal.
    #[error("{} exists and was not written by axiscal", path.display())]
    NotOurs { path: PathBuf },
    #[error("{} is not a file path", path.display())]
    NotAFile { path: PathBuf },
    /// Something other than a regular file is at the path: a folder, a device, a pipe, a
    /// socket or a symbolic link. It is never replaced, even with `force`.
    #[error("{} is not a regular file (a folder, device, pipe or link is never replaced)", path.display())]
    NotARegularFile { path: PathBuf },
    /// Two outputs of one run name the same file.
    #[error("{} is named for two outputs of this run", path.display())]
    NamedTwice { path: PathBuf },
    /// One output is the same file as an input of the run: never replaced, even with
    /// `force`.
    #[error(
        "{} is also an input of this run{}: an output never replaces an input, --force or not; write it elsewhere",
        path.display(),
        if path == input { String::new() } else { format!(" ({})", input.display()) }
    )]
    IsInput { path: PathBuf, input: PathBuf },
    /// A manifest lists a name that is no plain file name inside its folder.
    #[error(
        "{}, line {line}: the manifest lists '{name}', which is not a plain file name inside its folder (no '/', no '..', no absolute path)",
        path.display()
    )]
    ManifestName {
        path: PathBuf,
        line: usize,
        name: String,
    },
    /// The folder of an output is a file (or another thing that holds no files).
    #[error("cannot write {}: {} is not a folder", path.display(), folder.display())]
    NotAFolder { path: PathBuf, folder: PathBuf },
    /// The file at `path` could not be written, `action` says where it failed. The OS error
    /// is part of the message, not its source, so that it is printed once.
    #[error("cannot write {}: {action}: {error}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        error: std::io::Error,
    },
}
