//! Criterion benchmark: one Newton iteration (assembly + factorization + solve) of the
//! ~23k-DOF tire-like hex shell. The 61k-DOF case and the memory peak are measured by
//! `fea_offline bench` (too slow for criterion's repetitions).

use criterion::{Criterion, criterion_group, criterion_main};
use fea_offline::bench::{time_newton_iteration, tire_shell_model};
use fea_offline::sparse::Ordering;

fn newton_iteration(c: &mut Criterion) {
    let mut g = c.benchmark_group("newton_iteration");
    g.sample_size(10);
    g.bench_function("tire_shell_23k_dofs", |b| {
        b.iter(|| time_newton_iteration(tire_shell_model(100, 20, 3).unwrap(), Ordering::Amd, 1).unwrap())
    });
    g.finish();
}

criterion_group!(benches, newton_iteration);
criterion_main!(benches);
