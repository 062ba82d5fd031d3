//! The deformable terrain against closed forms: a rigid wheel (a very stiff tread) standing and
//! rolling on a Bekker soil, and the rigid ring model on it.

#![cfg(test)]

use super::*;
use crate::on_terrain::WheelOnTerrain;
use crate::params::{BekkerParams, TerrainParams};

fn soil(n: f64, au: f64) -> SoilLaw {
    SoilLaw {
        bekker: BekkerParams {
            n,
            kc: 5.27e3,
            kphi: 1515.04e3,
        },
        cohesion: 1.72e3,
        friction_angle: 29f64.to_radians(),
        terrain: TerrainParams {
            shear_k: 0.01,
            k0: 0.0,
            au,
        },
    }
}

const R0: f64 = 0.5;
const B: f64 = 0.3;
const W: f64 = 15e3;

/// A wheel whose tread is 10⁶ times stiffer than the soil under it: the rigid-wheel limit.
fn rigid_wheel() -> TireOnSoil {
    TireOnSoil {
        r0: R0,
        b: B,
        kvr: 1e13,
        cvr: 0.0,
    }
}

fn pose(x: f64, z: f64, v: f64) -> BeltPose {
    BeltPose {
        centre: [x, 0.0, z],
        heading: [1.0, 0.0],
        forward_speed: v,
    }
}

/// The belt height at which the soil carries `w` at `x`: the force falls with the height (with a
/// kink where cells pass from their reloading line to the virgin curve), so a bracket around
/// the last height and regula falsi (Illinois) to 1e-9 m.
fn settle(t: &mut DeformableTerrain, tire: &TireOnSoil, x: f64, v: f64, w: f64, z: f64) -> f64 {
    let mut g = |z: f64| t.probe(tire, &pose(x, z, v)).force - w;
    let (mut lo, mut hi) = (z - 0.002, z + 0.002);
    let (mut glo, mut ghi) = (g(lo), g(hi));
    while glo < 0.0 {
        lo -= 0.01;
        glo = g(lo);
    }
    while ghi > 0.0 {
        hi += 0.01;
        ghi = g(hi);
    }
    let mut side = 0;
    for _ in 0..100 {
        let mid = (lo * ghi - hi * glo) / (ghi - glo);
        let gm = g(mid);
        if gm > 0.0 {
            lo = mid;
            glo = gm;
            if side == 1 {
                ghi *= 0.5;
            }
            side = 1;
        } else {
            hi = mid;
            ghi = gm;
            if side == -1 {
                glo *= 0.5;
            }
            side = -1;
        }
        if hi - lo < 1e-9 || gm.abs() < 1e-6 * w {
            return mid;
        }
    }
    0.5 * (lo + hi)
}

/// ∫₀¹ (1 − u²)ⁿ du by Simpson's rule on 2000 intervals (after u = sin θ, a smooth integrand).
fn parabola_integral(n: f64) -> f64 {
    let m = 2000;
    let h = std::f64::consts::FRAC_PI_2 / m as f64;
    let f = |th: f64| th.cos().powf(2.0 * n + 1.0);
    let mut s = f(0.0) + f(std::f64::consts::FRAC_PI_2);
    for i in 1..m {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    s * h / 3.0
}

fn terrain(n: f64, au: f64, cell: f64) -> DeformableTerrain {
    DeformableTerrain::new(Grid::new(soil(n, au), cell, Base::Flat(0.0)).unwrap())
}

#[test]
fn a_standing_rigid_wheel_sinks_as_the_closed_form() {
    // W = b k √D z0^(n+½) · 2 I_n for the parabola z0 − x²/D under both halves of the wheel
    for n in [1.0, 0.7] {
        let mut t = terrain(n, 5.03e8, 0.005);
        let tire = rigid_wheel();
        let z = settle(&mut t, &tire, 0.0, 0.0, W, R0);
        let sink = t.press(&tire, &pose(0.0, z, 0.0)).sinkage;
        let k = soil(n, 0.0).modulus(B);
        let exact = (W / (B * k * (2.0 * R0).sqrt() * 2.0 * parabola_integral(n))).powf(1.0 / (n + 0.5));
        assert!(
            (sink / exact - 1.0).abs() < 0.02,
            "n {n}: sinkage {sink:.5} m, closed form {exact:.5} m"
        );
    }
}

/// Roll the rigid wheel quasi-statically under `w` over 1.2 m in steps of a third of a cell
/// (as a wheel rolling at 6 m/s with 0.5 ms steps over 1 cm cells); returns the patch at 0.8 m,
/// where the roll is steady (it settles within 0.4 m) and the wheel's front has not reached the
/// end of an earlier pass's rut.
fn roll(t: &mut DeformableTerrain, tire: &TireOnSoil, w: f64) -> SoilPatch {
    let step = t.grid.cell_size() / 3.0;
    let mut z = R0;
    let mut at = SoilPatch::default();
    for i in 0..=(1.2 / step).round() as usize {
        let x = i as f64 * step;
        z = settle(t, tire, x, 1.0, w, z);
        let p = t.press(tire, &pose(x, z, 1.0));
        if (x - 0.8).abs() < 0.5 * step {
            at = p;
        }
    }
    at
}

#[test]
fn a_rolling_rigid_wheel_sinks_and_resists_as_bekkers_formulas() {
    // Bekker: z0 = (3W / ((3 − n) b k √D))^(2/(2n+1)), R_c = b k z0^(n+1)/(n+1), for a shallow
    // sinkage (the arc taken as the parabola z0 − x²/D; z0/D = 0.06 here, at W/3); for n = 1 the
    // formula is exact for the parabola, for n = 0.7 it differs from the exact integral
    // W = b k √D z0^(n+½) I_n by its own approximation of I_n by (3 − n)/3 (4.9 %)
    let w = W / 3.0;
    for n in [1.0, 0.7] {
        // unloading 10⁴ times stiffer than Wong's sand: no rebound behind the wheel, as Bekker assumes
        let mut t = terrain(n, 5e12, 0.005);
        let p = roll(&mut t, &rigid_wheel(), w);
        let k = soil(n, 0.0).modulus(B);
        let d = 2.0 * R0;
        let exact = (w / (B * k * d.sqrt() * parabola_integral(n))).powf(1.0 / (n + 0.5));
        let bekker = (3.0 * w / ((3.0 - n) * B * k * d.sqrt())).powf(2.0 / (2.0 * n + 1.0));
        let rc = B * k * p.sinkage.powf(n + 1.0) / (n + 1.0);
        eprintln!(
            "n {n}: sinkage {:.5} m (exact {exact:.5}, Bekker {bekker:.5}); resistance {:.1} N (of the sinkage {rc:.1}, Bekker {:.1})",
            p.sinkage,
            -p.resistance,
            B * k * bekker.powf(n + 1.0) / (n + 1.0)
        );
        assert!(
            (p.sinkage / exact - 1.0).abs() < 0.02,
            "n {n}: {:.5} vs exact {exact:.5}",
            p.sinkage
        );
        assert!(
            (-p.resistance / rc - 1.0).abs() < 0.02,
            "n {n}: R {:.1} N vs {rc:.1} N",
            -p.resistance
        );
        if n == 1.0 {
            let rc_bekker = B * k * bekker * bekker / 2.0;
            assert!(
                (p.sinkage / bekker - 1.0).abs() < 0.02,
                "{:.5} vs Bekker {bekker:.5}",
                p.sinkage
            );
            assert!((-p.resistance / rc_bekker - 1.0).abs() < 0.02);
        }
        // the rut behind keeps the plastic sinkage
        assert!(
            (p.rut_depth / p.sinkage - 1.0).abs() < 0.02,
            "rut {:.4} sinkage {:.4}",
            p.rut_depth,
            p.sinkage
        );
    }
}

#[test]
fn a_second_pass_sinks_less_and_resists_less() {
    let mut t = terrain(0.7, 5.03e8, 0.01);
    let tire = rigid_wheel();
    let first = roll(&mut t, &tire, W);
    let second = roll(&mut t, &tire, W);
    eprintln!(
        "pass 1: sinkage {:.4} m, resistance {:.0} N, rut {:.4} m; pass 2: sinkage {:.4} m ({:.4} m below the rut), resistance {:.0} N, rut {:.4} m",
        first.sinkage,
        -first.resistance,
        first.rut_depth,
        second.sinkage,
        second.sinkage - first.rut_depth,
        -second.resistance,
        second.rut_depth
    );
    assert!(second.resistance.abs() < 0.8 * first.resistance.abs());
    // below the surface it meets, the second wheel sinks less than half as deep as the first
    assert!(second.sinkage - first.rut_depth < 0.5 * first.sinkage);
    assert!(second.rut_depth > first.rut_depth);
}

#[cfg(feature = "rigs")]
mod on_the_ring_model {
    use super::*;
    use crate::deformable::library::SoilLibrary;
    use crate::model::{Constraints, ModelOptions, TireModel};
    use crate::paramfile::ParamSet;
    use crate::params::GRAVITY;
    use crate::rig::{Dof, Rig, RigConfig, RigLoads, RigSample, RigState, RunPlan, Spin, Suspension};
    use crate::terrain::Flat;

    fn tire_on_dense_sand() -> (TireModel, DeformableTerrain) {
        let set = ParamSet::default_set();
        let r = set.resolve("rigid_road", set.nominal_load()).unwrap();
        let m = TireModel::for_terrain(&r, ModelOptions::default()).unwrap();
        let soil = SoilLibrary::builtin().get("dense_sand").unwrap().law;
        (
            m,
            DeformableTerrain::new(Grid::new(soil, 0.02, Base::Flat(0.0)).unwrap()),
        )
    }

    const MAX_STEP: f64 = 5e-4;

    /// The loaded wheel set down on dense sand from just above it, rim free vertically.
    fn set_down(speed: f64, duration: f64) -> (Vec<RigSample>, DeformableTerrain, TireModel) {
        load_on_sand(speed, duration, 0.0, 0.0, false)
    }

    /// The wheel on dense sand at `speed`, the load applied to the rim (rising over `ramp` s;
    /// 0: at once), or under the quarter car of the scenario settings (`quarter_car`, carrying
    /// the load as its weight); the spin prescribed at slip `slip` (0: free).
    fn load_on_sand(
        speed: f64,
        duration: f64,
        ramp: f64,
        slip: f64,
        quarter_car: bool,
    ) -> (Vec<RigSample>, DeformableTerrain, TireModel) {
        let (m, mut terrain) = tire_on_dense_sand();
        let t = m.tire;
        let load = m.static_load;
        let q = crate::virtual_tests::ScenarioConfig::default().quarter_car;
        let config = RigConfig {
            x: Dof::Velocity(speed),
            z: Dof::Free(if quarter_car { q.unsprung_mass } else { t.ma }),
            spin: if slip == 0.0 {
                Spin::Free(t.iay)
            } else {
                Spin::Prescribed
            },
            suspension: quarter_car.then_some(Suspension {
                sprung_mass: load / GRAVITY - q.unsprung_mass,
                stiffness: q.suspension_stiffness,
                damping: q.suspension_damping,
            }),
            ..RigConfig::fixed(Constraints::FREE)
        };
        let spin = speed / m.contact.rr / (1.0 - slip);
        let rig = Rig::new(&m, config, &Flat::GROUND);
        let mut s = RigState::default();
        // set down from 5 mm; a slowly loaded wheel starts touching
        s.rim.z = t.r0 + if ramp > 0.0 { 0.0 } else { 0.005 };
        s.rim.vx = speed;
        s.rim.spin = spin;
        s.belt.vx = speed;
        s.belt.spin = s.rim.spin;
        let rim_weight = if quarter_car { q.unsprung_mass } else { t.ma } * GRAVITY;
        // a smooth step over the ramp (no jerk at its ends); the belt's own weight ramps too
        let share = move |time: f64| {
            let x = if ramp > 0.0 { (time / ramp).min(1.0) } else { 1.0 };
            x * x * (3.0 - 2.0 * x)
        };
        let applied = move |time: f64| {
            if quarter_car {
                0.0
            } else {
                -(share(time) * load - rim_weight)
            }
        };
        let belt_weight = t.mb * GRAVITY;
        let mut wheel = WheelOnTerrain::new(&mut terrain, [0.0, 0.0], 0.0);
        let mut h = Vec::new();
        let plan = RunPlan {
            t_end: duration,
            dt: 1e-3,
            max_step: MAX_STEP,
        };
        rig.run_on(
            &mut s,
            plan,
            |time, _| RigLoads {
                rim_force: [0.0, 0.0, applied(time)],
                spin_target: spin,
                belt: crate::model::BeltLoads {
                    fz: (1.0 - share(time)) * belt_weight,
                    ..Default::default()
                },
                ..RigLoads::default()
            },
            &mut wheel,
            |p| h.push(*p),
        );
        (h, terrain, m)
    }

    #[test]
    fn a_wheel_set_down_on_sand_sinks_to_its_plastic_depth_without_ringing() {
        let (h, terrain, m) = set_down(0.0, 2.0);
        let load = m.static_load + m.tire.mb * GRAVITY;
        let sink: Vec<f64> = h.iter().map(|p| p.tire.sinkage).collect();
        let last = *sink.last().unwrap();
        let deepest = sink.iter().cloned().fold(0.0, f64::max);
        // the soil keeps what it was pressed to: beyond the final depth, at most the elastic
        // rebound of the unloading line (p/k_u under the wheel)
        let rebound = 250e3 / terrain.grid.law().unloading_stiffness(deepest);
        eprintln!("sinkage: deepest {deepest:.4} m, final {last:.4} m, rebound allowance {rebound:.4} m");
        assert!(
            last > 0.01 && deepest - last <= rebound + 1e-4,
            "deepest {deepest}, final {last}"
        );
        // the bounce decays: over the last half second the wheel load swings by less than 3 %
        // of the static load and a tenth of its first swing (the belt on the soil's elastic
        // unloading line is damped only by the tread's cvr in series, ζ ≈ 0.1 %, so a ±1 %
        // swing at 60 Hz outlasts the bounce; at 0.1 ms steps it is ±0.2 %)
        let range = |a: f64, b: f64| {
            h.iter()
                .filter(|p| p.t >= a && p.t < b)
                .fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                    (lo.min(p.tire.fz_contact), hi.max(p.tire.fz_contact))
                })
        };
        let (lo0, hi0) = range(0.0, 0.2);
        let (lo, hi) = range(1.5, 2.0);
        eprintln!("Fz over 0-0.2 s: {lo0:.0} … {hi0:.0} N; over 1.5-2 s: {lo:.0} … {hi:.0} N (static {load:.0} N)");
        assert!(hi - lo < 0.03 * load && hi - lo < 0.1 * (hi0 - lo0));
        assert!((0.5 * (lo + hi) / load - 1.0).abs() < 0.01);
    }

    #[test]
    fn under_a_slowly_applied_load_the_sinkage_rises_monotonically_to_its_plastic_value() {
        let (h, terrain, _) = load_on_sand(0.0, 2.5, 1.5, 0.0, false);
        let sink: Vec<f64> = h.iter().map(|p| p.tire.sinkage).collect();
        // never back from the deepest value so far by more than part of the elastic rebound the
        // unloading line allows (the light rim rings a little on the sidewall as the soil yields)
        let mut deepest = 0.0f64;
        let mut worst = 0.0f64;
        for &z in &sink {
            deepest = deepest.max(z);
            worst = worst.max(deepest - z);
        }
        let last = *sink.last().unwrap();
        let rebound = 250e3 / terrain.grid.law().unloading_stiffness(deepest);
        eprintln!("ramped load: final sinkage {last:.4} m, deepest {deepest:.4} m, largest fall back {worst:.6} m");
        assert!(worst < 0.05 * rebound, "fell back {worst} m (rebound {rebound} m)");
        // the static sinkage of Bekker's soil under the ring's circle at the static load
        assert!(last > 0.03 && last < 0.15, "{last}");
    }

    #[test]
    fn drawbar_pull_rises_with_slip_toward_the_mohr_coulomb_limit() {
        // a driven wheel under the quarter car (a light rim alone hops at high slip: the soil's
        // unloading line has no damping of its own)
        let mut previous = f64::NEG_INFINITY;
        for slip in [0.05, 0.1, 0.2, 0.4, 0.7] {
            let (h, terrain, m) = load_on_sand(2.0, 3.0, 0.0, slip, true);
            let tail: Vec<&RigSample> = h.iter().filter(|p| p.t > 2.0).collect();
            let mean = |f: &dyn Fn(&RigSample) -> f64| tail.iter().map(|p| f(p)).sum::<f64>() / tail.len() as f64;
            let fz = mean(&|p| p.tire.force[2]);
            let pull = mean(&|p| p.tire.force[0]);
            let p = tail.last().unwrap();
            let law = terrain.grid.law();
            let limit = m.contact.mu.min(law.friction_angle.tan()) * fz + law.cohesion * 0.3 * 0.5;
            eprintln!(
                "slip {slip}: drawbar pull / Fz {:+.4}, sinkage {:.4} m, shear limit / Fz ≈ {:.3}",
                pull / fz,
                p.tire.sinkage,
                limit / fz
            );
            // rising, or level within 1 % once the patch's shear is used up
            assert!(pull > previous - 0.01 * fz, "slip {slip}: {pull} after {previous}");
            assert!(pull < limit);
            previous = pull;
        }
    }

    #[test]
    fn a_towed_wheel_leaves_a_rut_and_meets_compaction_resistance() {
        let (h, terrain, m) = set_down(3.0, 2.0);
        let p = h.last().unwrap();
        let fz = p.tire.fz_contact;
        let rut = terrain.grid.rut_depth(p.state.rim.x - 1.5, 0.0);
        eprintln!(
            "towed at 3 m/s: sinkage {:.4} m, rut 1.5 m behind {rut:.4} m, Fx/Fz {:.4}",
            p.tire.sinkage,
            p.tire.force[0] / fz
        );
        assert!(rut > 0.5 * p.tire.sinkage && rut <= p.tire.sinkage + 1e-9);
        // resistance beyond the rubber's own rolling resistance
        assert!(-p.tire.force[0] / fz > 1.5 * m.contact.fr, "{}", p.tire.force[0] / fz);
    }
}
