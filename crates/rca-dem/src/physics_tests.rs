//! Physics checks of the contact law, walls and integrator against analytic results, the
//! consumption statistics, and determinism across thread counts. Numbers are printed with
//! `cargo test -- --nocapture` (docs/dem.md quotes them).

use std::f64::consts::PI;

use crate::consume::Consumer;
use crate::contact::{ContactTable, hertz_contact_time};
use crate::engine::Engine;
use crate::vec3::{V3, ZERO, dot, norm, sub};
use crate::walls::{Shape, Wall};
use rca_model::consumption::ConsumptionLaw;
use rca_scene::{Geometry, PlaneGeom};

const E: f64 = 5e6;
const NU: f64 = 0.25;
const R: f64 = 0.01;
const RHO: f64 = 2500.0;

fn mass(r: f64) -> f64 {
    RHO * 4.0 / 3.0 * PI * r.powi(3)
}

/// Two types (particle 1, wall 2) with one restitution and friction for every pair.
fn table(e: f64, mu: f64, roll: Option<f64>) -> ContactTable {
    let r = roll.map(|r| vec![r; 4]);
    ContactTable::new(&[E, E], &[NU, NU], &[e; 4], &[mu; 4], r.as_deref()).expect("table")
}

fn plane(point: V3, normal: V3, id: u32) -> Wall {
    Wall {
        name: format!("plane{id}"),
        mesh_id: Some(id),
        shape: Shape::Analytic(Geometry::Plane(PlaneGeom { point, normal })),
    }
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .expect("pool")
        .install(f)
}

/// Head-on impact at relative speed `v`: (restitution, contact duration in s, t_c analytic).
fn head_on(e: f64, v: f64) -> (f64, f64, f64) {
    let t = table(e, 0.5, None);
    let yeff = t.yeff(1, 1);
    let m = mass(R);
    let tc = hertz_contact_time(0.5 * m, 0.5 * R, yeff, v);
    let dt = tc / 4000.0;
    let mut g = Engine::new(t, vec![], 2, ZERO, dt, 0.2 * R);
    g.add(1, 1, [0.0, 0.0, 0.0], [0.5 * v, 0.0, 0.0], R, m);
    g.add(
        2,
        1,
        [2.0 * R + 0.01 * R, 0.0, 0.0],
        [-0.5 * v, 0.0, 0.0],
        R,
        m,
    );
    g.setup();
    let mut touching = 0u64;
    let mut seen = false;
    for _ in 0..100_000 {
        g.step();
        let c = !g.pair_rows().is_empty();
        touching += c as u64;
        seen |= c;
        if seen && !c {
            break;
        }
    }
    let (a, b) = (g.index_of(1).expect("1"), g.index_of(2).expect("2"));
    let vrel = g.p.v[b][0] - g.p.v[a][0];
    (vrel / v, touching as f64 * dt, tc)
}

#[test]
fn head_on_restitution_and_contact_time() {
    for e in [1.0, 0.9, 0.75, 0.5, 0.3] {
        for v in [0.1, 1.0] {
            let (em, t, tc) = head_on(e, v);
            println!(
                "head-on e_in = {e:.2} v = {v}: e_measured = {em:.5} ({:+.2} %), contact {t:.4e} s vs Hertz t_c {tc:.4e} s ({:+.3} %)",
                100.0 * (em - e) / e,
                100.0 * (t - tc) / tc
            );
            if e == 1.0 {
                assert!(
                    (em - 1.0).abs() < 1e-4,
                    "elastic impact must conserve energy: {em}"
                );
                assert!((t - tc).abs() < 0.002 * tc, "contact time {t} vs {tc}");
            } else {
                // With γn = 2√(5/6)|β|√(Sn m*), Sn = 2Y*√(R*δ), the damped Hertz oscillator
                // returns e itself: an independent RK4 integration of the ODE gives e to 1e-8,
                // the DEM at 4000 steps per contact to 2e-4 (discretisation; docs/dem.md).
                assert!((em - e).abs() < 1e-3, "e_in {e}, measured {em}");
            }
            // Restitution does not depend on the impact speed for this damping (γ ∝ δ^1/4).
        }
        let (e1, _, _) = head_on(e, 0.1);
        let (e2, _, _) = head_on(e, 1.0);
        assert!((e1 - e2).abs() < 1e-3, "velocity dependence {e1} vs {e2}");
    }
}

#[test]
fn oblique_impact_on_a_wall_in_the_sliding_regime() {
    let mu = 0.1;
    let t = table(0.75, mu, None);
    let m = mass(R);
    let (vt, vn) = (0.2, 0.2);
    let tc = hertz_contact_time(m, R, t.yeff(1, 2), vn);
    let dt = tc / 4000.0;
    let floor = plane([0.0; 3], [0.0, 0.0, 1.0], 0);
    let mut g = Engine::new(t, vec![floor], 2, ZERO, dt, 0.2 * R);
    g.add(1, 1, [0.0, 0.0, 1.001 * R], [vt, 0.0, -vn], R, m);
    g.setup();
    let mut seen = false;
    let mut jabs = 0.0; // ∫|Fn| dt, N s
    for _ in 0..100_000 {
        g.step();
        let rows = g.wall_rows();
        if let Some(r) = rows.first() {
            jabs += r.force[2].abs() * dt;
        }
        let c = !rows.is_empty();
        seen |= c;
        if seen && !c {
            break;
        }
    }
    let dvn = g.p.v[0][2] + vn;
    let dvt = vt - g.p.v[0][0];
    let w = g.p.omega[0][1];
    let w_expect = 5.0 * mu * dvn / (2.0 * R);
    println!(
        "oblique impact: Δv_n = {dvn:.5}, Δv_t = {dvt:.5} (μΔv_n = {:.5}), ω = {w:.4} rad/s vs 5μΔv_n/(2R) = {w_expect:.4} ({:+.2} %)",
        mu * dvn,
        100.0 * (w - w_expect) / w_expect
    );
    println!(
        "oblique impact: μ∫|Fn|dt/m = {:.5} (LIGGGHTS limits |Ft| by μ|Fn|, and Fn < 0 at the end of a damped contact)",
        mu * jabs / m
    );
    // Sliding throughout: slip velocity at the end still positive.
    assert!(g.p.v[0][0] - w * R > 0.0);
    // |Ft| is limited by μ|Fn| on its elastic part only (the damping γt vtr is added in the
    // elastic branch, at the onset of the contact), and |Fn| counts the attractive tail of the
    // damped normal force: Δv_t exceeds μΔv_n by a few per cent (measured +3.1 %, the same at 0.2 and 1 m/s).
    assert!(
        dvt > mu * dvn && dvt < 1.04 * mu * dvn,
        "Δv_t {dvt} vs μΔv_n {}",
        mu * dvn
    );
    assert!(
        dvt > mu * jabs / m,
        "Δv_t {dvt} vs μ∫|Fn|dt/m {}",
        mu * jabs / m
    );
    // Spin: lever arm cr = R − δ/2 (LIGGGHTS' contact radius), so ω is a little below
    // 5Δv_t/(2R); δ_max/R = 1.8 % at this speed.
    let w_t = 5.0 * dvt / (2.0 * R);
    println!("oblique impact: ω/(5Δv_t/2R) = {:.5}", w / w_t);
    assert!(w < w_t && w > 0.985 * w_t, "ω {w} vs 5Δv_t/(2R) {w_t}");
    assert!(
        (w - w_expect).abs() < 0.04 * w_expect,
        "ω {w} vs {w_expect}"
    );
    assert!(g.p.omega[0][0].abs() < 1e-12 && g.p.omega[0][2].abs() < 1e-12);
}

#[test]
fn sphere_resting_on_a_plane_has_the_hertz_overlap() {
    let t = table(0.3, 0.5, None);
    let m = mass(R);
    let yeff = t.yeff(1, 2);
    let g0 = 9.81;
    let want = (3.0 * m * g0 / (4.0 * yeff * R.sqrt())).powf(2.0 / 3.0);
    let tc = hertz_contact_time(m, R, yeff, 0.05);
    let floor = plane([0.0; 3], [0.0, 0.0, 1.0], 0);
    let mut g = Engine::new(t, vec![floor], 2, [0.0, 0.0, -g0], tc / 100.0, 0.2 * R);
    g.add(1, 1, [0.0, 0.0, R], ZERO, R, m);
    g.setup();
    for _ in 0..60_000 {
        g.step();
    }
    let got = R - g.p.x[0][2];
    println!(
        "resting sphere: overlap {got:.6e} m vs Hertz {want:.6e} m ({:+.2e} relative)",
        (got - want) / want
    );
    assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
    assert!(norm(g.p.v[0]) < 1e-9);
}

#[test]
fn rolling_friction_stops_a_rolling_sphere() {
    // CDT rolling torque μr kn δ R*: a sphere rolling on a plane decelerates; without it, it
    // keeps rolling.
    let m = mass(R);
    let run = |roll: Option<f64>| {
        let t = table(0.3, 0.5, roll);
        let floor = plane([0.0; 3], [0.0, 0.0, 1.0], 0);
        let mut g = Engine::new(t, vec![floor], 2, [0.0, 0.0, -9.81], 1e-5, 0.2 * R);
        g.add(1, 1, [0.0, 0.0, R * 0.999], [0.1, 0.0, 0.0], R, m);
        g.p.omega[0] = [0.0, 0.1 / R, 0.0];
        g.setup();
        for _ in 0..50_000 {
            g.step();
        }
        g.p.v[0][0]
    };
    let free = run(None);
    let rolled = run(Some(0.05));
    println!(
        "rolling: v after 0.5 s without rolling friction {free:.5} m/s, with μr = 0.05: {rolled:.5} m/s"
    );
    assert!(free > 0.099);
    assert!(rolled < 0.5 * free);
}

/// Elastic energy of a Hertz contact, J: ∫ kn(δ) δ dδ = 8/15 Y* √R* δ^(5/2).
fn hertz_energy(yeff: f64, reff: f64, d: f64) -> f64 {
    8.0 / 15.0 * yeff * reff.sqrt() * d.powf(2.5)
}

#[test]
fn energy_is_conserved_without_dissipation() {
    let t = table(1.0, 0.0, None);
    let yeff = t.yeff(1, 1);
    let ywall = t.yeff(1, 2);
    let l = 0.2;
    let walls = vec![
        plane([0.0; 3], [1.0, 0.0, 0.0], 0),
        plane([l, 0.0, 0.0], [-1.0, 0.0, 0.0], 1),
        plane([0.0; 3], [0.0, 1.0, 0.0], 2),
        plane([0.0, l, 0.0], [0.0, -1.0, 0.0], 3),
        plane([0.0; 3], [0.0, 0.0, 1.0], 4),
        plane([0.0, 0.0, l], [0.0, 0.0, -1.0], 5),
    ];
    let m = mass(R);
    let tc = hertz_contact_time(0.5 * m, 0.5 * R, yeff, 2.0);
    let mut g = Engine::new(t, walls.clone(), 2, ZERO, tc / 60.0, 0.3 * R);
    let mut id = 1;
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                let x = [
                    0.02 + 0.03 * i as f64,
                    0.02 + 0.03 * j as f64,
                    0.02 + 0.03 * k as f64,
                ];
                let v = [0, 1, 2].map(|c| {
                    2.0 * crate::rng::uniform(5, crate::rng::Stream::Feed, id as u64, c) - 1.0
                });
                g.add(id, 1, x, v, R, m);
                id += 1;
            }
        }
    }
    let energy = |g: &Engine| {
        let mut e = g.kinetic_energy() + g.rotational_energy();
        for r in g.pair_rows() {
            let d = 2.0 * R - norm(sub(g.p.x[r.i], g.p.x[r.j]));
            e += hertz_energy(yeff, 0.5 * R, d);
        }
        for r in g.wall_rows() {
            e += hertz_energy(ywall, R, R - r.hit.r);
        }
        e
    };
    g.setup();
    let e0 = energy(&g);
    let mut worst: f64 = 0.0;
    let mut contacts = 0;
    for s in 0..40_000 {
        g.step();
        if s % 100 == 0 {
            worst = worst.max((energy(&g) - e0).abs() / e0);
            contacts += g.pair_rows().len() + g.wall_rows().len();
        }
    }
    println!(
        "energy, e = 1 and μ = 0, 216 spheres, {} steps: worst relative drift {worst:.2e} ({contacts} contacts sampled, {} neighbour builds)",
        40_000, g.n_builds
    );
    assert!(contacts > 100);
    assert!(worst < 1e-3, "{worst}");
}

#[test]
fn consumption_matches_the_rate_law_on_a_frozen_bed() {
    for seed in [99u64, 7, 12345] {
        let law = ConsumptionLaw::BASE_CASE;
        let re = 0.1;
        let c = Consumer {
            law,
            tips: vec![([0.0; 3], re)],
            reductant: vec![1],
            ore: vec![2],
            every: 50,
            seed,
        };
        let mut g = Engine::new(table(0.5, 0.5, None), vec![], 3, ZERO, 1e-4, 0.001);
        let mut id = 1;
        let h = 0.02;
        for i in -25i32..=25 {
            for j in -25i32..=25 {
                for k in -25i32..=25 {
                    let x = [i as f64 * h, j as f64 * h, k as f64 * h];
                    let d = norm(x) / re;
                    if (1.0..4.2).contains(&d) {
                        g.add(id, 1 + (id % 2), x, ZERO, 0.005, 1.0);
                        id += 1;
                    }
                }
            }
        }
        let passes = 400u64;
        let dt_pass = 50.0 * 1e-4;
        let zone = |x: V3| {
            let d = norm(x) / re;
            if d < rca_model::consumption::zone_radius(0.7) {
                0
            } else if d < rca_model::consumption::zone_radius(0.45) {
                1
            } else {
                2
            }
        };
        // Expected removals per (zone, type) after `passes` passes: Σ 1 − (1 − q)^passes.
        let mut expect = [[0.0f64; 2]; 3];
        let mut var = [[0.0f64; 2]; 3];
        for i in 0..g.p.len() {
            let q =
                rca_model::consumption::removal_probability(c.rate(g.p.typ[i], g.p.x[i]), dt_pass);
            let p = 1.0 - (1.0 - q).powi(passes as i32);
            expect[zone(g.p.x[i])][g.p.typ[i] as usize - 1] += p;
            var[zone(g.p.x[i])][g.p.typ[i] as usize - 1] += p * (1.0 - p);
        }
        let mut got = [[0.0f64; 2]; 3];
        for s in 1..=passes {
            let kill = c.pass(s * 50, &g.p, 1e-4);
            for i in (0..kill.len()).filter(|&i| kill[i]) {
                got[zone(g.p.x[i])][g.p.typ[i] as usize - 1] += 1.0;
            }
            g.remove(&kill);
        }
        for z in 0..3 {
            for t in 0..2 {
                let sigma = var[z][t].sqrt();
                println!(
                    "consumption seed {seed} zone {z} type {}: removed {} vs expected {:.1} ± {sigma:.1}",
                    t + 1,
                    got[z][t],
                    expect[z][t]
                );
                assert!(
                    (got[z][t] - expect[z][t]).abs() <= 4.0 * sigma + 1e-9,
                    "zone {z} type {}",
                    t + 1
                );
            }
        }
        assert!(expect[0][0] > 50.0 && expect[0][1] > 50.0 && expect[1][0] > 20.0);
        assert_eq!(expect[1][1], 0.0); // no melting beyond δ_melt
        assert_eq!(expect[2], [0.0, 0.0]);
    }
}

#[test]
fn same_bytes_for_one_two_and_three_threads() {
    let dir = tempfile::tempdir().expect("tempdir");
    let gen_dir = dir.path().join("gen");
    let mut case = rca_furnace::FurnaceCase::base();
    case.scale = 12.0;
    for m in &mut case.materials {
        m.diameter = (0.03, 0.03);
    }
    rca_furnace::write_all(&case, 32, 1.6e-4, &gen_dir).expect("gen");
    let mut outs = Vec::new();
    // 3 threads: three blocks, pairs reaching a block from the one two before it.
    for threads in [1, 2, 2, 3] {
        let out = dir.path().join(format!("out{threads}_{}", outs.len()));
        let mut cfg = crate::DemConfig::new(&gen_dir, &out);
        cfg.time = 0.6;
        cfg.dump_every = 0.2;
        cfg.prefill = 0.3;
        cfg.prefill_dt = 0.1;
        cfg.threads = Some(threads);
        let s = crate::run(&cfg).expect("run");
        assert!(s.particles > 200, "{s:?}");
        assert!(s.consumed[0] + s.consumed[1] > 0 || s.particles > 0);
        outs.push(out);
    }
    let files = |d: &std::path::Path| {
        let mut v: Vec<_> = std::fs::read_dir(d)
            .expect("dir")
            .map(|e| e.expect("entry").path())
            .filter(|p| !p.ends_with("log.furnace"))
            .collect();
        v.sort();
        v
    };
    let a = files(&outs[0]);
    assert!(a.len() >= 3 * 4 + 2);
    for other in &outs[1..] {
        let b = files(other);
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.file_name(), y.file_name());
            let (bx, by) = (
                std::fs::read(x).expect("read"),
                std::fs::read(y).expect("read"),
            );
            assert!(bx == by, "{} differs between thread counts", x.display());
        }
    }
    // The log differs only in its thread-count and timing lines.
    let strip = |d: &std::path::Path| {
        std::fs::read_to_string(d.join("log.furnace"))
            .expect("log")
            .lines()
            .filter(|l| !l.starts_with("rca dem") && !l.starts_with("Loop time"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&outs[0]), strip(&outs[1]));
}

/// Spheres of radius R on a grid 21 mm × 21 mm × 20.5 mm above a floor, jittered in x (seed
/// `seed`), at rest: `n` = spheres along x, y, z; rolling friction `roll`.
fn pile(n: [usize; 3], seed: u64, roll: Option<f64>) -> Engine {
    let floor = plane([0.0; 3], [0.0, 0.0, 1.0], 0);
    let mut g = Engine::new(
        table(0.5, 0.5, roll),
        vec![floor],
        2,
        [0.0, 0.0, -9.81],
        2e-5,
        0.3 * R,
    );
    let mut id = 1;
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let jit = 0.002 * crate::rng::uniform(seed, crate::rng::Stream::Feed, id as u64, 0);
                let p = [
                    0.021 * i as f64 + jit,
                    0.021 * j as f64,
                    R + 0.0205 * k as f64,
                ];
                g.add(id, 1, p, ZERO, R, mass(R));
                id += 1;
            }
        }
    }
    g
}

#[test]
fn forces_do_not_depend_on_threads_in_a_dense_pile() {
    // A pile of 3000 spheres poured on a floor: positions after 2000 steps, bitwise.
    let make = || pile([15, 15, 14], 1, Some(0.02));
    let run = |n| {
        with_threads(n, || {
            let mut g = make();
            g.setup();
            for _ in 0..2000 {
                g.step();
            }
            (g.p.x.clone(), g.p.omega.clone())
        })
    };
    let (a, b, c) = (run(1), run(2), run(3));
    assert!(a.0.iter().zip(&b.0).all(|(p, q)| p == q));
    assert!(a.1.iter().zip(&b.1).all(|(p, q)| p == q));
    assert!(a.0.iter().zip(&c.0).all(|(p, q)| p == q));
    assert!(a.1.iter().zip(&c.1).all(|(p, q)| p == q));
    assert!(a.1.iter().any(|w| dot(*w, *w) > 0.0));
}

#[test]
fn removal_compacts_the_lists_to_what_a_rebuild_gives() {
    // A settling pile; then every seventh particle removed. One engine goes on with its
    // compacted lists, the other rebuilds them (and re-sorts its particles): the same
    // contacts, the same histories carried, forces equal to round-off (the order of the sums
    // follows the memory order, which the rebuild changes).
    let make = || {
        let mut g = pile([8, 8, 8], 3, None);
        g.setup();
        for _ in 0..6000 {
            g.step();
        }
        g
    };
    let (mut a, mut b) = (make(), make());
    let kill: Vec<bool> = a.p.id.iter().map(|id| id % 7 == 0).collect();
    assert_eq!(
        kill,
        b.p.id.iter().map(|id| id % 7 == 0).collect::<Vec<_>>()
    );
    let builds = a.n_builds;
    a.begin_step();
    b.begin_step();
    // The compaction itself: every surviving pair and wall slot keeps its history and touch
    // flag under the same ids, and only pairs of survivors remain.
    let (pairs0, walls0) = a.histories();
    let dead: Vec<u32> = a.p.id.iter().copied().filter(|id| id % 7 == 0).collect();
    for g in [&mut a, &mut b] {
        g.remove(&kill);
    }
    let (pairs1, walls1) = a.histories();
    let alive = |id: &u32| !dead.contains(id);
    let want: Vec<_> = pairs0
        .into_iter()
        .filter(|p| alive(&p.0.0) && alive(&p.0.1))
        .collect();
    assert!(want.iter().filter(|p| p.2 && p.1 != ZERO).count() > 50);
    assert_eq!(pairs1, want);
    let want: Vec<_> = walls0.into_iter().filter(|w| alive(&w.0.0)).collect();
    assert_eq!(walls1, want);
    b.invalidate_lists();
    a.end_step();
    b.end_step();
    assert_eq!(a.n_builds, builds, "the compacted lists were used");
    assert_eq!(b.n_builds, builds + 1);
    let rows = |g: &Engine| {
        let mut r: Vec<(u32, u32, V3)> = g
            .pair_rows()
            .iter()
            .map(|r| (g.p.id[r.i], g.p.id[r.j], r.force))
            .collect();
        r.sort_by_key(|r| (r.0, r.1));
        r
    };
    let (ra, rb) = (rows(&a), rows(&b));
    assert!(ra.len() > 150, "{}", ra.len());
    assert_eq!(ra.len(), rb.len());
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!((x.0, x.1), (y.0, y.1));
        let scale = norm(x.2).max(1e-12);
        assert!(norm(sub(x.2, y.2)) < 1e-9 * scale, "{x:?} {y:?}");
    }
    let wa: Vec<_> = a
        .wall_rows()
        .iter()
        .map(|r| (a.p.id[r.i], r.force))
        .collect();
    let wb: Vec<_> = b
        .wall_rows()
        .iter()
        .map(|r| (b.p.id[r.i], r.force))
        .collect();
    assert_eq!(wa.len(), wb.len());
    for (x, y) in wa.iter().zip(&wb) {
        assert_eq!(x.0, y.0);
        assert!(norm(sub(x.1, y.1)) < 1e-9 * norm(x.1).max(1e-12));
    }
}

#[test]
fn fast_particles_keep_every_contact_with_fewer_builds() {
    // A batch thrown at 3-5 m/s onto a settled pile and the floor beside it: every step, the contacts the engine
    // computed (pairs and floor) are exactly those a brute-force search finds, whether the
    // fast particles get a long reach (the engine's rule) or half the skin like every other
    // (LIGGGHTS' rule); the long reach needs fewer neighbour builds.
    let run = |reach_steps: f64| {
        let mut g = pile([8, 8, 4], 5, None);
        // The furnace decks' skin (0.6 r_max): the fast particles' reach then spans cells.
        g.skin = 0.6 * R;
        g.reach_steps = reach_steps;
        g.setup();
        for _ in 0..2000 {
            g.step();
        }
        let top = g.p.x.iter().map(|x| x[2]).fold(0.0, f64::max);
        let mut id = 1000;
        // Onto the pile (x < 0.15 m) and beside it, onto the bare floor.
        for i in 0..7 {
            for j in 0..4 {
                for k in 0..4 {
                    let u = |c| crate::rng::uniform(9, crate::rng::Stream::Feed, id as u64, c);
                    let x = [
                        0.03 + 0.03 * i as f64 + 0.002 * u(0),
                        0.03 + 0.03 * j as f64,
                        top + 0.04 + 0.03 * k as f64,
                    ];
                    let v = [0.6 * u(1) - 0.3, 0.6 * u(2) - 0.3, -3.0 - 2.0 * u(3)];
                    g.add(id, 1, x, v, R, mass(R));
                    id += 1;
                }
            }
        }
        let builds = g.n_builds;
        let (mut pairs_seen, mut floor_seen) = (0, 0);
        for step in 0..1500 {
            g.step();
            let n = g.p.len();
            let mut want = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if norm(sub(g.p.x[a], g.p.x[b])) < g.p.radius[a] + g.p.radius[b] {
                        let (ia, ib) = (g.p.id[a], g.p.id[b]);
                        want.push((ia.min(ib), ia.max(ib)));
                    }
                }
            }
            want.sort_unstable();
            let mut got: Vec<(u32, u32)> = g
                .pair_rows()
                .iter()
                .map(|r| {
                    let (ia, ib) = (g.p.id[r.i], g.p.id[r.j]);
                    (ia.min(ib), ia.max(ib))
                })
                .collect();
            got.sort_unstable();
            assert_eq!(got, want, "pairs at step {step}, reach steps {reach_steps}");
            let mut want: Vec<u32> = (0..n)
                .filter(|&a| g.p.x[a][2] < g.p.radius[a])
                .map(|a| g.p.id[a])
                .collect();
            want.sort_unstable();
            let mut got: Vec<u32> = g.wall_rows().iter().map(|r| g.p.id[r.i]).collect();
            got.sort_unstable();
            assert_eq!(
                got, want,
                "floor contacts at step {step}, reach steps {reach_steps}"
            );
            pairs_seen += g
                .pair_rows()
                .iter()
                .filter(|r| g.p.id[r.i] >= 1000 || g.p.id[r.j] >= 1000)
                .count();
            floor_seen += want.len();
        }
        // The batch has landed: contacts of thrown particles were checked.
        assert!(pairs_seen > 1000, "{pairs_seen}");
        assert!(floor_seen > 1000, "{floor_seen}");
        g.n_builds - builds
    };
    let (long, half) = (run(crate::engine::REACH_STEPS), run(0.0));
    println!(
        "builds while the batch falls and lands: {long} with the long reach, {half} with half the skin"
    );
    assert!(2 * long < half, "{long} against {half}");
}

#[test]
fn fast_particles_two_cells_apart_are_listed() {
    // Two spheres closing at 6 m/s, 28 mm apart at the build (cut 2R + reach_a + reach_b
    // = 38 mm), in cells 0 and 2 of a 26 mm grid (a third sphere at rest fixes its origin):
    // the pair is not in adjacent cells, yet must be listed, since they touch before either
    // has gone its reach (9 mm) and the lists are rebuilt.
    let mut g = Engine::new(table(0.5, 0.5, None), vec![], 2, ZERO, 2e-5, 0.6 * R);
    g.add(1, 1, [0.0, 0.5, 0.0], ZERO, R, mass(R));
    g.add(2, 1, [0.025, 0.0, 0.0], [3.0, 0.0, 0.0], R, mass(R));
    g.add(3, 1, [0.053, 0.0, 0.0], [-3.0, 0.0, 0.0], R, mass(R));
    g.setup();
    let builds = g.n_builds;
    let mut touched = 0;
    for step in 0..100 {
        g.step();
        let (a, b) = (g.index_of(2).expect("2"), g.index_of(3).expect("3"));
        let want = norm(sub(g.p.x[a], g.p.x[b])) < 2.0 * R;
        assert_eq!(g.pair_rows().len(), usize::from(want), "step {step}");
        touched += usize::from(want);
    }
    assert!(touched > 10, "{touched}");
    assert_eq!(g.n_builds, builds, "touched before any rebuild");
}
