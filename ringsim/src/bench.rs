//! `ringsim bench`: cost of the model step as a host sees it.
//!
//! A tire rolling at 20 m/s on the chosen surface, its rim moving vertically (2 mm at 10 Hz) so
//! that nothing is at rest, stepped through the host API ([`ring_model::host::Tire::step`]) with
//! 1 ms communication steps at the default internal step; best of five runs of 100 000 steps.
//! With `--soil`, the tire on a deformable terrain instead ([`run_on_soil`]).

use crate::Failure;
use crate::output::Meta;
use crate::soil::{Drive, SoilChoice, SoilRig, Track};
use ring_model::deformable::DeformableTerrain;
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::integrate::substeps;
use ring_model::params::GRAVITY;
use ring_model::virtual_tests::Context;
use std::hint::black_box;
use std::time::Instant;

pub struct BenchResult {
    pub ns_per_1ms_step: f64,
    pub ns_per_substep: f64,
    pub substeps_per_1ms: usize,
    pub real_time_factor: f64,
    pub internal_step: f64,
    pub steps: usize,
}

pub fn run(ctx: &Context) -> BenchResult {
    let model = ctx.model;
    let dt = 1e-3;
    let terrain = TerrainInput::level(0.0);
    let v = 20.0;
    let z0 = model.tire.r0 - ctx.test_load() / 765e3;
    let kin = |t: f64| {
        let z = z0 + 0.002 * (std::f64::consts::TAU * 10.0 * t).sin();
        let vz = 0.002 * std::f64::consts::TAU * 10.0 * (std::f64::consts::TAU * 10.0 * t).cos();
        WheelKinematics::from_heading([v * t, 0.0, z], [v, 0.0, vz], 0.0, 0.0, v / model.contact.rr, 0.0, 0.0)
    };
    let steps = 100_000;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let mut tire = Tire::new(model, ctx.max_step);
        let _ = tire.initialize(&kin(0.0), &terrain);
        let inputs: Vec<WheelKinematics> = (0..steps).map(|i| kin(i as f64 * dt)).collect();
        let start = Instant::now();
        let mut acc = 0.0;
        for k in &inputs {
            if let Ok(out) = tire.step(black_box(k), black_box(&terrain), dt) {
                acc += out.force[2];
            }
        }
        let el = start.elapsed().as_secs_f64();
        black_box(acc);
        best = best.min(el);
    }
    let per = best / steps as f64 * 1e9;
    let n = substeps(dt, ctx.max_step);
    BenchResult {
        ns_per_1ms_step: per,
        ns_per_substep: per / n as f64,
        substeps_per_1ms: n,
        real_time_factor: dt / (per * 1e-9),
        internal_step: ctx.max_step,
        steps,
    }
}

pub fn print(meta: &Meta, r: &BenchResult) {
    println!(
        "ringsim bench: set {}, surface {}, load {} N, rolling at 20 m/s, {} steps (best of 5)",
        meta.set.name, meta.surface, meta.load, r.steps
    );
    println!(
        "  internal step          {} s ({} sub-steps of RK4 per 1 ms)",
        r.internal_step, r.substeps_per_1ms
    );
    println!(
        "  per simulated 1 ms     {:.1} ns  (host API Tire::step, 1 ms communication step)",
        r.ns_per_1ms_step
    );
    println!("  per model sub-step     {:.1} ns", r.ns_per_substep);
    println!("  real-time factor       {:.0}x", r.real_time_factor);
}

pub fn print_json(meta: &Meta, r: &BenchResult) {
    let v = serde_json::json!({
        "scenario": "bench",
        "parameter_set": meta.set.name,
        "surface": meta.surface,
        "load_N": meta.load,
        "internal_step_s": r.internal_step,
        "substeps_per_1ms": r.substeps_per_1ms,
        "ns_per_1ms_step": r.ns_per_1ms_step,
        "ns_per_substep": r.ns_per_substep,
        "real_time_factor": r.real_time_factor,
    });
    println!("{v}");
}

/// `ringsim bench --soil NAME`: the cost of a step on a deformable terrain and the terrain's
/// memory per metre of track.
pub struct SoilBenchResult {
    /// Per 1 ms host step on soil no wheel has touched (cells created as the wheel reaches them), ns.
    pub ns_per_1ms_step: f64,
    /// Per 1 ms host step over the cells of the first run (a second pass in its rut, no cell
    /// created), ns.
    pub ns_per_1ms_step_existing_cells: f64,
    /// The terrain's memory over the distance rolled, bytes per metre.
    pub bytes_per_m: f64,
    /// Distance of each run, m.
    pub distance: f64,
    /// Steps of each run.
    pub steps: usize,
    /// Mean wheel load over the first run, N.
    pub mean_fz: f64,
}

/// Rim speed of the soil benchmark, m/s.
const SOIL_SPEED: f64 = 10.0;

/// Steps of each soil run (200 m at 10 m/s).
const SOIL_STEPS: usize = 20_000;

/// The tire of `ctx` on the soil of `choice` through the host API ([`Tire::step_on`]): rolling
/// at 10 m/s with 1 ms host steps at the spin of the towed rig's steady run
/// ([`crate::soil::SoilRig`]), the host carrying the wheel (a mass W/g under its load W, its
/// height integrated from the tire's force, starting at the rig's steady height) over fresh
/// soil, then again over the same cells (in the first run's rut); best of three runs each.
pub fn run_on_soil(ctx: &Context, choice: &SoilChoice) -> Result<SoilBenchResult, Failure> {
    let track = Track {
        speed: SOIL_SPEED,
        length: 8.0,
        settle: 5.0,
    };
    let rig = SoilRig::new(ctx, track)?;
    let steady = rig.roll(&mut choice.terrain()?, Drive::Towed)?;
    let dt = 1e-3;
    let kin = |i: usize, z: f64, vz: f64| {
        WheelKinematics::from_heading(
            [SOIL_SPEED * i as f64 * dt, 0.0, z],
            [SOIL_SPEED, 0.0, vz],
            0.0,
            0.0,
            steady.spin,
            0.0,
            0.0,
        )
    };
    // the belt starts in its static state on a road at the rut's bottom
    let road = TerrainInput::level(-steady.sinkage);
    let (load, mass) = (ctx.test_load(), ctx.test_load() / GRAVITY);
    let pass = |terrain: &mut DeformableTerrain| -> Result<(f64, f64), Failure> {
        let mut tire = Tire::new(rig.model, ctx.max_step);
        let (mut z, mut vz, mut fz) = (steady.rim_z, 0.0, 0.0);
        tire.initialize(&kin(0, z, vz), &road)?;
        let start = Instant::now();
        for i in 0..SOIL_STEPS {
            let k = kin(i, z, vz);
            let out = tire
                .step_on(black_box(&k), black_box(&road), dt, terrain)
                .map_err(|e| {
                    Failure(format!(
                        "the soil benchmark stopped at x = {:.3} m: {e}",
                        SOIL_SPEED * dt * i as f64
                    ))
                })?;
            // the host's wheel carries its load (semi-implicit Euler)
            vz += (out.force[2] - load) / mass * dt;
            z += vz * dt;
            fz += out.force[2];
        }
        Ok((start.elapsed().as_secs_f64(), fz / SOIL_STEPS as f64))
    };
    let (mut fresh, mut again, mut mean_fz, mut bytes) = (f64::INFINITY, f64::INFINITY, 0.0, 0);
    for _ in 0..3 {
        let mut terrain = choice.terrain()?;
        let (t, fz) = pass(&mut terrain)?;
        fresh = fresh.min(t);
        mean_fz = fz;
        bytes = terrain.grid.memory_bytes();
        again = again.min(pass(&mut terrain)?.0);
    }
    let distance = SOIL_SPEED * dt * SOIL_STEPS as f64;
    Ok(SoilBenchResult {
        ns_per_1ms_step: fresh / SOIL_STEPS as f64 * 1e9,
        ns_per_1ms_step_existing_cells: again / SOIL_STEPS as f64 * 1e9,
        bytes_per_m: bytes as f64 / distance,
        distance,
        steps: SOIL_STEPS,
        mean_fz,
    })
}

pub fn print_soil(meta: &Meta, choice: &SoilChoice, r: &SoilBenchResult) {
    println!(
        "ringsim bench: set {}, soil {} (cells {} m), load {} N, rolling at {} m/s over {} m, {} steps (best of 3)",
        meta.set.name, choice.soil.name, choice.cell_size, meta.load, SOIL_SPEED, r.distance, r.steps
    );
    println!(
        "  per simulated 1 ms     {:.1} ns on fresh soil, {:.1} ns over its cells again  (host API Tire::step_on)",
        r.ns_per_1ms_step, r.ns_per_1ms_step_existing_cells
    );
    println!("  real-time factor       {:.0}x", 1e6 / r.ns_per_1ms_step);
    println!("  terrain memory         {:.0} bytes per metre of track", r.bytes_per_m);
    println!("  mean wheel load        {:.1} N", r.mean_fz);
}

pub fn print_soil_json(meta: &Meta, choice: &SoilChoice, r: &SoilBenchResult) {
    let v = serde_json::json!({
        "scenario": "bench",
        "parameter_set": meta.set.name,
        "surface": choice.soil.name,
        "load_N": meta.load,
        "speed_m_per_s": SOIL_SPEED,
        "cell_size_m": choice.cell_size,
        "ns_per_1ms_step": r.ns_per_1ms_step,
        "ns_per_1ms_step_existing_cells": r.ns_per_1ms_step_existing_cells,
        "real_time_factor": 1e6 / r.ns_per_1ms_step,
        "terrain_bytes_per_m": r.bytes_per_m,
        "mean_fz_N": r.mean_fz,
    });
    println!("{v}");
}
