//! Bounds on a TOML text checked before it is parsed: how deep its tables, arrays and
//! dotted keys nest, and how long its arrays are.
//!
//! A parser that recurses (and the recursive drop and serialisation of what it builds)
//! overflows the stack on a deep enough document, and an array of millions of numbers
//! costs gigabytes once parsed. No scenario or geometry needs more than a few levels (the
//! deepest key is `true_geometry.base_joints`, an array of arrays) or a few values, so
//! the scan refuses, with the line, anything beyond [`MAX_NESTING`] levels or
//! [`MAX_ARRAY_LEN`] values, in one pass over the bytes with no allocation.

use crate::SimError;

/// The deepest nesting accepted: table headers, dotted keys, inline tables and arrays
/// together (a scenario uses at most 4).
pub const MAX_NESTING: usize = 16;

/// The most values in one array (a scenario's longest holds 3).
pub const MAX_ARRAY_LEN: usize = 4096;

/// The most parts of a `--set` key (`controller.k1` has 2).
pub const MAX_KEY_PARTS: usize = 8;

/// An open array or inline table: its kind, its level, and the commas seen in it.
#[derive(Clone, Copy)]
struct Open {
    array: bool,
    level: usize,
    commas: usize,
}

/// Refuse `text` (read from `origin`) when it nests deeper than [`MAX_NESTING`] or holds
/// an array of more than [`MAX_ARRAY_LEN`] values. A text the scan accepts may still be
/// invalid TOML: the parser then says why, at its line.
///
/// # Errors
/// [`SimError::Scenario`] with the line of the fault.
///
/// ```
/// use nswrist_sim::SimError;
/// use nswrist_sim::bounds::{MAX_NESTING, check_toml_bounds};
/// assert!(check_toml_bounds("[initial]\neuler = [1.0, 0.5, 0.1]\n", "s.toml").is_ok());
/// // 17 nested arrays on line 2: refused there, before any parser recurses.
/// let deep = format!("name = \"deep\"\nx = {}{}\n", "[".repeat(MAX_NESTING + 1), "]".repeat(MAX_NESTING + 1));
/// let Err(SimError::Scenario { line, .. }) = check_toml_bounds(&deep, "deep.toml") else {
///     panic!("17 levels accepted");
/// };
/// assert_eq!(line, Some(2));
/// ```
pub fn check_toml_bounds(text: &str, origin: &str) -> Result<(), SimError> {
    let b = text.as_bytes();
    let mut line = 1usize;
    let fail = |line: usize, message: String| SimError::Scenario {
        origin: origin.into(),
        line: Some(line),
        key: None,
        message,
    };
    let too_deep = |line: usize| {
        fail(
            line,
            format!(
                "nested deeper than {MAX_NESTING} levels (tables, dotted keys, arrays and inline tables together): refused before parsing"
            ),
        )
    };
    // Up to MAX_NESTING + 1 open containers are ever held: one more is refused.
    let mut stack = [Open {
        array: false,
        level: 0,
        commas: 0,
    }; MAX_NESTING + 2];
    let mut depth = 0usize;
    let mut table_level = 0usize;
    let mut expect_key = true;
    let mut key_parts = 1usize;
    let mut value_level = 0usize;
    let mut i = 0usize;
    while i < b.len() {
        let c = b[i];
        match c {
            b'\n' => {
                line += 1;
                if depth == 0 {
                    expect_key = true;
                    key_parts = 1;
                }
            }
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' | b'\'' => {
                i = skip_string(b, i, &mut line);
                continue;
            }
            b'[' if depth == 0 && expect_key => {
                // A table header `[a.b]` or `[[a.b]]`: its level is its parts.
                let mut parts = 1usize;
                let double = b.get(i + 1) == Some(&b'[');
                i += if double { 2 } else { 1 };
                while i < b.len() && b[i] != b']' && b[i] != b'\n' {
                    match b[i] {
                        b'"' | b'\'' => {
                            i = skip_string(b, i, &mut line);
                            continue;
                        }
                        b'.' => parts += 1,
                        _ => {}
                    }
                    if parts > MAX_NESTING {
                        return Err(too_deep(line));
                    }
                    i += 1;
                }
                // An array of tables is one level more (its elements).
                table_level = parts + usize::from(double);
                if table_level > MAX_NESTING {
                    return Err(too_deep(line));
                }
                continue;
            }
            b'.' if expect_key => {
                key_parts += 1;
                let base = if depth == 0 {
                    table_level
                } else {
                    stack[depth - 1].level
                };
                if base + key_parts > MAX_NESTING {
                    return Err(too_deep(line));
                }
            }
            b'=' if expect_key => {
                let base = if depth == 0 {
                    table_level
                } else {
                    stack[depth - 1].level
                };
                value_level = base + key_parts;
                if value_level > MAX_NESTING {
                    return Err(too_deep(line));
                }
                key_parts = 1;
                expect_key = false;
            }
            b'[' | b'{' => {
                let level = if depth > 0 && stack[depth - 1].array {
                    stack[depth - 1].level + 1
                } else {
                    value_level
                };
                if level > MAX_NESTING || depth > MAX_NESTING {
                    return Err(too_deep(line));
                }
                stack[depth] = Open {
                    array: c == b'[',
                    level,
                    commas: 0,
                };
                depth += 1;
                expect_key = c == b'{';
                key_parts = 1;
            }
            b']' | b'}' => {
                depth = depth.saturating_sub(1);
                expect_key = false;
            }
            b',' if depth > 0 => {
                let open = &mut stack[depth - 1];
                open.commas += 1;
                if open.array && open.commas >= MAX_ARRAY_LEN {
                    return Err(fail(
                        line,
                        format!(
                            "an array of more than {MAX_ARRAY_LEN} values: refused before parsing"
                        ),
                    ));
                }
                expect_key = !open.array;
            }
            _ => {}
        }
        i += 1;
    }
    Ok(())
}

/// The index just past the string that starts at `b[i]` (basic or literal, one line or
/// multi-line), counting the newlines it spans; an unterminated string ends the text.
fn skip_string(b: &[u8], i: usize, line: &mut usize) -> usize {
    let quote = b[i];
    let triple = b.get(i + 1) == Some(&quote) && b.get(i + 2) == Some(&quote);
    let mut j = i + if triple { 3 } else { 1 };
    while j < b.len() {
        let c = b[j];
        if c == b'\\' && quote == b'"' {
            if b.get(j + 1) == Some(&b'\n') {
                *line += 1;
            }
            j += 2;
            continue;
        }
        if c == b'\n' {
            if !triple {
                // A one-line string does not pass its line; the parser reports it.
                return j;
            }
            *line += 1;
        }
        if c == quote {
            if !triple {
                return j + 1;
            }
            if b.get(j + 1) == Some(&quote) && b.get(j + 2) == Some(&quote) {
                // Up to two more quotes may close a multi-line string (`""""`).
                let mut end = j + 3;
                while end < b.len() && b[end] == quote && end < j + 5 {
                    end += 1;
                }
                return end;
            }
        }
        j += 1;
    }
    b.len()
}

/// Refuse a `--set` key of more than [`MAX_KEY_PARTS`] parts, before it builds tables.
///
/// # Errors
/// The message, for the caller to place at the `--set`.
pub(crate) fn check_key_parts(key: &str) -> Result<(), String> {
    let parts = key.split('.').count();
    if parts > MAX_KEY_PARTS {
        return Err(format!(
            "a key has at most {MAX_KEY_PARTS} dotted parts, this one has {parts}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<(), String> {
        check_toml_bounds(text, "t.toml").map_err(|e| e.to_string())
    }

    #[test]
    fn every_builtin_scenario_is_within_bounds() {
        for &crate::Builtin {
            name, toml: text, ..
        } in crate::BUILTIN
        {
            assert_eq!(check(text), Ok(()), "{name}");
        }
        // Strings and comments hold anything.
        check("a = \"[[[[[[[[[[[[[[[[[[[[.....\"\n# {{{{{{{{{{{{{{{{{{{{{{\nb = '''\n[[[[[[[[[[[[[[[[[[[\n'''\n").unwrap();
    }

    #[test]
    fn deep_nesting_is_refused_at_its_line() {
        let deep = |n: usize| format!("x = 1\na = {}1{}\n", "[".repeat(n), "]".repeat(n));
        check(&deep(MAX_NESTING - 1)).unwrap();
        let e = check(&deep(MAX_NESTING + 1)).unwrap_err();
        assert!(e.starts_with("t.toml:2: nested deeper than 16"), "{e}");
        let dotted = |n: usize| format!("{} = 1\n", vec!["a"; n].join("."));
        check(&dotted(MAX_NESTING)).unwrap();
        assert!(check(&dotted(MAX_NESTING + 1)).is_err());
        assert!(check(&dotted(20_000)).is_err());
        let header = |n: usize| format!("[{}]\nb = 1\n", vec!["a"; n].join("."));
        check(&header(MAX_NESTING - 1)).unwrap();
        assert!(check(&header(MAX_NESTING)).is_err(), "header + key");
        let inline = |n: usize| format!("a = {}1{}\n", "{b = ".repeat(n), "}".repeat(n));
        check(&inline(MAX_NESTING - 1)).unwrap();
        assert!(check(&inline(MAX_NESTING + 1)).is_err());
        // Opening brackets only, a million deep: refused at the first excess, in place.
        assert!(check(&format!("a = {}", "[".repeat(1_000_000))).is_err());
    }

    #[test]
    fn long_arrays_are_refused() {
        let array = |n: usize| format!("a = [{}]\n", vec!["1"; n].join(","));
        check(&array(MAX_ARRAY_LEN)).unwrap();
        let e = check(&array(MAX_ARRAY_LEN + 1)).unwrap_err();
        assert!(e.contains("more than 4096 values"), "{e}");
    }

    #[test]
    fn set_keys_have_few_parts() {
        assert!(check_key_parts("controller.k1").is_ok());
        assert!(check_key_parts(&["a"; 9].join(".")).is_err());
    }
}
