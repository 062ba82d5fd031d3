use fea_offline::*;
use fea_offline::mesh::*;
use fea_offline::model::*;
use fea_offline::material::*;
fn main() {
    let (l, b, h, e, nu) = (10.0, 1.0, 1.0, 1e7, 0.3);
    let (nx, ny, nz) = (10, 1, 1);
    let mesh = Mesh::hex_grid(&linspace(0.0, l, nx), &linspace(0.0, b, ny), &linspace(0.0, h, nz), "beam");
    let mut model = Model::new(mesh);
    model.add_section(Section::solid("beam", SolidMaterial::LinearElastic(LinearElastic{young:e, poisson:nu, density:1.0})));
    model.fix("xmin", &[0, 1, 2]).unwrap();
    let i = b * h * h * h / 12.0;
    let p = 1e-4 * l * 3.0 * e * i / (l * l * l);
    model.nodal_force_total("xmax", [0.0, 0.0, -p], Amplitude::ramp()).unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    let r = sim.solve_static(&StaticStep { tolerance: 1e-10, max_iterations: 8, ..StaticStep::increments(1.0, 1) }, |_| Ok(()));
    println!("{:?}", r.map(|v| v.len()));
}
