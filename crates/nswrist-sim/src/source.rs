//! Where each key of a scenario came from, so that every error names the file and line
//! (or the `--set`) of the value at fault, found after parsing as well as during it.
//!
//! Locations come from the spans of `toml`'s own parser ([`toml::de::DeTable`]).

use std::ops::Range;

use crate::SimError;

/// The origin of every key of one parsed scenario: a line of its text, or an override.
///
/// ```
/// use nswrist_sim::{BUILTIN, Scenario};
/// let text = BUILTIN[0].toml; // paper-smc
/// let (s, source) = Scenario::parse(text, "paper-smc.toml", &[]).unwrap();
/// s.validate().unwrap();
/// assert_eq!(source.origin(), "paper-smc.toml");
/// assert_eq!(source.line_of("controller.z2_star"), Some(18));
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ScenarioSource {
    origin: String,
    /// (dotted key, 1-based line) of every key of the text.
    lines: Vec<(String, usize)>,
    /// The `--set` overrides applied on top, in order.
    overrides: Vec<(String, String)>,
}

impl ScenarioSource {
    /// The source of `text` (read from `origin`, a file name or a built-in scenario name),
    /// with `overrides` applied on top.
    ///
    /// # Errors
    /// [`SimError::Scenario`] at the line of a TOML syntax error.
    pub(crate) fn new(
        origin: &str,
        text: &str,
        overrides: &[(String, String)],
    ) -> Result<Self, SimError> {
        let keys = key_spans(text).map_err(|e| syntax_error(origin, text, &e))?;
        Ok(Self {
            origin: origin.into(),
            lines: keys
                .into_iter()
                .map(|k| (k.key, line_at(text, k.span.start)))
                .collect(),
            overrides: overrides.to_vec(),
        })
    }

    /// The file or scenario name.
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// assert_eq!(Scenario::load("robot-smc", &[]).unwrap().1.origin(), "robot-smc");
    /// ```
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The line of `key` in the text, or of its nearest enclosing table.
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let source = Scenario::load("paper-smc", &[]).unwrap().1;
    /// assert_eq!(source.line_of("duration"), Some(4));
    /// // A key the file does not write is placed at its table, `[controller]`.
    /// assert_eq!(source.line_of("controller.z2_band"), source.line_of("controller"));
    /// assert_eq!(source.line_of("controller"), Some(15));
    /// ```
    pub fn line_of(&self, key: &str) -> Option<usize> {
        let mut k = key;
        loop {
            if let Some((_, line)) = self.lines.iter().find(|(name, _)| name == k) {
                return Some(*line);
            }
            k = &k[..k.rfind(['.', '['])?];
        }
    }

    /// The override that set `key` (or a table holding it), if any: the last one wins.
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// let set = [
    ///     ("controller.k1".to_string(), "10".to_string()),
    ///     ("controller.k1".to_string(), "15".to_string()),
    /// ];
    /// let (s, source) = Scenario::load("paper-smc", &set).unwrap();
    /// assert_eq!(source.override_of("controller.k1"), Some(&set[1]));
    /// assert_eq!(source.override_of("controller.k2"), None);
    /// assert!(toml::to_string(&s.controller).unwrap().contains("k1 = 15.0"));
    /// ```
    pub fn override_of(&self, key: &str) -> Option<&(String, String)> {
        self.overrides.iter().rev().find(|(k, _)| {
            key == k
                || key
                    .strip_prefix(k.as_str())
                    .is_some_and(|rest| rest.starts_with(['.', '[']))
        })
    }

    /// The override to blame for an error at `key`: the one that set it or a table
    /// holding it ([`Self::override_of`]), else, for a key the text does not hold, the
    /// one that created it (`--set a.b.c=1` creates the table `a`).
    ///
    /// ```
    /// use nswrist_sim::Scenario;
    /// // `[plan]` is not in the file: the `--set` that created it is to blame for it.
    /// let set = [("plan.duration".to_string(), "6.0".to_string())];
    /// let source = Scenario::load("paper-smc", &set).unwrap().1;
    /// assert_eq!(source.override_at("plan"), Some(&set[0]));
    /// assert_eq!(source.override_of("plan"), None);
    /// ```
    pub fn override_at(&self, key: &str) -> Option<&(String, String)> {
        self.override_of(key).or_else(|| {
            if self.lines.iter().any(|(name, _)| name == key) {
                return None;
            }
            self.overrides.iter().rev().find(|(k, _)| {
                k.strip_prefix(key)
                    .is_some_and(|rest| rest.starts_with(['.', '[']))
            })
        })
    }

    /// `e` with the place of the value at fault: `--set key=value` when an override set
    /// it, else `file:line`. Errors that already carry a place, or name no key, are
    /// returned as they are.
    ///
    /// ```
    /// use nswrist_sim::{Scenario, SimError};
    /// // k3 must exceed the disturbance bound; -1 is refused at the line of `k3`.
    /// let text = Scenario::builtin("paper-smc").unwrap().to_toml_string().unwrap();
    /// let text = text.replace("k3 = 1.0", "k3 = -1.0");
    /// let (s, source) = Scenario::parse(&text, "smc.toml", &[]).unwrap();
    /// let SimError::Located { origin, line, .. } = source.locate(s.validate().unwrap_err())
    /// else {
    ///     panic!("a located error")
    /// };
    /// assert_eq!((origin.as_str(), line), ("smc.toml", source.line_of("controller.k3")));
    /// ```
    pub fn locate(&self, e: SimError) -> SimError {
        if matches!(e, SimError::Scenario { .. } | SimError::Located { .. }) {
            return e;
        }
        let Some(key) = e.key() else { return e };
        let (origin, line) = match self.override_at(&key) {
            Some((k, v)) => (set_origin(k, v), None),
            None => (self.origin.clone(), self.line_of(&key)),
        };
        SimError::Located {
            origin,
            line,
            source: Box::new(e),
        }
    }
}

/// `--set key=value` as a message names it: key and value shortened to 40 characters,
/// control characters escaped (`\n`), so the message stays one line.
pub(crate) fn set_origin(key: &str, value: &str) -> String {
    let short = |t: &str| {
        let mut out: String = t
            .chars()
            .take(40)
            .flat_map(|c| {
                let escaped: Vec<char> = if c.is_control() {
                    c.escape_default().collect()
                } else {
                    vec![c]
                };
                escaped
            })
            .collect();
        if t.chars().count() > 40 {
            out.push_str("...");
        }
        out
    };
    format!("--set {}={}", short(key), short(value))
}

/// One key of a TOML text and the span from its name to the end of its value.
#[derive(Clone, Debug)]
pub(crate) struct KeySpan {
    pub key: String,
    pub span: Range<usize>,
    /// Whether its value is a table.
    pub table: bool,
}

/// Every key of `text`, dotted (`controller.k1`), with its span, in document order.
pub(crate) fn key_spans(text: &str) -> Result<Vec<KeySpan>, toml::de::Error> {
    let table = toml::de::DeTable::parse(text)?;
    let mut out = Vec::new();
    walk("", table.get_ref(), &mut out);
    out.sort_by_key(|k| k.span.start);
    Ok(out)
}

fn walk(prefix: &str, table: &toml::de::DeTable<'_>, out: &mut Vec<KeySpan>) {
    for (k, v) in table.iter() {
        let key = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        let span = k.span().start..v.span().end.max(k.span().end);
        let table = if let toml::de::DeValue::Table(inner) = v.get_ref() {
            walk(&key, inner, out);
            true
        } else {
            false
        };
        out.push(KeySpan { key, span, table });
    }
}

/// The innermost key of `text` whose span contains byte `at`; for an error on a table
/// header (`[controller]`, whose key starts after the bracket), that table.
pub(crate) fn key_at<'a>(text: &str, spans: &'a [KeySpan], at: usize) -> Option<&'a str> {
    let inside = spans
        .iter()
        .filter(|k| k.span.contains(&at) || k.span.start == at)
        .max_by_key(|k| k.key.len());
    let line = line_at(text, at);
    let on_header = || {
        spans
            .iter()
            .filter(|k| k.span.start >= at && line_at(text, k.span.start) == line)
            .min_by_key(|k| k.span.start)
    };
    inside.or_else(on_header).map(|k| k.key.as_str())
}

/// The 1-based line of byte `at` of `text`.
pub(crate) fn line_at(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A TOML syntax error at its line, with the key written on that line (under its table
/// header) when there is one.
pub(crate) fn syntax_error(origin: &str, text: &str, e: &toml::de::Error) -> SimError {
    let line = e.span().map(|s| line_at(text, s.start));
    SimError::Scenario {
        origin: origin.into(),
        line,
        key: line.and_then(|l| key_on_line(text, l)),
        message: e.message().trim().to_string(),
    }
}

/// The dotted key assigned on 1-based `line` of `text` (`k1 = …` under `[controller]` is
/// `controller.k1`), read from the text itself: a text with a syntax error has no parse to
/// ask. `None` for a line with no `key =` (a table header, a continued array).
fn key_on_line(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?.trim();
    let (name, _) = here.split_once('=')?;
    let name = name.trim();
    let plain = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ' ');
    if name.is_empty() || name.starts_with('#') || !name.chars().all(plain) {
        return None;
    }
    let name: String = name.split('.').map(str::trim).collect::<Vec<_>>().join(".");
    let table = lines[..line - 1].iter().rev().find_map(|l| {
        let l = l.trim();
        let inner = l.strip_prefix("[[").and_then(|r| r.strip_suffix("]]"));
        inner
            .or_else(|| {
                l.strip_prefix('[')
                    .and_then(|r| r.split_once(']').map(|(t, _)| t))
            })
            .map(str::trim)
    });
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{name}"),
        _ => name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"x\"\nduration = 1.0\n\n[controller]\nkind = \"a\"\nk1 = 2\n[initial]\neuler = [1, 2,\n 3]\n";

    #[test]
    fn keys_and_lines() {
        let s = ScenarioSource::new("f.toml", TEXT, &[]).unwrap();
        assert_eq!(s.line_of("duration"), Some(2));
        assert_eq!(s.line_of("controller.k1"), Some(6));
        assert_eq!(s.line_of("controller"), Some(4));
        assert_eq!(s.line_of("initial.euler"), Some(8));
        // A key the file does not hold is placed at its table.
        assert_eq!(s.line_of("controller.k9"), Some(4));
        assert_eq!(s.line_of("sensor.seed"), None);
    }

    #[test]
    fn innermost_key_at_a_byte() {
        let spans = key_spans(TEXT).unwrap();
        let at = TEXT.find("2\n[initial]").unwrap();
        assert_eq!(key_at(TEXT, &spans, at), Some("controller.k1"));
        let at = TEXT.find(" 3]").unwrap();
        assert_eq!(key_at(TEXT, &spans, at), Some("initial.euler"));
        let at = TEXT.find("[controller]").unwrap();
        assert_eq!(key_at(TEXT, &spans, at), Some("controller"));
    }

    #[test]
    fn overrides_win_over_lines() {
        let s =
            ScenarioSource::new("f.toml", TEXT, &[("controller.k1".into(), "-1".into())]).unwrap();
        let e = s.locate(SimError::InvalidParameter {
            parameter: "controller.k1".into(),
            value: -1.0,
            reason: "must be positive",
        });
        assert_eq!(
            e.to_string(),
            "--set controller.k1=-1: `controller.k1` = -1: must be positive"
        );
        let e = s.locate(SimError::InvalidParameter {
            parameter: "duration".into(),
            value: f64::NAN,
            reason: "must be finite",
        });
        assert_eq!(e.to_string(), "f.toml:2: `duration` = NaN: must be finite");
    }

    #[test]
    fn syntax_errors_have_lines() {
        let e = ScenarioSource::new("f.toml", "a = 1\nb = = 2\n", &[]).unwrap_err();
        assert!(e.to_string().starts_with("f.toml:2:"), "{e}");
    }

    #[test]
    fn syntax_errors_name_the_key_of_their_line() {
        for (text, place) in [
            (
                "a = 1\n[controller]\nk1 = 1\nk1 = 2\n",
                "f.toml:4: key `controller.k1`",
            ),
            ("name = \"a\\qb\"\n", "f.toml:1: key `name`"),
            (
                "[sensor]\nnoise_std = 1e\n",
                "f.toml:2: key `sensor.noise_std`",
            ),
            ("[[x]]\ny . z = [\n", "f.toml:2: key `x.y.z`"),
        ] {
            let e = ScenarioSource::new("f.toml", text, &[]).unwrap_err();
            assert!(e.to_string().starts_with(place), "{text:?}: {e}");
        }
        assert_eq!(key_on_line("[a]\n", 1), None);
        assert_eq!(key_on_line("a = [\n1,\n", 2), None);
    }
}
