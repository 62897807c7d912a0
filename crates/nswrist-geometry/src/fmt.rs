//! Numbers in messages: at most six significant digits, like C's `%g`.

use core::fmt;

/// Displays an `f64` with at most six significant digits, in plain notation for
/// magnitudes in [1e-4, 1e6) and in exponent notation otherwise, without trailing zeros:
/// `0.353553`, `20`, `1e+308`, `4.94066e-324` (the smallest subnormal), `-0`, `NaN`, `inf`.
///
/// Every error message of the project prints its numbers through this, so a message never
/// carries a 300-digit decimal.
///
/// ```
/// use nswrist_geometry::Sig;
/// assert_eq!(Sig(0.35355339059327373).to_string(), "0.353553");
/// assert_eq!(Sig(1e308).to_string(), "1e+308");
/// assert_eq!(Sig(20.0).to_string(), "20");
/// assert_eq!(Sig(-2.5e-7).to_string(), "-2.5e-07");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig(pub f64);

/// Significant digits printed by [`Sig`].
const DIGITS: usize = 6;

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x.is_nan() {
            return f.write_str("NaN");
        }
        if x.is_infinite() {
            return f.write_str(if x > 0.0 { "inf" } else { "-inf" });
        }
        if x == 0.0 {
            return f.write_str(if x.is_sign_negative() { "-0" } else { "0" });
        }
        // Round to six significant digits first: the exponent is that of the rounded value
        // (999999.7 prints as 1e+06, as %g does).
        let mut buf = Buffer::new();
        let _ = fmt::write(&mut buf, format_args!("{:.*e}", DIGITS - 1, x));
        let text = buf.as_str();
        let (mantissa, exponent) = text.split_once('e').unwrap_or((text, "0"));
        let exponent: i32 = exponent.parse().unwrap_or(0);
        if (-4..DIGITS as i32).contains(&exponent) {
            let decimals = (DIGITS as i32 - 1 - exponent).max(0) as usize;
            let mut plain = Buffer::new();
            let _ = fmt::write(&mut plain, format_args!("{x:.decimals$}"));
            f.write_str(trim_zeros(plain.as_str()))
        } else {
            let sign = if exponent < 0 { '-' } else { '+' };
            write!(
                f,
                "{}e{sign}{:02}",
                trim_zeros(mantissa),
                exponent.unsigned_abs()
            )
        }
    }
}

/// `1.50000` → `1.5`, `20.000` → `20`; a string without a point is returned as is.
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// A fixed stack buffer, long enough for any `{:.5e}` or six-digit plain form.
struct Buffer {
    bytes: [u8; 48],
    len: usize,
}

impl Buffer {
    fn new() -> Self {
        Self {
            bytes: [0; 48],
            len: 0,
        }
    }

    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl fmt::Write for Buffer {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{Buffer, Sig};
    use core::fmt::Write as _;

    #[test]
    fn the_buffer_takes_48_bytes_and_refuses_the_49th() {
        let mut b = Buffer::new();
        assert!(b.write_str(&"x".repeat(48)).is_ok());
        assert_eq!(b.as_str().len(), 48);
        assert!(b.write_str("y").is_err());
        assert_eq!(b.as_str().len(), 48);
    }

    fn s(x: f64) -> String {
        Sig(x).to_string()
    }

    #[test]
    fn matches_c_percent_g() {
        // Expected strings are what C's printf("%g") prints for the same values.
        let cases = [
            (0.0, "0"),
            (1.0, "1"),
            (-1.5, "-1.5"),
            (14.159265358979, "14.1593"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (999999.7, "1e+06"),
            (0.0001, "0.0001"),
            (0.00012345678, "0.000123457"),
            (0.00001, "1e-05"),
            (1e12, "1e+12"),
            (1e308, "1e+308"),
            (4.94e-320, "4.94016e-320"),
            (f64::MAX, "1.79769e+308"),
            (0.2, "0.2"),
            (1e-3, "0.001"),
        ];
        for (x, want) in cases {
            assert_eq!(s(x), want, "{x:e}");
        }
    }

    #[test]
    fn special_values() {
        assert_eq!(s(f64::NAN), "NaN");
        assert_eq!(s(f64::INFINITY), "inf");
        assert_eq!(s(f64::NEG_INFINITY), "-inf");
        assert_eq!(s(-0.0), "-0");
    }

    #[test]
    fn never_more_than_six_significant_digits() {
        let mut x = 1.234_567_890_123e-300;
        while x < 1e300 {
            let text = s(x);
            let digits = text
                .split('e')
                .next()
                .unwrap_or("")
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            let significant = digits.trim_start_matches('0').len();
            assert!(significant <= 6, "{text}");
            let back: f64 = text.parse().unwrap();
            assert!(((back - x) / x).abs() < 5e-6, "{text} vs {x:e}");
            x *= 7.31;
        }
    }
}
