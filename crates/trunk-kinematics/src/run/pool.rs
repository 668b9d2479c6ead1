//! The threads that batches and trajectories use: rayon's pool (feature `rayon`).

/// The number of threads the parallel batch and trajectory functions use: rayon's current
/// pool (`RAYON_NUM_THREADS`, else one per core), 1 without the `rayon` feature.
pub fn threads() -> usize {
    #[cfg(feature = "rayon")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "rayon"))]
    {
        1
    }
}

/// `solve()` on this thread while, with the `rayon` feature, a task on rayon's pool runs
/// `prepare` (only from outside the pool, with two or more threads in it: from inside, the
/// task would likely wait for `solve` on this thread's own queue); else `prepare()` after it.
pub(crate) fn alongside<R>(solve: impl FnOnce() -> R, prepare: impl FnOnce() + Send) -> R {
    #[cfg(feature = "rayon")]
    if rayon::current_thread_index().is_none() && rayon::current_num_threads() > 1 {
        return rayon::in_place_scope(|s| {
            s.spawn(|_| prepare());
            solve()
        });
    }
    let r = solve();
    prepare();
    r
}
