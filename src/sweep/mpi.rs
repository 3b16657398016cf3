//! One sweep over the ranks of an MPI job (`--features mpi`; `mpirun -n N aris sweep ...`).
//!
//! Rank 0 leads: it reads what is done in the sweep folder and groups the missing simulations
//! into work units ([`Work`], [`exec::plan_units`]: one reuse group, sharing one planned
//! array, a unit), broadcasts the sweep file, and hands the units out one at a time to
//! whichever rank asks for work, itself included (a thread of rank 0 computes units too). A
//! rank asks again as soon as its unit is done, so fast and slow ranks, and large and small
//! units, keep every rank busy until the queue is empty. Each simulation's outcome is sent
//! to rank 0 as it finishes; rank 0 appends results to `simulations.jsonl` as they arrive and
//! ends with the same files as a one-machine sweep ([`super::finish_folder`]).
//!
//! The files are byte-identical whatever the number of ranks: the seeds depend only on the
//! sweep seed and the point, a unit runs whole on one rank (its array planned for its first
//! simulation, as on one machine), and the results are sorted by simulation index before
//! they are written (only the order of the lines in `simulations.jsonl`, as with threads,
//! and `timing.json` depend on who finished first).
//!
//! Messages (point to point on the world communicator, JSON bytes; MPI keeps the order of
//! the messages from one rank, so a rank's outcomes always arrive before its next request):
//!
//! | tag             | from -> to | payload                                         |
//! |-----------------|------------|-------------------------------------------------|
//! | (broadcast)     | 0 -> all   | [`Setup`]: the sweep file; empty: nothing to do |
//! | [`TAG_ASK`]     | rank -> 0  | [`Ask`]: ready for a unit (after each unit)     |
//! | [`TAG_UNIT`]    | 0 -> rank  | the unit's simulation indices; empty: stop      |
//! | [`TAG_OUTCOME`] | rank -> 0  | one [`Outcome`]                                 |
//!
//! A simulation that fails on a rank is an outcome like a result: rank 0 reports it with the
//! rank, the other units go on, and the sweep ends with [`exec::SweepFailed`]. A rank that
//! dies takes the job down (MPI ends every rank; `mpirun` names the rank): what had arrived
//! is in `simulations.jsonl`, and `aris sweep --resume DIR` (with or without `mpirun`) runs
//! only what is missing.

use std::collections::{BTreeMap, VecDeque};
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};
use mpi::environment::Universe;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use serde::{Deserialize, Serialize};

use super::exec::{self, Journal, Outcome, RunOptions, RunStats, SimRecord};
use super::grid::Grid;

/// Tag of a rank's request for work.
pub const TAG_ASK: mpi::Tag = 1;
/// Tag of a work unit (or, empty, the order to stop).
pub const TAG_UNIT: mpi::Tag = 2;
/// Tag of one simulation's outcome.
pub const TAG_OUTCOME: mpi::Tag = 3;

/// What rank 0 broadcasts: the sweep, for ranks that may not see its folder.
#[derive(Debug, Serialize, Deserialize)]
pub struct Setup {
    /// Where the sweep file came from (for messages).
    pub origin: String,
    /// The sweep file.
    pub text: String,
}

/// A rank's request for work.
#[derive(Debug, Serialize, Deserialize)]
pub struct Ask {
    /// Its worker threads.
    pub threads: usize,
    /// Arrays it planned for the unit it just finished (0 on the first request).
    pub planned: usize,
    /// Seconds it waited for that unit, from asking to having it.
    pub waited_s: f64,
}

/// MPI, started for this process (finalized when dropped).
pub struct Ranks {
    _universe: Universe,
    world: SimpleCommunicator,
}

impl Ranks {
    /// Start MPI (only the main thread calls it: `MPI_THREAD_FUNNELED`).
    pub fn init() -> Result<Ranks> {
        let (universe, provided) = mpi::initialize_with_threading(mpi::Threading::Funneled)
            .ok_or_else(|| anyhow!("MPI was already initialised"))?;
        if provided < mpi::Threading::Funneled {
            return Err(anyhow!(
                "the MPI library gives {provided:?} threading; aris needs Funneled (worker threads that never call MPI)"
            ));
        }
        let world = universe.world();
        Ok(Ranks {
            _universe: universe,
            world,
        })
    }

    /// This process's rank.
    pub fn rank(&self) -> usize {
        self.world.rank() as usize
    }

    /// The number of ranks.
    pub fn size(&self) -> usize {
        self.world.size() as usize
    }

    /// End every rank of the job (after an error on which the others would wait forever).
    pub fn abort(&self, code: i32) -> ! {
        self.world.abort(code)
    }

    /// Rank 0, when it cannot start the sweep: tell the other ranks there is nothing to do.
    pub fn dismiss(&self) {
        broadcast(&self.world, Some(Vec::new()));
    }
}

/// Rank 0 sends `bytes` to every rank; every other rank passes None and gets them.
fn broadcast(world: &SimpleCommunicator, bytes: Option<Vec<u8>>) -> Vec<u8> {
    let root = world.process_at_rank(0);
    let mut len = bytes.as_ref().map_or(0, |b| b.len() as u64);
    root.broadcast_into(&mut len);
    let mut buf = bytes.unwrap_or_else(|| vec![0; len as usize]);
    if len > 0 {
        root.broadcast_into(&mut buf[..]);
    }
    buf
}

/// Something the leader heard from a rank.
enum Event {
    Ask(Ask),
    Outcome(Outcome),
}

/// How long the leader waits (for its own worker) between polls of the other ranks when
/// nothing arrived, and a rank between polls for its next unit: from 50 us, doubling, so
/// waiting costs next to no CPU.
const POLL_MIN: Duration = Duration::from_micros(50);
/// The leader's longest wait between polls (it waits the whole sweep long): a request for
/// work is seen within about a millisecond.
const POLL_MAX: Duration = Duration::from_millis(1);
/// A rank's longest wait between polls for its next unit (it waits only that long).
const WAIT_MAX: Duration = Duration::from_micros(250);

/// Rank 0's work before any MPI message: the sweep folder's missing simulations as work
/// units, the journal their results go to, and rank 0's own worker threads.
pub struct Work<'a> {
    grid: &'a Grid,
    journal: Journal,
    queue: VecDeque<Vec<usize>>,
    pool: rayon::ThreadPool,
}

impl<'a> Work<'a> {
    /// Read what is done in the sweep folder `dir` and plan the rest (an error here is the
    /// folder's, and no other rank has been told anything yet: [`Ranks::dismiss`] them).
    pub fn new(dir: &Path, grid: &'a Grid, opts: &RunOptions) -> Result<Work<'a>> {
        let journal = Journal::open(grid, dir, opts.progress)?;
        let queue = exec::plan_units(grid, &journal.todo(grid, opts.limit), opts.reuse)?.into();
        Ok(Work {
            grid,
            journal,
            queue,
            pool: exec::thread_pool(opts.threads)?,
        })
    }
}

/// Rank 0: run `work` over every rank (see the module overview). Returns every result and
/// what the run did; an error only when the run itself broke (then the caller should
/// [`Ranks::abort`]: other ranks may be waiting).
pub fn lead(ranks: &Ranks, work: Work) -> Result<(BTreeMap<usize, SimRecord>, RunStats)> {
    let Work {
        grid,
        journal,
        queue,
        pool,
    } = work;
    let setup = Setup {
        origin: grid.origin.clone(),
        text: grid.text.clone(),
    };
    broadcast(&ranks.world, Some(serde_json::to_vec(&setup)?));
    let (to_local, local_units) = crossbeam_channel::unbounded::<Vec<usize>>();
    let (local_events, from_local) = crossbeam_channel::unbounded::<Event>();
    let mut scheduler = Scheduler {
        ranks,
        grid,
        journal,
        queue,
        spread: exec::Spread {
            ranks: ranks.size(),
            units_per_rank: vec![0; ranks.size()],
            ..exec::Spread::default()
        },
        stopped: 0,
        first_ask: vec![true; ranks.size()],
        to_local: Some(to_local),
    };
    std::thread::scope(|s| -> Result<()> {
        let local = s.spawn(move || local_worker(grid, &pool, &local_units, &local_events));
        scheduler.run(&from_local, local)
    })?;
    Ok(scheduler.journal.finish(scheduler.spread))
}

/// Rank 0's own worker: ask the scheduler for a unit (through `events`), run it on `pool`,
/// and again, until the scheduler closes `units`.
fn local_worker(
    grid: &Grid,
    pool: &rayon::ThreadPool,
    units: &crossbeam_channel::Receiver<Vec<usize>>,
    events: &crossbeam_channel::Sender<Event>,
) -> Result<()> {
    let send = |e| {
        events
            .send(e)
            .map_err(|_| anyhow!("rank 0's scheduler stopped listening"))
    };
    let (mut done, mut waited_s) = (0, 0.0);
    loop {
        send(Event::Ask(Ask {
            threads: pool.current_num_threads(),
            planned: done,
            waited_s,
        }))?;
        let asked = Instant::now();
        let Ok(unit) = units.recv() else {
            return Ok(());
        };
        waited_s = asked.elapsed().as_secs_f64();
        done = pool.install(|| exec::run_unit(grid, &unit, &|o| send(Event::Outcome(o))))?;
    }
}

/// Rank 0's scheduler: the queue of units, handed out to whichever rank asks, and the
/// journal the outcomes go to.
struct Scheduler<'a> {
    ranks: &'a Ranks,
    grid: &'a Grid,
    journal: Journal,
    queue: VecDeque<Vec<usize>>,
    spread: exec::Spread,
    /// Ranks told to stop.
    stopped: usize,
    /// Per rank: its first request is still to come (its threads are counted then).
    first_ask: Vec<bool>,
    /// The units of rank 0's own worker (None once it is told to stop).
    to_local: Option<crossbeam_channel::Sender<Vec<usize>>>,
}

impl Scheduler<'_> {
    /// Take every message until every rank is told to stop, then wait for rank 0's worker
    /// (`local`, whose messages come over `from_local`).
    fn run(
        &mut self,
        from_local: &crossbeam_channel::Receiver<Event>,
        local: std::thread::ScopedJoinHandle<'_, Result<()>>,
    ) -> Result<()> {
        let mut pause = POLL_MIN;
        while self.stopped < self.ranks.size() {
            // Another rank's message, else rank 0's own worker's, waited for up to `pause`
            // (once stopped, that worker sends nothing more).
            let event = match receive(&self.ranks.world)? {
                Some(e) => Some(e),
                None if self.to_local.is_some() => match from_local.recv_timeout(pause) {
                    Ok(e) => Some((0, e)),
                    Err(crossbeam_channel::RecvTimeoutError::Timeout) => None,
                    Err(crossbeam_channel::RecvTimeoutError::Disconnected) => {
                        return match local.join() {
                            Ok(Err(e)) => Err(e.context("rank 0's worker thread")),
                            _ => Err(anyhow!("rank 0's worker thread stopped unexpectedly")),
                        };
                    }
                },
                None => {
                    std::thread::sleep(pause);
                    None
                }
            };
            let Some((rank, event)) = event else {
                pause = (pause * 2).min(POLL_MAX);
                continue;
            };
            pause = POLL_MIN;
            match event {
                Event::Outcome(Outcome::Failed(mut f)) => {
                    f.rank = Some(rank);
                    self.journal.take(Outcome::Failed(f))?;
                }
                Event::Outcome(done) => self.journal.take(done)?,
                Event::Ask(ask) => self.answer(rank, ask)?,
            }
        }
        match local.join() {
            Ok(r) => r,
            Err(_) => Err(anyhow!("rank 0's worker thread panicked")),
        }
    }

    /// A rank asked for work: count what it reports, and send it the next unit, or tell it
    /// to stop when none is left.
    fn answer(&mut self, rank: usize, ask: Ask) -> Result<()> {
        if std::mem::take(&mut self.first_ask[rank]) {
            self.spread.threads += ask.threads;
        }
        self.spread.planned_arrays += ask.planned;
        self.spread.waited_s += ask.waited_s;
        let unit = self.queue.pop_front();
        if let Some(u) = &unit {
            self.spread.units_per_rank[rank] += 1;
            self.journal.started(format!(
                "rank {rank}: {}",
                self.grid.describe(self.grid.sim(u[0]).point)
            ));
        } else {
            self.stopped += 1;
        }
        match (rank, unit) {
            (0, Some(u)) => self
                .to_local
                .as_ref()
                .ok_or_else(|| anyhow!("internal: rank 0's worker already stopped"))?
                .send(u)
                .map_err(|_| anyhow!("rank 0's worker thread stopped"))?,
            (0, None) => self.to_local = None,
            (r, u) => self
                .ranks
                .world
                .process_at_rank(r as i32)
                .send_with_tag(&serde_json::to_vec(&u.unwrap_or_default())?[..], TAG_UNIT),
        }
        Ok(())
    }
}

/// A message from any other rank, if one is waiting.
fn receive(world: &SimpleCommunicator) -> Result<Option<(usize, Event)>> {
    let Some(probed) = world.any_process().immediate_matched_probe() else {
        return Ok(None);
    };
    let (bytes, status) = probed.matched_receive_vec::<u8>();
    let (rank, tag) = (status.source_rank(), status.tag());
    let what = || format!("a message from rank {rank} (tag {tag})");
    let event = match tag {
        TAG_ASK => Event::Ask(serde_json::from_slice(&bytes).with_context(what)?),
        TAG_OUTCOME => Event::Outcome(serde_json::from_slice(&bytes).with_context(what)?),
        _ => return Err(anyhow!("unexpected {}", what())),
    };
    Ok(Some((rank as usize, event)))
}

/// The next message with `tag` from `from`, polled for (sleeping 50 to 250 us between
/// polls) rather than waited for in MPI, whose blocking receive keeps a core busy: on a node
/// with more ranks than cores that core is the one the others need.
fn wait_for(from: &mpi::topology::Process, tag: mpi::Tag) -> Vec<u8> {
    let mut pause = POLL_MIN;
    loop {
        if let Some(probed) = from.immediate_matched_probe_with_tag(tag) {
            return probed.matched_receive_vec::<u8>().0;
        }
        std::thread::sleep(pause);
        pause = (pause * 2).min(WAIT_MAX);
    }
}

/// Every rank but 0: run the units rank 0 hands out, on `threads` worker threads (None:
/// RAYON_NUM_THREADS or every core), until it says stop.
pub fn follow(ranks: &Ranks, threads: Option<usize>) -> Result<()> {
    let bytes = broadcast(&ranks.world, None);
    if bytes.is_empty() {
        return Ok(());
    }
    let setup: Setup = serde_json::from_slice(&bytes).context("the sweep from rank 0")?;
    let grid = super::load_grid(&setup.text, &setup.origin)?;
    let pool = exec::thread_pool(threads)?;
    let leader = ranks.world.process_at_rank(0);
    let (mut planned, mut waited_s) = (0, 0.0);
    loop {
        let ask = Ask {
            threads: pool.current_num_threads(),
            planned,
            waited_s,
        };
        leader.send_with_tag(&serde_json::to_vec(&ask)?[..], TAG_ASK);
        let asked = Instant::now();
        let bytes = wait_for(&leader, TAG_UNIT);
        waited_s = asked.elapsed().as_secs_f64();
        let unit: Vec<usize> = serde_json::from_slice(&bytes).context("a unit from rank 0")?;
        if unit.is_empty() {
            return Ok(());
        }
        let (tx, rx) = crossbeam_channel::unbounded::<Outcome>();
        planned = std::thread::scope(|s| -> Result<usize> {
            let worker = s.spawn(|| {
                let tx = tx;
                pool.install(|| {
                    exec::run_unit(&grid, &unit, &|o| {
                        tx.send(o)
                            .map_err(|_| anyhow!("the rank's sender stopped listening"))
                    })
                })
            });
            // MPI from this (the main) thread only, as each outcome comes.
            for o in rx {
                leader.send_with_tag(&serde_json::to_vec(&o)?[..], TAG_OUTCOME);
            }
            worker
                .join()
                .map_err(|_| anyhow!("a worker thread panicked"))?
        })?;
    }
}
