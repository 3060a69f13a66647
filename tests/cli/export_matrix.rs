//! `rca process --export-matrix DIR`: the written system, solved here densely, gives the row's
//! resistance.

use crate::common::*;

/// `(n, lower-triangle entries (i, j, v), b)` of a written system.
fn read(m: &std::path::Path) -> (usize, Vec<(usize, usize, f64)>, Vec<f64>) {
    let text = std::fs::read_to_string(m).unwrap();
    assert!(text.starts_with("%%MatrixMarket matrix coordinate real symmetric\n"));
    let mut lines = text.lines().filter(|l| !l.starts_with('%'));
    let n: usize = lines
        .next()
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let t = lines
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].parse::<usize>().unwrap() - 1,
                f[1].parse::<usize>().unwrap() - 1,
                f[2].parse().unwrap(),
            )
        })
        .collect();
    let rhs = m.with_file_name(format!(
        "{}_rhs.mtx",
        m.file_stem().unwrap().to_string_lossy()
    ));
    let rtext = std::fs::read_to_string(rhs).unwrap();
    assert!(rtext.starts_with("%%MatrixMarket matrix array real general\n"));
    let b = rtext
        .lines()
        .filter(|l| !l.starts_with('%'))
        .skip(1)
        .map(|l| l.parse().unwrap())
        .collect();
    (n, t, b)
}

/// `1 / (Σ b − bᵀ x)` with `A x = b` solved densely.
fn dense_r(n: usize, t: &[(usize, usize, f64)], b: &[f64]) -> f64 {
    let mut a = vec![vec![0.0f64; n + 1]; n];
    for &(i, j, v) in t {
        assert!(i >= j, "lower triangle only");
        a[i][j] = v;
        a[j][i] = v;
    }
    for i in 0..n {
        a[i][n] = b[i];
    }
    let x = dense_solve(a);
    let btx: f64 = b.iter().zip(&x).map(|(p, q)| p * q).sum();
    1.0 / (b.iter().sum::<f64>() - btx)
}

#[test]
fn exported_systems_solve_to_the_rows_resistance() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("systems");
    let arg = dir.to_string_lossy().into_owned();
    let r = process_fixture(&fixture("liggghts_small"), &["--export-matrix", &arg]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rows = r.rows();
    assert!(!rows.is_empty());
    for row in &rows {
        let m = dir.join(format!("{}_electrode-base.mtx", row["timestep"]));
        let (n, t, b) = read(&m);
        assert_eq!(b.len(), n);
        let want = num(row, "resistance_ohm");
        let got = dense_r(n, &t, &b);
        assert!(
            (got - want).abs() <= 1e-10 * want,
            "{}: {got} vs {want}",
            m.display()
        );
    }
}
