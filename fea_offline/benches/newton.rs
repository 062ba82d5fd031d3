//! Criterion benchmark: one Newton iteration (assembly of residual and tangent, numeric
//! sparse factorization, solve) of the ~23k-DOF tire-like hex shell (Mooney–Rivlin F-bar,
//! follower inflation pressure); the symbolic factorization is done once outside the loop.
//! The 61k-DOF case, the soil box and the memory peak are measured by `fea_offline bench`.

use criterion::{Criterion, criterion_group, criterion_main};
use fea_offline::bench::{NewtonBench, tire_shell_model};
use fea_offline::sparse::Ordering;

fn newton_iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_iteration");
    g.sample_size(10);
    let mut nb = NewtonBench::new(tire_shell_model(100, 20, 3).unwrap(), Ordering::Amd).unwrap();
    g.bench_function("tire_shell_22800_dofs", |b| {
        b.iter(|| nb.iterate().unwrap())
    });
    g.finish();
}

criterion_group!(benches, newton_iteration);
criterion_main!(benches);
