//! Criterion benchmark: one Newton iteration (assembly of residual and tangent, numeric
//! sparse factorization, solve) of the ~23k-DOF tire-like hex shell (Mooney–Rivlin F-bar,
//! follower inflation pressure); the symbolic factorization is done once outside the loop.
//! The 61k-DOF case, the soil box and the memory peak are measured by `fea_offline bench`.

use criterion::{Criterion, criterion_group, criterion_main};
use fe_engine::bench::{NewtonBench, tire_shell_model};
use fe_engine::sparse::Ordering;

fn newton_iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_iteration");
    g.sample_size(10);
    let mut nb = NewtonBench::new(tire_shell_model(100, 20, 3).unwrap(), Ordering::Amd).unwrap();
    g.bench_function("tire_shell_22800_dofs", |b| b.iter(|| nb.iterate().unwrap()));
    g.finish();
}

/// One Hex8 F-bar element (Mooney–Rivlin, strained): internal force and 24×24 tangent, the
/// kernel that dominates the tire tests' assemblies (≈ 35 % of the steering test in perf).
fn hex8_element(c: &mut Criterion) {
    use fe_engine::element::{Formulation, SolidGeom, SolidOut, SolidScratch, solid_element};
    use fe_engine::material::{MooneyRivlin, N_HIST, SolidMaterial};
    use fe_engine::mesh::ElementKind;
    let x: Vec<[f64; 3]> = (0..8)
        .map(|a| {
            [
                (a & 1) as f64 * 0.02,
                ((a >> 1) & 1) as f64 * 0.03,
                ((a >> 2) & 1) as f64 * 0.015,
            ]
        })
        .collect();
    let x = [x[0], x[1], x[3], x[2], x[4], x[5], x[7], x[6]];
    let geom = SolidGeom::new(ElementKind::Hex8, &x).unwrap();
    let mat = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 1100.0));
    let u: Vec<f64> = (0..24).map(|i| 4e-4 * ((i as f64) * 0.9).sin()).collect();
    let h = vec![[0.0; N_HIST]; 8];
    let mut hn = h.clone();
    let (mut fe, mut ke) = (vec![0.0; 24], vec![0.0; 576]);
    let mut sc = SolidScratch::new(false);
    c.bench_function("hex8_fbar_mooney_rivlin_force_and_tangent", |b| {
        b.iter(|| {
            fe.fill(0.0);
            ke.fill(0.0);
            solid_element(
                &geom,
                &u,
                &mat,
                Formulation::FBar,
                &h,
                SolidOut {
                    hist_new: &mut hn,
                    fe: &mut fe,
                    ke: Some(&mut ke),
                    stress: None,
                },
                &mut sc,
            )
            .unwrap();
            std::hint::black_box(&ke);
        })
    });
}

criterion_group!(benches, newton_iteration, hex8_element);
criterion_main!(benches);
