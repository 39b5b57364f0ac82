//! Independent derivation jobs on all cores, results in job order.
//!
//! The results do not depend on the number of threads: each job is computed
//! by one thread alone and placed by its index, so the derivation stays
//! deterministic. Progress is reported from the calling thread as jobs finish.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

/// The worker threads a derivation uses: the machine's available parallelism.
pub(crate) fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `job(0..jobs)` on up to `workers` threads, in the order `order` gives
/// (largest jobs first balances the load); `progress(done, jobs)` after each.
pub(crate) fn map<T: Send>(
    jobs: usize,
    order: &[usize],
    workers: usize,
    job: impl Fn(usize) -> T + Sync,
    mut progress: impl FnMut(usize, usize),
) -> Vec<T> {
    debug_assert_eq!(order.len(), jobs);
    let mut out: Vec<Option<T>> = (0..jobs).map(|_| None).collect();
    let workers = workers.clamp(1, jobs.max(1));
    if workers == 1 {
        for (done, &k) in order.iter().enumerate() {
            out[k] = Some(job(k));
            progress(done + 1, jobs);
        }
    } else {
        let next = AtomicUsize::new(0);
        let (send, receive) = mpsc::channel();
        std::thread::scope(|scope| {
            for _ in 0..workers {
                let send = send.clone();
                let (next, job) = (&next, &job);
                scope.spawn(move || loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&k) = order.get(i) else { break };
                    if send.send((k, job(k))).is_err() {
                        break;
                    }
                });
            }
            drop(send);
            for (done, (k, value)) in receive.iter().enumerate() {
                out[k] = Some(value);
                progress(done + 1, jobs);
            }
        });
    }
    out.into_iter().map(|v| v.expect("every job ran")).collect()
}

#[cfg(test)]
mod tests {
    use super::map;

    #[test]
    fn results_are_in_job_order_whatever_the_threads() {
        let order: Vec<usize> = (0..37).rev().collect();
        let serial = map(37, &order, 1, |k| k * k, |_, _| {});
        for workers in [2, 3, 8] {
            let mut ticks = Vec::new();
            let parallel = map(37, &order, workers, |k| k * k, |d, t| ticks.push((d, t)));
            assert_eq!(parallel, serial);
            assert_eq!(ticks, (1..=37).map(|d| (d, 37)).collect::<Vec<_>>());
        }
        assert_eq!(serial, (0..37).map(|k| k * k).collect::<Vec<_>>());
    }

    #[test]
    fn no_jobs_is_no_results() {
        let empty: Vec<usize> = map(0, &[], 4, |k| k, |_, _| {});
        assert!(empty.is_empty());
    }
}
