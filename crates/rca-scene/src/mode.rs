//! Conduction modes: which surface is at 1 V and which at 0 V. Parsed and checked here, once,
//! for the command line (`--pair`, `--cathode/--anode`) and the scene's `[report.modes]`.

use crate::Scene;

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

    /// Parses `CATHODE:ANODE`: two non-empty surface names, one colon.
    pub fn parse(s: &str) -> Result<Mode, String> {
        match s.split_once(':') {
            Some((c, a)) if !c.is_empty() && !a.is_empty() && !a.contains(':') => Ok(Mode {
                cathode: c.to_string(),
                anode: a.to_string(),
            }),
            _ => Err(format!(
                "{s:?}: name a conduction mode as CATHODE:ANODE, e.g. electrode:base"
            )),
        }
    }
}

impl Scene {
    /// Checks modes against the scene: surfaces it defines, two different ones per mode, no
    /// mode twice.
    pub fn check_modes(&self, modes: &[Mode]) -> Result<(), String> {
        for (k, m) in modes.iter().enumerate() {
            self.surface(&m.cathode)?;
            self.surface(&m.anode)?;
            if m.cathode == m.anode {
                return Err(format!(
                    "cathode and anode are both {:?}; name two different surfaces",
                    m.cathode
                ));
            }
            if modes[..k].contains(m) {
                return Err(format!("the mode {} is given twice", m.name()));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }
}
