//! The bad-input corpus: one real LIGGGHTS fixture broken in every way a file can be, each
//! with the exact message (after the scratch directory's path), exit code and rows expected.
//! Nothing panics (`run` asserts it); every message names the file and line, or the frame.

use crate::common::*;

/// What a run of `rca process` on a broken copy of `liggghts_small` must do.
struct Case {
    name: &'static str,
    /// Edits the copy (its directory).
    edit: Box<dyn Fn(&std::path::Path)>,
    code: i32,
    /// The statuses of the rows written, in order.
    statuses: &'static [&'static str],
    /// Must appear on stderr (the path of the copy is removed first).
    message: &'static str,
}

fn rewrite(dir: &std::path::Path, file: &str, f: impl Fn(String) -> String) {
    let p = dir.join(file);
    let t = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, f(t)).unwrap();
}

/// The atom frame of `file` with its columns permuted by `perm` (header and every row).
fn permute(t: String, perm: &[usize]) -> String {
    let mut out = String::new();
    for (k, l) in t.lines().enumerate() {
        if k == 8 {
            let cols: Vec<&str> = l.split_whitespace().skip(2).collect();
            out += &format!(
                "ITEM: ATOMS {} \n",
                perm.iter().map(|&i| cols[i]).collect::<Vec<_>>().join(" ")
            );
        } else if k > 8 {
            let f: Vec<&str> = l.split_whitespace().collect();
            out += &format!(
                "{} \n",
                perm.iter().map(|&i| f[i]).collect::<Vec<_>>().join(" ")
            );
        } else {
            out += l;
            out.push('\n');
        }
    }
    out
}

/// Cut points inside atoms_50500.liggghts (a middle frame) and atoms_51000.liggghts (the
/// last): inside the first header line, after the timestep, inside the box, after the column
/// header, inside the first row, half-way, inside the last number.
fn cuts(t: &str) -> Vec<(&'static str, usize)> {
    let data = t.find("ITEM: ATOMS").unwrap();
    let rows = data + t[data..].find('\n').unwrap() + 1;
    vec![
        ("inside ITEM: TIMESTEP", 5),
        ("after the timestep", t.find("ITEM: NUMBER").unwrap()),
        ("inside the box", t.find("-0.07 0.07").unwrap() + 3),
        ("after the column header", rows),
        ("inside the first row", rows + 40),
        ("half-way", t.len() / 2),
        ("inside the last number", t.len() - 4),
    ]
}

#[test]
fn every_cut_of_a_middle_or_last_frame() {
    for (file, last) in [
        ("atoms_50500.liggghts", false),
        ("atoms_51000.liggghts", true),
    ] {
        let text = std::fs::read_to_string(fixture("liggghts_small").join(file)).unwrap();
        for (what, at) in cuts(&text) {
            let dir = copy_fixture("liggghts_small");
            std::fs::write(dir.path().join(file), &text[..at]).unwrap();
            let r = process_fixture(dir.path(), &[]);
            let statuses: Vec<String> = r.rows().iter().map(|r| r["status"].clone()).collect();
            let ctx = format!(
                "{file} cut {what}: exit {} rows {statuses:?}\n{}",
                r.code, r.stderr
            );
            if what == "inside ITEM: TIMESTEP" {
                // No frame yet: the file is left out, with a warning.
                assert_eq!(r.code, 0, "{ctx}");
                assert_eq!(statuses, ["ok", "ok"], "{ctx}");
                assert!(
                    r.stderr.contains(&format!(
                        "{file}: no frame (empty, or its first header not written yet); left out"
                    )),
                    "{ctx}"
                );
            } else if last {
                // The last frame of a series being written: skipped, never read half.
                assert_eq!(r.code, 0, "{ctx}");
                assert_eq!(statuses, ["ok", "ok"], "{ctx}");
                assert!(
                    r.stderr
                        .contains("skipping this last frame (still being written?)"),
                    "{ctx}"
                );
            } else {
                // A middle frame cut short: its own error row, the others computed.
                assert_eq!(r.code, 1, "{ctx}");
                assert_eq!(statuses, ["ok", "error", "ok"], "{ctx}");
                assert!(r.stderr.contains(&format!("{file}:")), "{ctx}");
                assert!(r.stderr.contains("frame written as status=error"), "{ctx}");
            }
        }
    }
}

#[test]
fn bad_input_corpus() {
    let cases: Vec<Case> = vec![
        Case {
            name: "binary garbage",
            edit: Box::new(|d| {
                let mut x = 0x2545_f491_4f6c_dd1du64;
                let bytes: Vec<u8> = (0..4096)
                    .map(|_| {
                        x ^= x << 13;
                        x ^= x >> 7;
                        x ^= x << 17;
                        (x >> 56) as u8
                    })
                    .collect();
                std::fs::write(d.join("atoms_50500.liggghts"), bytes).unwrap();
            }),
            // Found when the series is opened, before any frame is processed.
            code: 2,
            statuses: &[],
            message: "atoms_50500.liggghts:1: a binary file (LAMMPS `dump_modify binary yes` dumps are not read; write text), not a LIGGGHTS dump",
        },
        Case {
            name: "empty file",
            edit: Box::new(|d| std::fs::write(d.join("atoms_50500.liggghts"), "").unwrap()),
            code: 0,
            statuses: &["ok", "ok"],
            message: "atoms_50500.liggghts: no frame (empty, or its first header not written yet); left out",
        },
        Case {
            name: "header only",
            edit: Box::new(|d| {
                rewrite(d, "atoms_50500.liggghts", |t| {
                    t.lines().take(9).map(|l| format!("{l}\n")).collect()
                })
            }),
            code: 1,
            statuses: &["ok", "error", "ok"],
            message: "atoms_50500.liggghts:1: frame at timestep 50500 is truncated: header announces 800 rows, found 0; frame written as status=error",
        },
        Case {
            name: "a number beyond f64",
            edit: Box::new(|d| {
                rewrite(d, "atoms_50500.liggghts", |t| set_field(t, 20, 2, "1e400"))
            }),
            code: 1,
            statuses: &["ok", "error", "ok"],
            message: "atoms_50500.liggghts:20: expected x (a finite number), found \"1e400\"",
        },
        Case {
            name: "NaN",
            edit: Box::new(|d| rewrite(d, "atoms_50500.liggghts", |t| set_field(t, 30, 5, "nan"))),
            code: 1,
            statuses: &["ok", "error", "ok"],
            message: "atoms_50500.liggghts:30: expected the radius (a finite number), found \"nan\"",
        },
        Case {
            name: "radius column missing",
            edit: Box::new(|d| {
                rewrite(d, "atoms_50500.liggghts", |t| {
                    permute(t, &[0, 1, 2, 3, 4, 6, 7, 8])
                })
            }),
            code: 1,
            statuses: &["ok", "error", "ok"],
            message: "atoms_50500.liggghts: timestep 50500: the atom dump has no radius column, and materials.ore (type 2) gives no `radius` (m)",
        },
        Case {
            // As a run restarted into files of its own leaves: the later file is read.
            name: "timestep duplicated across files",
            edit: Box::new(|d| {
                rewrite(d, "atoms_50500.liggghts", |t| {
                    t.replacen("\n50500\n", "\n50000\n", 1)
                })
            }),
            code: 0,
            statuses: &["ok", "ok"],
            message: "atoms_50000.liggghts: the frame at timestep 50000 (line 1) left out: atoms_50500.liggghts starts at timestep 50000 and is read instead (a restarted run?)",
        },
        Case {
            name: "atom frame without its pair frame",
            edit: Box::new(|d| {
                rewrite(d, "pairs.local", |t| {
                    let i = t.find("ITEM: TIMESTEP\n50500").unwrap();
                    let j = t.find("ITEM: TIMESTEP\n51000").unwrap();
                    format!("{}{}", &t[..i], &t[j..])
                })
            }),
            // That frame's row is an error; the frames after it are still read in step.
            code: 1,
            statuses: &["ok", "error", "ok"],
            message: "atoms_50500.liggghts: timestep 50500: the pair contact dump has no frame for this timestep (read",
        },
        Case {
            // Contacts dumped more often than atoms is a valid setup: the extra frames are unused.
            name: "pair frame without its atom frame",
            edit: Box::new(|d| std::fs::remove_file(d.join("atoms_50500.liggghts")).unwrap()),
            code: 0,
            statuses: &["ok", "ok"],
            message: "",
        },
        Case {
            name: "pair dump naming an unknown id",
            edit: Box::new(|d| {
                rewrite(d, "pairs.local", |t| {
                    let mut l: Vec<String> = t.lines().map(str::to_string).collect();
                    let mut f: Vec<String> = l[9].split(' ').map(str::to_string).collect();
                    f[6] = "99999".to_string();
                    l[9] = f.join(" ");
                    l.join("\n") + "\n"
                })
            }),
            code: 1,
            statuses: &["error", "ok", "ok"],
            message: "timestep 50000: pair contact at",
        },
    ];
    let clean = run(&[
        "process",
        fixture("liggghts_small").to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ])
    .rows();
    for c in &cases {
        let dir = copy_fixture("liggghts_small");
        (c.edit)(dir.path());
        let r = run(&[
            "process",
            dir.path().to_str().unwrap(),
            "--cathode",
            "electrode",
            "--anode",
            "base",
        ]);
        let stderr = r.stderr.replace(&format!("{}/", dir.path().display()), "");
        let statuses: Vec<String> = r.rows().iter().map(|r| r["status"].clone()).collect();
        let ctx = format!("{}: exit {} rows {statuses:?}\n{stderr}", c.name, r.code);
        assert_eq!(r.code, c.code, "{ctx}");
        assert_eq!(statuses, c.statuses, "{ctx}");
        assert!(stderr.contains(c.message), "{ctx}\nexpected: {}", c.message);
        // Rows that are ok are those of the clean run.
        for row in r.rows().iter().filter(|r| r["status"] == "ok") {
            let same = clean
                .iter()
                .find(|c| c["timestep"] == row["timestep"])
                .unwrap();
            assert_eq!(row, same, "{}", c.name);
        }
    }
}

#[test]
fn reordered_columns_and_ids_beyond_32_bits_change_nothing() {
    let dir = copy_fixture("liggghts_tiny");
    // liggghts_tiny has no pair dump of its own here: drop the contact dumps from the scene
    // so that contacts come from positions, and ids can be renumbered freely.
    rewrite(dir.path(), "scene.toml", |t| {
        t.lines()
            .filter(|l| !l.starts_with("pair_") && !l.starts_with("wall_"))
            .map(|l| format!("{l}\n"))
            .collect()
    });
    let d = dir.path().to_str().unwrap();
    let before = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(before.code, 0, "{}", before.stderr);
    rewrite(dir.path(), "atoms.liggghts", |t| {
        let mut out = String::new();
        let mut in_rows = false;
        for l in t.lines() {
            if l.starts_with("ITEM: ATOMS") {
                let cols: Vec<&str> = l.split_whitespace().skip(2).collect();
                // Reversed column order.
                out += &format!(
                    "ITEM: ATOMS {} \n",
                    cols.iter().rev().copied().collect::<Vec<_>>().join(" ")
                );
                in_rows = true;
                continue;
            }
            if l.starts_with("ITEM:") {
                in_rows = false;
            }
            if in_rows {
                let mut f: Vec<String> = l.split_whitespace().map(str::to_string).collect();
                // Ids beyond 32 bits (and near the top of u64 for the first particle).
                let id: u64 = f[0].parse().unwrap();
                f[0] = if id == 1 {
                    (u64::MAX - 1).to_string()
                } else {
                    (id + (1u64 << 40)).to_string()
                };
                f.reverse();
                out += &format!("{} \n", f.join(" "));
            } else {
                out += l;
                out.push('\n');
            }
        }
        out
    });
    let after = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(after.code, 0, "{}", after.stderr);
    assert_eq!(after.stdout, before.stdout);
}
