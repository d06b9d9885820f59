//! Writing output files: never over a file without `force`, never over anything but a regular
//! file, and never half-written.
//!
//! A new file is written to a temporary file in the target's folder, flushed, then put in
//! place in one step: without `force` by a hard link, which fails if the target appeared in
//! the meantime (so two runs racing for one new path cannot both win), with `force` by a
//! rename over the old file. A reader, or a crash, never sees a partial file. No output
//! replaces an input of its own run ([`refuse_replacing_inputs`]), `force` or not.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::OutputError;
use super::lines::{
    MAX_FILE_BYTES, MAX_LINE_BYTES, Shape, is_standard_stream, read_lines_file, read_shaped,
};

/// Whether something is at `path` (a dangling link included), and if so whether it is a
/// regular file.
fn existing(path: &Path) -> Option<bool> {
    fs::symlink_metadata(path)
        .ok()
        .map(|m| m.file_type().is_file())
}

/// Fails, before a job starts, if one of `paths` is something other than a regular file, if
/// one exists and `force` is not set, or if two of them name one file: so that a refused run
/// writes nothing.
pub fn refuse_overwrite<'a>(
    paths: impl IntoIterator<Item = &'a Path>,
    force: bool,
) -> Result<(), OutputError> {
    let mut seen: Vec<PathBuf> = Vec::new();
    for path in paths {
        match existing(path) {
            Some(false) => {
                return Err(OutputError::NotARegularFile {
                    path: path.to_path_buf(),
                });
            }
            Some(true) if !force => {
                return Err(OutputError::Exists {
                    path: path.to_path_buf(),
                });
            }
            _ => {}
        }
        let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let same = |other: &PathBuf| {
            *other == absolute
                || fs::canonicalize(other)
                    .ok()
                    .is_some_and(|o| fs::canonicalize(&absolute).ok().is_some_and(|a| a == o))
        };
        if seen.iter().any(same) {
            return Err(OutputError::NamedTwice {
                path: path.to_path_buf(),
            });
        }
        seen.push(absolute);
    }
    Ok(())
}

/// Fails if one of `outputs` is the same file as one of `inputs` (by device and inode, so
/// that another name, a hard link or a `..` path is told too): an output that replaced an
/// input of its own run would destroy what the run read, so this holds with `force` too.
/// `-` (the standard streams) is no file of either kind.
pub fn refuse_replacing_inputs<'a>(
    outputs: impl IntoIterator<Item = &'a Path>,
    inputs: impl IntoIterator<Item = &'a Path> + Clone,
) -> Result<(), OutputError> {
    use std::os::unix::fs::MetadataExt;
    let identity = |path: &Path| {
        (!is_standard_stream(path))
            .then(|| fs::metadata(path).ok())
            .flatten()
            .map(|m| (m.dev(), m.ino()))
    };
    for output in outputs {
        let Some(written) = identity(output) else {
            continue;
        };
        if let Some(input) = inputs
            .clone()
            .into_iter()
            .find(|input| identity(input) == Some(written))
        {
            return Err(OutputError::IsInput {
                path: output.to_path_buf(),
                input: input.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// Makes each temporary name unique within this process too.
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically (see the module's doc). An existing file is replaced
/// only with `force`; anything else at the path never.
pub fn write_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<(), OutputError> {
    refuse_overwrite([path], force)?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    // Every failure names the output, not the temporary file beside it.
    let io = |action: &'static str| {
        move |error| OutputError::Io {
            action,
            path: path.to_path_buf(),
            error,
        }
    };
    if let Some(file) = folder
        .ancestors()
        .find(|a| fs::metadata(a).is_ok_and(|m| !m.is_dir()))
    {
        return Err(OutputError::NotAFolder {
            path: path.to_path_buf(),
            folder: file.to_path_buf(),
        });
    }
    fs::create_dir_all(&folder).map_err(io("its folder cannot be created"))?;
    let name = path.file_name().ok_or_else(|| OutputError::NotAFile {
        path: path.to_path_buf(),
    })?;
    let temporary = folder.join(format!(
        ".{}.{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        TEMPORARIES.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut file = File::options()
            .write(true)
            .create_new(true)
            .open(&temporary)
            .map_err(io("no file can be created in its folder"))?;
        file.write_all(bytes)
            .map_err(io("the file being written cannot take it"))?;
        file.sync_all()
            .map_err(io("the file being written cannot be flushed to disk"))?;
        drop(file);
        if force {
            // Checked again: a folder or device that appeared since is not replaced either.
            if existing(path) == Some(false) {
                return Err(OutputError::NotARegularFile {
                    path: path.to_path_buf(),
                });
            }
            fs::rename(&temporary, path).map_err(io("the new file cannot be moved into place"))
        } else {
            publish_new(&temporary, path)
        }
    })();
    let _ = fs::remove_file(&temporary);
    result
}

/// Puts `temporary` in place at `path`, failing if anything is there by then.
fn publish_new(temporary: &Path, path: &Path) -> Result<(), OutputError> {
    match fs::hard_link(temporary, path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(OutputError::Exists {
            path: path.to_path_buf(),
        }),
        // A file system without hard links (some network and FAT mounts): the rename is
        // still atomic, the check before it is not.
        Err(_) if existing(path).is_none() => {
            fs::rename(temporary, path).map_err(|error| OutputError::Io {
                action: "the new file cannot be moved into place",
                path: path.to_path_buf(),
                error,
            })
        }
        Err(_) => Err(OutputError::Exists {
            path: path.to_path_buf(),
        }),
    }
}

/// The first line of an output folder's manifest: what it is and its format.
const MANIFEST_FORMAT: &str =
    "axiscal manifest 1: the files axiscal wrote here, with their FNV-1a 64-bit checksums";

/// A checksum that tells a file axiscal wrote from one the user changed or put there since.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &byte| {
        (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The files the manifest at `path` lists, with their checksums; `None` when it is no
/// manifest of ours (or cannot be read as one, within the bounds of any input). A name that
/// is no plain file name inside the folder is refused: the names are followed, and only to
/// files this folder holds.
fn read_manifest(path: &Path) -> Result<Option<BTreeMap<String, u64>>, OutputError> {
    let Some(text) = read_lines_file(path, "manifest", MAX_LINE_BYTES)
        .ok()
        .and_then(|bytes| String::from_utf8(bytes).ok())
    else {
        return Ok(None);
    };
    let mut lines = text.lines();
    if lines.next() != Some(MANIFEST_FORMAT) {
        return Ok(None);
    }
    let mut listed = BTreeMap::new();
    for (index, line) in lines.enumerate() {
        let Some((sum, name)) = line.split_once(' ') else {
            return Ok(None);
        };
        let Ok(sum) = u64::from_str_radix(sum, 16) else {
            return Ok(None);
        };
        if !is_plain_name(name) {
            return Err(OutputError::ManifestName {
                path: path.to_path_buf(),
                line: index + 2,
                name: name.to_string(),
            });
        }
        listed.insert(name.to_string(), sum);
    }
    Ok(Some(listed))
}

/// Whether `name` names a file directly inside a folder: not empty, no `/` (so neither an
/// absolute path nor one into another folder), not `.` or `..`.
fn is_plain_name(name: &str) -> bool {
    !name.is_empty() && name != "." && name != ".." && !name.contains(['/', '\0'])
}

/// The checksum of the regular file at `path` (never through a link, a pipe or a device),
/// read within the bounds of any input; `None` where there is none.
fn file_checksum(path: &Path) -> Option<u64> {
    if existing(path) != Some(true) {
        return None;
    }
    read_shaped(path, "file", MAX_FILE_BYTES, |_| Ok(Shape::Binary))
        .ok()
        .map(|bytes| checksum(&bytes))
}

/// An output folder shared with the user: the files a command wrote are listed, with their
/// checksums, in a manifest inside it, and only those (unchanged since) are replaced
/// without `force`. A manifest that is not axiscal's is itself the user's file.
pub struct OwnedFolder {
    folder: PathBuf,
    manifest: &'static str,
    owned: BTreeMap<String, u64>,
    force: bool,
    written: Vec<PathBuf>,
}

impl OwnedFolder {
    /// Opens `folder` for writing the files `names`, refusing (before anything is written)
    /// if one of them exists and is not one this folder's manifest lists with its content as
    /// written, unless `force`.
    pub fn open(
        folder: &Path,
        manifest: &'static str,
        names: &[String],
        force: bool,
    ) -> Result<Self, OutputError> {
        let manifest_path = folder.join(manifest);
        let owned = match existing(&manifest_path) {
            None => BTreeMap::new(),
            Some(false) => {
                return Err(OutputError::NotARegularFile {
                    path: manifest_path,
                });
            }
            // With `force` a manifest that is not ours is replaced, its names never followed.
            Some(true) => match read_manifest(&manifest_path) {
                Ok(Some(listed)) => listed,
                _ if force => BTreeMap::new(),
                Ok(None) => {
                    return Err(OutputError::NotOurs {
                        path: manifest_path,
                    });
                }
                Err(error) => return Err(error),
            },
        };
        // Ours only while unchanged: a listed file the user edited is theirs now.
        let owned: BTreeMap<String, u64> = owned
            .into_iter()
            .filter(|(name, sum)| file_checksum(&folder.join(name)) == Some(*sum))
            .collect();
        let paths: Vec<PathBuf> = names.iter().map(|n| folder.join(n)).collect();
        for (name, path) in names.iter().zip(&paths) {
            match existing(path) {
                Some(false) => return Err(OutputError::NotARegularFile { path: path.clone() }),
                Some(true) if !force && !owned.contains_key(name) => {
                    return Err(OutputError::NotOurs { path: path.clone() });
                }
                _ => {}
            }
        }
        refuse_overwrite(paths.iter().map(PathBuf::as_path), true)?;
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
        let ours = self.owned.contains_key(name);
        write_atomic(&path, bytes, self.force || ours)?;
        self.owned.insert(name.to_string(), checksum(bytes));
        self.written.push(path);
        Ok(())
    }

    /// Records the manifest; returns the files written.
    pub fn finish(self) -> Result<Vec<PathBuf>, OutputError> {
        let mut manifest = format!("{MANIFEST_FORMAT}\n");
        for (name, sum) in &self.owned {
            manifest.push_str(&format!("{sum:016x} {name}\n"));
        }
        write_atomic(&self.folder.join(self.manifest), manifest.as_bytes(), true)?;
        Ok(self.written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_file_is_never_written_over_one_that_appeared() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("report.json");
        write_atomic(&path, b"first", false).expect("new");
        assert!(matches!(
            write_atomic(&path, b"second", false),
            Err(OutputError::Exists { .. })
        ));
        assert_eq!(fs::read(&path).expect("read"), b"first");
        write_atomic(&path, b"second", true).expect("forced");
        assert_eq!(fs::read(&path).expect("read"), b"second");
        // No temporary is left behind.
        assert_eq!(fs::read_dir(dir.path()).expect("list").count(), 1);
    }

    #[test]
    fn racing_writers_of_one_new_path_have_one_winner() {
        for round in 0..20 {
            let dir = tempfile::tempdir().expect("temp dir");
            let path = dir.path().join("new.json");
            let winners: usize = std::thread::scope(|scope| {
                let handles: Vec<_> = (0..4)
                    .map(|k| {
                        let path = path.clone();
                        scope.spawn(move || {
                            write_atomic(&path, format!("writer {k}").as_bytes(), false).is_ok()
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .map(|h| usize::from(h.join().expect("joins")))
                    .sum()
            });
            assert_eq!(winners, 1, "round {round}");
        }
    }

    #[test]
    fn folders_links_and_devices_are_never_replaced() {
        let dir = tempfile::tempdir().expect("temp dir");
        let folder = dir.path().join("out");
        fs::create_dir(&folder).expect("dir");
        for force in [false, true] {
            assert!(matches!(
                write_atomic(&folder, b"x", force),
                Err(OutputError::NotARegularFile { .. })
            ));
        }
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(dir.path().join("elsewhere.json"), &link).expect("link");
        assert!(matches!(
            write_atomic(&link, b"x", true),
            Err(OutputError::NotARegularFile { .. })
        ));
        assert!(matches!(
            refuse_overwrite([Path::new("/dev/null")], true),
            Err(OutputError::NotARegularFile { .. })
        ));
        let a = dir.path().join("a.json");
        let again = dir.path().join("./a.json");
        assert!(matches!(
            refuse_overwrite([a.as_path(), again.as_path()], true),
            Err(OutputError::NamedTwice { .. })
        ));
    }

    #[test]
    fn an_output_is_told_from_an_input_by_its_file_not_its_name() {
        let dir = tempfile::tempdir().expect("temp dir");
        let input = dir.path().join("v.csv");
        fs::write(&input, "pose,marker\n").expect("write");
        let link = dir.path().join("other.json");
        fs::hard_link(&input, &link).expect("link");
        let dotted = dir.path().join("sub/../v.csv");
        fs::create_dir(dir.path().join("sub")).expect("dir");
        for output in [&input, &link, &dotted] {
            assert!(
                matches!(
                    refuse_replacing_inputs([output.as_path()], [input.as_path()]),
                    Err(OutputError::IsInput { .. })
                ),
                "{}",
                output.display()
            );
        }
        let new = dir.path().join("new.json");
        assert!(refuse_replacing_inputs([new.as_path()], [input.as_path()]).is_ok());
        assert!(refuse_replacing_inputs([Path::new("-")], [Path::new("-")]).is_ok());
    }

    #[test]
    fn a_manifest_lists_plain_names_of_its_folder_only() {
        for name in ["report.json", ".hidden", "a..b"] {
            assert!(is_plain_name(name), "{name}");
        }
        for name in ["", ".", "..", "../x", "/etc/passwd", "a/b", "a\0b"] {
            assert!(!is_plain_name(name), "{name:?}");
        }
    }

    #[test]
    fn a_folder_replaces_only_the_files_it_wrote_unchanged() {
        let dir = tempfile::tempdir().expect("temp dir");
        let names = vec!["a.txt".to_string(), "b.txt".to_string()];
        let mut out = OwnedFolder::open(dir.path(), ".manifest", &names, false).expect("opens");
        out.write("a.txt", b"A").expect("writes");
        out.write("b.txt", b"B").expect("writes");
        out.finish().expect("finishes");
        // A second run replaces its own files ...
        assert!(OwnedFolder::open(dir.path(), ".manifest", &names, false).is_ok());
        // ... but not one the user edited since,
        fs::write(dir.path().join("b.txt"), "my notes").expect("edit");
        assert!(matches!(
            OwnedFolder::open(dir.path(), ".manifest", &names, false),
            Err(OutputError::NotOurs { .. })
        ));
        // nor any file listed by a manifest that is not ours.
        fs::write(dir.path().join("b.txt"), "B").expect("restore");
        fs::write(dir.path().join(".manifest"), "a.txt\nb.txt\n").expect("forge");
        assert!(matches!(
            OwnedFolder::open(dir.path(), ".manifest", &names, false),
            Err(OutputError::NotOurs { path }) if path.ends_with(".manifest")
        ));
        assert!(OwnedFolder::open(dir.path(), ".manifest", &names, true).is_ok());
    }
}
