//! `rca summary`: statistics of every numeric column over a window, per group, as CSV.
//!
//! Output columns: the file's key columns (none; `mode`; or `parameter,value,mode`), then
//! `column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s,
//! tau_int,n_eff,sem,sem_reliable`. One row per group and column, groups in order of first
//! appearance, columns in rca's order. `first_*`/`last_*` say which rows of the group the
//! window actually covered; the last four are the error of the mean of correlated frames
//! ([`crate::autocorr`]).
//!
//! After each resistance column (`resistance…_ohm`) come two derived rows that count open
//! frames instead of dropping them: `conductance…_S`, the conductance `1/R` of every frame
//! with an open circuit (`R = inf`) as 0 S, and `resistance…_from_mean_conductance_ohm`,
//! `1/mean` of that conductance with its standard error `sem_G/mean²` (first order).

use std::io::{self, Write};

use crate::ReportError;
use crate::autocorr::{MeanError, mean_error};
use crate::stats::Stats;
use crate::table::Table;
use crate::window::Window;

/// Statistics of one column of one group.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// Index into [`Table::groups`].
    pub group: usize,
    /// The column: one of [`Table::columns`], or a derived one (conductance, the resistance
    /// of the mean conductance).
    pub column: String,
    /// The statistics (a derived resistance has only `n`, `n_excluded` and `mean`).
    pub stats: Stats,
    /// The error of the mean, correlation counted (`None` for fewer than two values).
    pub error: Option<MeanError>,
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
    "tau_int",
    "n_eff",
    "sem",
    "sem_reliable",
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
            let row = |column: String, stats: Stats, error: Option<MeanError>| SummaryRow {
                group,
                column,
                stats,
                error,
                first_timestep: first,
                last_timestep: last,
                first_time_s,
                last_time_s,
            };
            let name = &table.columns[column];
            let (stats, error) = stats_and_error(&values);
            rows.push(row(name.clone(), stats, error));
            if let Some((g_name, r_name)) = conductance_names(name) {
                // Open circuits (R = inf) count as 0 S; nan and empty fields stay out.
                let g: Vec<f64> = values
                    .iter()
                    .map(|&r| if r == f64::INFINITY { 0.0 } else { 1.0 / r })
                    .collect();
                let (gs, ge) = stats_and_error(&g);
                rows.push(row(g_name, gs, ge));
                let implied = gs.mean.map(|m| 1.0 / m);
                let r_error = ge.zip(gs.mean).map(|(e, m)| MeanError {
                    sem: e.sem / (m * m),
                    ..e
                });
                let r_stats = Stats {
                    mean: implied,
                    sd: None,
                    min: None,
                    max: None,
                    ..gs
                };
                rows.push(row(r_name, r_stats, r_error));
            }
        }
    }
    Ok(rows)
}

/// Keep the rows of the columns named in `names` (`rca summary --column`), in the order of
/// `names`, each group's rows together. A name is a numeric column of the file or one of the
/// derived rows (`conductance…_S`, `resistance…_from_mean_conductance_ohm`); naming a
/// resistance column brings its two derived rows with it. A name that is neither is an error
/// that lists what there is. An empty `names` keeps every row.
pub fn pick_columns(
    table: &Table,
    rows: Vec<SummaryRow>,
    names: &[String],
) -> Result<Vec<SummaryRow>, ReportError> {
    if names.is_empty() {
        return Ok(rows);
    }
    // Each asked-for name → the row columns it stands for.
    let mut wanted: Vec<Vec<String>> = Vec::with_capacity(names.len());
    for name in names {
        if table.columns.iter().any(|c| c == name) {
            let mut set = vec![name.clone()];
            if let Some((g, r)) = conductance_names(name) {
                set.extend([g, r]);
            }
            wanted.push(set);
        } else if table
            .columns
            .iter()
            .filter_map(|c| conductance_names(c))
            .any(|(g, r)| &g == name || &r == name)
        {
            wanted.push(vec![name.clone()]);
        } else {
            let mut available = table.columns.clone();
            available.extend(
                table
                    .columns
                    .iter()
                    .filter_map(|c| conductance_names(c))
                    .flat_map(|(g, r)| [g, r]),
            );
            return Err(ReportError::NoColumn {
                path: table.path.clone(),
                column: name.clone(),
                available: available.join(", "),
            });
        }
    }
    let rank = |column: &str| wanted.iter().flatten().position(|w| w == column);
    let mut kept: Vec<(usize, usize, SummaryRow)> = rows
        .into_iter()
        .filter_map(|row| rank(&row.column).map(|k| (row.group, k, row)))
        .collect();
    // Stable: groups in their order, then the order of `names`.
    kept.sort_by_key(|&(group, k, _)| (group, k));
    Ok(kept.into_iter().map(|(_, _, row)| row).collect())
}

/// Statistics of `values` and the error of their mean (over the finite values, in order).
fn stats_and_error(values: &[f64]) -> (Stats, Option<MeanError>) {
    let stats = Stats::of(values);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let error = stats.sd.and_then(|sd| mean_error(&finite, sd));
    (stats, error)
}

/// For a resistance column `resistance<X>_ohm`: `conductance<X>_S` and
/// `resistance<X>_from_mean_conductance_ohm`.
fn conductance_names(column: &str) -> Option<(String, String)> {
    let mid = column.strip_prefix("resistance")?.strip_suffix("_ohm")?;
    Some((
        format!("conductance{mid}_S"),
        format!("resistance{mid}_from_mean_conductance_ohm"),
    ))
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
        let e = row.error;
        fields.extend([
            quote(&row.column),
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
            opt(e.map(|e| e.tau_int)),
            opt(e.map(|e| e.n_eff)),
            opt(e.map(|e| e.sem)),
            e.map(|e| e.reliable.to_string()).unwrap_or_default(),
        ]);
        writeln!(out, "{}", fields.join(","))?;
    }
    out.flush()
}

pub(crate) use rca_schema::fmt_f64;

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
        // 1, 2, 3, 4: sd/2 (τ = ½; four frames are too few for the estimate to be reliable).
        // Conductance 1, ½, ⅓, ¼ and 0 for the open frame: mean 5/12, sd 0.3727, sem sd/√5;
        // the resistance of the mean conductance 12/5 with sem (sd/√5)/(5/12)².
        assert_eq!(
            csv,
            "column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s,tau_int,n_eff,sem,sem_reliable\n\
             resistance_ohm,4,2,2.5,1.2909944487358056,1.0,4.0,100,500,1.0,5.0,0.5,4.0,0.6454972243679028,false\n\
             conductance_S,5,1,0.4166666666666667,0.3726779962499649,0.0,1.0,100,500,1.0,5.0,0.5,5.0,0.16666666666666663,false\n\
             resistance_from_mean_conductance_ohm,5,1,2.4,,,,100,500,1.0,5.0,0.5,5.0,0.9599999999999996,false\n"
        );
        // The window [2, 3] s keeps 2, inf, 3.
        let w = Window {
            from: Some(2.0),
            to: Some(3.0),
            axis: Axis::Time,
        };
        assert_eq!(
            line_for(&csv_of(text, w), "resistance_ohm"),
            "resistance_ohm,2,1,2.5,0.7071067811865476,2.0,3.0,200,300,2.0,3.0,0.5,2.0,0.5,false"
        );
        let w = Window {
            from: Some(400.0),
            to: None,
            axis: Axis::Steps,
        };
        assert_eq!(
            line_for(&csv_of(text, w), "resistance_ohm"),
            "resistance_ohm,1,1,4.0,,4.0,4.0,400,500,4.0,5.0,,,,"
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
            "mode,column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s,tau_int,n_eff,sem,sem_reliable\n\
             e:b,resistance_ohm,2,0,2.0,1.4142135623730951,1.0,3.0,1,2,0.1,0.2,0.5,2.0,1.0,false\n\
             e:b,conductance_S,2,0,0.6666666666666666,0.4714045207910317,0.3333333333333333,1.0,1,2,0.1,0.2,0.5,2.0,0.3333333333333333,false\n\
             e:b,resistance_from_mean_conductance_ohm,2,0,1.5,,,,1,2,0.1,0.2,0.5,2.0,0.75,false\n\
             e:b,n_particles,2,0,11.0,1.4142135623730951,10.0,12.0,1,2,0.1,0.2,0.5,2.0,1.0,false\n\
             e:s,resistance_ohm,1,1,10.0,,10.0,10.0,1,2,0.1,0.2,,,,\n\
             e:s,conductance_S,2,0,0.05,0.07071067811865477,0.0,0.1,1,2,0.1,0.2,0.5,2.0,0.05,false\n\
             e:s,resistance_from_mean_conductance_ohm,2,0,20.0,,,,1,2,0.1,0.2,0.5,2.0,19.999999999999996,false\n\
             e:s,n_particles,2,0,11.0,1.4142135623730951,10.0,12.0,1,2,0.1,0.2,0.5,2.0,1.0,false\n"
        );
        // e:s: 10 Ω, then open: one connected frame, but a mean conductance of 0.05 S over
        // both, so 20 Ω.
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
            "parameter,value,mode,column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s,tau_int,n_eff,sem,sem_reliable\n\
             p.k,1e3,e:b,resistance_ohm,2,0,1.5,0.7071067811865476,1.0,2.0,1,2,0.1,0.2,0.5,2.0,0.5,false\n\
             p.k,1e3,e:b,conductance_S,2,0,0.75,0.3535533905932738,0.5,1.0,1,2,0.1,0.2,0.5,2.0,0.25,false\n\
             p.k,1e3,e:b,resistance_from_mean_conductance_ohm,2,0,1.3333333333333333,,,,1,2,0.1,0.2,0.5,2.0,0.4444444444444444,false\n\
             p.k,1e4,e:b,resistance_ohm,2,0,5.0,1.4142135623730951,4.0,6.0,1,2,0.1,0.2,0.5,2.0,1.0,false\n\
             p.k,1e4,e:b,conductance_S,2,0,0.20833333333333331,0.05892556509887897,0.16666666666666666,0.25,1,2,0.1,0.2,0.5,2.0,0.04166666666666667,false\n\
             p.k,1e4,e:b,resistance_from_mean_conductance_ohm,2,0,4.800000000000001,,,,1,2,0.1,0.2,0.5,2.0,0.9600000000000003,false\n\
             q,0.5,e:b,resistance_ohm,1,0,7.0,,7.0,7.0,1,1,0.1,0.1,,,,\n\
             q,0.5,e:b,conductance_S,1,0,0.14285714285714285,,0.14285714285714285,0.14285714285714285,1,1,0.1,0.1,,,,\n\
             q,0.5,e:b,resistance_from_mean_conductance_ohm,1,0,7.0,,,,1,1,0.1,0.1,,,,\n"
        );
    }

    #[test]
    fn picked_columns_in_asked_order_with_derived_rows() {
        let t = Table::parse(Path::new("s.csv"), LONG).expect("parses");
        let rows = summarize(&t, &Window::default()).expect("summary");
        let pick = |names: &[&str]| {
            let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
            pick_columns(&t, rows.clone(), &names).map(|rows| {
                rows.iter()
                    .map(|r| format!("{}:{}", r.group, r.column))
                    .collect::<Vec<_>>()
            })
        };
        assert_eq!(
            pick(&["n_particles", "resistance_ohm"]).expect("known"),
            [
                "0:n_particles",
                "0:resistance_ohm",
                "0:conductance_S",
                "0:resistance_from_mean_conductance_ohm",
                "1:n_particles",
                "1:resistance_ohm",
                "1:conductance_S",
                "1:resistance_from_mean_conductance_ohm",
            ]
        );
        assert_eq!(
            pick(&["conductance_S"]).expect("derived"),
            ["0:conductance_S", "1:conductance_S"]
        );
        assert_eq!(pick(&[]).expect("all").len(), rows.len());
        let err = pick(&["resistance_full_ohm"])
            .expect_err("unknown")
            .to_string();
        assert!(
            err.contains("no column \"resistance_full_ohm\"")
                && err.contains("resistance_ohm, n_particles, conductance_S"),
            "{err}"
        );
    }

    #[test]
    fn quoting() {
        assert_eq!(quote("a,b"), "\"a,b\"");
        assert_eq!(quote("e:b"), "e:b");
    }
}
