//! Benchmarks: the cost of one Newton iteration (assembly of residual and tangent, sparse
//! factorization, solve) on tire-like hex shells (~23k and ~61k DOFs, Mooney–Rivlin F-bar,
//! follower inflation pressure) and on a soil box (J2, AMD vs nested dissection, and the
//! sparse LU that the soils' non-symmetric tangents take against the Cholesky factor of the
//! same matrix).

use crate::error::Result;
use crate::material::{J2Plastic, MooneyRivlin, SolidMaterial, StrainMeasure};
use crate::mesh::{Block, Dim, ElementKind, Mesh, linspace};
use crate::model::{Amplitude, Model, Section};
use crate::simulation::{Coeffs, Simulation, SolverOptions};
use crate::sparse::{GeneralLu, Ordering, SplitMatrix};
use std::time::Instant;

/// A toroidal hex shell like a tire carcass: `nc` elements around, `ns` across the section,
/// `nt` through the thickness; beads (both section ends) fixed, inflation on the inside.
pub fn tire_shell_model(nc: usize, ns: usize, nt: usize) -> Result<Model> {
    let (rc, rs, t) = (0.40, 0.14, 0.02);
    let psi_max = 100f64.to_radians();
    let mut mesh = Mesh::new(Dim::ThreeD);
    let id = |i: usize, j: usize, k: usize| (i % nc) + nc * (j + (ns + 1) * k);
    for k in 0..=nt {
        for j in 0..=ns {
            for i in 0..nc {
                let phi = 2.0 * std::f64::consts::PI * i as f64 / nc as f64;
                let psi = -psi_max + 2.0 * psi_max * j as f64 / ns as f64;
                let r = rs + t * k as f64 / nt as f64;
                let rho = rc + r * psi.cos();
                mesh.nodes.push([rho * phi.cos(), r * psi.sin(), rho * phi.sin()]);
            }
        }
    }
    let mut b = Block::new("rubber", ElementKind::Hex8);
    let mut inner = Vec::new();
    for k in 0..nt {
        for j in 0..ns {
            for i in 0..nc {
                // (i, j, k) → (φ, ψ, r): e_φ × e_ψ points inwards, so order (i, j) reversed
                let el = [
                    id(i, j, k),
                    id(i, j + 1, k),
                    id(i + 1, j + 1, k),
                    id(i + 1, j, k),
                    id(i, j, k + 1),
                    id(i, j + 1, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i + 1, j, k + 1),
                ];
                b.push(&el);
                if k == 0 {
                    inner.push(vec![el[0], el[3], el[2], el[1]]);
                }
            }
        }
    }
    mesh.blocks.push(b);
    mesh.surfaces.insert("inner".into(), inner);
    let beads: Vec<usize> = (0..=nt)
        .flat_map(|k| (0..nc).flat_map(move |i| [id(i, 0, k), id(i, ns, k)]))
        .collect();
    mesh.node_sets.insert("beads".into(), beads);
    let mut model = Model::new(mesh);
    model.add_section(Section::solid(
        "rubber",
        SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 693.3)),
    ));
    model.fix("beads", &[0, 1, 2])?;
    model.pressure("inner", 586_054.0, Amplitude::Constant)?;
    Ok(model)
}

/// Soil box `nx × ny × nz` (J2, the thesis's dense sand), bottom fixed, a pressure patch on top.
pub fn soil_box_model(nx: usize, ny: usize, nz: usize) -> Result<Model> {
    let mut mesh = Mesh::hex_grid(
        &linspace(0.0, 1.2, nx),
        &linspace(0.0, 0.5, ny),
        &linspace(-0.3, 0.0, nz),
        "soil",
    );
    let top: Vec<Vec<usize>> = mesh.surfaces["zmax"]
        .iter()
        .filter(|f| f.iter().all(|&n| mesh.nodes[n][0] < 0.4 && mesh.nodes[n][1] < 0.2))
        .cloned()
        .collect();
    mesh.surfaces.insert("patch".into(), top);
    let mut model = Model::new(mesh);
    model.add_section(Section::solid(
        "soil",
        SolidMaterial::J2Plastic(J2Plastic {
            young: 22e6,
            poisson: 0.22,
            yield_stress: 16e3,
            hardening: 0.0,
            density: 1600.0,
            strain: StrainMeasure::Logarithmic,
        }),
    ));
    model.fix("zmin", &[0, 1, 2])?;
    model.pressure("patch", 5e3, Amplitude::Constant)?;
    Ok(model)
}

/// Timing of one Newton iteration.
#[derive(Clone, Debug)]
pub struct IterationTiming {
    pub equations: usize,
    pub elements: usize,
    pub assembly_s: f64,
    pub factor_s: f64,
    pub solve_s: f64,
    pub symbolic_s: f64,
    /// Entries of the Cholesky factor `L` (0 for the LU: faer does not report its fill).
    pub factor_entries: usize,
    pub matrix_mb: f64,
}

impl IterationTiming {
    pub fn total(&self) -> f64 {
        self.assembly_s + self.factor_s + self.solve_s
    }
}

/// How a benchmark factorizes the tangent.
#[derive(Clone, Debug)]
pub enum Factorization {
    /// The Cholesky (`LLᵀ`) factor with this fill-reducing ordering (symmetric tangents).
    Cholesky(Ordering),
    /// The sparse LU of the non-symmetric tangents ([`GeneralLu`]: COLAMD, partial pivoting),
    /// here of the same symmetric matrix, so that the two compare on one matrix.
    Lu,
}

/// A model prepared for repeated Newton iterations (symbolic factorization done).
pub struct NewtonBench {
    sim: Simulation,
    st: crate::simulation::State,
    pub symbolic_s: f64,
    /// With [`Factorization::Lu`]: the LU and the (zero) non-symmetric part it adds.
    lu: Option<(GeneralLu, SplitMatrix)>,
}

impl NewtonBench {
    pub fn new(model: Model, ordering: Ordering) -> Result<Self> {
        let t0 = Instant::now();
        let sim = Simulation::new(
            model,
            SolverOptions {
                ordering,
                ..Default::default()
            },
        )?;
        let symbolic_s = t0.elapsed().as_secs_f64();
        let mut st = sim.state.clone();
        st.time = 1.0;
        Ok(NewtonBench {
            sim,
            st,
            symbolic_s,
            lu: None,
        })
    }

    /// As [`Self::new`], factorizing by `f`; with [`Factorization::Lu`] `symbolic_s` is the
    /// LU's symbolic phase.
    pub fn with(model: Model, f: Factorization) -> Result<Self> {
        match f {
            Factorization::Cholesky(ordering) => Self::new(model, ordering),
            Factorization::Lu => {
                let mut nb = Self::new(model, Ordering::Amd)?;
                let t = Instant::now();
                let lu = GeneralLu::new(&nb.sim.pattern)?;
                nb.symbolic_s = t.elapsed().as_secs_f64();
                nb.lu = Some((lu, SplitMatrix::zeros(nb.sim.pattern.clone())));
                Ok(nb)
            }
        }
    }

    /// One Newton iteration: assembly (residual + tangent), numeric factorization, solve, update.
    pub fn iterate(&mut self) -> Result<IterationTiming> {
        let sim = &mut self.sim;
        let t = Instant::now();
        let asm = sim.assemble(&self.st, Coeffs::stat(), true, None, None)?;
        let ta = t.elapsed().as_secs_f64();
        let mut du: Vec<f64> = asm.r_eq.iter().map(|r| -r).collect();
        let t = Instant::now();
        if let Some((lu, d)) = &mut self.lu {
            lu.factor(&sim.kmat, d)?;
        } else {
            let sym = sim.linear.symbolic.as_ref().unwrap();
            sim.linear.numeric.as_mut().unwrap().factor(sym, &sim.kmat, false)?;
        }
        let tf = t.elapsed().as_secs_f64();
        let t = Instant::now();
        if let Some((lu, _)) = &mut self.lu {
            lu.solve_in_place(&mut du);
        } else {
            let sym = sim.linear.symbolic.as_ref().unwrap();
            sim.linear.numeric.as_mut().unwrap().solve_in_place(sym, &mut du);
        }
        let ts = t.elapsed().as_secs_f64();
        sim.add_increment(&mut self.st, &du, 1.0);
        sim.update_dependent(&mut self.st);
        Ok(IterationTiming {
            equations: sim.n_equations(),
            elements: sim.model.mesh.n_elements(),
            assembly_s: ta,
            factor_s: tf,
            solve_s: ts,
            symbolic_s: self.symbolic_s,
            factor_entries: if self.lu.is_some() {
                0
            } else {
                sim.linear.symbolic.as_ref().unwrap().factor_nnz()
            },
            matrix_mb: sim.matrix_bytes() as f64 / 1e6,
        })
    }
}

/// Builds the simulation (symbolic factorization timed) and times `iters` Newton
/// iterations; returns the fastest one.
pub fn time_newton_iteration(model: Model, ordering: Ordering, iters: usize) -> Result<IterationTiming> {
    time_newton_iteration_with(model, Factorization::Cholesky(ordering), iters)
}

/// As [`time_newton_iteration`], factorizing by `f`.
pub fn time_newton_iteration_with(model: Model, f: Factorization, iters: usize) -> Result<IterationTiming> {
    let mut nb = NewtonBench::with(model, f)?;
    let mut best: Option<IterationTiming> = None;
    for _ in 0..iters.max(1) {
        let it = nb.iterate()?;
        if best.as_ref().map(|b| it.total() < b.total()).unwrap_or(true) {
            best = Some(it);
        }
    }
    Ok(best.unwrap())
}

/// Peak resident memory of this process (MB) (Linux `VmHWM`), if available.
pub fn peak_memory_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Named benchmark cases.
pub fn case_model(name: &str) -> Option<(Model, Factorization)> {
    use Factorization::{Cholesky, Lu};
    let (model, f) = match name {
        "tire20k" => (tire_shell_model(100, 20, 3), Cholesky(Ordering::Amd)),
        "tire60k" => (tire_shell_model(150, 28, 4), Cholesky(Ordering::Amd)),
        "soil55k-amd" => (soil_box_model(60, 24, 12), Cholesky(Ordering::Amd)),
        "soil55k-nd" => (soil_box_model(60, 24, 12), Cholesky(Ordering::NestedDissection)),
        "soil55k-lu" => (soil_box_model(60, 24, 12), Lu),
        "tire20k-nd" => (tire_shell_model(100, 20, 3), Cholesky(Ordering::NestedDissection)),
        _ => return None,
    };
    model.ok().map(|m| (m, f))
}

/// All benchmark case names.
pub const CASES: [&str; 6] = [
    "tire20k",
    "tire20k-nd",
    "tire60k",
    "soil55k-amd",
    "soil55k-nd",
    "soil55k-lu",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The LU and the Cholesky factor solve the same (symmetric) tangent: one Newton step of
    /// the soil box agrees to round-off (relative 1e-9: both are backward stable, and the
    /// box's condition number is ≲ 1e5).
    #[test]
    fn the_lu_and_the_cholesky_benchmarks_take_the_same_newton_step() {
        let mut chol =
            NewtonBench::with(soil_box_model(6, 4, 3).unwrap(), Factorization::Cholesky(Ordering::Amd)).unwrap();
        let mut lu = NewtonBench::with(soil_box_model(6, 4, 3).unwrap(), Factorization::Lu).unwrap();
        let (a, b) = (chol.iterate().unwrap(), lu.iterate().unwrap());
        assert_eq!(a.equations, b.equations);
        assert!(a.factor_entries > 0 && b.factor_entries == 0);
        let (ua, ub) = (&chol.st.u, &lu.st.u);
        let scale = ua.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.0, "the pressure patch moves the box");
        let diff = ua.iter().zip(ub).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            diff <= 1e-9 * scale,
            "LU and Cholesky steps differ by {diff:e} (scale {scale:e})"
        );
    }
}
