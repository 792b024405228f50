//! Studies across the ranks of an MPI job (cargo feature `mpi`): `mpirun -n N btcs optimise …`.
//!
//! Every rank runs the same command and builds the same problem from the same files; only
//! rank 0 (the *master*) asks, tells, checkpoints and writes. The master hands designs out one
//! at a time to whichever evaluation slot is free — its own threads' and those of the other
//! ranks (the *workers*), each announcing how many threads it evaluates on — so that passages
//! of different cost keep every core busy. The outcomes are put back in the designs' order, so
//! the study is byte-identical to a threaded run for any number of ranks.
//!
//! What is shared out is general: item k has an input of numbers (a design; a sweep's case or
//! a Monte Carlo realisation as its number) and a result of bytes (JSON, whose numbers
//! round-trip exactly and whose NaNs and infinities are spelled out), computed by the same
//! closure on every rank ([`Master::map`], [`Worker::serve`]); [`MasterEvaluator`] is the
//! optimiser's [`Evaluator`] on top of it.
//!
//! Messages (rank 0 ↔ worker): a worker's slot count (`READY`, one `u64`); an input (`DESIGN`,
//! `f64`s: the item's index in the batch, then its numbers — exact, an index is far below
//! 2⁵³); a result (`OUTCOME`, bytes: the index as 8 little-endian bytes, then the result);
//! `STOP` (empty) when the master is done. All MPI calls of a rank come from one thread at a time
//! (`MPI_THREAD_SERIALIZED`); evaluations run on the rank's rayon pool and hand their outcomes
//! to that thread through a channel.

use std::cell::RefCell;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use btcs::opt::evaluator::{Done, Evaluator, Outcome};
use btcs::opt::{Evaluation, EvaluationError, Problem};
use mpi::Threading;
use mpi::environment::Universe;
use mpi::point_to_point::MatchedReceiveVec;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

const READY: i32 = 1;
const DESIGN: i32 = 2;
const OUTCOME: i32 = 3;
const STOP: i32 = 4;
const PANIC: i32 = 5;

/// How long a rank with nothing to do waits before looking again: short beside a passage
/// (seconds), long enough not to keep a core busy.
const POLL: Duration = Duration::from_millis(1);

/// This process's part in the job.
pub enum Role {
    /// Not under MPI, or the only rank: evaluate on threads.
    Alone,
    /// Rank 0 of several.
    Master(Master),
    /// Any other rank.
    Worker(Worker),
}

/// Starts MPI and says what this rank does. MPI is finalised when the returned role (holding
/// the universe) is dropped.
pub fn start() -> Result<Role, String> {
    let (universe, provided) =
        mpi::initialize_with_threading(Threading::Serialized).ok_or("MPI was already initialised")?;
    if provided < Threading::Serialized {
        return Err(format!("the MPI library provides threading level {provided:?}; btcs needs Serialized"));
    }
    let world = universe.world();
    if world.size() == 1 {
        return Ok(Role::Alone);
    }
    let rank = world.rank();
    let link = Link { world, _universe: universe };
    Ok(if rank == 0 {
        Role::Master(Master { link, slots: None, items: 0, messaging: Duration::ZERO })
    } else {
        Role::Worker(Worker { link })
    })
}

struct Link {
    world: SimpleCommunicator,
    // Declared after `world`, so dropped after it: MPI_Finalize comes last.
    _universe: Universe,
}

/// Rank 0: an [`Evaluator`] over every rank's slots. Dropping it releases the workers.
pub struct Master {
    link: Link,
    /// Evaluation slots of each rank (index = rank), read from the workers' `READY` messages
    /// at the first batch.
    slots: Option<Vec<usize>>,
    /// Items shared out, and the time this thread spent handing them out and taking their
    /// results in (its overhead; `BTCS_MPI_STATS=1` prints it at the end).
    items: usize,
    messaging: Duration,
}

impl Master {
    /// The ranks of the job.
    pub fn ranks(&self) -> usize {
        self.link.world.size() as usize
    }

    fn slots(&mut self) -> Vec<usize> {
        if let Some(s) = &self.slots {
            return s.clone();
        }
        let mut slots = vec![rayon::current_num_threads(); self.ranks()];
        for (r, s) in slots.iter_mut().enumerate().skip(1) {
            let (n, _) = self.link.world.process_at_rank(r as i32).receive_with_tag::<u64>(READY);
            *s = n.max(1) as usize;
        }
        self.slots = Some(slots.clone());
        slots
    }
}

impl Drop for Master {
    fn drop(&mut self) {
        if std::env::var_os("BTCS_MPI_STATS").is_some() && self.items > 0 {
            eprintln!(
                "btcs: MPI master: {} items on {} ranks, {:.1} ms handing out and taking in ({:.1} µs per item)",
                self.items,
                self.ranks(),
                self.messaging.as_secs_f64() * 1e3,
                self.messaging.as_secs_f64() * 1e6 / self.items as f64
            );
        }
        // Also on an error or a panic of the study: the workers must not wait for ever.
        for r in 1..self.link.world.size() {
            self.link.world.process_at_rank(r).send_with_tag(&[0u8; 0][..], STOP);
        }
    }
}

/// Computes an item's result as bytes from its input (the same closure on every rank).
pub type Task<'a> = &'a (dyn Fn(&[f64]) -> Vec<u8> + Sync);

impl Master {
    /// The result of `task` for every input, in the inputs' order, computed on every rank's
    /// slots as they come free; `done(k, n)` as each completes.
    pub fn map(&mut self, inputs: &[Vec<f64>], task: Task, done: Done) -> Vec<Vec<u8>> {
        let mut free = self.slots();
        let mut messaging = Duration::ZERO;
        let mut results: Vec<Option<Vec<u8>>> = vec![None; inputs.len()];
        let (mut next, mut finished) = (0usize, 0usize);
        let (tx, rx) = mpsc::channel::<(usize, Computed)>();
        let world = &self.link.world;
        // Which rank computes which item, so that a job stopped mid-batch (a rank died and
        // mpirun is terminating the others, or the job was cancelled) says what was lost.
        let mut assigned: Vec<(i32, usize)> = Vec::new();
        let terminated = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let hook = signal_hook::flag::register(signal_hook::consts::SIGTERM, terminated.clone()).ok();
        rayon::in_place_scope(|scope| {
            while finished < inputs.len() {
                if terminated.load(std::sync::atomic::Ordering::Relaxed) {
                    stopped_mid_batch(world, &assigned, inputs);
                }
                let mut busy = false;
                // Hand out items while a slot is free: the master's own first, then the
                // workers' in rank order.
                let clock = Instant::now();
                while next < inputs.len() {
                    let Some(r) = (0..free.len()).find(|&r| free[r] > 0) else { break };
                    free[r] -= 1;
                    assigned.push((r as i32, next));
                    if r == 0 {
                        let (tx, input, index) = (tx.clone(), &inputs[next], next);
                        scope.spawn(move |_| {
                            let _ = tx.send((index, compute(task, input)));
                        });
                    } else {
                        let mut msg = Vec::with_capacity(inputs[next].len() + 1);
                        msg.push(next as f64);
                        msg.extend_from_slice(&inputs[next]);
                        world.process_at_rank(r as i32).send_with_tag(&msg[..], DESIGN);
                    }
                    next += 1;
                }
                while let Ok((i, computed)) = rx.try_recv() {
                    let bytes = computed.unwrap_or_else(|panic| stop_job(world, 0, &inputs[i], &panic));
                    assigned.retain(|&(_, k)| k != i);
                    results[i] = Some(bytes);
                    free[0] += 1;
                    finished += 1;
                    done(finished, inputs.len());
                    busy = true;
                }
                if let Some(probed) = world
                    .any_process()
                    .immediate_matched_probe_with_tag(OUTCOME)
                    .or_else(|| world.any_process().immediate_matched_probe_with_tag(PANIC))
                {
                    let (bytes, status) = probed.matched_receive_vec::<u8>();
                    let rank = status.source_rank();
                    free[rank as usize] += 1;
                    busy = true;
                    let index = bytes.get(..8).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes);
                    match index.map(|i| i as usize).filter(|&i| i < results.len() && results[i].is_none()) {
                        Some(i) if status.tag() == PANIC => {
                            stop_job(world, rank, &inputs[i], &String::from_utf8_lossy(&bytes[8..]));
                        }
                        Some(i) => {
                            assigned.retain(|&(_, k)| k != i);
                            results[i] = Some(bytes[8..].to_vec());
                            finished += 1;
                            done(finished, inputs.len());
                        }
                        // A garbled message: nothing past it can be trusted.
                        None => {
                            eprintln!(
                                "btcs: rank {rank} sent a result that cannot be read; stopping the job"
                            );
                            world.abort(3);
                        }
                    }
                }
                messaging += clock.elapsed();
                if !busy {
                    std::thread::sleep(POLL);
                }
            }
        });
        // Between batches nothing is lost: SIGTERM ends the process as it would without btcs.
        if let Some(id) = hook {
            signal_hook::low_level::unregister(id);
        }
        self.items += inputs.len();
        self.messaging += messaging;
        results.into_iter().map(Option::unwrap_or_default).collect()
    }
}

/// An item's result, or the message of the panic that cut its computation short.
type Computed = Result<Vec<u8>, String>;

/// Runs `task` on `input`, catching a panic (a bug, never a failed evaluation — those are
/// results): a panicking thread must not leave its rank waiting for ever.
fn compute(task: Task, input: &[f64]) -> Computed {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| task(input))).map_err(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic".into())
    })
}

/// Stops the whole job after a panic on `rank` while computing `input`, naming both: the
/// checkpoint of the last completed generation is intact for `--resume`.
fn stop_job(world: &SimpleCommunicator, rank: i32, input: &[f64], panic: &str) -> ! {
    eprintln!("btcs: rank {rank} failed while computing the item {input:?}: {panic}; stopping the job");
    world.abort(4)
}

/// Stops the job after a SIGTERM that came mid-batch — `mpirun` terminating the ranks because
/// one died, or the job cancelled — naming the items each rank was computing: their results
/// are lost, the checkpoint of the last completed round is intact for `--resume`.
fn stopped_mid_batch(world: &SimpleCommunicator, assigned: &[(i32, usize)], inputs: &[Vec<f64>]) -> ! {
    let lost: Vec<String> =
        assigned.iter().map(|&(r, k)| format!("rank {r}: item {k} {:?}", inputs[k])).collect();
    eprintln!(
        "btcs: the job was terminated (a rank died, or it was cancelled) while {} were being computed; \
         the last checkpoint is intact: continue with --resume",
        lost.join("; ")
    );
    world.abort(143)
}

/// The master as the optimiser's [`Evaluator`] (whose methods take `&self`; the slot table
/// read at the first batch needs `&mut`).
pub struct MasterEvaluator<'a>(pub &'a RefCell<Master>);

impl Evaluator for MasterEvaluator<'_> {
    fn evaluate(&self, problem: &dyn Problem, designs: &[Vec<f64>], done: Done) -> Vec<Outcome> {
        let task = |design: &[f64]| encode_outcome(&problem.evaluate(design));
        let bytes = self.0.borrow_mut().map(designs, &task, done);
        bytes.iter().map(|b| decode_outcome(b)).collect()
    }
    fn slots(&self) -> usize {
        self.0.borrow_mut().slots().iter().sum()
    }
}

/// The bytes a rank sends for an evaluation's outcome.
pub fn encode_outcome(outcome: &Outcome) -> Vec<u8> {
    let plain: Result<&Evaluation, &String> = outcome.as_ref().map_err(|e| &e.0);
    // An evaluation is numbers and short strings: it serialises.
    serde_json::to_vec(&plain).unwrap_or_default()
}

/// The outcome in bytes from [`encode_outcome`]; bytes that cannot be read give a failed
/// evaluation that says so, not a panic.
pub fn decode_outcome(bytes: &[u8]) -> Outcome {
    serde_json::from_slice::<Result<Evaluation, String>>(bytes)
        .map_err(|e| EvaluationError(format!("an outcome from another rank cannot be read: {e}")))
        .and_then(|r| r.map_err(EvaluationError))
}

/// Sends item `index`'s result to the master: its bytes, or a panic's message, which makes
/// the master stop the job naming this rank and the item.
fn send_result(master: &mpi::topology::Process<'_>, index: usize, computed: Computed) {
    let mut msg = (index as u64).to_le_bytes().to_vec();
    let tag = if computed.is_ok() { OUTCOME } else { PANIC };
    msg.extend(computed.unwrap_or_else(String::into_bytes));
    master.send_with_tag(&msg[..], tag);
}

/// Any rank but 0: computes the items it is sent until the master says stop.
pub struct Worker {
    link: Link,
}

impl Worker {
    /// Serves evaluations of `problem` (the same problem the master studies, built from the
    /// same files) until the master stops.
    pub fn serve_problem(&self, problem: &dyn Problem) {
        self.serve(&|design: &[f64]| encode_outcome(&problem.evaluate(design)));
    }

    /// Computes `task` (the same closure as the master's) for the items it is sent, on this
    /// rank's rayon pool, until the master stops.
    pub fn serve(&self, task: Task) {
        let world = &self.link.world;
        let master = world.process_at_rank(0);
        let slots = rayon::current_num_threads();
        master.send_with_tag(&(slots as u64), READY);
        let (tx, rx) = mpsc::channel::<(usize, Computed)>();
        rayon::in_place_scope(|scope| {
            let (mut stopping, mut in_flight) = (false, 0usize);
            loop {
                let mut busy = false;
                while let Ok((i, computed)) = rx.try_recv() {
                    send_result(&master, i, computed);
                    in_flight -= 1;
                    busy = true;
                }
                if stopping && in_flight == 0 {
                    break;
                }
                // Every slot busy: the master sends nothing more until one is free, so wait
                // for a result without polling (no wake-ups taken from the evaluations, and
                // the result leaves at once).
                if !stopping
                    && in_flight >= slots
                    && let Ok((i, computed)) = rx.recv()
                {
                    send_result(&master, i, computed);
                    in_flight -= 1;
                    continue;
                }
                if !stopping && let Some(probed) = master.immediate_matched_probe() {
                    busy = true;
                    if probed.1.tag() == DESIGN {
                        let (v, _) = probed.matched_receive_vec::<f64>();
                        let tx = tx.clone();
                        in_flight += 1;
                        scope.spawn(move |_| {
                            let index = v.first().map_or(usize::MAX, |&i| i as usize);
                            let _ = tx.send((index, compute(task, v.get(1..).unwrap_or(&[]))));
                        });
                    } else {
                        let _ = probed.matched_receive_vec::<u8>();
                        stopping = true;
                    }
                }
                if !busy {
                    std::thread::sleep(POLL);
                }
            }
        });
    }

    /// Waits for the master's stop without computing anything (a command with nothing to
    /// share out: rank 0 does all of it).
    pub fn idle(&self) {
        let _ = self.link.world.process_at_rank(0).receive_vec_with_tag::<u8>(STOP);
    }
}
