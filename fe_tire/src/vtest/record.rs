//! Result helpers: every test returns a [`VirtualTestResult`] (values keyed
//! by `ring_model` parameter names, info keys with their unit, curves, mesh, solver, cost).

pub use super::{Curve, MeshStats, VirtualTestResult};

/// Work counters of one or more runs.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunStats {
    pub nodes: usize,
    pub elements: usize,
    pub equations: usize,
    pub increments: usize,
    pub newton_iterations: usize,
    pub cutbacks: usize,
    /// Newton iterations spent in the increments that were cut back (of `newton_iterations`).
    pub failed_iterations: usize,
    /// Sparse LU factorizations of the non-symmetric tangents, and the solves that reused an
    /// earlier one as the GMRES preconditioner instead (`Simulation::factor_and_solve`).
    pub lu_factorizations: usize,
    pub lu_reuses: usize,
    /// Reuses tried that did not converge (each then factorized).
    pub lu_reuse_failures: usize,
    pub wall_time_s: f64,
}

impl RunStats {
    pub fn from_sim(sim: &fe_engine::Simulation, wall: f64) -> Self {
        RunStats {
            nodes: sim.model.mesh.n_nodes(),
            elements: sim.model.mesh.n_elements(),
            equations: sim.n_equations(),
            increments: sim.stats.increments,
            newton_iterations: sim.stats.newton_iterations,
            cutbacks: sim.stats.cutbacks,
            failed_iterations: sim.stats.failed_iterations,
            lu_factorizations: sim.stats.lu_factorizations,
            lu_reuses: sim.stats.lu_reuses,
            lu_reuse_failures: sim.stats.lu_reuse_failures,
            wall_time_s: wall,
        }
    }

    /// Adds the work of another run (mesh size: the largest).
    pub fn add(&mut self, o: &RunStats) {
        self.nodes = self.nodes.max(o.nodes);
        self.elements = self.elements.max(o.elements);
        self.equations = self.equations.max(o.equations);
        self.increments += o.increments;
        self.newton_iterations += o.newton_iterations;
        self.cutbacks += o.cutbacks;
        self.failed_iterations += o.failed_iterations;
        self.lu_factorizations += o.lu_factorizations;
        self.lu_reuses += o.lu_reuses;
        self.lu_reuse_failures += o.lu_reuse_failures;
        self.wall_time_s += o.wall_time_s;
    }

    pub fn summary(&self) -> String {
        let lu = match self.lu_factorizations + self.lu_reuses {
            0 => String::new(),
            _ => format!(
                " ({} LU factorizations, {} solves reusing one, {} reuses tried that failed)",
                self.lu_factorizations, self.lu_reuses, self.lu_reuse_failures
            ),
        };
        format!(
            "{} nodes, {} elements, {} equations; {} increments, {} Newton iterations{lu}, {} cutbacks ({} iterations in the increments cut back); {:.1} s",
            self.nodes,
            self.elements,
            self.equations,
            self.increments,
            self.newton_iterations,
            self.cutbacks,
            self.failed_iterations,
            self.wall_time_s
        )
    }

    /// Mesh statistics for a result (`fidelity`: quick / full).
    pub fn mesh(&self, fidelity: &str) -> MeshStats {
        MeshStats {
            fidelity: fidelity.into(),
            nodes: self.nodes,
            elements: self.elements,
            equations: self.equations,
            ..Default::default()
        }
    }

    /// [`RunStats::mesh`] of a tire-on-soil run: the soil block's counts with the tire's hoop
    /// mesh (`tire`, the revolved model's statistics).
    pub fn mesh_on_tire(&self, fidelity: &str, tire: &MeshStats) -> MeshStats {
        MeshStats {
            hoop_fine_deg: tire.hoop_fine_deg,
            hoop_coarse_deg: tire.hoop_coarse_deg,
            hoop_sectors: tire.hoop_sectors,
            section_nodes: tire.section_nodes,
            window_deg: tire.window_deg,
            ..self.mesh(fidelity)
        }
    }
}

/// A new result of a soil test.
pub fn new_result(test: &str, surface: &str, load: f64) -> VirtualTestResult {
    VirtualTestResult::new(test, surface, load)
}

/// Curve from `(x, y)` points.
pub fn curve(name: &str, x_label: &str, y_label: &str, pts: &[(f64, f64)]) -> Curve {
    let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    Curve::new(name, x_label, y_label, x, y)
}

/// Convergence rows of the values two fidelities share: `(key, coarse, fine, relative change)`.
pub fn convergence(coarse: &VirtualTestResult, fine: &VirtualTestResult) -> Vec<(String, f64, f64, f64)> {
    fine.values
        .iter()
        .chain(fine.info.iter())
        .filter_map(|(k, vf)| {
            let vc = coarse.value(k).or_else(|| coarse.info_value(k))?;
            let rel = if vf.abs() > 0.0 { vc / vf - 1.0 } else { f64::NAN };
            Some((k.clone(), vc, *vf, rel))
        })
        .collect()
}

/// Adds the coarse fidelity's values to `fine` as info keys `<key>_<fidelity>` and a note with
/// the relative changes (the convergence next to the result).
pub fn attach_convergence(fine: &mut VirtualTestResult, coarse: &VirtualTestResult, coarse_name: &str) {
    let rows = convergence(coarse, fine);
    let mut parts = Vec::new();
    for (k, vc, _, rel) in &rows {
        if fine.values.iter().any(|(kk, _)| kk == k) {
            fine.info.push((format!("{k}_{coarse_name}"), *vc));
            parts.push(format!("{k} {:+.1} %", rel * 100.0));
        }
    }
    if !parts.is_empty() {
        fine.notes.push(format!(
            "convergence: {coarse_name} fidelity vs this one: {}",
            parts.join(", ")
        ));
    }
}
