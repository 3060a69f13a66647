//! Gzip-compressed dumps. The first input byte picks a mode:
//!
//! * even: the rest (after two bytes giving a split point) is a plain dump, compressed here
//!   as two gzip members split at that point (LIGGGHTS' `dump custom/gz` appends members),
//!   and with bit 1 set, cut short at a point given by the high bits (a file still being
//!   written). Untruncated, the frames read from the `.gz` must be exactly those read from
//!   the plain file: same timesteps, lines, bytes and parse results.
//! * odd: the rest follows the gzip magic bytes as is (a corrupt stream).
//!
//! Frames go through `sniff_header`, `DumpSeries`, `parse_atoms` and `parse_pairs`.
#![no_main]

use std::io::Write;

use flate2::{Compression, write::GzEncoder};
use libfuzzer_sys::fuzz_target;
use rca_dump::{LocalLayout, LocalSource, RawFrame, parse_atoms, parse_pairs, sniff_header};
use rca_fuzz::{for_frames, render, scratch_file};

fn gz(bytes: &[u8]) -> Vec<u8> {
    let mut e = GzEncoder::new(Vec::new(), Compression::fast());
    e.write_all(bytes).expect("in memory");
    e.finish().expect("in memory")
}

/// What a frame parses to, as comparable text (the file name left out).
fn outcome(raw: &RawFrame, layout: &LocalLayout) -> String {
    let a = match parse_atoms(raw) {
        Ok(f) => format!("{} {:?} {:?} {:?}", f.timestep, f.ids, f.pos, f.radius),
        Err(e) => e.to_string(),
    };
    let p = match parse_pairs(raw, layout) {
        Ok(f) => format!("{} {:?} {:?} {:?}", f.timestep, f.id_i, f.id_j, f.delta),
        Err(e) => e.to_string(),
    };
    format!("{a}\n{p}").replace(&raw.path.display().to_string(), "FILE")
}

type Seen = Vec<(u64, usize, Vec<u8>, bool, String)>;

fn read(path: std::path::PathBuf, layout: &LocalLayout) -> Seen {
    let _ = sniff_header(&path).map_err(|e| render(&e));
    let mut seen = Vec::new();
    for_frames(vec![path], |raw, last| {
        seen.push((
            raw.timestep,
            raw.first_line,
            raw.bytes.clone(),
            last,
            outcome(raw, layout),
        ));
    });
    seen
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let layout = LocalLayout::from_keywords(
        LocalSource::Pair,
        &["pos", "id", "force", "contactArea", "delta"],
    )
    .expect("valid keywords");
    if mode & 1 == 1 {
        let mut file = vec![0x1f, 0x8b];
        file.extend_from_slice(rest);
        read(scratch_file("raw.gz", &file), &layout);
        return;
    }
    let (split, plain) = match rest {
        [a, b, plain @ ..] => (usize::from(u16::from_le_bytes([*a, *b])), plain),
        _ => (0, &[][..]),
    };
    let split = split % (plain.len() + 1);
    let mut file = gz(&plain[..split]);
    file.extend(gz(&plain[split..]));
    if mode & 2 == 2 {
        let keep = file.len() * usize::from(mode >> 2) / 64;
        file.truncate(keep);
        read(scratch_file("cut.gz", &file), &layout);
        return;
    }
    let from_gz = read(scratch_file("dump.gz", &file), &layout);
    // A plain file starting with the gzip magic would itself be read as gzip.
    if !plain.starts_with(&[0x1f, 0x8b]) {
        let from_plain = read(scratch_file("dump", plain), &layout);
        assert!(from_gz == from_plain, "gzip and plain reads differ");
    }
});
