//! LIGGGHTS-format output, exactly as `liggghts_inputs/furnace/in.furnace` writes it (so
//! `rca process` reads it unchanged; formats in docs/liggghts.md §2):
//! `atoms_STEP.liggghts` (`dump custom … id type x y z radius vx vy vz mass`, sorted by id,
//! `%.17g`), `pairs_STEP.local` (the 14 columns of `compute pair/gran/local pos id force
//! contactArea delta`) and `walls_STEP.local` (the 14 of `compute wall/gran/local`), ids as
//! `%.0f`, box bounds as `%g`, trailing spaces as LIGGGHTS writes them.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use crate::engine::Engine;
use crate::error::DemError;
use crate::vec3::{V3, norm, sub};

/// C's `%.{prec}g` for a finite or infinite f64 (what LIGGGHTS' `dump_modify format` uses).
pub fn fmt_g(v: f64, prec: usize) -> String {
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    let p = prec.max(1);
    let sci = format!("{:.*e}", p - 1, v);
    let (mant, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let x: i32 = exp.parse().unwrap_or(0);
    if x < -4 || x >= p as i32 {
        let m = strip(mant);
        format!("{m}e{}{:02}", if x < 0 { '-' } else { '+' }, x.abs())
    } else {
        let decimals = (p as i32 - 1 - x).max(0) as usize;
        strip(&format!("{v:.decimals$}")).to_string()
    }
}

fn strip(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

fn g17(v: f64) -> String {
    fmt_g(v, 17)
}

fn header(s: &mut String, step: u64, count: usize, what: &str, lo: V3, hi: V3) {
    let _ = write!(
        s,
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {what}\n{count}\nITEM: BOX BOUNDS ff ff ff\n"
    );
    for k in 0..3 {
        let _ = writeln!(s, "{} {}", fmt_g(lo[k], 6), fmt_g(hi[k], 6));
    }
}

fn write_file(path: &Path, text: &str) -> Result<(), DemError> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(DemError::io(path))?);
    f.write_all(text.as_bytes()).map_err(DemError::io(path))?;
    f.flush().map_err(DemError::io(path))
}

/// Writes the three dump files of `engine`'s current state into `dir`.
pub fn write_frame(dir: &Path, e: &Engine, lo: V3, hi: V3) -> Result<(), DemError> {
    let step = e.step;
    let p = &e.p;
    let mut s = String::with_capacity(200 * p.len() + 400);
    header(&mut s, step, p.len(), "ATOMS", lo, hi);
    s.push_str("ITEM: ATOMS id type x y z radius vx vy vz mass \n");
    for i in e.by_id() {
        let _ = writeln!(
            s,
            "{} {} {} {} {} {} {} {} {} {} ",
            p.id[i],
            p.typ[i],
            g17(p.x[i][0]),
            g17(p.x[i][1]),
            g17(p.x[i][2]),
            g17(p.radius[i]),
            g17(p.v[i][0]),
            g17(p.v[i][1]),
            g17(p.v[i][2]),
            g17(p.mass[i])
        );
    }
    write_file(&dir.join(format!("atoms_{step}.liggghts")), &s)?;

    let rows = e.pair_rows();
    let mut s = String::with_capacity(300 * rows.len() + 600);
    header(&mut s, step, rows.len(), "ENTRIES", lo, hi);
    s.push_str("ITEM: ENTRIES");
    for k in 1..=14 {
        let _ = write!(s, " c_pgl[{k}]");
    }
    s.push_str(" \n");
    for r in &rows {
        let (xi, xj) = (p.x[r.i], p.x[r.j]);
        let (ri, rj) = (p.radius[r.i], p.radius[r.j]);
        let d = norm(sub(xi, xj));
        let delta = ri + rj - d;
        // Lens radius of the two undeformed spheres (compute_pair_gran_local.cpp).
        let a2 = -(d - ri - rj) * (d + ri - rj) * (d - ri + rj) * (d + ri + rj) / (4.0 * d * d);
        let area = std::f64::consts::PI * a2;
        let _ = writeln!(
            s,
            "{} {} {} {} {} {} {} {} 0 {} {} {} {} {} ",
            g17(xi[0]),
            g17(xi[1]),
            g17(xi[2]),
            g17(xj[0]),
            g17(xj[1]),
            g17(xj[2]),
            p.id[r.i],
            p.id[r.j],
            g17(r.force[0]),
            g17(r.force[1]),
            g17(r.force[2]),
            g17(area),
            g17(delta)
        );
    }
    write_file(&dir.join(format!("pairs_{step}.local")), &s)?;

    let rows: Vec<_> = e
        .wall_rows()
        .into_iter()
        .filter(|r| e.walls[r.wall].mesh_id.is_some())
        .collect();
    let mut s = String::with_capacity(300 * rows.len() + 600);
    header(&mut s, step, rows.len(), "ENTRIES", lo, hi);
    s.push_str("ITEM: ENTRIES");
    for k in 1..=14 {
        let _ = write!(s, " c_wgl[{k}]");
    }
    s.push_str(" \n");
    for r in &rows {
        let x = p.x[r.i];
        let rad = p.radius[r.i];
        let d = r.hit.r;
        let cp = r.hit.point;
        let _ = writeln!(
            s,
            "{} {} {} {} {} {} {} {} {} {} {} {} {} {} ",
            g17(cp[0]),
            g17(cp[1]),
            g17(cp[2]),
            g17(x[0]),
            g17(x[1]),
            g17(x[2]),
            e.walls[r.wall].mesh_id.unwrap_or(0),
            r.hit.tri,
            p.id[r.i],
            g17(r.force[0]),
            g17(r.force[1]),
            g17(r.force[2]),
            g17(std::f64::consts::PI * (rad * rad - d * d)),
            g17(rad - d)
        );
    }
    write_file(&dir.join(format!("walls_{step}.local")), &s)
}

/// Removes the frames (`atoms_N.liggghts`, `pairs_N.local`, `walls_N.local`, gzipped or not) of steps after
/// `step` in `dir`: a run resumed from a checkpoint at `step` writes its own, and must not
/// leave those of a longer run that was there.
pub fn remove_frames_after(dir: &Path, step: u64) -> Result<(), DemError> {
    let entries = std::fs::read_dir(dir).map_err(DemError::io(dir))?;
    for entry in entries {
        let path = entry.map_err(DemError::io(dir))?.path();
        let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
            continue;
        };
        // A frame gzipped since (rca process reads `X.gz` for `X`) is one too.
        let name = name.strip_suffix(".gz").unwrap_or(name);
        let frame = [
            ("atoms_", ".liggghts"),
            ("pairs_", ".local"),
            ("walls_", ".local"),
        ]
        .iter()
        .find_map(|(a, b)| name.strip_prefix(a)?.strip_suffix(b)?.parse::<u64>().ok());
        if frame.is_some_and(|n| n > step) {
            std::fs::remove_file(&path).map_err(DemError::io(&path))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::fmt_g;

    #[test]
    fn percent_g_like_c() {
        // Values and their C printf("%.17g") / ("%g") output.
        let cases: [(f64, usize, &str); 12] = [
            (0.015, 17, "0.014999999999999999"),
            (0.012723450247038661, 17, "0.012723450247038661"),
            (5.192_669_568_079_772e-6, 17, "5.1926695680797719e-06"),
            (3.469_446_951_953_614e-18, 17, "3.4694469519536142e-18"),
            (-0.11587903336912926, 17, "-0.11587903336912926"),
            (0.0, 17, "0"),
            (1.0, 17, "1"),
            (100000.0, 17, "100000"),
            (-0.06, 6, "-0.06"),
            (0.493013, 6, "0.493013"),
            (0.49301270189221935, 6, "0.493013"),
            (1e20, 6, "1e+20"),
        ];
        for (v, p, want) in cases {
            assert_eq!(fmt_g(v, p), want, "{v:e} %.{p}g");
        }
        assert_eq!(fmt_g(0.0001, 6), "0.0001");
        assert_eq!(fmt_g(0.00001, 6), "1e-05");
        assert_eq!(fmt_g(123456789.0, 6), "1.23457e+08");
    }
}
