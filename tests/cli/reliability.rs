//! No lost work: bad frames cost their own row, `-o` goes through a temporary file, `--resume`
//! continues an interrupted output exactly, `--follow` reads frames as they are written and
//! never a half-written one, Ctrl-C leaves a valid CSV.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use crate::common::*;

fn edit_line(path: &Path, line: usize, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    assert!(lines[line - 1].contains(from));
    lines[line - 1] = lines[line - 1].replacen(from, to, 1);
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_bad_frame_costs_its_own_row_only() {
    let dir = copy_fixture("liggghts_small");
    let f = dir.path().join("atoms_50500.liggghts");
    let line20 = std::fs::read_to_string(&f)
        .unwrap()
        .lines()
        .nth(19)
        .unwrap()
        .to_string();
    let x = line20.split(' ').nth(2).unwrap().to_string();
    edit_line(&f, 20, &x, "0.0.1");
    let d = dir.path().to_str().unwrap();
    let r = run(&["process", d, "--cathode", "electrode", "--anode", "base"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("atoms_50500.liggghts:20: expected x (a finite number), found \"0.0.1\"; frame written as status=error"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr
            .contains("3 rows written, 0 frame(s) skipped, 1 failed"),
        "{}",
        r.stderr
    );
    let rows = r.rows();
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["ok", "error", "ok"]);
    assert_eq!(rows[1]["timestep"], "50500");
    // `--quiet` hides warnings and the progress bar, never why a row is an error row.
    let q = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
    ]);
    assert_eq!(q.code, 1, "{}", q.stderr);
    assert!(
        q.stderr.contains("error: ") && q.stderr.contains("atoms_50500.liggghts:20: expected x"),
        "{}",
        q.stderr
    );
    assert!(q.stderr.contains("1 failed"), "{}", q.stderr);
    assert_eq!(rows[1]["resistance_ohm"], "");
    // The good frames are those of a clean run.
    let clean = run(&[
        "process",
        fixture("liggghts_small").to_str().unwrap(),
        "--cathode",
        "electrode",
        "--anode",
        "base",
    ])
    .rows();
    assert_eq!(rows[0], clean[0]);
    assert_eq!(rows[2], clean[2]);

    // --fail-fast stops there, and -o keeps the row before it (no .partial left behind).
    let out = dir.path().join("out.csv");
    let r = run(&[
        "process",
        d,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--fail-fast",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert_eq!(parse_csv(&std::fs::read_to_string(&out).unwrap()).len(), 1);
    assert!(!dir.path().join("out.csv.partial").exists());
}

#[test]
fn resume_continues_an_interrupted_output_exactly() {
    let d = fixture("liggghts_furnace_tiny");
    let d = d.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r.csv");
    let o = out.to_str().unwrap();
    let args = [
        "process",
        d,
        "--pair",
        "electrode:base",
        "--pair",
        "electrode:symmetry",
        "--long",
        "--quiet",
        "-o",
        o,
    ];
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let full = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    assert_eq!(lines.len(), 1 + 3 * 2);
    // Cut after: the header; one whole frame; a frame and a half (one of its two mode lines);
    // mid-line. Each resumes to the same file, byte for byte.
    let upto = |n: usize| {
        lines[..n]
            .iter()
            .map(|l| format!("{l}\n"))
            .collect::<String>()
    };
    for cut in [
        upto(1),
        upto(3),
        upto(4),
        format!("{}{}", upto(5), &lines[5][..20]),
        String::new(),
    ] {
        std::fs::write(&out, &cut).unwrap();
        let mut resume = args.to_vec();
        resume.push("--resume");
        let r = run(&resume);
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            full,
            "after cut {cut:?}"
        );
    }
    // A different layout is not resumed into the same file.
    std::fs::write(&out, upto(3)).unwrap();
    let r = run(&[
        "process",
        d,
        "--pair",
        "electrode:base",
        "-o",
        o,
        "--resume",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("different header"), "{}", r.stderr);
}

/// Runs rca with stdout read line by line on a thread.
fn spawn(args: &[&str]) -> (Child, Receiver<String>) {
    let mut child = rca()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for l in BufReader::new(stdout).lines() {
            if tx.send(l.unwrap()).is_err() {
                break;
            }
        }
    });
    (child, rx)
}

fn next_line(rx: &Receiver<String>) -> String {
    rx.recv_timeout(Duration::from_secs(20))
        .expect("no output line within 20 s")
}

/// The top plane of the two-sphere column, m.
const TWO_SPHERE_TOP: f64 = 4.0 * 0.01 - 2.0 * 2e-4 - 1e-4;

/// A scratch directory with the column's scene (planes `bottom` and `top`) and `frames`.
fn two_sphere_dir(frames: &[String]) -> tempfile::TempDir {
    scratch(&plane_scene(ONE_MATERIAL, 0.0, TWO_SPHERE_TOP, ""), frames)
}

fn two_sphere_frame(step: u64, lift: f64) -> String {
    let r = 0.01;
    atoms_frame(
        step,
        &[
            P {
                id: 1,
                kind: 1,
                pos: [0.0, 0.0, r - 2e-4],
                r,
            },
            P {
                id: 2,
                kind: 1,
                pos: [0.0, 0.0, 3.0 * r - 2e-4 - 1e-4 - lift],
                r,
            },
        ],
    )
}

#[test]
fn follow_reads_frames_as_they_come_and_ctrl_c_leaves_a_valid_csv() {
    let dir = two_sphere_dir(&[two_sphere_frame(0, 0.0)]);
    let d = dir.path().to_str().unwrap();
    let (mut child, rx) = spawn(&[
        "process",
        d,
        "--cathode",
        "bottom",
        "--anode",
        "top",
        "--follow",
        "--poll",
        "0.05",
    ]);
    assert!(next_line(&rx).starts_with("timestep,"));
    assert!(next_line(&rx).starts_with("0,"));
    // A frame being written: all its rows but the last line cut short. Never read.
    let frame1 = two_sphere_frame(1, 1e-5);
    let f1 = dir.path().join("dump_1.liggghts");
    std::fs::write(&f1, &frame1[..frame1.len() - 5]).unwrap();
    assert!(
        rx.recv_timeout(Duration::from_millis(600)).is_err(),
        "a half-written frame was read"
    );
    std::fs::write(&f1, &frame1).unwrap();
    let row1 = next_line(&rx);
    assert!(row1.starts_with("1,"), "{row1}");
    // Frames appended to an existing file are picked up too.
    std::fs::write(
        dir.path().join("dump_2.liggghts"),
        two_sphere_frame(2, 2e-5) + &two_sphere_frame(3, 3e-5),
    )
    .unwrap();
    assert!(next_line(&rx).starts_with("2,"));
    assert!(next_line(&rx).starts_with("3,"));
    let status = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let exit = child.wait().unwrap();
    assert_eq!(exit.code(), Some(130));
    assert!(
        rx.recv_timeout(Duration::from_secs(5)).is_err(),
        "nothing after the last row"
    );
    // The rows: each frame once, the resistance rising as the spheres overlap less.
    let p = dir.path().join("check.csv");
    let r = run(&[
        "process",
        d,
        "--cathode",
        "bottom",
        "--anode",
        "top",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rows = parse_csv(&std::fs::read_to_string(&p).unwrap());
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[1]["resistance_ohm"], row1.split(',').nth(2).unwrap());
}

/// Waits (up to a minute: an event, not a time budget) until `path` has `lines` lines.
fn wait_for_lines(path: &std::path::Path, lines: usize) {
    for _ in 0..2400 {
        if std::fs::read_to_string(path).is_ok_and(|t| t.lines().count() >= lines) {
            return;
        }
        std::thread::sleep(Duration::from_millis(25));
    }
    panic!("{} never had {lines} lines", path.display());
}

#[test]
fn follow_until_file_into_a_file() {
    // Rows reach the file while the run goes on; the job script's "done" file ends it after
    // one last read, so the frame written just before it is in, whatever the machine's load.
    let dir = two_sphere_dir(&[two_sphere_frame(0, 0.0)]);
    let d = dir.path().to_str().unwrap();
    let out = dir.path().join("live.csv");
    let done = dir.path().join("done");
    let mut child = rca()
        .args([
            "process",
            d,
            "--cathode",
            "bottom",
            "--anode",
            "top",
            "--follow",
            "--poll",
            "0.05",
            "--until-file",
            done.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .spawn()
        .unwrap();
    wait_for_lines(&out, 2);
    std::fs::write(
        dir.path().join("dump_1.liggghts"),
        two_sphere_frame(5, 1e-5),
    )
    .unwrap();
    std::fs::write(&done, "").unwrap();
    let exit = child.wait().unwrap();
    assert_eq!(exit.code(), Some(0));
    let rows = parse_csv(&std::fs::read_to_string(&out).unwrap());
    let steps: Vec<&str> = rows.iter().map(|r| r["timestep"].as_str()).collect();
    assert_eq!(steps, ["0", "5"]);
}

#[test]
fn follow_idle_exit_ends_a_run_that_has_stopped() {
    // Every frame is there from the start: nothing can arrive late, whatever the load.
    let dir = two_sphere_dir(&[two_sphere_frame(0, 0.0), two_sphere_frame(5, 1e-5)]);
    let r = run(&[
        "process",
        dir.path().to_str().unwrap(),
        "--cathode",
        "bottom",
        "--anode",
        "top",
        "--follow",
        "--poll",
        "0.05",
        "--idle-exit",
        "0.3",
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let steps: Vec<String> = r.rows().iter().map(|r| r["timestep"].clone()).collect();
    assert_eq!(steps, ["0", "5"]);
}

#[test]
fn follow_warns_about_an_untouched_surface_once_over_all_polls() {
    // A settling bed, as a furnace run's first dump: the top plane is touched only from the
    // second frame on, which arrives on a later poll. Said once at the end, over both frames.
    let dir = two_sphere_dir(&[two_sphere_frame(0, 3e-4)]);
    let d = dir.path().to_str().unwrap();
    let out = dir.path().join("live.csv");
    let done_file = dir.path().join("done");
    let child = rca()
        .args([
            "process",
            d,
            "--cathode",
            "bottom",
            "--anode",
            "top",
            "--follow",
            "--poll",
            "0.05",
            "--until-file",
            done_file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_lines(&out, 2);
    std::fs::write(
        dir.path().join("dump_1.liggghts"),
        two_sphere_frame(5, 1e-5),
    )
    .unwrap();
    std::fs::write(&done_file, "").unwrap();
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(0), "{stderr}");
    let rows = parse_csv(&std::fs::read_to_string(&out).unwrap());
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["open", "ok"]);
    assert_eq!(
        stderr.matches("touched by no conductive particle").count(),
        1,
        "{stderr}"
    );
    assert!(
        stderr.contains("surface top is touched by no conductive particle in 1 of 2 frame(s) (first at timestep 0)"),
        "{stderr}"
    );
}

#[test]
fn output_files_are_never_lost_or_mixed() {
    let d = fixture("liggghts_furnace_tiny");
    let d = d.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r.csv");
    let o = out.to_str().unwrap();
    let full_args = [
        "process",
        d,
        "--pair",
        "electrode:base",
        "--pair",
        "electrode:symmetry",
        "--long",
        "--quiet",
        "-o",
        o,
    ];
    assert_eq!(run(&full_args).code, 0);
    let full = std::fs::read_to_string(&out).unwrap();

    // A run that fails before writing a row leaves the earlier output alone.
    let bad = copy_fixture("liggghts_furnace_tiny");
    std::fs::write(bad.path().join("atoms_93750.liggghts"), b"\x00\x01garbage").unwrap();
    let r = run(&[
        "process",
        bad.path().to_str().unwrap(),
        "--pair",
        "electrode:base",
        "-o",
        o,
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);
    assert!(!tmp.path().join("r.csv.partial").exists());

    // The rows of a killed run (left in r.csv.partial) are taken up by --resume.
    let lines: Vec<&str> = full.lines().collect();
    std::fs::remove_file(&out).unwrap();
    std::fs::write(
        tmp.path().join("r.csv.partial"),
        lines[..3].join("\n") + "\n",
    )
    .unwrap();
    let mut resume = full_args.to_vec();
    resume.push("--resume");
    let r = run(&resume);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);
    assert!(!tmp.path().join("r.csv.partial").exists());

    // Other modes are not resumed into a long file (same header, other keys).
    std::fs::write(&out, lines[..3].join("\n") + "\n").unwrap();
    let r = run(&[
        "process",
        d,
        "--pair",
        "electrode:symmetry",
        "--pair",
        "electrode:base",
        "--long",
        "-o",
        o,
        "--resume",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("not those of this run"), "{}", r.stderr);

    // -o through a symlink writes the target and keeps the link.
    let target = tmp.path().join("target.csv");
    let link = tmp.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let r = run(&[
        "process",
        d,
        "--pair",
        "electrode:base",
        "--quiet",
        "-o",
        link.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap().lines().count(), 4);
}

#[test]
fn vtk_collections_list_every_frame_after_a_resume() {
    let d = fixture("liggghts_furnace_tiny");
    let d = d.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let (out, vtk) = (tmp.path().join("r.csv"), tmp.path().join("vtk"));
    let args = [
        "process",
        d,
        "--pair",
        "electrode:base",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
        "--vtk",
        vtk.to_str().unwrap(),
    ];
    assert_eq!(run(&args).code, 0);
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(&out, lines[..2].join("\n") + "\n").unwrap();
    let mut resume = args.to_vec();
    resume.push("--resume");
    assert_eq!(run(&resume).code, 0);
    let pvd = std::fs::read_to_string(vtk.join("electrode-base_particles.pvd")).unwrap();
    for step in ["87500", "93750", "100000"] {
        assert!(pvd.contains(&format!("particles_{step}.vtu")), "{pvd}");
    }
}

#[test]
fn follow_waits_for_the_first_dump() {
    // Started before the simulation has written anything (tutorial §8): rca waits, reads the
    // dumps when they come, and ends when told (--until-file) or after --idle-exit; with
    // nothing ever written it says so.
    let scene = plane_scene(ONE_MATERIAL, 0.0, TWO_SPHERE_TOP, "")
        .replace("[dump]\n", "[dump]\natoms = [\"atoms_*.liggghts\"]\n");
    let dir = scratch(&scene, &[]);
    let d = dir.path().to_str().unwrap();
    let done = dir.path().join("done");
    let args = [
        "process",
        d,
        "--cathode",
        "bottom",
        "--anode",
        "top",
        "--follow",
        "--poll",
        "0.05",
        "--until-file",
        done.to_str().unwrap(),
    ];
    let child = rca()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Most likely after rca's first look; either way the run must read the dump and end.
    std::thread::sleep(Duration::from_millis(200));
    std::fs::write(
        dir.path().join("atoms_0.liggghts"),
        two_sphere_frame(0, 0.0),
    )
    .unwrap();
    std::fs::write(&done, "").unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = parse_csv(&String::from_utf8_lossy(&out.stdout));
    assert_eq!(rows.len(), 1);
    // A "done" file already there (an earlier run's) would end the run at once: refused.
    let r = run(&args);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("exists already"), "{}", r.stderr);
    // Nothing ever comes: an error at the idle exit, naming what was waited for. (Not with
    // --until-file: the test could not know that rca looked before the file appeared.)
    std::fs::remove_file(dir.path().join("atoms_0.liggghts")).unwrap();
    std::fs::remove_file(&done).unwrap();
    let mut idle = args.to_vec();
    idle.truncate(args.len() - 2);
    idle.extend(["--idle-exit", "0.2"]);
    let r = run(&idle);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("no dump appeared within --idle-exit")
            && r.stderr.contains("atoms_*.liggghts"),
        "{}",
        r.stderr
    );
}
