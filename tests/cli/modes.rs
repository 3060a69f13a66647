//! Several conduction modes in one pass, sweeps, and the optional interface terms.

use std::collections::HashMap;

use crate::common::*;

fn csv(args: &[&str]) -> Vec<HashMap<String, String>> {
    let r = run(args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    r.rows()
}

const PER_MODE: [&str; 12] = [
    "resistance_ohm",
    "resistance_full_ohm",
    "connected",
    "n_cathode",
    "n_anode",
    "n_network",
    "n_deep",
    "current_imbalance",
    "residual",
    "status",
    "solver",
    "error_estimate",
];

#[test]
fn several_modes_in_one_pass_equal_one_run_per_mode() {
    let d = fixture("liggghts_furnace_tiny");
    let d = d.to_str().unwrap();
    let modes = ["electrode:base", "electrode:symmetry", "base:symmetry"];
    let single: Vec<Vec<HashMap<String, String>>> = modes
        .iter()
        .map(|m| csv(&["process", d, "--pair", m, "--quiet"]))
        .collect();
    let mut args = vec!["process", d, "--quiet"];
    for m in &modes {
        args.extend(["--pair", m]);
    }
    let wide = csv(&args);
    args.push("--long");
    let long = csv(&args);
    assert_eq!(wide.len(), 3);
    assert_eq!(long.len(), 3 * modes.len());
    let mut connected = 0;
    for (k, m) in modes.iter().enumerate() {
        for (f, row) in wide.iter().enumerate() {
            let one = &single[k][f];
            for c in [
                "timestep",
                "time_s",
                "n_particles",
                "n_conductive",
                "n_contacts",
            ] {
                assert_eq!(row[c], one[c], "{m} {c}");
                assert_eq!(long[f * modes.len() + k][c], one[c]);
            }
            for c in PER_MODE {
                // Bit-identical: the same contacts and the same solve, only read once.
                assert_eq!(row[&format!("{m}/{c}")], one[c], "{m} frame {f} {c}");
                assert_eq!(long[f * modes.len() + k][c], one[c], "long {m} {c}");
            }
            assert_eq!(long[f * modes.len() + k]["mode"], *m);
            connected += usize::from(one["connected"] == "true");
        }
    }
    assert!(connected >= 5, "the fixture's modes should mostly connect");
    // --cathode/--anode is the first mode when given with --pair.
    let mixed = csv(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--pair",
        "electrode:symmetry",
        "--quiet",
    ]);
    assert_eq!(
        mixed[2]["electrode:base/resistance_ohm"],
        single[0][2]["resistance_ohm"]
    );
    let r = run(&[
        "process",
        d,
        "--pair",
        "electrode:base",
        "--pair",
        "electrode:base",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("given twice"), "{}", r.stderr);
    let r = run(&["process", d, "--pair", "electrode"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("CATHODE:ANODE"), "{}", r.stderr);
}

#[test]
fn conductivity_sweep_scales_as_one_over_sigma() {
    let d = fixture("liggghts_furnace_tiny");
    let d = d.to_str().unwrap();
    let base = csv(&["process", d, "--pair", "electrode:base", "--quiet"]);
    let rows = csv(&[
        "sweep",
        d,
        "--pair",
        "electrode:base",
        "--quiet",
        "--set",
        "reductant.conductivity=2500..10000:7",
        "--set",
        "reductant.youngs_modulus=250e6,400e6,1e9,15e9",
    ]);
    assert_eq!(rows.len(), 3 * 11);
    for (f, b) in base.iter().enumerate() {
        let frame = &rows[f * 11..(f + 1) * 11];
        let r_base = num(b, "resistance_ohm");
        for row in &frame[..7] {
            assert_eq!(row["parameter"], "materials.reductant.conductivity");
            assert_eq!(row["mode"], "electrode:base");
            assert_eq!(row["timestep"], b["timestep"]);
            let sigma = num(row, "value");
            let r = num(row, "resistance_ohm");
            // Only σ changes and the reductant is the one conductor: R σ is constant.
            let scaled = r * sigma / 5000.0;
            assert!(
                (scaled - r_base).abs() / r_base < 1e-12,
                "σ = {sigma}: R = {r}, R σ/σ0 = {scaled} vs {r_base}"
            );
            if sigma == 5000.0 {
                assert_eq!(row["resistance_ohm"], b["resistance_ohm"]);
            }
        }
        let ys: Vec<(f64, f64)> = frame[7..]
            .iter()
            .map(|row| {
                assert_eq!(row["parameter"], "materials.reductant.youngs_modulus");
                (num(row, "value"), num(row, "resistance_ohm"))
            })
            .collect();
        // 400 MPa is the scene's own value; stiffer particles overlap less: R rises with Y.
        assert_eq!(frame[8]["resistance_ohm"], b["resistance_ohm"]);
        for w in ys.windows(2) {
            assert!(w[1].1 > w[0].1, "R(Y) should rise: {ys:?}");
        }
    }
    let r = run(&[
        "sweep",
        d,
        "--pair",
        "electrode:base",
        "--set",
        "reductant.conductivity=-1,2",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("with materials.reductant.conductivity = -1"),
        "{}",
        r.stderr
    );
    let r = run(&[
        "sweep",
        d,
        "--pair",
        "electrode:base",
        "--set",
        "reductant.conductivty=1",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}

#[test]
fn holm_constriction_and_films_add_in_series() {
    use std::f64::consts::PI;
    const R: f64 = 0.01;
    const SIGMA: f64 = 5000.0;
    let (delta, delta_w) = (1e-4, 2e-4);
    // Two spheres stacked between the planes.
    let parts = [
        P {
            id: 1,
            kind: 1,
            pos: [0.0, 0.0, R - delta_w],
            r: R,
        },
        P {
            id: 2,
            kind: 1,
            pos: [0.0, 0.0, 3.0 * R - delta_w - delta],
            r: R,
        },
    ];
    let top = parts[1].pos[2] + R - delta_w;
    let eq14 =
        2.0 * half(1.0 - delta / (2.0 * R), SIGMA, R) + 2.0 * half(1.0 - delta_w / R, SIGMA, R);
    let a_pair = (R / 2.0 * delta).sqrt();
    let a_wall = (R * delta_w).sqrt();
    let holm = 1.0 / (2.0 * SIGMA * a_pair) + 2.0 / (4.0 * SIGMA * a_wall);
    let (rho_pp, rho_w) = (3e-9, 5e-9);
    let film = rho_pp / (PI * a_pair * a_pair) + 2.0 * rho_w / (PI * a_wall * a_wall);
    for (extra, exact) in [
        ("", eq14),
        ("[network]\nconstriction = \"holm\"\n", eq14 + holm),
        (
            "[network]\nconstriction = \"holm\"\n[network.films]\n\"coke:coke\" = 3e-9\n\"coke:bottom\" = 5e-9\n\"coke:top\" = 5e-9\n",
            eq14 + holm + film,
        ),
    ] {
        let dir = scratch(
            &plane_scene(ONE_MATERIAL, 0.0, top, extra),
            &[atoms_frame(0, &parts)],
        );
        let got = num(&process_ok(dir.path(), &[])[0], "resistance_ohm");
        assert!(
            (got - exact).abs() / exact < 1e-12,
            "{extra}: {got} vs {exact}"
        );
    }
    let dir = scratch(
        &plane_scene(
            ONE_MATERIAL,
            0.0,
            top,
            "[network.films]\n\"coke:ore\" = 1e-9\n",
        ),
        &[atoms_frame(0, &parts)],
    );
    let r = run(&[
        "process",
        dir.path().to_str().unwrap(),
        "--cathode",
        "bottom",
        "--anode",
        "top",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("no material or surface named \"ore\""),
        "{}",
        r.stderr
    );
}

#[test]
fn a_sweep_of_surface_geometry_finds_the_contacts_again() {
    // Surfaces by shape only (no wall dump), so that moving the electrode tip moves contacts.
    let dir = copy_fixture("liggghts_furnace_tiny");
    let scene = std::fs::read_to_string(dir.path().join("scene.toml")).unwrap();
    let scene: String = scene
        .lines()
        .filter(|l| !l.starts_with("wall_") && !l.starts_with("mesh ="))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.path().join("scene.toml"), &scene).unwrap();
    let d = dir.path().to_str().unwrap();
    let rows = csv(&[
        "sweep",
        d,
        "--pair",
        "electrode:base",
        "--set",
        "electrode.electrode.tip_z=0.0625,0.03",
        "--quiet",
    ]);
    for (k, tip) in ["0.0625", "0.03"].iter().enumerate() {
        let edited = scene.replace("tip_z = 0.0625", &format!("tip_z = {tip}"));
        let path = dir.path().join(format!("scene_{k}.toml"));
        std::fs::write(&path, edited).unwrap();
        let single = csv(&[
            "process",
            d,
            "--pair",
            "electrode:base",
            "--scene",
            path.to_str().unwrap(),
            "--quiet",
        ]);
        for (f, one) in single.iter().enumerate() {
            let row = &rows[f * 2 + k];
            assert_eq!(row["value"], if k == 0 { "0.0625" } else { "0.03" });
            for c in ["resistance_ohm", "n_cathode", "n_network"] {
                assert_eq!(row[c], one[c], "tip {tip} frame {f} {c}");
            }
        }
    }
    // The lower tip touches more particles: the values really differ.
    assert_ne!(rows[0]["n_cathode"], rows[1]["n_cathode"]);
}
