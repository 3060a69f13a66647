//! A box periodic in x and y, compressed by `fix deform`: the committed output of a real
//! Debian LIGGGHTS 3.8 run (fixtures/liggghts_periodic, `liggghts_inputs/periodic/run.sh`).

use rca_contacts::{PeriodicCell, find_pairs_periodic};
use rca_dump::{FrameReader, LocalLayout, LocalSource, parse_atoms, parse_pairs};

use crate::common::*;

/// The 14-column `pair/gran/local` dump of a fixture (`pos id force contactArea delta`): its
/// layout and frames.
fn pair_dump(dir: &std::path::Path) -> (LocalLayout, Vec<rca_dump::RawFrame>) {
    let layout = LocalLayout::from_keywords(
        LocalSource::Pair,
        &["pos", "id", "force", "contactArea", "delta"],
    )
    .unwrap();
    let frames = FrameReader::open(&dir.join("pairs.local"))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    (layout, frames)
}

#[test]
fn minimum_image_contacts_equal_liggghts_pair_list_in_a_deforming_periodic_box() {
    let dir = fixture("liggghts_periodic");
    let (layout, pair_frames) = pair_dump(&dir);
    let mut across = 0;
    for step in [40000u64, 42000, 44000] {
        let raw = FrameReader::open(&dir.join(format!("atoms_{step}.liggghts")))
            .unwrap()
            .next()
            .unwrap()
            .unwrap();
        let atoms = parse_atoms(&raw).unwrap();
        assert_eq!(atoms.box_bounds.flags, ["pp", "pp", "ff"]);
        let b = atoms.box_bounds.bounds;
        let per =
            PeriodicCell::orthogonal(b.map(|x| x[0]), b.map(|x| x[1] - x[0]), [true, true, false]);
        let all: Vec<u32> = (0..atoms.ids.len() as u32).collect();
        let found = find_pairs_periodic(&atoms.pos, &atoms.radius, &all, &per).unwrap();
        let raw_pairs = pair_frames.iter().find(|f| f.timestep == step).unwrap();
        let pairs = parse_pairs(raw_pairs, &layout).unwrap();
        let (ours, theirs) = id_pair_sets(&atoms, &found, &pairs);
        assert!(theirs.len() > 500, "{step}: {}", theirs.len());
        assert_eq!(
            ours, theirs,
            "{step}: geometric and LIGGGHTS contact sets differ"
        );
        // Contacts across the periodic faces are in both.
        for c in &found {
            let (pi, pj) = (atoms.pos[c.i as usize], atoms.pos[c.j as usize]);
            if (0..2).any(|k| (pi[k] - pj[k]).abs() > 0.5 * (b[k][1] - b[k][0])) {
                across += 1;
            }
        }
    }
    assert!(across > 30, "contacts across the periodic faces: {across}");
}

#[test]
fn periodic_box_from_the_pair_dump_or_from_positions_gives_the_same_network() {
    // The pair dump passes the consistency check at the default tolerance in every frame,
    // also while the box deforms; without it the contacts come from the nearest images and
    // the network is the same. Under `fix deform … remap x` the dumped positions are remapped
    // after the step's forces, so their overlaps differ from the dumped ones by one step's
    // strain: R agrees to round-off before the compression and to 1e-3 during it.
    let dir = fixture("liggghts_periodic");
    let with = process_base_top;
    let dumped = with(&dir);
    let tmp = copy_fixture("liggghts_periodic");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let kept: String = text
        .lines()
        .filter(|l| !l.starts_with("pair_"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scene, kept).unwrap();
    let geometric = with(tmp.path());
    assert_eq!(dumped.len(), 3);
    for (k, (a, b)) in dumped.iter().zip(&geometric).enumerate() {
        assert_eq!(a["status"], "ok");
        for col in ["n_contacts", "n_cathode", "n_anode", "n_network"] {
            assert_eq!(a[col], b[col], "{col} at {}", a["timestep"]);
        }
        let (ra, rb) = (num(a, "resistance_ohm"), num(b, "resistance_ohm"));
        let tol = if k == 0 { 1e-12 } else { 1e-3 };
        assert!(
            (ra - rb).abs() <= tol * ra,
            "{}: {ra} vs {rb}",
            a["timestep"]
        );
    }
}

#[test]
fn scaled_coordinates_give_the_same_resistance() {
    // The same frames dumped as `id type xs ys zs radius` (%.17g): positions back from the
    // box edges, within a few ulps of the `x y z` dump.
    let dir = fixture("liggghts_periodic");
    let go = |glob: &str| {
        let arg = dir.join(glob).to_string_lossy().into_owned();
        let r = run(&["process", &arg, "--cathode", "base", "--anode", "top"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        r.rows()
    };
    let (plain, scaled) = (go("atoms_*.liggghts"), go("scaled_*.liggghts"));
    assert_eq!(plain.len(), 3);
    for (a, b) in plain.iter().zip(&scaled) {
        assert_eq!(a["n_contacts"], b["n_contacts"]);
        let (ra, rb) = (num(a, "resistance_ohm"), num(b, "resistance_ohm"));
        assert!((ra - rb).abs() <= 1e-12 * ra, "{ra} vs {rb}");
    }
}

#[test]
fn a_pair_dump_of_three_compute_columns_in_its_own_order_gives_the_same_network() {
    // `dump local … c_pgl[14] c_pgl[7] c_pgl[8]`: the overlap and the ids only, read through
    // the header's column names with the scene's keywords for the whole compute.
    let full = fixture("liggghts_periodic");
    let go = process_base_top;
    let want = go(&full);
    let tmp = copy_fixture("liggghts_periodic");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(
        &scene,
        text.replace("\"pairs.local\"", "\"pairs_ids_delta.local\""),
    )
    .unwrap();
    let got = go(tmp.path());
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(&want) {
        assert_eq!(a["n_contacts"], b["n_contacts"]);
        assert_eq!(
            a["resistance_ohm"], b["resistance_ohm"],
            "same overlaps, same bits"
        );
    }
    // Without the ids, the message says which columns are missing.
    let f = tmp.path().join("pairs_ids_delta.local");
    let t = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&f, t.replace("c_pgl[7] c_pgl[8]", "c_pgl[1] c_pgl[2]")).unwrap();
    let arg = tmp.path().to_string_lossy().into_owned();
    let r = run(&["process", &arg, "--cathode", "base", "--anode", "top"]);
    assert_ne!(r.code, 0);
    assert!(
        r.stderr
            .contains("but not the two particle ids (compute columns 7 and 8"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_dump_without_radius_takes_it_from_the_materials() {
    // `dump custom … id type xs ys zs` (the columns of LAMMPS' `dump atom`): the radius per
    // type comes from `radius` in the scene's materials, and the result is the full dump's.
    let want = {
        let d = fixture("liggghts_periodic").to_string_lossy().into_owned();
        run(&["process", &d, "--cathode", "base", "--anode", "top"]).rows()
    };
    let tmp = copy_fixture("liggghts_periodic");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let arg = tmp
        .path()
        .join("no_radius_*.liggghts")
        .to_string_lossy()
        .into_owned();
    let r = run(&["process", &arg, "--cathode", "base", "--anode", "top"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("no radius column, and materials.ore (type 2) gives no `radius` (m)"),
        "{}",
        r.stderr
    );
    let with_radius = text
        .replace("types = [1]\n", "types = [1]\nradius = 0.005\n")
        .replace("types = [2]\n", "types = [2]\nradius = 0.006\n");
    std::fs::write(&scene, with_radius).unwrap();
    let r = run(&["process", &arg, "--cathode", "base", "--anode", "top"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let got = r.rows();
    assert_eq!(got.len(), want.len());
    for (a, b) in got.iter().zip(&want) {
        assert_eq!(a["n_contacts"], b["n_contacts"]);
        let (ra, rb) = (num(a, "resistance_ohm"), num(b, "resistance_ohm"));
        assert!((ra - rb).abs() <= 1e-12 * rb, "{ra} vs {rb}");
    }
}

#[test]
fn pair_contacts_from_dump_local_gran_vtk_give_the_text_dumps_network() {
    // `dump local/gran/vtk … pgl` (zlib-compressed XML: a line per contact with the cell
    // arrays id1, id2 and delta) in place of the text `dump local`: the same bits.
    let go = process_base_top;
    let want = go(&fixture("liggghts_periodic"));
    let tmp = copy_fixture("liggghts_periodic");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, text.replace("\"pairs.local\"", "\"pairs_*.vtp\"")).unwrap();
    let got = go(tmp.path());
    assert_eq!(got.len(), 3);
    for (a, b) in got.iter().zip(&want) {
        assert_eq!(a["n_contacts"], b["n_contacts"]);
        assert_eq!(a["resistance_ohm"], b["resistance_ohm"]);
    }
}

#[test]
fn vtk_atoms_are_periodic_where_the_scene_says() {
    // A VTK file carries no boundary flags: `[dump] periodic = ["x", "y"]` gives them. With it
    // the geometric search over the 32-bit positions finds the text dump's contacts; without
    // it the contacts across the periodic faces are missed.
    let tmp = copy_fixture("liggghts_periodic");
    let scene = tmp.path().join("scene.toml");
    let base: String = std::fs::read_to_string(&scene)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("pair_"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scene, &base).unwrap();
    let text = process_base_top(tmp.path());
    let vtk = base.replace("\"atoms_*.liggghts\"", "\"atoms_*.vtp\"");
    std::fs::write(&scene, &vtk).unwrap();
    let open = process_base_top(tmp.path());
    std::fs::write(
        &scene,
        vtk.replace("[dump]\n", "[dump]\nperiodic = [\"x\", \"y\"]\n"),
    )
    .unwrap();
    let wrapped = process_base_top(tmp.path());
    for ((t, o), w) in text.iter().zip(&open).zip(&wrapped) {
        assert_eq!(t["n_contacts"], w["n_contacts"], "{}", t["timestep"]);
        assert!(num(o, "n_contacts") < num(t, "n_contacts") - 20.0);
        let (rt, rw) = (num(t, "resistance_ohm"), num(w, "resistance_ohm"));
        assert!((rt - rw).abs() < 2e-6 * rt, "{rt} vs {rw}");
    }
}

/// The atom frame of `name` in fixture `dir`, and its cell.
fn atoms_and_cell(dir: &std::path::Path, name: &str) -> (rca_dump::AtomFrame, PeriodicCell) {
    let raw = FrameReader::open(&dir.join(name))
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    let atoms = parse_atoms(&raw).unwrap();
    assert_eq!(atoms.box_bounds.flags, ["pp", "pp", "pp"]);
    let (lo, len, tilt) = atoms.box_bounds.cell();
    let cell = PeriodicCell {
        lo,
        len,
        tilt,
        periodic: [true; 3],
    };
    (atoms, cell)
}

/// Contacts that touch only through an image: across a periodic face.
fn across_faces(atoms: &rca_dump::AtomFrame, found: &[rca_contacts::PairContact]) -> usize {
    found
        .iter()
        .filter(|c| {
            let (i, j) = (c.i as usize, c.j as usize);
            let (pi, pj) = (atoms.pos[i], atoms.pos[j]);
            let plain = (0..3).map(|k| (pi[k] - pj[k]).powi(2)).sum::<f64>().sqrt();
            plain >= atoms.radius[i] + atoms.radius[j]
        })
        .count()
}

#[test]
fn triclinic_contacts_and_distances_equal_lammps_pair_list() {
    // fixtures/lammps_triclinic: Debian LAMMPS' own minimum-image distances (compute
    // pair/local dist, `%.17g`) of every touching pair in a cell periodic in x, y and z and
    // tilted by 0.39, 0.20 and 0.30 of an edge, against rca's search of the dumped positions.
    let dir = fixture("lammps_triclinic");
    let text = std::fs::read_to_string(dir.join("pairs.local")).unwrap();
    let mut lines = text.lines();
    let mut frames = 0;
    let mut across = 0;
    while let Some(l) = lines.next() {
        assert_eq!(l, "ITEM: TIMESTEP");
        let step: u64 = lines.next().unwrap().parse().unwrap();
        lines.next();
        let n: usize = lines.next().unwrap().parse().unwrap();
        let mut lammps = std::collections::BTreeMap::new();
        for l in lines.by_ref().skip(5).take(n) {
            let f: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            let (a, b) = (f[0] as u64, f[1] as u64);
            lammps.insert((a.min(b), a.max(b)), f[2]);
        }
        let (atoms, cell) = atoms_and_cell(&dir, &format!("atoms_{step}.lammps"));
        assert!(
            cell.tilt.iter().all(|&t| t > 0.19 * cell.len[0]),
            "{cell:?}"
        );
        let all: Vec<u32> = (0..atoms.ids.len() as u32).collect();
        let found = find_pairs_periodic(&atoms.pos, &atoms.radius, &all, &cell).unwrap();
        let ours: std::collections::BTreeMap<(u64, u64), f64> = found
            .iter()
            .map(|c| {
                let (a, b) = (atoms.ids[c.i as usize], atoms.ids[c.j as usize]);
                let dist = atoms.radius[c.i as usize] + atoms.radius[c.j as usize] - c.delta;
                ((a.min(b), a.max(b)), dist)
            })
            .collect();
        assert_eq!(
            ours.keys().collect::<Vec<_>>(),
            lammps.keys().collect::<Vec<_>>(),
            "{step}: contact sets differ"
        );
        for (k, d) in &ours {
            assert!(
                (d - lammps[k]).abs() <= 1e-16,
                "{step} {k:?}: {d} vs {}",
                lammps[k]
            );
        }
        across += across_faces(&atoms, &found);
        frames += 1;
    }
    assert_eq!(frames, 5);
    assert!(across > 60, "contacts across the periodic faces: {across}");
}

#[test]
fn triclinic_frames_give_the_geometric_network_in_every_frame() {
    // The whole tool on the LAMMPS dumps (a `dump custom` of a tilted cell, with the
    // deformation frames too): every frame is read and solved, none is an error row.
    let dir = fixture("lammps_triclinic").to_string_lossy().into_owned();
    let r = run(&["process", &dir, "--cathode", "base", "--anode", "top"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rows = r.rows();
    assert_eq!(rows.len(), 10);
    for row in &rows {
        assert_ne!(row["status"], "error", "{row:?}");
    }
    let last = rows.iter().find(|r| r["timestep"] == "12000").unwrap();
    assert_eq!(last["n_contacts"], "129");
}

#[test]
fn liggghts_3_8_misses_every_contact_across_a_triclinic_face() {
    // A documented trap (docs/liggghts.md), kept as a test so that a LIGGGHTS that fixes it
    // shows here: in a triclinic box Debian's LIGGGHTS 3.8 loses the atoms that cross a
    // periodic face and lists no contact through one, tilted or not. Its pair list is the part
    // of rca's contacts that lies inside the cell, and its overlaps pass rca's consistency
    // check at the default tolerance.
    let dir = fixture("liggghts_triclinic");
    let (layout, pair_frames) = pair_dump(&dir);
    let mut missed = 0;
    for step in [2000u64, 4000, 6000, 8000] {
        let (atoms, cell) = atoms_and_cell(&dir, &format!("atoms_{step}.liggghts"));
        let all: Vec<u32> = (0..atoms.ids.len() as u32).collect();
        let found = find_pairs_periodic(&atoms.pos, &atoms.radius, &all, &cell).unwrap();
        let raw_pairs = pair_frames.iter().find(|f| f.timestep == step).unwrap();
        let pairs = parse_pairs(raw_pairs, &layout).unwrap();
        let inside: Vec<_> = found
            .iter()
            .filter(|c| across_faces(&atoms, std::slice::from_ref(c)) == 0)
            .copied()
            .collect();
        let (ours, theirs) = id_pair_sets(&atoms, &inside, &pairs);
        assert_eq!(ours, theirs, "{step}");
        missed += found.len() - inside.len();
    }
    assert!(
        missed > 20,
        "contacts across faces that LIGGGHTS left out: {missed}"
    );
    let arg = dir.to_string_lossy().into_owned();
    let r = run(&["process", &arg, "--cathode", "base", "--anode", "top"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.rows().iter().all(|row| row["status"] != "error"));
}
