//! Bounded, typed reads of the files a user hands the project: scenario and geometry
//! TOML, CSV records, partial validation results, shared libraries.
//!
//! Every input is a regular file of at most [`InputKind::limit`] bytes. The file is opened
//! without blocking (`O_NONBLOCK`, so a FIFO returns at once), its type and size are read
//! from the open descriptor, and the read itself stops one byte past the limit, so a file
//! that grows while it is read cannot pass it either. A FIFO, a device or a folder is
//! "not a regular file", which a missing path is not ("does not exist").
//!
//! ```
//! use nswrist_sim::input::{InputError, InputKind, read_text};
//! let e = read_text(std::path::Path::new("/dev/zero"), InputKind::Geometry).unwrap_err();
//! assert!(matches!(e, InputError::NotRegular { .. }));
//! assert!(e.to_string().contains("not a regular file"));
//! ```

use std::fs::File;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// What an input file holds; each kind has its own size limit.
///
/// ```
/// use nswrist_sim::input::{InputError, InputKind, read_text};
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
/// // The kind names the file in every refusal.
/// let e = read_text(&path, InputKind::Scenario).unwrap_err();
/// assert!(matches!(e, InputError::NotRegular { what: "scenario file", found: "directory", .. }));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum InputKind {
    /// A scenario file (TOML).
    Scenario,
    /// A geometry file (TOML).
    Geometry,
    /// A numeric CSV record (limb lengths, calibration poses).
    Csv,
    /// A partial validation result (JSON).
    Partial,
    /// A shard of a workspace analysis (JSON: its poses' figures, about 200 bytes each).
    WorkspaceShard,
    /// A shared library (ELF).
    Library,
}

impl InputKind {
    /// The largest file accepted, in bytes.
    ///
    /// A scenario or geometry file is a page of keys (the built-in ones are about 1 KiB);
    /// a CSV record may be a long simulation trace; a partial result holds fixed-size
    /// accumulators and a failing trial's scenario.
    ///
    /// ```
    /// use nswrist_sim::input::InputKind;
    /// // A geometry file is a page of keys: 64 KiB; a scenario 1 MiB; a CSV trace 1 GiB.
    /// assert_eq!(InputKind::Geometry.limit(), 65_536);
    /// assert!(InputKind::Scenario.limit() < InputKind::Csv.limit());
    /// ```
    pub const fn limit(self) -> u64 {
        match self {
            Self::Scenario => 1 << 20,
            Self::Geometry => 64 << 10,
            Self::Csv => 1 << 30,
            Self::Partial => 16 << 20,
            // nswrist_design::MAX_POSES (2 × 10⁶) poses of at most 320 bytes, and a header;
            // the CLI's tests hold the two together.
            Self::WorkspaceShard => 641 << 20,
            Self::Library => 256 << 20,
        }
    }

    /// The kind in a message: "scenario file".
    ///
    /// ```
    /// use nswrist_sim::input::InputKind;
    /// assert_eq!(InputKind::Csv.what(), "CSV file");
    /// ```
    pub const fn what(self) -> &'static str {
        match self {
            Self::Scenario => "scenario file",
            Self::Geometry => "geometry file",
            Self::Csv => "CSV file",
            Self::Partial => "partial result",
            Self::WorkspaceShard => "workspace shard",
            Self::Library => "shared library",
        }
    }
}

/// Why an input file was not read.
///
/// ```
/// use nswrist_sim::input::{InputError, InputKind, read_bytes};
/// let e = read_bytes(std::path::Path::new("no-such-geometry.toml"), InputKind::Geometry).unwrap_err();
/// assert_eq!(e.to_string(), "geometry file no-such-geometry.toml does not exist");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// Nothing at the path.
    #[error("{what} {path} does not exist")]
    Missing {
        /// The kind of input ([`InputKind::what`]).
        what: &'static str,
        /// The path given.
        path: String,
    },
    /// A folder, FIFO, device or socket.
    #[error("{what} {path} is not a regular file (it is a {found})")]
    NotRegular {
        /// The kind of input.
        what: &'static str,
        /// The path given.
        path: String,
        /// What it is instead: `directory`, `FIFO`, `character device`, ...
        found: &'static str,
    },
    /// Larger than [`InputKind::limit`].
    #[error("{what} {path} is larger than the limit of {limit} bytes for a {what}")]
    TooLarge {
        /// The kind of input.
        what: &'static str,
        /// The path given.
        path: String,
        /// The limit, bytes.
        limit: u64,
    },
    /// Text that is not UTF-8.
    #[error("{what} {path} is not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 {
        /// The kind of input.
        what: &'static str,
        /// The path given.
        path: String,
        /// The offset of the first invalid byte.
        offset: usize,
    },
    /// The operating system refused the read (permissions, I/O).
    #[error("cannot read {what} {path}: {reason}")]
    Io {
        /// The kind of input.
        what: &'static str,
        /// The path given.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
}

/// An open input file: a regular file, read at most up to its kind's limit.
///
/// ```
/// use std::io::Read;
/// use nswrist_sim::input::{Input, InputKind};
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-smc.toml");
/// // Read it like any reader: here the first line, Section VI's comment.
/// let mut head = [0u8; 15];
/// Input::open(&path, InputKind::Scenario).unwrap().read_exact(&mut head).unwrap();
/// assert_eq!(&head, b"# Section VI of");
/// ```
#[derive(Debug)]
pub struct Input {
    reader: std::io::Take<File>,
    kind: InputKind,
    path: String,
}

impl Input {
    /// Open `path` as an input of `kind`: refuse at once (without blocking) anything but
    /// a regular file within the limit.
    ///
    /// # Errors
    /// [`InputError::Missing`], [`InputError::NotRegular`], [`InputError::TooLarge`],
    /// [`InputError::Io`].
    ///
    /// ```
    /// use nswrist_sim::input::{Input, InputError, InputKind};
    /// // A FIFO would block a plain open; this one returns at once, refused.
    /// let e = Input::open(std::path::Path::new("/dev/null"), InputKind::Csv).unwrap_err();
    /// assert!(matches!(e, InputError::NotRegular { found: "character device", .. }));
    /// ```
    pub fn open(path: &Path, kind: InputKind) -> Result<Self, InputError> {
        let shown = path.display().to_string();
        let what = kind.what();
        let io = |e: std::io::Error| match e.kind() {
            std::io::ErrorKind::NotFound => InputError::Missing {
                what,
                path: shown.clone(),
            },
            _ => InputError::Io {
                what,
                path: shown.clone(),
                reason: e.to_string(),
            },
        };
        // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting.
        let file = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
            .open(path)
            .map_err(io)?;
        let meta = file.metadata().map_err(io)?;
        let t = meta.file_type();
        if !t.is_file() {
            let found = if t.is_dir() {
                "directory"
            } else if t.is_fifo() {
                "FIFO"
            } else if t.is_char_device() {
                "character device"
            } else if t.is_block_device() {
                "block device"
            } else if t.is_socket() {
                "socket"
            } else {
                "special file"
            };
            return Err(InputError::NotRegular {
                what,
                path: shown,
                found,
            });
        }
        if meta.len() > kind.limit() {
            return Err(InputError::TooLarge {
                what,
                path: shown,
                limit: kind.limit(),
            });
        }
        Ok(Self {
            // One byte past the limit shows a file that grew while it was read.
            reader: file.take(kind.limit() + 1),
            kind,
            path: shown,
        })
    }

    /// The whole file, refused when it grew past the limit.
    ///
    /// # Errors
    /// [`InputError::TooLarge`], [`InputError::Io`].
    ///
    /// ```
    /// use nswrist_sim::input::{Input, InputKind};
    /// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-smc.toml");
    /// let bytes = Input::open(&path, InputKind::Scenario).unwrap().read_all().unwrap();
    /// assert_eq!(bytes, std::fs::read(&path).unwrap());
    /// ```
    pub fn read_all(mut self) -> Result<Vec<u8>, InputError> {
        let mut bytes = Vec::new();
        self.read_to_end(&mut bytes).map_err(|e| self.error(&e))?;
        Ok(bytes)
    }

    /// The error of an I/O failure while reading: [`InputError::TooLarge`] when the file
    /// passed its limit (see [`Read`] on [`Input`]), else [`InputError::Io`].
    ///
    /// ```
    /// use nswrist_sim::input::{Input, InputError, InputKind};
    /// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-smc.toml");
    /// let input = Input::open(&path, InputKind::Geometry).unwrap();
    /// let grew = std::io::Error::from(std::io::ErrorKind::FileTooLarge);
    /// assert!(matches!(input.error(&grew), InputError::TooLarge { limit: 65_536, .. }));
    /// ```
    pub fn error(&self, e: &std::io::Error) -> InputError {
        if e.kind() == std::io::ErrorKind::FileTooLarge {
            InputError::TooLarge {
                what: self.kind.what(),
                path: self.path.clone(),
                limit: self.kind.limit(),
            }
        } else {
            InputError::Io {
                what: self.kind.what(),
                path: self.path.clone(),
                reason: e.to_string(),
            }
        }
    }
}

impl Read for Input {
    /// Reads the file; past the kind's limit, an error of kind
    /// [`std::io::ErrorKind::FileTooLarge`].
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.reader.read(buf)?;
        if self.reader.limit() == 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::FileTooLarge,
                format!(
                    "larger than the limit of {} bytes for a {}",
                    self.kind.limit(),
                    self.kind.what()
                ),
            ));
        }
        Ok(n)
    }
}

/// The bytes of the input file `path` of `kind` ([`Input::open`], [`Input::read_all`]).
///
/// # Errors
/// As [`Input::open`] and [`Input::read_all`].
///
/// ```
/// use nswrist_sim::input::{InputKind, read_bytes};
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-smc.toml");
/// assert!(read_bytes(&path, InputKind::Scenario).unwrap().starts_with(b"# Section VI"));
/// ```
pub fn read_bytes(path: &Path, kind: InputKind) -> Result<Vec<u8>, InputError> {
    Input::open(path, kind)?.read_all()
}

/// The text of the input file `path` of `kind`: [`read_bytes`], refused unless UTF-8.
///
/// # Errors
/// As [`read_bytes`], and [`InputError::NotUtf8`].
///
/// ```
/// use nswrist_sim::Scenario;
/// use nswrist_sim::input::{InputKind, read_text};
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-smc.toml");
/// // The file behind the built-in scenario of the same name.
/// let text = read_text(&path, InputKind::Scenario).unwrap();
/// let s = Scenario::from_toml_str(&text, "paper-smc.toml", &[]).unwrap();
/// assert_eq!(s, Scenario::builtin("paper-smc").unwrap());
/// ```
pub fn read_text(path: &Path, kind: InputKind) -> Result<String, InputError> {
    let bytes = read_bytes(path, kind)?;
    String::from_utf8(bytes).map_err(|e| InputError::NotUtf8 {
        what: kind.what(),
        path: path.display().to_string(),
        offset: e.utf8_error().valid_up_to(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("nswrist-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn regular_files_within_the_limit_are_read() {
        let dir = scratch("ok");
        let f = dir.join("g.toml");
        std::fs::write(&f, "a = 1\n").unwrap();
        assert_eq!(read_text(&f, InputKind::Geometry).unwrap(), "a = 1\n");
        // Exactly at the limit is accepted, one byte more is not.
        let limit = InputKind::Geometry.limit() as usize;
        std::fs::write(&f, vec![b'#'; limit]).unwrap();
        assert_eq!(read_bytes(&f, InputKind::Geometry).unwrap().len(), limit);
        std::fs::write(&f, vec![b'#'; limit + 1]).unwrap();
        let e = read_bytes(&f, InputKind::Geometry).unwrap_err();
        assert!(
            matches!(e, InputError::TooLarge { limit: l, .. } if l == limit as u64),
            "{e}"
        );
        assert!(e.to_string().contains("65536 bytes"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn special_files_are_not_regular_and_missing_ones_do_not_exist() {
        let dir = scratch("special");
        let fifo = dir.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Returns at once: no writer is needed to refuse it.
            let e = read_text(&fifo, InputKind::Scenario).unwrap_err();
            assert!(
                matches!(e, InputError::NotRegular { found: "FIFO", .. }),
                "{e}"
            );
        }
        for (path, found) in [
            ("/dev/zero", "character device"),
            ("/dev/null", "character device"),
        ] {
            let e = read_text(Path::new(path), InputKind::Csv).unwrap_err();
            assert_eq!(
                e,
                InputError::NotRegular {
                    what: "CSV file",
                    path: path.into(),
                    found
                }
            );
        }
        let e = read_text(&dir, InputKind::Scenario).unwrap_err();
        assert!(
            matches!(
                e,
                InputError::NotRegular {
                    found: "directory",
                    ..
                }
            ),
            "{e}"
        );
        let e = read_text(&dir.join("none.toml"), InputKind::Scenario).unwrap_err();
        assert!(matches!(e, InputError::Missing { .. }), "{e}");
        assert!(e.to_string().ends_with("none.toml does not exist"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn text_must_be_utf8() {
        let dir = scratch("utf8");
        let f = dir.join("s.toml");
        std::fs::write(&f, b"name = \"a\xffb\"\n").unwrap();
        let e = read_text(&f, InputKind::Scenario).unwrap_err();
        assert!(matches!(e, InputError::NotUtf8 { offset: 9, .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_stream_past_the_limit_is_refused_while_read() {
        let dir = scratch("stream");
        let f = dir.join("r.csv");
        std::fs::write(&f, "t\n1\n").unwrap();
        let mut input = Input::open(&f, InputKind::Csv).unwrap();
        // Shrink the budget as a file that grew after the size check would.
        input.reader.set_limit(2);
        let mut buf = Vec::new();
        let e = input.read_to_end(&mut buf).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
        assert!(matches!(input.error(&e), InputError::TooLarge { .. }));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
