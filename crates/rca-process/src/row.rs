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
}

impl Status {
    /// The CSV word.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Open => "open",
            Status::Short => "short",
            Status::Inaccurate => "inaccurate",
        }
    }
}

/// The result for one timestep.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// DEM step.
    pub timestep: u64,
    /// `timestep · dt` in s, when the scene gives `dt`.
    pub time_s: Option<f64>,
    /// Model resistance between cathode and anode in Ω (`inf` for an open circuit; `None`
    /// when the solve did not reach the requested accuracy).
    pub resistance_ohm: Option<f64>,
    /// `resistance_ohm · series / (parallel · length_scale)` in Ω.
    pub resistance_full_ohm: Option<f64>,
    /// Whether a conductive path joins the electrodes.
    pub connected: bool,
    /// What the resistance means.
    pub status: Status,
    /// Particles in the frame.
    pub n_particles: usize,
    /// Particles of a conductive material.
    pub n_conductive: usize,
    /// Contacts between two conductive particles.
    pub n_contacts: usize,
    /// Conductive particles touching the cathode.
    pub n_cathode: usize,
    /// Conductive particles touching the anode.
    pub n_anode: usize,
    /// Unknowns solved (after dropping floating components and dangling trees).
    pub n_network: usize,
    /// Contacts handled by the deep-overlap policy (pairs and walls).
    pub n_deep: usize,
    /// Solver used (`None` when nothing was solved).
    pub solver: Option<rca_solver::Method>,
    /// Estimated relative error of the resistance.
    pub error_estimate: Option<f64>,
    /// `|I_cathode − I_anode| / I`; empty for an open circuit.
    pub current_imbalance: Option<f64>,
    /// Relative backward error of the solve; empty for an open circuit.
    pub residual: Option<f64>,
    /// Stage timings.
    pub timings: Timings,
}

/// CSV columns, in order.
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
pub(crate) fn fmt_f64(v: f64) -> String {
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

impl Row {
    /// The row's CSV fields (without quoting: none can contain a comma).
    pub fn fields(&self, timings: bool) -> Vec<String> {
        let opt = |v: Option<f64>| v.map(fmt_f64).unwrap_or_default();
        let mut f = vec![
            self.timestep.to_string(),
            opt(self.time_s),
            opt(self.resistance_ohm),
            opt(self.resistance_full_ohm),
            self.connected.to_string(),
            self.n_particles.to_string(),
            self.n_conductive.to_string(),
            self.n_contacts.to_string(),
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
        ];
        if timings {
            let t = self.timings;
            f.extend([t.parse_s, t.contacts_s, t.graph_s, t.solve_s].map(fmt_f64));
        }
        f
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
