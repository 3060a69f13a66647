//! Writing dumps and scenes, running the binary, reading its CSV.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One particle of a generated frame: id, type, centre (m), radius (m).
#[derive(Clone, Copy, Debug)]
pub struct P {
    pub id: u64,
    pub kind: u32,
    pub pos: [f64; 3],
    pub r: f64,
}

/// A `dump custom` frame with full-precision numbers, as LIGGGHTS writes it with
/// `dump_modify format` (trailing spaces included).
pub fn atoms_frame(step: u64, parts: &[P]) -> String {
    let mut s = format!(
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\nITEM: ATOMS id type x y z radius \n",
        parts.len()
    );
    for p in parts {
        writeln!(
            s,
            "{} {} {:.17e} {:.17e} {:.17e} {:.17e} ",
            p.id, p.kind, p.pos[0], p.pos[1], p.pos[2], p.r
        )
        .unwrap();
    }
    s
}

/// A scene with `materials` given as TOML text and two planes `bottom` (z = z0, normal +z)
/// and `top` (z = z1, normal −z).
pub fn plane_scene(materials: &str, z0: f64, z1: f64, extra: &str) -> String {
    format!(
        "[dump]\ndt = 1e-5\n\n{materials}\n\n[surfaces.bottom]\nplane = {{ point = [0.0, 0.0, {z0:e}], normal = [0.0, 0.0, 1.0] }}\n\n[surfaces.top]\nplane = {{ point = [0.0, 0.0, {z1:e}], normal = [0.0, 0.0, -1.0] }}\n{extra}\n"
    )
}

pub const ONE_MATERIAL: &str = "[materials.coke]\ntypes = [1]\nconductivity = 5000.0\n";

pub fn rca() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rca"))
}

/// Output of a run.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    pub fn rows(&self) -> Vec<HashMap<String, String>> {
        parse_csv(&self.stdout)
    }
}

pub fn run(args: &[&str]) -> Run {
    let out = rca().args(args).output().expect("running rca");
    let run = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !run.stderr.contains("panicked"),
        "rca panicked: {}",
        run.stderr
    );
    run
}

/// Runs `rca process DIR --cathode electrode --anode base EXTRA…` (the LIGGGHTS fixtures'
/// surfaces), whatever its exit code.
pub fn process_fixture(dir: &Path, extra: &[&str]) -> Run {
    let d = dir.to_string_lossy().into_owned();
    let mut args = vec![
        "process",
        d.as_str(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// Runs `rca process DIR --cathode bottom --anode top`, asserting success.
pub fn process_ok(dir: &Path, extra: &[&str]) -> Vec<HashMap<String, String>> {
    let d = dir.to_string_lossy().into_owned();
    let mut args = vec![
        "process",
        d.as_str(),
        "--cathode",
        "bottom",
        "--anode",
        "top",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert_eq!(r.code, 0, "stderr: {}", r.stderr);
    r.rows()
}

pub fn parse_csv(text: &str) -> Vec<HashMap<String, String>> {
    let mut lines = text.lines();
    let Some(head) = lines.next() else {
        return Vec::new();
    };
    let cols: Vec<&str> = head.split(',').collect();
    lines
        .map(|l| {
            cols.iter()
                .map(|c| c.to_string())
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

pub fn num(row: &HashMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|_| panic!("column {col} = {:?} is not a number", row[col]))
}

/// A scratch directory with a scene and one dump file per frame.
pub fn scratch(scene: &str, frames: &[String]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    for (k, f) in frames.iter().enumerate() {
        std::fs::write(dir.path().join(format!("dump_{k}.liggghts")), f).unwrap();
    }
    dir
}

pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// Copies a fixture directory (and its subdirectories) into a scratch directory.
pub fn copy_fixture(name: &str) -> tempfile::TempDir {
    fn copy(from: &Path, to: &Path) {
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            let dest = to.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                std::fs::create_dir(&dest).unwrap();
                copy(&e.path(), &dest);
            } else {
                std::fs::copy(e.path(), dest).unwrap();
            }
        }
    }
    let dir = tempfile::tempdir().unwrap();
    copy(&fixture(name), dir.path());
    dir
}

/// `artanh(x)/(π σ r)`, the naive half-term, for references where it is well conditioned.
pub fn half(x: f64, sigma: f64, r: f64) -> f64 {
    x.atanh() / (std::f64::consts::PI * sigma * r)
}

/// `text` with field `col` (0-based, whitespace-separated) of line `line` (1-based) replaced.
pub fn set_field(text: String, line: usize, col: usize, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<String> = lines[line - 1]
        .split_whitespace()
        .map(String::from)
        .collect();
    f[col] = value.to_string();
    lines[line - 1] = f.join(" ") + " ";
    lines.join("\n") + "\n"
}

/// The contacts `found` by a geometric search among `atoms`' rows, and those of a pair
/// dump, as sets of (smaller id, larger id).
pub fn id_pair_sets(
    atoms: &rca_dump::AtomFrame,
    found: &[rca_contacts::PairContact],
    pairs: &rca_dump::PairFrame,
) -> (
    std::collections::BTreeSet<(u64, u64)>,
    std::collections::BTreeSet<(u64, u64)>,
) {
    let ours = found
        .iter()
        .map(|c| {
            let (a, b) = (atoms.ids[c.i as usize], atoms.ids[c.j as usize]);
            (a.min(b), a.max(b))
        })
        .collect();
    let theirs = pairs
        .id_i
        .iter()
        .zip(&pairs.id_j)
        .map(|(&a, &b)| (a.min(b), a.max(b)))
        .collect();
    (ours, theirs)
}

/// Runs `rca process DIR --cathode base --anode top`, asserting success (the periodic
/// fixture's surfaces).
pub fn process_base_top(dir: &Path) -> Vec<HashMap<String, String>> {
    let arg = dir.to_string_lossy().into_owned();
    let r = run(&["process", &arg, "--cathode", "base", "--anode", "top"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    r.rows()
}

/// Solves `A x = b` for the augmented rows `a` (`n` rows of `n + 1` columns, `b` last) by
/// Gaussian elimination with partial pivoting: the independent dense reference of the tests.
pub fn dense_solve(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let m = a.len();
    for c in 0..m {
        let p = (c..m)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .unwrap();
        a.swap(c, p);
        for r in c + 1..m {
            let f = a[r][c] / a[c][c];
            if f != 0.0 {
                for k in c..=m {
                    a[r][k] -= f * a[c][k];
                }
            }
        }
    }
    let mut v = vec![0.0; m];
    for c in (0..m).rev() {
        let s: f64 = (c + 1..m).map(|k| a[c][k] * v[k]).sum();
        v[c] = (a[c][m] - s) / a[c][c];
    }
    v
}

/// A small deterministic generator (SplitMix64) in [0, 1), so the tests need no RNG crate.
pub struct Mix(pub u64);

impl Mix {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n[0] × n[1] × n[2]` spheres on a 20 mm lattice from z = 10 mm, each centre jittered by
/// up to ±1 mm, radii 9.6–12 mm, three quarters of type 1 (the rest type 2); ids
/// `1 + id_step · k` in lattice order (x slowest, z fastest).
pub fn jittered_lattice(n: [usize; 3], seed: u64, id_step: u64) -> Vec<P> {
    let mut rng = Mix(seed);
    let spacing = 0.02;
    let mut parts = Vec::new();
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let jit = |rng: &mut Mix| (rng.next() - 0.5) * 0.002;
                let pos = [
                    i as f64 * spacing + jit(&mut rng),
                    j as f64 * spacing + jit(&mut rng),
                    0.01 + k as f64 * spacing + jit(&mut rng),
                ];
                let r = 0.0096 + 0.0024 * rng.next();
                let kind = if rng.next() < 0.75 { 1 } else { 2 };
                parts.push(P {
                    id: 1 + parts.len() as u64 * id_step,
                    kind,
                    pos,
                    r,
                });
            }
        }
    }
    parts
}
