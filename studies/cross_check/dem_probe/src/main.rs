//! Helper of studies/cross_check: the rca-dem side of two runs the `rca dem` command line does
//! not offer. Uses only rca-dem's public API (`Engine`, `ContactTable`, `Wall`, `run`); the
//! two-sphere set-up is the one of `crates/rca-dem/src/physics_tests.rs` (`head_on`,
//! `oblique_impact_on_a_wall_in_the_sliding_regime`), generalised to the cases of cases.py.
//!
//! ```text
//! dem_probe impact kind=pair|wall wall=plane|mesh stl=FILE e=E mu=MU r=R rho=RHO E=Y nu=NU \
//!           vn=VN vt=VT y0=Y0 dt=DT nstep=N out=FILE
//! dem_probe pour GEN OUT SEED TIME DUMP_EVERY
//! dem_probe furnace GEN OUT SEED TIME
//! ```
//!
//! `impact` writes a LIGGGHTS-style multi-frame dump (`ITEM: ATOMS id x y z vx vy vz omegax
//! omegay omegaz`, `%.17g`) of every step, 0..=N, as `in.impact` does on LIGGGHTS, so both
//! engines are measured by the same code (summarise.py).
//!
//! `pour` is `rca dem GEN --out OUT --seed SEED --time TIME --dump-every DUMP_EVERY --threads 1`
//! with the feed ports refilled only once, at step 1 (`feed_dt` = 100 s, longer than the run; the deck's
//! `-var FEED_DT 100`): the prefill pour and its settling, without the choke feed.
//!
//! `furnace` is `rca dem GEN --out OUT --seed SEED --time TIME --dump-every 1 --threads 1`
//! through the library; run.sh builds it also against a patched copy of rca-dem (stage
//! `feedfix`, docs/cross_check.md) to test the cause of a difference.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::PathBuf;

use rca_dem::contact::ContactTable;
use rca_dem::engine::Engine;
use rca_dem::walls::{Shape, Wall, read_stl};
use rca_scene::{Geometry, PlaneGeom};

fn die(msg: &str) -> ! {
    eprintln!("dem_probe: {msg}");
    std::process::exit(2)
}

fn frame(out: &mut String, e: &Engine) {
    let _ = writeln!(
        out,
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n-0.2 0.2\n-0.2 0.2\n-0.2 0.2\nITEM: ATOMS id x y z vx vy vz omegax omegay omegaz ",
        e.step,
        e.p.len()
    );
    for i in e.by_id() {
        let _ = write!(out, "{}", e.p.id[i]);
        for v in [e.p.x[i], e.p.v[i], e.p.omega[i]] {
            for c in v {
                let _ = write!(out, " {c:.17e}");
            }
        }
        out.push_str(" \n");
    }
}

fn impact(args: &[String]) {
    let kv: HashMap<&str, &str> = args
        .iter()
        .map(|a| a.split_once('=').unwrap_or_else(|| die(&format!("expected key=value, got {a}"))))
        .collect();
    let s = |k: &str| -> &str { kv.get(k).copied().unwrap_or_else(|| die(&format!("missing {k}="))) };
    let f = |k: &str| -> f64 { s(k).parse().unwrap_or_else(|_| die(&format!("{k}= is not a number"))) };
    let (e, mu, r, rho, ym, nu) = (f("e"), f("mu"), f("r"), f("rho"), f("E"), f("nu"));
    let (vn, vt, dt) = (f("vn"), f("vt"), f("dt"));
    let y0 = if kv.contains_key("y0") { f("y0") } else { 0.0 };
    let nstep: u64 = s("nstep").parse().unwrap_or_else(|_| die("nstep"));
    // Type 1 = the spheres, type 2 = the wall; one restitution and friction for every pair.
    let table = ContactTable::new(&[ym, ym], &[nu, nu], &[e; 4], &[mu; 4], None)
        .unwrap_or_else(|err| die(&format!("{err}")));
    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
    let gap = 0.01 * r;
    let mut walls = Vec::new();
    let mut g;
    match s("kind") {
        "pair" => {
            g = Engine::new(table, walls, 2, [0.0; 3], dt, 0.2 * r);
            g.add(1, 1, [0.0, 0.0, 0.0], [0.5 * vn, 0.5 * vt, 0.0], r, m);
            g.add(2, 1, [2.0 * r + gap, y0, 0.0], [-0.5 * vn, -0.5 * vt, 0.0], r, m);
        }
        "wall" => {
            let shape = match s("wall") {
                "plane" => Shape::Analytic(Geometry::Plane(PlaneGeom {
                    point: [0.0; 3],
                    normal: [0.0, 0.0, 1.0],
                })),
                "mesh" => Shape::Mesh(
                    read_stl(&PathBuf::from(s("stl"))).unwrap_or_else(|err| die(&err.to_string())),
                ),
                w => die(&format!("wall={w}: plane or mesh")),
            };
            walls.push(Wall {
                name: "floor".into(),
                mesh_id: Some(0),
                shape,
            });
            g = Engine::new(table, walls, 2, [0.0; 3], dt, 0.2 * r);
            g.add(1, 1, [0.0, 0.04, r + gap], [vt, 0.0, -vn], r, m);
        }
        k => die(&format!("kind={k}: pair or wall")),
    }
    g.setup();
    let mut out = String::new();
    frame(&mut out, &g);
    for _ in 0..nstep {
        g.step();
        frame(&mut out, &g);
    }
    let path = s("out");
    std::fs::write(path, out).unwrap_or_else(|err| die(&format!("{path}: {err}")));
}

fn pour(args: &[String]) {
    let [gen_dir, out, seed, time, every] = args else {
        die("pour GEN OUT SEED TIME DUMP_EVERY")
    };
    let mut cfg = rca_dem::DemConfig::new(gen_dir, out);
    cfg.seed = seed.parse().unwrap_or_else(|_| die("SEED"));
    cfg.time = time.parse().unwrap_or_else(|_| die("TIME"));
    cfg.dump_every = every.parse().unwrap_or_else(|_| die("DUMP_EVERY"));
    cfg.threads = Some(1);
    cfg.feed_dt = 100.0;
    let sum = rca_dem::run(&cfg).unwrap_or_else(|err| die(&format!("{err}")));
    eprintln!("dem_probe pour: {sum:?}");
}

fn furnace(args: &[String]) {
    let [gen_dir, out, seed, time] = args else {
        die("furnace GEN OUT SEED TIME")
    };
    let mut cfg = rca_dem::DemConfig::new(gen_dir, out);
    cfg.seed = seed.parse().unwrap_or_else(|_| die("SEED"));
    cfg.time = time.parse().unwrap_or_else(|_| die("TIME"));
    cfg.dump_every = 1.0;
    cfg.threads = Some(1);
    let sum = rca_dem::run(&cfg).unwrap_or_else(|err| die(&format!("{err}")));
    eprintln!("dem_probe furnace: {sum:?}");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("impact") => impact(&args[1..]),
        Some("pour") => pour(&args[1..]),
        Some("furnace") => furnace(&args[1..]),
        _ => die(
            "usage: dem_probe impact key=value... | pour GEN OUT SEED TIME DUMP_EVERY | furnace GEN OUT SEED TIME",
        ),
    }
}
