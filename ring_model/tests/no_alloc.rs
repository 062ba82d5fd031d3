//! The model step allocates nothing: a counting allocator sees no allocation while a tire is
//! stepped through the host API for 10 000 steps.

use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::ParamSet;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_allocates_nothing() {
    let set = ParamSet::default_set();
    for surface in ["rigid_road", "dense_sand"] {
        let m = TireModel::new(&set.resolve(surface, 18911.0).unwrap(), ModelOptions::default()).unwrap();
        let mut tire = Tire::new(m, 5e-4);
        let terrain = TerrainInput::level(0.0);
        let kin = |t: f64| {
            WheelKinematics::from_heading(
                [15.0 * t, 0.0, 0.5 + 0.01 * (30.0 * t).sin()],
                [15.0, 0.0, 0.3 * (30.0 * t).cos()],
                0.01 * t,
                0.01,
                15.0 / 0.5,
                0.0,
                0.0,
            )
        };
        tire.initialize(&kin(0.0), &terrain).unwrap();
        let before = ALLOCATIONS.with(Cell::get);
        let mut sum = 0.0;
        for i in 0..10_000 {
            sum += tire.step(&kin(i as f64 * 1e-3), &terrain, 1e-3).unwrap().force[2];
        }
        let after = ALLOCATIONS.with(Cell::get);
        assert!(sum.is_finite());
        assert_eq!(
            after - before,
            0,
            "{surface}: {} allocations in 10 000 steps",
            after - before
        );
    }
}
