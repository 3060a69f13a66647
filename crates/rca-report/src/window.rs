//! The window of rows a statistic or a band covers: `[from, to]`, both ends inclusive, in
//! seconds of `time_s` or in timesteps.

use crate::ReportError;
use crate::table::{Record, Table};

/// What the window bounds measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Axis {
    /// `time_s`, s.
    #[default]
    Time,
    /// `timestep`.
    Steps,
}

/// `[from, to]`, either end open when `None`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Window {
    /// Lower bound (inclusive), s or timesteps.
    pub from: Option<f64>,
    /// Upper bound (inclusive), s or timesteps.
    pub to: Option<f64>,
    /// Unit of the bounds.
    pub axis: Axis,
}

impl Window {
    /// Whether neither end is set (the whole file).
    pub fn is_all(&self) -> bool {
        self.from.is_none() && self.to.is_none()
    }

    /// The window's position of a record: its time in s or its timestep.
    fn coordinate(&self, r: &Record) -> Option<f64> {
        match self.axis {
            Axis::Time => r.time_s,
            Axis::Steps => Some(r.timestep as f64),
        }
    }

    /// Whether `r` is inside. Without bounds every record is, even one without `time_s`.
    pub fn contains(&self, r: &Record) -> bool {
        if self.is_all() {
            return true;
        }
        self.coordinate(r)
            .is_some_and(|x| self.from.is_none_or(|lo| x >= lo) && self.to.is_none_or(|hi| x <= hi))
    }

    /// `[500 s, end]`, `[start, 2000]` (timesteps have no unit).
    pub fn describe(&self) -> String {
        let unit = match self.axis {
            Axis::Time => " s",
            Axis::Steps => "",
        };
        let end = |b: Option<f64>, open: &str| match b {
            Some(v) => format!("{v}{unit}"),
            None => open.to_string(),
        };
        format!("[{}, {}]", end(self.from, "start"), end(self.to, "end"))
    }

    fn validate(&self) -> Result<(), ReportError> {
        for b in [self.from, self.to].into_iter().flatten() {
            if b.is_nan() {
                return Err(ReportError::BadWindow(format!("bound {b} is not a number")));
            }
        }
        if let (Some(lo), Some(hi)) = (self.from, self.to)
            && lo > hi
        {
            return Err(ReportError::BadWindow(format!(
                "--from {lo} is after --to {hi}"
            )));
        }
        Ok(())
    }
}

impl Table {
    /// The records inside `window`, in file order. Errors when bounds in seconds are given
    /// and the file has no `time_s`, and when no record is inside.
    pub fn select(&self, window: &Window) -> Result<Vec<&Record>, ReportError> {
        window.validate()?;
        if window.axis == Axis::Time && !window.is_all() && !self.has_time() {
            return Err(ReportError::NoTime {
                path: self.path.clone(),
            });
        }
        let picked: Vec<&Record> = self.records.iter().filter(|r| window.contains(r)).collect();
        if picked.is_empty() {
            // Bounds in seconds that are timesteps of the file: the --steps flag was forgotten.
            let as_steps = Window {
                axis: Axis::Steps,
                ..*window
            };
            let steps = self.records.iter().map(|r| r.timestep as f64);
            let (lo, hi) = (
                steps.clone().fold(f64::INFINITY, f64::min),
                steps.fold(f64::NEG_INFINITY, f64::max),
            );
            let among_steps = [window.from, window.to]
                .into_iter()
                .flatten()
                .all(|b| (lo..=hi).contains(&b));
            let n = match window.axis {
                Axis::Time if among_steps => {
                    self.records.iter().filter(|r| as_steps.contains(r)).count()
                }
                _ => 0,
            };
            return Err(ReportError::EmptyWindow {
                path: self.path.clone(),
                window: window.describe(),
                covered: self.covered(),
                hint: if n > 0 {
                    format!("; as timesteps the window holds {n} row(s): pass --steps")
                } else {
                    String::new()
                },
            });
        }
        Ok(picked)
    }

    /// `timesteps 100..=300, 1..=3 s`, or `no data rows`.
    fn covered(&self) -> String {
        let steps = self.records.iter().map(|r| r.timestep);
        let (Some(lo), Some(hi)) = (steps.clone().min(), steps.max()) else {
            return "no data rows".to_string();
        };
        let times: Vec<f64> = self.records.iter().filter_map(|r| r.time_s).collect();
        let t_lo = times.iter().copied().fold(f64::INFINITY, f64::min);
        let t_hi = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if times.is_empty() {
            format!("timesteps {lo}..={hi}, no time_s")
        } else {
            format!("timesteps {lo}..={hi}, {t_lo}..={t_hi} s")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn table(text: &str) -> Table {
        Table::parse(Path::new("w.csv"), text).expect("parses")
    }

    const CSV: &str = "timestep,time_s,resistance_ohm\n100,1,1\n200,2,2\n300,3,3\n400,4,4\n";

    fn steps(t: &Table, w: Window) -> Vec<u64> {
        t.select(&w)
            .expect("non-empty")
            .iter()
            .map(|r| r.timestep)
            .collect()
    }

    #[test]
    fn bounds_are_inclusive_in_seconds_and_steps() {
        let t = table(CSV);
        let w = |from, to, axis| Window { from, to, axis };
        assert_eq!(steps(&t, w(Some(2.0), Some(3.0), Axis::Time)), [200, 300]);
        assert_eq!(
            steps(&t, w(Some(200.0), Some(300.0), Axis::Steps)),
            [200, 300]
        );
        assert_eq!(steps(&t, w(None, Some(1.0), Axis::Time)), [100]);
        assert_eq!(steps(&t, w(Some(4.0), None, Axis::Time)), [400]);
        assert_eq!(steps(&t, Window::default()), [100, 200, 300, 400]);
    }

    #[test]
    fn empty_window_reversed_window_and_missing_time_are_errors() {
        let t = table(CSV);
        let e = t
            .select(&Window {
                from: Some(4.5),
                ..Default::default()
            })
            .expect_err("empty")
            .to_string();
        assert_eq!(
            e,
            "w.csv: no row in the window [4.5 s, end] (the file covers timesteps 100..=400, 1..=4 s)"
        );
        let e = t
            .select(&Window {
                from: Some(3.0),
                to: Some(2.0),
                axis: Axis::Time,
            })
            .expect_err("reversed")
            .to_string();
        assert!(e.contains("after"), "{e}");
        let no_time = table("timestep,time_s,resistance_ohm\n100,,1\n200,,2\n");
        let e = no_time
            .select(&Window {
                from: Some(1.0),
                ..Default::default()
            })
            .expect_err("no time")
            .to_string();
        assert!(e.contains("pass --steps"), "{e}");
        assert_eq!(steps(&no_time, Window::default()), [100, 200]);
    }
}
