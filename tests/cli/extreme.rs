//! Extreme geometry through the whole binary: overlaps down to 1e-14·r, radius ratios of
//! 1:100, coordinates far from the origin, conductivities spread over 15 decades. The
//! bounds asserted here are the ones docs/numerics.md states.

use std::f64::consts::PI;

use crate::common::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// `artanh(1 − u)/(π σ r)` in the cancellation-free form, for references with tiny `u`.
fn half_u(u: f64, sigma: f64, r: f64) -> f64 {
    0.5 * ((2.0 - u) / u).ln() / (PI * sigma * r)
}

/// A pair contact dump (pos id force contactArea delta) for the given (id_i, id_j, delta).
fn pair_frame(step: u64, rows: &[(u64, u64, f64)]) -> String {
    let mut s = format!(
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{}\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\nITEM: ENTRIES c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] c_p[6] c_p[7] c_p[8] c_p[9] c_p[10] c_p[11] c_p[12] c_p[13] c_p[14] \n",
        rows.len()
    );
    for &(a, b, d) in rows {
        s.push_str(&format!("0 0 0 0 0 0 {a} {b} 0 0 0 0 0 {d:.17e} \n"));
    }
    s
}

#[test]
fn overlaps_down_to_1e_minus_14_of_the_radius() {
    // Two spheres of r = 1 mm between planes; the overlaps come exactly from a pair dump
    // (positions alone cannot carry an overlap of 1e-17 m: see far_from_the_origin).
    let r = 1e-3;
    for u in [1e-14, 1e-10, 1e-6, 1e-2, 0.5] {
        let delta = u * r;
        let dw = 1e-4 * r;
        let parts = vec![
            P {
                id: 1,
                kind: 1,
                pos: [0.0, 0.0, r - dw],
                r,
            },
            P {
                id: 2,
                kind: 1,
                pos: [0.0, 0.0, r - dw + 2.0 * r - delta],
                r,
            },
        ];
        let top = parts[1].pos[2] + r - dw;
        let scene = plane_scene(ONE_MATERIAL, 0.0, top, "").replace(
            "[dump]\n",
            "[dump]\npair_contacts = [\"pairs.local\"]\npair_keywords = [\"pos\", \"id\", \"force\", \"contactArea\", \"delta\"]\n",
        );
        let dir = scratch(&scene, &[atoms_frame(0, &parts)]);
        std::fs::write(
            dir.path().join("pairs.local"),
            pair_frame(0, &[(1, 2, delta)]),
        )
        .unwrap();
        let got = num(&process_ok(dir.path(), &[])[0], "resistance_ohm");
        // Equal spheres: each half sees s = δ/2, so u_half = δ/(2r).
        let exact = 2.0 * half_u(u / 2.0, 5000.0, r) + 2.0 * half_u(1e-4, 5000.0, r);
        let err = rel(got, exact);
        println!("overlap {u:e} r: R = {got:e} Ω, rel error {err:.1e}");
        // The wall overlaps come from positions near 1 mm: ulp(1e-3 m)/1e-7 m ≈ 2e-12 of δ_w.
        assert!(err < 1e-12, "overlap {u:e} r: {got} vs {exact} ({err:e})");
    }
}

#[test]
fn far_from_the_origin() {
    // The same three-sphere chain (r = 1 mm, δ = 1e-3 r) at the origin and 1 km away:
    // positions at x ≈ 1e3 m carry overlaps only to ulp(1e3) ≈ 1.1e-13 m, i.e. 1e-7 of δ,
    // which moves R by about that over ln(2r/δ) ≈ 8.
    let r = 1e-3;
    let delta = 1e-3 * r;
    let mut results = Vec::new();
    for offset in [0.0, 1e3] {
        let dw = 1e-3 * r;
        let z0 = offset + r - dw;
        let parts: Vec<P> = (0..3)
            .map(|k| P {
                id: 1 + k,
                kind: 1,
                pos: [offset, offset, z0 + k as f64 * (2.0 * r - delta)],
                r,
            })
            .collect();
        let top = parts[2].pos[2] + r - dw;
        let dir = scratch(
            &plane_scene(ONE_MATERIAL, offset, top, ""),
            &[atoms_frame(0, &parts)],
        );
        results.push(num(&process_ok(dir.path(), &[])[0], "resistance_ohm"));
    }
    let exact = 2.0 * 2.0 * half_u(delta / (2.0 * r), 5000.0, r) + 2.0 * half_u(1e-3, 5000.0, r);
    let (near, far) = (rel(results[0], exact), rel(results[1], exact));
    println!("chain at the origin: rel error {near:.1e}; 1 km away: {far:.1e}");
    assert!(near < 1e-12, "{near:e}");
    assert!(far < 1e-6 && far > 0.0, "{far:e}");
}

#[test]
fn radius_ratio_one_to_a_hundred() {
    // A chain alternating r = 1 and r = 0.01 spheres, overlaps 1e-3 of the small radius.
    let (big, small) = (1.0, 0.01);
    let delta = 1e-5;
    let n = 9;
    let mut parts = Vec::new();
    let mut z = big - 1e-5;
    for k in 0..n {
        let r = if k % 2 == 0 { big } else { small };
        if k > 0 {
            let prev: f64 = parts.last().map(|p: &P| p.r).unwrap();
            z += prev + r - delta;
        }
        parts.push(P {
            id: k as u64 + 1,
            kind: 1,
            pos: [0.0, 0.0, z],
            r,
        });
    }
    let top = z + big - 1e-5;
    let dir = scratch(
        &plane_scene(ONE_MATERIAL, 0.0, top, ""),
        &[atoms_frame(0, &parts)],
    );
    let got = num(&process_ok(dir.path(), &[])[0], "resistance_ohm");
    // eq. 14 for a big–small pair: s_i = δ (r_ij + r_j − r_i)/(2 r_ij).
    let rij = big + small - delta;
    let (s_big, s_small) = (
        delta * (rij + small - big) / (2.0 * rij),
        delta * (rij + big - small) / (2.0 * rij),
    );
    let pair = half_u(s_big / big, 5000.0, big) + half_u(s_small / small, 5000.0, small);
    let exact = (n - 1) as f64 * pair + 2.0 * half_u(1e-5, 5000.0, big);
    let err = rel(got, exact);
    println!("1:100 chain: rel error {err:.1e}");
    assert!(err < 1e-9, "{got} vs {exact} ({err:e})");
}

#[test]
fn conductivities_fifteen_decades_apart() {
    // Columns of spheres whose materials alternate by layer: σ_a = 1 S/m, σ_b = 10^s S/m.
    // Every column is the same series chain, so R is that chain over the column count.
    let r = 0.01;
    let (delta, dw) = (1e-4, 2e-4);
    for s in [3, 6, 9, 12, 15] {
        let sigma_b = 10f64.powi(s);
        let materials = format!(
            "[materials.a]\ntypes = [1]\nconductivity = 1.0\n[materials.b]\ntypes = [2]\nconductivity = {sigma_b:e}\n"
        );
        let (nx, nz) = (3usize, 6usize);
        let step = 2.0 * r - delta;
        let mut parts = Vec::new();
        for i in 0..nx {
            for j in 0..nx {
                for k in 0..nz {
                    parts.push(P {
                        id: parts.len() as u64 + 1,
                        kind: 1 + (k % 2) as u32,
                        pos: [i as f64 * step, j as f64 * step, r - dw + k as f64 * step],
                        r,
                    });
                }
            }
        }
        let top = r - dw + (nz - 1) as f64 * step + r - dw;
        let dir = scratch(
            &plane_scene(&materials, 0.0, top, ""),
            &[atoms_frame(0, &parts)],
        );
        let row = &process_ok(dir.path(), &[])[0];
        let got = num(row, "resistance_ohm");
        let sig = |k: usize| if k.is_multiple_of(2) { 1.0 } else { sigma_b };
        let mut chain = half_u(dw / r, sig(0), r) + half_u(dw / r, sig(nz - 1), r);
        for k in 0..nz - 1 {
            chain +=
                half_u(delta / (2.0 * r), sig(k), r) + half_u(delta / (2.0 * r), sig(k + 1), r);
        }
        let exact = chain / (nx * nx) as f64;
        let err = rel(got, exact);
        println!(
            "σ spread 1e{s}: rel error {err:.1e}, imbalance {}",
            row["current_imbalance"]
        );
        assert!(err < 1e-12, "spread 1e{s}: {got} vs {exact} ({err:e})");
        assert!(num(row, "current_imbalance") < 1e-12);
    }
}
