//! A Hex8 cantilever under a tip load, solved by the static solver and compared with beam
//! theory: `cargo run --release -p fe_engine --example cantilever`.
//!
//! A steel beam 1 m long with a 0.1 m × 0.1 m section, clamped at `x = 0`, carries a transverse
//! force `P` spread over the nodes of its free end. The load is small (tip deflection ≈ L/1000)
//! so the large-deformation solution is in the linear regime, where Euler–Bernoulli gives
//! `w = P L³ / (3 E I)` and Timoshenko adds the shear deflection `P L / (κ G A)`.

use fe_engine::material::{LinearElastic, SolidMaterial};
use fe_engine::mesh::{Mesh, linspace};
use fe_engine::model::{Amplitude, Section};
use fe_engine::{Model, Simulation, SolverOptions, StaticStep};

fn main() -> fe_engine::Result<()> {
    // geometry [m] and material (steel: E [Pa], ν, ρ [kg/m³])
    let (length, width, height) = (1.0, 0.1, 0.1);
    let (young, poisson) = (210e9, 0.3);
    let (nx, ny, nz) = (40, 4, 4);

    // a structured Hex8 grid; `hex_grid` names its block `beam` and its faces' node sets
    // `xmin`, `xmax`, `ymin`, ...
    let mesh = Mesh::hex_grid(
        &linspace(0.0, length, nx),
        &linspace(0.0, width, ny),
        &linspace(0.0, height, nz),
        "beam",
    );
    let mut model = Model::new(mesh);
    model.add_section(Section::solid(
        "beam",
        SolidMaterial::LinearElastic(LinearElastic {
            young,
            poisson,
            density: 7850.0,
        }),
    ));
    model.fix("xmin", &[0, 1, 2])?;
    let inertia = width * height.powi(3) / 12.0;
    let force = 1e-3 * length * 3.0 * young * inertia / length.powi(3); // w ≈ L/1000
    model.nodal_force_total("xmax", [0.0, 0.0, -force], Amplitude::ramp())?;

    // one load increment to the full load, Newton to a relative residual of 1e-10
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    let t0 = std::time::Instant::now();
    let reports = sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 1)
        },
        |_| Ok(()),
    )?;
    let iterations: usize = reports.iter().map(|r| r.iterations).sum();

    // the mean vertical displacement of the loaded end
    let tip = sim.model.mesh.node_set("xmax")?.to_vec();
    let w = -tip.iter().map(|&n| sim.displacement(n)[2]).sum::<f64>() / tip.len() as f64;

    let euler_bernoulli = force * length.powi(3) / (3.0 * young * inertia);
    let shear_modulus = young / (2.0 * (1.0 + poisson));
    let kappa = 10.0 * (1.0 + poisson) / (12.0 + 11.0 * poisson);
    let timoshenko = euler_bernoulli + force * length / (kappa * shear_modulus * width * height);

    println!(
        "Hex8 cantilever {nx}x{ny}x{nz}: {} equations, {iterations} Newton iterations, {:.2} s",
        sim.n_equations(),
        t0.elapsed().as_secs_f64()
    );
    println!("tip load P                   {force:.6e} N");
    println!("tip deflection, FE           {w:.6e} m");
    println!(
        "Euler-Bernoulli P L³/(3EI)   {euler_bernoulli:.6e} m  (FE {:+.2} %)",
        100.0 * (w / euler_bernoulli - 1.0)
    );
    println!(
        "Timoshenko (+ P L/(κ G A))   {timoshenko:.6e} m  (FE {:+.2} %)",
        100.0 * (w / timoshenko - 1.0)
    );
    Ok(())
}
