//! `mpirun -np K rca process …`: frames are dealt round-robin to the ranks (frame k to rank
//! k mod K), each rank processes its own with the usual pipeline, and rank 0 merges the rows
//! in timestep order and writes the same CSV one process would.

use anyhow::{Context, Result};
use mpi::topology::Communicator;
use mpi::traits::{Destination, Source};

/// The MPI world when there is more than one rank.
pub struct World {
    _universe: mpi::environment::Universe,
    world: mpi::topology::SimpleCommunicator,
    /// This process's rank.
    pub rank: usize,
    /// Number of ranks.
    pub size: usize,
}

impl World {
    /// Initialises MPI; `None` for a single process (plain `rca`, or `mpirun -np 1`).
    pub fn init() -> Option<World> {
        let universe = mpi::initialize()?;
        let world = universe.world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        (size > 1).then_some(World {
            _universe: universe,
            world,
            rank,
            size,
        })
    }

    /// Sends this rank's CSV (header + rows) and success flag to rank 0. On rank 0 returns
    /// the merged CSV (rows of every rank in timestep order) and whether every rank succeeded.
    pub fn gather_rows(&self, csv: Vec<u8>, ok: bool) -> Result<Option<(Vec<u8>, bool)>> {
        let root = self.world.process_at_rank(0);
        if self.rank != 0 {
            root.send(&[u8::from(ok)][..]);
            root.send(&csv[..]);
            return Ok(None);
        }
        let mut parts = vec![(csv, ok)];
        for r in 1..self.size {
            let p = self.world.process_at_rank(r as i32);
            let (flag, _) = p.receive_vec::<u8>();
            let (bytes, _) = p.receive_vec::<u8>();
            parts.push((bytes, flag.first() == Some(&1)));
        }
        let all_ok = parts.iter().all(|(_, ok)| *ok);
        let mut header: Option<String> = None;
        let mut rows: Vec<(u64, String)> = Vec::new();
        for (bytes, _) in &parts {
            let text = std::str::from_utf8(bytes).context("a rank sent rows that are not UTF-8")?;
            let mut lines = text.lines();
            if let Some(h) = lines.next() {
                header.get_or_insert_with(|| h.to_string());
            }
            for l in lines {
                let step = l
                    .split(',')
                    .next()
                    .and_then(|t| t.parse().ok())
                    .context("a rank sent a row without a timestep")?;
                rows.push((step, l.to_string()));
            }
        }
        rows.sort_by_key(|(step, _)| *step);
        let mut out = String::new();
        if let Some(h) = header {
            out.push_str(&h);
            out.push('\n');
        }
        for (_, l) in rows {
            out.push_str(&l);
            out.push('\n');
        }
        Ok(Some((out.into_bytes(), all_ok)))
    }
}
