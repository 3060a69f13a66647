//! `--vtk`: ParaView files checked by an independent reader (meshio, in Python), including
//! current conservation at every particle; a tampered file must fail the same check.

use std::path::Path;
use std::process::Command;

use crate::common::*;

/// The Python with meshio: `RCA_PYTHON`, else `python3`. `None` (test skipped) when meshio is
/// missing, unless `RCA_REQUIRE_PYTHON=1` (CI), which makes that a failure.
fn python() -> Option<String> {
    let py = std::env::var("RCA_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let ok = Command::new(&py)
        .args(["-c", "import meshio, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        return Some(py);
    }
    assert!(
        std::env::var("RCA_REQUIRE_PYTHON").as_deref() != Ok("1"),
        "RCA_REQUIRE_PYTHON=1 but {py} cannot import meshio and numpy"
    );
    eprintln!("skipped: {py} cannot import meshio and numpy (pip install meshio)");
    None
}

fn check(py: &str, vtk: &Path, csv: &Path, modes: &[&str]) -> (bool, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/vtk/check_vtk.py");
    let out = Command::new(py)
        .arg(script)
        .arg(vtk)
        .arg(csv)
        .args(modes)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr),
    )
}

#[test]
#[cfg_attr(
    rca_no_meshio,
    ignore = "no Python with meshio and numpy (pip install meshio; RCA_PYTHON names it)"
)]
fn vtk_files_load_in_meshio_and_conserve_current() {
    let Some(py) = python() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let (vtk, csv) = (tmp.path().join("vtk"), tmp.path().join("r.csv"));
    let modes = ["electrode:base", "electrode:symmetry"];
    let r = run(&[
        "process",
        fixture("liggghts_furnace_tiny").to_str().unwrap(),
        "--pair",
        modes[0],
        "--pair",
        modes[1],
        "--vtk",
        vtk.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (ok, log) = check(&py, &vtk, &csv, &modes);
    assert!(ok, "{log}");
    assert!(log.contains("6 frames checked, 0 failures"), "{log}");
    // The open frame of electrode:symmetry has no lines; the others carry current.
    assert!(
        log.contains("electrode:symmetry timestep 87500: 965 particles, 0 lines"),
        "{log}"
    );
    // The CSV is the one a run without --vtk writes.
    let plain = run(&[
        "process",
        fixture("liggghts_furnace_tiny").to_str().unwrap(),
        "--pair",
        modes[0],
        "--pair",
        modes[1],
        "--quiet",
    ]);
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), plain.stdout);

    // Break conservation at the particles by 1 %: the check must notice.
    let f = vtk.join("electrode-base/particles_93750.vtu");
    let text = std::fs::read_to_string(&f).unwrap();
    let start = text.find("Name=\"electrode_current_a\"").unwrap();
    let body = start + text[start..].find('>').unwrap() + 1;
    let end = body + text[body..].find("</DataArray>").unwrap();
    let scaled: Vec<String> = text[body..end]
        .split_whitespace()
        .map(|v| (v.parse::<f64>().unwrap() * 1.01).to_string())
        .collect();
    std::fs::write(
        &f,
        format!("{}{}{}", &text[..body], scaled.join(" "), &text[end..]),
    )
    .unwrap();
    let (ok, log) = check(&py, &vtk, &csv, &modes);
    assert!(!ok, "a tampered file passed:\n{log}");
    assert!(
        log.contains("FAIL particles_93750.vtu (electrode:base): Kirchhoff"),
        "{log}"
    );
}
