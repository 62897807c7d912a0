//! Numeric CSV input read by column name, streamed row by row, bounded, with every error
//! placed at `file:line`.
//!
//! The file must be a regular file within [`InputKind::Csv`]'s size limit
//! ([`nswrist_sim::input`]), every line at most [`MAX_LINE`] bytes, and the rows at most
//! the caller's count, so neither a huge file nor one endless line can take the memory.

use std::io::Read;
use std::path::Path;

use anyhow::{Context, anyhow, bail};
use nswrist_sim::input::{Input, InputKind};

use crate::args;

/// The longest line accepted, bytes (a `nswrist simulate` trace row is about 600).
pub const MAX_LINE: usize = 64 << 10;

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

/// The rows of a CSV file as finite numbers from the columns named `keys`, in file order,
/// each with its file line. Columns are found by name (any order, others ignored), so a
/// `nswrist simulate` trace is valid input wherever its columns fit.
#[derive(Debug)]
pub struct Columns<const N: usize> {
    reader: csv::Reader<LineBoundedInput>,
    columns: [usize; N],
    keys: [&'static str; N],
    name: String,
    record: csv::StringRecord,
    rows: u64,
    max_rows: u64,
}

/// The file under its line bound.
type LineBoundedInput = LineBounded<Input>;

impl<R> std::fmt::Debug for LineBounded<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LineBounded")
            .field("lines", &self.lines)
            .finish()
    }
}

impl<const N: usize> Columns<N> {
    /// Open `path` (given by `flag`, which prefixes the errors about the file itself) and
    /// read its header; at most `max_rows` rows follow.
    pub fn open(
        path: &Path,
        flag: &str,
        keys: [&'static str; N],
        max_rows: u64,
    ) -> anyhow::Result<Self> {
        let input = Input::open(path, InputKind::Csv).with_context(|| flag.to_string())?;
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
            *slot = headers.iter().position(|h| h == key).ok_or_else(|| {
                anyhow!(
                    "{name}:1: the header must name the columns `{}`, found `{}`",
                    keys.join(","),
                    args::short(&headers.iter().collect::<Vec<_>>().join(","))
                )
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
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The next row (its file line and values), or `None` at the end of the file.
    pub fn next_row(&mut self) -> anyhow::Result<Option<(u64, [f64; N])>> {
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
            bail!(
                "{}:{line}: more than {} rows: a record holds at most {} rows",
                self.name,
                self.max_rows,
                self.max_rows
            );
        }
        let mut values = [0.0; N];
        for ((value, &column), key) in values.iter_mut().zip(&self.columns).zip(self.keys) {
            let field = self.record.get(column).unwrap_or_default();
            let v: f64 = field.parse().map_err(|_| {
                anyhow!(
                    "{}:{line}: `{key}` is not a number: `{}`",
                    self.name,
                    args::short(field)
                )
            })?;
            if !v.is_finite() {
                bail!(
                    "{}:{line}: `{key}` is not finite: `{}`",
                    self.name,
                    args::short(field)
                );
            }
            *value = v;
        }
        Ok(Some((line, values)))
    }
}

/// Every row of [`Columns::open`], collected (at most `max_rows`).
pub fn read_columns<const N: usize>(
    path: &Path,
    flag: &str,
    keys: [&'static str; N],
    max_rows: u64,
) -> anyhow::Result<Vec<(u64, [f64; N])>> {
    let mut columns = Columns::open(path, flag, keys, max_rows)?;
    let mut rows = Vec::new();
    while let Some(row) = columns.next_row()? {
        rows.push(row);
    }
    Ok(rows)
}

/// A CSV error at its line (`what` when the error has no position): the reader's own
/// message, or the file's ([`nswrist_sim::input::InputError`]) for an I/O error.
fn located(name: &str, e: &csv::Error, what: &str) -> anyhow::Error {
    if let csv::ErrorKind::Io(io) = e.kind() {
        // The size limit, the line bound, or the operating system.
        if let Some(inner) = io.get_ref() {
            return anyhow!("{name}: {inner}");
        }
        return anyhow!("{name}: {what}: {io}");
    }
    let line = e.position().map_or(0, |p| p.line());
    anyhow!("{name}:{line}: {e}")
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
                    let m = nswrist_sim::one_line(e.as_ref());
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
