//! Batches spread over threads.
//!
//! A batch is cut into chunks of consecutive states, several per thread, and
//! each thread takes the next chunk when it has finished one. A thread slowed by
//! other work on the machine then takes fewer chunks instead of holding up the
//! batch, as an equal split into one run per thread would. The threads are the
//! caller's and the process's batch workers, started once ([`crate::pool`]'s).
//! Every state is evaluated by the same code whichever thread takes it, so the
//! result does not depend on the number of threads.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};

/// Operations a thread should get at least, so starting it pays off.
const OPS_PER_THREAD: usize = 1 << 20;

/// Chunks a batch is cut into per thread: enough for an idle thread to take
/// over the work of a slow one, few enough that taking one costs nothing.
const CHUNKS_PER_THREAD: usize = 8;

/// How many threads a batch may use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Threads {
    /// The machine's parallelism, for batches large enough to pay for threads
    /// (about a million operations per thread).
    #[default]
    Auto,
    /// At most this many (at least one).
    Fixed(usize),
}

impl Threads {
    /// The threads a batch of `states` states of `ops` operations each runs on:
    /// at least one, at most one per state.
    ///
    /// ```
    /// use sdem_jit::Threads;
    ///
    /// assert_eq!(Threads::Fixed(4).for_batch(3, 1000), 3);
    /// assert_eq!(Threads::Auto.for_batch(10, 1000), 1);
    /// ```
    pub fn for_batch(self, states: usize, ops: usize) -> usize {
        let wanted = match self {
            Threads::Fixed(t) => t.max(1),
            Threads::Auto => {
                let work = states.saturating_mul(ops.max(1)) / OPS_PER_THREAD;
                parallelism().min(work.max(1))
            }
        };
        wanted.min(states.max(1))
    }
}

/// The machine's parallelism, asked once per process (asking costs tens of
/// microseconds, more than a small batch).
pub(crate) fn parallelism() -> usize {
    static PARALLELISM: OnceLock<usize> = OnceLock::new();
    *PARALLELISM.get_or_init(|| std::thread::available_parallelism().map_or(1, |p| p.get()))
}

/// The element counts of one state in each input and each output array.
#[derive(Clone, Copy, Debug)]
pub struct Layout<'a> {
    /// Per input array.
    pub inputs: &'a [usize],
    /// Per output array.
    pub outputs: &'a [usize],
}

/// Evaluates `states` states stored back to back (state `s` of an array at
/// `s · len`, the lengths in `layout`) on `threads` threads, the caller's among
/// them: `run(first, count, inputs, outputs)` evaluates the chunk of `count`
/// states from state `first`, given the chunk's part of each array (on one
/// thread, the whole batch in one chunk). Returns the first error of a chunk; the
/// chunks no thread has started by then are left unevaluated.
///
/// Every array must hold `states` states of its length (the callers check them
/// with their own error messages); a shorter one panics.
///
/// ```
/// use sdem_jit::batch::{spread, Layout};
///
/// let x: Vec<f64> = (0..1000).map(f64::from).collect();
/// let mut y = vec![0.0; 1000];
/// let layout = Layout { inputs: &[1], outputs: &[1] };
/// spread(1000, 4, layout, &[&x], &mut [&mut y], |_, n, ins, outs| {
///     for (o, i) in outs[0].iter_mut().zip(ins[0]) {
///         *o = 2.0 * i;
///     }
///     assert_eq!(ins[0].len(), n);
///     Ok::<(), ()>(())
/// })
/// .unwrap();
/// assert!(y.iter().zip(&x).all(|(y, x)| *y == 2.0 * x));
/// ```
pub fn spread<T, E, F>(
    states: usize,
    threads: usize,
    layout: Layout<'_>,
    inputs: &[&[T]],
    outputs: &mut [&mut [T]],
    run: F,
) -> Result<(), E>
where
    T: Send + Sync,
    E: Send,
    F: Fn(usize, usize, &[&[T]], &mut [&mut [T]]) -> Result<(), E> + Sync,
{
    let threads = threads.clamp(1, states.max(1));
    if threads == 1 {
        return run(0, states, inputs, outputs);
    }
    // Even: code for two states at a time then leaves no odd state in a chunk
    // but the batch's last.
    let chunk = states
        .div_ceil(threads * CHUNKS_PER_THREAD)
        .next_multiple_of(2);
    let queue = Mutex::new(chunks(states, chunk, layout, inputs, outputs).into_iter());
    let failed = AtomicBool::new(false);
    let error: Mutex<Option<E>> = Mutex::new(None);
    let work = || {
        while !failed.load(Ordering::Relaxed) {
            let next = queue.lock().map_or(None, |mut q| q.next());
            let Some(Chunk {
                first,
                count,
                inputs,
                mut outputs,
            }) = next
            else {
                break;
            };
            if let Err(e) = run(first, count, &inputs, &mut outputs) {
                failed.store(true, Ordering::Relaxed);
                if let Ok(mut slot) = error.lock() {
                    slot.get_or_insert(e);
                }
                break;
            }
        }
    };
    crate::pool::on_workers(threads - 1, &work);
    match error.into_inner().unwrap_or_else(PoisonError::into_inner) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// One chunk of a batch: its states and its part of each array.
struct Chunk<'a, T> {
    /// The chunk's first state in the batch.
    first: usize,
    /// Its number of states.
    count: usize,
    inputs: Vec<&'a [T]>,
    outputs: Vec<&'a mut [T]>,
}

/// The arrays cut into chunks of `chunk` states (the last one shorter).
fn chunks<'a, T>(
    states: usize,
    chunk: usize,
    layout: Layout<'_>,
    inputs: &[&'a [T]],
    outputs: &'a mut [&mut [T]],
) -> Vec<Chunk<'a, T>> {
    let mut ins: Vec<&[T]> = inputs.to_vec();
    let mut outs: Vec<&mut [T]> = outputs.iter_mut().map(|o| &mut **o).collect();
    let mut all = Vec::with_capacity(states.div_ceil(chunk));
    let mut start = 0;
    while start < states {
        let count = chunk.min(states - start);
        let these_ins = ins
            .iter_mut()
            .zip(layout.inputs)
            .map(|(rest, &len)| {
                let (head, tail) = rest.split_at(count * len);
                *rest = tail;
                head
            })
            .collect();
        let these_outs = outs
            .iter_mut()
            .zip(layout.outputs)
            .map(|(rest, &len)| {
                let (head, tail) = std::mem::take(rest).split_at_mut(count * len);
                *rest = tail;
                head
            })
            .collect();
        all.push(Chunk {
            first: start,
            count,
            inputs: these_ins,
            outputs: these_outs,
        });
        start += count;
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each state's outputs from its inputs: out0 = a + b (two elements per
    /// state), out1 = the state's sum of a (one element per state).
    fn evaluate(
        first: usize,
        n: usize,
        ins: &[&[f64]],
        outs: &mut [&mut [f64]],
    ) -> Result<(), String> {
        assert_eq!(ins[0].first().copied(), (n > 0).then_some(first as f64));
        assert_eq!((ins[0].len(), ins[1].len()), (2 * n, 3 * n));
        for s in 0..n {
            let (a, b) = (&ins[0][2 * s..2 * s + 2], &ins[1][3 * s..3 * s + 3]);
            outs[0][2 * s] = a[0] + b[0];
            outs[0][2 * s + 1] = a[1] + b[2];
            outs[1][s] = a[0] + a[1];
        }
        Ok(())
    }

    fn run(states: usize, threads: usize) -> (Vec<f64>, Vec<f64>) {
        let a: Vec<f64> = (0..2 * states).map(|i| i as f64 * 0.5).collect();
        let b: Vec<f64> = (0..3 * states).map(|i| (i as f64).sqrt()).collect();
        let (mut o0, mut o1) = (vec![f64::NAN; 2 * states], vec![f64::NAN; states]);
        let layout = Layout {
            inputs: &[2, 3],
            outputs: &[2, 1],
        };
        spread(
            states,
            threads,
            layout,
            &[&a, &b],
            &mut [&mut o0, &mut o1],
            evaluate,
        )
        .unwrap();
        (o0, o1)
    }

    #[test]
    fn every_state_is_evaluated_once_whatever_the_thread_count() {
        for states in [0, 1, 7, 100, 1001] {
            let one = run(states, 1);
            assert!(one.0.iter().chain(&one.1).all(|v| v.is_finite()));
            for threads in [2, 3, 8, 2000] {
                assert_eq!(
                    run(states, threads),
                    one,
                    "{states} states, {threads} threads"
                );
            }
        }
    }

    #[test]
    fn the_first_error_is_returned_and_stops_the_batch() {
        let x = vec![0.0; 1000];
        let mut y = vec![0.0; 1000];
        let calls = Mutex::new(0usize);
        let layout = Layout {
            inputs: &[1],
            outputs: &[1],
        };
        let result = spread(1000, 4, layout, &[&x], &mut [&mut y], |_, _, _, _| {
            *calls.lock().unwrap() += 1;
            Err("no")
        });
        assert_eq!(result, Err("no"));
        // 32 chunks; each of the 4 threads stops after its first failure.
        assert!(*calls.lock().unwrap() <= 4);
    }

    #[test]
    fn auto_threads_need_enough_work() {
        assert_eq!(Threads::Auto.for_batch(1, 1 << 30), 1);
        assert_eq!(Threads::Auto.for_batch(0, 100), 1);
        assert_eq!(Threads::Fixed(0).for_batch(10, 1), 1);
        let many = Threads::Auto.for_batch(1 << 20, 1 << 20);
        assert_eq!(many, parallelism());
    }
}
