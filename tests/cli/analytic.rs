//! Analytic oracles: chains, a simple-cubic block, the modulus correction, and the defined
//! results of degenerate frames.

use crate::common::*;

const R: f64 = 0.01;
const SIGMA: f64 = 5000.0;

/// A vertical chain of `n` spheres of radius R, neighbours overlapping by `delta`, the end
/// spheres overlapping the planes by `delta_w`. Returns the particles and the top plane z.
fn chain(
    n: usize,
    delta: f64,
    delta_w: f64,
    x: f64,
    y: f64,
    first_id: u64,
    kinds: &dyn Fn(usize) -> u32,
) -> (Vec<P>, f64) {
    let z0 = R - delta_w;
    let step = 2.0 * R - delta;
    let parts: Vec<P> = (0..n)
        .map(|k| P {
            id: first_id + k as u64,
            kind: kinds(k),
            pos: [x, y, z0 + k as f64 * step],
            r: R,
        })
        .collect();
    let top = parts[n - 1].pos[2] + R - delta_w;
    (parts, top)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn straight_chain_between_two_planes() {
    for n in [2usize, 7, 200] {
        let (delta, delta_w) = (1e-4, 2e-4);
        let (parts, top) = chain(n, delta, delta_w, 0.0, 0.0, 1, &|_| 1);
        let dir = scratch(
            &plane_scene(ONE_MATERIAL, 0.0, top, ""),
            &[atoms_frame(0, &parts)],
        );
        let rows = process_ok(dir.path(), &[]);
        assert_eq!(rows.len(), 1);
        let pair = 2.0 * half(1.0 - delta / (2.0 * R), SIGMA, R);
        let wall = half(1.0 - delta_w / R, SIGMA, R);
        let exact = (n - 1) as f64 * pair + 2.0 * wall;
        let got = num(&rows[0], "resistance_ohm");
        assert!(
            rel(got, exact) < 1e-12,
            "n = {n}: {got} vs {exact}, rel {:e}",
            rel(got, exact)
        );
        assert_eq!(rows[0]["connected"], "true");
        assert_eq!(num(&rows[0], "n_contacts") as usize, n - 1);
        // A chain reduces exactly to one resistor: nothing is left for the solver.
        assert_eq!(num(&rows[0], "n_network") as usize, 0);
        assert!(num(&rows[0], "current_imbalance") < 1e-12);
        // The same chain with ideal electrode contacts loses the two wall terms.
        let dir = scratch(
            &plane_scene(
                ONE_MATERIAL,
                0.0,
                top,
                "[network]\nelectrode_contact = \"ideal\"\n",
            ),
            &[atoms_frame(0, &parts)],
        );
        let got = num(&process_ok(dir.path(), &[])[0], "resistance_ohm");
        let exact = (n - 1) as f64 * pair;
        assert!(
            rel(got, exact) < 1e-12 || (n == 1 && got == 0.0),
            "ideal n = {n}: {got} vs {exact}"
        );
    }
}

#[test]
fn simple_cubic_block_is_columns_in_parallel() {
    let (nx, ny, nz) = (4usize, 3usize, 6usize);
    let (delta, delta_w) = (2e-4, 1e-4);
    let step = 2.0 * R - delta;
    let mut parts = Vec::new();
    let mut top = 0.0;
    for i in 0..nx {
        for j in 0..ny {
            let (col, t) = chain(
                nz,
                delta,
                delta_w,
                i as f64 * step,
                j as f64 * step,
                1 + parts.len() as u64,
                &|_| 1,
            );
            top = t;
            parts.extend(col);
        }
    }
    let dir = scratch(
        &plane_scene(
            ONE_MATERIAL,
            0.0,
            top,
            "[report]\nlength_scale = 5.0\nparallel = 2\nseries = 2\n",
        ),
        &[atoms_frame(10, &parts)],
    );
    let row = &process_ok(dir.path(), &[])[0];
    let pair = 2.0 * half(1.0 - delta / (2.0 * R), SIGMA, R);
    let wall = half(1.0 - delta_w / R, SIGMA, R);
    let exact = ((nz - 1) as f64 * pair + 2.0 * wall) / (nx * ny) as f64;
    let got = num(row, "resistance_ohm");
    assert!(rel(got, exact) < 1e-12, "{got} vs {exact}");
    // Lateral contacts exist (and carry no current by symmetry).
    let lateral = nz * ((nx - 1) * ny + nx * (ny - 1));
    assert_eq!(
        num(row, "n_contacts") as usize,
        lateral + nx * ny * (nz - 1)
    );
    assert!(rel(num(row, "resistance_full_ohm"), got * 2.0 / (2.0 * 5.0)) < 1e-15);
    assert!(rel(num(row, "time_s"), 10.0 * 1e-5) < 1e-15);
}

fn compliance(y: f64, nu: f64) -> f64 {
    (1.0 - nu * nu) / y
}

#[test]
fn modulus_correction_uses_the_pairwise_effective_modulus() {
    // Alternating materials a (real 400 MPa, ν 0.25, σ 5000) and b (real 40 MPa, ν 0.3,
    // σ 2000); the DEM used 5 MPa, ν 0.25 for everything, walls included.
    let materials = "[simulation]\nyoungs_modulus = 5e6\npoisson_ratio = 0.25\n\n[materials.a]\ntypes = [1]\nconductivity = 5000.0\nyoungs_modulus = 400e6\n\n[materials.b]\ntypes = [2]\nconductivity = 2000.0\nyoungs_modulus = 40e6\npoisson_ratio = 0.3\n";
    let n = 6;
    let (delta, delta_w) = (4e-4, 3e-4);
    let (parts, top) = chain(n, delta, delta_w, 0.0, 0.0, 1, &|k| {
        if k % 2 == 0 { 1 } else { 2 }
    });
    let dir = scratch(
        &plane_scene(materials, 0.0, top, ""),
        &[atoms_frame(0, &parts)],
    );
    let got = num(&process_ok(dir.path(), &[])[0], "resistance_ohm");

    let sim = compliance(5e6, 0.25);
    let (ca, cb) = (compliance(400e6, 0.25), compliance(40e6, 0.3));
    // (Y*_sim / Y*_true)^(2/3) = ((c_i + c_j)_true / (c_i + c_j)_sim)^(2/3).
    let f_ab = ((ca + cb) / (2.0 * sim)).powf(2.0 / 3.0);
    let d_true = delta * f_ab;
    let x = 1.0 - d_true / (2.0 * R);
    let pair = half(x, 5000.0, R) + half(x, 2000.0, R);
    let f_wall = |c: f64| ((c + sim) / (2.0 * sim)).powf(2.0 / 3.0);
    let wall_a = half(1.0 - delta_w * f_wall(ca) / R, 5000.0, R);
    let wall_b = half(1.0 - delta_w * f_wall(cb) / R, 2000.0, R);
    let exact = (n - 1) as f64 * pair + wall_a + wall_b;
    assert!(rel(got, exact) < 1e-12, "{got} vs {exact}");
    // The base-case factor of docs/model.md §2, for the record.
    assert!(
        (((2.0 * compliance(400e6, 0.25)) / (2.0 * sim)).powf(2.0 / 3.0) - 0.0539).abs() < 5e-5
    );
}

#[test]
fn degenerate_frames_have_defined_results() {
    let (delta, delta_w) = (1e-4, 2e-4);
    let (chain5, top) = chain(5, delta, delta_w, 0.0, 0.0, 1, &|_| 1);
    let pair = 2.0 * half(1.0 - delta / (2.0 * R), SIGMA, R);
    let wall = half(1.0 - delta_w / R, SIGMA, R);
    let exact = 4.0 * pair + 2.0 * wall;
    // A floating cluster far away and a dangling branch change nothing.
    let mut with_extra = chain5.clone();
    with_extra.push(P {
        id: 100,
        kind: 1,
        pos: [0.5, 0.5, 0.02],
        r: R,
    });
    with_extra.push(P {
        id: 101,
        kind: 1,
        pos: [0.5, 0.5 + 2.0 * R - delta, 0.02],
        r: R,
    });
    with_extra.push(P {
        id: 102,
        kind: 1,
        pos: [2.0 * R - delta, 0.0, chain5[2].pos[2]],
        r: R,
    });
    // No conductive particle: the same chain, all insulating.
    let insulators: Vec<P> = chain5.iter().map(|p| P { kind: 2, ..*p }).collect();
    // Not touching the top electrode.
    let short_chain: Vec<P> = chain5[..4].to_vec();
    // One particle touching both planes.
    let lone = vec![P {
        id: 7,
        kind: 1,
        pos: [0.0, 0.0, R - delta_w],
        r: R,
    }];
    let lone_top = 2.0 * (R - delta_w);
    let materials =
        "[materials.coke]\ntypes = [1]\nconductivity = 5000.0\n[materials.ore]\ntypes = [2]\n";
    let frames = vec![
        atoms_frame(0, &with_extra),
        atoms_frame(1, &insulators),
        atoms_frame(2, &short_chain),
        atoms_frame(3, &[]),
    ];
    let dir = scratch(&plane_scene(materials, 0.0, top, ""), &frames);
    let rows = process_ok(dir.path(), &[]);
    assert_eq!(rows.len(), 4);
    assert!(rel(num(&rows[0], "resistance_ohm"), exact) < 1e-12);
    // The floating pair and the dangling particle are dropped and the chain reduced to one
    // resistor: nothing is left for the solver.
    assert_eq!(num(&rows[0], "n_network"), 0.0);
    assert_eq!(num(&rows[0], "n_contacts"), 6.0);
    for (k, n_particles, n_conductive) in [(1, 5.0, 0.0), (2, 4.0, 4.0), (3, 0.0, 0.0)] {
        let r = &rows[k];
        assert_eq!(r["resistance_ohm"], "inf", "frame {k}");
        assert_eq!(r["resistance_full_ohm"], "inf");
        assert_eq!(r["connected"], "false");
        assert_eq!(r["current_imbalance"], "");
        assert_eq!(num(r, "n_particles"), n_particles);
        assert_eq!(num(r, "n_conductive"), n_conductive);
        assert_eq!(num(r, "n_network"), 0.0);
    }
    // A particle touching both electrodes: two wall terms in series, or a short if ideal.
    let dir = scratch(
        &plane_scene(materials, 0.0, lone_top, ""),
        &[atoms_frame(0, &lone)],
    );
    let row = &process_ok(dir.path(), &[])[0];
    assert!(rel(num(row, "resistance_ohm"), 2.0 * wall) < 1e-13);
    assert_eq!((num(row, "n_cathode"), num(row, "n_anode")), (1.0, 1.0));
    let dir = scratch(
        &plane_scene(
            materials,
            0.0,
            lone_top,
            "[network]\nelectrode_contact = \"ideal\"\n",
        ),
        &[atoms_frame(0, &lone)],
    );
    let row = &process_ok(dir.path(), &[])[0];
    assert_eq!(row["resistance_ohm"], "0.0");
    assert_eq!(row["connected"], "true");
}

#[test]
fn deep_wall_overlap_policy() {
    // A sphere whose centre is behind the bottom plane: clamped to an ideal contact and
    // counted, or rejected with the particle named.
    let parts = vec![
        P {
            id: 1,
            kind: 1,
            pos: [0.0, 0.0, -0.001],
            r: R,
        },
        P {
            id: 2,
            kind: 1,
            pos: [0.0, 0.0, -0.001 + 2.0 * R - 1e-4],
            r: R,
        },
    ];
    let top = parts[1].pos[2] + R - 1e-4;
    let dir = scratch(
        &plane_scene(ONE_MATERIAL, 0.0, top, ""),
        &[atoms_frame(0, &parts)],
    );
    let row = &process_ok(dir.path(), &[])[0];
    let exact = 2.0 * half(1.0 - 1e-4 / (2.0 * R), SIGMA, R) + half(1.0 - 1e-4 / R, SIGMA, R);
    assert!(rel(num(row, "resistance_ohm"), exact) < 1e-12);
    assert_eq!(num(row, "n_deep"), 1.0);
    let dir = scratch(
        &plane_scene(
            ONE_MATERIAL,
            0.0,
            top,
            "[network]\ndeep_overlap = \"reject\"\n",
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
    // The frame fails on its own: an `error` row, the reason on stderr, exit code 1.
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("timestep 0: particle 1 against surface \"bottom\": deep overlap"),
        "{}",
        r.stderr
    );
    let rows = r.rows();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["status"], "error");
    assert_eq!(rows[0]["resistance_ohm"], "");
    assert_eq!(rows[0]["time_s"], "0.0");
}

#[test]
fn solver_choice_and_rows_that_miss_the_tolerance() {
    let dir = fixture("liggghts_small");
    let d = dir.to_str().unwrap();
    let chol = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
        "--solver",
        "cholesky",
    ])
    .rows();
    let cg = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
        "--solver",
        "cg",
    ])
    .rows();
    for (a, b) in chol.iter().zip(&cg) {
        assert_eq!(
            (a["status"].as_str(), a["solver"].as_str()),
            ("ok", "cholesky")
        );
        assert_eq!((b["status"].as_str(), b["solver"].as_str()), ("ok", "cg"));
        let (ra, rb) = (num(a, "resistance_ohm"), num(b, "resistance_ohm"));
        let est = num(b, "error_estimate");
        assert!(est <= 1e-9);
        assert!(
            ((ra - rb) / ra).abs() <= est + 4.0 * f64::EPSILON,
            "CG off by more than its estimate"
        );
        assert!(num(a, "error_estimate") < 1e-15);
    }
    // A tolerance CG cannot reach: the row says so and carries no resistance.
    let strict = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
        "--solver",
        "cg",
        "--tolerance",
        "1e-17",
    ]);
    assert_eq!(strict.code, 0);
    for r in strict.rows() {
        assert_eq!(r["status"], "inaccurate");
        assert_eq!(r["resistance_ohm"], "");
        assert_eq!(r["resistance_full_ohm"], "");
        assert_eq!(r["connected"], "true");
        assert!(num(&r, "error_estimate") > 1e-17);
    }
}

#[test]
fn time_column_is_empty_without_a_step_length() {
    let (parts, top) = chain(3, 1e-4, 2e-4, 0.0, 0.0, 1, &|_| 1);
    let scene = plane_scene(ONE_MATERIAL, 0.0, top, "").replace("dt = 1e-5\n", "");
    let dir = scratch(&scene, &[atoms_frame(500, &parts)]);
    let row = &process_ok(dir.path(), &[])[0];
    assert_eq!(row["timestep"], "500");
    assert_eq!(row["time_s"], "");
    assert_eq!(row["status"], "ok");
}
