//! Conduction modes: which surface is at 1 V and which at 0 V. Parsed and checked here, once,
//! for the command line (`--pair`, `--cathode/--anode`) and the scene's `[report.modes]`.

use crate::{Scene, SceneError};

/// A conduction mode: the surface at 1 V and the one at 0 V.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Mode {
    /// Surface at 1 V.
    pub cathode: String,
    /// Surface at 0 V.
    pub anode: String,
}

impl Mode {
    /// `CATHODE:ANODE`.
    pub fn name(&self) -> String {
        format!("{}:{}", self.cathode, self.anode)
    }

    /// `CATHODE-ANODE`: the mode in file and directory names (`--vtk`, `--export-matrix`).
    /// Two modes can share it when a surface name holds a `-` (`a-b:c`, `a:b-c`): writers
    /// check with [`Mode::stems_collide`].
    pub fn file_stem(&self) -> String {
        format!("{}-{}", self.cathode, self.anode)
    }

    /// The first file stem that two of `modes` share, if any.
    pub fn stems_collide(modes: &[Mode]) -> Option<String> {
        let stems: Vec<String> = modes.iter().map(Mode::file_stem).collect();
        (0..stems.len())
            .find(|&k| stems[..k].contains(&stems[k]))
            .map(|k| stems[k].clone())
    }

    /// Parses `CATHODE:ANODE`: two non-empty surface names, one colon (else
    /// [`SceneError::ModeSyntax`]).
    pub fn parse(s: &str) -> Result<Mode, SceneError> {
        match s.split_once(':') {
            Some((c, a)) if !c.is_empty() && !a.is_empty() && !a.contains(':') => Ok(Mode {
                cathode: c.to_string(),
                anode: a.to_string(),
            }),
            _ => Err(SceneError::ModeSyntax(s.to_string())),
        }
    }
}

impl Scene {
    /// Checks modes against the scene: surfaces it defines, two different ones per mode, no
    /// mode twice.
    pub fn check_modes(&self, modes: &[Mode]) -> Result<(), SceneError> {
        for (k, m) in modes.iter().enumerate() {
            self.surface(&m.cathode)?;
            self.surface(&m.anode)?;
            if m.cathode == m.anode {
                return Err(SceneError::SameSurface(m.cathode.clone()));
            }
            if modes[..k].contains(m) {
                return Err(SceneError::DuplicateMode(m.clone()));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_stems_and_their_collisions() {
        let m = |s: &str| Mode::parse(s).unwrap();
        assert_eq!(m("electrode:base").file_stem(), "electrode-base");
        assert_eq!(Mode::stems_collide(&[m("a:b"), m("b:a")]), None);
        assert_eq!(
            Mode::stems_collide(&[m("x:y"), m("a-b:c"), m("a:b-c")]),
            Some("a-b-c".to_string())
        );
    }

    #[test]
    fn modes_parse() {
        let m = Mode::parse("electrode:base").unwrap();
        assert_eq!(
            (m.cathode.as_str(), m.anode.as_str()),
            ("electrode", "base")
        );
        assert_eq!(m.name(), "electrode:base");
        for bad in ["electrode", ":base", "a:", "a:b:c", ""] {
            assert!(Mode::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(
            Mode::parse("a:b:c").unwrap_err().to_string(),
            "\"a:b:c\": name a conduction mode as CATHODE:ANODE, e.g. electrode:base"
        );
    }

    #[test]
    fn modes_are_checked_against_the_scene() {
        let scene = Scene::parse(
            "[surfaces.a]\nplane = { point = [0,0,0], normal = [0,0,1] }\n[surfaces.b]\nplane = { point = [0,0,1], normal = [0,0,-1] }\n",
            std::path::Path::new("s.toml"),
        )
        .unwrap();
        let m = |s: &str| Mode::parse(s).unwrap();
        assert!(scene.check_modes(&[m("a:b"), m("b:a")]).is_ok());
        for (modes, msg) in [
            (
                vec![m("a:c")],
                "s.toml: no surface named \"c\"; the scene defines a, b",
            ),
            (
                vec![m("a:a")],
                "cathode and anode are both \"a\"; name two different surfaces",
            ),
            (vec![m("a:b"), m("a:b")], "the mode a:b is given twice"),
        ] {
            assert_eq!(scene.check_modes(&modes).unwrap_err().to_string(), msg);
        }
    }
}
