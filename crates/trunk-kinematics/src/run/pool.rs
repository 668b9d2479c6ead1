//! The threads that batches and trajectories use: rayon's global pool (feature `rayon`).
//!
//! Every parallel call of the crate goes through this module. A process forked after the
//! pool started (Linux's default start method of Python's `multiprocessing`, dask or joblib
//! workers) inherits the pool's state but not its threads: work handed to it would wait
//! forever. So the pool is used only in the process that first used it; a forked child runs
//! the same work in order on its calling thread, with the same results (every parallel
//! result of the crate is bit-identical to the sequential one).

#[cfg(feature = "rayon")]
use std::sync::OnceLock;

/// The process that started rayon's pool (through this module).
#[cfg(feature = "rayon")]
static POOL_OWNER: OnceLock<u32> = OnceLock::new();

/// Whether rayon's pool can run work here: the `rayon` feature is on, and this is the process
/// that started the pool (the first call records it), not a child forked after it.
#[inline]
pub fn pool_usable() -> bool {
    #[cfg(feature = "rayon")]
    {
        let pid = std::process::id();
        *POOL_OWNER.get_or_init(|| pid) == pid
    }
    #[cfg(not(feature = "rayon"))]
    {
        false
    }
}

/// The number of threads the parallel batch and trajectory functions use: rayon's current
/// pool (`RAYON_NUM_THREADS`, else one per core); 1 without the `rayon` feature and in a
/// process forked after the pool started.
pub fn threads() -> usize {
    #[cfg(feature = "rayon")]
    if pool_usable() {
        return rayon::current_num_threads();
    }
    1
}

/// `f` of every task, in parallel on rayon's pool where it is usable ([`pool_usable`]), else
/// in order on this thread; an error of some task if any fails (which one may depend on the
/// scheduling: callers report errors found before the work).
pub(crate) fn try_for_each<T: Send, E: Send>(
    tasks: Vec<T>,
    f: impl Fn(T) -> Result<(), E> + Sync + Send,
) -> Result<(), E> {
    #[cfg(feature = "rayon")]
    if pool_usable() {
        use rayon::prelude::*;
        return tasks.into_par_iter().try_for_each(f);
    }
    tasks.into_iter().try_for_each(f)
}

/// `solve()` on this thread while, with the `rayon` feature, a task on rayon's pool runs
/// `prepare` (only from outside the pool, with two or more threads in it: from inside, the
/// task would likely wait for `solve` on this thread's own queue); else `prepare()` after it.
pub(crate) fn alongside<R>(solve: impl FnOnce() -> R, prepare: impl FnOnce() + Send) -> R {
    #[cfg(feature = "rayon")]
    if pool_usable() && rayon::current_thread_index().is_none() && rayon::current_num_threads() > 1
    {
        return rayon::in_place_scope(|s| {
            s.spawn(|_| prepare());
            solve()
        });
    }
    let r = solve();
    prepare();
    r
}

/// For tests: `f` run in a pool of each of 1, 2 and 3 threads (results that must not depend
/// on the number of threads are compared across them).
#[cfg(all(test, feature = "rayon"))]
pub(crate) fn in_pools_of_1_2_3_threads(mut f: impl FnMut(usize) + Send) {
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a test pool");
        pool.install(|| f(threads));
    }
}
