//! The host interface: initialization at rest, save/restore, and the frames.

use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::model::{ModelOptions, TireModel};
use ring_model::paramfile::ParamSet;
use ring_model::params::GRAVITY;

fn tire(surface: &str) -> Tire {
    let set = ParamSet::default_set();
    let m = TireModel::new(&set.resolve(surface, 18911.0).unwrap(), ModelOptions::default()).unwrap();
    Tire::new(m, 5e-4)
}

fn kin(t: f64, z: f64, v: f64, heading: f64) -> WheelKinematics {
    let (s, c) = heading.sin_cos();
    WheelKinematics::from_heading(
        [v * t * c, v * t * s, z],
        [v * c, v * s, 0.0],
        heading,
        0.0,
        v / 0.502,
        0.0,
        0.0,
    )
}

#[test]
fn a_rim_held_at_the_static_height_carries_the_static_load() {
    // rim height for 18.911 kN: R0 − F/kbz − (F + mb g)/kvr on rigid road
    let mut t = tire("rigid_road");
    let p = t.model.tire;
    let z = p.r0 - 18911.0 / p.kbz - (18911.0 + p.mb * GRAVITY) / p.kvr;
    let out = t.initialize(&kin(0.0, z, 0.0, 0.0), &TerrainInput::level(0.0)).unwrap();
    assert!((out.force[2] / 18911.0 - 1.0).abs() < 1e-9, "Fz {}", out.force[2]);
    // and keeps carrying it when stepped
    for i in 0..200 {
        let out = t
            .step(&kin(i as f64 * 1e-3, z, 0.0, 0.0), &TerrainInput::level(0.0), 1e-3)
            .unwrap();
        assert!((out.force[2] / 18911.0 - 1.0).abs() < 1e-9);
    }
}

#[test]
fn restore_reproduces_the_run_bit_for_bit() {
    let mut t = tire("dense_sand");
    let z = 0.46;
    t.initialize(&kin(0.0, z, 8.0, 0.3), &TerrainInput::level(0.0)).unwrap();
    for i in 0..100 {
        t.step(&kin(i as f64 * 1e-3, z, 8.0, 0.3), &TerrainInput::level(0.0), 1e-3)
            .unwrap();
    }
    let snap = t.snapshot();
    let run = |t: &mut Tire| {
        (100..300)
            .map(|i| {
                t.step(
                    &kin(i as f64 * 1e-3, z + 0.01 * (i as f64 * 0.05).sin(), 8.0, 0.3),
                    &TerrainInput::level(0.0),
                    1e-3,
                )
                .unwrap()
                .force
            })
            .collect::<Vec<_>>()
    };
    let a = run(&mut t);
    t.restore(snap);
    let b = run(&mut t);
    assert_eq!(a, b);
    // the flat form round-trips exactly
    assert_eq!(ring_model::host::Snapshot::from_array(snap.to_array()), snap);
}

#[test]
fn forces_turn_with_the_heading() {
    // the same run headed 0 and headed 90°: global forces rotate, magnitudes agree
    let z = 0.52;
    let mut a = tire("rigid_road");
    let mut b = tire("rigid_road");
    let h = std::f64::consts::FRAC_PI_2;
    a.initialize(&kin(0.0, z, 10.0, 0.0), &TerrainInput::level(0.0))
        .unwrap();
    b.initialize(&kin(0.0, z, 10.0, h), &TerrainInput::level(0.0)).unwrap();
    for i in 0..50 {
        let t = i as f64 * 1e-3;
        let fa = a
            .step(&kin(t, z, 10.0, 0.0), &TerrainInput::level(0.0), 1e-3)
            .unwrap()
            .force;
        let fb = b
            .step(&kin(t, z, 10.0, h), &TerrainInput::level(0.0), 1e-3)
            .unwrap()
            .force;
        assert!((fa[0] - fb[1]).abs() < 1e-6 * fa[2].abs() && (fa[2] - fb[2]).abs() < 1e-6 * fa[2].abs());
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let mut t = tire("rigid_road");
    let good = kin(0.0, 0.52, 5.0, 0.0);
    t.initialize(&good, &TerrainInput::level(0.0)).unwrap();
    let mut bad = good;
    bad.velocity[0] = f64::NAN;
    assert!(t.step(&bad, &TerrainInput::level(0.0), 1e-3).is_err());
    assert!(t.step(&good, &TerrainInput::level(f64::INFINITY), 1e-3).is_err());
    assert!(t.step(&good, &TerrainInput::level(0.0), 0.0).is_err());
    assert!(t.step(&good, &TerrainInput::level(0.0), -1e-3).is_err());
    // the tire is still usable
    assert!(t.step(&good, &TerrainInput::level(0.0), 1e-3).is_ok());
}

#[test]
fn rolling_onto_sand_blends_over_one_contact_length() {
    // rim held at the static height of the road, rolling at 8 m/s onto dense sand at t = 0.1 s
    let set = ParamSet::default_set();
    let road = TireModel::new(&set.resolve("rigid_road", 18911.0).unwrap(), ModelOptions::default()).unwrap();
    let sand = TireModel::new(&set.resolve("dense_sand", 18911.0).unwrap(), ModelOptions::default()).unwrap();
    let p = road.tire;
    let z = p.r0 - 18911.0 / p.kbz - (18911.0 + p.mb * GRAVITY) / p.kvr;
    let run = |blend: bool| {
        let mut t = Tire::new(road, 5e-4);
        t.initialize(&kin(0.0, z, 8.0, 0.0), &TerrainInput::level(0.0)).unwrap();
        let mut fz = Vec::new();
        for i in 0..300 {
            if i == 100 {
                if blend { t.switch_model(sand) } else { t.model = sand }
            }
            fz.push(
                t.step(&kin(i as f64 * 1e-3, z, 8.0, 0.0), &TerrainInput::level(0.0), 1e-3)
                    .unwrap()
                    .tire
                    .fz_contact,
            );
        }
        (fz, t)
    };
    let (blended, tire) = run(true);
    let (instant, _) = run(false);
    let max_jump = |f: &[f64]| f.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
    // the transition length is the contact length 2 a_soil = 0.51 m: 64 ms at 8 m/s
    assert!(tire.transition_from().is_none(), "the transition is over after 200 ms");
    assert!(
        max_jump(&blended) < 0.2 * max_jump(&instant),
        "blended {} vs instant {}",
        max_jump(&blended),
        max_jump(&instant)
    );
    assert!(blended.iter().all(|f| *f >= 0.0));
    // half way through the transition the contact force lies between road and sand
    let mid = blended[100 + 32];
    assert!(mid < blended[99] && mid > instant[100 + 32], "{mid}");
}

#[test]
fn without_friction_the_tread_carries_no_tangential_force() {
    // μ scale 0 (ice at its limit), or so small that 1/cap overflows: the slip dampers' sliding
    // slips take their limit as the cap goes to zero, so a braking, slipping wheel gets the
    // normal load and no friction (on sand the compaction resistance still pushes back: it is
    // not friction)
    for (surface, mu) in [
        ("rigid_road", 0.0),
        ("dense_sand", 0.0),
        ("rigid_road", 5e-324),
        ("rigid_road", 1e-300),
    ] {
        let mut t = tire(surface);
        let p = t.model.tire;
        let z = p.r0 - 18911.0 / p.kbz - (18911.0 + p.mb * GRAVITY) / p.kvr;
        let ice = TerrainInput {
            mu_scale: mu,
            ..TerrainInput::level(0.0)
        };
        let braking = |i: usize| {
            let mut k = kin(i as f64 * 1e-3, z, 10.0, 0.05);
            k.angular_velocity[0] *= 0.8;
            k.angular_velocity[1] *= 0.8;
            k
        };
        t.initialize(&braking(0), &ice).unwrap();
        for i in 0..300 {
            let out = t.step(&braking(i), &ice, 1e-3).unwrap();
            assert!(
                out.force.iter().chain(&out.moment).all(|x| x.is_finite()),
                "{surface}: {out:?}"
            );
            // the cap: μ F_z, below 1e-290 N here
            assert!(out.tire.fy_contact.abs() < 1e-290, "{surface}, μ scale {mu}: {out:?}");
            if surface == "rigid_road" {
                assert!(out.tire.fx_contact.abs() < 1e-290, "{surface}, μ scale {mu}: {out:?}");
            }
            assert!(out.force[2] > 1e3, "{surface}: Fz {}", out.force[2]);
        }
    }
}
