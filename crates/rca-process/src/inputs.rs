//! Which files a run reads: the `DUMPS` argument and the scene's `[dump]` globs.

use std::path::{Path, PathBuf};

use rca_dump::{
    DEFAULT_PAIR_KEYWORDS, DEFAULT_WALL_KEYWORDS, DumpKind, LocalLayout, LocalSource, sniff_kind,
};
use rca_scene::Scene;

use crate::ProcessError;

/// The files of a run, resolved.
#[derive(Clone, Debug)]
pub struct Inputs {
    /// Directory the scene's globs are relative to.
    pub base: PathBuf,
    /// Atom dumps.
    pub atoms: Vec<PathBuf>,
    /// Pair contact dumps and their layout, if the scene names them.
    pub pairs: Option<(Vec<PathBuf>, LocalLayout)>,
    /// Wall contact dumps and their layout, if the scene names them.
    pub walls: Option<(Vec<PathBuf>, LocalLayout)>,
}

fn has_glob(s: &str) -> bool {
    s.contains(['*', '?', '['])
}

/// The files `pattern` (relative to `base`) matches, and the gzipped ones its `.gz` form
/// matches (a gzipped dump is read as the plain one; [`expand_all`] drops an `X.gz` whose `X`
/// is there too, so no frame is read twice).
fn expand(base: &Path, pattern: &str, key: &str) -> Result<Vec<PathBuf>, ProcessError> {
    let full = base.join(pattern);
    let text = full.to_string_lossy().into_owned();
    let escaped_base = glob::Pattern::escape(&base.to_string_lossy());
    let pat = if Path::new(pattern).is_absolute() {
        pattern.to_string()
    } else {
        format!("{escaped_base}/{pattern}")
    };
    let matches = |pat: &str| -> Result<Vec<PathBuf>, ProcessError> {
        Ok(glob::glob(pat)
            .map_err(|e| ProcessError::Input(format!("{key}: bad pattern {pattern:?}: {e}")))?
            .filter_map(Result::ok)
            .filter(|p| p.is_file())
            .collect())
    };
    let mut out = matches(&pat)?;
    if !pattern.ends_with(".gz") {
        out.extend(matches(&format!("{pat}.gz"))?);
    }
    if out.is_empty() {
        return Err(ProcessError::Input(format!(
            "{key} = {pattern:?} matches no file ({text})"
        )));
    }
    Ok(out)
}

/// Sorts and dedups `files`, and drops every `X.gz` whose `X` is there too (the same frames).
fn drop_gz_twins(files: &mut Vec<PathBuf>) {
    files.sort();
    files.dedup();
    let plain: std::collections::HashSet<PathBuf> = files
        .iter()
        .filter(|p| p.extension().is_none_or(|e| e != "gz"))
        .cloned()
        .collect();
    files.retain(|p| {
        p.extension().is_none_or(|e| e != "gz") || !plain.contains(&p.with_extension(""))
    });
}

fn expand_all(base: &Path, patterns: &[String], key: &str) -> Result<Vec<PathBuf>, ProcessError> {
    let mut out = Vec::new();
    for p in patterns {
        out.extend(expand(base, p, key)?);
    }
    drop_gz_twins(&mut out);
    Ok(out)
}

/// Where the scene file is by default for a `DUMPS` argument: `DUMPS/scene.toml` for a
/// directory, next to the file or the glob otherwise.
pub fn default_scene_path(dumps: &str) -> PathBuf {
    base_dir(dumps).join("scene.toml")
}

fn base_dir(dumps: &str) -> PathBuf {
    let p = Path::new(dumps);
    if p.is_dir() {
        return p.to_path_buf();
    }
    if p.is_file() || has_glob(dumps) {
        // The directory part before the first glob character.
        let mut dir = PathBuf::new();
        for comp in p.parent().map(Path::components).into_iter().flatten() {
            if has_glob(&comp.as_os_str().to_string_lossy()) {
                break;
            }
            dir.push(comp);
        }
        return if dir.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            dir
        };
    }
    p.to_path_buf()
}

/// [`resolve_inputs`] for several `DUMPS` arguments, as the shell gives an unquoted glob: one
/// is resolved as usual; several must be atom dump files, the contact dumps then found by the
/// scene's globs next to the first.
pub fn resolve_inputs_list(dumps: &[String], scene: &Scene) -> Result<Inputs, ProcessError> {
    let Some((first, rest)) = dumps.split_first() else {
        return Err(ProcessError::Input("no dumps given".into()));
    };
    let mut inputs = resolve_inputs(first, scene)?;
    if rest.is_empty() {
        return Ok(inputs);
    }
    for d in dumps {
        if !Path::new(d).is_file() {
            return Err(ProcessError::Input(format!(
                "{d}: not a file; several DUMPS arguments (a glob the shell expanded) must all be atom dump files"
            )));
        }
        if sniff_kind(Path::new(d))? == Some(DumpKind::Local) {
            return Err(ProcessError::Input(format!(
                "{d}: a dump local (contacts), not an atom dump; the DUMPS arguments are the atom dumps, the contact dumps are named in the scene ([dump] pair_contacts, wall_contacts)"
            )));
        }
    }
    inputs.atoms = dumps.iter().map(PathBuf::from).collect();
    inputs.atoms.sort();
    inputs.atoms.dedup();
    Ok(inputs)
}

/// Resolves the `DUMPS` argument (a directory, a file or a glob) and the scene's globs.
pub fn resolve_inputs(dumps: &str, scene: &Scene) -> Result<Inputs, ProcessError> {
    let p = Path::new(dumps);
    let base = base_dir(dumps);
    let atoms = if p.is_dir() {
        match &scene.dump.atoms {
            Some(globs) => expand_all(&base, globs, "dump.atoms")?,
            None => {
                let mut found = Vec::new();
                let entries = std::fs::read_dir(p)
                    .map_err(|e| ProcessError::Input(format!("{}: {e}", p.display())))?;
                for entry in entries.flatten() {
                    let f = entry.path();
                    if f.is_file() && sniff_kind(&f)? == Some(DumpKind::Atoms) {
                        found.push(f);
                    }
                }
                found.sort();
                if found.is_empty() {
                    return Err(ProcessError::Input(format!(
                        "{}: no LIGGGHTS atom dump (dump custom) found; name them with [dump] atoms = [\"glob\"] in the scene",
                        p.display()
                    )));
                }
                found
            }
        }
    } else if p.is_file() {
        vec![p.to_path_buf()]
    } else if has_glob(dumps) {
        let mut v: Vec<PathBuf> = glob::glob(dumps)
            .map_err(|e| ProcessError::Input(format!("bad pattern {dumps:?}: {e}")))?
            .filter_map(Result::ok)
            .filter(|f| f.is_file())
            .collect();
        v.sort();
        if v.is_empty() {
            return Err(ProcessError::Input(format!("{dumps:?} matches no file")));
        }
        v
    } else {
        return Err(ProcessError::Input(format!(
            "{dumps}: no such file or directory"
        )));
    };
    let layout = |source, kw: &Option<Vec<String>>, default: &[&str], key: &str| {
        let kws: Vec<String> = match kw {
            Some(k) => k.clone(),
            None => default.iter().map(|s| s.to_string()).collect(),
        };
        LocalLayout::from_keywords(source, &kws)
            .map_err(|m| ProcessError::Input(format!("{}: dump.{key}: {m}", scene.path.display())))
    };
    let pairs = match &scene.dump.pair_contacts {
        Some(g) => Some((
            expand_all(&base, g, "dump.pair_contacts")?,
            layout(
                LocalSource::Pair,
                &scene.dump.pair_keywords,
                DEFAULT_PAIR_KEYWORDS,
                "pair_keywords",
            )?,
        )),
        None => None,
    };
    let walls = match &scene.dump.wall_contacts {
        Some(g) => {
            let l = layout(
                LocalSource::Wall,
                &scene.dump.wall_keywords,
                DEFAULT_WALL_KEYWORDS,
                "wall_keywords",
            )?;
            if l.delta.is_none() && l.pos.is_none() {
                return Err(ProcessError::Input(format!(
                    "{}: dump.wall_keywords must include \"delta\" (or \"pos\") to know each wall contact's overlap",
                    scene.path.display()
                )));
            }
            Some((expand_all(&base, g, "dump.wall_contacts")?, l))
        }
        None => None,
    };
    Ok(Inputs {
        base,
        atoms,
        pairs,
        walls,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `X.gz` is dropped where `X` is there, whatever pattern found both; kept alone.
    #[test]
    fn gz_twins_are_read_once() {
        let mut v: Vec<PathBuf> = [
            "d/atoms_2.liggghts.gz",
            "d/atoms_1.liggghts",
            "d/atoms_1.liggghts.gz",
            "d/atoms_1.liggghts",
            "d/pairs.local.gz",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        drop_gz_twins(&mut v);
        let want: Vec<PathBuf> = [
            "d/atoms_1.liggghts",
            "d/atoms_2.liggghts.gz",
            "d/pairs.local.gz",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        assert_eq!(v, want);
    }
}
