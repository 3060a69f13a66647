//! Sweeps: one scene parameter set to a list of values (`rca sweep --set KEY=VALUES`).
//!
//! A variant is the scene file with one key replaced, validated exactly as the file itself is,
//! so a sweep value that would not make a valid scene is rejected the same way.

use std::path::Path;

use crate::{Scene, SceneError};

/// One swept parameter: its full key path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// Key path in the scene file, e.g. `materials.reductant.conductivity`.
    pub key: String,
    /// Values, in the order given.
    pub values: Vec<f64>,
}

/// Parses `KEY=VALUES`. `KEY` is a full key path (`materials.reductant.conductivity`) or
/// starts with a material or surface name (`reductant.conductivity`); `VALUES` is a
/// comma-separated list (`250e6,400e6,1e9`), `A..B:N` (N evenly spaced values from A to B,
/// both included) or `A..B:N:log` (evenly spaced in log).
///
/// Errors are [`SceneError::SweepSyntax`] and [`SceneError::SweepValues`].
pub fn parse_sweep(scene: &Scene, spec: &str) -> Result<SweepSpec, SceneError> {
    let (key, values) = spec
        .split_once('=')
        .ok_or_else(|| SceneError::SweepSyntax(spec.to_string()))?;
    let key = key.trim();
    let first = key.split('.').next().unwrap_or_default();
    let key = if scene.materials.iter().any(|m| m.name == first) {
        format!("materials.{key}")
    } else if scene.surfaces.contains_key(first) {
        format!("surfaces.{key}")
    } else {
        key.to_string()
    };
    let values = parse_values(values.trim()).map_err(|reason| SceneError::SweepValues {
        spec: spec.to_string(),
        reason,
    })?;
    Ok(SweepSpec { key, values })
}

/// The unit of a scene key's value, for axis labels: `S/m`, `Pa`, `m`, `s`, `Ω·m²`,
/// `dimensionless`, or `None` for a key this table does not know. The units are those of
/// docs/scene.md; a key is matched by its last part (and a film by its table).
pub fn key_unit(key: &str) -> Option<&'static str> {
    let mut parts = key.split('.');
    let first = parts.next().unwrap_or_default();
    let last = key.rsplit('.').next().unwrap_or_default();
    if first == "network" && parts.next() == Some("films") {
        return Some("Ω·m²");
    }
    Some(match last {
        "conductivity" => "S/m",
        "youngs_modulus" | "sim_youngs_modulus" => "Pa",
        "poisson_ratio" | "sim_poisson_ratio" => "dimensionless",
        "length_scale" | "parallel" | "series" | "contact_mismatch_tolerance" => "dimensionless",
        "dt" => "s",
        // Lengths: a material's radius and the scalar ones of the surfaces' geometry.
        "radius" | "tip_z" => "m",
        _ => return None,
    })
}

/// Why a value list does not parse ([`parse_values`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValuesError {
    /// A value that is not a number.
    #[error("{0:?} is not a number")]
    NotANumber(String),
    /// A value that is infinite or NaN.
    #[error("{0:?} is not a finite number")]
    NotFinite(String),
    /// `A..B` without `:N`.
    #[error("a range needs a count: A..B:N")]
    NoCount,
    /// The `N` of `A..B:N` is not a whole number.
    #[error("the count of A..B:N must be a whole number")]
    BadCount,
    /// A spacing other than `log` after `A..B:N:`.
    #[error("unknown range spacing {0:?}; only \"log\" is known")]
    UnknownSpacing(String),
    /// More parts after `A..B:N:log`.
    #[error("expected A..B:N or A..B:N:log")]
    ExtraParts,
    /// A range of fewer than 2 values.
    #[error("a range needs at least 2 values")]
    TooFew,
    /// A range of more values than a sweep takes.
    #[error("a range has at most {MAX_RANGE_VALUES} values, not {0}")]
    TooMany(usize),
    /// A log range with an end that is not positive.
    #[error("a log range needs positive ends")]
    LogEnds,
}

fn number(s: &str) -> Result<f64, ValuesError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| ValuesError::NotANumber(s.to_string()))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ValuesError::NotFinite(s.to_string()))
    }
}

/// Most values of an `A..B:N` range (each value is a whole run over the frames; the cap
/// keeps a mistyped `N` from exhausting memory before anything runs).
const MAX_RANGE_VALUES: usize = 1_000_000;

/// Parses a value list (see [`parse_sweep`]).
pub fn parse_values(s: &str) -> Result<Vec<f64>, ValuesError> {
    let Some((a, rest)) = s.split_once("..") else {
        return s.split(',').map(number).collect();
    };
    let mut parts = rest.split(':');
    let b = number(parts.next().unwrap_or_default())?;
    let a = number(a)?;
    let n: usize = parts
        .next()
        .ok_or(ValuesError::NoCount)?
        .trim()
        .parse()
        .map_err(|_| ValuesError::BadCount)?;
    let log = match parts.next() {
        None => false,
        Some("log") => true,
        Some(o) => return Err(ValuesError::UnknownSpacing(o.to_string())),
    };
    if parts.next().is_some() {
        return Err(ValuesError::ExtraParts);
    }
    if n < 2 {
        return Err(ValuesError::TooFew);
    }
    if n > MAX_RANGE_VALUES {
        return Err(ValuesError::TooMany(n));
    }
    if log && !(a > 0.0 && b > 0.0) {
        return Err(ValuesError::LogEnds);
    }
    Ok((0..n)
        .map(|k| {
            let t = k as f64 / (n - 1) as f64;
            if k == 0 {
                a
            } else if k == n - 1 {
                b
            } else if log {
                (a.ln() + t * (b.ln() - a.ln())).exp()
            } else {
                a + t * (b - a)
            }
        })
        .collect())
}

impl Scene {
    /// The scene of `text` (from `path`) with the key path `key` set to `value`.
    pub fn parse_with(text: &str, path: &Path, key: &str, value: f64) -> Result<Scene, SceneError> {
        let parse = |message: String| SceneError::Parse {
            path: path.to_path_buf(),
            message,
        };
        let mut doc: toml::Table = toml::from_str(text).map_err(|e| parse(e.to_string()))?;
        let doc_names: std::collections::BTreeMap<&str, Vec<String>> = ["materials", "surfaces"]
            .into_iter()
            .map(|t| {
                let v = match doc.get(t) {
                    Some(toml::Value::Table(x)) => x.keys().cloned().collect(),
                    _ => Vec::new(),
                };
                (t, v)
            })
            .collect();
        let parts: Vec<&str> = key.split('.').collect();
        let (last, tables) = parts
            .split_last()
            .ok_or_else(|| parse("empty key".to_string()))?;
        let mut table = &mut doc;
        for (k, part) in tables.iter().enumerate() {
            let here = parts[..=k].join(".");
            table = match table.get_mut(*part) {
                Some(toml::Value::Table(t)) => t,
                Some(_) => return Err(parse(format!("{here} is not a table"))),
                None => {
                    // Name the tables a shorthand could have meant.
                    let names = |t: &str| -> String {
                        match doc_names.get(t) {
                            Some(v) if !v.is_empty() => v.join(", "),
                            _ => "none".to_string(),
                        }
                    };
                    return Err(parse(if k == 0 {
                        format!(
                            "cannot set {key}: the scene has no [{here}] table, and no material or surface is called {here:?} (materials: {}; surfaces: {})",
                            names("materials"),
                            names("surfaces")
                        )
                    } else {
                        format!("cannot set {key}: the scene has no [{here}]")
                    }));
                }
            };
        }
        match table.get(*last) {
            None | Some(toml::Value::Float(_)) | Some(toml::Value::Integer(_)) => {}
            Some(_) => return Err(parse(format!("{key} is not a number in the scene"))),
        }
        table.insert(last.to_string(), toml::Value::Float(value));
        let text = toml::to_string(&doc).map_err(|e| parse(e.to_string()))?;
        Scene::parse(&text, path).map_err(|e| match e {
            SceneError::Parse { path, message } | SceneError::Invalid { path, message } => {
                SceneError::Invalid {
                    path,
                    message: format!("with {key} = {value}: {message}"),
                }
            }
            e => e,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_of_keys() {
        for (key, unit) in [
            ("materials.reductant.conductivity", Some("S/m")),
            ("materials.ore.youngs_modulus", Some("Pa")),
            (
                "surfaces.electrode.sim_poisson_ratio",
                Some("dimensionless"),
            ),
            ("simulation.youngs_modulus", Some("Pa")),
            ("network.films.\"coke:electrode\"", Some("Ω·m²")),
            ("network.scale.length_scale", Some("dimensionless")),
            ("dump.dt", Some("s")),
            ("materials.coke.radius", Some("m")),
            ("surfaces.electrode.electrode.tip_z", Some("m")),
            ("materials.coke.colour", None),
        ] {
            assert_eq!(key_unit(key), unit, "{key}");
        }
    }

    #[test]
    fn value_lists() {
        assert_eq!(parse_values("1,2.5,4e3").unwrap(), vec![1.0, 2.5, 4000.0]);
        assert_eq!(
            parse_values("2500..10000:4").unwrap(),
            vec![2500.0, 5000.0, 7500.0, 10000.0]
        );
        let l = parse_values("1e2..1e4:3:log").unwrap();
        assert!((l[1] - 1e3).abs() < 1e-9 && l[2] == 1e4);
        for bad in [
            "",
            "1..2",
            "1..2:1",
            "a,b",
            "1..2:3:lin",
            "-1..2:3:log",
            "inf",
        ] {
            assert!(parse_values(bad).is_err(), "{bad}");
        }
        for (bad, msg) in [
            ("a,b", "\"a\" is not a number"),
            ("inf", "\"inf\" is not a finite number"),
            ("1..2", "a range needs a count: A..B:N"),
            ("1..2:x", "the count of A..B:N must be a whole number"),
            (
                "1..2:3:lin",
                "unknown range spacing \"lin\"; only \"log\" is known",
            ),
            ("1..2:3:log:x", "expected A..B:N or A..B:N:log"),
            ("1..2:1", "a range needs at least 2 values"),
            (
                "1..2:1000001",
                "a range has at most 1000000 values, not 1000001",
            ),
            ("-1..2:3:log", "a log range needs positive ends"),
        ] {
            assert_eq!(parse_values(bad).unwrap_err().to_string(), msg, "{bad}");
        }
    }

    /// `A..B:N` reserved N values before checking N: `1..2:99999999999` aborted the process
    /// (allocation failure) and `1..2:4611686018427387904` panicked (`capacity overflow`).
    /// Found by the `fuzz/` scene target (its `# --set SPEC` line).
    #[test]
    fn huge_range_count_is_an_error() {
        for n in [
            "4611686018427387904",
            "99999999999",
            "18446744073709551615",
            "1000001",
        ] {
            let e = parse_values(&format!("1..2:{n}")).unwrap_err().to_string();
            assert!(e.contains("at most"), "{e}");
        }
        assert_eq!(parse_values("0..1:1000000").unwrap().len(), 1_000_000);
    }

    const SCENE: &str = "[materials.coke]\ntypes = [1]\nconductivity = 5000.0\n\n[surfaces.base]\nplane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }\n";

    #[test]
    fn variants_are_validated_scenes() {
        let p = Path::new("scene.toml");
        let base = Scene::parse(SCENE, p).unwrap();
        let s = parse_sweep(&base, "coke.conductivity=1,2").unwrap();
        assert_eq!(s.key, "materials.coke.conductivity");
        assert_eq!(
            parse_sweep(&base, "coke.conductivity")
                .unwrap_err()
                .to_string(),
            "--set \"coke.conductivity\": expected KEY=VALUES, e.g. reductant.conductivity=2500..10000:7"
        );
        assert_eq!(
            parse_sweep(&base, "coke.conductivity=1..2")
                .unwrap_err()
                .to_string(),
            "--set \"coke.conductivity=1..2\": a range needs a count: A..B:N"
        );
        let v = Scene::parse_with(SCENE, p, &s.key, 2.0).unwrap();
        assert_eq!(v.materials[0].conductivity, Some(2.0));
        // A value the scene would reject is rejected, naming the setting.
        let e = Scene::parse_with(SCENE, p, &s.key, -1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("with materials.coke.conductivity = -1"), "{e}");
        // Unknown tables and keys.
        assert!(Scene::parse_with(SCENE, p, "materials.ore.conductivity", 1.0).is_err());
        let e = Scene::parse_with(SCENE, p, "materials.coke.conductivty", 1.0).unwrap_err();
        assert!(e.to_string().contains("conductivty"), "{e}");
    }
}
