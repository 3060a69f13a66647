//! Synthetic burden frames: a jittered FCC packing of spheres in a box, sized so that
//! neighbours overlap like a settled soft-DEM bed (δ/r of 1e-3 … 1e-2), two materials
//! (reductant conductive, ore insulating) drawn per particle, a base plane at z = 0 and a
//! cylindrical electrode with a hemispherical tip entering from the top.

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

use crate::rng::Rng;
use anyhow::{Context, Result};
use clap::Args;

/// Options of `rca-bench frames`.
#[derive(Args)]
pub struct FramesArgs {
    /// Particles per frame (approximate: a whole number of lattice cells).
    #[arg(long, default_value_t = 200_000)]
    particles: usize,
    /// Frames to write (each a fresh jitter of the same lattice, timesteps 1000, 2000, …).
    #[arg(long, default_value_t = 1)]
    frames: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Number fraction of conductive (reductant) particles.
    #[arg(long, default_value_t = 0.35)]
    conductive_fraction: f64,
    /// Also write the pair contact dump (`compute pair/gran/local pos id force contactArea delta`).
    #[arg(long)]
    pairs: bool,
    /// Gzip the dumps.
    #[arg(long)]
    gzip: bool,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
}

/// Mean particle radius, m (20 mm particles as in the first paper).
const R: f64 = 0.01;

struct Frame {
    ids: Vec<u64>,
    types: Vec<u32>,
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
}

/// The electrode of a frame: axis at the box centre, radius a quarter of the box width, tip
/// 60 % up the bed. Returns (axis x, axis y, tip z, radius).
fn electrode(bx: [f64; 3]) -> (f64, f64, f64, f64) {
    (
        0.5 * bx[0],
        0.5 * bx[1],
        0.6 * bx[2],
        0.25 * bx[0].min(bx[1]),
    )
}

/// Signed distance (m) from `p` to the electrode surface.
fn electrode_distance(p: [f64; 3], bx: [f64; 3]) -> f64 {
    let (ax, ay, tip, re) = electrode(bx);
    let rho = (p[0] - ax).hypot(p[1] - ay);
    let cz = tip + re;
    if p[2] >= cz {
        rho - re
    } else {
        rho.hypot(p[2] - cz) - re
    }
}

fn generate(n_target: usize, seed: u64, frac: f64, box_len: &mut [f64; 3]) -> Frame {
    // FCC: 4 sites per cubic cell of edge a; neighbours at a/√2. Radii 0.95 … 1.05 R with the
    // neighbour distance 2R(1 − 2e-3) give overlaps of a few 1e-3 R where neighbours touch.
    let nn = 2.0 * R * (1.0 - 2e-3);
    let a = nn * std::f64::consts::SQRT_2;
    let cells = (n_target as f64 / 4.0).cbrt();
    let (nx, ny) = (
        cells.round().max(1.0) as usize,
        cells.round().max(1.0) as usize,
    );
    let nz = (n_target as f64 / (4.0 * (nx * ny) as f64))
        .round()
        .max(1.0) as usize;
    *box_len = [nx as f64 * a, ny as f64 * a, nz as f64 * a];
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut rng = Rng(seed);
    let mut f = Frame {
        ids: Vec::new(),
        types: Vec::new(),
        pos: Vec::new(),
        radius: Vec::new(),
    };
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for b in &basis {
                    let jit = |rng: &mut Rng| (rng.next() - 0.5) * 2e-3 * R;
                    let p = [
                        (i as f64 + b[0]) * a + jit(&mut rng),
                        (j as f64 + b[1]) * a + jit(&mut rng),
                        (k as f64 + b[2]) * a + 0.999 * R + jit(&mut rng),
                    ];
                    let (kind, r) = (
                        if rng.next() < frac { 1 } else { 2 },
                        R * (0.95 + 0.1 * rng.next()),
                    );
                    // Leave room for the electrode: keep particles that at most touch it.
                    let d = electrode_distance(p, *box_len);
                    if d < r - 2e-3 * R {
                        continue;
                    }
                    f.ids.push(f.ids.len() as u64 + 1);
                    f.types.push(kind);
                    f.pos.push(p);
                    f.radius.push(r);
                }
            }
        }
    }
    f
}

fn writer(path: &std::path::Path, gzip: bool) -> Result<Box<dyn Write>> {
    let file = std::io::BufWriter::with_capacity(
        1 << 20,
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?,
    );
    Ok(if gzip {
        Box::new(flate2::write::GzEncoder::new(
            file,
            flate2::Compression::fast(),
        ))
    } else {
        Box::new(file)
    })
}

/// Writes `atoms_STEP.liggghts[.gz]` (and `pairs_STEP.local[.gz]`) for one frame.
fn write_frame(args: &FramesArgs, step: u64, f: &Frame, bx: [f64; 3]) -> Result<()> {
    let ext = if args.gzip { ".gz" } else { "" };
    let header = |what: &str, n: usize, cols: &str| {
        format!(
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {what}\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 {}\n0 {}\n0 {}\nITEM: {cols} \n",
            bx[0],
            bx[1],
            bx[2] + 4.0 * R
        )
    };
    let mut w = writer(
        &args.out.join(format!("atoms_{step}.liggghts{ext}")),
        args.gzip,
    )?;
    w.write_all(
        header(
            "ATOMS",
            f.ids.len(),
            "ATOMS id type x y z radius vx vy vz mass",
        )
        .as_bytes(),
    )?;
    let mut line = String::with_capacity(256);
    for k in 0..f.ids.len() {
        line.clear();
        let p = f.pos[k];
        let _ = writeln!(
            line,
            "{} {} {:.17e} {:.17e} {:.17e} {:.17e} 0 0 0 0 ",
            f.ids[k], f.types[k], p[0], p[1], p[2], f.radius[k]
        );
        w.write_all(line.as_bytes())?;
    }
    w.flush()?;
    drop(w);
    if args.pairs {
        let all: Vec<u32> = (0..f.ids.len() as u32).collect();
        let contacts = rca_contacts::find_pairs(&f.pos, &f.radius, &all);
        let cols = (1..=14)
            .map(|k| format!("c_pgl[{k}]"))
            .collect::<Vec<_>>()
            .join(" ");
        let mut w = writer(
            &args.out.join(format!("pairs_{step}.local{ext}")),
            args.gzip,
        )?;
        w.write_all(header("ENTRIES", contacts.len(), &format!("ENTRIES {cols}")).as_bytes())?;
        for c in &contacts {
            let (a, b) = (c.i as usize, c.j as usize);
            let (pa, pb) = (f.pos[a], f.pos[b]);
            line.clear();
            let _ = writeln!(
                line,
                "{:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {} {} 0 0 0 0 0 {:.17e} ",
                pa[0], pa[1], pa[2], pb[0], pb[1], pb[2], f.ids[a], f.ids[b], c.delta
            );
            w.write_all(line.as_bytes())?;
        }
        w.flush()?;
    }
    Ok(())
}

/// Writes the frames and `scene.toml`.
pub fn run(args: FramesArgs) -> Result<()> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut bx = [0.0; 3];
    for k in 0..args.frames {
        let f = generate(
            args.particles,
            args.seed.wrapping_add(k as u64),
            args.conductive_fraction,
            &mut bx,
        );
        write_frame(&args, 1000 * (k as u64 + 1), &f, bx)?;
        if k == 0 {
            eprintln!(
                "{} particles per frame, box {:.3} × {:.3} × {:.3} m",
                f.ids.len(),
                bx[0],
                bx[1],
                bx[2]
            );
        }
    }
    let (ax, ay, tip, re) = electrode(bx);
    let ext = if args.gzip { ".gz" } else { "" };
    let pairs = if args.pairs {
        format!(
            "pair_contacts = [\"pairs_*.local{ext}\"]\npair_keywords = [\"pos\", \"id\", \"force\", \"contactArea\", \"delta\"]\n"
        )
    } else {
        String::new()
    };
    let scene = format!(
        "# Written by rca-bench frames --particles {} --seed {}\n[dump]\ndt = 1e-5\natoms = [\"atoms_*.liggghts{ext}\"]\n{pairs}\n[simulation]\nyoungs_modulus = 5e6\npoisson_ratio = 0.25\n\n[materials.reductant]\ntypes = [1]\nconductivity = 5000.0\nyoungs_modulus = 400e6\npoisson_ratio = 0.25\n\n[materials.ore]\ntypes = [2]\n\n[surfaces.electrode]\nelectrode = {{ axis = [{}, {}], tip_z = {tip}, radius = {re} }}\n\n[surfaces.base]\nplane = {{ point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}\n",
        args.particles, args.seed, ax, ay
    );
    std::fs::write(args.out.join("scene.toml"), scene).context("writing scene.toml")?;
    Ok(())
}
