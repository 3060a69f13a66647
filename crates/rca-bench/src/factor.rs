//! rca's solve of one system against faer's sparse Cholesky called directly, in the same run:
//! where the time of `GroundedNetwork::solve` goes, on a Matrix Market system written by
//! `rca process --export-matrix` (docs/numerics.md §8). CHOLMOD is timed on the same files by
//! `benches/cholmod/cholmod_time.c`.

use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::prelude::*;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Par, Side};
use rca_solver::{GroundedNetwork, SolveOptions, Terminal};

/// Options of `rca-bench factor`.
#[derive(Args)]
pub struct FactorArgs {
    /// The grounded Laplacian (`STEP_CATHODE-ANODE.mtx`); its `_rhs.mtx` beside it.
    matrix: std::path::PathBuf,
    /// Repetitions of each variant, interleaved; medians are printed.
    #[arg(long, default_value_t = 7)]
    runs: usize,
}

/// A system `A x = b`: its size, `A`'s lower triangle as 0-based triplets, and `b`.
type System = (usize, Vec<(usize, usize, f64)>, Vec<f64>);

/// A symmetric matrix's lower triangle as triplets (0-based), and the right-hand side.
fn read(path: &std::path::Path) -> Result<System> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let mut lines = text.lines().filter(|l| !l.starts_with('%'));
    let dims: Vec<usize> = lines
        .next()
        .context("no size line")?
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let n = dims[0];
    let mut t = Vec::with_capacity(dims[2]);
    for l in lines {
        let f: Vec<&str> = l.split_whitespace().collect();
        t.push((
            f[0].parse::<usize>()? - 1,
            f[1].parse::<usize>()? - 1,
            f[2].parse()?,
        ));
    }
    let rhs_path = path.with_file_name(format!(
        "{}_rhs.mtx",
        path.file_stem().unwrap_or_default().to_string_lossy()
    ));
    let rhs_text =
        std::fs::read_to_string(&rhs_path).with_context(|| rhs_path.display().to_string())?;
    let b: Vec<f64> = rhs_text
        .lines()
        .filter(|l| !l.starts_with('%'))
        .skip(1)
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    if b.len() != n {
        bail!(
            "{}: {} values for {n} unknowns",
            rhs_path.display(),
            b.len()
        );
    }
    Ok((n, t, b))
}

/// The network whose grounded Laplacian is `A`: edges from the off-diagonal entries, the
/// source terminal from `b`, the sink from what is left of each row (rounded: R agrees with
/// the original to round-off, which is all the timing needs).
fn network(n: usize, t: &[(usize, usize, f64)], b: &[f64]) -> Result<GroundedNetwork> {
    let mut rest: Vec<f64> = vec![0.0; n];
    let mut builder = GroundedNetwork::builder(n);
    for &(i, j, v) in t {
        if i == j {
            rest[i] += v;
        } else {
            builder.edge(i, j, -v);
            rest[i] += v;
            rest[j] += v;
        }
    }
    for (i, &g) in b.iter().enumerate() {
        if g > 0.0 {
            builder.terminal_edge(i, Terminal::Source, g);
        }
        let sink = rest[i] - g;
        if sink > 1e-12 * (rest[i] + g) {
            builder.terminal_edge(i, Terminal::Sink, sink);
        }
    }
    Ok(builder.build()?)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// faer's low-level LLT: symbolic (AMD), numeric, one solve; seconds of each, and `bᵀx`.
fn faer_direct(
    a: &SparseColMat<u32, f64>,
    b: &[f64],
    threshold: SupernodalThreshold,
    par: Par,
) -> Result<([f64; 3], f64, &'static str, Vec<f64>)> {
    let t0 = Instant::now();
    let sym = factorize_symbolic_cholesky(
        a.symbolic(),
        Side::Lower,
        SymmetricOrdering::Amd,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: threshold,
            ..Default::default()
        },
    )
    .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let t1 = Instant::now();
    let mut l = vec![0.0; sym.len_val()];
    let mut mem = MemBuffer::new(sym.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
    sym.factorize_numeric_llt(
        &mut l,
        a.as_ref(),
        Side::Lower,
        LltRegularization::default(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let t2 = Instant::now();
    let mut x = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
    let mut mem = MemBuffer::new(sym.solve_in_place_scratch::<f64>(1, par));
    LltRef::new(&sym, &l).solve_in_place_with_conj(
        Conj::No,
        x.as_mut(),
        par,
        MemStack::new(&mut mem),
    );
    let t3 = Instant::now();
    let btx: f64 = (0..b.len()).map(|i| b[i] * x[(i, 0)]).sum();
    let kind = match sym.raw() {
        SymbolicCholeskyRaw::Simplicial(_) => "simplicial",
        SymbolicCholeskyRaw::Supernodal(_) => "supernodal",
    };
    Ok((
        [
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            (t3 - t2).as_secs_f64(),
        ],
        btx,
        kind,
        l,
    ))
}

/// Runs the comparison and prints a Markdown table.
pub fn run(a: FactorArgs) -> Result<()> {
    let (n, t, b) = read(&a.matrix)?;
    let triplets: Vec<Triplet<u32, u32, f64>> = t
        .iter()
        .map(|&(i, j, v)| Triplet::new(i as u32, j as u32, v))
        .collect();
    let mat = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let net = network(n, &t, &b)?;
    let variants = [
        (
            "faer LLT, default parameters",
            SupernodalThreshold::AUTO,
            Par::Seq,
        ),
        (
            "faer LLT, forced supernodal",
            SupernodalThreshold::FORCE_SUPERNODAL,
            Par::Seq,
        ),
        (
            "faer LLT, forced simplicial",
            SupernodalThreshold::FORCE_SIMPLICIAL,
            Par::Seq,
        ),
        (
            "faer LLT, forced supernodal, 2 threads",
            SupernodalThreshold::FORCE_SUPERNODAL,
            Par::rayon(2),
        ),
    ];
    let mut factors: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut rca_total = Vec::new();
    let mut rca_one_step = Vec::new();
    let mut faer = vec![(Vec::new(), Vec::new(), Vec::new()); variants.len()];
    let (mut r_rca, mut r_faer, mut steps) = (0.0, vec![0.0; variants.len()], 0);
    let mut kinds = vec![""; variants.len()];
    let mut nnz_l = 0;
    for _ in 0..a.runs {
        let t0 = Instant::now();
        let sol = net.solve(&SolveOptions::default())?;
        rca_total.push(t0.elapsed().as_secs_f64());
        (r_rca, steps) = (sol.resistance_ohm, sol.refinement_steps);
        let t0 = Instant::now();
        net.solve(&SolveOptions {
            max_refinement: 0,
            ..Default::default()
        })?;
        rca_one_step.push(t0.elapsed().as_secs_f64());
        for (k, (_, th, par)) in variants.iter().enumerate() {
            let (s, btx, kind, l) = faer_direct(&mat, &b, *th, *par)?;
            faer[k].0.push(s[0]);
            faer[k].1.push(s[1]);
            faer[k].2.push(s[2]);
            // R = 1 / (current into the sink) = 1 / (Σ b − bᵀx) for the grounded system.
            r_faer[k] = 1.0 / (b.iter().sum::<f64>() - btx);
            kinds[k] = kind;
            if k == 0 {
                nnz_l = l.len();
            }
            factors[k] = l;
        }
    }
    println!(
        "{}: {n} unknowns, {} stored entries of A, nnz(L) {nnz_l}; median of {} runs, one thread",
        a.matrix.display(),
        t.len(),
        a.runs
    );
    println!();
    println!("| variant | symbolic (s) | numeric (s) | solve (s) | total (s) | R (Ω) |");
    println!("|---|---|---|---|---|---|");
    println!(
        "| rca `GroundedNetwork::solve` (assembly, AMD, LLT, {steps} double-double refinement steps) | | | | {:.4} | {r_rca:.16e} |",
        median(rca_total)
    );
    println!(
        "| rca, no refinement (assembly, AMD, LLT, one solve, residual) | | | | {:.4} | |",
        median(rca_one_step)
    );
    for (k, (name, _, _)) in variants.iter().enumerate() {
        let (s, nu, so) = (
            median(faer[k].0.clone()),
            median(faer[k].1.clone()),
            median(faer[k].2.clone()),
        );
        println!(
            "| {name} ({}) | {s:.4} | {nu:.4} | {so:.4} | {:.4} | {:.16e} |",
            kinds[k],
            s + nu + so,
            r_faer[k]
        );
    }
    let same = factors[1]
        .iter()
        .zip(&factors[3])
        .all(|(x, y)| x.to_bits() == y.to_bits());
    println!();
    println!(
        "Supernodal factor on 2 threads bit-identical to 1 thread: {}",
        if same { "yes" } else { "no" }
    );
    Ok(())
}
