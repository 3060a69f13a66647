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
}
