//! The cost of a Newton iteration on the inflated 3D tire at Quick and Full fidelity: the 3D
//! build, a few iterations from a 1 % pressure change (rim fixed), and the split of one
//! iteration with the road contact (`fe_engine::bench::time_newton_iteration`: assembly,
//! ordering, factorization, solve).
//!
//! `cargo run --release -p fe_tire --example iteration_cost [-- --tire FILE]`

use fe_tire::tire::*;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut tire_file = tires_dir().join("rhd_315_80r22_5.toml");
    while let Some(a) = args.next() {
        match a.as_str() {
            "--tire" => tire_file = args.next().expect("--tire: expected a file").into(),
            s => {
                eprintln!("error: unknown argument {s} (--tire FILE)");
                std::process::exit(2)
            }
        }
    }
    let d = TireDescription::from_file(&tire_file).expect("tire file");
    for fid in [Fidelity::Quick, Fidelity::Full] {
        let tire = FeTire::build(&d, d.inflation_pressure, fid).unwrap();
        let t0 = std::time::Instant::now();
        let mut t3 = tire.model_3d(&Tire3dOptions::default()).unwrap();
        let t3d = t0.elapsed().as_secs_f64();
        t3.fix_rim().unwrap();
        let mut sim = fe_engine::Simulation::new(t3.model.clone(), fe_engine::SolverOptions::default()).unwrap();
        sim.state.u = t3.u0.clone();
        // perturb: a few Newton iterations from a 1 % pressure change
        sim.model.loads.clear();
        sim.model
            .pressure(
                "inner",
                d.inflation_pressure * 1.01,
                fe_engine::model::Amplitude::Constant,
            )
            .unwrap();
        let t0 = std::time::Instant::now();
        sim.solve_static(
            &fe_engine::StaticStep {
                t_end: 1.0,
                dt: 1.0,
                dt_max: 1.0,
                tolerance: 1e-12,
                ..Default::default()
            },
            |_| Ok(()),
        )
        .unwrap();
        let el = t0.elapsed().as_secs_f64();
        let mut m = t3.model.clone();
        m.contact_rigid("road", "tread_surface", t3.road_plane(0.0), t3.contact_law())
            .unwrap();
        let tb = fe_engine::bench::time_newton_iteration(m, fe_engine::sparse::Ordering::Amd, 1).unwrap();
        println!("split: {tb:?}");
        println!(
            "{fid:?}: {} eq, 3D build {t3d:.2} s, {} iterations, {} assemblies in {el:.2} s -> {:.3} s per iteration",
            sim.n_equations(),
            sim.stats.newton_iterations,
            sim.stats.assemblies,
            el / sim.stats.newton_iterations.max(1) as f64
        );
    }
}
