//! The sparse Cholesky factor of a reduced Laplacian, and a cache of symbolic analyses so that
//! frames with the same contact pattern (a settled bed, a parameter sweep) are analysed once.

use std::sync::{Arc, Mutex};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::prelude::*;
use faer::sparse::SparseColMat;
use faer::sparse::linalg::cholesky::{
    LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::{Conj, Par, Side};

use crate::SolveError;

/// Symbolic analyses (AMD ordering, elimination tree, supernodes) of recently seen sparsity
/// patterns, shared between threads. A pattern is matched exactly (column pointers and row
/// indices), not by hash alone.
#[derive(Default)]
pub struct SymbolicCache {
    entries: Mutex<Vec<CacheEntry>>,
    hits: std::sync::atomic::AtomicUsize,
}

struct CacheEntry {
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    symbolic: Arc<SymbolicCholesky<u32>>,
}

/// How many patterns the cache keeps (a run's frames in flight rarely differ by more).
const CACHE_SIZE: usize = 8;

impl std::fmt::Debug for SymbolicCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.entries.lock().map(|e| e.len()).unwrap_or(0);
        f.debug_struct("SymbolicCache")
            .field("patterns", &n)
            .field("hits", &self.hits())
            .finish()
    }
}

impl SymbolicCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of solves that reused a cached analysis.
    pub fn hits(&self) -> usize {
        self.hits.load(std::sync::atomic::Ordering::Relaxed)
    }

    fn get(&self, a: &SparseColMat<u32, f64>) -> Option<Arc<SymbolicCholesky<u32>>> {
        let (cp, ri) = (a.symbolic().col_ptr(), a.symbolic().row_idx());
        let entries = self.entries.lock().ok()?;
        let hit = entries
            .iter()
            .find(|e| e.col_ptr == cp && e.row_idx == ri)?;
        self.hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Some(hit.symbolic.clone())
    }

    fn put(&self, a: &SparseColMat<u32, f64>, symbolic: Arc<SymbolicCholesky<u32>>) {
        if let Ok(mut entries) = self.entries.lock() {
            if entries.len() >= CACHE_SIZE {
                entries.remove(0);
            }
            entries.push(CacheEntry {
                col_ptr: a.symbolic().col_ptr().to_vec(),
                row_idx: a.symbolic().row_idx().to_vec(),
                symbolic,
            });
        }
    }
}

fn faer_err(e: &dyn std::fmt::Debug) -> SolveError {
    SolveError::Factorization(format!("{e:?}"))
}

/// The symbolic analysis of `a` (lower triangle), from the cache when the pattern repeats.
pub(crate) fn analyse(
    a: &SparseColMat<u32, f64>,
    cache: Option<&SymbolicCache>,
) -> Result<Arc<SymbolicCholesky<u32>>, SolveError> {
    if let Some(s) = cache.and_then(|c| c.get(a)) {
        return Ok(s);
    }
    let symbolic = Arc::new(
        factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| faer_err(&e))?,
    );
    if let Some(c) = cache {
        c.put(a, symbolic.clone());
    }
    Ok(symbolic)
}

/// A numeric Cholesky factor `L Lᵀ = P A Pᵀ` (AMD ordering) with its symbolic analysis.
pub(crate) struct Factor {
    symbolic: Arc<SymbolicCholesky<u32>>,
    values: Vec<f64>,
    par: Par,
}

impl Factor {
    /// Bytes the numeric factor will take (values only), from a symbolic analysis.
    pub(crate) fn bytes(symbolic: &SymbolicCholesky<u32>) -> usize {
        symbolic.len_val() * std::mem::size_of::<f64>()
    }

    /// Factors `a` (lower triangle) with the given symbolic analysis.
    pub(crate) fn new(
        a: &SparseColMat<u32, f64>,
        symbolic: Arc<SymbolicCholesky<u32>>,
        par: Par,
    ) -> Result<Self, SolveError> {
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| SolveError::Factorization("out of memory for the factor".into()))?;
        values.resize(symbolic.len_val(), 0.0);
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| faer_err(&e))?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| faer_err(&e))?;
        Ok(Factor {
            symbolic,
            values,
            par,
        })
    }

    /// Solves `A X = B` in place.
    pub(crate) fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let mut mem = MemBuffer::new(
            self.symbolic
                .solve_in_place_scratch::<f64>(rhs.ncols(), self.par),
        );
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            self.par,
            MemStack::new(&mut mem),
        );
    }
}
