//! Same bytes for any thread count on a frame large enough for every chunked path: the
//! parallel row parse of atom and local dumps (two chunks from 2 × 16 384 rows), the
//! contact search and the conductance loops (chunks of 8 192), and the solve. A frame of
//! ~39 000 jittered spheres with ~110 000 contacts, processed with and without a pair dump,
//! on 1 and on 3 threads.

use std::fmt::Write as _;

use crate::common::*;

const N: [usize; 3] = [36, 36, 30];
const SPACING: f64 = 0.02;

/// The jittered lattice (index `(i, j, k)` ↦ particle), three quarters conductive.
fn bed() -> Vec<P> {
    jittered_lattice(N, 7, 2)
}

/// The touching pairs of the lattice (neighbours differ by at most one index: the largest
/// radius sum, 24 mm, is below two spacings), as a `pair/gran/local` frame of `id delta`.
fn pair_frame(parts: &[P]) -> (String, usize) {
    let at = |i: usize, j: usize, k: usize| &parts[(i * N[1] + j) * N[2] + k];
    let mut rows = String::new();
    let mut n = 0;
    for i in 0..N[0] {
        for j in 0..N[1] {
            for k in 0..N[2] {
                let a = at(i, j, k);
                for (di, dj, dk) in (0..27).map(|c| (c / 9, c / 3 % 3, c % 3)) {
                    let (ii, jj, kk) = (i + di, j + dj, k + dk);
                    if (di, dj, dk) <= (1, 1, 1) || ii < 1 || jj < 1 || kk < 1 {
                        continue;
                    }
                    let (ii, jj, kk) = (ii - 1, jj - 1, kk - 1);
                    if ii >= N[0] || jj >= N[1] || kk >= N[2] {
                        continue;
                    }
                    let b = at(ii, jj, kk);
                    let d: f64 = (0..3).map(|c| (a.pos[c] - b.pos[c]).powi(2)).sum();
                    let overlap = a.r + b.r - d.sqrt();
                    if overlap > 0.0 {
                        writeln!(rows, "{} {} 0 {:.17e} ", a.id, b.id, overlap).unwrap();
                        n += 1;
                    }
                }
            }
        }
    }
    (
        format!(
            "ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ENTRIES\n{n}\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\nITEM: ENTRIES c_p[1] c_p[2] c_p[3] c_p[4] \n{rows}"
        ),
        n,
    )
}

fn scene(pairs: bool) -> String {
    let top = 0.01 + (N[2] - 1) as f64 * SPACING;
    let pair_keys = if pairs {
        "pair_contacts = [\"pairs.local\"]\npair_keywords = [\"id\", \"delta\"]\n"
    } else {
        ""
    };
    format!(
        "[dump]\ndt = 1e-5\natoms = [\"atoms.liggghts\"]\n{pair_keys}\n[simulation]\nyoungs_modulus = 5e6\npoisson_ratio = 0.25\n\n[materials.coke]\ntypes = [1]\nconductivity = 5000.0\n\n[materials.ore]\ntypes = [2]\n\n[surfaces.bottom]\nplane = {{ point = [0.0, 0.0, 0.001], normal = [0.0, 0.0, 1.0] }}\n\n[surfaces.top]\nplane = {{ point = [0.0, 0.0, {:e}], normal = [0.0, 0.0, -1.0] }}\n",
        top - 0.009
    )
}

#[test]
fn same_bytes_on_one_and_three_threads_above_every_chunk_threshold() {
    let parts = bed();
    assert!(parts.len() > 2 * 16_384, "{}", parts.len());
    let (pairs, n_pairs) = pair_frame(&parts);
    assert!(n_pairs > 4 * 8_192, "{n_pairs}");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("atoms.liggghts"), atoms_frame(1000, &parts)).unwrap();
    std::fs::write(dir.path().join("pairs.local"), pairs).unwrap();
    let d = dir.path().to_str().unwrap();
    let mut rows = Vec::new();
    for with_pairs in [false, true] {
        std::fs::write(dir.path().join("scene.toml"), scene(with_pairs)).unwrap();
        let out = |threads: &str| {
            let r = run(&[
                "process",
                d,
                "--cathode",
                "top",
                "--anode",
                "bottom",
                "--threads",
                threads,
                "--quiet",
            ]);
            assert_eq!(r.code, 0, "{}", r.stderr);
            r.stdout
        };
        let one = out("1");
        assert_eq!(out("3"), one, "pair dump {with_pairs}");
        let row = parse_csv(&one).remove(0);
        assert_eq!(row["status"], "ok", "{row:?}");
        rows.push(row);
    }
    // The pair dump lists exactly the contacts the geometry finds: the same network.
    assert_eq!(rows[0]["n_contacts"], rows[1]["n_contacts"]);
    assert_eq!(rows[0]["n_network"], rows[1]["n_network"]);
    let (a, b) = (
        num(&rows[0], "resistance_ohm"),
        num(&rows[1], "resistance_ohm"),
    );
    assert!((a - b).abs() <= 1e-12 * a, "{a} vs {b}");
}
