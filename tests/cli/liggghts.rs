//! The committed output of a real Debian LIGGGHTS 3.8 run (fixtures/README.md).

use rca_contacts::find_pairs;
use rca_dump::{FrameReader, LocalLayout, LocalSource, parse_atoms, parse_pairs};

use crate::common::*;

fn process(dir: &str, extra: &[&str]) -> Run {
    let mut args = vec![
        "process",
        dir,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    r
}

#[test]
fn geometric_contacts_equal_liggghts_pair_list() {
    for (name, atoms_file) in [
        ("liggghts_small", "atoms_50000.liggghts"),
        ("liggghts_tiny", "atoms.liggghts"),
    ] {
        let dir = fixture(name);
        let atoms_raw = FrameReader::open(&dir.join(atoms_file))
            .unwrap()
            .next()
            .unwrap()
            .unwrap();
        let atoms = parse_atoms(&atoms_raw).unwrap();
        let layout = LocalLayout::from_keywords(
            LocalSource::Pair,
            &["pos", "id", "force", "contactArea", "delta"],
        )
        .unwrap();
        let pairs_raw = FrameReader::open(&dir.join("pairs.local"))
            .unwrap()
            .map(Result::unwrap)
            .find(|f| f.timestep == atoms.timestep)
            .unwrap();
        let pairs = parse_pairs(&pairs_raw, &layout).unwrap();
        let all: Vec<u32> = (0..atoms.ids.len() as u32).collect();
        let found = find_pairs(&atoms.pos, &atoms.radius, &all);
        let (ours, theirs) = id_pair_sets(&atoms, &found, &pairs);
        assert!(theirs.len() > 300, "{name}: {}", theirs.len());
        assert_eq!(
            ours, theirs,
            "{name}: geometric and LIGGGHTS contact sets differ"
        );
        // And the overlaps agree with LIGGGHTS' own delta.
        let delta = pairs.delta.as_ref().unwrap();
        for c in &found {
            let (a, b) = (atoms.ids[c.i as usize], atoms.ids[c.j as usize]);
            let k = (0..pairs.id_i.len())
                .find(|&k| {
                    (pairs.id_i[k], pairs.id_j[k]) == (a, b)
                        || (pairs.id_i[k], pairs.id_j[k]) == (b, a)
                })
                .unwrap();
            assert!(
                (c.delta - delta[k]).abs() < 1e-15,
                "{name}: {a}-{b}: {} vs {}",
                c.delta,
                delta[k]
            );
        }
    }
}

#[test]
fn resistance_from_either_contact_source_agrees() {
    for name in ["liggghts_small", "liggghts_tiny"] {
        let with_dump = process(fixture(name).to_str().unwrap(), &[]).rows();
        let dir = copy_fixture(name);
        let scene = std::fs::read_to_string(dir.path().join("scene.toml")).unwrap();
        let geometric: String = scene
            .lines()
            .filter(|l| !l.starts_with("pair_"))
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(dir.path().join("scene.toml"), geometric).unwrap();
        let from_positions = process(dir.path().to_str().unwrap(), &[]).rows();
        assert_eq!(with_dump.len(), from_positions.len());
        assert!(!with_dump.is_empty());
        for (a, b) in with_dump.iter().zip(&from_positions) {
            assert_eq!(a["connected"], "true", "{name}");
            let (ra, rb) = (num(a, "resistance_ohm"), num(b, "resistance_ohm"));
            assert!(
                (ra - rb).abs() / ra < 1e-12,
                "{name}: pair dump {ra} vs positions {rb}"
            );
            assert_eq!(a["n_contacts"], b["n_contacts"]);
            assert!(num(a, "current_imbalance") < 1e-9);
            assert!(num(a, "n_cathode") > 0.0 && num(a, "n_anode") > 0.0);
        }
    }
}

#[test]
fn gzip_and_thread_count_give_identical_bytes() {
    let reference = process(
        fixture("liggghts_small").to_str().unwrap(),
        &["--threads", "1"],
    )
    .stdout;
    let two = process(
        fixture("liggghts_small").to_str().unwrap(),
        &["--threads", "2"],
    )
    .stdout;
    assert_eq!(reference, two);
    let dir = copy_fixture("liggghts_small");
    for f in [
        "atoms_50000.liggghts",
        "atoms_50500.liggghts",
        "atoms_51000.liggghts",
        "pairs.local",
        "walls.local",
    ] {
        let p = dir.path().join(f);
        let data = std::fs::read(&p).unwrap();
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        std::io::Write::write_all(&mut enc, &data).unwrap();
        std::fs::write(dir.path().join(format!("{f}.gz")), enc.finish().unwrap()).unwrap();
        std::fs::remove_file(p).unwrap();
    }
    // The scene's globs, written for the plain files, find the gzipped ones as well.
    let unchanged = process(dir.path().to_str().unwrap(), &["--threads", "2"]).stdout;
    assert_eq!(reference, unchanged);
    // A frame there both plain and gzipped is read once.
    std::fs::copy(
        fixture("liggghts_small").join("atoms_50500.liggghts"),
        dir.path().join("atoms_50500.liggghts"),
    )
    .unwrap();
    assert_eq!(
        reference,
        process(dir.path().to_str().unwrap(), &["--threads", "2"]).stdout
    );
    // Once, not twice with one copy left out (which gives the same rows, with a warning).
    let d = dir.path().to_str().unwrap();
    let loud = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(loud.code, 0, "{}", loud.stderr);
    assert!(!loud.stderr.contains("left out"), "{}", loud.stderr);
    std::fs::remove_file(dir.path().join("atoms_50500.liggghts")).unwrap();
    let scene = std::fs::read_to_string(dir.path().join("scene.toml"))
        .unwrap()
        .replace("\"atoms_*.liggghts\"", "\"atoms_*.liggghts.gz\"")
        .replace("\"pairs.local\"", "\"pairs.local.gz\"")
        .replace("\"walls.local\"", "\"walls.local.gz\"");
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    let gz = process(dir.path().to_str().unwrap(), &["--threads", "2"]).stdout;
    assert_eq!(reference, gz);
    assert_eq!(reference.lines().count(), 4);
}

#[test]
fn dumps_given_as_file_or_glob_and_output_file() {
    let dir = fixture("liggghts_small");
    let all = process(dir.to_str().unwrap(), &[]).stdout;
    let glob = format!("{}/atoms_5*.liggghts", dir.display());
    assert_eq!(process(&glob, &[]).stdout, all);
    let one = process(dir.join("atoms_50500.liggghts").to_str().unwrap(), &[]).rows();
    assert_eq!(one.len(), 1);
    assert_eq!(one[0]["timestep"], "50500");
    let out = tempfile::tempdir().unwrap();
    let csv = out.path().join("r.csv");
    let r = process(
        dir.to_str().unwrap(),
        &["-o", csv.to_str().unwrap(), "--timings"],
    );
    assert!(r.stdout.is_empty());
    let rows = parse_csv(&std::fs::read_to_string(&csv).unwrap());
    assert_eq!(rows.len(), 3);
    assert!(num(&rows[0], "solve_s") >= 0.0 && num(&rows[0], "parse_s") > 0.0);
}

#[test]
fn furnace_fixture_both_conduction_modes() {
    // fixtures/liggghts_furnace_tiny: three frames of the consuming tiny furnace case
    // (liggghts_inputs/run_tiny.sh), scale 1/12.
    let dir = fixture("liggghts_furnace_tiny");
    let d = dir.to_str().unwrap();
    let base = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
    ]);
    assert_eq!(base.code, 0, "{}", base.stderr);
    let rows = base.rows();
    assert_eq!(
        rows.iter()
            .map(|r| r["time_s"].as_str())
            .collect::<Vec<_>>(),
        ["14.0", "15.0", "16.0"]
    );
    for r in &rows {
        assert_eq!(r["connected"], "true");
        let (model, full) = (num(r, "resistance_ohm"), num(r, "resistance_full_ohm"));
        // electrode:base = two half-electrode sectors in parallel, two electrodes in series,
        // scale 12: full = model · 2 / (2 · 12).
        assert!((full - model / 12.0).abs() <= 1e-15 * full);
        assert!(num(r, "current_imbalance") < 1e-12);
        assert!(num(r, "n_cathode") > 0.0 && num(r, "n_anode") > 0.0);
    }
    let sym = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "symmetry",
        "--quiet",
    ]);
    assert_eq!(sym.code, 0, "{}", sym.stderr);
    let sym_rows = sym.rows();
    let connected: Vec<_> = sym_rows
        .iter()
        .filter(|r| r["connected"] == "true")
        .collect();
    // The committed frames: the first is open, the other two connected.
    assert_eq!(connected.len(), 2, "{sym_rows:?}");
    for r in connected {
        let (model, full) = (num(r, "resistance_ohm"), num(r, "resistance_full_ohm"));
        assert!((full - model * 2.0 / 12.0).abs() <= 1e-15 * full);
    }
}

#[test]
fn same_bytes_for_any_thread_count_and_file_layout() {
    let dir = fixture("liggghts_small");
    let reference = process(dir.to_str().unwrap(), &["--threads", "1"]).stdout;
    for t in ["2", "8"] {
        assert_eq!(
            process(dir.to_str().unwrap(), &["--threads", t]).stdout,
            reference,
            "--threads {t}"
        );
    }
    // The same frames concatenated into one multi-frame file.
    let copy = copy_fixture("liggghts_small");
    let mut all = String::new();
    for f in [
        "atoms_50000.liggghts",
        "atoms_50500.liggghts",
        "atoms_51000.liggghts",
    ] {
        let p = copy.path().join(f);
        all.push_str(&std::fs::read_to_string(&p).unwrap());
        std::fs::remove_file(p).unwrap();
    }
    std::fs::write(copy.path().join("atoms_all.liggghts"), all).unwrap();
    let scene = std::fs::read_to_string(copy.path().join("scene.toml"))
        .unwrap()
        .replace("\"atoms_*.liggghts\"", "\"atoms_all.liggghts\"");
    std::fs::write(copy.path().join("scene.toml"), scene).unwrap();
    assert_eq!(
        process(copy.path().to_str().unwrap(), &["--threads", "2"]).stdout,
        reference
    );
}

/// The frames of a LIGGGHTS text dump, as text, in file order.
fn frames_of(text: &str) -> Vec<&str> {
    let mut starts: Vec<usize> = text.match_indices("ITEM: TIMESTEP").map(|m| m.0).collect();
    starts.push(text.len());
    starts.windows(2).map(|w| &text[w[0]..w[1]]).collect()
}

#[test]
fn a_restarted_run_is_read_from_its_restart_on() {
    // fixtures/liggghts_restart: frames 50000..51500, then a run restarted from 51000 appended
    // 51000..52000 to the same files (dump_modify append yes); run2/ holds its frames alone.
    // rca reads 50000 and 50500 of the first run and 51000..52000 of the restarted one:
    // those rows are byte for byte the rows of run2/ (granular restarts are not exact, so
    // 51500 of the first run differs in its digits from 51500 of the second).
    let d = fixture("liggghts_restart");
    let all = run(&[
        "process",
        d.to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ]);
    assert_eq!(all.code, 0, "{}", all.stderr);
    let run2 = process(d.join("run2").to_str().unwrap(), &[]);
    let lines: Vec<&str> = all.stdout.lines().collect();
    let steps: Vec<&str> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(steps, ["50000", "50500", "51000", "51500", "52000"]);
    assert_eq!(lines[3..], run2.stdout.lines().collect::<Vec<_>>()[1..]);
    for file in ["atoms.liggghts", "pairs.local", "walls.local"] {
        assert!(
            all.stderr.contains(&format!(
                "{file}: 2 frames at timesteps 51000..=51500 (from line"
            )) && all
                .stderr
                .contains("left out: the timesteps restart at line"),
            "{}",
            all.stderr
        );
    }
    // The same run as a restarted run dumping to files of its own, the first run's last frame
    // cut short by the crash: the later file supersedes from its first timestep on, and the
    // cut frame is never read.
    let tmp = tempfile::tempdir().unwrap();
    let mut scene = std::fs::read_to_string(d.join("scene.toml")).unwrap();
    for (file, stem, ext) in [
        ("atoms.liggghts", "atoms", "liggghts"),
        ("pairs.local", "pairs", "local"),
        ("walls.local", "walls", "local"),
    ] {
        let text = std::fs::read_to_string(d.join(file)).unwrap();
        let frames = frames_of(&text);
        assert_eq!(frames.len(), 7, "{file}");
        let last = frames[3];
        let first_run = format!("{}{}", frames[..3].concat(), &last[..last.len() / 2]);
        std::fs::write(tmp.path().join(format!("{stem}_1.{ext}")), first_run).unwrap();
        std::fs::write(
            tmp.path().join(format!("{stem}_2.{ext}")),
            frames[4..].concat(),
        )
        .unwrap();
        scene = scene.replace(&format!("\"{file}\""), &format!("\"{stem}_*.{ext}\""));
    }
    std::fs::write(tmp.path().join("scene.toml"), scene).unwrap();
    for stl in ["floor.stl", "electrode.stl"] {
        std::fs::copy(d.join(stl), tmp.path().join(stl)).unwrap();
    }
    let split = run(&[
        "process",
        tmp.path().to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ]);
    assert_eq!(split.code, 0, "{}", split.stderr);
    assert_eq!(split.stdout, all.stdout);
    assert!(
        split.stderr.contains(
            "atoms_1.liggghts: 2 frames at timesteps 51000..=51500 (from line 419) left out: "
        ) && split
            .stderr
            .contains("atoms_2.liggghts starts at timestep 51000 and is read instead"),
        "{}",
        split.stderr
    );
}
