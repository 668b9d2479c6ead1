//! Fresh output memory mapped ahead of the solve.
//!
//! A fresh allocation (a new numpy array, [`TrajectoryBuffers::zeros`](crate::TrajectoryBuffers::zeros))
//! is mapped and zeroed by the kernel on its first write, page by page. A trajectory writes its
//! outputs in order, so a task beside the solve maps the next piece's pages before the solve
//! gets there ([`TrajectoryOut`](crate::TrajectoryOut)'s pieces, see
//! [`Runner::trajectory_into`](crate::run::Runner::trajectory_into)).
//!
//! On Linux one `madvise(MADV_POPULATE_WRITE)` maps a whole buffer's pages at once (Linux 5.14
//! and later): one call instead of a fault a page, and none of those faults on the solving
//! thread. Elsewhere, or where the kernel refuses the call, a write a page.
#![deny(clippy::undocumented_unsafe_blocks)]

/// Map every page of `v` for writing, leaving its values as they are.
pub(crate) fn prefault<T: Copy>(v: &mut [T]) {
    if v.is_empty() {
        return;
    }
    // The pages at the ends may be shared with other buffers: written by hand (the value
    // each holds), the whole pages between them by the kernel.
    let last = v.len() - 1;
    for i in [0, last] {
        // (`black_box`: a store of the value just loaded would be optimised out.)
        v[i] = std::hint::black_box(v[i]);
    }
    if !populate(v) {
        let stride = (4096 / size_of::<T>()).max(1);
        for x in v.iter_mut().step_by(stride) {
            *x = std::hint::black_box(*x);
        }
    }
}

/// `madvise(MADV_POPULATE_WRITE)` of the whole pages inside `v`; whether the kernel did it.
#[cfg(target_os = "linux")]
fn populate<T>(v: &mut [T]) -> bool {
    // SAFETY: `sysconf` reads a constant of the system; no memory is involved.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    let Ok(page) = usize::try_from(page) else {
        return false;
    };
    if !page.is_power_of_two() {
        return false;
    }
    let start = v.as_mut_ptr() as usize;
    let first = start.next_multiple_of(page);
    let end = (start + size_of_val(v)) & !(page - 1);
    if end <= first {
        return true; // (no whole page: the ends, written above, are all of it)
    }
    // SAFETY: `first..end` is a range of whole pages inside `v`, which this function borrows
    // mutably (nothing else reads or writes them meanwhile). MADV_POPULATE_WRITE maps them
    // writable as a write to each would, without writing: no byte of them, nor of any other
    // memory, changes; a range it cannot populate is an error return, not a fault.
    let done = unsafe {
        libc::madvise(
            first as *mut libc::c_void,
            end - first,
            libc::MADV_POPULATE_WRITE,
        )
    };
    done == 0
}

#[cfg(not(target_os = "linux"))]
fn populate<T>(_: &mut [T]) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values are kept, whatever the alignment and length (empty, within a page, across
    /// pages, at an offset into a page).
    #[test]
    fn prefault_keeps_every_value() {
        let mut data: Vec<u64> = (0..100_000).map(|k| k * 7 + 3).collect();
        for (lo, hi) in [
            (0, 0),
            (0, 1),
            (5, 400),
            (3, 70_001),
            (0, 100_000),
            (99_999, 100_000),
        ] {
            prefault(&mut data[lo..hi]);
        }
        assert!(data.iter().enumerate().all(|(k, &x)| x == k as u64 * 7 + 3));
        let mut fresh = vec![0u8; 10 << 20];
        prefault(&mut fresh[1..]);
        assert!(fresh.iter().all(|&b| b == 0));
        let mut bytes = vec![9u8; 3 * 4096 + 5];
        prefault(&mut bytes[7..]);
        assert!(bytes.iter().all(|&b| b == 9));
    }
}
