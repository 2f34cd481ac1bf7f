//! The batch's fork-join pool: `threads - 1` parked worker threads and the calling
//! thread share one job, split into numbered chunks taken from atomic counters.
//!
//! Why not rayon: a `Batch::step` call is one short parallel loop (about a millisecond for
//! 1024 cars), called in a tight loop (an RL environment steps once per frame). Handing
//! the loop to a rayon pool blocks the caller while the pool's sleeping workers are woken
//! one after another; on the 2-core KVM guest this project is measured on that cost about
//! 0.25 ms per call (docs/performance.md). Here the caller starts on the chunks at once and
//! a worker that wakes late only finds fewer chunks left; the caller never waits for a
//! worker to wake, only for a joined worker to finish the chunk it holds. Workers spin
//! briefly before parking, so back-to-back calls rarely pay a wake-up at all. Nothing is
//! allocated per job.
//!
//! Each thread owns a contiguous segment of the chunks and takes from its front first,
//! then from the back of the others' segments: the same rows go to the same core call
//! after call, so a vehicle's state stays in that core's cache (with one shared counter,
//! rows moved between cores at random, and at one step per call the cache misses cost
//! about as much as the step). Stealing from the back keeps the rows that change hands
//! the same ones from call to call, where taking the owner's next chunk scattered them
//! through its segment.
//!
//! Protocol (one `AtomicU64`, `state`): bits 0-31 count the workers inside the current
//! job, bit 32 says the job is open to joiners, bits 33-63 are the job's epoch. The caller
//! writes the job, opens a new epoch, takes chunks itself, closes the epoch once no chunk
//! is left, then waits for the joined count to reach zero. A worker joins only by a
//! compare-and-swap on an open epoch, so after the close nobody can start on the job,
//! and after the count reaches zero nobody is still on it: only then does `run` return
//! and the job's borrowed data go out of scope.

use std::any::Any;
use std::cell::UnsafeCell;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A job: called once for each chunk index in `0..chunks`, from any thread.
type Job<'a> = dyn Fn(usize) + Sync + 'a;

const ACTIVE_MASK: u64 = (1 << 32) - 1;
const OPEN: u64 = 1 << 32;
const EPOCH_SHIFT: u32 = 33;
/// Epochs wrap at 2^31 (equality is all a worker asks of them).
const EPOCH_MASK: u64 = (1 << 31) - 1;

/// How long an idle worker keeps polling for the next job before it parks: long enough
/// to cover the gap between two `step` calls of a tight loop (the Python environment's
/// own work between steps is a few hundred microseconds), short enough not to hold a
/// core when the caller has stopped stepping. Only when the pool has no more threads
/// than the machine has cores: with more, a polling worker would take the core from a
/// thread that has work (1024 cars on 8 threads of 2 cores ran at 0.74x one thread), so
/// such pools park at once.
const SPIN: Duration = Duration::from_micros(500);

fn epoch(state: u64) -> u64 {
    state >> EPOCH_SHIFT
}

/// Chunks `front..back` of one thread's share, packed as `front | back << 32`: its
/// owner takes chunks from the front, and the other threads, once their own are done,
/// from the back, so the chunks that change hands are the same ones call after call.
/// On its own cache lines, so the owners' counters do not share one.
#[repr(align(128))]
struct Segment {
    range: AtomicU64,
}

impl Segment {
    /// Sets the range to `front..back`.
    fn set(&self, front: usize, back: usize) {
        self.range
            .store(front as u64 | (back as u64) << 32, Ordering::Relaxed);
    }

    /// Takes the first chunk left (`owner`) or the last one, if any is left.
    fn take(&self, owner: bool) -> Option<usize> {
        let mut r = self.range.load(Ordering::Relaxed);
        loop {
            let (front, back) = (r & 0xffff_ffff, r >> 32);
            if front >= back {
                return None;
            }
            let (next, chunk) = if owner {
                (r + 1, front)
            } else {
                (r - (1 << 32), back - 1)
            };
            match self
                .range
                .compare_exchange_weak(r, next, Ordering::Relaxed, Ordering::Relaxed)
            {
                Ok(_) => return Some(chunk as usize),
                Err(now) => r = now,
            }
        }
    }
}

struct Shared {
    state: AtomicU64,
    /// One segment of the current job's chunks per thread (the caller's is 0).
    segments: Box<[Segment]>,
    /// The current job, lifetime erased. Written only while no epoch is open and no
    /// worker is joined; read only by a worker that joined the open epoch.
    job: UnsafeCell<Option<*const Job<'static>>>,
    /// A panic caught in a worker during the current job, re-raised by the caller.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    shutdown: AtomicBool,
    /// Workers parked (or about to park) on `wake`.
    sleepers: AtomicUsize,
    /// How long an idle worker polls before parking: `SPIN`, or zero when the pool has
    /// more threads than the machine has cores.
    spin: Duration,
    lock: Mutex<()>,
    wake: Condvar,
}

// SAFETY: `job` is the only non-Sync field; the protocol above orders every write of it
// (caller, no epoch open, no worker joined) before every read (a worker joined to the
// epoch opened after the write, through the Release store / Acquire CAS on `state`), and
// every read before the next write (the caller waits for the joined count to drop to 0,
// which each worker decrements with Release after its last use).
unsafe impl Sync for Shared {}
// SAFETY: the raw pointer in `job` is only dereferenced under the protocol above.
unsafe impl Send for Shared {}

/// A fixed set of worker threads; `run` uses them and the calling thread.
pub(crate) struct Workers {
    shared: Arc<Shared>,
    handles: Vec<JoinHandle<()>>,
    /// Process that spawned the workers. A forked child (Python's multiprocessing on
    /// Linux) has none of them: there `run` works alone and drop joins nothing.
    pid: u32,
}

impl std::fmt::Debug for Workers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Workers({} threads)", self.threads())
    }
}

impl Workers {
    /// `threads` in total, counting the caller of `run`: spawns `threads - 1` workers.
    pub(crate) fn new(threads: usize) -> std::io::Result<Workers> {
        if cfg!(target_family = "wasm") && threads > 1 {
            // No threads (and no process id, which std panics on) in the browser build.
            return Err(std::io::Error::new(
                std::io::ErrorKind::Unsupported,
                "this build (wasm) has no threads: one thread only",
            ));
        }
        let shared = Arc::new(Shared {
            state: AtomicU64::new(0),
            segments: (0..threads.max(1))
                .map(|_| Segment {
                    range: AtomicU64::new(0),
                })
                .collect(),
            job: UnsafeCell::new(None),
            panic: Mutex::new(None),
            shutdown: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            spin: if threads <= std::thread::available_parallelism().map_or(1, |n| n.get()) {
                SPIN
            } else {
                Duration::ZERO
            },
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let mut workers = Workers {
            shared,
            handles: Vec::new(),
            pid: std::process::id(),
        };
        for i in 1..threads.max(1) {
            let shared = workers.shared.clone();
            let handle = std::thread::Builder::new()
                .name(format!("rollcage-batch-{i}"))
                .spawn(move || worker_loop(&shared, i))?;
            // On an error here, `workers` drops and joins the threads spawned so far.
            workers.handles.push(handle);
        }
        Ok(workers)
    }

    /// Threads a `run` uses, the caller included.
    pub(crate) fn threads(&self) -> usize {
        self.handles.len() + 1
    }

    /// Calls `job(i)` exactly once for every `i` in `0..chunks`, spread over the workers
    /// and the calling thread, and returns when every call has returned. A panic in any
    /// call is re-raised here once all threads are off the job.
    pub(crate) fn run(&mut self, chunks: usize, job: &Job<'_>) {
        if self.handles.is_empty() || chunks <= 1 || std::process::id() != self.pid {
            (0..chunks).for_each(job);
            return;
        }
        let s = &*self.shared;
        // A payload left by a worker during a job whose caller itself panicked.
        drop(s.panic.lock().unwrap_or_else(|p| p.into_inner()).take());
        // `&mut self`: no other `run` is in flight, the previous epoch is closed and
        // every worker has left it, so the job slot is free to write.
        // SAFETY: lifetime erasure; the pointer is dropped from use before `run` returns
        // (see the module protocol), so it never outlives `job`'s borrow.
        let erased: *const Job<'static> = unsafe { std::mem::transmute(job as *const Job<'_>) };
        // SAFETY: no reader can exist now (no epoch open, joined count 0).
        unsafe { *s.job.get() = Some(erased) };
        let t = s.segments.len();
        // A segment packs two u32 bounds; a batch has fewer than 2^32 rows, so fewer chunks.
        assert!(chunks <= u32::MAX as usize, "{chunks} chunks");
        for (k, seg) in s.segments.iter().enumerate() {
            seg.set(k * chunks / t, (k + 1) * chunks / t);
        }
        let e = (epoch(s.state.load(Ordering::Relaxed)) + 1) & EPOCH_MASK;
        s.state.store((e << EPOCH_SHIFT) | OPEN, Ordering::SeqCst);
        if s.sleepers.load(Ordering::SeqCst) > 0 {
            let _g = s.lock.lock().unwrap_or_else(|p| p.into_inner());
            s.wake.notify_all();
        }
        // Close and drain even if one of our own calls panics, so no worker is left
        // holding a pointer into this frame.
        struct Drain<'a>(&'a Shared);
        impl Drop for Drain<'_> {
            fn drop(&mut self) {
                let s = self.0;
                s.state.fetch_and(!OPEN, Ordering::AcqRel);
                let mut spins = 0u32;
                while s.state.load(Ordering::Acquire) & ACTIVE_MASK != 0 {
                    spins += 1;
                    if spins < 1 << 12 {
                        std::hint::spin_loop();
                    } else {
                        std::thread::yield_now();
                    }
                }
                // SAFETY: closed and no worker joined: nobody reads the slot.
                unsafe { *s.job.get() = None };
            }
        }
        let drain = Drain(s);
        take_chunks(s, 0, job);
        drop(drain);
        let caught = s.panic.lock().unwrap_or_else(|p| p.into_inner()).take();
        if let Some(payload) = caught {
            resume_unwind(payload);
        }
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        if std::process::id() != self.pid {
            // A forked child: the threads are the parent's; joining one would wait for
            // ever. Their handles are plain data here.
            std::mem::forget(std::mem::take(&mut self.handles));
            return;
        }
        let s = &*self.shared;
        s.shutdown.store(true, Ordering::SeqCst);
        {
            let _g = s.lock.lock().unwrap_or_else(|p| p.into_inner());
            s.wake.notify_all();
        }
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

/// Runs chunks until none is left: segment `me` first, then the others in turn.
fn take_chunks(s: &Shared, me: usize, job: &Job<'_>) {
    let t = s.segments.len();
    for k in 0..t {
        let seg = &s.segments[(me + k) % t];
        while let Some(i) = seg.take(k == 0) {
            job(i);
        }
    }
}

fn worker_loop(s: &Shared, me: usize) {
    let mut seen = 0u64;
    loop {
        // Wait for an epoch newer than `seen`: poll for `SPIN`, then park.
        let started = Instant::now();
        let mut polls = 0u32;
        let state = loop {
            if s.shutdown.load(Ordering::Relaxed) {
                return;
            }
            let st = s.state.load(Ordering::Acquire);
            if epoch(st) != seen {
                break st;
            }
            polls += 1;
            if polls % 64 != 0 || started.elapsed() < s.spin {
                std::hint::spin_loop();
                continue;
            }
            let mut g = s.lock.lock().unwrap_or_else(|p| p.into_inner());
            s.sleepers.fetch_add(1, Ordering::SeqCst);
            while epoch(s.state.load(Ordering::SeqCst)) == seen
                && !s.shutdown.load(Ordering::SeqCst)
            {
                g = s.wake.wait(g).unwrap_or_else(|p| p.into_inner());
            }
            s.sleepers.fetch_sub(1, Ordering::SeqCst);
            drop(g);
            polls = 0;
        };
        // Join the epoch if it is still open; whether or not, it counts as seen.
        let mut st = state;
        let joined = loop {
            seen = epoch(st);
            if st & OPEN == 0 {
                break false;
            }
            match s
                .state
                .compare_exchange_weak(st, st + 1, Ordering::Acquire, Ordering::Acquire)
            {
                Ok(_) => break true,
                Err(now) => st = now,
            }
        };
        if !joined {
            continue;
        }
        // SAFETY: joined to the open epoch, so the caller wrote the job before opening it
        // and will not touch it until this worker leaves (the decrement below).
        let job = unsafe { (*s.job.get()).map(|p| &*p) };
        if let Some(job) = job {
            if let Err(payload) = catch_unwind(AssertUnwindSafe(|| take_chunks(s, me, job))) {
                let mut slot = s.panic.lock().unwrap_or_else(|p| p.into_inner());
                slot.get_or_insert(payload);
                // Stop handing out chunks; the caller re-raises after the drain.
                for seg in s.segments.iter() {
                    seg.set(0, 0);
                }
            }
        }
        s.state.fetch_sub(1, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_chunk_runs_exactly_once_for_any_thread_count() {
        // Smaller under Miri (`cargo +nightly miri test -p rollcage --lib workers`), which
        // checks the protocol's unsafe code for data races and undefined behaviour.
        let (sizes, reps): (&[usize], usize) = if cfg!(miri) {
            (&[0, 1, 2, 3, 7, 20], 3)
        } else {
            (&[0, 1, 2, 3, 7, 64, 1000], 20)
        };
        for threads in 1..=4 {
            let mut w = Workers::new(threads).unwrap();
            assert_eq!(w.threads(), threads);
            for &chunks in sizes {
                for _ in 0..reps {
                    let counts: Vec<AtomicUsize> =
                        (0..chunks).map(|_| AtomicUsize::new(0)).collect();
                    w.run(chunks, &|i| {
                        counts[i].fetch_add(1, Ordering::Relaxed);
                    });
                    assert!(
                        counts.iter().all(|c| c.load(Ordering::Relaxed) == 1),
                        "threads {threads}, chunks {chunks}"
                    );
                }
            }
        }
    }

    #[test]
    fn jobs_keep_running_once_each_across_the_epoch_wrap() {
        let mut w = Workers::new(3).unwrap();
        // The last epoch before the wrap, closed, nobody joined.
        w.shared
            .state
            .store(EPOCH_MASK << EPOCH_SHIFT, Ordering::SeqCst);
        for _ in 0..5 {
            let counts: Vec<AtomicUsize> = (0..300).map(|_| AtomicUsize::new(0)).collect();
            w.run(300, &|i| {
                counts[i].fetch_add(1, Ordering::Relaxed);
            });
            assert!(counts.iter().all(|c| c.load(Ordering::Relaxed) == 1));
        }
        assert!(
            epoch(w.shared.state.load(Ordering::SeqCst)) < 5,
            "the epoch wrapped to 0"
        );
    }

    #[test]
    fn parked_workers_wake_for_a_later_job() {
        let mut w = Workers::new(2).unwrap();
        let total = AtomicUsize::new(0);
        for round in 0..3 {
            // Longer than the polling time, so the worker has parked before the job comes.
            std::thread::sleep(SPIN * 4);
            w.run(100, &|i| {
                total.fetch_add(i, Ordering::Relaxed);
            });
            assert_eq!(total.load(Ordering::Relaxed), (round + 1) * 4950);
        }
    }

    #[test]
    fn a_panic_in_a_chunk_reaches_the_caller_and_the_pool_stays_usable() {
        let mut w = Workers::new(3).unwrap();
        for _ in 0..10 {
            let r = catch_unwind(AssertUnwindSafe(|| {
                w.run(200, &|i| {
                    if i == 150 {
                        panic!("chunk 150");
                    }
                })
            }));
            let msg = r.expect_err("the panic must reach the caller");
            assert_eq!(msg.downcast_ref::<&str>(), Some(&"chunk 150"));
            let n = AtomicUsize::new(0);
            w.run(50, &|_| {
                n.fetch_add(1, Ordering::Relaxed);
            });
            assert_eq!(n.load(Ordering::Relaxed), 50);
        }
    }
}
