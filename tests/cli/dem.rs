//! The native DEM reference end to end: `rca furnace` → `rca dem` → `rca process`, and the
//! determinism contract (same seed, any thread count, same bytes).

use crate::common::*;

#[test]
fn dem_output_is_read_by_process_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let gen_dir = dir.path().join("gen");
    let g = gen_dir.to_str().unwrap();
    let r = run(&[
        "furnace",
        "--case",
        "base",
        "--scale",
        "12",
        "--diameter-factor",
        "1.5",
        "--out",
        g,
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("dem{threads}"));
        let o = out.to_str().unwrap();
        let r = run(&[
            "dem",
            g,
            "--out",
            o,
            "--time",
            "1.5",
            "--prefill",
            "0.5",
            "--dump-every",
            "0.5",
            "--threads",
            threads,
            "--quiet",
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        outputs.push(out);
    }
    // A second run into the same folder would mix its dumps with the first's: refused, naming
    // a file, unless told to overwrite; a GEN that `rca furnace` did not write is named too.
    let o = outputs[0].to_str().unwrap();
    let again = [
        "dem",
        g,
        "--out",
        o,
        "--time",
        "0.01",
        "--prefill",
        "0.0",
        "--quiet",
    ];
    let r = run(&again);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("holds another run's files") && r.stderr.contains("atoms_"),
        "{}",
        r.stderr
    );
    let r = run(&[
        "dem",
        o,
        "--out",
        dir.path().join("x").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        r.stderr.contains("no case.toml") && r.stderr.contains("rca furnace"),
        "{}",
        r.stderr
    );
    // Byte-identical dumps for 1 and 2 threads.
    let mut names: Vec<_> = std::fs::read_dir(&outputs[0])
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    let dumps: Vec<_> = names
        .iter()
        .filter(|n| n.to_string_lossy().contains('_'))
        .collect();
    assert!(dumps.len() >= 9, "{names:?}");
    for n in &dumps {
        let a = std::fs::read(outputs[0].join(n)).unwrap();
        let b = std::fs::read(outputs[1].join(n)).unwrap();
        assert!(
            a == b,
            "{} differs between 1 and 2 threads",
            n.to_string_lossy()
        );
    }
    // rca process reads the DEM's dumps with no change.
    let o = outputs[0].to_str().unwrap();
    let p = run(&[
        "process",
        o,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
    ]);
    assert_eq!(p.code, 0, "{}", p.stderr);
    let rows = p.rows();
    assert!(rows.len() >= 3);
    let last = rows.last().unwrap();
    assert!(num(last, "n_particles") > 300.0, "{last:?}");
    assert!(num(last, "n_contacts") > 100.0, "{last:?}");
    assert!(num(last, "n_anode") > 0.0, "{last:?}");
}
