//! Row tokenising and number conversion, the hot loop of parsing.

/// Splits a row into whitespace-separated tokens, writing up to `out.len()` of them; returns
/// the total token count (which may exceed `out.len()`).
#[inline]
pub(crate) fn split_row<'a>(line: &'a [u8], out: &mut [&'a [u8]]) -> usize {
    let mut n = 0;
    let mut i = 0;
    let len = line.len();
    while i < len {
        while i < len && (line[i] == b' ' || line[i] == b'\t' || line[i] == b'\r') {
            i += 1;
        }
        if i >= len {
            break;
        }
        let s = i;
        while i < len && !(line[i] == b' ' || line[i] == b'\t' || line[i] == b'\r') {
            i += 1;
        }
        if n < out.len() {
            out[n] = &line[s..i];
        }
        n += 1;
    }
    n
}

/// A finite f64, or `None`.
#[inline]
pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    let v: f64 = fast_float2::parse(tok).ok()?;
    v.is_finite().then_some(v)
}

/// A non-negative integer written as digits (`%d`), or as a float that is exactly an integer
/// below 1e6 (dump local writes ids with `%g`, which is exact only up to 999999).
#[inline]
pub(crate) fn parse_id(tok: &[u8]) -> Result<u64, IdError> {
    if !tok.is_empty() && tok.iter().all(u8::is_ascii_digit) {
        let mut v = 0u64;
        for &c in tok {
            v = v
                .checked_mul(10)
                .and_then(|v| v.checked_add(u64::from(c - b'0')))
                .ok_or(IdError::TooLarge)?;
        }
        return Ok(v);
    }
    let v = parse_f64(tok).ok_or(IdError::NotANumber)?;
    if v < 0.0 || v.fract() != 0.0 {
        return Err(IdError::NotAnInteger);
    }
    if v >= 1e6 {
        return Err(IdError::Rounded);
    }
    Ok(v as u64)
}

/// Why a token is not a particle id.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum IdError {
    NotANumber,
    TooLarge,
    NotAnInteger,
    Rounded,
}

impl IdError {
    pub(crate) fn explain(&self) -> &'static str {
        match self {
            IdError::NotANumber => "expected a particle id",
            IdError::NotAnInteger => "expected a non-negative integer id",
            IdError::TooLarge => "expected a particle id below 2^64",
            IdError::Rounded => {
                "an id of 1e6 or more printed in floating-point notation has lost digits (LIGGGHTS prints dump local with %g); add `dump_modify ID format \"%.0f ...\"` to the deck"
            }
        }
    }
}

#[inline]
fn is_sep(c: u8) -> bool {
    c == b' ' || c == b'\t' || c == b'\r'
}

const LO: u64 = 0x0101_0101_0101_0101;
const HI: u64 = 0x8080_8080_8080_8080;
const M7: u64 = 0x7f7f_7f7f_7f7f_7f7f;

/// 0x80 in each byte of `w` that is a separator (space, tab, CR), exactly: the zero-byte test
/// `!(((x & 0x7f…) + 0x7f…) | x | 0x7f…)` has no borrow between bytes.
#[inline]
fn separators(w: u64) -> u64 {
    let zero = |x: u64| !(((x & M7) + M7) | x | M7);
    zero(w ^ (LO * u64::from(b' ')))
        | zero(w ^ (LO * u64::from(b'\t')))
        | zero(w ^ (LO * u64::from(b'\r')))
}

#[inline]
fn word(s: &[u8]) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&s[..8]);
    u64::from_le_bytes(b)
}

/// The end of the token starting at `i` (the first separator after it, or `line.len()`),
/// eight bytes at a time.
#[inline]
fn token_end(line: &[u8], mut i: usize) -> usize {
    while i + 8 <= line.len() {
        let sep = separators(word(&line[i..]));
        if sep != 0 {
            return i + (sep.trailing_zeros() / 8) as usize;
        }
        i += 8;
    }
    while i < line.len() && !is_sep(line[i]) {
        i += 1;
    }
    i
}

/// Number of tokens in `s`, eight bytes at a time: a token starts at each non-separator byte
/// that follows a separator (or the start of `s`). Equal to [`split_row`]'s count.
pub(crate) fn count_tokens(s: &[u8]) -> usize {
    let mut n = 0;
    // Bit 7 set: the byte before the current one is a separator (or there is none).
    let mut carry = 0x80u64;
    let mut chunks = s.chunks_exact(8);
    for c in &mut chunks {
        let sep = separators(word(c));
        let starts = !sep & HI & ((sep << 8) | carry);
        n += starts.count_ones() as usize;
        carry = sep >> 56;
    }
    let mut prev_sep = carry != 0;
    for &c in chunks.remainder() {
        let sep = is_sep(c);
        n += usize::from(!sep && prev_sep);
        prev_sep = sep;
    }
    n
}

/// What the fast row scanner does with one column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Column {
    /// Not needed: skipped.
    Skip,
    /// Digits into `ints[k]`.
    Int(usize),
    /// A finite number into `floats[k]`.
    Float(usize),
}

/// Scans a row of exactly `width` tokens, converting the columns `plan` names (`plan` covers
/// the columns up to the last needed one) in the same pass as the tokenising. `None` when the
/// row is anything but plain: wrong column count, an integer that is not 1–19 digits, a
/// number that is not finite or not the whole token. The caller then takes the slow path,
/// which says exactly what is wrong (or converts the unusual but valid token).
#[inline]
pub(crate) fn scan_row<const I: usize, const F: usize>(
    line: &[u8],
    plan: &[Column],
    width: usize,
) -> Option<([u64; I], [f64; F])> {
    let (mut ints, mut floats) = ([0u64; I], [0.0f64; F]);
    let len = line.len();
    let mut i = 0;
    for &col in plan {
        while i < len && is_sep(line[i]) {
            i += 1;
        }
        if i >= len {
            return None;
        }
        match col {
            Column::Skip => i = token_end(line, i),
            Column::Int(k) => {
                let s = i;
                let mut v = 0u64;
                while i < len && line[i].is_ascii_digit() {
                    // Nineteen digits always fit in a u64; a twentieth goes to the slow path
                    // (checked before multiplying, which would overflow).
                    if i - s == 19 {
                        return None;
                    }
                    v = v * 10 + u64::from(line[i] - b'0');
                    i += 1;
                }
                if i == s {
                    return None;
                }
                ints[k] = v;
            }
            Column::Float(k) => {
                let (v, used): (f64, usize) = fast_float2::parse_partial(&line[i..]).ok()?;
                if used == 0 || !v.is_finite() {
                    return None;
                }
                i += used;
                floats[k] = v;
            }
        }
        if i < len && !is_sep(line[i]) {
            return None;
        }
    }
    (plan.len() + count_tokens(&line[i..]) == width).then_some((ints, floats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_and_numbers() {
        let mut out = [&b""[..]; 4];
        assert_eq!(split_row(b"  1 2\t3.5e-3 \r", &mut out), 3);
        assert_eq!(out[2], b"3.5e-3");
        assert_eq!(parse_f64(b"3.5e-3"), Some(3.5e-3));
        assert_eq!(parse_f64(b"nan"), None);
        assert_eq!(parse_f64(b"inf"), None);
        assert_eq!(parse_f64(b"1.2.3"), None);
        assert_eq!(parse_id(b"1732"), Ok(1732));
        assert_eq!(parse_id(b"1732.0"), Ok(1732));
        assert_eq!(parse_id(b"1e+06"), Err(IdError::Rounded));
        assert_eq!(parse_id(b"1.5"), Err(IdError::NotAnInteger));
        // Every u64 is an id; one more is not.
        assert_eq!(parse_id(b"18446744073709551615"), Ok(u64::MAX));
        assert_eq!(parse_id(b"18446744073709551616"), Err(IdError::TooLarge));
        assert_eq!(parse_id(b"000000000000000000000042"), Ok(42));
    }

    #[test]
    fn token_count_and_ends_equal_the_bytewise_ones() {
        // Every string of up to 21 bytes over a small alphabet with all three separators,
        // at every offset of the eight-byte chunks.
        let alphabet = [b' ', b'\t', b'\r', b'1', b'e', b'-'];
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for len in 0..=21 {
            for _ in 0..400 {
                let s: Vec<u8> = (0..len)
                    .map(|_| {
                        state ^= state << 13;
                        state ^= state >> 7;
                        state ^= state << 17;
                        alphabet[(state % alphabet.len() as u64) as usize]
                    })
                    .collect();
                let mut out = [&b""[..]; 0];
                assert_eq!(count_tokens(&s), split_row(&s, &mut out), "{s:?}");
                for i in 0..s.len() {
                    let end = (i..s.len()).find(|&k| is_sep(s[k])).unwrap_or(s.len());
                    assert_eq!(token_end(&s, i), end, "{s:?} from {i}");
                }
            }
        }
    }

    #[test]
    fn fast_rows_agree_with_the_slow_path_or_decline() {
        use Column::{Float, Int, Skip};
        let plan = [Int(0), Int(1), Float(0), Float(1), Skip, Float(2)];
        let good = b"17 2 1.5e-3 -0.25 xx 3.0000000000000004 9 9\r";
        let (ints, floats) = scan_row::<2, 3>(good, &plan, 8).expect("plain row");
        assert_eq!(ints, [17, 2]);
        // Nineteen digits are the most the fast path takes.
        let big = b"9999999999999999999 2 1 1 xx 3 9 9";
        assert_eq!(
            scan_row::<2, 3>(big, &plan, 8).map(|r| r.0),
            Some([9_999_999_999_999_999_999, 2])
        );
        assert_eq!(floats, [1.5e-3, -0.25, 3.0000000000000004]);
        for (bad, why) in [
            (&b"17 2 1.5e-3 -0.25 xx 3 9"[..], "one column short"),
            (b"17 2 1.5e-3 -0.25 xx 3 9 9 9", "one column more"),
            (b"17.0 2 1 1 xx 3 9 9", "an id written as a float"),
            (b"17 2 1.2.3 1 xx 3 9 9", "not a number"),
            (b"17 2 1e 1 xx 3 9 9", "exponent without digits"),
            (b"17 2 nan 1 xx 3 9 9", "not finite"),
            (b"17 2 1e400 1 xx 3 9 9", "overflows"),
            (b"12345678901234567890 2 1 1 xx 3 9 9", "twenty digits"),
            (
                b"99999999999999999999 2 1 1 xx 3 9 9",
                "twenty nines (the 20th digit overflows)",
            ),
            (
                b"17 99999999999999999999 1 1 xx 3 9 9",
                "a twenty-digit type",
            ),
            (b"17 2x 1 1 xx 3 9 9", "a type with a suffix"),
            (b"", "empty"),
        ] {
            assert_eq!(scan_row::<2, 3>(bad, &plan, 8), None, "{why}");
        }
    }
}
