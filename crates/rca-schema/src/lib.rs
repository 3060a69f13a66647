//! The CSV schema of rca's resistance tables, in one place: the column names and their kinds,
//! the layouts (one mode, several side by side, one line per mode, a sweep), the status
//! words, the number format, the key fields of each line of a frame, and how far an
//! interrupted file got (`rca process --resume`).
//!
//! `rca-process` writes the tables with it and `rca-report` reads them with it, so a column
//! is added here once and both sides follow: a mode column goes into [`MODE_COLUMNS`], then
//! gets its field in `rca-process`'s `ModeResult::fields` (an array of `MODE_COLUMNS.len()`
//! fields, so the two cannot drift), and `rca-report` reads it without an edit.
//! `tests/cli/schema.rs` writes every layout with `rca-process` and reads it back with
//! `rca-report`.
//!
//! Architecture invariant: plain data and text; depends on no other rca crate and reads only
//! from a reader it is given (no file system, no pipeline types).

use std::io::BufRead;

/// The DEM step column.
pub const TIMESTEP: &str = "timestep";
/// The time column, s (empty when the scene gives no `dt`).
pub const TIME: &str = "time_s";
/// The swept scene key (sweeps).
pub const PARAMETER: &str = "parameter";
/// The swept value (sweeps).
pub const VALUE: &str = "value";
/// The conduction mode `CATHODE:ANODE` (the long layout).
pub const MODE: &str = "mode";
/// What a row's resistance means ([`Status`]).
pub const STATUS: &str = "status";
/// The key columns after `timestep, time_s`, in the order they are written (those the layout
/// has).
pub const KEY_COLUMNS: &[&str] = &[PARAMETER, VALUE, MODE];

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A number (`1.5e-5`, `inf`, `nan`, or empty).
    Numeric,
    /// A word (`true`, `ok`, `cholesky`): never summarised.
    Text,
}

/// One column of the schema.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    /// Its name in the header (without a mode prefix).
    pub name: &'static str,
    /// What it holds.
    pub kind: Kind,
}

const fn num(name: &'static str) -> Column {
    Column {
        name,
        kind: Kind::Numeric,
    }
}

const fn text(name: &'static str) -> Column {
    Column {
        name,
        kind: Kind::Text,
    }
}

/// The columns of one conduction mode, in order (prefixed `CATHODE:ANODE/` in the wide
/// layout with several modes).
pub const MODE_COLUMNS: &[Column] = &[
    num("resistance_ohm"),
    num("resistance_full_ohm"),
    text("connected"),
    num("n_cathode"),
    num("n_anode"),
    num("n_network"),
    num("n_deep"),
    num("current_imbalance"),
    num("residual"),
    text(STATUS),
    text("solver"),
    num("error_estimate"),
];

/// The columns the modes of a frame share, in order.
pub const FRAME_COLUMNS: &[Column] = &[num("n_particles"), num("n_conductive"), num("n_contacts")];

/// The columns `--timings` adds at the end, s.
pub const TIMING_COLUMNS: &[Column] = &[
    num("parse_s"),
    num("contacts_s"),
    num("graph_s"),
    num("solve_s"),
];

/// In the classic layout (one mode, no sweep) the frame columns come after this many mode
/// columns (`resistance_ohm, resistance_full_ohm, connected`), as the first versions wrote.
pub const CLASSIC_SPLIT: usize = 3;

/// The columns of the classic layout, in order: `timestep, time_s`, the first
/// [`CLASSIC_SPLIT`] mode columns, the frame columns, the other mode columns.
pub fn classic_columns() -> Vec<&'static str> {
    let mut c = vec![TIMESTEP, TIME];
    c.extend(MODE_COLUMNS[..CLASSIC_SPLIT].iter().map(|c| c.name));
    c.extend(FRAME_COLUMNS.iter().map(|c| c.name));
    c.extend(MODE_COLUMNS[CLASSIC_SPLIT..].iter().map(|c| c.name));
    c
}

/// rca's numeric columns in the order of the classic layout, then the timing columns (the
/// order a reader lists them in).
pub fn numeric_columns() -> Vec<&'static str> {
    let all = classic_columns();
    let mut c: Vec<&'static str> = all
        .into_iter()
        .filter(|n| kind_of(n) == Some(Kind::Numeric))
        .collect();
    c.extend(TIMING_COLUMNS.iter().map(|c| c.name));
    c
}

/// The kind of one of rca's columns (mode, frame or timing; without a mode prefix), `None`
/// for a key column or a name rca does not write.
pub fn kind_of(name: &str) -> Option<Kind> {
    MODE_COLUMNS
        .iter()
        .chain(FRAME_COLUMNS)
        .chain(TIMING_COLUMNS)
        .find(|c| c.name == name)
        .map(|c| c.kind)
}

/// Whether `name` is `timestep`, `time_s` or a key column.
pub fn is_key(name: &str) -> bool {
    name == TIMESTEP || name == TIME || KEY_COLUMNS.contains(&name)
}

/// What a row's resistance means (the `status` column).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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
    /// Every status, in the order above.
    pub const ALL: [Status; 5] = [
        Status::Ok,
        Status::Open,
        Status::Short,
        Status::Inaccurate,
        Status::Error,
    ];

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

    /// The status a CSV word names.
    pub fn from_word(word: &str) -> Option<Status> {
        Status::ALL.into_iter().find(|s| s.as_str() == word)
    }
}

/// Shortest round-trip form (`1.5e-5`, `0.0015`, `2.0`), `inf`, `-inf` and `nan` otherwise.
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

/// How rows are laid out when there are several modes (or a sweep).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Layout {
    /// One line per timestep; each mode's columns prefixed `CATHODE:ANODE/`. With one mode
    /// and no sweep, the columns carry no prefix ([`classic_columns`]).
    #[default]
    Wide,
    /// One line per timestep and mode, with a `mode` column.
    Long,
}

/// The shape of one table: which modes, which layout, which extra columns. The header, the
/// order of the fields of a line and the key fields of each line follow from it.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Mode names (`CATHODE:ANODE`), in order.
    pub modes: Vec<String>,
    /// Layout.
    pub layout: Layout,
    /// Add [`TIMING_COLUMNS`].
    pub timings: bool,
    /// Add `parameter, value` key columns (a sweep).
    pub sweep: bool,
}

impl Header {
    /// One mode, no sweep, wide: exactly [`classic_columns`] (the classic layout).
    pub fn classic(&self) -> bool {
        self.modes.len() == 1 && self.layout == Layout::Wide && !self.sweep
    }

    /// The header fields.
    pub fn columns(&self) -> Vec<String> {
        let mut h: Vec<String> = if self.classic() {
            classic_columns().into_iter().map(String::from).collect()
        } else {
            let mut h = vec![TIMESTEP.to_string(), TIME.to_string()];
            if self.sweep {
                h.extend([PARAMETER.to_string(), VALUE.to_string()]);
            }
            if self.layout == Layout::Long {
                h.push(MODE.to_string());
            }
            h.extend(FRAME_COLUMNS.iter().map(|c| c.name.to_string()));
            match self.layout {
                Layout::Long => h.extend(MODE_COLUMNS.iter().map(|c| c.name.to_string())),
                Layout::Wide => {
                    for m in &self.modes {
                        h.extend(MODE_COLUMNS.iter().map(|c| format!("{m}/{}", c.name)));
                    }
                }
            }
            h
        };
        if self.timings {
            h.extend(TIMING_COLUMNS.iter().map(|c| c.name.to_string()));
        }
        h
    }

    /// The key fields (`parameter, value, mode`, those the layout has) of each line of one
    /// frame, in the order they are written; `sweep` gives the swept `(parameter, value)` of
    /// each line group (empty without a sweep).
    pub fn frame_keys(&self, sweep: &[(String, f64)]) -> Vec<Vec<String>> {
        let groups: Vec<Vec<String>> = if sweep.is_empty() {
            vec![Vec::new()]
        } else {
            sweep
                .iter()
                .map(|(p, v)| vec![p.clone(), fmt_f64(*v)])
                .collect()
        };
        let mut keys = Vec::new();
        for g in groups {
            if self.layout == Layout::Long {
                for m in &self.modes {
                    let mut line = g.clone();
                    line.push(m.clone());
                    keys.push(line);
                }
            } else {
                keys.push(g);
            }
        }
        keys
    }
}

/// How far an earlier output got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResumePoint {
    /// Length in bytes of the header and the complete frames.
    pub len_bytes: u64,
    /// The last complete frame's timestep.
    pub timestep: u64,
}

/// Why an earlier output cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// Reading failed (the I/O error is the source).
    #[error("could not read the earlier output")]
    Io(#[from] std::io::Error),
    /// Another header.
    #[error(
        "has a different header (another layout, modes or sweep?):\n  found    {found}\n  expected {expected}"
    )]
    Header {
        /// The file's header line.
        found: String,
        /// This run's.
        expected: String,
    },
    /// A line that does not start with a timestep.
    #[error("line {line}: a line does not start with a timestep: {text:?}")]
    NoTimestep {
        /// 1-based line number.
        line: usize,
        /// The line.
        text: String,
    },
    /// The last complete frame has other keys.
    #[error(
        "holds frames that are not those of this run (other modes or sweep values?): its last complete frame has the keys {found:?}, this run writes {expected:?}"
    )]
    OtherFrames {
        /// The keys of the file's last complete frame.
        found: Vec<Vec<String>>,
        /// This run's.
        expected: Vec<Vec<String>>,
    },
}

/// How far an earlier output of a table with `header` and `keys` ([`Header::frame_keys`])
/// got: `None` if it has no complete header line (start afresh). A frame counts as complete
/// when it has exactly `keys.len()` whole lines with the same timestep; the last complete
/// frame must have these keys (another run's modes or sweep values are an error). A line cut
/// short by an interruption, and anything after the last complete frame, are not counted.
pub fn resume_point<R: BufRead>(
    mut reader: R,
    header: &[String],
    keys: &[Vec<String>],
) -> Result<Option<ResumePoint>, ResumeError> {
    let lines_per_frame = keys.len();
    let key_cols: Vec<usize> = KEY_COLUMNS
        .iter()
        .filter_map(|k| header.iter().position(|h| h == k))
        .collect();
    let mut line = String::new();
    let n = reader.read_line(&mut line)?;
    if n == 0 || !line.ends_with('\n') {
        return Ok(None);
    }
    let expected = header.join(",");
    if line.trim_end() != expected {
        return Err(ResumeError::Header {
            found: line.trim_end().to_string(),
            expected,
        });
    }
    let mut offset = n as u64;
    let mut good: Option<ResumePoint> = None;
    // The frame being read: its timestep, its lines so far and their keys.
    let mut step_now: Option<u64> = None;
    let mut lines_now = 0usize;
    let mut keys_now: Vec<Vec<String>> = Vec::new();
    let mut last_keys: Vec<Vec<String>> = Vec::new();
    let mut line_no = 1usize;
    loop {
        line.clear();
        let n = reader.read_line(&mut line)?;
        if n == 0 || !line.ends_with('\n') {
            break;
        }
        line_no += 1;
        let step: u64 = line
            .split(',')
            .next()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| ResumeError::NoTimestep {
                line: line_no,
                text: line.clone(),
            })?;
        offset += n as u64;
        if step_now != Some(step) {
            step_now = Some(step);
            lines_now = 0;
            keys_now.clear();
        }
        lines_now += 1;
        let fields: Vec<&str> = line.trim_end().split(',').collect();
        keys_now.push(
            key_cols
                .iter()
                .map(|&c| fields.get(c).unwrap_or(&"").to_string())
                .collect(),
        );
        if lines_now == lines_per_frame {
            good = Some(ResumePoint {
                len_bytes: offset,
                timestep: step,
            });
            last_keys = keys_now.clone();
        }
    }
    if good.is_some() && last_keys != keys {
        return Err(ResumeError::OtherFrames {
            found: last_keys,
            expected: keys.to_vec(),
        });
    }
    Ok(good)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(modes: &[&str], layout: Layout, sweep: bool) -> Header {
        Header {
            modes: modes.iter().map(|m| m.to_string()).collect(),
            layout,
            timings: false,
            sweep,
        }
    }

    #[test]
    fn classic_layout_as_first_written() {
        assert_eq!(
            classic_columns().join(","),
            "timestep,time_s,resistance_ohm,resistance_full_ohm,connected,n_particles,n_conductive,n_contacts,n_cathode,n_anode,n_network,n_deep,current_imbalance,residual,status,solver,error_estimate"
        );
        let h = header(&["a:b"], Layout::Wide, false);
        assert!(h.classic());
        assert_eq!(h.columns().join(","), classic_columns().join(","));
        assert_eq!(numeric_columns().len(), 16);
        assert_eq!(numeric_columns()[2], "n_particles");
        assert_eq!(kind_of("connected"), Some(Kind::Text));
        assert_eq!(kind_of("mode"), None);
    }

    #[test]
    fn wide_long_and_sweep_headers() {
        let w = header(&["a:b", "c:d"], Layout::Wide, false).columns();
        assert_eq!(
            w[..5],
            [
                "timestep",
                "time_s",
                "n_particles",
                "n_conductive",
                "n_contacts"
            ]
        );
        assert_eq!(w[5], "a:b/resistance_ohm");
        assert_eq!(w.len(), 5 + 2 * MODE_COLUMNS.len());
        let l = header(&["a:b", "c:d"], Layout::Long, true).columns();
        assert_eq!(l[..5], ["timestep", "time_s", "parameter", "value", "mode"]);
        let mut t = header(&["a:b"], Layout::Long, false);
        t.timings = true;
        assert_eq!(t.columns().last().map(String::as_str), Some("solve_s"));
    }

    #[test]
    fn frame_keys_follow_the_layout() {
        let l = header(&["a:b", "c:d"], Layout::Long, true);
        let sweep = [("k".to_string(), 1.0), ("k".to_string(), 10.0)];
        assert_eq!(
            l.frame_keys(&sweep),
            [
                ["k", "1.0", "a:b"],
                ["k", "1.0", "c:d"],
                ["k", "10.0", "a:b"],
                ["k", "10.0", "c:d"]
            ]
        );
        let w = header(&["a:b", "c:d"], Layout::Wide, false);
        assert_eq!(w.frame_keys(&[]), [Vec::<String>::new()]);
    }

    #[test]
    fn status_words_round_trip() {
        for s in Status::ALL {
            assert_eq!(Status::from_word(s.as_str()), Some(s));
        }
        assert_eq!(Status::from_word("OK"), None);
    }

    fn long_file(lines: &[&str]) -> (Vec<String>, Vec<Vec<String>>, String) {
        let h = header(&["a:b", "c:d"], Layout::Long, false);
        let mut text = h.columns().join(",") + "\n";
        for l in lines {
            text.push_str(l);
        }
        (h.columns(), h.frame_keys(&[]), text)
    }

    #[test]
    fn resume_point_counts_only_complete_frames() {
        let (h, k, text) = long_file(&[
            "10,,a:b,1\n",
            "10,,c:d,2\n",
            "20,,a:b,3\n",
            "20,,c:d,4\n",
            "30,,a:b,5\n", // a frame with one of its two lines
            "30,,c:d",     // cut short
        ]);
        let p = resume_point(text.as_bytes(), &h, &k).expect("resumable");
        let upto = text.find("30,,a:b").expect("line") as u64;
        assert_eq!(
            p,
            Some(ResumePoint {
                len_bytes: upto,
                timestep: 20
            })
        );
        // Only a header: resume from it, nothing written yet.
        let (h, k, text) = long_file(&[]);
        assert_eq!(resume_point(text.as_bytes(), &h, &k).expect("ok"), None);
        // A header cut short: start afresh.
        assert_eq!(resume_point(&b"timestep,ti"[..], &h, &k).expect("ok"), None);
    }

    #[test]
    fn resume_point_refuses_other_runs() {
        let (h, k, _) = long_file(&[]);
        let e = resume_point(&b"timestep,time_s,x\n"[..], &h, &k).expect_err("other header");
        assert!(e.to_string().contains("different header"), "{e}");
        let (h, k, text) = long_file(&["10,,a:b,1\n", "10,,e:f,2\n"]);
        let e = resume_point(text.as_bytes(), &h, &k).expect_err("other modes");
        assert!(e.to_string().contains("not those of this run"), "{e}");
        let (h, k, text) = long_file(&["10,,a:b,1\n", "x,,c:d,2\n"]);
        let e = resume_point(text.as_bytes(), &h, &k).expect_err("no timestep");
        assert!(e.to_string().starts_with("line 3:"), "{e}");
    }

    #[test]
    fn number_format() {
        assert_eq!(fmt_f64(1.5e-15), "1.5e-15");
        assert_eq!(fmt_f64(0.0015), "0.0015");
        assert_eq!(fmt_f64(f64::INFINITY), "inf");
        assert_eq!(fmt_f64(f64::NEG_INFINITY), "-inf");
        assert_eq!(fmt_f64(f64::NAN), "nan");
        assert_eq!(fmt_f64(2.0), "2.0");
    }
}
