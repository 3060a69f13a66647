//! The native DEM reference end to end: `rca furnace` → `rca dem` → `rca process`, and the
//! determinism contract (same seed, any thread count, same bytes).

use crate::common::*;

/// `rca furnace` of the tiny case (scale 1/12, diameter factor 1.5, about 1 000 particles)
/// into `out`.
fn furnace_gen(out: &str) {
    let r = run(&[
        "furnace",
        "--case",
        "base",
        "--scale",
        "12",
        "--diameter-factor",
        "1.5",
        "--out",
        out,
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn dem_output_is_read_by_process_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let gen_dir = dir.path().join("gen");
    let g = gen_dir.to_str().unwrap();
    furnace_gen(g);
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("dem{threads}"));
        let o = out.to_str().unwrap();
        let r = run(&[
            "dem",
            g,
            "--out",
            o,
            "--time",
            "1.5",
            "--prefill",
            "0.5",
            "--dump-every",
            "0.5",
            "--threads",
            threads,
            "--quiet",
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        outputs.push(out);
    }
    // A second run into the same folder would mix its dumps with the first's: refused, naming
    // a file, unless told to overwrite; a GEN that `rca furnace` did not write is named too.
    let o = outputs[0].to_str().unwrap();
    let again = [
        "dem",
        g,
        "--out",
        o,
        "--time",
        "0.01",
        "--prefill",
        "0.0",
        "--quiet",
    ];
    let r = run(&again);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("holds another run's files") && r.stderr.contains("atoms_"),
        "{}",
        r.stderr
    );
    let r = run(&[
        "dem",
        o,
        "--out",
        dir.path().join("x").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        r.stderr.contains("no case.toml") && r.stderr.contains("rca furnace"),
        "{}",
        r.stderr
    );
    // Byte-identical dumps for 1 and 2 threads.
    let mut names: Vec<_> = std::fs::read_dir(&outputs[0])
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    let dumps: Vec<_> = names
        .iter()
        .filter(|n| n.to_string_lossy().contains('_'))
        .collect();
    assert!(dumps.len() >= 9, "{names:?}");
    for n in &dumps {
        let a = std::fs::read(outputs[0].join(n)).unwrap();
        let b = std::fs::read(outputs[1].join(n)).unwrap();
        assert!(
            a == b,
            "{} differs between 1 and 2 threads",
            n.to_string_lossy()
        );
    }
    // rca process reads the DEM's dumps with no change.
    let o = outputs[0].to_str().unwrap();
    let p = run(&[
        "process",
        o,
        "--cathode",
        "electrode",
        "--anode",
        "base",
        "--quiet",
    ]);
    assert_eq!(p.code, 0, "{}", p.stderr);
    let rows = p.rows();
    assert!(rows.len() >= 3);
    let last = rows.last().unwrap();
    assert!(num(last, "n_particles") > 300.0, "{last:?}");
    assert!(num(last, "n_contacts") > 100.0, "{last:?}");
    assert!(num(last, "n_anode") > 0.0, "{last:?}");
}

/// Every file of run `a` equals run `b`'s, but `log.furnace`'s header line (the thread
/// count) and loop-time line, and the checkpoint; lists what differs.
fn same_run_files(a: &std::path::Path, b: &std::path::Path) -> Vec<String> {
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with("dem_checkpoint"))
            .collect();
        v.sort();
        v
    };
    let (na, nb) = (names(a), names(b));
    if na != nb {
        return vec![format!("file lists differ: {na:?} vs {nb:?}")];
    }
    let log = |d: &std::path::Path| -> Vec<String> {
        std::fs::read_to_string(d.join("log.furnace"))
            .unwrap()
            .lines()
            .skip(1)
            .filter(|l| !l.starts_with("Loop time"))
            .map(str::to_string)
            .collect()
    };
    let mut bad = Vec::new();
    for n in &na {
        let same = if n == "log.furnace" {
            log(a) == log(b)
        } else {
            std::fs::read(a.join(n)).unwrap() == std::fs::read(b.join(n)).unwrap()
        };
        if !same {
            bad.push(n.clone());
        }
    }
    bad
}

/// A run killed after a checkpoint and resumed (on another thread count) writes the bytes
/// of a run never stopped; a finished run continued to a longer --time too; a checkpoint of
/// other options, another GEN, another build, a later time or a damaged file is refused with
/// the reason.
#[test]
fn dem_resumed_from_a_checkpoint_writes_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let gen_dir = dir.path().join("gen");
    let g = gen_dir.to_str().unwrap();
    furnace_gen(g);
    let dem = |out: &std::path::Path, time: &str, threads: &str, extra: &[&str]| {
        let mut a = vec![
            "dem",
            g,
            "--out",
            out.to_str().unwrap(),
            "--time",
            time,
            "--prefill",
            "0.5",
            "--dump-every",
            "0.25",
            "--threads",
            threads,
            "--quiet",
        ];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let ok = |args: Vec<String>| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = run(&a);
        assert_eq!(r.code, 0, "{a:?}: {}", r.stderr);
    };
    let reference = dir.path().join("reference");
    ok(dem(&reference, "3", "1", &[]));

    // Killed once its first checkpoint is there, resumed on one thread instead of two.
    let cut = dir.path().join("cut");
    let mut child = rca()
        .args(dem(&cut, "3", "2", &["--checkpoint-every", "0.5"]))
        .spawn()
        .unwrap();
    let ck = cut.join("dem_checkpoint.bin");
    let t0 = std::time::Instant::now();
    while !ck.exists() && t0.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let log = std::fs::read_to_string(cut.join("log.furnace")).unwrap_or_default();
    assert!(
        ck.exists() && !log.contains("Loop time"),
        "the run was not stopped in the middle"
    );
    ok(dem(
        &cut,
        "3",
        "1",
        &["--checkpoint-every", "0.5", "--resume"],
    ));
    assert_eq!(same_run_files(&reference, &cut), Vec::<String>::new());

    // A finished run continued to a longer time. 1.75 s is not a dump step (dt 1.6e-4 s, a
    // dump every 1 563 steps), so its log row exists only because the run ended there: the
    // checkpoint leaves it out, and the continuation's log is the longer run's.
    let longer = dir.path().join("longer");
    ok(dem(&longer, "1.75", "2", &["--checkpoint-every", "100"]));
    let at_175 = std::fs::read(longer.join("dem_checkpoint.bin")).unwrap();
    ok(dem(
        &longer,
        "3",
        "2",
        &["--resume", "--checkpoint-every", "100"],
    ));
    assert_eq!(same_run_files(&reference, &longer), Vec::<String>::new());

    // Back to the checkpoint at 1.75 s, resumed to 2.5 s: the frames after 2.5 s of the
    // longer run are gone, the rest is a 2.5 s run's.
    let shorter = dir.path().join("shorter");
    std::fs::create_dir(&shorter).unwrap();
    for e in std::fs::read_dir(&longer).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), shorter.join(e.file_name())).unwrap();
    }
    std::fs::write(shorter.join("dem_checkpoint.bin"), &at_175).unwrap();
    ok(dem(&shorter, "2.5", "1", &["--resume"]));
    let reference_25 = dir.path().join("reference_2.5");
    ok(dem(&reference_25, "2.5", "1", &[]));
    assert_eq!(
        same_run_files(&reference_25, &shorter),
        Vec::<String>::new()
    );

    // Refusals, each naming the checkpoint and the reason.
    let refused = |args: Vec<String>, want: &[&str]| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = run(&a);
        assert_ne!(r.code, 0, "{a:?} should be refused");
        for w in want {
            assert!(r.stderr.contains(w), "{a:?}: {} should say {w:?}", r.stderr);
        }
    };
    refused(
        dem(&longer, "3", "1", &["--resume", "--seed", "7"]),
        &["dem_checkpoint.bin", "other options", "--seed 15485941 → 7"],
    );
    refused(
        dem(&longer, "2", "1", &["--resume"]),
        &["at 3 s, after the end of this run (--time 2 s)"],
    );
    refused(
        dem(&reference, "3", "1", &["--resume"]),
        &["no checkpoint", "--checkpoint-every"],
    );
    refused(dem(&longer, "3", "1", &[]), &["holds another run's files"]);
    let other_gen = dir.path().join("gen2");
    furnace_gen(other_gen.to_str().unwrap());
    // Any file the run reads counts, not only case.toml; and a refused resume leaves the
    // run's scene.toml alone.
    let materials = other_gen.join("materials.liggghts");
    let text = std::fs::read_to_string(&materials).unwrap() + "\n";
    std::fs::write(&materials, text).unwrap();
    let scene_before = std::fs::read(longer.join("scene.toml")).unwrap();
    let mut args = dem(&longer, "3", "1", &["--resume"]);
    args[1] = other_gen.to_str().unwrap().to_string();
    refused(
        args,
        &["written for another GEN", "materials.liggghts differs"],
    );
    assert_eq!(
        std::fs::read(longer.join("scene.toml")).unwrap(),
        scene_before
    );
    let ck = longer.join("dem_checkpoint.bin");
    let mut bytes = std::fs::read(&ck).unwrap();
    // Another build: the source digest in the checkpoint's build id changed (one hex digit),
    // the checksum made right, so only the build differs.
    let good = bytes.clone();
    let at = bytes
        .windows(9)
        .position(|w| w == b"(sources ")
        .expect("a build id in the checkpoint")
        + 9;
    bytes[at] = if bytes[at] == b'0' { b'1' } else { b'0' };
    let (head, n) = (b"rca dem checkpoint\n".len() + 4, bytes.len());
    let crc = crc32fast::hash(&bytes[head..n - 4]).to_le_bytes();
    bytes[n - 4..].copy_from_slice(&crc);
    std::fs::write(&ck, &bytes).unwrap();
    refused(
        dem(&longer, "3", "1", &["--resume"]),
        &[
            "dem_checkpoint.bin",
            "written by rca-dem",
            "resume with the build that wrote it",
        ],
    );
    let mut bytes = good;
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    std::fs::write(&ck, &bytes).unwrap();
    refused(
        dem(&longer, "3", "1", &["--resume"]),
        &["dem_checkpoint.bin", "checksum"],
    );
    std::fs::write(&ck, &bytes[..mid]).unwrap();
    refused(dem(&longer, "3", "1", &["--resume"]), &["checksum"]);
    std::fs::write(&ck, "hello").unwrap();
    refused(
        dem(&longer, "3", "1", &["--resume"]),
        &["not an rca dem checkpoint"],
    );
    // A run whose --time ended inside the prefill (0.5 s) had another schedule.
    let early = dir.path().join("early");
    ok(dem(&early, "0.3", "1", &["--checkpoint-every", "100"]));
    // While another process holds the directory's lock, neither a resume nor an overwrite
    // touches it.
    let lock = std::fs::File::open(early.join(rca_dem::LOCK_FILE)).expect("the run's lock file");
    lock.lock().unwrap();
    let files = |d: &std::path::Path| {
        let mut v: Vec<(std::ffi::OsString, Vec<u8>)> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (e.file_name(), std::fs::read(e.path()).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let before = files(&early);
    for extra in [&["--resume"][..], &["--overwrite"][..]] {
        refused(
            dem(&early, "0.3", "1", extra),
            &[
                rca_dem::LOCK_FILE,
                "another rca dem run is writing into this directory",
            ],
        );
    }
    assert_eq!(files(&early), before);
    drop(lock);
    refused(
        dem(&early, "3", "1", &["--resume"]),
        &["its run had --time 0.3 s, which ends inside the prefill (0.5 s)"],
    );
    ok(dem(&early, "0.3", "1", &["--resume"]));
}
