//! `rca check` and `rca inspect`: what a scene resolves to on the first frame, and what a dump
//! file holds — read-only summaries for a user setting up a run.

use std::fmt::Write as _;
use std::path::Path;

use rca_dump::{DumpKind, FrameReader};
use rca_scene::Scene;

use crate::frame::{ContactCache, FrameConfig, FrameInput, Mode, evaluate, parse_frame};
use crate::inputs::Inputs;
use crate::{ProcessError, Status};

/// What `rca check` found on the first frame: the report as printed, and how many of its
/// findings are errors (a run would give wrong or no resistances).
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// The report, one finding per line.
    pub text: String,
    /// Findings that are errors (`rca check` exits 2 when there is one).
    pub errors: usize,
}

/// A text report of the first frame of `inputs` under `scene`: files found, particles per
/// material (and types no material claims), particles touching each surface, and, for each
/// mode, whether it connects and its resistance.
pub fn check_first_frame(
    scene: &Scene,
    inputs: &Inputs,
    modes: &[Mode],
) -> Result<CheckReport, ProcessError> {
    let mut out = String::new();
    let mut errors = 0;
    let _ = writeln!(out, "scene: {}", scene.path.display());
    let _ = writeln!(out, "atom dumps: {} file(s)", inputs.atoms.len());
    for (what, l) in [("pair", &inputs.pairs), ("wall", &inputs.walls)] {
        match l {
            Some((files, _)) => {
                let _ = writeln!(out, "{what} contact dumps: {} file(s)", files.len());
            }
            None => {
                let _ = writeln!(
                    out,
                    "{what} contact dumps: none (contacts found from geometry)"
                );
            }
        }
    }
    let mut series = rca_dump::DumpSeries::open(inputs.atoms.clone())?;
    let Some((raw, _)) = series.next_frame()? else {
        let _ = writeln!(out, "no frames");
        return Ok(CheckReport { text: out, errors });
    };
    let first_local = |files: &Option<(Vec<std::path::PathBuf>, rca_dump::LocalLayout)>| -> Result<Option<rca_dump::RawFrame>, ProcessError> {
        let Some((files, _)) = files else { return Ok(None) };
        let mut s = rca_dump::DumpSeries::open(files.clone())?;
        while let Some((f, _)) = s.next_frame()? {
            if f.timestep == raw.timestep {
                return Ok(Some(f));
            }
            if f.timestep > raw.timestep {
                break;
            }
        }
        Err(ProcessError::Frame {
            path: raw.path.to_path_buf(),
            timestep: raw.timestep,
            msg: "a contact dump has no frame for this timestep".to_string(),
        })
    };
    let input = FrameInput {
        pairs: first_local(&inputs.pairs)?,
        walls: first_local(&inputs.walls)?,
        atoms: raw,
    };
    let type_radius = crate::frame::type_radii(scene);
    let cfg = FrameConfig {
        pair_layout: inputs.pairs.as_ref().map(|(_, l)| l),
        wall_layout: inputs.walls.as_ref().map(|(_, l)| l),
        solve: rca_solver::SolveOptions::default(),
        cache: None,
        fields: false,
        type_radius: &type_radius,
        periodic: scene.dump.periodic,
        export_matrix: None,
    };
    let parsed = parse_frame(&cfg, &input)?;
    let atoms = &parsed.atoms;
    let _ = writeln!(
        out,
        "first frame: timestep {} in {}, {} particles",
        atoms.timestep,
        atoms.path.display(),
        atoms.ids.len()
    );
    if describe_materials(&mut out, scene, atoms) {
        errors += 1;
        return Ok(CheckReport { text: out, errors });
    }
    let mut cache = ContactCache::default();
    errors += describe_surfaces(&mut out, scene, modes, &parsed, &mut cache)?;
    if modes.is_empty() {
        let _ = writeln!(
            out,
            "  no conduction mode to try: pass --pair CATHODE:ANODE, or give [report.modes.\"CATHODE:ANODE\"] in the scene"
        );
        return Ok(CheckReport { text: out, errors });
    }
    let (res, _) = evaluate(&cfg, scene, modes, &parsed, &mut cache)?;
    let _ = writeln!(
        out,
        "  {} conductive particles, {} conductive contacts",
        res.n_conductive, res.n_contacts
    );
    describe_modes(&mut out, modes, &res);
    Ok(CheckReport { text: out, errors })
}

/// Particles per material in the first frame; `true` (an error, said) when some atom type
/// has no material.
fn describe_materials(out: &mut String, scene: &Scene, atoms: &rca_dump::AtomFrame) -> bool {
    let mut per_type: std::collections::BTreeMap<u32, usize> = Default::default();
    for &t in &atoms.types {
        *per_type.entry(t).or_default() += 1;
    }
    for (k, m) in scene.materials.iter().enumerate() {
        let n: usize = per_type
            .iter()
            .filter(|(t, _)| scene.material_of_type(**t) == Some(k))
            .map(|(_, n)| n)
            .sum();
        let sigma = m
            .conductivity
            .map_or("insulator".to_string(), |s| format!("σ = {s} S/m"));
        let _ = writeln!(
            out,
            "  material {:<12} types {:?}: {n} particles ({sigma})",
            m.name, m.types
        );
        if n == 0 {
            let _ = writeln!(
                out,
                "    note: no particle of this material in the first frame"
            );
        }
    }
    let unknown: Vec<String> = per_type
        .iter()
        .filter(|(t, _)| scene.material_of_type(**t).is_none())
        .map(|(t, n)| format!("type {t} ({n} particles)"))
        .collect();
    if !unknown.is_empty() {
        let _ = writeln!(
            out,
            "  error: atom types no material lists: {}",
            unknown.join(", ")
        );
        return true;
    }
    false
}

/// Conductive particles touching each surface; the number of errors (a surface of a mode
/// checked that nothing touches).
fn describe_surfaces(
    out: &mut String,
    scene: &Scene,
    modes: &[Mode],
    parsed: &crate::ParsedFrame,
    cache: &mut ContactCache,
) -> Result<usize, ProcessError> {
    let mut errors = 0;
    // Every surface, touched by conductive particles.
    let all: Vec<Mode> = scene
        .surfaces
        .keys()
        .map(|s| Mode {
            cathode: s.clone(),
            anode: s.clone(),
        })
        .collect();
    let touching = cache.surface_counts(scene, &all, parsed)?;
    for (name, n) in &touching {
        let _ = writeln!(
            out,
            "  surface {name:<16} touched by {n} conductive particles"
        );
    }
    // A surface of a mode that nothing touches makes every row of the mode open.
    // (An error for the surfaces of the modes checked, a warning for the others.)
    for (name, n) in &touching {
        if *n == 0 {
            let used = modes.iter().any(|m| &m.cathode == name || &m.anode == name);
            errors += usize::from(used);
            let _ = writeln!(
                out,
                "  {}: surface {name} is touched by no conductive particle{} (check its mesh index or shape)",
                if used { "error" } else { "warning" },
                if used {
                    ": its modes are open circuits"
                } else {
                    ""
                }
            );
        }
    }
    Ok(errors)
}

/// What each mode's solve of the first frame gave.
fn describe_modes(out: &mut String, modes: &[Mode], res: &crate::FrameResult) {
    for (m, r) in modes.iter().zip(&res.modes) {
        let what = match r.status {
            Status::Ok => format!(
                "connects: {} unknowns, R = {} Ω (full furnace {} Ω)",
                r.n_network,
                crate::fmt_f64(r.resistance_ohm.unwrap_or(f64::NAN)),
                crate::fmt_f64(r.resistance_full_ohm.unwrap_or(f64::NAN))
            ),
            Status::Open => "does NOT connect (open circuit)".to_string(),
            Status::Short => "short: a particle is ideally attached to both".to_string(),
            Status::Inaccurate => "connects, but the solve missed the tolerance".to_string(),
            Status::Error => "error".to_string(),
        };
        let _ = writeln!(out, "  mode {}: {what}", m.name());
    }
}

/// A text report of what dump `path` holds: kind, frames, timesteps, rows, columns.
pub fn inspect_file(path: &Path) -> Result<String, ProcessError> {
    let mut out = String::new();
    let size = std::fs::metadata(path)
        .map_err(|e| ProcessError::Input(format!("{}: {e}", path.display())))?
        .len();
    let mut frames = 0usize;
    let mut first: Option<rca_dump::Header> = None;
    let mut last_step = 0u64;
    let (mut min_rows, mut max_rows) = (usize::MAX, 0usize);
    let mut columns_change = None;
    let mut vtk = false;
    // Frames whose timestep does not come after the one before: (line, timestep, previous).
    let mut restarts: Vec<(usize, u64, u64)> = Vec::new();
    for f in FrameReader::open(path)? {
        let f = f?;
        vtk |= f.format == rca_dump::FrameFormat::Vtk;
        if frames > 0 && f.timestep <= last_step {
            restarts.push((f.first_line, f.timestep, last_step));
        }
        let h = f.header()?;
        frames += 1;
        last_step = h.timestep;
        min_rows = min_rows.min(h.n_rows);
        max_rows = max_rows.max(h.n_rows);
        match &first {
            None => first = Some(h),
            Some(h0) if h0.columns != h.columns && columns_change.is_none() => {
                columns_change = Some(h.timestep);
            }
            _ => {}
        }
    }
    let _ = writeln!(out, "{}: {size} bytes", path.display());
    let Some(h) = first else {
        let _ = writeln!(out, "  no frames");
        return Ok(out);
    };
    let kind = match h.kind {
        DumpKind::Atoms if vtk => {
            "VTK particle file (timestep from the file name, box from its bounding-box companion or the particles)"
        }
        DumpKind::Atoms => "atom dump (dump custom)",
        DumpKind::Local => "local dump (contacts)",
    };
    let _ = writeln!(
        out,
        "  {kind}, {frames} frame(s), timesteps {}..{last_step}",
        h.timestep
    );
    for (line, t, before) in restarts.iter().take(5) {
        let _ = writeln!(
            out,
            "  note: the timesteps restart at line {line}: {t} after {before} (a restarted run, or reset_timestep?); rca process reads the frames from there on and leaves out the earlier frames at timestep {t} or later"
        );
    }
    if restarts.len() > 5 {
        let _ = writeln!(out, "  ({} restarts in all)", restarts.len());
    }
    let _ = writeln!(
        out,
        "  rows per frame: {}",
        if min_rows == max_rows {
            min_rows.to_string()
        } else {
            format!("{min_rows}..{max_rows}")
        }
    );
    let b = &h.box_bounds;
    let _ = writeln!(
        out,
        "  box {} : x [{}, {}] y [{}, {}] z [{}, {}]",
        b.flags.join(" "),
        b.bounds[0][0],
        b.bounds[0][1],
        b.bounds[1][0],
        b.bounds[1][1],
        b.bounds[2][0],
        b.bounds[2][1]
    );
    let _ = writeln!(
        out,
        "  columns ({}): {}",
        h.columns.len(),
        h.columns.join(" ")
    );
    if let Some(t) = columns_change {
        let _ = writeln!(out, "  warning: the columns change at timestep {t}");
    }
    Ok(out)
}
