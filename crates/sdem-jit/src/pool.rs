//! The process's worker threads for batches.
//!
//! Starting a thread and joining it costs about 40–70 µs on the development machine,
//! a quarter of a thousand-state batch of the 7-joint arm's mass matrix. The
//! workers are started once, on the first batch that wants them (one fewer than
//! the machine's parallelism: the calling thread works too), and then wait for
//! work.
//!
//! A caller hands a closure to some workers and runs it itself; when its own run
//! is over it withdraws what no worker has taken yet and waits for the runs that
//! started, so the closure (and what it borrows) outlives every run. Callers on
//! several threads share the workers; each makes progress on its own closure
//! whatever the workers do. A process forked from one with workers runs its
//! batches on the calling thread alone.

use std::any::Any;
use std::collections::VecDeque;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, OnceLock, PoisonError};

use crate::batch::parallelism;

/// The workers' queue and its signal.
struct Pool {
    queue: Mutex<VecDeque<Entry>>,
    /// Signals an entry in the queue.
    posted: Condvar,
    workers: usize,
    /// The process that started the workers: a child made by `fork()` has none
    /// of them, and its copy of the queue's lock may be held.
    process: u32,
}

/// One run of a caller's closure, for one worker to take.
struct Entry {
    /// The caller's closure, its lifetime erased: valid until the caller has seen
    /// [`Latch`]'s count of running workers at zero with none of its entries left
    /// in the queue (see [`on_workers`]).
    work: *const (dyn Fn() + Sync + 'static),
    latch: Arc<Latch>,
}

// SAFETY: the closure is `Sync`, so running it on another thread is allowed; the
// pointer is dereferenced only while the caller waits for the run (see `Entry`).
unsafe impl Send for Entry {}

/// What a caller waits on: its runs in progress and the first worker's panic.
#[derive(Default)]
struct Latch {
    state: Mutex<Runs>,
    finished: Condvar,
}

#[derive(Default)]
struct Runs {
    running: usize,
    panic: Option<Box<dyn Any + Send>>,
}

/// A lock that a panic elsewhere does not poison for good (no critical section
/// here leaves its data half-changed).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The pool, started on first use.
fn pool() -> &'static Pool {
    static POOL: OnceLock<&'static Pool> = OnceLock::new();
    POOL.get_or_init(|| {
        let pool: &'static Pool = Box::leak(Box::new(Pool {
            queue: Mutex::new(VecDeque::new()),
            posted: Condvar::new(),
            workers: parallelism().saturating_sub(1),
            process: std::process::id(),
        }));
        for k in 0..pool.workers {
            // A worker that cannot be started never takes an entry; its callers
            // withdraw the entry and run the work themselves.
            let _ = std::thread::Builder::new()
                .name(format!("sdem-batch-{k}"))
                .spawn(move || serve(pool));
        }
        pool
    })
}

/// A worker: takes entries and runs them, for the life of the process.
fn serve(pool: &'static Pool) {
    loop {
        let entry = {
            let mut queue = lock(&pool.queue);
            loop {
                if let Some(entry) = queue.pop_front() {
                    // Counted while the queue is locked, so a caller that withdraws
                    // its entries afterwards waits for this run.
                    lock(&entry.latch.state).running += 1;
                    break entry;
                }
                queue = pool
                    .posted
                    .wait(queue)
                    .unwrap_or_else(PoisonError::into_inner);
            }
        };
        // SAFETY: the caller waits until this run is counted finished below.
        let outcome = catch_unwind(AssertUnwindSafe(|| unsafe { (*entry.work)() }));
        let mut runs = lock(&entry.latch.state);
        runs.running -= 1;
        if let Err(panic) = outcome {
            runs.panic.get_or_insert(panic);
        }
        entry.latch.finished.notify_all();
    }
}

/// Runs `work` on the calling thread and on up to `helpers` of the pool's workers
/// at once, and returns when every run has finished; a panic in any run is
/// raised here after that.
pub(crate) fn on_workers(helpers: usize, work: &(dyn Fn() + Sync)) {
    let pool = pool();
    let helpers = helpers.min(pool.workers);
    if helpers == 0 || std::process::id() != pool.process {
        return work();
    }
    // SAFETY: only the lifetime changes; `Withdraw` below keeps the closure in use
    // until no worker can run it any more.
    let erased: *const (dyn Fn() + Sync + 'static) =
        unsafe { std::mem::transmute(work as *const (dyn Fn() + Sync + '_)) };
    let latch = Arc::new(Latch::default());
    {
        let mut queue = lock(&pool.queue);
        for _ in 0..helpers {
            queue.push_back(Entry {
                work: erased,
                latch: Arc::clone(&latch),
            });
        }
    }
    pool.posted.notify_all();
    let withdraw = Withdraw {
        pool,
        latch: &latch,
    };
    work();
    drop(withdraw);
    let panic = lock(&latch.state).panic.take();
    if let Some(panic) = panic {
        resume_unwind(panic);
    }
}

/// Withdraws a caller's entries that no worker has taken and waits for the runs
/// that started, when the caller's own run ends (returning or unwinding).
struct Withdraw<'a> {
    pool: &'a Pool,
    latch: &'a Arc<Latch>,
}

impl Drop for Withdraw<'_> {
    fn drop(&mut self) {
        lock(&self.pool.queue).retain(|e| !Arc::ptr_eq(&e.latch, self.latch));
        let mut runs = lock(&self.latch.state);
        while runs.running > 0 {
            runs = self
                .latch
                .finished
                .wait(runs)
                .unwrap_or_else(PoisonError::into_inner);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_run_ends_before_the_call_returns() {
        for _ in 0..200 {
            let runs = AtomicUsize::new(0);
            let borrowed = vec![1usize; 64];
            on_workers(3, &|| {
                runs.fetch_add(borrowed.iter().sum::<usize>(), Ordering::SeqCst);
            });
            let n = runs.load(Ordering::SeqCst);
            assert!(n >= 64 && n.is_multiple_of(64) && n <= 64 * 4, "{n}");
        }
    }

    #[test]
    fn a_worker_panic_reaches_the_caller_and_the_workers_live_on() {
        if pool().workers == 0 {
            return;
        }
        let caller = std::thread::current().id();
        let started = std::sync::atomic::AtomicBool::new(false);
        let result = catch_unwind(AssertUnwindSafe(|| {
            on_workers(1, &|| {
                if std::thread::current().id() != caller {
                    started.store(true, Ordering::SeqCst);
                    panic!("a worker fails");
                }
                // The caller's run lasts until a worker has taken the other.
                while !started.load(Ordering::SeqCst) {
                    std::thread::yield_now();
                }
            })
        }));
        assert!(result.is_err());
        let runs = AtomicUsize::new(0);
        on_workers(8, &|| {
            runs.fetch_add(1, Ordering::SeqCst);
        });
        assert!(runs.load(Ordering::SeqCst) >= 1);
    }
}
