//! Plots of the example CSVs in `tests/data/`: PNG and SVG in every layout, checked for
//! size, drawn text and the frames left out; malformed input gives an error, not a panic.

use std::path::{Path, PathBuf};

use rca_report::{Axis, PlotOptions, SkipCounts, Table, Window, plot};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn table(name: &str) -> Table {
    Table::read(&data(name)).expect("example CSV parses")
}

/// Width, height and RGB bytes of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("png written"));
    let mut reader = png::Decoder::new(file).read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Pixels darker than mid-grey in rows `rows` of an RGB image `width` wide.
fn dark_pixels(rgb: &[u8], width: u32, rows: std::ops::Range<u32>) -> usize {
    let w = width as usize;
    rgb.chunks_exact(3)
        .enumerate()
        .filter(|(i, p)| rows.contains(&((i / w) as u32)) && p.iter().all(|c| *c < 100))
        .count()
}

#[test]
fn time_series_png_and_svg_in_every_layout() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The two real lab-bed outputs have no full-furnace factor (full = model resistance).
    let full = "full-furnace resistance (mΩ)";
    for (name, x_label, y_label) in [
        ("single.csv", "time (s)", "resistance (mΩ)"),
        ("single_timings.csv", "time (s)", "resistance (mΩ)"),
        ("single_no_dt.csv", "timestep", full),
        ("wide.csv", "time (s)", full),
        ("long.csv", "time (s)", full),
    ] {
        let t = table(name);
        let png_path = dir.path().join(format!("{name}.png"));
        let report = plot(&t, &png_path, &PlotOptions::default()).expect(name);
        let (w, h, rgb) = decode(&png_path);
        assert_eq!((w, h), (1200, 700), "{name}");
        // The title is the only thing in the top 40 rows: text was rasterised.
        assert!(dark_pixels(&rgb, w, 0..40) > 100, "{name}: no title text");
        let distinct: std::collections::HashSet<&[u8]> = rgb.chunks_exact(3).collect();
        assert!(distinct.len() > 50, "{name}: {} colours", distinct.len());
        assert!(report.points > 0);

        let svg_path = dir.path().join(format!("{name}.svg"));
        plot(&t, &svg_path, &PlotOptions::default()).expect(name);
        let svg = std::fs::read_to_string(&svg_path).expect("svg written");
        assert!(svg.starts_with("<svg"), "{name}");
        assert!(svg.contains(x_label), "{name}: no {x_label:?}");
        assert!(svg.contains(y_label), "{name}: no {y_label:?}");
        assert_eq!(svg.contains("full-furnace"), y_label == full, "{name}");
        assert!(svg.contains("mean ± sd"), "{name}");
    }
}

#[test]
fn open_and_inaccurate_frames_are_counted() {
    let t = table("long.csv");
    let dir = tempfile::tempdir().expect("temp dir");
    let report = plot(&t, &dir.path().join("r.png"), &PlotOptions::default()).expect("plot");
    assert_eq!(
        report.skipped,
        [
            (
                "electrode:base".to_string(),
                SkipCounts {
                    open: 3,
                    inaccurate: 1,
                    error: 0,
                    other: 0
                }
            ),
            (
                "electrode:symmetry".to_string(),
                SkipCounts {
                    open: 3,
                    inaccurate: 0,
                    error: 0,
                    other: 0
                }
            ),
        ]
    );
    assert_eq!(report.points, 2 * 80 - 7);
    assert_eq!(report.unit, "mΩ");
    assert_eq!(
        report.skipped_lines("resistance_full_ohm")[0],
        "electrode:base: 4 frame(s) without a finite resistance_full_ohm left out (3 open, 1 inaccurate)"
    );
}

#[test]
fn sweep_png_and_svg() {
    let t = table("sweep.csv");
    let dir = tempfile::tempdir().expect("temp dir");
    let opts = PlotOptions {
        window: Window {
            from: Some(1.0),
            ..Default::default()
        },
        ..Default::default()
    };
    let png_path = dir.path().join("sweep.png");
    let report = plot(&t, &png_path, &opts).expect("plot");
    // Two parameters: two rows of panels, 480 px each plus the title.
    let (w, h, _) = decode(&png_path);
    assert_eq!((w, h), (1200, 1020));
    assert_eq!(report.points, 2 * (4 + 3));
    let svg_path = dir.path().join("sweep.svg");
    plot(&t, &svg_path, &opts).expect("plot");
    let svg = std::fs::read_to_string(&svg_path).expect("svg written");
    // 100 … 100000 spans 3 decades: log axis; 0.8 … 1.2 does not.
    assert!(svg.contains("materials.reductant.conductivity (log scale)"));
    assert!(svg.contains("materials.ore.diameter_factor"));
    assert!(!svg.contains("materials.ore.diameter_factor (log scale)"));
    assert!(svg.contains("window mean of full-furnace resistance (mΩ)"));
    assert!(
        svg.contains("mean ± sd over 1–5.5 s"),
        "window not in the legend"
    );
    // With the parameters' units (as `rca plot` passes them) they label the x axes.
    let with_units = PlotOptions {
        parameter_units: vec![(
            "materials.reductant.conductivity".to_string(),
            "S/m".to_string(),
        )],
        ..opts.clone()
    };
    plot(&t, &svg_path, &with_units).expect("plot");
    let svg = std::fs::read_to_string(&svg_path).expect("svg written");
    assert!(svg.contains("materials.reductant.conductivity (S/m, log scale)"));
    // The wide layout of the same sweep draws the same points.
    let wide = plot(&table("sweep_wide.csv"), &svg_path, &opts).expect("plot");
    assert_eq!(wide.points, report.points);
    assert_eq!(wide.skipped, report.skipped);
}

#[test]
fn options_size_title_column_and_steps_window() {
    let t = table("single_no_dt.csv");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("r.svg");
    let opts = PlotOptions {
        column: "resistance_ohm".to_string(),
        window: Window {
            from: Some(100_000.0),
            to: None,
            axis: Axis::Steps,
        },
        title: Some("my title".to_string()),
        size: Some((800, 500)),
        parameter_units: Vec::new(),
    };
    plot(&t, &path, &opts).expect("plot");
    let svg = std::fs::read_to_string(&path).expect("svg");
    assert!(svg.contains("width=\"800\"") && svg.contains("height=\"500\""));
    assert!(svg.contains("my title"));
    assert!(svg.contains("model resistance (mΩ)"));
    assert!(
        svg.contains("mean ± sd, 100000–195000 (n = 20)"),
        "band window"
    );
    // A window in seconds on a file without time_s.
    let opts = PlotOptions {
        window: Window {
            from: Some(1.0),
            ..Default::default()
        },
        ..Default::default()
    };
    let e = plot(&t, &path, &opts).expect_err("no time_s").to_string();
    assert!(e.contains("pass --steps"), "{e}");
}

#[test]
fn bad_input_is_an_error_naming_file_and_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let csv = dir.path().join("bad.csv");
    std::fs::write(
        &csv,
        "timestep,time_s,resistance_ohm,resistance_full_ohm,status\n1,0.1,1,2,ok\n2,0.2,1,two,ok\n",
    )
    .expect("write");
    let e = Table::read(&csv).expect_err("malformed").to_string();
    assert!(
        e.ends_with("bad.csv: line 3, column 4 (resistance_full_ohm): \"two\" is not a number"),
        "{e}"
    );

    let t = table("single.csv");
    let e = plot(&t, &dir.path().join("r.pdf"), &PlotOptions::default())
        .expect_err("pdf")
        .to_string();
    assert!(e.contains("use a .png or .svg"), "{e}");
    let opts = PlotOptions {
        column: "nope".to_string(),
        ..Default::default()
    };
    let e = plot(&t, &dir.path().join("r.png"), &opts)
        .expect_err("column")
        .to_string();
    assert!(
        e.contains("no column \"nope\"") && e.contains("resistance_full_ohm"),
        "{e}"
    );
    let e = plot(
        &t,
        &dir.path().join("missing/dir/r.png"),
        &PlotOptions::default(),
    )
    .expect_err("no dir")
    .to_string();
    assert!(e.contains("missing/dir/r.png"), "{e}");

    // Every frame open: nothing to draw.
    std::fs::write(
        &csv,
        "timestep,time_s,resistance_full_ohm,status\n1,0.1,inf,open\n",
    )
    .expect("write");
    let t = Table::read(&csv).expect("parses");
    let e = plot(&t, &dir.path().join("r.png"), &PlotOptions::default())
        .expect_err("all open")
        .to_string();
    assert!(e.contains("no finite resistance_full_ohm"), "{e}");
}

#[test]
fn degenerate_data_does_not_panic() {
    let dir = tempfile::tempdir().expect("temp dir");
    let csv = dir.path().join("flat.csv");
    // One frame; then two identical values at one time; then zero resistance (a short).
    for body in ["1,0.5,0.01\n", "1,0.5,0.01\n2,0.5,0.01\n", "1,0,0\n2,1,0\n"] {
        std::fs::write(&csv, format!("timestep,time_s,resistance_full_ohm\n{body}"))
            .expect("write");
        let t = Table::read(&csv).expect("parses");
        for ext in ["png", "svg"] {
            plot(
                &t,
                &dir.path().join(format!("r.{ext}")),
                &PlotOptions::default(),
            )
            .expect(body);
        }
    }
    // Values near ±f64::MAX (plotters would loop forever on the infinite span): an error.
    std::fs::write(
        &csv,
        "timestep,time_s,resistance_full_ohm\n1,0,1e308\n2,1,-1e308\n",
    )
    .expect("write");
    let t = Table::read(&csv).expect("parses");
    let e = plot(&t, &dir.path().join("r.png"), &PlotOptions::default())
        .expect_err("too wide")
        .to_string();
    assert!(e.contains("too wide for an axis"), "{e}");
    // A sweep over 600 decades cannot have a log axis.
    std::fs::write(
        &csv,
        "timestep,time_s,parameter,value,mode,resistance_full_ohm\n1,0,q,1e300,a,1\n1,0,q,1e-300,a,1\n",
    )
    .expect("write");
    let t = Table::read(&csv).expect("parses");
    let e = plot(&t, &dir.path().join("r.png"), &PlotOptions::default())
        .expect_err("too many decades")
        .to_string();
    assert!(e.contains("too wide"), "{e}");
}
