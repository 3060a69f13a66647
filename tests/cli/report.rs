//! The user-facing commands end to end on the fixtures: summary against a hand computation,
//! plot files, check, inspect, completions, help.

use crate::common::*;

#[test]
fn summary_of_a_process_run_matches_a_hand_computation() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("r.csv");
    let r = run(&[
        "process",
        fixture("liggghts_furnace_tiny").to_str().unwrap(),
        "--pair",
        "electrode:base",
        "--pair",
        "electrode:symmetry",
        "-o",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rows = parse_csv(&std::fs::read_to_string(&csv).unwrap());
    // Window 15..16 s: the last two frames.
    let vals: Vec<f64> = rows[1..]
        .iter()
        .map(|r| num(r, "electrode:base/resistance_full_ohm"))
        .collect();
    let mean = (vals[0] + vals[1]) / 2.0;
    let sd = (vals[0] - vals[1]).abs() / 2f64.sqrt();
    let s = run(&[
        "summary",
        csv.to_str().unwrap(),
        "--from",
        "15",
        "--to",
        "16",
    ]);
    assert_eq!(s.code, 0, "{}", s.stderr);
    let stats = s.rows();
    let row = stats
        .iter()
        .find(|r| r["mode"] == "electrode:base" && r["column"] == "resistance_full_ohm")
        .unwrap();
    assert_eq!(row["n"], "2");
    assert!(
        (num(row, "mean") - mean).abs() <= 1e-15 * mean,
        "{row:?} vs {mean}"
    );
    assert!((num(row, "sd") - sd).abs() <= 1e-14 * sd, "{row:?} vs {sd}");
    assert_eq!(num(row, "min"), vals[0].min(vals[1]));
    // The open frame of electrode:symmetry (14 s) is outside this window; over all frames it
    // is counted as excluded, not averaged.
    let all = run(&["summary", csv.to_str().unwrap()]).rows();
    let sym = all
        .iter()
        .find(|r| r["mode"] == "electrode:symmetry" && r["column"] == "resistance_ohm")
        .unwrap();
    assert_eq!((sym["n"].as_str(), sym["n_excluded"].as_str()), ("2", "1"));
    let e = run(&["summary", csv.to_str().unwrap(), "--from", "100"]);
    assert_eq!(e.code, 2);
    // --column picks the columns, in the asked order, and the same rows as without it.
    let picked = run(&[
        "summary",
        csv.to_str().unwrap(),
        "--column",
        "n_particles",
        "--column",
        "resistance_full_ohm",
    ]);
    assert_eq!(picked.code, 0, "{}", picked.stderr);
    let picked = picked.rows();
    let cols: Vec<(&str, &str)> = picked
        .iter()
        .map(|r| (r["mode"].as_str(), r["column"].as_str()))
        .collect();
    assert_eq!(
        cols[..4],
        [
            ("electrode:base", "n_particles"),
            ("electrode:base", "resistance_full_ohm"),
            ("electrode:base", "conductance_full_S"),
            (
                "electrode:base",
                "resistance_full_from_mean_conductance_ohm"
            ),
        ]
    );
    assert_eq!(cols.len(), 8, "{cols:?}");
    for r in &picked {
        assert!(all.contains(r), "{r:?} is not a row of the full summary");
    }
    let e = run(&["summary", csv.to_str().unwrap(), "--column", "resistance"]);
    assert_eq!(e.code, 2);
    assert!(
        e.stderr.contains("no column \"resistance\"") && e.stderr.contains("resistance_full_ohm"),
        "{}",
        e.stderr
    );
}

#[test]
fn plot_writes_png_and_svg() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("s.csv");
    let r = run(&[
        "sweep",
        fixture("liggghts_furnace_tiny").to_str().unwrap(),
        "--pair",
        "electrode:base",
        "--set",
        "reductant.conductivity=2500..10000:4",
        "-o",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let png = tmp.path().join("s.png");
    let p = run(&["plot", csv.to_str().unwrap(), "-o", png.to_str().unwrap()]);
    assert_eq!(p.code, 0, "{}", p.stderr);
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000);
    let t = tmp.path().join("t.csv");
    let r = run(&[
        "process",
        fixture("liggghts_furnace_tiny").to_str().unwrap(),
        "--pair",
        "electrode:base",
        "-o",
        t.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0);
    let svg = tmp.path().join("t.svg");
    let p = run(&["plot", t.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
    assert_eq!(p.code, 0, "{}", p.stderr);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("<svg") && text.contains("time (s)"),
        "{}",
        &text[..200.min(text.len())]
    );
}

#[test]
fn check_inspect_completions_and_help() {
    let d = fixture("liggghts_furnace_tiny");
    let r = run(&["check", d.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for want in [
        "first frame: timestep 87500",
        "material reductant    types [1]: 356 particles (σ = 5000 S/m)",
        "material ore          types [2]: 609 particles (insulator)",
        "surface electrode        touched by 8 conductive particles",
        "mode electrode:base: connects: 43 unknowns, R = 0.0411386403926965 Ω",
        "mode electrode:symmetry: does NOT connect (open circuit)",
    ] {
        assert!(r.stdout.contains(want), "missing {want:?} in\n{}", r.stdout);
    }
    let f = fixture("liggghts_small").join("pairs.local");
    let r = run(&["inspect", f.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout
            .contains("local dump (contacts), 3 frame(s), timesteps 50000..51000"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("rows per frame: 1771"), "{}", r.stdout);
    let r = run(&["completions", "bash"]);
    assert_eq!(r.code, 0);
    assert!(r.stdout.contains("rca") && r.stdout.contains("--cathode"));
    for cmd in [
        "process", "sweep", "summary", "plot", "check", "inspect", "furnace", "dem",
    ] {
        let h = run(&[cmd, "--help"]);
        assert_eq!(h.code, 0, "{cmd}");
        if !["furnace", "dem"].contains(&cmd) {
            assert!(h.stdout.contains("Example"), "{cmd} --help has no example");
        }
    }
    assert!(run(&["--help"]).stdout.contains("Exit codes"));
    // A sweep's CSV is always long: its help offers no --long that would do nothing.
    assert!(!run(&["sweep", "--help"]).stdout.contains("--long"));
    assert!(run(&["process", "--help"]).stdout.contains("--long"));
}
