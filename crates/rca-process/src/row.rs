//! One output row per timestep, and its CSV form (the columns and their order are
//! `rca-schema`'s).

use rca_schema::{
    CLASSIC_SPLIT, FRAME_COLUMNS, Header, Layout, MODE_COLUMNS, Status, TIMING_COLUMNS, fmt_f64,
};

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

/// The CSV writer's view of a run: its [`Header`] (modes, layout, extra columns), and how a
/// frame result becomes lines in that order.
#[derive(Clone, Debug)]
pub struct Table {
    /// The table's shape.
    pub header: Header,
}

fn opt(v: Option<f64>) -> String {
    v.map(fmt_f64).unwrap_or_default()
}

impl ModeResult {
    /// The fields in the order of [`MODE_COLUMNS`] (the array length ties them).
    fn fields(&self) -> [String; MODE_COLUMNS.len()] {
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
    /// The header fields.
    pub fn header(&self) -> Vec<String> {
        self.header.columns()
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
            modes: vec![empty; self.header.modes.len()],
            timings: Timings::default(),
        };
        let blank = |l: &mut Vec<String>| {
            let header = self.header();
            for (f, h) in l.iter_mut().zip(&header) {
                let h = h.rsplit('/').next().unwrap_or(h);
                if !(rca_schema::is_key(h) || h == rca_schema::STATUS) {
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
        // In the order of the schema's columns (the array lengths tie them).
        let timing: [String; TIMING_COLUMNS.len()] =
            [t.parse_s, t.contacts_s, t.graph_s, t.solve_s].map(fmt_f64);
        let frame: [String; FRAME_COLUMNS.len()] = [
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
        if self.header.classic() {
            let m = r.modes[0].fields();
            let mut f = vec![r.timestep.to_string(), opt(r.time_s)];
            f.extend(m[..CLASSIC_SPLIT].iter().cloned());
            f.extend(frame.iter().cloned());
            f.extend(m[CLASSIC_SPLIT..].iter().cloned());
            lines.push(f);
        } else if self.header.layout == Layout::Wide {
            let mut f = start(None);
            for m in &r.modes {
                f.extend(m.fields());
            }
            lines.push(f);
        } else {
            for (name, m) in self.header.modes.iter().zip(&r.modes) {
                let mut f = start(Some(name));
                f.extend(m.fields());
                lines.push(f);
            }
        }
        if self.header.timings {
            for l in &mut lines {
                l.extend(timing.iter().cloned());
            }
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_follow_the_header() {
        let mode = ModeResult {
            resistance_ohm: Some(2.0),
            resistance_full_ohm: Some(0.5),
            connected: true,
            status: Status::Ok,
            n_cathode: 3,
            n_anode: 4,
            n_network: 5,
            n_deep: 0,
            solver: Some(rca_solver::Method::Cg),
            error_estimate: Some(1e-12),
            current_imbalance: Some(0.0),
            residual: Some(1e-14),
        };
        let r = FrameResult {
            timestep: 7,
            time_s: Some(0.5),
            n_particles: 10,
            n_conductive: 9,
            n_contacts: 8,
            modes: vec![mode.clone(), mode],
            timings: Timings::default(),
        };
        for (modes, layout, sweep, timings) in [
            (1, Layout::Wide, false, false),
            (2, Layout::Wide, false, true),
            (2, Layout::Long, true, false),
        ] {
            let t = Table {
                header: Header {
                    modes: ["a:b", "c:d"][..modes]
                        .iter()
                        .map(|m| m.to_string())
                        .collect(),
                    layout,
                    timings,
                    sweep,
                },
            };
            let mut r = r.clone();
            r.modes.truncate(modes);
            let h = t.header();
            let key = sweep.then_some(("k", 1.5));
            for line in t.lines(&r, key) {
                assert_eq!(line.len(), h.len());
                let field = |name: &str| {
                    let c = h
                        .iter()
                        .position(|x| x == name || x.ends_with(&format!("/{name}")));
                    line[c.expect("column")].clone()
                };
                assert_eq!(field("timestep"), "7");
                assert_eq!(field("n_contacts"), "8");
                assert_eq!(field("resistance_full_ohm"), "0.5");
                assert_eq!(field("solver"), "cg");
                assert_eq!(field("status"), "ok");
            }
            for line in t.error_lines(7, None, &key.into_iter().collect::<Vec<_>>()) {
                assert_eq!(line.len(), h.len());
                for (name, f) in h.iter().zip(&line) {
                    let base = name.rsplit('/').next().unwrap_or(name);
                    match base {
                        "status" => assert_eq!(f, "error"),
                        "timestep" => assert_eq!(f, "7"),
                        "time_s" => assert_eq!(f, ""),
                        "parameter" => assert_eq!(f, "k"),
                        "value" => assert_eq!(f, "1.5"),
                        "mode" => assert!(f == "a:b" || f == "c:d"),
                        _ => assert_eq!(f, "", "{name}"),
                    }
                }
            }
        }
    }
}
