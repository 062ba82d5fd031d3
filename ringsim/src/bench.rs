//! `ringsim bench`: cost of the model step as a host sees it.
//!
//! A tire rolling at 20 m/s on the chosen surface, its rim moving vertically (2 mm at 10 Hz) so
//! that nothing is at rest, stepped through the host API ([`ring_model::host::Tire::step`]) with
//! 1 ms communication steps at the default internal step; best of five runs of 100 000 steps.

use crate::output::Meta;
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::integrate::substeps;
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
