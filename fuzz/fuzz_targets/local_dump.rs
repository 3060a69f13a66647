//! `dump local` of `compute pair/gran/local` and `compute wall/gran/local`. The first line of
//! the input is the compute's keyword list (as in `scene.toml`'s `pair_keywords` /
//! `wall_keywords`), the rest a dump file. The keywords go through
//! `LocalLayout::from_keywords` for both sources, the file through `DumpSeries`, and every
//! frame through `parse_pairs` and `parse_walls`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rca_dump::{LocalLayout, LocalSource, parse_pairs, parse_walls};
use rca_fuzz::{for_frames, render, scratch_file};

fuzz_target!(|data: &[u8]| {
    let (first, dump) = match data.iter().position(|&c| c == b'\n') {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let first = String::from_utf8_lossy(first);
    let keywords: Vec<&str> = first.split_ascii_whitespace().take(32).collect();
    let layout = |source| match LocalLayout::from_keywords(source, &keywords) {
        Ok(l) => {
            assert_eq!(l.source, source);
            assert!(l.ids.iter().all(|&c| c < l.width));
            assert!(l.delta.is_none_or(|c| c < l.width));
            assert!(l.pos.is_none_or(|c| c + 3 <= l.width));
            Some(l)
        }
        Err(m) => {
            assert!(!m.to_string().is_empty());
            None
        }
    };
    let (Some(pl), Some(wl)) = (layout(LocalSource::Pair), layout(LocalSource::Wall)) else {
        return;
    };
    let path = scratch_file("local", dump);
    for_frames(vec![path], |raw, _last| {
        match parse_pairs(raw, &pl) {
            Ok(p) => {
                assert_eq!(p.id_j.len(), p.id_i.len());
                assert_eq!(p.timestep, raw.timestep);
                if let Some(d) = &p.delta {
                    assert_eq!(d.len(), p.id_i.len());
                    assert!(d.iter().all(|v| v.is_finite()));
                }
            }
            Err(e) => render(&e),
        }
        match parse_walls(raw, &wl) {
            Ok(w) => {
                let n = w.mesh.len();
                assert_eq!(w.particle.len(), n);
                assert_eq!(w.timestep, raw.timestep);
                assert!(w.delta.as_ref().is_none_or(|d| d.len() == n));
                assert!(w.distance.as_ref().is_none_or(|d| d.len() == n));
            }
            Err(e) => render(&e),
        }
    });
});
