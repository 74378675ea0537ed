//! Work shared among the machine's cores, on scoped threads: a character's
//! million vertices converted, read and measured in parts.

use std::ops::Range;

/// The fewest vertices (or other small items) given to one worker: a
/// thread for fewer costs more than it saves.
pub(crate) const MIN_RUN: usize = 16_384;

/// How many threads share the work (the machine's cores, at most 8).
pub(crate) fn workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

/// `work` of each item, in order, on up to `threads` scoped threads (in
/// turn by index); the first error.
pub(crate) fn on_threads<T: Sync, R: Send, E: Send>(
    items: &[T],
    threads: usize,
    work: impl Fn(&T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    if threads <= 1 || items.len() <= 1 {
        return items.iter().map(&work).collect();
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut done: Vec<(usize, Result<R, E>)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads.min(items.len()))
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(item) = items.get(i) else { break };
                        out.push((i, work(item)));
                    }
                    out
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a worker panicked"))
            .collect()
    });
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

/// `work` of each item (each taken by one thread), in order; the first
/// error.
pub(crate) fn on_threads_mut<T: Send, R: Send, E: Send>(
    items: Vec<T>,
    work: impl Fn(T) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    if items.len() <= 1 {
        return items.into_iter().map(&work).collect();
    }
    std::thread::scope(|s| {
        let work = &work;
        let handles: Vec<_> = items
            .into_iter()
            .map(|item| s.spawn(move || work(item)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a worker panicked"))
            .collect()
    })
}

/// How long a run of `n` items is when they are shared among the workers:
/// one run per worker, of at least [`MIN_RUN`].
pub(crate) fn run_len(n: usize) -> usize {
    n.div_ceil(workers()).max(MIN_RUN)
}

/// `0..n` cut into runs of [`run_len`], in order.
pub(crate) fn runs(n: usize) -> Vec<Range<usize>> {
    let run = run_len(n);
    (0..n.div_ceil(run))
        .map(|k| k * run..((k + 1) * run).min(n))
        .collect()
}

/// `work` of each run of `0..n` ([`runs`]), on threads, in order.
pub(crate) fn on_runs<R: Send>(n: usize, work: impl Fn(Range<usize>) -> R + Sync) -> Vec<R> {
    let runs = runs(n);
    match on_threads(&runs, workers(), |r| {
        Ok::<R, std::convert::Infallible>(work(r.clone()))
    }) {
        Ok(done) => done,
        Err(never) => match never {},
    }
}
