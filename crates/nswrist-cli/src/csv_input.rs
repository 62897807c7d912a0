//! Numeric CSV input read by column name, with every error placed at `file:line`.

use std::path::Path;

use anyhow::{Context, anyhow, bail};

use crate::args;

/// The rows of a CSV file as finite numbers from the columns named `keys`, in file order,
/// each with its file line. Columns are found by name (any order, others ignored), so a
/// `nswrist simulate` trace is valid input wherever its columns fit. `what` names the file
/// in the message when it cannot be opened ("measurement file").
pub fn read_columns<const N: usize>(
    path: &Path,
    what: &str,
    keys: [&str; N],
) -> anyhow::Result<Vec<(u64, [f64; N])>> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot read {what} {}", path.display()))?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file);
    let name = path.display();
    let headers = reader
        .headers()
        .with_context(|| format!("{name}:1: cannot read the header"))?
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
    let mut rows = Vec::new();
    for row in reader.records() {
        let row = row.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            anyhow!("{name}:{line}: {e}")
        })?;
        let line = row.position().map_or(0, |p| p.line());
        let mut values = [0.0; N];
        for ((value, &column), key) in values.iter_mut().zip(&columns).zip(keys) {
            let field = row.get(column).unwrap_or_default();
            let v: f64 = field.parse().map_err(|_| {
                anyhow!(
                    "{name}:{line}: `{key}` is not a number: `{}`",
                    args::short(field)
                )
            })?;
            if !v.is_finite() {
                bail!(
                    "{name}:{line}: `{key}` is not finite: `{}`",
                    args::short(field)
                );
            }
            *value = v;
        }
        rows.push((line, values));
    }
    Ok(rows)
}
