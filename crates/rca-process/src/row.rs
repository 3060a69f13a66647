//! One output row per timestep, and its CSV form.

/// Seconds spent in each stage of one frame (wall clock, one thread).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Parsing the frame's dumps, s.
    pub parse_s: f64,
    /// Contacts and conductances, s.
    pub contacts_s: f64,
    /// Graph connectivity and pruning, s.
    pub graph_s: f64,
    /// Assembly, factorisation and solve, s.
    pub solve_s: f64,
}

/// What a row's resistance means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Solved to the requested accuracy.
    Ok,
    /// No conductive path: resistance `inf`.
    Open,
    /// A particle is ideally attached to both electrodes: resistance 0.
    Short,
    /// The solver could not reach the requested accuracy; no resistance is written.
    Inaccurate,
    /// The frame could not be processed (bad input; the message is in the run's warnings).
    Error,
}

impl Status {
    /// The CSV word.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Open => "open",
            Status::Short => "short",
            Status::Inaccurate => "inaccurate",
            Status::Error => "error",
        }
    }
}

/// The result of one conduction mode at one timestep.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeResult {
    /// Model resistance between cathode and anode in Ω (`inf` for an open circuit; `None`
    /// when the solve did not reach the requested accuracy).
    pub resistance_ohm: Option<f64>,
    /// `resistance_ohm · series / (parallel · length_scale)` in Ω.
    pub resistance_full_ohm: Option<f64>,
    /// Whether a conductive path joins the electrodes.
    pub connected: bool,
    /// What the resistance means.
    pub status: Status,
    /// Conductive particles touching the cathode.
    pub n_cathode: usize,
    /// Conductive particles touching the anode.
    pub n_anode: usize,
    /// Unknowns solved (after dropping floating components and dangling trees).
    pub n_network: usize,
    /// Contacts handled by the deep-overlap policy (pairs and this mode's walls).
    pub n_deep: usize,
    /// Solver used (`None` when nothing was solved).
    pub solver: Option<rca_solver::Method>,
    /// Estimated relative error of the resistance.
    pub error_estimate: Option<f64>,
    /// `|I_cathode − I_anode| / I`; empty for an open circuit.
    pub current_imbalance: Option<f64>,
    /// Relative backward error of the solve; empty for an open circuit.
    pub residual: Option<f64>,
}

/// The result for one timestep: what the modes share, and one [`ModeResult`] per mode.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameResult {
    /// DEM step.
    pub timestep: u64,
    /// `timestep · dt` in s, when the scene gives `dt`.
    pub time_s: Option<f64>,
    /// Particles in the frame.
    pub n_particles: usize,
    /// Particles of a conductive material.
    pub n_conductive: usize,
    /// Contacts between two conductive particles.
    pub n_contacts: usize,
    /// One result per mode, in the order the modes were given.
    pub modes: Vec<ModeResult>,
    /// Stage timings (all modes).
    pub timings: Timings,
}

/// How rows are laid out when there are several modes (or a sweep).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Layout {
    /// One line per timestep; each mode's columns prefixed `CATHODE:ANODE/`. With one mode,
    /// the columns carry no prefix ([`CSV_COLUMNS`]).
    #[default]
    Wide,
    /// One line per timestep and mode, with a `mode` column.
    Long,
}

/// Columns of one mode, in order.
pub const MODE_COLUMNS: &[&str] = &[
    "resistance_ohm",
    "resistance_full_ohm",
    "connected",
    "n_cathode",
    "n_anode",
    "n_network",
    "n_deep",
    "current_imbalance",
    "residual",
    "status",
    "solver",
    "error_estimate",
];

/// Columns every layout starts with (after `timestep, time_s` and any key columns).
pub const FRAME_COLUMNS: &[&str] = &["n_particles", "n_conductive", "n_contacts"];

/// The CSV writer's view of a run: which modes, which layout, which extra columns.
#[derive(Clone, Debug)]
pub struct Table {
    /// Mode names (`CATHODE:ANODE`), in order.
    pub modes: Vec<String>,
    /// Layout.
    pub layout: Layout,
    /// Add [`TIMING_COLUMNS`].
    pub timings: bool,
    /// Add `parameter, value` key columns (a sweep).
    pub sweep: bool,
}

fn opt(v: Option<f64>) -> String {
    v.map(fmt_f64).unwrap_or_default()
}

impl ModeResult {
    fn fields(&self) -> [String; 12] {
        [
            opt(self.resistance_ohm),
            opt(self.resistance_full_ohm),
            self.connected.to_string(),
            self.n_cathode.to_string(),
            self.n_anode.to_string(),
            self.n_network.to_string(),
            self.n_deep.to_string(),
            opt(self.current_imbalance),
            opt(self.residual),
            self.status.as_str().to_string(),
            match self.solver {
                Some(rca_solver::Method::Cg) => "cg".to_string(),
                Some(_) => "cholesky".to_string(),
                None => String::new(),
            },
            opt(self.error_estimate),
        ]
    }
}

impl Table {
    /// One mode, no sweep, wide: exactly [`CSV_COLUMNS`] (the classic layout).
    fn classic(&self) -> bool {
        self.modes.len() == 1 && self.layout == Layout::Wide && !self.sweep
    }

    /// The header fields.
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = if self.classic() {
            CSV_COLUMNS.iter().map(|s| s.to_string()).collect()
        } else {
            let mut h = vec!["timestep".to_string(), "time_s".to_string()];
            if self.sweep {
                h.extend(["parameter".to_string(), "value".to_string()]);
            }
            if self.layout == Layout::Long {
                h.push("mode".to_string());
            }
            h.extend(FRAME_COLUMNS.iter().map(|s| s.to_string()));
            match self.layout {
                Layout::Long => h.extend(MODE_COLUMNS.iter().map(|s| s.to_string())),
                Layout::Wide => {
                    for m in &self.modes {
                        h.extend(MODE_COLUMNS.iter().map(|c| format!("{m}/{c}")));
                    }
                }
            }
            h
        };
        if self.timings {
            h.extend(TIMING_COLUMNS.iter().map(|s| s.to_string()));
        }
        h
    }

    /// The lines of a frame that failed: timestep, time, keys and `status = error`, every
    /// other field empty. `keys` are a sweep's `(parameter, value)` pairs (one line group each).
    pub fn error_lines(
        &self,
        timestep: u64,
        time_s: Option<f64>,
        keys: &[(&str, f64)],
    ) -> Vec<Vec<String>> {
        let empty = ModeResult {
            resistance_ohm: None,
            resistance_full_ohm: None,
            connected: false,
            status: Status::Error,
            n_cathode: 0,
            n_anode: 0,
            n_network: 0,
            n_deep: 0,
            solver: None,
            error_estimate: None,
            current_imbalance: None,
            residual: None,
        };
        let r = FrameResult {
            timestep,
            time_s,
            n_particles: 0,
            n_conductive: 0,
            n_contacts: 0,
            modes: vec![empty; self.modes.len()],
            timings: Timings::default(),
        };
        let blank = |l: &mut Vec<String>| {
            let header = self.header();
            for (f, h) in l.iter_mut().zip(&header) {
                let h = h.rsplit('/').next().unwrap_or(h);
                let keep = ["timestep", "time_s", "parameter", "value", "mode", "status"];
                if !keep.contains(&h) {
                    f.clear();
                }
            }
        };
        let mut lines = Vec::new();
        if keys.is_empty() {
            lines = self.lines(&r, None);
        } else {
            for &k in keys {
                lines.extend(self.lines(&r, Some(k)));
            }
        }
        lines.iter_mut().for_each(blank);
        lines
    }

    /// The lines of one frame result (one, or one per mode in the long layout); `key` is a
    /// sweep's `(parameter, value)`.
    pub fn lines(&self, r: &FrameResult, key: Option<(&str, f64)>) -> Vec<Vec<String>> {
        let t = r.timings;
        let timing = [t.parse_s, t.contacts_s, t.graph_s, t.solve_s].map(fmt_f64);
        let frame = [
            r.n_particles.to_string(),
            r.n_conductive.to_string(),
            r.n_contacts.to_string(),
        ];
        let start = |mode: Option<&str>| {
            let mut f = vec![r.timestep.to_string(), opt(r.time_s)];
            if let Some((p, v)) = key {
                f.extend([p.to_string(), fmt_f64(v)]);
            }
            if let Some(m) = mode {
                f.push(m.to_string());
            }
            f.extend(frame.iter().cloned());
            f
        };
        let mut lines = Vec::new();
        if self.classic() {
            let m = r.modes[0].fields();
            let mut f = vec![r.timestep.to_string(), opt(r.time_s)];
            f.extend(m[..3].iter().cloned()); // resistance_ohm, resistance_full_ohm, connected
            f.extend(frame.iter().cloned());
            f.extend(m[3..].iter().cloned());
            lines.push(f);
        } else if self.layout == Layout::Wide {
            let mut f = start(None);
            for m in &r.modes {
                f.extend(m.fields());
            }
            lines.push(f);
        } else {
            for (name, m) in self.modes.iter().zip(&r.modes) {
                let mut f = start(Some(name));
                f.extend(m.fields());
                lines.push(f);
            }
        }
        if self.timings {
            for l in &mut lines {
                l.extend(timing.iter().cloned());
            }
        }
        lines
    }
}

/// CSV columns of the classic layout (one mode, no sweep), in order.
pub const CSV_COLUMNS: &[&str] = &[
    "timestep",
    "time_s",
    "resistance_ohm",
    "resistance_full_ohm",
    "connected",
    "n_particles",
    "n_conductive",
    "n_contacts",
    "n_cathode",
    "n_anode",
    "n_network",
    "n_deep",
    "current_imbalance",
    "residual",
    "status",
    "solver",
    "error_estimate",
];

/// Extra columns with `--timings`.
pub const TIMING_COLUMNS: &[&str] = &["parse_s", "contacts_s", "graph_s", "solve_s"];

/// Shortest round-trip form (`1.5e-5`, `0.0015`), `inf` for infinity.
pub fn fmt_f64(v: f64) -> String {
    if v.is_finite() {
        ryu::Buffer::new().format_finite(v).to_string()
    } else if v.is_nan() {
        "nan".to_string()
    } else if v > 0.0 {
        "inf".to_string()
    } else {
        "-inf".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_format() {
        assert_eq!(fmt_f64(1.5e-15), "1.5e-15");
        assert_eq!(fmt_f64(0.0015), "0.0015");
        assert_eq!(fmt_f64(f64::INFINITY), "inf");
        assert_eq!(fmt_f64(2.0), "2.0");
    }
}
