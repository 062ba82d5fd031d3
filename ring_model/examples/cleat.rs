//! A tire rolling over a cleat through the host interface ([`ring_model::host::Tire`]), the way
//! a vehicle model or the FMU drives it: the axle is held at the height that carries the static
//! load at rest and moves forward at constant speed and free-rolling spin; each step the host
//! reports the terrain under the wheel centre as a plane (the cleat's effective height and
//! slope, seen through the enveloping window of [`ring_model::terrain::Profile::enveloped`]).
//! Prints the peak vertical and longitudinal wheel forces against the static load.
//!
//! `cargo run --release -p ring_model --example cleat`

use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::integrate::DEFAULT_INTERNAL_STEP;
use ring_model::params::GRAVITY;
use ring_model::terrain::{Profile, Terrain, cleat};
use ring_model::{ModelOptions, ParamSet, TireModel};

/// Static wheel load, N (the thesis's 18.911 kN).
const LOAD: f64 = 18_911.0;
/// Forward speed, m/s.
const SPEED: f64 = 10.0;
/// Cleat: start, length and height, m.
const CLEAT_AT: f64 = 1.0;
const CLEAT_LENGTH: f64 = 0.05;
const CLEAT_HEIGHT: f64 = 0.02;
/// Half-length of the enveloping window, m.
const ENVELOPE: f64 = 0.2;
/// Host (communication) step and run length, s.
const DT: f64 = 1e-3;
const DURATION: f64 = 0.3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let set = ParamSet::default_set();
    let model = TireModel::new(&set.resolve("rigid_road", LOAD)?, ModelOptions::default())?;
    let p = model.tire;
    // the rim height at which the tire carries the load at rest: z = R0 − F/kbz − (F + mb g)/kvr
    let z = p.r0 - LOAD / p.kbz - (LOAD + p.mb * GRAVITY) / p.kvr;
    let spin = SPEED / model.contact.rr;
    let profile = Profile::enveloped(
        |x| cleat(x, CLEAT_AT, CLEAT_LENGTH, CLEAT_HEIGHT),
        -1.0,
        SPEED * DURATION + 1.0,
        0.002,
        ENVELOPE,
    );
    let wheel =
        |t: f64| WheelKinematics::from_heading([SPEED * t, 0.0, z], [SPEED, 0.0, 0.0], 0.0, 0.0, spin, 0.0, 0.0);
    let ground = |x: f64| {
        let s = profile.sample(x, 0.0);
        let n = 1.0 / (1.0 + s.slope_x * s.slope_x).sqrt();
        TerrainInput {
            height: s.height,
            normal: [-s.slope_x * n, 0.0, n],
            mu_scale: 1.0,
        }
    };

    let mut tire = Tire::new(model, DEFAULT_INTERNAL_STEP);
    let start = tire.initialize(&wheel(0.0), &ground(0.0))?;
    let (mut fz_max, mut fx_min, mut fx_max) = (start.force[2], start.force[0], start.force[0]);
    let steps = (DURATION / DT).round() as usize;
    for i in 0..steps {
        let t = i as f64 * DT;
        let out = tire.step(&wheel(t), &ground(SPEED * t), DT)?;
        fz_max = fz_max.max(out.force[2]);
        fx_min = fx_min.min(out.force[0]);
        fx_max = fx_max.max(out.force[0]);
    }

    println!(
        "{} on rigid road, {:.0} mm × {:.0} mm cleat at {SPEED} m/s, axle at its static height",
        set.name,
        CLEAT_HEIGHT * 1e3,
        CLEAT_LENGTH * 1e3
    );
    println!("static load            {:>9.0} N", LOAD);
    println!(
        "wheel force at start   {:>9.0} N vertical, {:.0} N longitudinal",
        start.force[2], start.force[0]
    );
    println!(
        "peak vertical force    {:>9.0} N  ({:.2} × static)",
        fz_max,
        fz_max / LOAD
    );
    println!(
        "longitudinal force     {:>9.0} N … {:.0} N  ({:.2} … {:.2} × static)",
        fx_min,
        fx_max,
        fx_min / LOAD,
        fx_max / LOAD
    );
    Ok(())
}
