//! The furnace run: the schedule of `liggghts_inputs/furnace/in.furnace` on the Rust engine —
//! optional prefill (batches of an insert/rate/region pour into the upper sector), choke
//! feeding through the two feed-port regions every `feed_dt`, consumption every
//! `consume_every` steps after the prefill, dumps and thermo rows every `dump_every` seconds.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, Checkpoint, RunState};
use crate::consume::Consumer;
use crate::engine::Engine;
use crate::error::DemError;
use crate::feed::{Region, insert, pack_count};
use crate::output::{fmt_g, write_frame};
use crate::rng::{Seq, Stream};
use crate::setup::{Furnace, load};
use crate::vec3::V3;

/// Options of a run (the deck's `-var` overrides; times in s).
#[derive(Clone, Debug)]
pub struct DemConfig {
    /// What `rca furnace --out GEN` wrote.
    pub gen_dir: PathBuf,
    /// Output directory (created).
    pub out: PathBuf,
    /// Simulated time `T_RUN`, s.
    pub time: f64,
    /// Interval between dumps and thermo rows `DUMP_DT`, s.
    pub dump_every: f64,
    /// Seed of consumption and insertion.
    pub seed: u64,
    /// Worker threads (`None`: rayon's default).
    pub threads: Option<usize>,
    /// Prefill duration `PREFILL`, s (0 = feed through the ports only).
    pub prefill: f64,
    /// Interval between prefill batches `PREFILL_DT`, s.
    pub prefill_dt: f64,
    /// Consumption start `T_CONSUME`, s (never before the prefill ends).
    pub consume_start: f64,
    /// Steps between consumption passes `CONSUME_N`.
    pub consume_every: u64,
    /// Interval between feed-port refills `FEED_DT`, s.
    pub feed_dt: f64,
    /// Height of the feed-port regions in maximum diameters `FEED_H`.
    pub feed_h: f64,
    /// Solid fraction the ports are topped up to (deck: 0.3).
    pub feed_fraction: f64,
    /// Rolling friction coefficient (CDT model) for every pair; `None` = off (as the deck).
    pub rolling_friction: Option<f64>,
    /// Write no dump files (timing runs).
    pub no_dumps: bool,
    /// Simulated time between checkpoints, s: one is written at the first dump step at
    /// least this long after the last (and at the end of the run); `None` = none.
    pub checkpoint_every: Option<f64>,
    /// Go on from the checkpoint in `out` instead of starting (same GEN and options; the
    /// time may be longer, the thread count other).
    pub resume: bool,
}

impl DemConfig {
    /// The deck's defaults for GEN and OUT.
    pub fn new(gen_dir: impl Into<PathBuf>, out: impl Into<PathBuf>) -> Self {
        DemConfig {
            gen_dir: gen_dir.into(),
            out: out.into(),
            time: 20.0,
            dump_every: 1.0,
            seed: 15_485_941,
            threads: None,
            prefill: 2.0,
            prefill_dt: 0.25,
            consume_start: 0.0,
            consume_every: 50,
            feed_dt: 0.2,
            feed_h: 4.0,
            feed_fraction: 0.3,
            rolling_friction: None,
            no_dumps: false,
            checkpoint_every: None,
            resume: false,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Steps run.
    pub steps: u64,
    /// Particles at the end.
    pub particles: usize,
    /// Particles inserted by the prefill.
    pub prefilled: u64,
    /// Particles inserted through each feed port.
    pub fed: Vec<u64>,
    /// Particles consumed: reductant, ore.
    pub consumed: [u64; 2],
    /// Mass consumed: reductant, ore, kg.
    pub consumed_mass: [f64; 2],
    /// Fed mass per material (prefill and ports), kg.
    pub fed_mass: Vec<f64>,
    /// Consumed mass per material, kg.
    pub consumed_mass_by_material: Vec<f64>,
    /// Particles lost (left the box or crossed a wall).
    pub lost: u64,
    /// Frames dumped.
    pub frames: usize,
    /// Neighbour list builds.
    pub neighbour_builds: u64,
    /// Wall-clock time of the stepping loop, s.
    pub wall_s: f64,
    /// Σ particles over steps / wall time.
    pub particle_steps_per_s: f64,
    /// Where the stepping loop's time went (the rest: feed, consumption, output).
    pub times: crate::engine::PhaseTimes,
}

/// Progress report: (step, total steps, particles).
pub type Progress<'a> = &'a mut (dyn FnMut(u64, u64, usize) + Send);

/// Runs the furnace case of `cfg.gen_dir` and writes dumps, `scene.toml`, `log.furnace` and
/// `dem_log.csv` into `cfg.out`.
pub fn run(cfg: &DemConfig) -> Result<Summary, DemError> {
    run_with_progress(cfg, &mut |_, _, _| {})
}

/// [`run`] with a progress callback.
pub fn run_with_progress(cfg: &DemConfig, progress: Progress) -> Result<Summary, DemError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = cfg.threads {
        if n == 0 {
            return Err(DemError::Option("--threads must be at least 1".into()));
        }
        b = b.num_threads(n);
    }
    let pool = b
        .build()
        .map_err(|e| DemError::Option(format!("thread pool: {e}")))?;
    pool.install(|| run_inner(cfg, progress))
}

fn steps_of(what: &str, t: f64, dt: f64) -> Result<u64, DemError> {
    if !(t.is_finite() && t >= 0.0) {
        return Err(DemError::Option(format!(
            "{what} must be a time >= 0 s, got {t}"
        )));
    }
    Ok((t / dt).round() as u64)
}

/// The thermo log (`log.furnace`, LIGGGHTS' columns) and the CSV log (`dem_log.csv`) of a
/// run: their text so far and their files.
struct Log {
    thermo: String,
    csv: String,
    thermo_path: PathBuf,
    csv_path: PathBuf,
}

/// The thermo header before consumption starts (in.furnace's 7 columns).
const THERMO_HEAD_FEED: &str = "    Step           Time    Atoms         KinEng         c_zmax       feed1[1]       feed2[1] \n";
/// The thermo header while consuming (the 7 columns and the 4 of consumption).
const THERMO_HEAD_CONSUME: &str = "    Step           Time    Atoms         KinEng         c_zmax       feed1[1]       feed2[1]     consume[1]     consume[2]     consume[3]     consume[4] \n";

impl Log {
    /// The logs of a run into `cfg.out` with their first lines: the CSV's column names (fed
    /// and consumed mass per material) and the description of the run (`dt`: time step, s).
    fn new(cfg: &DemConfig, case: &rca_furnace::FurnaceCase, dt: f64) -> Log {
        let mut log = Log {
            thermo: String::new(),
            csv: String::new(),
            thermo_path: cfg.out.join("log.furnace"),
            csv_path: cfg.out.join("dem_log.csv"),
        };
        let _ = writeln!(
            log.csv,
            "step,time_s,particles,kinetic_energy_J,{},{},lost",
            case.materials
                .iter()
                .map(|m| format!("fed_mass_{}_kg", m.name))
                .collect::<Vec<_>>()
                .join(","),
            case.materials
                .iter()
                .map(|m| format!("consumed_mass_{}_kg", m.name))
                .collect::<Vec<_>>()
                .join(",")
        );
        let _ = writeln!(
            log.thermo,
            "rca dem (Rust DEM reference mode): {} at scale 1/{}, dt {} s, seed {}, threads {}\n\
             thermo columns as in.furnace: step time atoms ke zmax fed1 fed2 [eaten_c eaten_m mass_c mass_m]",
            case.name,
            case.scale,
            dt,
            cfg.seed,
            rayon::current_num_threads()
        );
        log
    }

    /// Appends the thermo row and the CSV row of `e`'s current step (`consuming`: with the
    /// consumption columns; `dt`: time step, s).
    fn row(&mut self, e: &Engine, s: &Summary, consuming: bool, dt: f64) {
        let zmax = e.p.x.iter().map(|x| x[2]).fold(-1e20, f64::max);
        let t = e.step as f64 * dt;
        let _ = write!(
            self.thermo,
            "{:>8} {:>14} {:>8} {:>14} {:>14}",
            e.step,
            fmt_g(t, 8),
            e.p.len(),
            fmt_g(e.kinetic_energy(), 8),
            fmt_g(zmax, 8)
        );
        for f in &s.fed {
            let _ = write!(self.thermo, " {f:>14}");
        }
        if consuming {
            let _ = write!(
                self.thermo,
                " {:>14} {:>14} {:>14} {:>14}",
                s.consumed[0],
                s.consumed[1],
                fmt_g(s.consumed_mass[0], 8),
                fmt_g(s.consumed_mass[1], 8)
            );
        }
        self.thermo.push_str(" \n");
        let _ = writeln!(
            self.csv,
            "{},{},{},{},{},{},{}",
            e.step,
            t,
            e.p.len(),
            e.kinetic_energy(),
            s.fed_mass
                .iter()
                .map(|m| m.to_string())
                .collect::<Vec<_>>()
                .join(","),
            s.consumed_mass_by_material
                .iter()
                .map(|m| m.to_string())
                .collect::<Vec<_>>()
                .join(","),
            s.lost
        );
    }

    /// Writes both logs as they are so far.
    fn flush(&self) -> Result<(), DemError> {
        std::fs::write(&self.thermo_path, &self.thermo).map_err(DemError::io(&self.thermo_path))?;
        std::fs::write(&self.csv_path, &self.csv).map_err(DemError::io(&self.csv_path))
    }
}

/// The schedule of a run in steps.
#[derive(Clone, Copy, Debug)]
struct Schedule {
    /// Steps to run.
    n_run: u64,
    /// Steps between dumps and thermo rows.
    dump_every: u64,
    /// Steps between feed-port refills.
    feed_every: u64,
    /// Steps of the prefill (at most the run).
    n_prefill: u64,
    /// Steps between prefill batches.
    prefill_every: u64,
    /// The step after which consumption runs (never before the prefill ends).
    n_start: u64,
    /// Steps between checkpoints (`None`: none).
    checkpoint_every: Option<u64>,
}

impl Schedule {
    /// The steps of `cfg`'s times at time step `dt` (s); also checks the options that are not
    /// times (consumption interval, feed fraction).
    fn new(cfg: &DemConfig, dt: f64) -> Result<Schedule, DemError> {
        let n_run = steps_of("--time", cfg.time, dt)?;
        let dump_every = steps_of("--dump-every", cfg.dump_every, dt)?.max(1);
        let feed_every = steps_of("feed_dt", cfg.feed_dt, dt)?.max(1);
        let n_prefill = steps_of("prefill", cfg.prefill, dt)?.min(n_run);
        let prefill_every = steps_of("prefill_dt", cfg.prefill_dt, dt)?.max(1);
        let n_start = steps_of("consume_start", cfg.consume_start, dt)?.max(n_prefill);
        let checkpoint_every = match cfg.checkpoint_every {
            Some(t) if t.is_nan() || t <= 0.0 => {
                return Err(DemError::Option(format!(
                    "--checkpoint-every must be a time > 0 s, got {t}"
                )));
            }
            Some(t) => Some(steps_of("--checkpoint-every", t, dt)?.max(1)),
            None => None,
        };
        if cfg.consume_every == 0 {
            return Err(DemError::Option("consume_every must be at least 1".into()));
        }
        if !(cfg.feed_fraction > 0.0 && cfg.feed_fraction < 0.74) {
            return Err(DemError::Option(format!(
                "feed fraction {} not in (0, 0.74)",
                cfg.feed_fraction
            )));
        }
        Ok(Schedule {
            n_run,
            dump_every,
            feed_every,
            n_prefill,
            prefill_every,
            n_start,
            checkpoint_every,
        })
    }
}

/// The deck's feed-port regions: per port a cylinder of the port's radius from `cfg.feed_h`
/// largest diameters below the burden surface up to it (m).
fn feed_ports(cfg: &DemConfig, fur: &Furnace) -> Vec<Region> {
    let case = &fur.case;
    let rmax = fur.rmax;
    let burden = case.model(case.burden_height);
    let port_r = case.model(case.feed_port_radius);
    let feed_lo = burden - cfg.feed_h * 2.0 * rmax;
    case.feed_ports()
        .iter()
        .map(|p| Region::Cylinder {
            axis: *p,
            radius: port_r,
            zlo: feed_lo,
            zhi: burden,
        })
        .collect()
}

/// The deck's prefill region: the 60° sector from the prefill floor up to the burden
/// surface, a largest diameter clear of the vessel, its symmetry plane and the electrode (m).
fn prefill_region(fur: &Furnace) -> Region {
    let case = &fur.case;
    let rmax = fur.rmax;
    let clear = 2.0 * rmax;
    let burden = case.model(case.burden_height);
    let rf = case.model(case.furnace_radius);
    let re = case.model(case.electrode_radius);
    let a60 = std::f64::consts::PI / 3.0;
    let ymax = rf * a60.sin();
    let pf_lo = rca_furnace::PREFILL_FLOOR_PER_BURDEN * burden;
    Region::Sector {
        rv: rf - clear,
        y_min: clear,
        n60: [a60.sin(), -a60.cos()],
        el_axis: [fur.tip.0[0], fur.tip.0[1]],
        el_cz: fur.tip.0[2],
        el_r: re + clear,
        z: [pf_lo.max(clear), burden],
        bbox: [[0.0, 0.0, pf_lo], [rf, ymax, burden]],
    }
}

/// A run in progress: the engine and what the steps of the schedule read and change.
struct Run<'a> {
    cfg: &'a DemConfig,
    fur: &'a Furnace,
    sched: Schedule,
    e: Engine,
    /// Feed-port regions (m).
    ports: Vec<Region>,
    /// Prefill region (m).
    prefill: Region,
    /// Particles the whole prefill inserts.
    n_fill: u64,
    /// Prefill batches in all, and done so far.
    n_batches: u64,
    batches_done: u64,
    consumer: Consumer,
    /// Id of the next inserted particle.
    next_id: u32,
    sum: Summary,
    log: Log,
    /// Σ particles over the steps done.
    particle_steps: u64,
    /// Step of the last checkpoint written or resumed from (0: none).
    last_checkpoint: u64,
    /// Wall-clock time of the stepping loops of earlier sessions (a resumed run), s.
    wall_before: f64,
}

impl<'a> Run<'a> {
    /// The run of `fur` with options `cfg` and schedule `sched`, before step 0.
    fn new(cfg: &'a DemConfig, fur: &'a Furnace, sched: Schedule) -> Run<'a> {
        let dt = fur.dt;
        let case = &fur.case;
        let rmax = fur.rmax;
        let e = Engine::new(
            fur.table.clone(),
            fur.walls.clone(),
            fur.wall_type,
            [0.0, 0.0, -rca_furnace::GRAVITY_M_S2],
            dt,
            rca_furnace::SKIN_PER_RMAX * rmax,
        );
        let ports = feed_ports(cfg, fur);
        let n_fill = rca_furnace::fill_count(case, 0.5, 0.58) as u64;
        let n_batches = if sched.n_prefill > 0 {
            sched.n_prefill.div_ceil(sched.prefill_every)
        } else {
            0
        };
        let consumer = Consumer {
            law: fur.law,
            tips: vec![fur.tip],
            reductant: fur.reductant_types.clone(),
            ore: fur.ore_types.clone(),
            every: cfg.consume_every,
            seed: cfg.seed,
        };
        let nmat = case.materials.len();
        let sum = Summary {
            fed: vec![0; ports.len()],
            fed_mass: vec![0.0; nmat],
            consumed_mass_by_material: vec![0.0; nmat],
            ..Summary::default()
        };
        Run {
            cfg,
            fur,
            sched,
            e,
            ports,
            prefill: prefill_region(fur),
            n_fill,
            n_batches,
            batches_done: 0,
            consumer,
            next_id: 1,
            sum,
            log: Log::new(cfg, case, dt),
            particle_steps: 0,
            last_checkpoint: 0,
            wall_before: 0.0,
        }
    }

    /// Step 0: set-up forces, first thermo row and dump (LIGGGHTS writes both at setup).
    fn start(&mut self) -> Result<(), DemError> {
        let n_start = self.sched.n_start;
        self.e.setup();
        self.log.thermo.push_str(if n_start == 0 {
            THERMO_HEAD_CONSUME
        } else {
            THERMO_HEAD_FEED
        });
        self.log.row(&self.e, &self.sum, n_start == 0, self.fur.dt);
        if !self.cfg.no_dumps {
            write_frame(&self.cfg.out, &self.e, self.fur.box_lo, self.fur.box_hi)?;
            self.sum.frames += 1;
        }
        Ok(())
    }

    /// One step: the first half of the integration, the deck's `pre_exchange` (prefill,
    /// feed, consumption, lost particles), forces and the second half, then the thermo rows
    /// and dump due. Returns the step's number.
    fn step(&mut self) -> Result<u64, DemError> {
        let s = self.sched;
        let consume_every = self.cfg.consume_every;
        self.e.begin_step();
        let step = self.e.step;
        // pre_exchange: prefill, feed, consumption, lost particles.
        if step < s.n_prefill.max(1)
            && self.batches_done < self.n_batches
            && (step - 1).is_multiple_of(s.prefill_every)
        {
            self.prefill_batch(step);
        }
        if (step - 1).is_multiple_of(s.feed_every) {
            self.feed(step);
        }
        if step > s.n_start && step.is_multiple_of(consume_every) {
            self.consume(step);
        }
        if step.is_multiple_of(consume_every) {
            self.drop_lost();
        }
        // The end state of a step is looked at only for thermo rows and dumps; otherwise the
        // next step's first half is done in the same pass.
        let observed = step.is_multiple_of(s.dump_every)
            || step == s.n_run
            || step == s.n_prefill
            || step == s.n_start;
        if observed {
            self.e.end_step();
        } else {
            self.e.end_step_and_drift();
        }
        self.particle_steps += self.e.p.len() as u64;
        self.record(step)?;
        Ok(step)
    }

    /// Inserts the next prefill batch at `step` into the prefill region (moving down at
    /// 0.5 m/s).
    fn prefill_batch(&mut self, step: u64) {
        let fur = self.fur;
        // Cumulative targets with the same rounding on both sides, so the batches add up
        // to exactly n_fill (as LIGGGHTS' insert/rate/region does).
        let done = (self.n_fill * self.batches_done).div_ceil(self.n_batches.max(1));
        let target = (self.n_fill * (self.batches_done + 1)).div_ceil(self.n_batches.max(1));
        let want = target.saturating_sub(done) as usize;
        let mut rng = Seq::new(self.cfg.seed, Stream::Prefill, step);
        let got = insert(
            &mut self.e,
            &self.prefill,
            want,
            &fur.templates,
            [0.0, 0.0, -0.5],
            &mut self.next_id,
            &mut rng,
        );
        for k in &got {
            self.sum.fed_mass[fur.templates[*k].material] += fur.templates[*k].mass;
        }
        self.sum.prefilled += got.len() as u64;
        self.batches_done += 1;
    }

    /// The feed-port refill of `step`: tops every port up to the feed fraction (at rest).
    fn feed(&mut self, step: u64) {
        let (cfg, fur) = (self.cfg, self.fur);
        for (k, port) in self.ports.iter().enumerate() {
            let mut rng = Seq::new(cfg.seed, Stream::Feed, step * 16 + k as u64);
            let n = pack_count(
                &self.e,
                port,
                cfg.feed_fraction,
                &fur.templates,
                rng.next_f64(),
            );
            let got = insert(
                &mut self.e,
                port,
                n,
                &fur.templates,
                [0.0; 3],
                &mut self.next_id,
                &mut rng,
            );
            for t in &got {
                self.sum.fed_mass[fur.templates[*t].material] += fur.templates[*t].mass;
            }
            self.sum.fed[k] += got.len() as u64;
        }
    }

    /// The consumption pass of `step`: removes the particles the rate law picks and counts
    /// them (number and mass, kg, per kind; mass per material).
    fn consume(&mut self, step: u64) {
        let fur = self.fur;
        let case = &fur.case;
        let mat_of_type = |t: u32| case.materials.iter().position(|m| m.atom_type == t);
        let e = &mut self.e;
        let sum = &mut self.sum;
        let kill = self.consumer.pass(step, &e.p, fur.dt);
        for i in (0..kill.len()).filter(|&i| kill[i]) {
            let t = e.p.typ[i];
            let k = usize::from(!fur.reductant_types.contains(&t));
            sum.consumed[k] += 1;
            sum.consumed_mass[k] += e.p.mass[i];
            if let Some(m) = mat_of_type(t) {
                sum.consumed_mass_by_material[m] += e.p.mass[i];
            }
        }
        e.remove(&kill);
    }

    /// Removes the particles outside the box or behind an analytic wall, counted as lost.
    fn drop_lost(&mut self) {
        let (lo, hi) = (self.fur.box_lo, self.fur.box_hi);
        let e = &mut self.e;
        // LIGGGHTS loses atoms that leave a fixed box; also drop any that crossed a wall.
        let lost: Vec<bool> = (0..e.p.len())
            .map(|i| {
                let x: V3 = e.p.x[i];
                !(0..3).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
                    || e.walls.iter().any(|w| {
                        matches!(w.shape, crate::walls::Shape::Analytic(_))
                            && w.signed_distance(x) <= 0.0
                    })
            })
            .collect();
        self.sum.lost += lost.iter().filter(|&&l| l).count() as u64;
        e.remove(&lost);
    }

    /// The thermo rows of `step` when due, and its dump when due (which also flushes the
    /// logs).
    fn record(&mut self, step: u64) -> Result<(), DemError> {
        let s = self.sched;
        let dt = self.fur.dt;
        if step == s.n_start && s.n_start > 0 {
            // The deck's second `run`: the last row of the first, a new thermo header, the
            // first row of the consuming phase.
            self.log.row(&self.e, &self.sum, false, dt);
            self.log.thermo.push_str(THERMO_HEAD_CONSUME);
            self.log.row(&self.e, &self.sum, true, dt);
        } else if step.is_multiple_of(s.dump_every) || step == s.n_run || step == s.n_prefill {
            self.log.row(&self.e, &self.sum, step >= s.n_start, dt);
        }
        if step.is_multiple_of(s.dump_every) && !self.cfg.no_dumps {
            write_frame(&self.cfg.out, &self.e, self.fur.box_lo, self.fur.box_hi)?;
            self.sum.frames += 1;
            self.log.flush()?;
        }
        Ok(())
    }

    /// The end of the run: flushes the logs, appends the loop-time line to `log.furnace`
    /// and gives the summary (`wall`: wall-clock time of this session's stepping loop, s;
    /// earlier sessions' of a resumed run are added).
    fn finish(self, wall: f64) -> Result<Summary, DemError> {
        let wall = self.wall_before + wall;
        self.log.flush()?;
        let log_path = &self.log.thermo_path;
        let e = &self.e;
        let (n_run, particle_steps) = (self.sched.n_run, self.particle_steps);
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(log_path)
            .map_err(DemError::io(log_path))?;
        let _ = writeln!(
            f,
            "Loop time of {wall} on {} threads for {n_run} steps with {} atoms ({:.3e} particle-steps/s, {} neighbour builds; {:.3} s neighbour builds, {:.3} s forces and kicks, {:.3} s drifts, {:.3} s feed, consumption and output)",
            rayon::current_num_threads(),
            e.p.len(),
            particle_steps as f64 / wall.max(1e-9),
            e.n_builds,
            e.times.rebuild_s,
            e.times.forces_s,
            e.times.drift_s,
            wall - e.times.rebuild_s - e.times.forces_s - e.times.drift_s
        );
        let mut sum = self.sum;
        sum.steps = n_run;
        sum.particles = e.p.len();
        sum.neighbour_builds = e.n_builds;
        sum.times = e.times;
        sum.wall_s = wall;
        sum.particle_steps_per_s = particle_steps as f64 / wall.max(1e-9);
        Ok(sum)
    }
}

/// Removes the last line of `text` (which ends with a newline).
fn drop_last_line(text: &mut String) {
    let body = text.strip_suffix('\n').unwrap_or(text);
    let cut = body.rfind('\n').map_or(0, |k| k + 1);
    text.truncate(cut);
}

/// What of a checkpoint's run state is out of shape for this run (`ports`: feed ports,
/// `nmat`: materials, `n_batches`: prefill batches; `max_id`: the largest particle id).
fn check_run_state(
    r: &RunState,
    ports: usize,
    nmat: usize,
    n_batches: u64,
    max_id: Option<u32>,
) -> Result<(), String> {
    let s = &r.sum;
    if s.fed.len() != ports {
        return Err(format!(
            "{} feed ports counted, the case has {ports}",
            s.fed.len()
        ));
    }
    if s.fed_mass.len() != nmat || s.consumed_mass_by_material.len() != nmat {
        return Err(format!(
            "fed and consumed masses of {} and {} materials, the case has {nmat}",
            s.fed_mass.len(),
            s.consumed_mass_by_material.len()
        ));
    }
    if r.batches_done > n_batches {
        return Err(format!(
            "{} prefill batches done of {n_batches}",
            r.batches_done
        ));
    }
    if max_id.is_some_and(|m| r.next_id <= m) {
        return Err(format!(
            "next particle id {} not above the largest, {}",
            r.next_id,
            max_id.unwrap_or(0)
        ));
    }
    Ok(())
}

impl Run<'_> {
    /// Whether a checkpoint is due after `step`: at the end of the run, and at the dump step
    /// that is the checkpoint interval's number of dumps after the last checkpoint (counted
    /// in dumps, so that rounded dump steps do not push it one dump later).
    fn checkpoint_due(&self, step: u64) -> bool {
        let s = self.sched;
        s.checkpoint_every.is_some_and(|every| {
            let dumps = ((every as f64 / s.dump_every as f64).round() as u64).max(1);
            step == s.n_run
                || (step.is_multiple_of(s.dump_every)
                    && (step - self.last_checkpoint) / s.dump_every >= dumps)
        })
    }

    /// Whether the log rows of `step` are there only because the run ends at it (a longer
    /// run has none at that step).
    fn end_only_rows(&self, step: u64) -> bool {
        let s = self.sched;
        step == s.n_run
            && !step.is_multiple_of(s.dump_every)
            && step != s.n_prefill
            && step != s.n_start
    }

    /// Writes the checkpoint of the state after the step just done (`wall`: this
    /// session's loop time so far, s), and the logs as they are. The logs in the checkpoint
    /// leave out rows that only the end of this run writes, so that a continuation to a
    /// longer time has the log of a run that was that long from the start.
    fn save_checkpoint(
        &mut self,
        gen_files: &[(String, u64, u32)],
        wall: f64,
    ) -> Result<(), DemError> {
        let (mut thermo, mut csv) = (self.log.thermo.clone(), self.log.csv.clone());
        if self.end_only_rows(self.e.step) {
            drop_last_line(&mut thermo);
            drop_last_line(&mut csv);
        }
        let ck = Checkpoint {
            build: checkpoint::build_id(),
            gen_files: gen_files.to_vec(),
            options: checkpoint::options(self.cfg),
            time_s: self.cfg.time,
            engine: self.e.snapshot(),
            run: RunState {
                batches_done: self.batches_done,
                next_id: self.next_id,
                sum: self.sum.clone(),
                thermo,
                csv,
                particle_steps: self.particle_steps,
                wall_s: self.wall_before + wall,
            },
        };
        self.log.flush()?;
        checkpoint::save(&self.cfg.out, &ck)?;
        self.last_checkpoint = self.e.step;
        Ok(())
    }

    /// Goes on from the checkpoint in the output directory, after checking that it is one
    /// of this GEN and these options, and not beyond the end of this run.
    fn resume(&mut self, gen_files: &[(String, u64, u32)]) -> Result<(), DemError> {
        let out = &self.cfg.out;
        let ck = checkpoint::load(out)?;
        let refuse = |why: String| DemError::Checkpoint {
            path: out.join(checkpoint::FILE),
            why,
        };
        let dt = self.fur.dt;
        if ck.build != checkpoint::build_id() {
            return Err(refuse(format!(
                "written by {}, this is {}: another build may sum the forces in another order, and the run would not be the one never stopped; resume with the build that wrote it",
                ck.build,
                checkpoint::build_id()
            )));
        }
        if let Some(file) = checkpoint::gen_change(&ck.gen_files, gen_files) {
            return Err(refuse(format!(
                "written for another GEN ({} differs); resume with the GEN the run started from",
                self.cfg.gen_dir.join(file).display()
            )));
        }
        let changes = checkpoint::option_changes(&ck.options, &checkpoint::options(self.cfg));
        if !changes.is_empty() {
            return Err(refuse(format!(
                "written with other options ({}); only --time, --threads and --checkpoint-every may change",
                changes.join(", ")
            )));
        }
        let at = ck.engine.step();
        if at > self.sched.n_run {
            return Err(refuse(format!(
                "at {} s, after the end of this run (--time {} s)",
                fmt_g(at as f64 * dt, 6),
                self.cfg.time
            )));
        }
        let was = Schedule::new(
            &DemConfig {
                time: ck.time_s,
                ..self.cfg.clone()
            },
            dt,
        )?;
        if (was.n_prefill, was.n_start) != (self.sched.n_prefill, self.sched.n_start) {
            return Err(refuse(format!(
                "its run had --time {} s, which ends inside the prefill ({} s), so its schedule was not this run's; it can only be resumed with --time {}",
                fmt_g(ck.time_s, 6),
                fmt_g(self.cfg.prefill, 6),
                fmt_g(ck.time_s, 6)
            )));
        }
        let max_id = ck.engine.max_id();
        check_run_state(
            &ck.run,
            self.ports.len(),
            self.fur.case.materials.len(),
            self.n_batches,
            max_id,
        )
        .map_err(|e| refuse(format!("inconsistent state: {e}")))?;
        self.e
            .restore(ck.engine)
            .map_err(|e| refuse(format!("inconsistent state: {e}")))?;
        crate::output::remove_frames_after(out, at)?;
        let r = ck.run;
        self.batches_done = r.batches_done;
        self.next_id = r.next_id;
        self.sum = r.sum;
        self.log.thermo = r.thermo;
        self.log.csv = r.csv;
        self.particle_steps = r.particle_steps;
        self.wall_before = r.wall_s;
        self.last_checkpoint = at;
        if self.end_only_rows(at) {
            // Resumed to its own end: the rows the checkpoint left out.
            self.log
                .row(&self.e, &self.sum, at >= self.sched.n_start, dt);
        }
        Ok(())
    }
}

/// The lock file of an output directory.
pub const LOCK_FILE: &str = ".rca_dem.lock";

/// Locks `out`'s [`LOCK_FILE`] for this run, so that a second run into the same directory
/// (a resume started twice, an `--overwrite` beside a live run) is refused instead of writing
/// over the first one's files. An OS file lock: released when the process ends, however it
/// ends, so a killed run leaves no stale lock.
fn lock_out(out: &Path) -> Result<std::fs::File, DemError> {
    let path = out.join(LOCK_FILE);
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(DemError::io(&path))?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(std::fs::TryLockError::WouldBlock) => Err(DemError::Busy { path }),
        Err(std::fs::TryLockError::Error(e)) => Err(DemError::io(&path)(e)),
    }
}

/// The run on the current thread pool: loads GEN, checks the options, copies the scene into
/// the output, then steps through the schedule (from the checkpoint in the output when
/// resuming), writing the checkpoints due.
fn run_inner(cfg: &DemConfig, progress: Progress) -> Result<Summary, DemError> {
    let fur: Furnace = load(&cfg.gen_dir, cfg.rolling_friction)?;
    let sched = Schedule::new(cfg, fur.dt)?;
    std::fs::create_dir_all(&cfg.out).map_err(DemError::io(&cfg.out))?;
    // Held until the run returns; before anything in OUT is read, removed or written.
    let _lock = lock_out(&cfg.out)?;
    let gen_files = checkpoint::gen_digest(&cfg.gen_dir)?;

    let mut run = Run::new(cfg, &fur, sched);
    if cfg.resume {
        run.resume(&gen_files)?;
    } else {
        // A checkpoint of an earlier run in this directory must not be resumed into this one.
        let stale = cfg.out.join(checkpoint::FILE);
        if stale.exists() {
            std::fs::remove_file(&stale).map_err(DemError::io(&stale))?;
        }
        run.start()?;
    }
    // Only now: a refused resume must not replace the scene beside the run's dumps.
    let scene_copy = cfg.out.join("scene.toml");
    std::fs::copy(&fur.scene_path, &scene_copy).map_err(DemError::io(&scene_copy))?;
    let t0 = Instant::now();
    while run.e.step < sched.n_run {
        let step = run.step()?;
        if run.checkpoint_due(step) {
            run.save_checkpoint(&gen_files, t0.elapsed().as_secs_f64())?;
        }
        if step.is_multiple_of(500) || step == sched.n_run {
            progress(step, sched.n_run, run.e.p.len());
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    run.finish(wall)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpoint's counts that do not fit the case are refused before they are indexed.
    #[test]
    fn run_states_that_do_not_fit_the_case_are_refused() {
        let good = RunState {
            batches_done: 3,
            next_id: 11,
            sum: Summary {
                fed: vec![0, 0],
                fed_mass: vec![0.0; 2],
                consumed_mass_by_material: vec![0.0; 2],
                ..Summary::default()
            },
            thermo: String::new(),
            csv: String::new(),
            particle_steps: 0,
            wall_s: 0.0,
        };
        assert_eq!(check_run_state(&good, 2, 2, 8, Some(10)), Ok(()));
        let bad = |f: &dyn Fn(&mut RunState), want: &str| {
            let mut r = good.clone();
            f(&mut r);
            let e = check_run_state(&r, 2, 2, 8, Some(10)).expect_err(want);
            assert!(e.contains(want), "{e:?} should say {want:?}");
        };
        bad(
            &|r| r.sum.fed.truncate(1),
            "1 feed ports counted, the case has 2",
        );
        bad(&|r| r.sum.fed_mass.push(1.0), "masses of 3 and 2 materials");
        bad(&|r| r.batches_done = 9, "9 prefill batches done of 8");
        bad(
            &|r| r.next_id = 10,
            "next particle id 10 not above the largest, 10",
        );
    }
}
