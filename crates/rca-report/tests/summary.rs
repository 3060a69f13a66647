//! `summarize` on the example CSVs in `tests/data/`.

use std::path::{Path, PathBuf};

use rca_report::{Axis, Table, Window, summarize, write_summary_csv};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn summary_csv(name: &str, window: Window) -> String {
    let t = Table::read(&data(name)).expect("example CSV parses");
    let rows = summarize(&t, &window).expect("summary");
    let mut out = Vec::new();
    write_summary_csv(&t, &rows, &mut out).expect("write");
    String::from_utf8(out).expect("utf-8")
}

#[test]
fn wide_and_long_of_one_run_agree() {
    let w = Window {
        from: Some(10.0),
        to: Some(30.0),
        axis: Axis::Time,
    };
    let long = summary_csv("long.csv", w);
    assert_eq!(summary_csv("wide.csv", w), long);
    // 2 modes × (12 numeric columns + 2 derived rows per resistance column).
    assert_eq!(long.lines().count(), 1 + 2 * (12 + 4));
    let base = long
        .lines()
        .find(|l| l.starts_with("electrode:base,resistance_full_ohm,"))
        .expect("row");
    // t = 10 … 30 s in steps of 0.5 s: 41 frames, the inaccurate one at 23.5 s excluded.
    assert!(base.contains(",40,1,"), "{base}");
    assert!(base.contains(",100000,300000,10.0,30.0,"), "{base}");
}

#[test]
fn real_rca_output_with_timings() {
    let csv = summary_csv("single_timings.csv", Window::default());
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "column,n,n_excluded,mean,sd,min,max,first_timestep,last_timestep,first_time_s,last_time_s,tau_int,n_eff,sem,sem_reliable"
    );
    assert_eq!(
        lines[1],
        "resistance_ohm,1,0,0.11427967471089619,,0.11427967471089619,0.11427967471089619,50000,50000,1.0,1.0,,,,"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("solve_s,1,0,0.000148731,"))
    );
}

#[test]
fn sweep_rows_per_parameter_value_and_mode() {
    let csv = summary_csv("sweep.csv", Window::default());
    let resistance: Vec<&str> = csv
        .lines()
        .filter(|l| l.contains(",resistance_full_ohm,"))
        .collect();
    assert_eq!(resistance.len(), (4 + 3) * 2);
    assert!(resistance[0].starts_with(
        "materials.reductant.conductivity,100,electrode:base,resistance_full_ohm,11,1,"
    ));
}

#[test]
fn wide_sweep_agrees_with_long_sweep() {
    let w = Window {
        from: Some(1.0),
        ..Default::default()
    };
    assert_eq!(
        summary_csv("sweep_wide.csv", w),
        summary_csv("sweep.csv", w)
    );
}

#[test]
fn steps_window_on_a_file_without_time() {
    let w = Window {
        from: Some(50_000.0),
        to: Some(100_000.0),
        axis: Axis::Steps,
    };
    let csv = summary_csv("single_no_dt.csv", w);
    let r = csv.lines().nth(1).expect("row");
    assert!(r.starts_with("resistance_ohm,11,0,"), "{r}");
    assert!(r.contains(",50000,100000,,,"), "{r}");
}
