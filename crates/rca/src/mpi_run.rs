//! `mpirun -np K rca process …`: frames are dealt round-robin to the ranks (frame k to rank
//! k mod K), each rank processes its own with the usual pipeline on a worker thread, and the
//! main thread of rank 0 merges the ranks' frames by timestep and writes each as soon as every
//! earlier one is in — the same CSV one process would write, streamed. Only main threads call
//! MPI (`Threading::Funneled`). A rank that stops early (an error, Ctrl-C) blocks the merge at
//! its first missing frame: rank 0 writes every row before it, so the file is a valid CSV of
//! the frames before the failure.

use std::io::Write;
use std::sync::mpsc::{Receiver, TryRecvError};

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

/// One finished frame: its timestep and its CSV lines.
pub type Chunk = (u64, Vec<u8>);

/// What the other ranks reported at the end (rank 0 only).
#[derive(Default)]
pub struct Others {
    /// No other rank failed.
    pub ok: bool,
    /// Some rank (this one included) stopped before its last frame: the output ends at the
    /// first frame it did not deliver, so that it is a prefix of the full CSV, without holes.
    pub truncated: bool,
    /// Frames written as `error` rows by the other ranks.
    pub failed: usize,
    /// Rows the other ranks wrote.
    pub rows: usize,
}

const FRAME: u8 = 0;
const DONE: u8 = 1;
const STOPPED: u8 = 2;
const FAILED: u8 = 3;

/// How a rank's run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// All its frames are done.
    Complete,
    /// Ctrl-C: it stopped early.
    Interrupted,
    /// An error stopped it.
    Failed,
}

impl World {
    /// Initialises MPI; `None` for a single process (plain `rca`, or `mpirun -np 1`).
    pub fn init() -> Option<World> {
        let (universe, _) = mpi::initialize_with_threading(mpi::Threading::Funneled)?;
        let world = universe.world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        (size > 1).then_some(World {
            _universe: universe,
            world,
            rank,
            size,
        })
    }

    /// A rank other than 0: sends its frames as they come, then how its run ended.
    fn send_to_root(&self, rx: Receiver<Chunk>, finish: impl FnOnce() -> (Ending, usize, usize)) {
        let root = self.world.process_at_rank(0);
        for (step, bytes) in rx {
            let mut msg = Vec::with_capacity(9 + bytes.len());
            msg.push(FRAME);
            msg.extend_from_slice(&step.to_le_bytes());
            msg.extend_from_slice(&bytes);
            root.send(&msg[..]);
        }
        let (ending, failed, rows) = finish();
        let mut msg = vec![match ending {
            Ending::Complete => DONE,
            Ending::Interrupted => STOPPED,
            Ending::Failed => FAILED,
        }];
        msg.extend_from_slice(&(failed as u64).to_le_bytes());
        msg.extend_from_slice(&(rows as u64).to_le_bytes());
        root.send(&msg[..]);
    }

    /// Moves this rank's frames (`rx`, closed when its run ends) to rank 0 and, on rank 0,
    /// writes `header` and then every rank's frames in timestep order into `out` as they
    /// become contiguous. `finish` is called once `rx` is closed and returns how this rank's
    /// run ended, how many frames it wrote as errors and how many rows it wrote. A rank that
    /// stopped early blocks the merge at its first missing frame.
    pub fn stream(
        &self,
        rx: Receiver<Chunk>,
        finish: impl FnOnce() -> (Ending, usize, usize),
        header: &[u8],
        out: &mut dyn Write,
    ) -> Result<Others> {
        if self.rank != 0 {
            self.send_to_root(rx, finish);
            return Ok(Others::default());
        }
        out.write_all(header).context("writing the CSV")?;
        out.flush().context("writing the CSV")?;
        let k = self.size;
        let mut queues: Vec<std::collections::VecDeque<Chunk>> = vec![Default::default(); k];
        // done: all frames delivered; stopped: the rank ended early (its queue is all there is).
        let mut done = vec![false; k];
        let mut stopped = vec![false; k];
        let mut others = Others {
            ok: true,
            truncated: false,
            failed: 0,
            rows: 0,
        };
        let mut finish = Some(finish);
        loop {
            let mut progress = false;
            // This rank's frames.
            if !done[0] && !stopped[0] {
                match rx.try_recv() {
                    Ok(c) => {
                        queues[0].push_back(c);
                        progress = true;
                    }
                    Err(TryRecvError::Disconnected) => {
                        if let Some(f) = finish.take() {
                            match f().0 {
                                Ending::Complete => done[0] = true,
                                Ending::Interrupted | Ending::Failed => stopped[0] = true,
                            }
                        }
                        progress = true;
                    }
                    Err(TryRecvError::Empty) => {}
                }
            }
            // The other ranks' messages.
            while let Some(status) = self.world.any_process().immediate_probe() {
                let src = status.source_rank();
                let (msg, _) = self.world.process_at_rank(src).receive_vec::<u8>();
                let src = src as usize;
                let word = |m: &[u8], at: usize| {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(&m[at..at + 8]);
                    u64::from_le_bytes(b)
                };
                match msg.first() {
                    Some(&FRAME) if msg.len() >= 9 => {
                        queues[src].push_back((word(&msg, 1), msg[9..].to_vec()))
                    }
                    Some(&kind @ (DONE | STOPPED | FAILED)) if msg.len() >= 17 => {
                        others.failed += word(&msg, 1) as usize;
                        others.rows += word(&msg, 9) as usize;
                        match kind {
                            DONE => done[src] = true,
                            FAILED => {
                                others.ok = false;
                                stopped[src] = true;
                            }
                            _ => stopped[src] = true,
                        }
                    }
                    _ => anyhow::bail!("rank {src} sent a malformed message"),
                }
                progress = true;
            }
            // Write every frame that no rank can still precede.
            while (0..k).all(|r| done[r] || !queues[r].is_empty()) {
                let Some(r) = (0..k)
                    .filter(|&r| !queues[r].is_empty())
                    .min_by_key(|&r| queues[r][0].0)
                else {
                    break;
                };
                if let Some((_, bytes)) = queues[r].pop_front() {
                    out.write_all(&bytes).context("writing the CSV")?;
                }
                out.flush().context("writing the CSV")?;
            }
            let ended = (0..k).all(|r| done[r] || stopped[r]);
            if ended && queues.iter().all(|q| q.is_empty()) {
                return Ok(others);
            }
            if ended && (0..k).any(|r| stopped[r] && queues[r].is_empty()) {
                // A rank that stopped early has no more frames: nothing after its last one can
                // be written without a hole.
                others.truncated = true;
                return Ok(others);
            }
            if !progress {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
    }
}
