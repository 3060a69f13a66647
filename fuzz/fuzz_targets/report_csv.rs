//! The resistance CSVs that `rca summary` and `rca plot` read (`rca_report::Table`): every
//! layout rca writes (single mode, long and wide multi-mode, sweeps), or anything else.
//! `Table::parse`; on success, `summarize` over the whole file and over a window in each axis,
//! and `write_summary_csv`. (Plotting is not fuzzed.)
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use rca_report::{Axis, Table, Window, summarize, write_summary_csv};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let table = match Table::parse(Path::new("fuzz/r.csv"), &text) {
        Ok(t) => t,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    for r in &table.records {
        assert!(r.group < table.groups.len());
        assert_eq!(r.values.len(), table.columns.len());
    }
    let _ = table.has_time();
    let _ = table.key_columns();
    let mid = table.records.get(table.records.len() / 2);
    let windows = [
        Window::default(),
        Window {
            from: mid.and_then(|r| r.time_s),
            to: None,
            axis: Axis::Time,
        },
        Window {
            from: None,
            to: mid.map(|r| r.timestep as f64),
            axis: Axis::Steps,
        },
    ];
    for w in &windows {
        let _ = w.describe();
        match summarize(&table, w) {
            Ok(rows) => {
                let mut out = Vec::new();
                write_summary_csv(&table, &rows, &mut out).expect("in memory");
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
