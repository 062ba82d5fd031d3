//! The deformable terrain's cell size: a towed truck tire on dense sand for cells from 5 cm down
//! to 5 mm, with the steady sinkage, the motion resistance, the rut and the cost of a 1 ms step,
//! so that a cell size can be chosen where the next refinement changes the answer little.
//!
//! The tire of the corrected set at its nominal load, the rim free vertically under the load,
//! towed at constant speed with its spin free, on fresh dense sand (the built-in soil library);
//! steady values are the means over the last metre of 4 m.
//!
//! `cargo run --release -p ring_model --example terrain_cells [-- SPEED_M_PER_S [CELL_M,… [SOIL]]]`

use ring_model::deformable::library::SoilLibrary;
use ring_model::deformable::{Base, DeformableTerrain, Grid};
use ring_model::on_terrain::WheelOnTerrain;
use ring_model::params::GRAVITY;
use ring_model::rig::{Dof, Rig, RigConfig, RigLoads, RigState, Spin};
use ring_model::terrain::Flat;
use ring_model::{Constraints, ModelOptions, ParamSet, TireModel};
use std::time::Instant;

/// Track length and the length of its steady end, m.
const TRACK: f64 = 4.0;
const STEADY: f64 = 1.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let speed: f64 = std::env::args().nth(1).map_or(Ok(5.0), |s| s.parse())?;
    let cells: Vec<f64> = match std::env::args().nth(2) {
        Some(list) => list.split(',').map(|c| c.parse()).collect::<Result<_, _>>()?,
        None => vec![0.05, 0.04, 0.03, 0.02, 0.015, 0.01, 0.005],
    };
    let set = ParamSet::default_set();
    let load = set.nominal_load();
    let model = TireModel::for_terrain(&set.resolve("rigid_road", load)?, ModelOptions::default())?;
    let soil_name = std::env::args().nth(3).unwrap_or_else(|| "dense_sand".into());
    let soil = SoilLibrary::builtin().get(&soil_name)?.law;
    println!(
        "{} at {:.3} kN towed at {speed} m/s on {soil_name}",
        set.name,
        load / 1e3
    );
    println!("cell_m  sinkage_m  Fx/Fz    Fz_ripple  rut_m    ns_per_1ms_step  tiles  bytes_per_m");
    for cell in cells {
        let mut terrain = DeformableTerrain::new(Grid::new(soil, cell, Base::Flat(0.0))?);
        let r = tow(&model, &mut terrain, speed, load);
        println!(
            "{cell:<6}  {:.5}    {:+.4}  {:>6.2} %   {:.5}  {:>9.0}        {:>5}  {:.0}",
            r.sinkage,
            r.fx_over_fz,
            100.0 * r.ripple / load,
            terrain.grid.rut_depth(TRACK - 2.0, 0.0),
            r.ns_per_step,
            terrain.grid.tiles(),
            terrain.grid.memory_bytes() as f64 / TRACK
        );
    }
    Ok(())
}

struct Towed {
    sinkage: f64,
    /// Largest minus smallest wheel load over the steady end, N.
    ripple: f64,
    fx_over_fz: f64,
    ns_per_step: f64,
}

fn tow(model: &TireModel, terrain: &mut DeformableTerrain, speed: f64, load: f64) -> Towed {
    let t = model.tire;
    let config = RigConfig {
        x: Dof::Velocity(speed),
        z: Dof::Free(t.ma),
        spin: Spin::Free(t.iay),
        ..RigConfig::fixed(Constraints::FREE)
    };
    let rig = Rig::new(model, config, &Flat::GROUND);
    let mut s = RigState::default();
    s.rim.z = t.r0 - load / t.kbz;
    s.rim.vx = speed;
    s.rim.spin = speed / model.contact.rr;
    s.belt.vx = speed;
    s.belt.spin = s.rim.spin;
    let applied = -(load - t.ma * GRAVITY);
    let loads = |_: f64, _: &RigState| RigLoads {
        rim_force: [0.0, 0.0, applied],
        ..RigLoads::default()
    };
    let mut wheel = WheelOnTerrain::new(terrain, [0.0, 0.0], 0.0);
    let dt = 1e-3;
    let n = (TRACK / speed / dt).round() as usize;
    let (mut sink, mut ratio, mut count) = (0.0, 0.0, 0.0);
    let (mut fz_lo, mut fz_hi) = (f64::MAX, f64::MIN);
    let start = Instant::now();
    for i in 0..n {
        let (out, _) = rig.step_on(&mut s, i as f64 * dt, dt, 5e-4, &loads, &mut wheel);
        if s.rim.x > TRACK - STEADY {
            sink += out.sinkage;
            ratio += out.force[0] / out.force[2];
            count += 1.0;
            fz_lo = fz_lo.min(out.force[2]);
            fz_hi = fz_hi.max(out.force[2]);
        }
    }
    Towed {
        sinkage: sink / count,
        ripple: fz_hi - fz_lo,
        fx_over_fz: ratio / count,
        ns_per_step: start.elapsed().as_nanos() as f64 / n as f64,
    }
}
