//! Items `0..total` shared out to worker threads through one counter (the
//! frames of `render`, the takes of `synth DIR`): a thread takes the next
//! item when it is free, so uneven items still keep every core busy.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Threads to use for `total` items: `jobs`, or one per core, and never
/// more than there are items.
pub fn threads_for(total: usize, jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(total)
        .max(1)
}

/// Runs `work(state, i)` for every item on `threads` threads; each thread
/// first makes its own state with `init` (a model, say, whose runs need
/// `&mut`). A thread stops at its first error; the others go on with the
/// remaining items. Returns the first thread's error, or `what` panicked.
pub fn run<S>(
    total: usize,
    threads: usize,
    what: &str,
    init: impl Fn() -> anyhow::Result<S> + Sync,
    work: impl Fn(&mut S, usize) -> anyhow::Result<()> + Sync,
) -> anyhow::Result<()> {
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| -> anyhow::Result<()> {
                    let mut state = init()?;
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= total {
                            return Ok(());
                        }
                        work(&mut state, i)?;
                    }
                })
            })
            .collect();
        for w in workers {
            w.join()
                .map_err(|_| anyhow::anyhow!("a {what} thread panicked"))??;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn every_item_is_done_once_and_errors_come_back() {
        let seen = Mutex::new(vec![0u32; 100]);
        run(
            100,
            3,
            "test",
            || Ok(()),
            |_, i| {
                seen.lock().map_err(|_| anyhow::anyhow!("poisoned"))?[i] += 1;
                Ok(())
            },
        )
        .expect("run");
        assert!(seen.into_inner().expect("lock").iter().all(|&n| n == 1));
        let e = run(
            10,
            2,
            "test",
            || Ok(()),
            |_, i| {
                anyhow::ensure!(i != 7, "item {i} failed");
                Ok(())
            },
        )
        .expect_err("an item fails");
        assert_eq!(e.to_string(), "item 7 failed");
        assert_eq!(threads_for(3, None).clamp(1, 3), threads_for(3, None));
        assert_eq!(threads_for(10, Some(4)), 4);
        assert_eq!(threads_for(2, Some(4)), 2);
    }
}
