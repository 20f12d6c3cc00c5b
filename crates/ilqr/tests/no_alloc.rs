//! After `Ilqr::new`, a whole solve (every iteration) allocates nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use ilqr::testing::{throw_problem, throw_warm_start, RELEASE_TARGETS};
use ilqr::{Dynamics, Ilqr, Settings, Status};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn a_throw_solve_allocates_nothing_after_set_up() {
    let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[2].1);
    let warm = throw_warm_start(400);
    let mut solver = Ilqr::new(plant, cost, 400, 1e-3, plant.control_limits(), Settings::default()).unwrap();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let sol = solver.solve(&x0, Some(&warm)).unwrap();
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(sol.status, Status::Converged);
    assert!(sol.iterations > 5, "the solve must iterate for this to mean anything");
    assert_eq!(after - before, 0, "{} allocations during {} iterations", after - before, sol.iterations);
}
