//! Numeric CSV records read by column name, streamed row by row, bounded, with every
//! error placed at `file:line`: the limb-length records of `nswrist fk` and the poses of
//! `nswrist calibrate`.
//!
//! The file must be a regular file within [`InputKind::Csv`]'s size limit
//! ([`crate::input`]), every line at most [`MAX_LINE`] bytes, and the rows at most the
//! caller's count, so neither a huge file nor one endless line can take the memory.
//! Columns are found by name (any order, others ignored), so a `nswrist simulate` trace
//! is valid input wherever its columns fit.
//!
//! ```
//! use nswrist_sim::columns::{Columns, ColumnsError};
//! let dir = std::env::temp_dir().join(format!("nswrist-columns-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("lengths.csv");
//! std::fs::write(&path, "d2,t,d1\n0.30,0,0.31\n0.29,0.001,nan\n").unwrap();
//! let mut rows = Columns::open(&path, "--lengths", ["t", "d1", "d2"], 10).unwrap();
//! assert_eq!(rows.next_row().unwrap(), Some((2, [0.0, 0.31, 0.30])));
//! let e = rows.next_row().unwrap_err();
//! assert!(matches!(e, ColumnsError::NotFinite { line: 3, key: "d1", .. }));
//! assert!(e.to_string().ends_with("lengths.csv:3: `d1` is not finite: `nan`"));
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

use std::io::Read;
use std::path::Path;

use nswrist_geometry::Sig;

use crate::input::{Input, InputError, InputKind};

/// The longest line accepted, bytes (a `nswrist simulate` trace row is about 600).
pub const MAX_LINE: usize = 64 << 10;

/// The most characters of a user's text a message quotes.
const QUOTED: usize = 40;

/// Why a CSV record was refused; each variant names the file, and the line where it has
/// one.
///
/// ```
/// use nswrist_sim::columns::{ColumnsError, read_columns};
/// # let dir = std::env::temp_dir().join(format!("nswrist-doc-columns-error-{}", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("poses.csv");
/// std::fs::write(&path, "alpha,beta,gamma\n1.0,0.5,0.1\n").unwrap();
/// // A calibration record needs the limb readings too.
/// let e = read_columns(&path, "--poses", ["alpha", "beta", "gamma", "d1", "d2"], 10).unwrap_err();
/// assert!(matches!(e, ColumnsError::Header { .. }));
/// assert!(e.to_string().ends_with(":1: the header must name the columns `alpha,beta,gamma,d1,d2`, found `alpha,beta,gamma`"));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ColumnsError {
    /// The file itself could not be read (the flag that named it is the message).
    #[error("{flag}")]
    Input {
        /// The flag or key that gave the path, e.g. `--lengths`.
        flag: String,
        /// Why the file was not read.
        #[source]
        source: InputError,
    },
    /// The header lacks a column.
    #[error("{file}:1: the header must name the columns `{expected}`, found `{found}`")]
    Header {
        /// The file.
        file: String,
        /// The columns required, comma-separated.
        expected: String,
        /// The header found (at most 40 characters of it).
        found: String,
    },
    /// A CSV syntax, size, line-length or I/O error, at `place` (`file:line` or `file`).
    #[error("{place}: {reason}")]
    Read {
        /// `file:line`, or `file` when the error has no line.
        place: String,
        /// The reader's or the file's reason.
        reason: String,
    },
    /// More rows than the caller's cap.
    #[error("{file}:{line}: more than {max} rows: a record holds at most {max} rows")]
    TooManyRows {
        /// The file.
        file: String,
        /// The line of the first row past the cap.
        line: u64,
        /// The cap.
        max: u64,
    },
    /// A field that is not a number.
    #[error("{file}:{line}: `{key}` is not a number: `{value}`")]
    NotNumber {
        /// The file.
        file: String,
        /// The line.
        line: u64,
        /// The column.
        key: &'static str,
        /// The field (at most 40 characters of it).
        value: String,
    },
    /// A limb-length record's row that breaks the record's rules ([`LengthRecord`]).
    #[error("{file}:{line}: {fault}")]
    BadLengths {
        /// The file.
        file: String,
        /// The line.
        line: u64,
        /// What is wrong.
        fault: LengthFault,
    },
    /// A limb-length record with fewer rows than the replay needs: none after the header,
    /// or only the initial pose.
    #[error("{file}: {}", if *rows == 0 { "no samples after the header" } else { "one row only: the record needs the initial pose and at least one more row to integrate" })]
    TooFewRows {
        /// The file.
        file: String,
        /// The rows it holds, 0 or 1.
        rows: u64,
    },
    /// A number that is NaN or infinite.
    #[error("{file}:{line}: `{key}` is not finite: `{value}`")]
    NotFinite {
        /// The file.
        file: String,
        /// The line.
        line: u64,
        /// The column.
        key: &'static str,
        /// The field.
        value: String,
    },
}

/// Why a row of a limb-length record is refused.
///
/// ```
/// use nswrist_sim::columns::LengthFault;
/// // Time must increase: a repeated time names both.
/// let fault = LengthFault::NotIncreasing { t: 0.001, previous: 0.001 };
/// assert_eq!(fault.to_string(), "`t` = 0.001 does not increase (previous 0.001)");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LengthFault {
    /// A reading that is not positive.
    #[error("limb lengths must be positive, found d1 = {}, d2 = {}", Sig(lengths[0]), Sig(lengths[1]))]
    NotPositive {
        /// The readings, m.
        lengths: [f64; 2],
    },
    /// A time beyond [`MAX_RECORD_TIME`].
    #[error("`t` = {} s is outside |t| <= {} s", Sig(*t), Sig(MAX_RECORD_TIME))]
    TimeOutOfRange {
        /// The time, s.
        t: f64,
    },
    /// A time not after the row before.
    #[error("`t` = {} does not increase (previous {})", Sig(*t), Sig(*previous))]
    NotIncreasing {
        /// The time, s.
        t: f64,
        /// The time of the row before, s.
        previous: f64,
    },
    /// A first row that is not the readings at the initial pose.
    #[error("the first row's readings ({}, {}) differ by {} m from the readings at --initial ({}, {}); the first row must be the initial pose", Sig(readings[0]), Sig(readings[1]), Sig(*mismatch), Sig(expected[0]), Sig(expected[1]))]
    NotTheStart {
        /// The first row's readings, m.
        readings: [f64; 2],
        /// The largest difference, m.
        mismatch: f64,
        /// The readings at the initial pose, m.
        expected: [f64; 2],
    },
}

/// The most rows a limb-length record may hold (it streams: memory does not grow with it).
pub const MAX_RECORD_ROWS: u64 = 10_000_000;

/// The largest |t| accepted in a limb-length record, s (about 32 years).
pub const MAX_RECORD_TIME: f64 = 1e9;

/// The largest mismatch, m, accepted between the first row of a limb-length record and
/// the readings at its initial pose.
pub const START_TOLERANCE: f64 = 1e-4;

/// One row of a limb-length record.
///
/// ```
/// use nswrist_sim::columns::LengthSample;
/// // Line 2 of a file: the first row after the header, at t = 0 with both limbs 0.35 m.
/// let s = LengthSample { line: 2, t: 0.0, lengths: [0.35, 0.35] };
/// assert_eq!(s.lengths[0], 0.35);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LengthSample {
    /// The file line.
    pub line: u64,
    /// The time, s.
    pub t: f64,
    /// The readings d1, d2, m.
    pub lengths: [f64; 2],
}

/// A limb-length record `t,d1,d2` (the input of `nswrist fk`), streamed row by row with
/// the record's rules checked: positive readings, |t| ≤ [`MAX_RECORD_TIME`], t
/// increasing, at most [`MAX_RECORD_ROWS`] rows, and a first row at the initial pose.
///
/// ```
/// use nswrist_sim::columns::LengthRecord;
/// let dir = std::env::temp_dir().join(format!("nswrist-lengths-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("lengths.csv");
/// std::fs::write(&path, "t,d1,d2\n0,0.35,0.35\n0.001,0.351,0.349\n0.001,0.35,0.35\n").unwrap();
/// let mut record = LengthRecord::open(&path, "--lengths").unwrap();
/// let first = record.start([0.35, 0.35]).unwrap();
/// assert_eq!(first.lengths, [0.35, 0.35]);
/// assert_eq!(record.next_sample().unwrap().map(|s| s.t), Some(0.001));
/// let e = record.next_sample().unwrap_err();
/// assert!(e.to_string().ends_with("lengths.csv:4: `t` = 0.001 does not increase (previous 0.001)"));
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Debug)]
pub struct LengthRecord {
    columns: Columns<3>,
    last: Option<LengthSample>,
    rows: u64,
}

impl LengthRecord {
    /// Open the record at `path` (given by `flag`).
    ///
    /// # Errors
    /// As [`Columns::open`].
    ///
    /// ```
    /// use nswrist_sim::columns::LengthRecord;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-lengths-open-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// # let path = dir.join("lengths.csv");
    /// // A missing file is refused, naming the flag that gave it.
    /// let e = LengthRecord::open(&path, "--lengths").unwrap_err();
    /// assert!(e.to_string().contains("--lengths"), "{e}");
    /// std::fs::write(&path, "t,d1,d2\n0,0.35,0.35\n").unwrap();
    /// assert!(LengthRecord::open(&path, "--lengths").is_ok());
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn open(path: &Path, flag: &str) -> Result<Self, ColumnsError> {
        Ok(Self {
            columns: Columns::open(path, flag, ["t", "d1", "d2"], MAX_RECORD_ROWS)?,
            last: None,
            rows: 0,
        })
    }

    /// The file's name, as messages give it.
    ///
    /// ```
    /// use nswrist_sim::columns::LengthRecord;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-lengths-name-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// # let path = dir.join("lengths.csv");
    /// std::fs::write(&path, "t,d1,d2\n0,0.35,0.35\n").unwrap();
    /// let record = LengthRecord::open(&path, "--lengths").unwrap();
    /// assert!(record.name().ends_with("lengths.csv"));
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn name(&self) -> &str {
        self.columns.name()
    }

    /// The rows read so far.
    ///
    /// ```
    /// use nswrist_sim::columns::LengthRecord;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-lengths-rows-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// # let path = dir.join("lengths.csv");
    /// std::fs::write(&path, "t,d1,d2\n0,0.35,0.35\n0.001,0.351,0.349\n").unwrap();
    /// let mut record = LengthRecord::open(&path, "--lengths").unwrap();
    /// record.start([0.35, 0.35]).unwrap();
    /// assert_eq!(record.rows(), 1);
    /// record.next_sample().unwrap();
    /// assert_eq!(record.rows(), 2);
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The first row, which must hold the readings `expected` at the initial pose to
    /// within [`START_TOLERANCE`].
    ///
    /// # Errors
    /// As [`Self::next_sample`]; [`ColumnsError::TooFewRows`] for a record without
    /// rows, [`LengthFault::NotTheStart`] for a first row elsewhere.
    ///
    /// ```
    /// use nswrist_sim::columns::LengthRecord;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-lengths-start-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// # let path = dir.join("lengths.csv");
    /// // The first row is 1 mm from the initial pose's readings: refused.
    /// std::fs::write(&path, "t,d1,d2\n0,0.351,0.35\n").unwrap();
    /// let mut record = LengthRecord::open(&path, "--lengths").unwrap();
    /// let e = record.start([0.35, 0.35]).unwrap_err();
    /// assert!(e.to_string().contains("the first row must be the initial pose"), "{e}");
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn start(&mut self, expected: [f64; 2]) -> Result<LengthSample, ColumnsError> {
        let first = self
            .next_sample()?
            .ok_or_else(|| ColumnsError::TooFewRows {
                file: self.name().to_string(),
                rows: 0,
            })?;
        let mismatch = (first.lengths[0] - expected[0])
            .abs()
            .max((first.lengths[1] - expected[1]).abs());
        if mismatch > START_TOLERANCE {
            return Err(self.refuse(
                first.line,
                LengthFault::NotTheStart {
                    readings: first.lengths,
                    mismatch,
                    expected,
                },
            ));
        }
        Ok(first)
    }

    /// The next row, checked against the one before it, or `None` at the end.
    ///
    /// # Errors
    /// As [`Columns::next_row`]; [`ColumnsError::BadLengths`] for a row that breaks a
    /// rule of the record.
    ///
    /// ```
    /// use nswrist_sim::columns::LengthRecord;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-lengths-next-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// # let path = dir.join("lengths.csv");
    /// std::fs::write(&path, "t,d1,d2\n0,0.35,0.35\n0.001,-0.1,0.35\n").unwrap();
    /// let mut record = LengthRecord::open(&path, "--lengths").unwrap();
    /// record.start([0.35, 0.35]).unwrap();
    /// // A negative reading: refused with its file and line.
    /// let e = record.next_sample().unwrap_err().to_string();
    /// assert!(e.contains("lengths.csv:3") && e.contains("must be positive"), "{e}");
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn next_sample(&mut self) -> Result<Option<LengthSample>, ColumnsError> {
        let Some((line, [t, d1, d2])) = self.columns.next_row()? else {
            return Ok(None);
        };
        let fault = if d1 <= 0.0 || d2 <= 0.0 {
            Some(LengthFault::NotPositive { lengths: [d1, d2] })
        } else if t.abs() > MAX_RECORD_TIME {
            Some(LengthFault::TimeOutOfRange { t })
        } else {
            self.last
                .filter(|last| t <= last.t)
                .map(|last| LengthFault::NotIncreasing {
                    t,
                    previous: last.t,
                })
        };
        if let Some(fault) = fault {
            return Err(self.refuse(line, fault));
        }
        let sample = LengthSample {
            line,
            t,
            lengths: [d1, d2],
        };
        self.last = Some(sample);
        self.rows += 1;
        Ok(Some(sample))
    }

    /// Refuse a record of one row only, once it has been read to its end: a replay needs
    /// the initial pose and at least one more row.
    ///
    /// # Errors
    /// [`ColumnsError::TooFewRows`].
    ///
    /// ```
    /// use nswrist_sim::columns::LengthRecord;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-lengths-finish-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// # let path = dir.join("lengths.csv");
    /// // The initial pose alone: nothing to replay.
    /// std::fs::write(&path, "t,d1,d2\n0,0.35,0.35\n").unwrap();
    /// let mut record = LengthRecord::open(&path, "--lengths").unwrap();
    /// record.start([0.35, 0.35]).unwrap();
    /// assert_eq!(record.next_sample().unwrap(), None);
    /// assert!(record.finish().is_err());
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn finish(&self) -> Result<(), ColumnsError> {
        if self.rows < 2 {
            return Err(ColumnsError::TooFewRows {
                file: self.name().to_string(),
                rows: self.rows,
            });
        }
        Ok(())
    }

    fn refuse(&self, line: u64, fault: LengthFault) -> ColumnsError {
        ColumnsError::BadLengths {
            file: self.name().to_string(),
            line,
            fault,
        }
    }
}

/// At most [`QUOTED`] characters of `text`, with `...` when cut.
fn quoted(text: &str) -> String {
    if text.chars().count() <= QUOTED {
        text.to_string()
    } else {
        format!("{}...", text.chars().take(QUOTED).collect::<String>())
    }
}

/// A reader that refuses a line longer than [`MAX_LINE`] bytes.
struct LineBounded<R> {
    inner: R,
    /// Bytes since the last newline.
    run: usize,
    /// Newlines seen.
    lines: u64,
}

impl<R: Read> Read for LineBounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == b'\n' {
                self.run = 0;
                self.lines += 1;
            } else {
                self.run += 1;
                if self.run > MAX_LINE {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("line {} is longer than {MAX_LINE} bytes", self.lines + 1),
                    ));
                }
            }
        }
        Ok(n)
    }
}

impl<R> std::fmt::Debug for LineBounded<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LineBounded")
            .field("lines", &self.lines)
            .finish()
    }
}

/// The rows of a CSV file as finite numbers from the columns named `keys`, in file order,
/// each with its file line.
///
/// ```
/// use nswrist_sim::columns::Columns;
/// # use nswrist_sim::{Record, Scenario, Simulation};
/// # let dir = std::env::temp_dir().join(format!("nswrist-doc-{}-{}", "columns", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// # let path = dir.join("trace.csv");
/// // A `nswrist simulate` trace of Section VI's run, 10 ms.
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.01;
/// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
/// trace.write_csv(std::fs::File::create(&path).unwrap()).unwrap();
/// // Read back by name, in any order: the numbers are the run's, bit for bit.
/// let mut rows = Columns::open(&path, "--trace", ["beta", "t"], 100).unwrap();
/// let mut n = 0;
/// while let Some((line, [beta, t])) = rows.next_row().unwrap() {
///     let r = &trace.rows[n];
///     assert_eq!((line, beta, t), (n as u64 + 2, r.euler[1], r.t));
///     n += 1;
/// }
/// assert_eq!(n, 11);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Debug)]
pub struct Columns<const N: usize> {
    reader: csv::Reader<LineBounded<Input>>,
    columns: [usize; N],
    keys: [&'static str; N],
    name: String,
    record: csv::StringRecord,
    rows: u64,
    max_rows: u64,
}

impl<const N: usize> Columns<N> {
    /// Open `path` (given by `flag`, which heads the errors about the file itself) and
    /// read its header; at most `max_rows` rows follow.
    ///
    /// # Errors
    /// [`ColumnsError::Input`] when the file cannot be read, [`ColumnsError::Read`] for
    /// an unreadable header, [`ColumnsError::Header`] when a column is missing.
    ///
    /// ```
    /// use nswrist_sim::columns::{Columns, ColumnsError};
    /// // The flag that named a missing file heads the message.
    /// let e = Columns::open(std::path::Path::new("missing.csv"), "--lengths", ["t"], 10).unwrap_err();
    /// assert!(matches!(e, ColumnsError::Input { ref flag, .. } if flag == "--lengths"));
    /// ```
    pub fn open(
        path: &Path,
        flag: &str,
        keys: [&'static str; N],
        max_rows: u64,
    ) -> Result<Self, ColumnsError> {
        let input = Input::open(path, InputKind::Csv).map_err(|source| ColumnsError::Input {
            flag: flag.to_string(),
            source,
        })?;
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(LineBounded {
                inner: input,
                run: 0,
                lines: 0,
            });
        let name = path.display().to_string();
        let headers = reader
            .headers()
            .map_err(|e| located(&name, &e, "cannot read the header"))?
            .clone();
        let mut columns = [0usize; N];
        for (slot, key) in columns.iter_mut().zip(keys) {
            *slot = headers
                .iter()
                .position(|h| h == key)
                .ok_or_else(|| ColumnsError::Header {
                    file: name.clone(),
                    expected: keys.join(","),
                    found: quoted(&headers.iter().collect::<Vec<_>>().join(",")),
                })?;
        }
        Ok(Self {
            reader,
            columns,
            keys,
            name,
            record: csv::StringRecord::new(),
            rows: 0,
            max_rows,
        })
    }

    /// The file's name, as messages give it.
    ///
    /// ```
    /// use nswrist_sim::columns::Columns;
    /// # let dir = std::env::temp_dir().join(format!("nswrist-doc-name-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// let path = dir.join("lengths.csv");
    /// std::fs::write(&path, "t,d1,d2\n0,0.3536,inf\n").unwrap();
    /// let mut rows = Columns::open(&path, "--lengths", ["t", "d1", "d2"], 10).unwrap();
    /// // Every fault is placed at name:line.
    /// let e = rows.next_row().unwrap_err();
    /// assert_eq!(e.to_string(), format!("{}:2: `d2` is not finite: `inf`", rows.name()));
    /// assert_eq!(rows.name(), path.display().to_string());
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The next row (its file line and values), or `None` at the end of the file.
    ///
    /// # Errors
    /// [`ColumnsError::Read`], [`ColumnsError::TooManyRows`],
    /// [`ColumnsError::NotNumber`], [`ColumnsError::NotFinite`].
    ///
    /// ```
    /// use nswrist_sim::columns::{Columns, ColumnsError};
    /// # let dir = std::env::temp_dir().join(format!("nswrist-doc-next-row-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// let path = dir.join("lengths.csv");
    /// std::fs::write(&path, "t,d1,d2\n0,0.3536,0.3536\n0.001,0.3537,0.3535\n0.002,0.3538,0.3534\n").unwrap();
    /// // At most two rows: the third is refused at its line (4), not read into memory.
    /// let mut rows = Columns::open(&path, "--lengths", ["t", "d1", "d2"], 2).unwrap();
    /// assert_eq!(rows.next_row().unwrap(), Some((2, [0.0, 0.3536, 0.3536])));
    /// assert_eq!(rows.next_row().unwrap(), Some((3, [0.001, 0.3537, 0.3535])));
    /// assert!(matches!(rows.next_row(), Err(ColumnsError::TooManyRows { line: 4, max: 2, .. })));
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn next_row(&mut self) -> Result<Option<(u64, [f64; N])>, ColumnsError> {
        let more = self
            .reader
            .read_record(&mut self.record)
            .map_err(|e| located(&self.name, &e, "cannot read the row"))?;
        if !more {
            return Ok(None);
        }
        self.rows += 1;
        let line = self.record.position().map_or(0, |p| p.line());
        if self.rows > self.max_rows {
            return Err(ColumnsError::TooManyRows {
                file: self.name.clone(),
                line,
                max: self.max_rows,
            });
        }
        let mut values = [0.0; N];
        for ((value, &column), key) in values.iter_mut().zip(&self.columns).zip(self.keys) {
            let field = self.record.get(column).unwrap_or_default();
            let v: f64 = field.parse().map_err(|_| ColumnsError::NotNumber {
                file: self.name.clone(),
                line,
                key,
                value: quoted(field),
            })?;
            if !v.is_finite() {
                return Err(ColumnsError::NotFinite {
                    file: self.name.clone(),
                    line,
                    key,
                    value: quoted(field),
                });
            }
            *value = v;
        }
        Ok(Some((line, values)))
    }
}

/// Every row of [`Columns::open`], collected (at most `max_rows`).
///
/// # Errors
/// As [`Columns::open`] and [`Columns::next_row`].
///
/// ```
/// use nswrist_sim::columns::read_columns;
/// # use nswrist_sim::{Record, Scenario, Simulation};
/// # let dir = std::env::temp_dir().join(format!("nswrist-doc-{}-{}", "read-columns", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// # let path = dir.join("trace.csv");
/// // A `nswrist simulate` trace of Section VI's run, 10 ms.
/// let mut s = Scenario::builtin("paper-smc").unwrap();
/// s.duration = 0.01;
/// let (_, trace) = Simulation::new(&s, Record::Trace).unwrap().run();
/// trace.write_csv(std::fs::File::create(&path).unwrap()).unwrap();
/// // z2 = sin β in every row (eq. 17).
/// let rows = read_columns(&path, "--trace", ["beta", "z2"], 100).unwrap();
/// assert_eq!(rows.len(), 11);
/// assert!(rows.iter().all(|(_, [beta, z2])| *z2 == beta.sin()));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn read_columns<const N: usize>(
    path: &Path,
    flag: &str,
    keys: [&'static str; N],
    max_rows: u64,
) -> Result<Vec<(u64, [f64; N])>, ColumnsError> {
    let mut columns = Columns::open(path, flag, keys, max_rows)?;
    let mut rows = Vec::new();
    while let Some(row) = columns.next_row()? {
        rows.push(row);
    }
    Ok(rows)
}

/// A CSV error at its line (`what` when the error has no position): the reader's own
/// message, or the file's ([`InputError`]) for an I/O error.
fn located(name: &str, e: &csv::Error, what: &str) -> ColumnsError {
    if let csv::ErrorKind::Io(io) = e.kind() {
        // The size limit, the line bound, or the operating system.
        let (place, reason) = match io.get_ref() {
            Some(inner) => (name.to_string(), inner.to_string()),
            None => (format!("{name}: {what}"), io.to_string()),
        };
        return ColumnsError::Read { place, reason };
    }
    let line = e.position().map_or(0, |p| p.line());
    ColumnsError::Read {
        place: format!("{name}:{line}"),
        reason: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::RngSeed;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("nswrist-csv-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn field() -> impl Strategy<Value = String> {
        prop_oneof![
            Just("t".to_string()),
            Just("d1".to_string()),
            Just("d2".to_string()),
            Just("0.35".to_string()),
            Just("-1e308".to_string()),
            Just("nan".to_string()),
            Just("inf".to_string()),
            Just("\"".to_string()),
            Just("\"a,b\"".to_string()),
            Just(String::new()),
            Just("\u{feff}".to_string()),
            "[0-9.e+-]{1,8}".prop_map(|s| s),
        ]
    }

    fn record() -> impl Strategy<Value = String> {
        prop::collection::vec(
            prop::collection::vec(field(), 0..5).prop_map(|f| f.join(",")),
            0..8,
        )
        .prop_map(|lines| lines.join("\n"))
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: RngSeed::Fixed(25),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        /// Any text: rows of finite numbers in file order, or one line naming the file.
        #[test]
        fn any_record_is_read_or_refused_at_its_file(text in record(), max_rows in 1u64..5) {
            let dir = scratch("prop");
            let path = dir.join("r.csv");
            std::fs::write(&path, &text).unwrap();
            match read_columns(&path, "--lengths", ["t", "d1", "d2"], max_rows) {
                Ok(rows) => {
                    prop_assert!(rows.len() as u64 <= max_rows);
                    prop_assert!(rows.iter().all(|(_, v)| v.iter().all(|x| x.is_finite())));
                    prop_assert!(rows.windows(2).all(|w| w[0].0 < w[1].0));
                }
                Err(e) => {
                    let m = crate::one_line(&e);
                    prop_assert!(!m.contains('\n'), "{m}");
                    prop_assert!(m.contains("r.csv"), "{m}");
                }
            }
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }

    #[test]
    fn a_line_longer_than_the_bound_is_refused_by_line() {
        let dir = scratch("long");
        let path = dir.join("r.csv");
        let long = format!("t,d1,d2\n0,1,1\n{}\n", "1".repeat(MAX_LINE + 1));
        std::fs::write(&path, long).unwrap();
        let e = read_columns(&path, "--lengths", ["t", "d1", "d2"], 10).unwrap_err();
        assert!(
            e.to_string().contains("line 3 is longer than 65536 bytes"),
            "{e}"
        );
        // At the bound, the line is read (and refused for its content, at its line).
        let at = format!("t,d1,d2\n{}\n", "1".repeat(MAX_LINE));
        std::fs::write(&path, at).unwrap();
        let e = read_columns(&path, "--lengths", ["t", "d1", "d2"], 10).unwrap_err();
        assert!(
            e.to_string().starts_with(&format!("{}:2:", path.display())),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rows_beyond_the_cap_are_refused_at_the_first_one_past_it() {
        let dir = scratch("cap");
        let path = dir.join("r.csv");
        std::fs::write(&path, "t,d1,d2\n0,1,1\n1,1,1\n2,1,1\n").unwrap();
        assert_eq!(
            read_columns(&path, "--lengths", ["t", "d1", "d2"], 3)
                .unwrap()
                .len(),
            3
        );
        let e = read_columns(&path, "--lengths", ["t", "d1", "d2"], 2).unwrap_err();
        assert!(
            e.to_string()
                .ends_with(":4: more than 2 rows: a record holds at most 2 rows"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
