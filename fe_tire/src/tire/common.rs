//! Shared pieces of the tire's virtual tests: pressing the tire on a rigid surface to a load with
//! a displacement-controlled rim, mesh statistics, the rubber's loss factor as Rayleigh damping.

use super::{FeTire, MeshStats, TestOptions, Tire3d, Tire3dOptions};
pub(crate) use crate::vtest::{Timer, one_increment, progress, vtk};
use fe_engine::contact::RigidSurface;
use fe_engine::error::FeError;
use fe_engine::model::{Amplitude, PrescribedMotion};
use fe_engine::{Simulation, SolverOptions, StaticStep};

/// Mesh statistics of a simulation on a revolved tire.
pub(crate) fn stats(t3: &Tire3d, sim: &Simulation) -> MeshStats {
    let mut s = t3.stats.clone();
    s.nodes = sim.model.mesh.n_nodes();
    s.elements = sim.model.mesh.n_elements();
    s.equations = sim.n_equations();
    s
}

/// A tire pressed on a rigid surface by its rim (prescribed translation `−δ ẑ` of the rim,
/// the surface fixed), with the contact pair 0.
pub(crate) struct Pressed {
    pub sim: Simulation,
    /// Rim deflection from the touching position, m.
    pub delta: f64,
    /// Vertical contact force on the tire, N.
    pub fz: f64,
    /// `(δ, Fz)` of every converged stage.
    pub history: Vec<(f64, f64)>,
    /// Index of the rim motion in `sim.model.motions`.
    pub motion: usize,
}

impl Pressed {
    /// Moves the rim to deflection `delta` in one stage (pseudo-time +1).
    pub fn stage(&mut self, delta: f64, tol: f64) -> Result<(), FeError> {
        let t0 = self.sim.state.time;
        let t1 = t0 + 1.0;
        if let Amplitude::Table(tab) = &mut self.sim.model.motions[self.motion].translation_amplitude {
            tab.push((t1, delta));
        }
        let step = one_increment(&self.sim, t1, tol);
        self.sim.solve_static(&step, |_| Ok(()))?;
        self.delta = delta;
        self.fz = self.sim.contact_force(0)[2];
        self.history.push((delta, self.fz));
        Ok(())
    }

    /// Presses further until the vertical force reaches `load` (within `rel`): steps of
    /// `step` in deflection while far, then secant steps on the measured stiffness. A stage that
    /// does not converge is taken again from the state before it with the step halved (at most
    /// [`PRESS_HALVINGS`] times): on the Fine mesh at 18.911 kN a 6 mm stage with the patch in
    /// stick meets a non-positive pivot at 27 mm however far it cuts back, and 3 mm stages pass
    /// it. A press that converges at its first step is not changed by this.
    pub fn press_to_load(&mut self, load: f64, step: f64, rel: f64, tol: f64) -> Result<(), FeError> {
        let mut step = step;
        let mut halvings = 0;
        let mut k_est: Option<f64> = None;
        for _ in 0..200 {
            if (self.fz - load).abs() <= rel * load {
                return Ok(());
            }
            let next = match k_est {
                Some(k) if k > 0.0 => {
                    let d = (load - self.fz) / k;
                    self.delta + d.clamp(-step, step)
                }
                _ => self.delta + step,
            };
            let (d0, f0) = (self.delta, self.fz);
            let before = (
                self.sim.checkpoint(),
                self.sim.model.motions[self.motion].translation_amplitude.clone(),
            );
            match self.stage(next, tol) {
                Ok(()) => {}
                Err(FeError::NonConvergence { .. }) if halvings < PRESS_HALVINGS => {
                    self.sim.restore(&before.0)?;
                    self.sim.model.motions[self.motion].translation_amplitude = before.1;
                    step *= 0.5;
                    halvings += 1;
                    continue;
                }
                Err(e) => return Err(e),
            }
            if self.fz > 0.0 && f0 > 0.0 && (self.delta - d0).abs() > 1e-12 {
                k_est = Some((self.fz - f0) / (self.delta - d0));
            } else if self.fz > 0.0 {
                k_est = Some(self.fz / self.delta.max(1e-6) * 1.5);
            }
        }
        Err(FeError::InvalidModel(format!(
            "pressing the tire to {load:.0} N did not converge (at {:.0} N, deflection {:.4} m)",
            self.fz, self.delta
        )))
    }
}

/// How often a press halves its step after a stage that does not converge.
pub(crate) const PRESS_HALVINGS: usize = 2;

/// One static solve whose failure to converge within `step.max_iterations` is taken once
/// more from the state before it with [`STAGE_RETRY_ITERATIONS`] times the iterations. Why:
/// on the Fine mesh the stick stiffness stages of the rolling tests (the rim turned by 2 mrad
/// with the patch in stick) wander for ≈ 25 iterations while patch nodes switch between stick
/// and slip, then converge quadratically (relative residual 4.8e-5 → 1.0e-7 at the 30th
/// iteration, 18.911 kN), however far the increment is cut back. A stage that converges at its
/// first attempt is not changed by this.
pub(crate) fn solve_stage(sim: &mut Simulation, step: &StaticStep) -> Result<(), FeError> {
    let before = sim.checkpoint();
    match sim.solve_static(step, |_| Ok(())) {
        Err(FeError::NonConvergence { .. }) => {
            sim.restore(&before)?;
            let longer = StaticStep {
                max_iterations: step.max_iterations * STAGE_RETRY_ITERATIONS,
                ..step.clone()
            };
            sim.solve_static(&longer, |_| Ok(())).map(|_| ())
        }
        other => other.map(|_| ()),
    }
}

/// The factor on a retried stage's iterations ([`solve_stage`]).
pub(crate) const STAGE_RETRY_ITERATIONS: usize = 3;

/// Builds the pressing simulation: the 3D tire with the rim on a table-driven translation
/// along −z and `surface` as contact pair 0 (tire file's law). `extra` may add to the model.
pub(crate) fn pressed_model(
    t3: &Tire3d,
    surface: RigidSurface,
    extra: impl FnOnce(&mut fe_engine::Model) -> Result<(), FeError>,
) -> Result<Pressed, FeError> {
    let mut m = t3.model.clone();
    let nodes = t3.rim_nodes();
    m.motions.push(PrescribedMotion {
        nodes,
        center: t3.sets.hub,
        translation: [0.0, 0.0, -1.0],
        translation_amplitude: Amplitude::Table(vec![(0.0, 0.0)]),
        axis: [0.0, 1.0, 0.0],
        angle: 0.0,
        angle_amplitude: Amplitude::Constant,
    });
    let motion = m.motions.len() - 1;
    let law = t3.contact_law();
    m.contact_rigid("surface", &t3.sets.tread_surface, surface, law)?;
    extra(&mut m)?;
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.state.u = t3.u0.clone();
    Ok(Pressed {
        sim,
        delta: 0.0,
        fz: 0.0,
        history: vec![(0.0, 0.0)],
        motion,
    })
}

/// Deflection steps by fidelity, m.
pub(crate) fn deflection_step(opts: &TestOptions) -> f64 {
    match opts.fidelity {
        super::Fidelity::Quick => 0.004,
        super::Fidelity::Full | super::Fidelity::Fine => 0.003,
    }
}

/// The tire's 3D model with the default window (optionally extended forward).
pub(crate) fn tire3d(tire: &FeTire, ahead_deg: f64) -> Result<Tire3d, FeError> {
    tire.model_3d(&Tire3dOptions {
        window_ahead_deg: ahead_deg,
        ..Default::default()
    })
}

/// Solver description string for the results.
pub(crate) fn static_solver(desc: &str) -> String {
    format!("implicit static Newton (line search, cutback), faer sparse LLT (AMD), penalty contact; {desc}")
}

/// Sets the Rayleigh β of every section for a loss factor at frequency `f_hz`:
/// `β = η / (2π f)` with η the rubber loss factor (cord blocks: the cord loss factor).
/// A constant loss factor (hysteretic rubber) is stiffness-proportional damping only at one
/// frequency, so each transient uses the frequency of the mode it excites.
pub(crate) fn set_loss_frequency(m: &mut fe_engine::Model, desc: &super::TireDescription, f_hz: f64) {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    for s in m.sections.iter_mut() {
        let eta = if s.block.ends_with("_cords") {
            desc.damping.cord_loss_factor
        } else {
            desc.damping.loss_factor
        };
        s.beta = eta / w;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fe_engine::material::{MooneyRivlin, SolidMaterial};
    use fe_engine::mesh::{Mesh, linspace};
    use fe_engine::model::{Model, Section};

    /// A rubber cube stretched by 30 % in one increment with no cut-back allowed: Newton needs
    /// more than two iterations.
    fn stretched_cube() -> (Simulation, StaticStep) {
        let l = linspace(0.0, 0.1, 2);
        let mesh = Mesh::hex_grid(&l, &l, &l, "b");
        let mut m = Model::new(mesh);
        m.add_section(Section::solid(
            "b",
            SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(4e5, 1e5, 0.45, 1100.0)),
        ));
        m.fix("xmin", &[0]).unwrap();
        m.fix("ymin", &[1]).unwrap();
        m.fix("zmin", &[2]).unwrap();
        m.prescribe("xmax", 0, 0.03, Amplitude::ramp()).unwrap();
        let sim = Simulation::new(m, SolverOptions::default()).unwrap();
        let step = StaticStep {
            t_end: 1.0,
            dt: 1.0,
            dt_min: 1.0,
            dt_max: 1.0,
            max_iterations: 2,
            tolerance: 1e-10,
            line_search: true,
        };
        (sim, step)
    }

    #[test]
    fn a_stage_that_runs_out_of_iterations_is_taken_again_with_more() {
        let (mut direct, step) = stretched_cube();
        assert!(matches!(
            direct.solve_static(&step, |_| Ok(())),
            Err(FeError::NonConvergence { .. })
        ));
        // the retry starts from the state before the stage: the same state as one solve with
        // the retry's iterations from the start
        let (mut retried, _) = stretched_cube();
        solve_stage(&mut retried, &step).unwrap();
        let (mut longer, _) = stretched_cube();
        let more = StaticStep {
            max_iterations: step.max_iterations * STAGE_RETRY_ITERATIONS,
            ..step.clone()
        };
        longer.solve_static(&more, |_| Ok(())).unwrap();
        assert_eq!(retried.state.u, longer.state.u);
        assert_eq!(retried.state.time, 1.0);
    }
}
