//! The font every plot uses, embedded in the binary: DejaVu Sans (Bitstream Vera licence
//! with DejaVu's public-domain changes, `fonts/LICENSE-DejaVu.txt`). It has Ω, µ and ±.

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

/// DejaVu Sans 2.37 (Debian's fonts-dejavu-core).
static DEJAVU_SANS: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");

/// The family name the plots ask for.
pub(crate) const FAMILY: &str = "sans-serif";

/// The embedded font for drawing text directly (the PNG backend, `text.rs`).
pub(crate) fn font_ref() -> Result<ab_glyph::FontRef<'static>, String> {
    ab_glyph::FontRef::try_from_slice(DEJAVU_SANS)
        .map_err(|_| "the embedded font could not be loaded".to_string())
}

/// Register the embedded font as `sans-serif` (once per process).
pub(crate) fn ensure_registered() -> Result<(), String> {
    static OK: OnceLock<bool> = OnceLock::new();
    let ok = *OK.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the embedded font could not be loaded".to_string())
    }
}
