//! Items `0..total` shared out to worker threads through one counter (the
//! PNG frames of an export, the takes of `synth DIR`): a thread takes the
//! next item when it is free, so uneven items still keep every core busy.

use std::sync::atomic::{AtomicUsize, Ordering};

/// A worker thread panicked (a bug): the run is reported as failed rather
/// than taking the process down.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("a {what} thread panicked")]
pub struct WorkerPanicked {
    /// What the threads were doing (`render`, `synthesis`).
    pub what: String,
}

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
/// remaining items. Returns the first thread's error, or
/// [`WorkerPanicked`] naming `what`.
pub fn run<S, E>(
    total: usize,
    threads: usize,
    what: &str,
    init: impl Fn() -> Result<S, E> + Sync,
    work: impl Fn(&mut S, usize) -> Result<(), E> + Sync,
) -> Result<(), E>
where
    E: From<WorkerPanicked> + Send,
{
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| -> Result<(), E> {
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
        let mut first = Ok(());
        for w in workers {
            let r = w.join().unwrap_or_else(|_| {
                Err(WorkerPanicked {
                    what: what.to_owned(),
                }
                .into())
            });
            if first.is_ok() {
                first = r;
            }
        }
        first
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[derive(Debug, PartialEq)]
    enum TestError {
        Item(usize),
        Panicked(String),
    }

    impl From<WorkerPanicked> for TestError {
        fn from(p: WorkerPanicked) -> Self {
            Self::Panicked(p.what)
        }
    }

    #[test]
    fn every_item_is_done_once_and_errors_come_back() {
        let seen = Mutex::new(vec![0u32; 100]);
        run(
            100,
            3,
            "test",
            || Ok::<_, TestError>(()),
            |_, i| {
                seen.lock().expect("lock")[i] += 1;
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
                if i == 7 {
                    Err(TestError::Item(i))
                } else {
                    Ok(())
                }
            },
        )
        .expect_err("an item fails");
        assert_eq!(e, TestError::Item(7));
        assert_eq!(threads_for(3, None).clamp(1, 3), threads_for(3, None));
        assert_eq!(threads_for(10, Some(4)), 4);
        assert_eq!(threads_for(2, Some(4)), 2);
        assert_eq!(threads_for(0, None), 1);
    }

    #[test]
    fn a_panicking_worker_is_an_error_naming_the_work() {
        let e = run(
            4,
            2,
            "render",
            || Ok::<_, TestError>(()),
            |_, i| {
                assert!(i != 2, "item 2 is a bug");
                Ok(())
            },
        )
        .expect_err("a worker panicked");
        assert_eq!(e, TestError::Panicked("render".into()));
        assert_eq!(
            WorkerPanicked {
                what: "render".into()
            }
            .to_string(),
            "a render thread panicked"
        );
    }
}
