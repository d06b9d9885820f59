//! Writing output files: never over a file without `force`, and never half-written.

use std::collections::BTreeSet;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::error::OutputError;

/// Fails if any of `paths` exists and `force` is not set: checked before a job starts, so a
/// refused run writes nothing.
pub fn refuse_overwrite<'a>(
    paths: impl IntoIterator<Item = &'a Path>,
    force: bool,
) -> Result<(), OutputError> {
    match paths.into_iter().find(|p| p.exists()) {
        Some(path) if !force => Err(OutputError::Exists {
            path: path.to_path_buf(),
        }),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over the target, so a reader (or a crash) never sees a partial file.
/// An existing file is replaced only with `force`.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<(), OutputError> {
    refuse_overwrite([path], force)?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let io = |action: &'static str, path: &Path| {
        let path = path.to_path_buf();
        move |source| OutputError::Io {
            action,
            path,
            source,
        }
    };
    fs::create_dir_all(&folder).map_err(io("create the folder", &folder))?;
    let name = path.file_name().ok_or_else(|| OutputError::NotAFile {
        path: path.to_path_buf(),
    })?;
    let temporary = folder.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = File::create(&temporary).map_err(io("create", &temporary))?;
        file.write_all(bytes).map_err(io("write", &temporary))?;
        file.sync_all().map_err(io("flush", &temporary))?;
        fs::rename(&temporary, path).map_err(io("move the new file into place at", path))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// An output folder shared with the user: its files that a command wrote are listed in a
/// manifest inside it, and only those are replaced without `force`.
pub struct OwnedFolder {
    folder: PathBuf,
    manifest: &'static str,
    owned: BTreeSet<String>,
    force: bool,
    written: Vec<PathBuf>,
}

impl OwnedFolder {
    /// Opens `folder` for writing the files `names`, refusing (before anything is written)
    /// if one of them exists and is not listed in `manifest`, unless `force`.
    pub fn open(
        folder: &Path,
        manifest: &'static str,
        names: &[String],
        force: bool,
    ) -> Result<Self, OutputError> {
        let owned: BTreeSet<String> = fs::read_to_string(folder.join(manifest))
            .map(|t| t.lines().map(str::to_string).collect())
            .unwrap_or_default();
        if !force
            && let Some(name) = names
                .iter()
                .find(|n| folder.join(n).exists() && !owned.contains(*n))
        {
            return Err(OutputError::NotOurs {
                path: folder.join(name),
            });
        }
        Ok(OwnedFolder {
            folder: folder.to_path_buf(),
            manifest,
            owned,
            force,
            written: Vec::new(),
        })
    }

    /// Writes one file atomically and records it as ours.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.folder.join(name);
        let ours = self.owned.contains(name);
        write_atomic(&path, bytes, self.force || ours)?;
        self.owned.insert(name.to_string());
        self.written.push(path);
        Ok(())
    }

    /// Records the manifest; returns the files written.
    pub fn finish(self) -> Result<Vec<PathBuf>, OutputError> {
        let manifest: String = self.owned.iter().map(|n| format!("{n}\n")).collect();
        write_atomic(&self.folder.join(self.manifest), manifest.as_bytes(), true)?;
        Ok(self.written)
    }
}
