//! Bad input: a clear message naming the file and line (or frame and particle), exit code 2,
//! never a panic; a truncated last frame is skipped with a warning and the rest kept.

use crate::common::*;

fn fail(dir: &std::path::Path, cathode: &str, anode: &str) -> Run {
    let r = run(&[
        "process",
        dir.to_str().unwrap(),
        "--cathode",
        cathode,
        "--anode",
        anode,
        "--fail-fast",
    ]);
    assert_eq!(
        r.code,
        2,
        "expected exit 2 in {}; stdout {} stderr {}",
        dir.display(),
        r.stdout,
        r.stderr
    );

    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    r
}

/// Copies the small LIGGGHTS fixture and edits one file.
fn edited(file: &str, edit: impl Fn(String) -> String) -> tempfile::TempDir {
    let dir = copy_fixture("liggghts_small");
    let p = dir.path().join(file);
    let text = std::fs::read_to_string(&p).unwrap();
    let new = edit(text.clone());
    assert_ne!(new, text, "the edit changed nothing");
    std::fs::write(p, new).unwrap();
    dir
}

/// Replaces the `col`-th column (0-based) of data line `line` (1-based) with `value`.
#[test]
fn truncated_last_frame_is_skipped_with_a_warning() {
    let dir = copy_fixture("liggghts_small");
    let p = dir.path().join("atoms_51000.liggghts");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, &text[..text.len() * 2 / 3]).unwrap();
    let r = process_fixture(dir.path(), &[]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("warning: ")
            && r.stderr.contains("atoms_51000.liggghts")
            && r.stderr
                .contains("skipping this last frame (still being written?)"),
        "{}",
        r.stderr
    );
    let rows = r.rows();
    assert_eq!(
        rows.iter()
            .map(|r| r["timestep"].as_str())
            .collect::<Vec<_>>(),
        ["50000", "50500"]
    );
    // Cut inside the header too.
    std::fs::write(&p, &text[..40]).unwrap();
    let r = run(&[
        "process",
        dir.path().to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.rows().len(), 2);
}

#[test]
fn truncated_middle_frame_is_an_error_after_the_rows_before_it() {
    let dir = copy_fixture("liggghts_small");
    let p = dir.path().join("atoms_50500.liggghts");
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, &text[..text.len() / 2]).unwrap();
    let r = fail(dir.path(), "electrode", "base");
    assert!(r.stderr.contains("atoms_50500.liggghts:1: frame at timestep 50500 is truncated: header announces 800 rows"), "{}", r.stderr);
    assert_eq!(r.rows().len(), 1, "the row before the bad frame is kept");
}

#[test]
fn malformed_values_name_file_and_line() {
    let cases: Vec<(&str, Box<dyn Fn(String) -> String>, &str)> = vec![
        (
            "atoms_50500.liggghts",
            Box::new(|t| set_field(t, 20, 2, "0.0.1")),
            "atoms_50500.liggghts:20: expected x (a finite number), found \"0.0.1\"",
        ),
        (
            "atoms_50500.liggghts",
            Box::new(|t| set_field(t, 21, 4, "nan")),
            "atoms_50500.liggghts:21: expected z (a finite number), found \"nan\"",
        ),
        (
            "atoms_50500.liggghts",
            Box::new(|t| set_field(t, 22, 5, "0")),
            "atoms_50500.liggghts:22: particle 13 has radius 0 m; radii must be positive",
        ),
        (
            "atoms_50500.liggghts",
            Box::new(|t| set_field(t, 23, 5, "-0.005")),
            "atoms_50500.liggghts:23: particle 14 has radius -0.005 m",
        ),
        (
            "atoms_50500.liggghts",
            Box::new(|t| set_field(t, 24, 0, "1")),
            "atoms_50500.liggghts:24: duplicate particle id 1 (first on line 10)",
        ),
        (
            "atoms_50500.liggghts",
            Box::new(|t| {
                let mut l: Vec<&str> = t.lines().collect();
                let short = l[30]
                    .rsplit_once(' ')
                    .map(|x| x.0)
                    .unwrap()
                    .trim_end()
                    .rsplit_once(' ')
                    .unwrap()
                    .0
                    .to_string();
                let owned: Vec<String> = l
                    .drain(..)
                    .map(String::from)
                    .enumerate()
                    .map(|(k, s)| if k == 30 { short.clone() } else { s })
                    .collect();
                owned.join("\n") + "\n"
            }),
            "atoms_50500.liggghts:31: expected 13 columns, found 12",
        ),
        (
            "atoms_50500.liggghts",
            Box::new(|t| {
                t.replacen(
                    "ITEM: NUMBER OF ATOMS\n800",
                    "ITEM: NUMBER OF ATOMS\n80x",
                    1,
                )
            }),
            "atoms_50500.liggghts:4: expected a row count (integer)",
        ),
        (
            "pairs.local",
            Box::new(|t| set_field(t, 10, 6, "99999")),
            "names particle id 99999, which is not in the atom dump",
        ),
        (
            "walls.local",
            Box::new(|t| set_field(t, 10, 8, "77777")),
            "walls.local:10 names particle id 77777, which is not in the atom dump",
        ),
        (
            "pairs.local",
            Box::new(|t| set_field(t, 10, 13, "0.0004")),
            "the dumps disagree",
        ),
    ];
    for (file, edit, expected) in cases {
        let dir = edited(file, edit);
        let r = fail(dir.path(), "electrode", "base");
        assert!(
            r.stderr.contains(expected),
            "{file}: expected {expected:?} in {}",
            r.stderr
        );
        assert!(r.stderr.lines().count() <= 3, "{}", r.stderr);
    }
}

#[test]
fn duplicate_and_self_contacts_are_errors() {
    let dir = edited("pairs.local", |t| {
        let lines: Vec<&str> = t.lines().collect();
        let mut out: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        out[9] = lines[10].to_string();
        out.join("\n") + "\n"
    });
    let r = fail(dir.path(), "electrode", "base");
    assert!(
        r.stderr.contains("is listed twice, at")
            && r.stderr.contains("pairs.local:10")
            && r.stderr.contains("pairs.local:11"),
        "{}",
        r.stderr
    );
    let dir = edited("pairs.local", |t| {
        let f: Vec<String> = t
            .lines()
            .nth(9)
            .unwrap()
            .split_whitespace()
            .map(String::from)
            .collect();
        set_field(t, 10, 7, &f[6])
    });
    let r = fail(dir.path(), "electrode", "base");
    assert!(
        r.stderr.contains("pairs.local:10 joins particle") && r.stderr.contains("to itself"),
        "{}",
        r.stderr
    );
}

#[test]
fn scene_mistakes() {
    let dir = copy_fixture("liggghts_small");
    let r = fail(dir.path(), "electrod", "base");
    assert!(
        r.stderr
            .contains("no surface named \"electrod\"; the scene defines base, electrode"),
        "{}",
        r.stderr
    );
    let r = fail(dir.path(), "base", "base");
    assert!(
        r.stderr.contains("name two different surfaces"),
        "{}",
        r.stderr
    );
    let dir = edited("scene.toml", |t| {
        t.replace("conductivity = 5000.0", "conductivty = 5000.0")
    });
    let r = fail(dir.path(), "electrode", "base");
    assert!(
        r.stderr.contains("scene.toml: TOML parse error at line")
            && r.stderr
                .contains("unknown field `conductivty`, expected one of"),
        "{}",
        r.stderr
    );
    let dir = edited("scene.toml", |t| t.replace("types = [2]", "types = [3]"));
    let r = fail(dir.path(), "electrode", "base");
    assert!(
        r.stderr.contains(
            "timestep 50000: particle 1 (line 10) has atom type 2, which no [materials] table"
        ),
        "{}",
        r.stderr
    );
    let dir = edited("scene.toml", |t| {
        t.replace("\"pairs.local\"", "\"pairz.local\"")
    });
    let r = fail(dir.path(), "electrode", "base");
    assert!(
        r.stderr
            .contains("dump.pair_contacts = \"pairz.local\" matches no file"),
        "{}",
        r.stderr
    );
    let dir = edited("scene.toml", |t| {
        t.replace("pair_keywords = [\"pos\", ", "pair_keywords = [")
    });
    let r = fail(dir.path(), "electrode", "base");
    assert!(
        r.stderr.contains(
            "pairs.local:9: the dump names compute column 14 but the scene's pair_keywords give 8 columns"
        ),
        "{}",
        r.stderr
    );
    let r = run(&[
        "process",
        "/nonexistent/dir",
        "--cathode",
        "a",
        "--anode",
        "b",
    ]);
    assert_eq!(r.code, 2);
    // The misspelt dumps are named, not a scene beside them.
    assert!(
        r.stderr
            .contains("/nonexistent/dir: no such file or directory"),
        "{}",
        r.stderr
    );
    // An existing folder without a scene: the scene is named.
    let empty = tempfile::tempdir().unwrap();
    let d = empty.path().to_str().unwrap();
    let r = run(&["process", d, "--cathode", "a", "--anode", "b"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("scene file not found"), "{}", r.stderr);
}

#[test]
fn a_run_stopped_by_a_bad_frame_says_nothing_of_the_frames_after_it() {
    // Frame 50000 names an unknown atom type; 50500, now the last, ends without its newline.
    // On one thread each batch is one frame, and 50500 is read while 50000 is processed. With
    // --fail-fast the run stops at 50000, and 50500 is not reported as skipped: its warning
    // belongs to a batch never taken up.
    let dir = edited("atoms_50000.liggghts", |t| set_field(t, 12, 1, "99"));
    std::fs::remove_file(dir.path().join("atoms_51000.liggghts")).unwrap();
    let last = dir.path().join("atoms_50500.liggghts");
    let text = std::fs::read_to_string(&last).unwrap();
    std::fs::write(&last, text.trim_end_matches('\n')).unwrap();
    let args = |more: &[&str]| {
        let mut a = vec!["--threads", "1"];
        a.extend_from_slice(more);
        process_fixture(dir.path(), &a)
    };
    let r = args(&["--fail-fast"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("atom type 99"), "{}", r.stderr);
    assert!(!r.stderr.contains("skipping"), "{}", r.stderr);
    // Without --fail-fast: the error row, then the skipped last frame, told in that order.
    let r = args(&[]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    let bad = r.stderr.find("atom type 99").expect("error told");
    let skipped = r
        .stderr
        .find("skipping this last frame")
        .expect("skip told");
    assert!(bad < skipped, "{}", r.stderr);
    assert_eq!(r.stdout.lines().count(), 2, "{}", r.stdout);
}

#[test]
fn timesteps_that_restart_in_one_file_keep_the_later_frames() {
    // The two frames of the tiny fixture's multi-frame file, in reverse order (what
    // `reset_timestep` after a minimisation, or a restarted run appending, leaves): the frame
    // after the restart supersedes the one before it, which is left out with a warning naming
    // file and line; `rca inspect` reports the restart.
    let tmp = copy_fixture("liggghts_tiny");
    let f = tmp.path().join("atoms.liggghts");
    let t = std::fs::read_to_string(&f).unwrap();
    let second = t[10..].find("ITEM: TIMESTEP").unwrap() + 10;
    let reversed = format!("{}{}", &t[second..], &t[..second]);
    let restart_line = t[second..].lines().count() + 1;
    std::fs::write(&f, &reversed).unwrap();
    let d = tmp.path().to_str().unwrap();
    let r = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rows = r.rows();
    // The frame read is the one after the restart: the file's earlier timestep.
    let first_step: u64 = t.lines().nth(1).unwrap().trim().parse().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["timestep"], first_step.to_string());
    let original = run(&[
        "process",
        fixture("liggghts_tiny").to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ]);
    assert_eq!(r.stdout.lines().nth(1), original.stdout.lines().nth(1));
    assert!(
        r.stderr.contains(&format!(
            "atoms.liggghts: the frame at timestep {} (line 1) left out: the timesteps restart at line {restart_line} (timestep {first_step})",
            reversed.lines().nth(1).unwrap().trim()
        )),
        "{}",
        r.stderr
    );
    let r = run(&["inspect", f.to_str().unwrap()]);
    assert!(
        r.stdout.contains(&format!(
            "note: the timesteps restart at line {restart_line}"
        )),
        "{}",
        r.stdout
    );
}

#[test]
fn a_closed_stderr_gives_a_documented_exit_code_not_a_panic() {
    // `rca process bad 2>&1 | head -1`: the reader has gone when the error is written (here
    // before the process starts, so that every write fails).
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let code = rca()
        .args([
            "process",
            "/nonexistent/dir",
            "--cathode",
            "a",
            "--anode",
            "b",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(writer)
        .status()
        .unwrap()
        .code();
    assert_eq!(code, Some(2));
}

#[test]
fn an_unquoted_glob_gives_several_dump_files() {
    // `rca process small/atoms_5*.liggghts …` as the shell expands it: the same rows as the
    // folder; a contact dump among them is named.
    let dir = fixture("liggghts_small");
    let files: Vec<String> = [
        "atoms_50000.liggghts",
        "atoms_50500.liggghts",
        "atoms_51000.liggghts",
    ]
    .iter()
    .map(|f| dir.join(f).to_string_lossy().into_owned())
    .collect();
    let mut args: Vec<&str> = vec!["process"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--cathode", "electrode", "--anode", "base"]);
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let whole = run(&[
        "process",
        dir.to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ]);
    assert_eq!(r.stdout, whole.stdout);
    let pairs = dir.join("pairs.local").to_string_lossy().into_owned();
    let r = run(&[
        "process",
        &files[0],
        &pairs,
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("pairs.local: a dump local (contacts), not an atom dump"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_surface_nothing_touches_is_said_once_and_is_an_error_in_check() {
    // A wrong mesh index: every row is open. `rca process` says so once per run (exit 0: the
    // rows are what the dumps give), `rca check` calls it an error.
    let tmp = copy_fixture("liggghts_small");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let i = text.find("[surfaces.electrode]").unwrap();
    let (head, tail) = text.split_at(i);
    std::fs::write(
        &scene,
        format!("{head}{}", tail.replacen("mesh = 1", "mesh = 5", 1)),
    )
    .unwrap();
    let d = tmp.path().to_str().unwrap();
    let r = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.rows().iter().all(|row| row["status"] == "open"));
    assert_eq!(
        r.stderr
            .matches("surface electrode is touched by no conductive particle in 3 frame(s)")
            .count(),
        1,
        "{}",
        r.stderr
    );
    let r = run(&["check", d, "--pair", "electrode:base"]);
    assert_ne!(r.code, 0, "{}", r.stdout);
    assert!(
        r.stdout
            .contains("error: surface electrode is touched by no conductive particle"),
        "{}",
        r.stdout
    );
}

#[test]
fn small_mistakes_get_a_hint() {
    // `rca summary --from STEP` without --steps, `rca check` without a mode, and a sweep key
    // that names no table: each message says what to do.
    let dir = fixture("liggghts_small");
    let d = dir.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("r.csv");
    let r = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run(&["summary", csv.to_str().unwrap(), "--from", "50500"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("as timesteps the window holds 2 row(s): pass --steps"),
        "{}",
        r.stderr
    );
    let r = run(&[
        "summary",
        csv.to_str().unwrap(),
        "--from",
        "50500",
        "--steps",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run(&["check", d]);
    assert!(
        r.stdout.contains("pass --pair CATHODE:ANODE"),
        "{}",
        r.stdout
    );
    let r = run(&[
        "sweep",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--set",
        "coke.conductivity=1000,2000",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("no material or surface is called \"coke\" (materials: ore, reductant; surfaces: base, electrode)"),
        "{}",
        r.stderr
    );
}

#[test]
fn the_same_error_in_every_frame_is_said_once_with_the_count() {
    // Keywords that do not match the pair dump: every frame fails the same way.
    let tmp = copy_fixture("liggghts_small");
    let scene = tmp.path().join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(
        &scene,
        text.replace("pair_keywords = [\"pos\", ", "pair_keywords = ["),
    )
    .unwrap();
    let d = tmp.path().to_str().unwrap();
    let r = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
    ]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert_eq!(r.rows().len(), 3);
    assert_eq!(
        r.stderr.matches("the dump names compute column 14").count(),
        1,
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("the same error in 2 more frame(s)"),
        "{}",
        r.stderr
    );
}

/// A scene without `pair_keywords` for a deck whose compute has other keywords: the error
/// says what the columns were taken for and which setting to give, not only the value.
#[test]
fn contact_columns_read_by_default_keywords_say_which_setting_to_give() {
    let dir = copy_fixture("liggghts_small");
    let scene = dir.path().join("scene.toml");
    let text: String = std::fs::read_to_string(&scene)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("pair_keywords"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&scene, text).unwrap();
    let d = dir.path().to_str().unwrap();
    let r = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("pairs.local:10")
            && r.stderr.contains("list them in [dump] pair_keywords"),
        "{}",
        r.stderr
    );
}

/// A directory where a file is wanted: the I/O error once, and what each command takes.
#[test]
fn a_directory_for_a_file_is_said_once_with_what_is_wanted() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    for args in [vec!["inspect", d], vec!["summary", d]] {
        let r = run(&args);
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert_eq!(
            r.stderr.matches("Is a directory").count(),
            1,
            "{}",
            r.stderr
        );
        assert!(r.stderr.contains("a CSV"), "{}", r.stderr);
    }
}
