//! ufbx's thread pool, on std threads. ufbx inflates a binary FBX's
//! compressed arrays (a million-vertex mesh's positions, normals, UVs,
//! weights: most of its load time) as tasks that a caller's pool may run
//! while it goes on parsing; without one it inflates them in turn on the
//! calling thread. ufbx takes the pool as C callbacks, hence the one
//! `unsafe` module of the workspace (each block says why it holds).
//!
//! [`load_memory`] is `ufbx::load_memory` with a pool that lives through
//! the call (and no longer: the pool is never handed out). ufbx calls
//! `run` with a group (one of `UFBX_THREAD_GROUP_COUNT`) and a range of
//! task indices, and later `wait` for that group: `run` starts up to
//! [`FbxThreads::threads`] threads that take the range's indices in turn;
//! `wait` joins them. Every callback is made during the load, and `free`
//! (made before it returns) joins whatever is left, so no thread outlives
//! it.
#![allow(unsafe_code)]

use std::ffi::c_void;
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, Ordering};
use std::thread::JoinHandle;

/// ufbx's task groups (`UFBX_THREAD_GROUP_COUNT` in `ufbx.h`); a group
/// past them is folded onto one (it is only a key for `wait`).
const GROUPS: usize = 4;

/// `ufbx::load_memory` of `bytes` with `opts`, the compressed arrays
/// inflated on up to `threads` threads (on the calling one alone for 1).
pub(crate) fn load_memory(
    bytes: &[u8],
    mut opts: ufbx::LoadOpts<'_>,
    threads: usize,
) -> Result<ufbx::SceneRoot, Box<ufbx::Error>> {
    if threads <= 1 {
        return ufbx::load_memory(bytes, opts).map_err(Box::new);
    }
    let pool = Box::new(FbxThreads {
        threads,
        running: Mutex::new(Default::default()),
    });
    opts.thread_opts = pool.opts();
    let scene = ufbx::load_memory(bytes, opts);
    // Only now: ufbx has made its last callback.
    drop(pool);
    scene.map_err(Box::new)
}

/// A thread pool for one FBX load ([`load_memory`]).
struct FbxThreads {
    threads: usize,
    /// The threads running each group's tasks.
    running: Mutex<[Vec<JoinHandle<()>>; GROUPS]>,
}

impl FbxThreads {
    /// The thread options that hand ufbx's tasks to this pool, for a load
    /// that this outlives (boxed, it does not move: [`load_memory`]).
    fn opts(&self) -> ufbx::ThreadOpts {
        let raw = ufbx::RawThreadPool {
            init_fn: None,
            run_fn: Some(run),
            wait_fn: Some(wait),
            free_fn: Some(free),
            user: std::ptr::from_ref(self).cast_mut().cast::<c_void>(),
        };
        ufbx::ThreadOpts {
            // SAFETY: `user` points to this pool, which `load_memory` keeps
            // alive through the load (boxed: it does not move), and the
            // callbacks only read it (`running` is behind a mutex).
            pool: ufbx::ThreadPool::Raw(unsafe { ufbx::Unsafe::new(raw) }),
            ..Default::default()
        }
    }

    fn group(&self, group: u32) -> usize {
        group as usize % GROUPS
    }

    fn join(&self, group: Option<usize>) {
        let handles: Vec<JoinHandle<()>> = {
            let mut running = self.running.lock().unwrap_or_else(|e| e.into_inner());
            match group {
                Some(g) => std::mem::take(&mut running[g]),
                None => running.iter_mut().flat_map(std::mem::take).collect(),
            }
        };
        for h in handles {
            // A task that panicked has already aborted (the panic would
            // cross ufbx's C frames); nothing to report here.
            let _ = h.join();
        }
    }
}

impl Drop for FbxThreads {
    /// ufbx has joined every thread by `free`; this is a guard should a
    /// load end without it.
    fn drop(&mut self) {
        self.join(None);
    }
}

/// Runs ufbx's task `index` (ufbx's own function; `ctx` is the context
/// ufbx passed to `run`).
fn run_task(ctx: ufbx::ThreadPoolContext, index: u32) {
    // SAFETY: `ctx` is the context ufbx gave `run` for these indices, and
    // it stays valid until ufbx has waited for them (`wait` or `free`,
    // which join this thread first).
    unsafe { ufbx::thread_pool_run_task(ctx, index) }
}

/// The pool behind ufbx's `user` pointer.
///
/// # Safety
/// `user` must be the pointer [`FbxThreads::opts`] made, its pool alive.
unsafe fn pool<'a>(user: *mut c_void) -> &'a FbxThreads {
    // SAFETY: as the caller promises.
    unsafe { &*user.cast::<FbxThreads>() }
}

/// ufbx's `run_fn`: tasks `start..start + count` of `group`, on threads.
unsafe extern "C" fn run(
    user: *mut c_void,
    ctx: ufbx::ThreadPoolContext,
    group: u32,
    start: u32,
    count: u32,
) {
    // SAFETY: ufbx passes back the `user` of `opts`, during the load.
    let pool = unsafe { pool(user) };
    let end = start.saturating_add(count);
    let next = Arc::new(AtomicU32::new(start));
    let work = move || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= end {
                break;
            }
            run_task(ctx, i);
        }
    };
    let threads = pool.threads.min(count as usize);
    let mut started = Vec::with_capacity(threads);
    for _ in 0..threads {
        let work = work.clone();
        match std::thread::Builder::new()
            .name("fbx-inflate".into())
            .spawn(work)
        {
            Ok(h) => started.push(h),
            // No thread to be had: the tasks left run here, in turn.
            Err(_) => break,
        }
    }
    if started.is_empty() {
        work();
        return;
    }
    let g = pool.group(group);
    pool.running.lock().unwrap_or_else(|e| e.into_inner())[g].extend(started);
}

/// ufbx's `wait_fn`: the tasks of `group` finished.
unsafe extern "C" fn wait(user: *mut c_void, _ctx: ufbx::ThreadPoolContext, group: u32, _max: u32) {
    // SAFETY: ufbx passes back the `user` of `opts`, during the load.
    let pool = unsafe { pool(user) };
    pool.join(Some(pool.group(group)));
}

/// ufbx's `free_fn`: every task finished.
unsafe extern "C" fn free(user: *mut c_void, _ctx: ufbx::ThreadPoolContext) {
    // SAFETY: ufbx passes back the `user` of `opts`, during the load.
    let pool = unsafe { pool(user) };
    pool.join(None);
}
