//! A host stepping a tire over deformable dense sand twice through the host API
//! (`ring_model::host::Tire::step_on`), printing the sinkage and the resistance of each pass.
//!
//! The host carries the wheel: a mass W/g under its static load W (no suspension), moved along
//! the track at a prescribed speed and spinning at the free-rolling rate V/Re of the road, its
//! height integrated from the tire's vertical force with 1 ms steps. Each pass starts at rest at
//! x = 0 (the wheel sinks in under its load), speeds up over 0.5 s and rolls to x = 6 m; the
//! terrain keeps the rut, so the second pass meets the first's.
//!
//! ```text
//! cargo run --release -p ringsim --example sand_track
//! ```

use ring_model::deformable::library::SoilLibrary;
use ring_model::deformable::{Base, DeformableTerrain, Grid};
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::integrate::DEFAULT_INTERNAL_STEP;
use ring_model::params::GRAVITY;
use ring_model::virtual_tests::ramp;
use ring_model::{ModelOptions, ParamSet, TireModel};

/// Static wheel load, N.
const LOAD: f64 = 18_911.0;
/// Speed along the track, m/s.
const SPEED: f64 = 2.0;
/// Length of the track, m; the figures are means beyond `STEADY_FROM`.
const TRACK: f64 = 6.0;
const STEADY_FROM: f64 = 2.0;
/// Host step, s.
const DT: f64 = 1e-3;

/// Means over the steady part of a pass.
#[derive(Default)]
struct PassFigures {
    sinkage: f64,
    compaction: f64,
    fx: f64,
    fz: f64,
    samples: usize,
}

/// One pass: the wheel from rest at x = 0 to the end of the track.
fn pass(tire: &mut Tire, terrain: &mut DeformableTerrain) -> Result<PassFigures, Box<dyn std::error::Error>> {
    let p = tire.model.tire;
    let spin_per_speed = 1.0 / tire.model.contact.rr;
    let mass = LOAD / GRAVITY;
    // touching the surface the wheel meets at the start, carrying its load on the road's springs
    let ground = terrain.grid.surface_height(0.0, 0.0);
    let mut z = ground + p.r0 - LOAD / p.kbz - LOAD / p.kvr;
    let (mut x, mut vz) = (0.0, 0.0);
    let kin = |x: f64, z: f64, v: f64, vz: f64| {
        WheelKinematics::from_heading([x, 0.0, z], [v, 0.0, vz], 0.0, 0.0, v * spin_per_speed, 0.0, 0.0)
    };
    tire.initialize(&kin(0.0, z, 0.0, 0.0), &TerrainInput::level(ground))?;
    let mut f = PassFigures::default();
    let mut t = 0.0;
    while x < TRACK {
        // at rest for 0.3 s, then a half-cosine ramp to the track's speed over 0.5 s
        let v = SPEED * ramp(t, 0.3, 0.8);
        let out = tire.step_on(&kin(x, z, v, vz), &TerrainInput::level(ground), DT, terrain)?;
        // the host's wheel: its weight and the tire's force (semi-implicit Euler)
        vz += (out.force[2] - LOAD) / mass * DT;
        z += vz * DT;
        x += v * DT;
        t += DT;
        if x >= STEADY_FROM {
            let patch = tire.soil_patch();
            f.sinkage += patch.sinkage;
            f.compaction -= patch.resistance;
            f.fx += out.force[0];
            f.fz += out.force[2];
            f.samples += 1;
        }
    }
    let n = f.samples.max(1) as f64;
    Ok(PassFigures {
        sinkage: f.sinkage / n,
        compaction: f.compaction / n,
        fx: f.fx / n,
        fz: f.fz / n,
        samples: f.samples,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let set = ParamSet::default_set();
    let model = TireModel::for_terrain(&set.resolve("rigid_road", LOAD)?, ModelOptions::default())?;
    let soil = SoilLibrary::builtin().get("dense_sand")?.law;
    let mut terrain = DeformableTerrain::new(Grid::new(soil, Grid::DEFAULT_CELL, Base::Flat(0.0))?);
    let mut tire = Tire::new(model, DEFAULT_INTERNAL_STEP);
    println!("dense sand, load {LOAD} N, {SPEED} m/s over {TRACK} m, means beyond {STEADY_FROM} m");
    println!(
        "{:>4} {:>12} {:>10} {:>16} {:>12} {:>9}",
        "pass", "sinkage mm", "rut mm", "compaction N", "-Fx/Fz", "Fz N"
    );
    for k in 1..=2 {
        let f = pass(&mut tire, &mut terrain)?;
        let rut = terrain.grid.rut_depth(0.5 * (STEADY_FROM + TRACK), 0.0);
        println!(
            "{k:>4} {:>12.2} {:>10.2} {:>16.1} {:>12.4} {:>9.1}",
            1e3 * f.sinkage,
            1e3 * rut,
            f.compaction,
            -f.fx / f.fz,
            f.fz
        );
    }
    println!(
        "terrain: {} tiles, {} bytes",
        terrain.grid.tiles(),
        terrain.grid.memory_bytes()
    );
    Ok(())
}
