//! The C++ consumption fix's rate law (liggghts_inputs/consume/consume_law.h, through its
//! `rate_table` tool) against the Rust one in rca-model, to 1e-12.
//!
//! Needs `make -C liggghts_inputs/consume`; without it the test is ignored (with the reason,
//! see crates/rca/build.rs), unless `RCA_REQUIRE_LIGGGHTS=1` (set by .ci/run), which makes a
//! missing build a failure.

use std::io::Write;
use std::process::{Command, Stdio};

use rca_model::consumption::{ConsumptionLaw, removal_probability, theta};

use crate::common::fixture;

fn required() -> bool {
    std::env::var("RCA_REQUIRE_LIGGGHTS").is_ok_and(|v| v == "1")
}

#[test]
#[cfg_attr(
    rca_no_consume_fix,
    ignore = "liggghts_inputs/consume is not built (make -C liggghts_inputs/consume)"
)]
fn cpp_rate_law_equals_rust_rate_law() {
    let tool = fixture("../liggghts_inputs/consume/rate_table");
    if !tool.exists() {
        assert!(
            !required(),
            "{} is not built but RCA_REQUIRE_LIGGGHTS=1",
            tool.display()
        );
        eprintln!(
            "SKIPPED cpp_rate_law_equals_rust_rate_law: {} not built (make -C liggghts_inputs/consume)",
            tool.display()
        );
        return;
    }
    // δ from inside the tip sphere to far outside, across both zone edges, with points right
    // at and next to δ_melt and δ_rxn.
    let mut deltas: Vec<f64> = (0..400).map(|k| 0.5 + k as f64 * 0.0125).collect();
    for th in [0.45f64, 0.7] {
        let z = (1.0 + (1.0 - th).sqrt()) / th;
        deltas.extend([z * (1.0 - 1e-12), z, z * (1.0 + 1e-12)]);
    }
    deltas.extend([1.0, 1e3, 1e8]);
    for law in [
        ConsumptionLaw::BASE_CASE,
        ConsumptionLaw {
            theta_rxn: 0.3,
            theta_melt: 0.8,
            pc_max: 1.7,
            pm_max: 0.05,
        },
    ] {
        let dt = 2.5e-3;
        let mut child = Command::new(&tool)
            .args(
                [law.theta_rxn, law.theta_melt, law.pc_max, law.pm_max, dt]
                    .map(|v| format!("{v:e}")),
            )
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let input: String = deltas.iter().map(|d| format!("{d:.17e}\n")).collect();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .unwrap();
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), deltas.len());
        let mut worst: f64 = 0.0;
        for (line, &d) in lines.iter().zip(&deltas) {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(|t| t.parse().unwrap())
                .collect();
            assert_eq!(v.len(), 6, "{line}");
            let r = law.rates(d);
            let expect = [
                d,
                theta(d),
                r.reductant,
                r.ore,
                removal_probability(r.reductant, dt),
                removal_probability(r.ore, dt),
            ];
            for (k, (&got, &want)) in v.iter().zip(&expect).enumerate() {
                let err = if want == 0.0 {
                    got.abs()
                } else {
                    ((got - want) / want).abs()
                };
                assert!(
                    err <= 1e-12,
                    "δ = {d}: column {k}: C++ {got:e} vs Rust {want:e}"
                );
                worst = worst.max(err);
            }
        }
        eprintln!(
            "rate law {law:?}: {} values of δ, worst relative difference {worst:e}",
            deltas.len()
        );
    }
}
