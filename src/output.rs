//! Writing output files: never over a file without `--force`, and never half-written.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// Fails if any of `paths` exists and `force` is not set: checked before a job starts, so a
/// refused run writes nothing.
pub fn refuse_overwrite<'a>(paths: impl IntoIterator<Item = &'a Path>, force: bool) -> Result<()> {
    match paths.into_iter().find(|p| p.exists()) {
        Some(path) if !force => bail!(
            "{} already exists; pass --force to overwrite it",
            path.display()
        ),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over the target, so a reader (or a crash) never sees a partial file.
/// An existing file is replaced only with `force`.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<()> {
    refuse_overwrite([path], force)?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&folder)
        .with_context(|| format!("cannot create the folder {}", folder.display()))?;
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file path", path.display()))?;
    let temporary = folder.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> Result<()> {
        let mut file = File::create(&temporary)
            .with_context(|| format!("cannot create {}", temporary.display()))?;
        file.write_all(bytes)
            .with_context(|| format!("cannot write {}", temporary.display()))?;
        file.sync_all()
            .with_context(|| format!("cannot flush {}", temporary.display()))?;
        fs::rename(&temporary, path)
            .with_context(|| format!("cannot move the new file into place at {}", path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temporary);
    }
    result
}

/// An output folder shared with the user: its files that a command wrote are listed in a
/// manifest inside it, and only those are replaced without `--force`.
pub struct OwnedFolder {
    folder: PathBuf,
    manifest: &'static str,
    owned: std::collections::BTreeSet<String>,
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
    ) -> Result<Self> {
        let owned: std::collections::BTreeSet<String> = fs::read_to_string(folder.join(manifest))
            .map(|t| t.lines().map(str::to_string).collect())
            .unwrap_or_default();
        if !force
            && let Some(name) = names
                .iter()
                .find(|n| folder.join(n).exists() && !owned.contains(*n))
        {
            bail!(
                "{} exists and was not written by axiscal; pass --force to overwrite it, or --out to write elsewhere",
                folder.join(name).display()
            );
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
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.folder.join(name);
        let ours = self.owned.contains(name);
        write_atomic(&path, bytes, self.force || ours)?;
        self.owned.insert(name.to_string());
        self.written.push(path);
        Ok(())
    }

    /// Records the manifest; returns the files written.
    pub fn finish(self) -> Result<Vec<PathBuf>> {
        let manifest: String = self.owned.iter().map(|n| format!("{n}\n")).collect();
        write_atomic(&self.folder.join(self.manifest), manifest.as_bytes(), true)?;
        Ok(self.written)
    }
}
