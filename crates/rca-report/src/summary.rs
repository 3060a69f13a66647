//! `rca summary`: statistics of every numeric column over a window, per group, as CSV.
//!
//! Output columns: the file's key columns (none; `mode`; or `parameter,value,mode`), then
//! `column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s`.
//! One row per group and column, groups in order of first appearance, columns in rca's
//! order. The last four say which rows of the group the window actually covered.

use std::io::{self, Write};

use crate::ReportError;
use crate::stats::Stats;
use crate::table::Table;
use crate::window::Window;

/// Statistics of one column of one group.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// Index into [`Table::groups`].
    pub group: usize,
    /// Index into [`Table::columns`].
    pub column: usize,
    /// The statistics.
    pub stats: Stats,
    /// Smallest timestep of the group in the window.
    pub first_timestep: u64,
    /// Largest timestep of the group in the window.
    pub last_timestep: u64,
    /// Smallest `time_s` of the group in the window, s.
    pub first_time_s: Option<f64>,
    /// Largest `time_s` of the group in the window, s.
    pub last_time_s: Option<f64>,
}

/// The columns after the key columns.
pub const SUMMARY_COLUMNS: &[&str] = &[
    "column",
    "n",
    "n_excluded",
    "mean",
    "sd",
    "min",
    "max",
    "first_timestep",
    "last_timestep",
    "first_time_s",
    "last_time_s",
];

/// Statistics of every numeric column of every group over `window`. A column that a group
/// does not have (a wide file where one mode lacks it) gives no row for that group.
pub fn summarize(table: &Table, window: &Window) -> Result<Vec<SummaryRow>, ReportError> {
    let picked = table.select(window)?;
    let mut rows = Vec::new();
    for group in 0..table.groups.len() {
        let recs: Vec<_> = picked.iter().filter(|r| r.group == group).collect();
        let (Some(first), Some(last)) = (
            recs.iter().map(|r| r.timestep).min(),
            recs.iter().map(|r| r.timestep).max(),
        ) else {
            continue;
        };
        let times: Vec<f64> = recs.iter().filter_map(|r| r.time_s).collect();
        let first_time_s = times.iter().copied().reduce(f64::min);
        let last_time_s = times.iter().copied().reduce(f64::max);
        for column in 0..table.columns.len() {
            let values: Vec<f64> = recs.iter().filter_map(|r| r.values[column]).collect();
            if values.is_empty() {
                continue;
            }
            rows.push(SummaryRow {
                group,
                column,
                stats: Stats::of(&values),
                first_timestep: first,
                last_timestep: last,
                first_time_s,
                last_time_s,
            });
        }
    }
    Ok(rows)
}

/// Write `rows` as CSV (header, then one line per row) to `out`.
pub fn write_summary_csv(
    table: &Table,
    rows: &[SummaryRow],
    mut out: impl Write,
) -> io::Result<()> {
    let keys = table.key_columns();
    let header: Vec<&str> = keys.iter().chain(SUMMARY_COLUMNS).copied().collect();
    writeln!(out, "{}", header.join(","))?;
    for row in rows {
        let key = &table.groups[row.group].key;
        let mut fields: Vec<String> = keys
            .iter()
            .map(|k| {
                let v = match *k {
                    "parameter" => key.parameter.as_deref(),
                    "value" => key.value.as_deref(),
                    _ => key.mode.as_deref(),
                };
                quote(v.unwrap_or_default())
            })
            .collect();
        let s = &row.stats;
        let opt = |v: Option<f64>| v.map(fmt_f64).unwrap_or_default();
        fields.extend([
            quote(&table.columns[row.column]),
            s.n.to_string(),
            s.n_excluded.to_string(),
            opt(s.mean),
            opt(s.sd),
            opt(s.min),
            opt(s.max),
            row.first_timestep.to_string(),
            row.last_timestep.to_string(),
            opt(row.first_time_s),
            opt(row.last_time_s),
        ]);
        writeln!(out, "{}", fields.join(","))?;
    }
    out.flush()
}

/// Shortest round-trip form, as rca writes numbers (`1.5e-5`, `0.0015`, `2.0`).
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

/// A CSV field, quoted only if it must be.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::window::Axis;
    use std::path::Path;

    fn csv_of(text: &str, window: Window) -> String {
        let t = Table::parse(Path::new("s.csv"), text).expect("parses");
        let rows = summarize(&t, &window).expect("summary");
        let mut out = Vec::new();
        write_summary_csv(&t, &rows, &mut out).expect("write");
        String::from_utf8(out).expect("utf-8")
    }

    fn line_for<'a>(csv: &'a str, prefix: &str) -> &'a str {
        csv.lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no line {prefix:?} in\n{csv}"))
    }

    #[test]
    fn single_mode_hand_computed_with_inf_excluded() {
        let text = "timestep,time_s,resistance_ohm,status\n\
            100,1,1,ok\n200,2,2,ok\n250,2.5,inf,open\n300,3,3,ok\n400,4,4,ok\n500,5,,inaccurate\n";
        let csv = csv_of(text, Window::default());
        assert_eq!(
            csv,
            "column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s\n\
             resistance_ohm,4,2,2.5,1.2909944487358056,1.0,4.0,100,500,1.0,5.0\n"
        );
        // The window [2, 3] s keeps 2, inf, 3.
        let w = Window {
            from: Some(2.0),
            to: Some(3.0),
            axis: Axis::Time,
        };
        assert_eq!(
            line_for(&csv_of(text, w), "resistance_ohm"),
            "resistance_ohm,2,1,2.5,0.7071067811865476,2.0,3.0,200,300,2.0,3.0"
        );
        let w = Window {
            from: Some(400.0),
            to: None,
            axis: Axis::Steps,
        };
        assert_eq!(
            line_for(&csv_of(text, w), "resistance_ohm"),
            "resistance_ohm,1,1,4.0,,4.0,4.0,400,500,4.0,5.0"
        );
    }

    const LONG: &str = "timestep,time_s,mode,resistance_ohm,n_particles,status\n\
        1,0.1,e:b,1,10,ok\n1,0.1,e:s,10,10,ok\n2,0.2,e:b,3,12,ok\n2,0.2,e:s,inf,12,open\n";
    const WIDE: &str = "timestep,time_s,n_particles,e:b/resistance_ohm,e:b/status,e:s/resistance_ohm,e:s/status\n\
        1,0.1,10,1,ok,10,ok\n2,0.2,12,3,ok,inf,open\n";

    #[test]
    fn long_and_wide_group_by_mode_identically() {
        let long = csv_of(LONG, Window::default());
        assert_eq!(
            long,
            "mode,column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s\n\
             e:b,resistance_ohm,2,0,2.0,1.4142135623730951,1.0,3.0,1,2,0.1,0.2\n\
             e:b,n_particles,2,0,11.0,1.4142135623730951,10.0,12.0,1,2,0.1,0.2\n\
             e:s,resistance_ohm,1,1,10.0,,10.0,10.0,1,2,0.1,0.2\n\
             e:s,n_particles,2,0,11.0,1.4142135623730951,10.0,12.0,1,2,0.1,0.2\n"
        );
        assert_eq!(csv_of(WIDE, Window::default()), long);
    }

    #[test]
    fn sweep_groups_by_parameter_value_and_mode() {
        let text = "timestep,time_s,parameter,value,mode,resistance_ohm,status\n\
            1,0.1,p.k,1e3,e:b,1,ok\n2,0.2,p.k,1e3,e:b,2,ok\n\
            1,0.1,p.k,1e4,e:b,4,ok\n2,0.2,p.k,1e4,e:b,6,ok\n\
            1,0.1,q,0.5,e:b,7,ok\n";
        let csv = csv_of(text, Window::default());
        assert_eq!(
            csv,
            "parameter,value,mode,column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s\n\
             p.k,1e3,e:b,resistance_ohm,2,0,1.5,0.7071067811865476,1.0,2.0,1,2,0.1,0.2\n\
             p.k,1e4,e:b,resistance_ohm,2,0,5.0,1.4142135623730951,4.0,6.0,1,2,0.1,0.2\n\
             q,0.5,e:b,resistance_ohm,1,0,7.0,,7.0,7.0,1,1,0.1,0.1\n"
        );
    }

    #[test]
    fn quoting() {
        assert_eq!(quote("a,b"), "\"a,b\"");
        assert_eq!(quote("e:b"), "e:b");
    }
}
