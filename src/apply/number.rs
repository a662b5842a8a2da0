//! Numbers as robot files print them: read fast, written back with the decimals they had.
//!
//! A number is read together with its [`NumberStyle`] (decimals after the point, whether a
//! value below one had its leading `0`, the width it was padded to). A corrected value is
//! printed with the decimals of its pose's numbers of the same [`Quantity`] (a rotation mixes
//! X into Y, so a pose's X, Y, Z share the finest of their precisions), but never fewer than
//! the quantity needs to keep the correction (a quaternion written `1` gets six decimals once
//! it is rotated). A value that did not change at that precision keeps its text byte for byte.
//!
//! Reading takes the exact fast path of Clinger (an integer mantissa below 2^53 divided by an
//! exact power of ten is correctly rounded); anything else goes to the standard library.
//! Writing scales by 10^decimals and prints the integer digit by digit; a value within rounding
//! of a half-way point goes to `format!`, so the text is always the standard library's.

use std::io::Write as _;

/// What a number measures: sets the fewest decimals a changed value is printed with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A length in millimetres (0.005 mm at 2 decimals).
    Millimetre,
    /// An angle in degrees (0.0005° at 3 decimals, 0.009 mm at 1 m).
    Degree,
    /// A length in metres (UR; 0.005 mm at 5 decimals).
    Metre,
    /// An angle in radians (UR rotation vector; 5e-6 rad at 5 decimals).
    Radian,
    /// A unit quaternion component (ABB; 5e-7 at 6 decimals).
    Quaternion,
}

impl Quantity {
    /// The fewest decimals a changed value of this quantity is printed with.
    pub const fn min_decimals(self) -> u8 {
        match self {
            Quantity::Millimetre => 2,
            Quantity::Degree => 3,
            Quantity::Metre | Quantity::Radian => 5,
            Quantity::Quaternion => 6,
        }
    }
}

/// How a number was printed in its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NumberStyle {
    /// Digits after the decimal point (for `1.5e-3`, the decimals of its fixed form).
    pub decimals: u8,
    /// `false` when a value below one was written without its leading zero (`.5`).
    pub leading_zero: bool,
    /// The width the number was right-aligned to with spaces (0: not aligned).
    pub width: u8,
}

/// A number read from a file, with the way it was printed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    /// Its value.
    pub value: f64,
    /// How it was printed.
    pub style: NumberStyle,
    /// The printed digits as an integer (`value * 10^decimals`), when read on the fast path.
    scaled: Option<i64>,
}

/// Powers of ten as integers, 10^0 to 10^19.
const POW10_INT: [u64; 20] = {
    let mut table = [1u64; 20];
    let mut i = 1;
    while i < table.len() {
        table[i] = table[i - 1] * 10;
        i += 1;
    }
    table
};

/// Powers of ten as `f64`, exact, up to the most decimals a number is printed with.
const POW10: [f64; MAX_DECIMALS as usize + 1] = {
    let mut table = [1.0; MAX_DECIMALS as usize + 1];
    let mut i = 0;
    while i < table.len() {
        table[i] = POW10_INT[i] as f64;
        i += 1;
    }
    table
};

/// Most decimals a number is printed with.
const MAX_DECIMALS: u8 = 17;

/// Reads a decimal number (`-12.5`, `.5`, `3`, `9E+09`); `None` unless all of `text` is one
/// finite number.
pub fn parse_number(text: &[u8]) -> Option<Number> {
    let (negative, body) = match text {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, text),
    };
    let mut mantissa: u64 = 0;
    let mut i = 0;
    while let Some(&c) = body.get(i).filter(|c| c.is_ascii_digit()) {
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
        i += 1;
    }
    let int_digits = i;
    let mut frac_digits = 0;
    if body.get(i) == Some(&b'.') {
        i += 1;
        while let Some(&c) = body.get(i).filter(|c| c.is_ascii_digit()) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
            i += 1;
            frac_digits += 1;
        }
    }
    let digits = int_digits + frac_digits;
    if digits == 0 {
        return None;
    }
    let leading_zero = int_digits > 0 || frac_digits == 0;
    if i == body.len() && digits <= 15 && frac_digits <= usize::from(MAX_DECIMALS) {
        // Clinger's fast path: both exact, so the quotient is correctly rounded.
        let magnitude = mantissa as f64 / POW10[frac_digits];
        let signed = mantissa as i64;
        return Some(Number {
            value: if negative { -magnitude } else { magnitude },
            style: NumberStyle {
                decimals: frac_digits as u8,
                leading_zero,
                width: 0,
            },
            scaled: Some(if negative { -signed } else { signed }),
        });
    }
    let exponent = match &body[i..] {
        [] => 0,
        [b'e' | b'E', exp @ ..] => parse_exponent(exp)?,
        _ => return None,
    };
    let value: f64 = std::str::from_utf8(text).ok()?.parse().ok()?;
    if !value.is_finite() {
        return None;
    }
    let decimals = (frac_digits as i64 - exponent).clamp(0, i64::from(MAX_DECIMALS));
    Some(Number {
        value,
        style: NumberStyle {
            decimals: decimals as u8,
            leading_zero,
            width: 0,
        },
        scaled: None,
    })
}

/// The exponent after `e`: an optional sign and at least one digit.
fn parse_exponent(text: &[u8]) -> Option<i64> {
    let (negative, digits) = match text {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, text),
    };
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let e = digits
        .iter()
        .fold(0i64, |e, &c| (e * 10 + i64::from(c - b'0')).min(100_000));
    Some(if negative { -e } else { e })
}

/// `value * 10^decimals` rounded to an integer, when that is certainly what the decimal
/// expansion of `value` rounds to (`None` near a half-way point or for large values).
#[inline]
fn scaled_round(value: f64, decimals: u8) -> Option<i64> {
    let scale = *POW10.get(usize::from(decimals))?;
    let s = value * scale;
    // Below 2^31 the product is off by at most 2^-22 from the exact one.
    if s.is_nan() || s.abs() >= 2_147_483_648.0 {
        return None;
    }
    let truncated = s as i64;
    let frac = s - truncated as f64;
    if (frac.abs() - 0.5).abs() < 1.0 / 1_048_576.0 {
        return None;
    }
    Some(if frac > 0.5 {
        truncated + 1
    } else if frac < -0.5 {
        truncated - 1
    } else {
        truncated
    })
}

/// Appends `value` with `decimals` digits after the point, as `format!("{:.*}")` prints it,
/// but never `-0.00`, and without the leading zero of a value below one unless `leading_zero`.
pub fn write_fixed(out: &mut Vec<u8>, value: f64, decimals: u8, leading_zero: bool) {
    match scaled_round(value, decimals) {
        Some(n) => write_scaled(out, n, decimals, leading_zero),
        None => write_slow(out, value, decimals, leading_zero),
    }
}

/// Room for one number on the fast path: sign, 10 digits, point, 17 decimals.
const SHORT: usize = 32;

/// Appends `bytes` (at most [`SHORT`]) with one copy of fixed size, which compiles to a few
/// vector moves instead of a call to `memcpy`.
#[inline]
fn append_short(out: &mut Vec<u8>, bytes: &[u8; SHORT], len: usize) {
    out.extend_from_slice(bytes);
    out.truncate(out.len() - (SHORT - len));
}

/// The two-digit numbers 00 to 99, for printing two digits at a time.
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
    2021222324252627282930313233343536373839404142434445464748495051525354555657585960616263646566676869\
    707172737475767778798081828384858687888990919293949596979899";

/// Writes the last `count` decimal digits of `v` (zero-padded) into `text`, ending at `end`.
#[inline]
fn put_digits(text: &mut [u8; SHORT], mut end: usize, mut v: u32, mut count: usize) {
    while count >= 2 {
        let pair = (v % 100) as usize * 2;
        v /= 100;
        text[end - 2..end].copy_from_slice(&PAIRS[pair..pair + 2]);
        end -= 2;
        count -= 2;
    }
    if count == 1 {
        text[end - 1] = b'0' + (v % 10) as u8;
    }
}

/// Appends the integer `n` as a number with `decimals` of its digits after the point.
///
/// `|n| < 2^31` and `decimals <= 17` (what [`scaled_round`] hands out), so it fits [`SHORT`].
fn write_scaled(out: &mut Vec<u8>, n: i64, decimals: u8, leading_zero: bool) {
    let d = usize::from(decimals);
    let magnitude = u32::try_from(n.unsigned_abs()).unwrap_or(u32::MAX);
    let digits = magnitude.checked_ilog10().map_or(1, |l| l as usize + 1);
    let int_len = if d == 0 {
        digits
    } else {
        digits.saturating_sub(d).max(usize::from(leading_zero))
    };
    let sign = usize::from(n < 0);
    let mut text = [b'0'; SHORT];
    text[0] = b'-';
    let len = if d == 0 {
        put_digits(&mut text, sign + digits, magnitude, digits);
        sign + digits
    } else {
        let len = sign + int_len + 1 + d;
        let (int, frac) = split_decimals(magnitude, d);
        put_digits(&mut text, len, frac, d.min(10));
        text[sign + int_len] = b'.';
        put_digits(&mut text, sign + int_len, int, int_len);
        len
    };
    append_short(out, &text, len);
}

/// `m` cut into its integer part and its last `d` digits. The usual decimals get a constant
/// divisor each, which compiles to a multiplication instead of a division.
#[inline]
fn split_decimals(m: u32, d: usize) -> (u32, u32) {
    match d {
        1 => (m / 10, m % 10),
        2 => (m / 100, m % 100),
        3 => (m / 1_000, m % 1_000),
        4 => (m / 10_000, m % 10_000),
        5 => (m / 100_000, m % 100_000),
        6 => (m / 1_000_000, m % 1_000_000),
        // Beyond 9 decimals |n| < 2^31 < 10^d: all of it is fraction.
        _ => match POW10_INT.get(d).and_then(|&p| u32::try_from(p).ok()) {
            Some(scale) => (m / scale, m % scale),
            None => (0, m),
        },
    }
}

/// The standard library's fixed notation, cleaned as [`write_fixed`] promises.
fn write_slow(out: &mut Vec<u8>, value: f64, decimals: u8, leading_zero: bool) {
    let start = out.len();
    // Writing to a Vec cannot fail.
    let _ = write!(out, "{:.*}", usize::from(decimals), value);
    let text = &out[start..];
    if text.first() == Some(&b'-') && text[1..].iter().all(|&c| c == b'0' || c == b'.') {
        out.remove(start);
    }
    if !leading_zero {
        let sign = usize::from(out.get(start) == Some(&b'-'));
        if out.get(start + sign) == Some(&b'0') && out.get(start + sign + 1) == Some(&b'.') {
            out.remove(start + sign);
        }
    }
}

impl Number {
    /// A number with the given value and style (for tests and synthetic input).
    pub fn new(value: f64, style: NumberStyle) -> Self {
        Self {
            value,
            style,
            scaled: None,
        }
    }

    /// This number's digits at `decimals` (at least its own) as an integer, if known exactly.
    #[inline]
    fn scaled_at(&self, decimals: u8) -> Option<i64> {
        let scaled = self.scaled?;
        match decimals.saturating_sub(self.style.decimals) {
            0 => Some(scaled),
            extra => scaled.checked_mul(i64::try_from(*POW10_INT.get(usize::from(extra))?).ok()?),
        }
    }

    /// Appends the text for `value` in place of this number, whose text was `original`.
    ///
    /// `value` is printed with `decimals` (at least this number's own), right-aligned to the
    /// original width when the number was aligned; `original` is kept when it reads the same
    /// at that precision.
    #[inline]
    pub fn rewrite(&self, out: &mut Vec<u8>, original: &[u8], value: f64, decimals: u8) {
        let decimals = decimals.max(self.style.decimals);
        let start = out.len();
        let old = self
            .scaled_at(decimals)
            .or_else(|| scaled_round(self.value, decimals));
        match (scaled_round(value, decimals), old) {
            (Some(new), Some(old)) if new == old => {
                out.extend_from_slice(original);
                return;
            }
            (Some(new), _) => write_scaled(out, new, decimals, self.style.leading_zero),
            (None, _) => {
                let mut before = Vec::new();
                write_slow(&mut before, self.value, decimals, true);
                write_slow(out, value, decimals, true);
                if out[start..] == before[..] {
                    out.truncate(start);
                    out.extend_from_slice(original);
                    return;
                }
                out.truncate(start);
                write_slow(out, value, decimals, self.style.leading_zero);
            }
        }
        let width = usize::from(self.style.width);
        if width > 0 {
            let len = out.len() - start;
            let pad = width.saturating_sub(len).max(1);
            out.splice(start..start, std::iter::repeat_n(b' ', pad));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn fixed(value: f64, decimals: u8) -> String {
        let mut out = Vec::new();
        write_fixed(&mut out, value, decimals, true);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn reads_the_forms_robot_files_use() {
        let n = parse_number(b"-300.500").unwrap();
        assert_eq!(n.value, -300.5);
        assert_eq!(n.style.decimals, 3);
        let n = parse_number(b".4163").unwrap();
        assert_eq!(n.value, 0.4163);
        assert!(!n.style.leading_zero);
        let n = parse_number(b"9E+09").unwrap();
        assert_eq!(n.value, 9e9);
        assert_eq!(n.style.decimals, 0);
        assert_eq!(parse_number(b"1.5e-3").unwrap().style.decimals, 4);
        assert_eq!(parse_number(b"+7").unwrap().value, 7.0);
        for bad in [
            &b""[..],
            b"-",
            b".",
            b"1.2.3",
            b"1e",
            b"1e+",
            b"abc",
            b"1,0",
            b"1e999",
        ] {
            assert!(parse_number(bad).is_none(), "{bad:?}");
        }
    }

    #[test]
    fn writes_like_the_standard_library_without_negative_zero() {
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(fixed(-0.0006, 3), "-0.001");
        assert_eq!(fixed(0.125, 2), "0.12");
        assert_eq!(fixed(1250.0, 0), "1250");
        assert_eq!(fixed(3e12, 3), format!("{:.3}", 3e12));
        let mut out = Vec::new();
        write_fixed(&mut out, -0.25, 4, false);
        assert_eq!(out, b"-.2500");
    }

    #[test]
    fn unchanged_values_keep_their_text_and_changed_ones_gain_decimals() {
        let n = parse_number(b"1").unwrap();
        let mut out = Vec::new();
        n.rewrite(
            &mut out,
            b"1",
            1.0 - 1e-12,
            Quantity::Quaternion.min_decimals(),
        );
        assert_eq!(out, b"1");
        out.clear();
        n.rewrite(
            &mut out,
            b"1",
            0.99996192,
            Quantity::Quaternion.min_decimals(),
        );
        assert_eq!(out, b"0.999962");
        let mut aligned = parse_number(b"1250.000").unwrap();
        aligned.style.width = 10;
        out.clear();
        aligned.rewrite(&mut out, b"  1250.000", -1250.5, 3);
        assert_eq!(out, b" -1250.500");
    }

    /// The standard library's text, with `-0.000` written `0.000`.
    fn std_fixed(value: f64, decimals: u8) -> String {
        let text = format!("{:.*}", usize::from(decimals), value);
        match text.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|c| c == b'0' || c == b'.') => rest.to_string(),
            _ => text,
        }
    }

    proptest! {
        #[test]
        fn fast_paths_agree_with_the_standard_library(v in -1e7f64..1e7, d in 0u8..10) {
            prop_assert_eq!(fixed(v, d), std_fixed(v, d));
            let text = format!("{:.*}", usize::from(d), v);
            let n = parse_number(text.as_bytes()).unwrap();
            prop_assert_eq!(n.value, text.parse::<f64>().unwrap());
            prop_assert_eq!(n.style.decimals, d);
        }

        #[test]
        fn near_half_way_points_agree_too(m in -100_000i64..100_000, d in 1u8..6) {
            let v = (m as f64 + 0.5) / POW10[usize::from(d)];
            prop_assert_eq!(fixed(v, d), std_fixed(v, d));
        }
    }
}
