//! A box periodic in x and y, compressed by `fix deform`: the committed output of a real
//! Debian LIGGGHTS 3.8 run (fixtures/liggghts_periodic, `liggghts_inputs/periodic/run.sh`).

use rca_contacts::{PeriodicAxis, find_pairs_periodic};
use rca_dump::{FrameReader, LocalLayout, LocalSource, parse_atoms, parse_pairs};

use crate::common::*;

#[test]
fn minimum_image_contacts_equal_liggghts_pair_list_in_a_deforming_periodic_box() {
    let dir = fixture("liggghts_periodic");
    let layout = LocalLayout::from_keywords(
        LocalSource::Pair,
        &["pos", "id", "force", "contactArea", "delta"],
    )
    .unwrap();
    let pair_frames: Vec<_> = FrameReader::open(&dir.join("pairs.local"))
        .unwrap()
        .map(Result::unwrap)
        .collect();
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
        let per = [0, 1, 2].map(|k| {
            (k < 2).then_some(PeriodicAxis {
                lo: b[k][0],
                len: b[k][1] - b[k][0],
            })
        });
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
