//! Repeated solves on a reused [`Solver`] allocate nothing once the first has sized its
//! buffers (the geometric methods; the baselines allocate their own), counted by a global
//! allocator that counts the allocations of the thread that makes them (the test harness's
//! own threads may allocate meanwhile).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use trunk_kinematics::{Method, SolveOptions, Solver, Status, Vec3};

struct Counting;

thread_local! {
    /// This thread's allocations (a constant initialiser, no destructor: reading it allocates
    /// nothing).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Count one allocation of this thread.
fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

/// This thread's allocations so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is the
// calling thread's own.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `alloc` is passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc` is passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: the caller's contract for `realloc` is passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn repeated_geometric_solves_allocate_nothing() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    for method in [Method::Geometric, Method::Paper] {
        let options = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        let mut solver = Solver::new(&robot);
        let mut angles = vec![[0.0; 3]; 6];
        let goal = |k: usize| {
            let s = k as f64 * 0.01;
            Vec3::new(1.5 * s.cos(), 1.5 * s.sin(), 3.5 + 0.3 * s.sin())
        };
        // The first solves size every buffer (a cold solve, then warm ones).
        for k in 0..3 {
            let sol = solver.solve(&goal(k), &angles, &options).unwrap();
            angles.copy_from_slice(&sol.angles);
        }
        let before = allocations();
        let mut converged = 0;
        for k in 3..200 {
            let sol = solver.solve(&goal(k), &angles, &options).unwrap();
            converged += usize::from(sol.status == Status::Converged);
            angles.copy_from_slice(&sol.angles);
        }
        let count = allocations() - before;
        assert_eq!(converged, 197, "{method:?}");
        assert_eq!(count, 0, "{method:?}: {count} allocations in 197 solves");
        // The counter counts: a one-off solve builds its buffers.
        let before = allocations();
        robot.solve(&goal(0), &angles, &options).unwrap();
        assert!(allocations() > before);
    }
}
