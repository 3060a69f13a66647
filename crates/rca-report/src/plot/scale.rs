//! Axis labels and units: resistances in Ω, mΩ or µΩ, whichever puts the largest magnitude
//! in [1, 1000) (µΩ for anything smaller), so tick labels stay short.

/// How to show a column on an axis.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct AxisUnit {
    /// Multiply SI values by this (1e3 for mΩ).
    pub factor: f64,
    /// `mΩ`, `s`, or empty.
    pub unit: String,
    /// Axis description, e.g. `full-furnace resistance (mΩ)`.
    pub label: String,
}

/// The unit of `column` for values whose largest magnitude is `max_abs` (SI units).
pub(crate) fn axis_unit(column: &str, max_abs: f64) -> AxisUnit {
    if let Some(base) = column.strip_suffix("_ohm") {
        let (factor, unit) = if max_abs >= 1.0 || max_abs == 0.0 || !max_abs.is_finite() {
            (1.0, "Ω")
        } else if max_abs >= 1e-3 {
            (1e3, "mΩ")
        } else {
            (1e6, "µΩ")
        };
        let what = match base {
            "resistance_full" => "full-furnace resistance".to_string(),
            "resistance" => "model resistance".to_string(),
            other => other.replace('_', " "),
        };
        return AxisUnit {
            factor,
            unit: unit.to_string(),
            label: format!("{what} ({unit})"),
        };
    }
    if let Some(base) = column.strip_suffix("_s") {
        return AxisUnit {
            factor: 1.0,
            unit: "s".to_string(),
            label: format!("{} (s)", base.replace('_', " ")),
        };
    }
    AxisUnit {
        factor: 1.0,
        unit: String::new(),
        label: column.to_string(),
    }
}

/// [`axis_unit`] of `table`'s column `column`; a full-furnace resistance that equals the
/// model resistance in every record (a scene without full-furnace factors, e.g. a lab bed)
/// is labelled plain `resistance`.
pub(crate) fn table_axis_unit(
    table: &crate::table::Table,
    column: usize,
    max_abs: f64,
) -> AxisUnit {
    let mut u = axis_unit(&table.columns[column], max_abs);
    let model = table.columns.iter().position(|c| c == "resistance_ohm");
    // Some finite value is needed to tell: an all-open table proves nothing.
    if table.columns[column] == "resistance_full_ohm"
        && let Some(m) = model
        && table
            .records
            .iter()
            .any(|r| r.values[column].is_some_and(f64::is_finite))
        && table
            .records
            .iter()
            .all(|r| match (r.values[column], r.values[m]) {
                (Some(a), Some(b)) => a == b || (a.is_nan() && b.is_nan()),
                (a, b) => a.is_none() && b.is_none(),
            })
    {
        u.label = format!("resistance ({})", u.unit);
    }
    u
}

/// Tick label: plain with at most 6 decimals and no trailing zeros for 1e-3 ≤ |v| < 1e4,
/// otherwise `2.5e6` (at most 4 significant digits). Hides the rounding noise of tick
/// positions (`0.30000000000000004` → `0.3`).
pub(crate) fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".to_string();
    }
    if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.6}");
        return s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    tick_exp(v)
}

/// Tick label in exponent form, at most 4 significant digits: `1e3`, `2.5e-6`.
pub(crate) fn tick_exp(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let s = format!("{v:.3e}");
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resistance_scale_is_chosen_by_magnitude() {
        let u = axis_unit("resistance_full_ohm", 0.0123);
        assert_eq!(
            (u.factor, u.label.as_str()),
            (1e3, "full-furnace resistance (mΩ)")
        );
        assert_eq!(
            axis_unit("resistance_ohm", 2.5).label,
            "model resistance (Ω)"
        );
        assert_eq!(axis_unit("resistance_ohm", 4e-5).unit, "µΩ");
        assert_eq!(axis_unit("solve_s", 1.0).label, "solve (s)");
        assert_eq!(axis_unit("n_contacts", 500.0).label, "n_contacts");
    }

    /// A lab bed's table (full = model resistance) is labelled plain `resistance`; a furnace's
    /// (full = model × factor) stays `full-furnace`.
    #[test]
    fn full_furnace_label_only_with_a_factor() {
        let head = "timestep,time_s,resistance_ohm,resistance_full_ohm,connected,status\n";
        let lab = format!("{head}1,0.1,0.5,0.5,true,ok\n2,0.2,inf,inf,false,open\n");
        let furnace = format!("{head}1,0.1,0.5,0.04,true,ok\n");
        let all_open = format!("{head}1,0.1,inf,inf,false,open\n");
        for (text, max, want) in [
            (lab, 2.0, "resistance (Ω)"),
            (furnace, 0.04, "full-furnace resistance (mΩ)"),
            (all_open, 0.04, "full-furnace resistance (mΩ)"),
        ] {
            let t = crate::table::Table::parse(std::path::Path::new("r.csv"), &text).unwrap();
            let col = t.column("resistance_full_ohm").unwrap();
            assert_eq!(table_axis_unit(&t, col, max).label, want);
        }
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(12.5), "12.5");
        assert_eq!(tick(1000.0), "1000");
        assert_eq!(tick(1e5), "1e5");
        assert_eq!(tick(2.5e-6), "2.5e-6");
        assert_eq!(tick(0.002), "0.002");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-1.23456e7), "-1.235e7");
        assert_eq!(tick_exp(100.0), "1e2");
    }
}
