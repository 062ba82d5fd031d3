//! Cost of the model: one derivative evaluation, and one 1 ms host step (default internal step).
//! `cargo bench -p ring_model`; the same figure without criterion: `ringsim bench`.

use criterion::{Criterion, criterion_group, criterion_main};
use ring_model::host::{TerrainInput, Tire, WheelKinematics};
use ring_model::model::{BeltLoads, Constraints, ModelOptions, RimState, TireModel};
use ring_model::paramfile::ParamSet;
use ring_model::terrain::Flat;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let set = ParamSet::default_set();
    for surface in ["rigid_road", "dense_sand"] {
        let m = TireModel::new(&set.resolve(surface, 18911.0).unwrap(), ModelOptions::default()).unwrap();
        let rim = RimState {
            vx: 20.0,
            spin: 20.0 / m.contact.rr * 1.02,
            z: 0.5,
            ..RimState::default()
        };
        let (belt, rim) = m
            .equilibrium(
                &rim,
                &Flat::GROUND,
                ring_model::equilibrium::Targets {
                    wheel_load: Some(18911.0),
                    drive_torque: None,
                },
            )
            .unwrap();
        c.bench_function(&format!("rates/{surface}"), |b| {
            b.iter(|| {
                m.rates(
                    black_box(&belt),
                    black_box(&rim),
                    &Flat::GROUND,
                    &BeltLoads::default(),
                    &Constraints::FREE,
                )
            })
        });
        let mut tire = Tire::new(m, ring_model::integrate::DEFAULT_INTERNAL_STEP);
        let k = WheelKinematics::from_heading([0.0, 0.0, rim.z], [20.0, 0.0, 0.0], 0.0, 0.0, rim.spin, 0.0, 0.0);
        tire.initialize(&k, &TerrainInput::level(0.0)).unwrap();
        let mut t: f64 = 0.0;
        c.bench_function(&format!("host_step_1ms/{surface}"), |b| {
            b.iter(|| {
                t += 1e-3;
                let mut kk = k;
                kk.position[2] = rim.z + 0.002 * (62.8 * t).sin();
                tire.step(black_box(&kk), &TerrainInput::level(0.0), 1e-3)
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
