//! Output files: refused when unsafe, written under a temporary name, renamed into place,
//! and removed if the run is interrupted.
//!
//! Every file the binary writes goes through [`OutputFile`] (or [`write_atomic`]):
//! - a target that exists and is not a regular file (a symlink, a device, a FIFO, a
//!   socket, a directory) is refused before anything is written, and left untouched;
//! - the bytes go to a new sibling `NAME.PID.tmp`, created exclusively (never through a
//!   symlink), then renamed over the target, so a reader never sees half a file;
//! - on SIGINT or SIGTERM ([`install_signal_handlers`]) the temporary files in progress
//!   are removed, one line says what was not written, and the exit code is 128 + signal.

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and is not something the binary may replace (exit code 2).
    #[error("refusing to write {path}: it is {what}; give a path to a regular file or a new one")]
    UnsafeTarget {
        /// The refused path.
        path: PathBuf,
        /// What it is, e.g. "a symbolic link".
        what: &'static str,
    },
    /// The file system refused (exit code 1).
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl OutputError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// What an existing path is, for a refusal; `None` when it is a regular file.
fn unsafe_kind(meta: &std::fs::Metadata) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_file() {
        None
    } else if t.is_symlink() {
        Some("a symbolic link")
    } else if t.is_dir() {
        Some("a directory")
    } else if t.is_char_device() || t.is_block_device() {
        Some("a device")
    } else if t.is_fifo() {
        Some("a FIFO")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// Refuse a file target that exists and is not a regular file.
///
/// # Errors
/// [`OutputError::UnsafeTarget`], or [`OutputError::Io`] when the path cannot be examined.
pub fn check_file_target(path: &Path) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) => match unsafe_kind(&meta) {
            None => Ok(()),
            Some(what) => Err(OutputError::UnsafeTarget {
                path: path.to_path_buf(),
                what,
            }),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(OutputError::io(path, e)),
    }
}

/// Make sure `dir` is a real directory (created if absent, never a symlink), and that
/// none of `names` inside it is an unsafe target.
///
/// # Errors
/// As [`check_file_target`], for the directory or any of the names.
pub fn prepare_dir(dir: &Path, names: &[&str]) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(dir) {
        Ok(meta) if meta.file_type().is_dir() => {}
        Ok(meta) => {
            return Err(OutputError::UnsafeTarget {
                path: dir.to_path_buf(),
                what: unsafe_kind(&meta).unwrap_or("a regular file, not a directory"),
            });
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        }
        Err(e) => return Err(OutputError::io(dir, e)),
    }
    names
        .iter()
        .try_for_each(|name| check_file_target(&dir.join(name)))
}

/// The temporary files in progress, removed by the signal handler.
static IN_PROGRESS: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

fn registry() -> std::sync::MutexGuard<'static, Vec<(PathBuf, PathBuf)>> {
    IN_PROGRESS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A file being written under a temporary name; [`OutputFile::commit`] renames it into
/// place, and dropping it uncommitted removes it.
pub struct OutputFile {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl fmt::Debug for OutputFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OutputFile")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl OutputFile {
    /// Start writing `path` (its directory is created if needed).
    ///
    /// # Errors
    /// [`OutputError`] for an unsafe target or a file-system failure.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        check_file_target(path)?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
            }
        }
        let tmp = temporary_name(path);
        // Registered before it exists, so a signal between the two cannot leave it behind.
        registry().push((tmp.clone(), path.to_path_buf()));
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| {
                unregister(&tmp);
                OutputError::io(path, e)
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The buffered writer into the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        // Only `commit`, which consumes the file, takes the writer out.
        self.writer
            .as_mut()
            .expect("an OutputFile has its writer until it is committed")
    }

    /// Wrap an I/O error of this file's writes.
    pub fn error(&self, e: std::io::Error) -> OutputError {
        OutputError::io(&self.path, e)
    }

    /// Flush, sync and rename into place.
    ///
    /// # Errors
    /// [`OutputError::Io`]; the temporary file is then removed.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let result = (|| -> std::io::Result<()> {
            if let Some(writer) = self.writer.take() {
                let file = writer.into_inner().map_err(|e| e.into_error())?;
                file.sync_all()?;
            }
            // Under the registry's lock: the signal handler either sees the temporary
            // file (and removes it) or the renamed target, never a half state.
            let mut files = registry();
            std::fs::rename(&self.tmp, &self.path)?;
            files.retain(|(tmp, _)| tmp != &self.tmp);
            Ok(())
        })();
        result.map_err(|e| OutputError::io(&self.path, e))
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        // After a successful commit the temporary name no longer exists.
        self.writer = None;
        let _ = std::fs::remove_file(&self.tmp);
        unregister(&self.tmp);
    }
}

fn unregister(tmp: &Path) {
    registry().retain(|(t, _)| t != tmp);
}

/// Write `bytes` to `path` through [`OutputFile`].
///
/// # Errors
/// [`OutputError`] (as `anyhow::Error`).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut file = OutputFile::create(path)?;
    file.writer().write_all(bytes).map_err(|e| file.error(e))?;
    file.commit()?;
    Ok(())
}

fn temporary_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// On SIGINT or SIGTERM: remove the temporary files in progress, say which outputs were
/// not written, and exit with 130 or 143.
///
/// # Errors
/// When the handlers cannot be installed.
pub fn install_signal_handlers() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let files = registry();
                let mut lost: Vec<String> = Vec::new();
                for (tmp, target) in files.iter() {
                    let _ = std::fs::remove_file(tmp);
                    lost.push(target.display().to_string());
                }
                let name = if signal == SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                if lost.is_empty() {
                    eprintln!("nswrist: interrupted by {name}");
                } else {
                    eprintln!(
                        "nswrist: interrupted by {name}: not written: {}",
                        lost.join(", ")
                    );
                }
                std::process::exit(128 + signal);
            }
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("nswrist-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn writes_replace_regular_files_only() {
        let dir = scratch("replace");
        let file = dir.join("a.txt");
        write_atomic(&file, b"one").unwrap();
        write_atomic(&file, b"two").unwrap();
        assert_eq!(std::fs::read(&file).unwrap(), b"two");
        let link = dir.join("link");
        std::os::unix::fs::symlink(&file, &link).unwrap();
        let e = write_atomic(&link, b"three").unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read(&file).unwrap(), b"two");
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        let e = write_atomic(&dir, b"x").unwrap_err();
        assert!(e.to_string().contains("directory"), "{e}");
        let e = write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
        assert!(e.to_string().contains("a device"), "{e}");
        // No temporary file is left behind.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn uncommitted_files_vanish() {
        let dir = scratch("drop");
        let target = dir.join("b.csv");
        {
            let mut f = OutputFile::create(&target).unwrap();
            f.writer().write_all(b"partial").unwrap();
            assert_eq!(registry().iter().filter(|(_, t)| t == &target).count(), 1);
        }
        assert!(registry().iter().all(|(_, t)| t != &target));
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn directories_must_be_real() {
        let dir = scratch("dirs");
        let link = dir.join("out-link");
        std::os::unix::fs::symlink(&dir, &link).unwrap();
        assert!(matches!(
            prepare_dir(&link, &[]),
            Err(OutputError::UnsafeTarget { .. })
        ));
        let fresh = dir.join("new/deeper");
        prepare_dir(&fresh, &["x"]).unwrap();
        assert!(fresh.is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
