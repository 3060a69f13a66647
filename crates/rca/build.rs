//! Tells the end-to-end tests which external tools this machine has, so that a test needing a
//! missing one is reported as ignored (with the reason) rather than passing in silence:
//! `rca_no_consume_fix` when `liggghts_inputs/consume` is not built, `rca_no_meshio` when the
//! Python of `RCA_PYTHON` (default `python3`) cannot import meshio and numpy. With
//! `RCA_REQUIRE_LIGGGHTS=1` / `RCA_REQUIRE_PYTHON=1` (.ci/run) nothing is ignored: a missing
//! tool fails its test.

use std::path::Path;
use std::process::Command;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(rca_no_consume_fix)");
    println!("cargo::rustc-check-cfg=cfg(rca_no_meshio)");
    for v in [
        "RCA_REQUIRE_LIGGGHTS",
        "RCA_REQUIRE_PYTHON",
        "RCA_PYTHON",
        "PATH",
    ] {
        println!("cargo::rerun-if-env-changed={v}");
    }
    let required = |v: &str| std::env::var(v).is_ok_and(|x| x == "1");
    let manifest = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default();
    let tool = Path::new(&manifest).join("../../liggghts_inputs/consume/rate_table");
    // The folder, not the tool: a missing file would make every build rerun this (and
    // rebuild rca); building the fix changes the folder.
    println!(
        "cargo::rerun-if-changed={}",
        Path::new(&manifest)
            .join("../../liggghts_inputs/consume")
            .display()
    );
    if !tool.exists() && !required("RCA_REQUIRE_LIGGGHTS") {
        println!("cargo::rustc-cfg=rca_no_consume_fix");
    }
    let py = std::env::var("RCA_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let meshio = Command::new(&py)
        .args(["-c", "import meshio, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !meshio && !required("RCA_REQUIRE_PYTHON") {
        println!("cargo::rustc-cfg=rca_no_meshio");
    }
}
