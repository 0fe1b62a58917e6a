//! A step allocates nothing: between two neighbour-list rebuilds, stepping a settled pile of
//! clumps makes no heap allocation, on one thread and on two (the performance rule of issue 6:
//! no allocation per step; the list is not rebuilt every step either). Cross-check tier: the
//! allocator's own count against the claim, with a counting global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use repose::bench::{lattice_pile, ten_sphere_clump};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steps_between_rebuilds_allocate_nothing() {
    let clump = ten_sphere_clump().expect("clump");
    let pitch = 2.05 * clump.bounding_radius();
    let start = ALLOCATIONS.load(Ordering::Relaxed);
    let mut world = lattice_pile(&clump, 6, 6, 2, pitch).expect("pile");
    // The counter sees the allocations of building a world.
    assert!(ALLOCATIONS.load(Ordering::Relaxed) - start > 72);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            // Settle, and warm the buffers up.
            // Settle (the pile stops rebuilding its lists after about 50,000 steps), and warm
            // the buffers up; the second pass starts from the settled pile.
            world
                .run(if threads == 1 { 60_000 } else { 1_000 })
                .expect("settles");
            let builds = world.neighbor_builds();
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            for _ in 0..500 {
                world.step().expect("step");
            }
            let allocated = ALLOCATIONS.load(Ordering::Relaxed) - before;
            assert_eq!(
                world.neighbor_builds(),
                builds,
                "{threads} threads: a settled pile rebuilt its lists"
            );
            assert_eq!(
                allocated, 0,
                "{threads} threads: {allocated} allocations in 500 steps"
            );
        });
    }
}
