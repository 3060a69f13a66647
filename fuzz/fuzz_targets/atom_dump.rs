//! `dump custom` of atoms: the input is a whole dump file (any number of frames), read as
//! `rca process` reads it — `sniff_header`, then `DumpSeries` (which uses `FrameReader`) — and
//! every frame is given to `parse_atoms`. Errors are fine; panics and broken promises of a
//! successful parse are not.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rca_dump::{parse_atoms, sniff_header};
use rca_fuzz::{for_frames, render, scratch_file};

fuzz_target!(|data: &[u8]| {
    let path = scratch_file("atoms", data);
    let _ = sniff_header(&path).map_err(|e| render(&e));
    for_frames(vec![path], |raw, _last| match parse_atoms(raw) {
        Ok(f) => {
            let n = f.ids.len();
            assert_eq!(f.types.len(), n);
            assert_eq!(f.pos.len(), n);
            assert_eq!(f.radius.len(), n);
            assert_eq!(f.timestep, raw.timestep);
            for (k, &id) in f.ids.iter().enumerate() {
                assert_eq!(f.index.get(id), Some(k), "index of id {id}");
                // Without a radius column the radii are NaN, for the caller to set.
                assert!(!f.radius_from_dump || (f.radius[k] > 0.0 && f.radius[k].is_finite()));
                assert!(f.pos[k].iter().all(|c| c.is_finite()));
            }
        }
        Err(e) => render(&e),
    });
});
