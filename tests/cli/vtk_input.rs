//! VTK particle files as input: the committed output of a real Debian LIGGGHTS 3.8 run in
//! every VTK format it writes, beside the text dumps of the same timesteps
//! (fixtures/liggghts_vtk, `liggghts_inputs/small_bed/run.sh vtk`).

use std::path::Path;

use crate::common::*;

/// Every VTK format of the fixture: (file glob, how many significant digits its positions
/// keep): 32-bit floats, except legacy ASCII, which VTK prints with 6 digits.
const FORMATS: [(&str, u32); 9] = [
    ("legacy_ascii_*.vtk", 6),
    ("legacy_binary_*.vtk", 7),
    ("xml_ascii_*.vtp", 7),
    ("xml_binary_*.vtp", 7),
    ("xml_zlib_*.vtp", 7),
    ("xml_ascii_*.vtu", 7),
    ("xml_lz4_*.vtu", 7),
    ("atom_vtk_*.vtk", 7),
    ("multi_*.vtm", 7),
];

fn resistances(dir: &Path, glob: &str) -> (Vec<(u64, f64, u64, u64)>, Run) {
    let arg = dir.join(glob);
    let r = process_fixture(&arg, &[]);
    assert_eq!(r.code, 0, "{glob}: {}", r.stderr);
    let rows = r
        .rows()
        .iter()
        .map(|row| {
            (
                num(row, "timestep") as u64,
                num(row, "resistance_ohm"),
                num(row, "n_contacts") as u64,
                num(row, "n_cathode") as u64,
            )
        })
        .collect();
    (rows, r)
}

#[test]
fn every_vtk_format_gives_the_text_dumps_resistance_with_contact_dumps() {
    // With the contact dumps named, overlaps come from them: the positions' precision does
    // not enter, and every format gives the text dump's numbers.
    let dir = fixture("liggghts_vtk");
    let (text, _) = resistances(&dir, "atoms_*.liggghts");
    assert_eq!(text.len(), 2);
    for (glob, _) in FORMATS {
        let (got, run) = resistances(&dir, glob);
        assert_eq!(
            got.len(),
            text.len(),
            "{glob}: frames (bounding boxes left out)"
        );
        for (g, t) in got.iter().zip(&text) {
            assert_eq!((g.0, g.2, g.3), (t.0, t.2, t.3), "{glob}");
            assert!(
                (g.1 - t.1).abs() <= 1e-12 * t.1,
                "{glob}: R {} vs {}",
                g.1,
                t.1
            );
        }
        // Said once per run, naming the file.
        assert_eq!(
            run.stderr.matches("32-bit floats").count(),
            1,
            "{glob}: {}",
            run.stderr
        );
    }
}

#[test]
fn geometric_contacts_from_vtk_positions_move_r_by_their_precision() {
    // Without contact dumps, overlaps come from the positions: R moves by about the relative
    // precision of the positions over that of the overlaps (measured: 5e-7 for 32-bit floats,
    // 2.5e-5 for legacy ASCII's 6 digits, on this bed), and the contacts are the same.
    let tmp = copy_fixture("liggghts_vtk");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let kept: String = text
        .lines()
        .filter(|l| !(l.starts_with("pair_") || l.starts_with("wall_")))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scene, kept).unwrap();
    let (exact, _) = resistances(tmp.path(), "atoms_*.liggghts");
    for (glob, digits) in FORMATS {
        let (got, _) = resistances(tmp.path(), glob);
        let tol = if digits == 6 { 1e-4 } else { 2e-6 };
        for (g, t) in got.iter().zip(&exact) {
            assert_eq!((g.0, g.2, g.3), (t.0, t.2, t.3), "{glob}");
            let rel = (g.1 - t.1).abs() / t.1;
            assert!(rel < tol, "{glob}: R {} vs {} ({rel:e})", g.1, t.1);
            assert!(
                rel > 0.0,
                "{glob}: rounded positions should move R a little"
            );
        }
    }
}

#[test]
fn a_folder_of_vtk_files_is_found_by_content_and_inspected() {
    // No `atoms` glob in the scene: the folder's particle files are found by their content,
    // the bounding-box companions left out (and used for the box).
    let tmp = tempfile::tempdir().unwrap();
    let src = fixture("liggghts_vtk");
    for f in std::fs::read_dir(&src).unwrap().flatten() {
        let name = f.file_name().to_string_lossy().into_owned();
        if name.starts_with("xml_zlib_") || name.ends_with(".stl") || name == "scene.toml" {
            std::fs::copy(f.path(), tmp.path().join(&name)).unwrap();
        }
    }
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let kept: String = text
        .lines()
        .filter(|l| !(l.starts_with("atoms") || l.starts_with("pair_") || l.starts_with("wall_")))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scene, kept).unwrap();
    let r = process_fixture(tmp.path(), &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.rows().len(), 2);

    let f = tmp.path().join("xml_zlib_50000.vtp");
    let r = run(&["inspect", f.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // The box of the companion file, as the text dump has it.
    let text_dump = std::fs::read_to_string(src.join("atoms_50000.liggghts")).unwrap();
    let x_bounds = text_dump.lines().nth(5).unwrap().trim().replace(' ', ", ");
    assert!(
        r.stdout.contains(&format!("x [{x_bounds}]")),
        "{}\nwant x [{x_bounds}]",
        r.stdout
    );
    assert!(r.stdout.contains("200"), "{}", r.stdout);
}

#[test]
fn vtk_files_rca_cannot_use_say_what_they_are() {
    let tmp = copy_fixture("liggghts_vtk");
    // A bounding box given as the atoms.
    let bb = tmp.path().join("xml_zlib_boundingBox_50000.vtr");
    let r = process_fixture(&bb, &[]);
    assert_ne!(r.code, 0);
    assert!(
        r.stderr.contains("xml_zlib_boundingBox_50000.vtr"),
        "{}",
        r.stderr
    );
    // A file without a radius array.
    let f = tmp.path().join("xml_ascii_50000.vtp");
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("Name=\"radius\"", "Name=\"size\"");
    std::fs::write(&f, text).unwrap();
    let r = process_fixture(&f, &[]);
    assert!(
        r.stderr.contains("xml_ascii_50000.vtp") && r.stderr.contains("radius"),
        "{}",
        r.stderr
    );
    // Cut short inside its compressed data: an error row naming the file, no panic.
    let f = tmp.path().join("xml_zlib_50000.vtp");
    let bytes = std::fs::read(&f).unwrap();
    std::fs::write(&f, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let r = process_fixture(&f, &[]);
    assert!(r.stderr.contains("xml_zlib_50000.vtp"), "{}", r.stderr);
}

#[test]
fn a_wall_contact_vtk_dump_is_refused_with_the_reason() {
    // `dump local/gran/vtk` of the wall compute (walls_*.vtp, same run): LIGGGHTS writes mesh
    // and triangle ids in id1/id2 and no particle id, so the rows say so and nothing is guessed.
    let tmp = copy_fixture("liggghts_vtk");
    let vtk = std::fs::read_to_string(tmp.path().join("walls_50000.vtp")).unwrap();
    assert!(vtk.contains("Name=\"id1\"") && vtk.contains("Name=\"id2\""));
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap().replace(
        "wall_contacts = [\"walls.local\"]",
        "wall_contacts = [\"walls_*.vtp\"]",
    );
    std::fs::write(&scene, text).unwrap();
    let r = process_fixture(tmp.path(), &[]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.rows().iter().all(|row| row["status"] == "error"));
    assert!(
        r.stderr.contains("walls_50000.vtp") && r.stderr.contains("not the particle's"),
        "{}",
        r.stderr
    );
}
