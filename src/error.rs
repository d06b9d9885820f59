//! Errors about the user's input files: they always say where and what to do.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem in an input file, located as precisely as the format allows.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub path: PathBuf,
    /// 1-based line number, when the problem has one.
    pub line: Option<u64>,
    /// The column (by header name) at fault, when there is one.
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
            column: None,
            message: message.into(),
            hint: hint.into(),
        }
    }

    pub fn at_line(mut self, line: u64) -> Self {
        self.line = Some(line);
        self
    }

    pub fn in_column(mut self, column: impl Into<String>) -> Self {
        self.column = Some(column.into());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(column) = &self.column {
            write!(f, ", column '{column}'")?;
        }
        write!(f, ": {}", self.message)?;
        if !self.hint.is_empty() {
            write!(f, "\n  hint: {}", self.hint)?;
        }
        Ok(())
    }
}

impl std::error::Error for InputError {}
