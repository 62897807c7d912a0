//! Output files that are all written or not at all, and that leave nothing behind.
//!
//! Every file the CLI and the Python package write goes through an [`OutputSet`]:
//! - a target that exists and is not a regular file (a symlink, a device, a FIFO, a
//!   socket, a directory) is refused before anything is written, and left untouched; so is
//!   an output folder that is not a real directory;
//! - the bytes go to new siblings `NAME.PID.tmp`, created exclusively (never through a
//!   symlink); [`OutputSet::commit`] renames them into place together, after every file
//!   is complete, so a reader never sees half a file or half a set;
//! - a set dropped without a commit (a refused or failed run) removes its temporary files
//!   and the folders it made; so does [`abandon_in_progress`], which a signal handler
//!   calls for every set of the process at once;
//! - temporary files `NAME.PID.tmp` of the set's names left by a process that is gone (a
//!   run killed by SIGKILL) are removed when a set is made in their folder, and listed in
//!   [`OutputSet::removed_stale`].
//!
//! ```
//! # let dir = std::env::temp_dir().join(format!("nswrist-output-doc-{}", std::process::id()));
//! use nswrist_report::output::OutputSet;
//! let mut set = OutputSet::create(&dir, &["a.txt", "b.txt"])?;
//! set.put("a.txt", b"one")?;
//! set.put("b.txt", b"two")?;
//! set.commit()?; // both appear here, not before
//! assert_eq!(std::fs::read(dir.join("b.txt"))?, b"two");
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Why an output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and is not something that may be replaced (bad input).
    #[error("refusing to write {path}: it is {what}; give a path to a regular file or a new one")]
    UnsafeTarget {
        /// The refused path.
        path: PathBuf,
        /// What it is, e.g. "a symbolic link".
        what: &'static str,
    },
    /// The file system refused (a run that could not complete).
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder being written.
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
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_symlink() {
        return Some("a symbolic link");
    }
    if t.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() || t.is_block_device() {
            return Some("a device");
        }
        if t.is_fifo() {
            return Some("a FIFO");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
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

/// Refuse, before any work, a folder `dir` that exists and is not a real directory (a
/// symlink included), or any of `names` inside it that is an unsafe target. Creates
/// nothing.
///
/// # Errors
/// As [`check_file_target`], for the folder or any of the names.
pub fn check_targets(dir: &Path, names: &[&str]) -> Result<(), OutputError> {
    match std::fs::symlink_metadata(dir) {
        Ok(meta) if meta.file_type().is_dir() => names
            .iter()
            .try_for_each(|name| check_file_target(&dir.join(name))),
        Ok(meta) => Err(OutputError::UnsafeTarget {
            path: dir.to_path_buf(),
            what: unsafe_kind(&meta).unwrap_or("a regular file, not a directory"),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(OutputError::io(dir, e)),
    }
}

/// The temporary files and folders of every set in progress in this process.
#[derive(Debug, Default)]
struct InProgress {
    /// (temporary file, its target).
    files: Vec<(PathBuf, PathBuf)>,
    /// Folders made by a set not yet committed, in the order they were made.
    folders: Vec<PathBuf>,
}

static IN_PROGRESS: Mutex<InProgress> = Mutex::new(InProgress {
    files: Vec::new(),
    folders: Vec::new(),
});

fn registry() -> MutexGuard<'static, InProgress> {
    IN_PROGRESS.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Remove the folders in `folders` (innermost first) that are empty; others stay.
fn remove_folders(folders: &[PathBuf]) {
    for dir in folders.iter().rev() {
        let _ = std::fs::remove_dir(dir);
    }
}

/// The registry locked after every temporary file in progress was removed, with the
/// targets they were meant for. While it is held no set can commit, so a process that
/// exits holding it leaves every output as it was before the run.
#[derive(Debug)]
pub struct Abandoned {
    _lock: MutexGuard<'static, InProgress>,
    not_written: Vec<PathBuf>,
}

impl Abandoned {
    /// The targets whose temporary files were removed.
    pub fn not_written(&self) -> &[PathBuf] {
        &self.not_written
    }
}

/// For a signal handler: remove the temporary files of every set in progress and the
/// folders those sets made, and keep every set from committing afterwards. Exit the
/// process while the returned value is alive.
pub fn abandon_in_progress() -> Abandoned {
    let mut lock = registry();
    let files = std::mem::take(&mut lock.files);
    for (tmp, _) in &files {
        let _ = std::fs::remove_file(tmp);
    }
    remove_folders(&std::mem::take(&mut lock.folders));
    Abandoned {
        _lock: lock,
        not_written: files.into_iter().map(|(_, target)| target).collect(),
    }
}

/// A file being written under its temporary name. It is committed with the
/// [`OutputSet`] it is staged in; dropped otherwise, it removes itself.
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
    fn create(path: &Path) -> Result<Self, OutputError> {
        check_file_target(path)?;
        let tmp = temporary_name(path);
        // Made and registered under the lock: an interrupt sees both or neither.
        let mut lock = registry();
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| OutputError::io(path, e))?;
        lock.files.push((tmp.clone(), path.to_path_buf()));
        drop(lock);
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The file's final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Wrap an I/O error of this file's writes.
    pub fn error(&self, e: std::io::Error) -> OutputError {
        OutputError::io(&self.path, e)
    }

    fn writer(&mut self) -> std::io::Result<&mut BufWriter<File>> {
        self.writer
            .as_mut()
            .ok_or_else(|| std::io::Error::other("the file was already closed"))
    }

    /// Flush and sync to disk (before any rename of its set).
    fn close(&mut self) -> Result<(), OutputError> {
        let result = (|| {
            if let Some(writer) = self.writer.take() {
                let file = writer.into_inner().map_err(|e| e.into_error())?;
                file.sync_all()?;
            }
            Ok(())
        })();
        result.map_err(|e| self.error(e))
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer()?.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.writer()?.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer()?.flush()
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        // After its set's commit the temporary name no longer exists.
        self.writer = None;
        let _ = std::fs::remove_file(&self.tmp);
        unregister(&self.tmp);
    }
}

fn unregister(tmp: &Path) {
    registry().files.retain(|(t, _)| t != tmp);
}

fn temporary_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Whether process `pid` is running: `Some` from `/proc` on Linux, `None` where there
/// is no `/proc` to ask.
fn process_alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// The temporary files `NAME.PID.tmp` of `names` in `dir` whose process is gone (or is
/// this one, which has not made them), with that process id.
fn stale_temporaries(dir: &Path, names: &[&str]) -> Vec<(PathBuf, u32)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let ours = registry()
        .files
        .iter()
        .map(|(tmp, _)| tmp.clone())
        .collect::<Vec<_>>();
    let mut stale = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(text) = file_name.to_str() else {
            continue;
        };
        let Some(pid) = names.iter().find_map(|name| {
            let middle = text.strip_prefix(name)?.strip_prefix('.')?;
            let digits = middle.strip_suffix(".tmp")?;
            digits
                .bytes()
                .all(|b| b.is_ascii_digit())
                .then(|| digits.parse::<u32>().ok())?
        }) else {
            continue;
        };
        let path = entry.path();
        let regular = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file());
        let gone = if pid == std::process::id() {
            !ours.contains(&path)
        } else {
            process_alive(pid) == Some(false)
        };
        if regular && gone {
            stale.push((path, pid));
        }
    }
    stale.sort();
    stale
}

/// Files written together into one folder: all renamed into place by
/// [`OutputSet::commit`], or none (see the [module](self)).
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    /// Folders this set made, outermost first.
    made: Vec<PathBuf>,
    staged: Vec<OutputFile>,
    stale: Vec<PathBuf>,
}

impl OutputSet {
    /// Refuse unsafe targets ([`check_targets`]), make `dir` if it is missing (every
    /// folder made is removed again unless the set commits), and remove the stale
    /// temporary files of `names` in it.
    ///
    /// # Errors
    /// [`OutputError`] for an unsafe target or a file-system failure; nothing is left made.
    pub fn create(dir: &Path, names: &[&str]) -> Result<Self, OutputError> {
        check_targets(dir, names)?;
        let mut set = Self {
            dir: dir.to_path_buf(),
            made: Vec::new(),
            staged: Vec::new(),
            stale: Vec::new(),
        };
        set.make_folders()?;
        for (path, _) in stale_temporaries(dir, names) {
            if std::fs::remove_file(&path).is_ok() {
                set.stale.push(path);
            }
        }
        Ok(set)
    }

    /// Make `self.dir` and its missing parents one by one, each registered before it is
    /// made, so that an interrupt or a drop removes exactly the folders made here.
    fn make_folders(&mut self) -> Result<(), OutputError> {
        let mut missing: Vec<&Path> = Vec::new();
        for dir in self.dir.ancestors().filter(|d| !d.as_os_str().is_empty()) {
            match std::fs::symlink_metadata(dir) {
                Ok(meta) if meta.file_type().is_dir() => break,
                // A symlink or a file on the way: let create_dir say why.
                Ok(_) => break,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => missing.push(dir),
                Err(e) => return Err(OutputError::io(dir, e)),
            }
        }
        for dir in missing.into_iter().rev() {
            // Made and registered under the lock: an interrupt sees both or neither.
            let mut lock = registry();
            match std::fs::create_dir(dir) {
                Ok(()) => {
                    lock.folders.push(dir.to_path_buf());
                    self.made.push(dir.to_path_buf());
                }
                // Made by someone else meanwhile: not ours to remove.
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir() => {}
                Err(e) => return Err(OutputError::io(dir, e)),
            }
        }
        Ok(())
    }

    /// The folder the set writes into.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The stale temporary files that [`OutputSet::create`] removed.
    pub fn removed_stale(&self) -> &[PathBuf] {
        &self.stale
    }

    /// Start the file `name` of the folder under its temporary name. It is written only
    /// when [`staged`](OutputSet::stage) and committed.
    ///
    /// # Errors
    /// [`OutputError`] for an unsafe target or a file-system failure.
    pub fn file(&self, name: &str) -> Result<OutputFile, OutputError> {
        OutputFile::create(&self.dir.join(name))
    }

    /// Keep a complete file for the commit.
    pub fn stage(&mut self, file: OutputFile) {
        self.staged.push(file);
    }

    /// Write the file `name` with `bytes` and stage it.
    ///
    /// # Errors
    /// [`OutputError`] for an unsafe target or a file-system failure.
    pub fn put(&mut self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let mut file = self.file(name)?;
        file.write_all(bytes).map_err(|e| file.error(e))?;
        self.stage(file);
        Ok(())
    }

    /// Flush and sync every staged file, then rename them all into place.
    ///
    /// # Errors
    /// [`OutputError::Io`] when a file cannot be completed (then none is renamed) or
    /// renamed; the temporary files left are removed.
    pub fn commit(mut self) -> Result<(), OutputError> {
        for file in &mut self.staged {
            file.close()?;
        }
        // Under the registry's lock: an interrupt either removes every temporary file
        // first, and then nothing is renamed, or waits until all are renamed.
        let mut lock = registry();
        if self
            .staged
            .iter()
            .any(|f| !lock.files.iter().any(|(t, _)| t == &f.tmp))
        {
            return Err(OutputError::io(
                &self.dir,
                std::io::Error::other("the output was abandoned"),
            ));
        }
        for file in &self.staged {
            std::fs::rename(&file.tmp, &file.path).map_err(|e| file.error(e))?;
            lock.files.retain(|(t, _)| t != &file.tmp);
        }
        let made = std::mem::take(&mut self.made);
        lock.folders.retain(|d| !made.contains(d));
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        // Uncommitted: the files first, so that the folders are empty.
        self.staged.clear();
        remove_folders(&self.made);
        let made = std::mem::take(&mut self.made);
        registry().folders.retain(|d| !made.contains(d));
    }
}

/// Write one file through an [`OutputSet`] of its folder.
///
/// # Errors
/// [`OutputError`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let (dir, name) = split(path)?;
    let mut set = OutputSet::create(dir, &[name])?;
    set.put(name, bytes)?;
    set.commit()
}

/// The folder and the file name of a file target.
///
/// # Errors
/// [`OutputError::UnsafeTarget`] for a path without a file name (`/`, `..`).
pub fn split(path: &Path) -> Result<(&Path, &str), OutputError> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|_| !path.ends_with(".."));
    match name {
        Some(name) => Ok((
            path.parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new(".")),
            name,
        )),
        None => Err(OutputError::UnsafeTarget {
            path: path.to_path_buf(),
            what: "not a file name",
        }),
    }
}

/// Tests that make sets take this lock: [`abandon_in_progress`] acts on every set of the
/// process.
#[cfg(test)]
pub(crate) fn test_serial() -> MutexGuard<'static, ()> {
    static SERIAL: Mutex<()> = Mutex::new(());
    SERIAL.lock().unwrap_or_else(PoisonError::into_inner)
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

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_replace_regular_files_only() {
        let _serial = test_serial();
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
        assert!(write_atomic(Path::new("/"), b"x").is_err());
        // No temporary file is left behind.
        assert_eq!(names(&dir), ["a.txt", "link"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_uncommitted_set_leaves_nothing_not_even_its_folders() {
        let _serial = test_serial();
        let dir = scratch("drop");
        let deep = dir.join("new/deeper");
        {
            let mut set = OutputSet::create(&deep, &["b.csv", "c.svg"]).unwrap();
            let mut f = set.file("b.csv").unwrap();
            f.write_all(b"partial").unwrap();
            set.stage(f);
            set.put("c.svg", b"<svg/>").unwrap();
            assert!(deep.is_dir());
            assert_eq!(registry().folders.len(), 2);
        }
        assert!(registry().files.iter().all(|(_, t)| !t.starts_with(&dir)));
        assert!(registry().folders.iter().all(|d| !d.starts_with(&dir)));
        assert!(names(&dir).is_empty(), "{:?}", names(&dir));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_committed_set_keeps_every_file_and_its_folder() {
        let _serial = test_serial();
        let dir = scratch("commit");
        let out = dir.join("out");
        let mut set = OutputSet::create(&out, &["x", "y"]).unwrap();
        set.put("x", b"1").unwrap();
        set.put("y", b"2").unwrap();
        // Nothing is in place before the commit.
        assert!(!out.join("x").exists() && !out.join("y").exists());
        set.commit().unwrap();
        assert_eq!(names(&out), ["x", "y"]);
        assert!(registry().folders.iter().all(|d| !d.starts_with(&dir)));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn folders_must_be_real() {
        let _serial = test_serial();
        let dir = scratch("dirs");
        let link = dir.join("out-link");
        std::os::unix::fs::symlink(&dir, &link).unwrap();
        assert!(matches!(
            OutputSet::create(&link, &[]),
            Err(OutputError::UnsafeTarget { .. })
        ));
        let file = dir.join("plain");
        std::fs::write(&file, "x").unwrap();
        assert!(OutputSet::create(&file.join("below"), &["a"]).is_err());
        assert_eq!(names(&dir), ["out-link", "plain"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn stale_temporaries_of_gone_processes_are_removed() {
        let _serial = test_serial();
        let dir = scratch("stale");
        // A process that has exited: its id is free (until the system reuses it).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let gone = child.id();
        child.wait().unwrap();
        let mine = std::process::id();
        for name in [
            format!("trace.csv.{gone}.tmp"),
            format!("trace.csv.{mine}.tmp"),
            // A live process's file, another name's, and one not of this pattern stay.
            "trace.csv.1.tmp".to_string(),
            format!("other.csv.{gone}.tmp"),
            "trace.csv.x1.tmp".to_string(),
        ] {
            std::fs::write(dir.join(name), "x").unwrap();
        }
        let set = OutputSet::create(&dir, &["trace.csv"]).unwrap();
        let removed: Vec<_> = set
            .removed_stale()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        let mut want = vec![
            format!("trace.csv.{gone}.tmp"),
            format!("trace.csv.{mine}.tmp"),
        ];
        want.sort();
        assert_eq!(removed, want);
        assert_eq!(
            names(&dir),
            [
                format!("other.csv.{gone}.tmp"),
                "trace.csv.1.tmp".to_string(),
                "trace.csv.x1.tmp".to_string()
            ]
        );
        drop(set);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn abandoning_removes_files_and_made_folders_and_blocks_the_commit() {
        let _serial = test_serial();
        let dir = scratch("abandon");
        let out = dir.join("made");
        let mut set = OutputSet::create(&out, &["t"]).unwrap();
        set.put("t", b"bytes").unwrap();
        let lost = {
            let abandoned = abandon_in_progress();
            abandoned.not_written().to_vec()
        };
        assert!(lost.contains(&out.join("t")), "{lost:?}");
        assert!(!out.exists());
        assert!(set.commit().is_err());
        assert!(names(&dir).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
