//! The CSV schema seen from both sides: `rca-process` writes a table in every layout, and
//! `rca-report` reads it back to the same numbers, groups and statuses (both take the
//! columns from `rca-schema`; this test fails if one side drifts from the other).

use std::path::Path;

use rca_process::{FrameResult, Header, Layout, ModeResult, Status, Table, Timings};
use rca_report::Format;

fn mode(k: usize, status: Status) -> ModeResult {
    let r = 0.25 * (k + 1) as f64;
    ModeResult {
        resistance_ohm: (status != Status::Inaccurate).then_some(match status {
            Status::Open => f64::INFINITY,
            _ => r,
        }),
        resistance_full_ohm: (status != Status::Inaccurate).then_some(match status {
            Status::Open => f64::INFINITY,
            _ => 2.0 * r,
        }),
        connected: status != Status::Open,
        status,
        n_cathode: 3 + 2 * k,
        n_anode: 4 + 3 * k,
        n_network: 50 + k,
        n_deep: k,
        solver: Some(rca_solver::Method::Cg),
        error_estimate: Some(1e-13 * (k + 3) as f64),
        current_imbalance: Some(1e-15 * (k + 1) as f64),
        residual: Some(3e-16 * (k + 2) as f64),
    }
}

fn frame(step: u64, modes: usize) -> FrameResult {
    let statuses = [Status::Ok, Status::Open, Status::Inaccurate, Status::Short];
    FrameResult {
        timestep: step,
        time_s: Some(step as f64 * 1e-4),
        n_particles: 100 + step as usize,
        n_conductive: 90,
        n_contacts: 200,
        modes: (0..modes)
            .map(|k| mode(k + step as usize, statuses[(k + step as usize) % 4]))
            .collect(),
        timings: Timings {
            parse_s: 0.5,
            contacts_s: 0.25,
            graph_s: 0.125,
            solve_s: 1.0,
        },
    }
}

fn write(table: &Table, frames: &[FrameResult], sweep: &[(&str, f64)]) -> String {
    let mut text = table.header().join(",") + "\n";
    for f in frames {
        let keys: Vec<Option<(&str, f64)>> = if sweep.is_empty() {
            vec![None]
        } else {
            sweep.iter().copied().map(Some).collect()
        };
        for k in keys {
            for line in table.lines(f, k) {
                text += &(line.join(",") + "\n");
            }
        }
    }
    text
}

#[test]
fn every_layout_reads_back_to_what_was_written() {
    let names = ["electrode:base", "electrode:symmetry", "a:b"];
    for (n_modes, layout, sweep, timings, format) in [
        (1, Layout::Wide, false, false, Format::Single),
        (1, Layout::Wide, false, true, Format::Single),
        (3, Layout::Wide, false, true, Format::Wide),
        (3, Layout::Long, false, false, Format::Long),
        (2, Layout::Long, true, true, Format::Sweep),
        (2, Layout::Wide, true, false, Format::Sweep),
    ] {
        let header = Header {
            modes: names[..n_modes].iter().map(|s| s.to_string()).collect(),
            layout,
            timings,
            sweep,
        };
        let table = Table {
            header: header.clone(),
        };
        let frames: Vec<FrameResult> = (0..4).map(|s| frame(s * 10, n_modes)).collect();
        let values: &[(&str, f64)] = if sweep {
            &[
                ("materials.coke.conductivity", 100.0),
                ("materials.coke.conductivity", 1e4),
            ]
        } else {
            &[]
        };
        let text = write(&table, &frames, values);
        let what = format!("{n_modes} modes, {layout:?}, sweep {sweep}, timings {timings}");
        let read = rca_report::Table::parse(Path::new("t.csv"), &text).expect(&what);
        assert_eq!(read.format, format, "{what}");
        let groups = n_modes * values.len().max(1);
        assert_eq!(read.groups.len(), groups, "{what}");
        assert_eq!(read.records.len(), frames.len() * groups, "{what}");
        let col = |name: &str| read.column(name).expect(name);
        for rec in &read.records {
            let g = &read.groups[rec.group];
            let m = names
                .iter()
                .position(|n| Some(*n) == g.key.mode.as_deref())
                .unwrap_or(0);
            let f = frames
                .iter()
                .find(|f| f.timestep == rec.timestep)
                .expect("frame");
            let want = &f.modes[m];
            assert_eq!(rec.time_s, f.time_s, "{what}");
            assert_eq!(rec.status.as_deref(), Some(want.status.as_str()), "{what}");
            let got = rec.values[col("resistance_full_ohm")];
            match want.resistance_full_ohm {
                Some(v) => assert_eq!(got, Some(v), "{what}"),
                None => assert!(got.is_some_and(f64::is_nan), "{what}"),
            }
            // Every numeric column of the schema, by name.
            let opt = |v: Option<f64>| v.or(Some(f64::NAN));
            for (name, v) in [
                ("resistance_ohm", opt(want.resistance_ohm)),
                ("n_cathode", Some(want.n_cathode as f64)),
                ("n_anode", Some(want.n_anode as f64)),
                ("n_network", Some(want.n_network as f64)),
                ("n_deep", Some(want.n_deep as f64)),
                ("current_imbalance", opt(want.current_imbalance)),
                ("residual", opt(want.residual)),
                ("error_estimate", opt(want.error_estimate)),
                ("n_conductive", Some(f.n_conductive as f64)),
                ("n_contacts", Some(f.n_contacts as f64)),
            ] {
                let got = rec.values[col(name)];
                let same = match (got, v) {
                    (Some(a), Some(b)) => a == b || (a.is_nan() && b.is_nan()),
                    _ => false,
                };
                assert!(same, "{what}: {name} = {got:?}, wrote {v:?}");
            }
            assert_eq!(
                rec.values[col("n_particles")],
                Some(f.n_particles as f64),
                "{what}"
            );
            assert_eq!(
                read.columns.iter().any(|c| c == "solve_s"),
                timings,
                "{what}"
            );
            if timings {
                assert_eq!(rec.values[col("solve_s")], Some(1.0), "{what}");
            }
            if sweep {
                assert!(g.value == Some(100.0) || g.value == Some(1e4), "{what}");
            }
        }
        // Every numeric column the writer has is one the reader knows, and text stays text.
        for c in ["connected", "status", "solver"] {
            assert!(!read.columns.iter().any(|x| x == c), "{what}: {c}");
        }
        // The keys the resume logic expects are those the lines carry.
        let sweep_keys: Vec<(String, f64)> =
            values.iter().map(|(p, v)| (p.to_string(), *v)).collect();
        let point = rca_schema::resume_point(
            text.as_bytes(),
            &table.header(),
            &header.frame_keys(&sweep_keys),
        )
        .expect(&what)
        .expect("complete frames");
        assert_eq!(point.timestep, 30, "{what}");
        assert_eq!(point.len_bytes, text.len() as u64, "{what}");
    }
}
