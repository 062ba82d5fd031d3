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

/// On a deformable terrain the cells are created where a wheel first goes (tiles of 16 × 16
/// cells): the first pass over a track allocates them, a second pass over the same cells
/// allocates nothing.
#[test]
fn stepping_over_existing_cells_allocates_nothing() {
    use ring_model::deformable::library::SoilLibrary;
    use ring_model::deformable::{Base, DeformableTerrain, Grid};
    let set = ParamSet::default_set();
    let m = TireModel::for_terrain(&set.resolve("rigid_road", 18911.0).unwrap(), ModelOptions::default()).unwrap();
    let soil = SoilLibrary::builtin().get("dense_sand").unwrap().law;
    let mut terrain = DeformableTerrain::new(Grid::new(soil, Grid::DEFAULT_CELL, Base::Flat(0.0)).unwrap());
    let level = TerrainInput::level(0.0);
    let kin =
        |t: f64| WheelKinematics::from_heading([10.0 * t, 0.0, 0.45], [10.0, 0.0, 0.0], 0.0, 0.0, 10.0 / 0.5, 0.0, 0.0);
    let mut counts = Vec::new();
    for _pass in 0..2 {
        let mut tire = Tire::new(m, 5e-4);
        tire.initialize(&kin(0.0), &level).unwrap();
        let before = ALLOCATIONS.with(Cell::get);
        let mut sum = 0.0;
        for i in 0..1000 {
            sum += tire
                .step_on(&kin(i as f64 * 1e-3), &level, 1e-3, &mut terrain)
                .unwrap()
                .force[2];
        }
        assert!(sum.is_finite() && sum > 0.0);
        counts.push(ALLOCATIONS.with(Cell::get) - before);
    }
    assert!(counts[0] > 0, "the first pass creates the cells");
    assert_eq!(
        counts[1], 0,
        "{} allocations over existing cells in 1000 steps",
        counts[1]
    );
}
