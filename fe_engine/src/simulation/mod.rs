//! The simulation: DOF map (free, prescribed, rigid-body, tied), state, sparse pattern and
//! the parallel assembly of residual and tangent. The solvers ([`crate::solver`],
//! [`crate::dynamics`], [`crate::eigen`]) drive it.
//!
//! Equations: the free node DOFs, then the free generalized coordinates of the rigid bodies.
//! A node DOF `d` is tied to the equations by its *links* `u_d = Σ c_k q_k + ...`: one link
//! `(eq, 1)` for a free DOF; for a rigid-body node `∂u/∂T = I`, `∂u/∂θ = a × R(θ)(X − c)`;
//! none for a prescribed DOF. Element quantities are assembled through these links:
//! `R = Tᵀ r`, `K = Tᵀ k T + Σ_i r_i · ∂²u_i/∂θ²` (the last term exact for one fixed axis).

mod assembly;

use crate::contact::SlaveState;
use crate::element::{
    GaussStress, Inverted, MembraneGeom, MembraneStress, SolidGeom, SolidOut, SolidScratch, membrane_element,
    membrane_mass, solid_element, solid_mass,
};
use crate::error::{FeError, Result};
pub use crate::linsolve::NonsymmetricSolve;
use crate::linsolve::{IterationMatrix, LinearSolver, RankOne, SolveWork};
use crate::material::{History, N_HIST};
use crate::mesh::{Block, ElementKind};
use crate::model::{Model, SectionKind};
use crate::sparse::{Ordering, SparsePattern, SplitMatrix, SymMatrix};
use assembly::{NO_POS, SCATTER_SWAP, nodes_pos};
use nalgebra::{Rotation3, Unit, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

/// Mass matrix type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MassKind {
    #[default]
    Consistent,
    /// Row-sum lumped.
    Lumped,
}

/// Options of the linear algebra and assembly.
#[derive(Clone, Debug, Default)]
pub struct SolverOptions {
    pub ordering: Ordering,
    pub mass: MassKind,
    /// How a non-symmetric tangent is solved.
    pub nonsymmetric: NonsymmetricSolve,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum DofKind {
    Free(usize),
    Prescribed,
    Rigid(usize),
    Tied(usize),
}

#[derive(Clone, Copy, Debug)]
enum PrescSrc {
    Dirichlet(usize),
    Motion(usize),
}

/// Links of a node DOF to the equations (at most 4: a rigid body's coordinates).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Links {
    pub n: u8,
    pub eq: [u32; 4],
    pub c: [f64; 4],
}

impl Links {
    fn one(eq: usize) -> Self {
        Links {
            n: 1,
            eq: [eq as u32, 0, 0, 0],
            c: [1.0, 0.0, 0.0, 0.0],
        }
    }
}

pub(crate) enum ElemGeom {
    Solid(SolidGeom),
    Membrane(MembraneGeom),
}

pub(crate) struct BlockData {
    pub section: usize,
    pub nd: usize,
    pub ngp: usize,
    pub geoms: Vec<ElemGeom>,
    /// Element node-DOF indices, `nd` per element.
    pub dofs: Vec<usize>,
    pub fe: Vec<f64>,
    /// Element matrices, `ke_stride()` per element: the tangent (non-symmetric when the
    /// material's is), then for such a material the symmetric preconditioner matrix.
    pub ke: Vec<f64>,
    /// The section's material has a non-symmetric tangent.
    pub unsym: bool,
    /// Per element, when a transient's tangent is assembled for a damped section: the
    /// directional derivative `(K_e(u + εv) − K_e(u))/ε` of the element tangent along the
    /// velocity (one value per element otherwise; see [`Simulation::assemble`]).
    pub kdv: Vec<f64>,
    pub me: Vec<f64>,
    pub hist: Vec<History>,
    pub hist_trial: Vec<History>,
}

impl BlockData {
    /// Length of one element's slot in `ke`.
    pub fn ke_stride(&self) -> usize {
        self.nd * self.nd * if self.unsym { 2 } else { 1 }
    }
}

/// Kinematic state (node-DOF vectors and rigid-body coordinates).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct State {
    pub time: f64,
    /// Displacements, node-major (`ndf` per node).
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    /// Rigid-body coordinates `(T_x, T_y, T_z, θ)` and their rates.
    pub q: Vec<[f64; 4]>,
    pub qv: Vec<[f64; 4]>,
    pub qa: Vec<[f64; 4]>,
}

/// Coefficients of the effective system `cm M + ck (K + cc C)` and the residual
/// `M a + ck g(u, v, t) − (ck − 1) g_n`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Coeffs {
    pub cm: f64,
    pub ck: f64,
    pub cc: f64,
    pub dynamic: bool,
    /// A transient's tangent gets the Rayleigh force's `(∂K_e/∂u)[v]` term ([`kdv_wanted`];
    /// Newton sets it once the iterate is near the solution).
    pub damping_derivative: bool,
}

impl Coeffs {
    pub fn stat() -> Self {
        Coeffs {
            cm: 0.0,
            ck: 1.0,
            cc: 0.0,
            dynamic: false,
            damping_derivative: false,
        }
    }
}

/// Output of an assembly.
pub(crate) struct Assembled {
    /// Residual in equation space.
    pub r_eq: Vec<f64>,
    /// `g = f_int + f_contact + C v − f_ext` (node space).
    pub g_node: Vec<f64>,
    /// Scale of the forces (for relative convergence).
    pub force_scale: f64,
    /// `K_fp · Δu_p` when asked.
    pub kp: Option<Vec<f64>>,
}

/// The simulation object: model, equations, state, matrices and factorization.
pub struct Simulation {
    pub model: Model,
    pub options: SolverOptions,
    pub(crate) ndf: usize,
    pub(crate) kinds: Vec<DofKind>,
    presc: Vec<(usize, PrescSrc)>,
    pub(crate) rigid_eq: Vec<[Option<usize>; 4]>,
    pub(crate) n_eq: usize,
    pub(crate) blocks: Vec<BlockData>,
    /// Converged state.
    pub state: State,
    pub(crate) trial: State,
    pub(crate) contact_state: Vec<Vec<SlaveState>>,
    pub(crate) pattern: Arc<SparsePattern>,
    /// The factorizations and the LU reuse ([`LinearSolver`]).
    pub(crate) linear: LinearSolver,
    pub(crate) kmat: SymMatrix,
    /// When a material's tangent is not symmetric (non-associative Drucker–Prager, Cam-clay):
    /// the tangent is `kmat + kcorr`. For the sparse LU (default) `kmat` holds the element
    /// matrices' symmetric parts and `kcorr` the rest ([`symmetric_part_into`]); for GMRES,
    /// `kmat` is assembled with the materials' symmetric positive semi-definite preconditioner
    /// tangents and `kcorr` the rest, and GMRES on `kmat + kcorr` is preconditioned by `kmat`'s
    /// factorization ([`Self::factor_and_solve`]).
    pub(crate) kcorr: Option<SplitMatrix>,
    pub(crate) links: Vec<Links>,
    /// Per block, the element matrices' positions in the pattern's value array
    /// ([`Self::element_positions`], rebuilt with the pattern).
    scatter_pos: Vec<Vec<u32>>,
    /// Node-space residual of the last converged state (reactions at prescribed DOFs).
    pub residual: Vec<f64>,
    /// Last converged `g` (HHT history term).
    pub(crate) g_committed: Vec<f64>,
    base_groups: Vec<Vec<usize>>,
    extra_pairs: Vec<(usize, usize)>,
    /// Counters: assemblies, factorizations, symbolic factorizations.
    pub stats: Stats,
    /// Round-off level of the internal forces, `10³ ε_mach · max(modulus · element area)`:
    /// residuals below it count as converged whatever the load level.
    pub(crate) force_floor: f64,
    /// Rank-one terms `u vᵀ` (equation space, sparse) of the iteration matrix beyond the
    /// symmetric `kmat`, from the last tangent assembly: the slip coupling of chattering
    /// contact nodes (`contact::CHATTER_SWITCHES`), applied by `factor_and_solve_corrected`.
    pub(crate) low_rank: Vec<RankOne>,
}

/// A converged state of a `Simulation` with its history (`Simulation::checkpoint`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    state: State,
    contact_state: Vec<Vec<SlaveState>>,
    hist: Vec<Vec<History>>,
    residual: Vec<f64>,
    g_committed: Vec<f64>,
    /// The equation pairs the contact connectivity had added to the sparsity pattern: a
    /// simulation built again and restored gets the same pattern, hence the same fill-reducing
    /// ordering and round-off, so it continues exactly as the one the checkpoint was taken of.
    extra_pairs: Vec<(usize, usize)>,
}

/// Work counters.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    pub assemblies: usize,
    pub factorizations: usize,
    pub symbolic: usize,
    pub newton_iterations: usize,
    pub increments: usize,
    pub cutbacks: usize,
    /// Newton iterations of the increments that failed and were cut back (part of
    /// `newton_iterations`): the work a step size too large for the problem wastes.
    pub failed_iterations: usize,
    /// GMRES iterations of the non-symmetric solves.
    pub krylov_iterations: usize,
    /// Sparse LU factorizations of non-symmetric tangents.
    pub lu_factorizations: usize,
    /// Non-symmetric solves by GMRES preconditioned with an earlier LU (no factorization).
    pub lu_reuses: usize,
    /// Reuses of an earlier LU that did not converge within `LU_REUSE_MAX_ITERATIONS` (the
    /// solve then factorized): their GMRES iterations are the reuse's cost.
    pub lu_reuse_failures: usize,
}

impl Stats {
    /// Adds the work of linear solves.
    fn add(&mut self, w: SolveWork) {
        self.factorizations += w.factorizations;
        self.krylov_iterations += w.krylov_iterations;
        self.lu_factorizations += w.lu_factorizations;
        self.lu_reuses += w.lu_reuses;
        self.lu_reuse_failures += w.lu_reuse_failures;
    }
}

/// The node DOFs' kinds before the equations are numbered: prescribed (Dirichlet conditions
/// and prescribed motions, with where each value comes from), rigid-body, tied or free. A DOF
/// claimed by two different constraints is an error.
struct DofMap {
    kinds: Vec<DofKind>,
    presc: Vec<(usize, PrescSrc)>,
    /// What constrains each DOF (for the error message of a second claim).
    owner: Vec<Option<String>>,
    ndf: usize,
}

impl DofMap {
    /// Classifies the DOFs of `model`: Dirichlet conditions, prescribed motions, rigid bodies,
    /// ties (whose masters must not be tied themselves), in this order.
    fn new(model: &Model) -> Result<Self> {
        let ndf = model.ndf();
        let ndof = model.mesh.n_nodes() * ndf;
        let mut map = DofMap {
            kinds: vec![DofKind::Free(usize::MAX); ndof],
            presc: Vec::new(),
            owner: vec![None; ndof],
            ndf,
        };
        map.prescribe(model)?;
        map.rigid_bodies(model)?;
        map.ties(model)?;
        Ok(map)
    }

    /// Records that `what` constrains DOF `d`.
    fn claim(&mut self, d: usize, what: String) -> Result<()> {
        if let Some(o) = &self.owner[d]
            && *o != what
        {
            return Err(FeError::InvalidModel(format!(
                "node {} component {} is constrained twice ({o} and {what})",
                d / self.ndf,
                d % self.ndf
            )));
        }
        self.owner[d] = Some(what);
        Ok(())
    }

    /// The Dirichlet conditions (a later one overrides an earlier one on the same DOF) and the
    /// prescribed motions.
    fn prescribe(&mut self, model: &Model) -> Result<()> {
        let ndf = self.ndf;
        for (i, dbc) in model.dirichlet.iter().enumerate() {
            for &n in &dbc.nodes {
                let d = n * ndf + dbc.component;
                if matches!(self.kinds[d], DofKind::Prescribed) {
                    // a later prescription overrides an earlier one on the same DOF
                    self.presc.retain(|(pd, _)| *pd != d);
                }
                self.claim(d, "prescribed".into())?;
                self.kinds[d] = DofKind::Prescribed;
                self.presc.push((d, PrescSrc::Dirichlet(i)));
            }
        }
        for (i, m) in model.motions.iter().enumerate() {
            for &n in &m.nodes {
                for c in 0..ndf {
                    let d = n * ndf + c;
                    self.claim(d, format!("prescribed motion {i}"))?;
                    self.kinds[d] = DofKind::Prescribed;
                    self.presc.push((d, PrescSrc::Motion(i)));
                }
            }
        }
        Ok(())
    }

    /// The rigid bodies' nodes (rotations only in 3D).
    fn rigid_bodies(&mut self, model: &Model) -> Result<()> {
        let (ndf, nn) = (self.ndf, model.mesh.n_nodes());
        for (b, rb) in model.rigid_bodies.iter().enumerate() {
            if ndf != 3 && rb.rotation_axis.is_some() {
                return Err(FeError::InvalidModel(format!(
                    "rigid body `{}`: rotations need a 3D model",
                    rb.name
                )));
            }
            for &n in &rb.nodes {
                if n >= nn {
                    return Err(FeError::InvalidModel(format!(
                        "rigid body `{}`: node {n} does not exist",
                        rb.name
                    )));
                }
                for c in 0..ndf {
                    let d = n * ndf + c;
                    self.claim(d, format!("rigid body `{}`", rb.name))?;
                    self.kinds[d] = DofKind::Rigid(b);
                }
            }
        }
        Ok(())
    }

    /// The ties `(slave, master)`: every component of the slave follows the master's.
    fn ties(&mut self, model: &Model) -> Result<()> {
        let (ndf, nn) = (self.ndf, model.mesh.n_nodes());
        for &(s, m) in &model.ties {
            if s >= nn || m >= nn {
                return Err(FeError::InvalidModel(format!("tie ({s}, {m}): node does not exist")));
            }
            for c in 0..ndf {
                let d = s * ndf + c;
                self.claim(d, "tie".into())?;
                self.kinds[d] = DofKind::Tied(m * ndf + c);
            }
        }
        for d in 0..self.kinds.len() {
            if let DofKind::Tied(t) = self.kinds[d]
                && matches!(self.kinds[t], DofKind::Tied(_))
            {
                return Err(FeError::InvalidModel(format!(
                    "tie chain at node {}: a tie master is itself tied",
                    d / ndf
                )));
            }
        }
        Ok(())
    }
}

/// Numbers the equations: the free node DOFs in node order, then per rigid body its free
/// translations and its rotation. Returns the number of equations and the rigid bodies'
/// equations `(T_x, T_y, T_z, θ)`; a model without unknowns is an error.
fn number_equations(model: &Model, kinds: &mut [DofKind]) -> Result<(usize, Vec<[Option<usize>; 4]>)> {
    let ndf = model.ndf();
    let mut n_eq = 0;
    for k in kinds.iter_mut() {
        if let DofKind::Free(e) = k {
            *e = n_eq;
            n_eq += 1;
        }
    }
    let mut rigid_eq = Vec::new();
    for rb in &model.rigid_bodies {
        let mut e = [None; 4];
        for (k, ek) in e.iter_mut().enumerate().take(3) {
            if rb.free_translation[k] && k < ndf {
                *ek = Some(n_eq);
                n_eq += 1;
            }
        }
        if rb.rotation_axis.is_some() {
            e[3] = Some(n_eq);
            n_eq += 1;
        }
        rigid_eq.push(e);
    }
    if n_eq == 0 {
        return Err(FeError::InvalidModel("the model has no unknowns".into()));
    }
    Ok((n_eq, rigid_eq))
}

/// One element block's data: the reference geometry of each element (an inverted or
/// degenerate element is an error), the element DOFs, the work arrays and the Gauss points'
/// history (with the initial stress, [`initial_stress_history`]).
fn block_data(model: &Model, b: &Block) -> Result<BlockData> {
    let ndf = model.ndf();
    let si = model.sections.iter().position(|s| s.block == b.name).unwrap();
    let sec = &model.sections[si];
    let mut geoms = Vec::with_capacity(b.len());
    let nd = b.kind.nodes() * ndf;
    let mut dofs = Vec::with_capacity(b.len() * nd);
    for e in 0..b.len() {
        let el = b.element(e);
        let x: Vec<[f64; 3]> = el.iter().map(|&n| model.mesh.nodes[n]).collect();
        let g = match &sec.kind {
            SectionKind::Solid { .. } => SolidGeom::new(b.kind, &x).map(ElemGeom::Solid),
            SectionKind::Membrane { direction, .. } => {
                MembraneGeom::new(b.kind, &x, *direction).map(ElemGeom::Membrane)
            }
        };
        let g = g.map_err(|Inverted { det }| {
            FeError::InvalidMesh(format!(
                "block `{}` element {e}: degenerate or inverted (Jacobian {det:.3e})",
                b.name
            ))
        })?;
        geoms.push(g);
        for &n in el {
            for c in 0..ndf {
                dofs.push(n * ndf + c);
            }
        }
    }
    let ngp = match geoms.first() {
        Some(ElemGeom::Solid(g)) => g.n_gp,
        Some(ElemGeom::Membrane(g)) => g.n_gp,
        None => 0,
    };
    let ne = b.len();
    let unsym = matches!(&sec.kind, SectionKind::Solid { material, .. } if !material.symmetric_tangent());
    let hist = initial_stress_history(model, b, si, ngp)?;
    Ok(BlockData {
        section: si,
        nd,
        ngp,
        geoms,
        dofs,
        fe: vec![0.0; ne * nd],
        ke: vec![0.0; ne * nd * nd * if unsym { 2 } else { 1 }],
        unsym,
        kdv: vec![0.0; ne],
        me: Vec::new(),
        hist_trial: hist.clone(),
        hist,
    })
}

/// The Gauss points' history of block `b` (section `si`, `ngp` points per element): zero, but
/// for an initial stress σ₀ on the block the initial plastic strain `εᵖ₀ = −ℂ⁻¹σ₀` that makes
/// the unloaded state carry σ₀ (principal axes x, y, z; σ₀ at the element's mean height). An
/// initial stress needs a plastic solid.
fn initial_stress_history(model: &Model, b: &Block, si: usize, ngp: usize) -> Result<Vec<History>> {
    let ne = b.len();
    let mut hist = vec![[0.0; N_HIST]; ne * ngp];
    for is in model.initial_stress.iter().filter(|i| i.block == b.name) {
        let material = match &model.sections[si].kind {
            SectionKind::Solid { material, .. } if material.has_history() => material,
            _ => {
                return Err(FeError::InvalidModel(format!(
                    "initial stress on block `{}`: needs a plastic solid (its history carries the initial elastic strain)",
                    b.name
                )));
            }
        };
        let (g, k) = material.small_strain_moduli();
        for e in 0..ne {
            let el = b.element(e);
            let xv = el.iter().map(|&n| model.mesh.nodes[n][is.vertical]).sum::<f64>() / el.len() as f64;
            let sig = is.stress(xv);
            let mean = (sig[0] + sig[1] + sig[2]) / 3.0;
            // εᵖ₀ = −ℂ⁻¹σ₀ = −(dev σ₀ / 2G + tr σ₀ / 9K · I); principal axes = x, y, z
            for h in &mut hist[e * ngp..(e + 1) * ngp] {
                for c in 0..3 {
                    h[c] = -((sig[c] - mean) / (2.0 * g) + mean / (3.0 * k));
                }
            }
        }
    }
    Ok(hist)
}

impl State {
    /// The state at rest at t = 0: every displacement, velocity and acceleration zero.
    fn at_rest(ndof: usize, n_rigid: usize) -> Self {
        State {
            time: 0.0,
            u: vec![0.0; ndof],
            v: vec![0.0; ndof],
            a: vec![0.0; ndof],
            q: vec![[0.0; 4]; n_rigid],
            qv: vec![[0.0; 4]; n_rigid],
            qa: vec![[0.0; 4]; n_rigid],
        }
    }
}

impl Simulation {
    /// Validates the model, numbers the equations and computes the sparsity pattern and the
    /// symbolic factorization.
    pub fn new(model: Model, options: SolverOptions) -> Result<Self> {
        model.validate()?;
        let ndf = model.ndf();
        let nn = model.mesh.n_nodes();
        let ndof = nn * ndf;
        let DofMap { mut kinds, presc, .. } = DofMap::new(&model)?;
        let (n_eq, rigid_eq) = number_equations(&model, &mut kinds)?;
        let blocks = model
            .mesh
            .blocks
            .iter()
            .map(|b| block_data(&model, b))
            .collect::<Result<Vec<_>>>()?;
        let nb = model.rigid_bodies.len();
        let state = State::at_rest(ndof, nb);
        let contact_state = model
            .contacts
            .iter()
            .map(|c| vec![SlaveState::default(); c.slave_nodes.len()])
            .collect();
        let mut sim = Simulation {
            options,
            ndf,
            kinds,
            presc,
            rigid_eq,
            n_eq,
            blocks,
            trial: state.clone(),
            state,
            contact_state,
            pattern: Arc::new(SparsePattern {
                n: 0,
                col_ptr: vec![0],
                row_idx: vec![],
            }),
            linear: LinearSolver::new(),
            kmat: SymMatrix {
                pattern: Arc::new(SparsePattern {
                    n: 0,
                    col_ptr: vec![0],
                    row_idx: vec![],
                }),
                values: vec![],
            },
            kcorr: None,
            links: vec![Links::default(); ndof],
            scatter_pos: Vec::new(),
            residual: vec![0.0; ndof],
            g_committed: vec![0.0; ndof + 4 * nb],
            base_groups: Vec::new(),
            extra_pairs: Vec::new(),
            stats: Stats::default(),
            force_floor: 0.0,
            low_rank: Vec::new(),
            model,
        };
        sim.force_floor = sim.compute_force_floor();
        sim.build_base_groups();
        sim.rebuild_pattern()?;
        // the initial state satisfies the prescribed values at t = 0
        let mut u = sim.state.u.clone();
        sim.apply_prescribed(0.0, &mut u);
        sim.state.u = u;
        let mut st = sim.state.clone();
        sim.update_dependent(&mut st);
        sim.state = st;
        sim.trial = sim.state.clone();
        Ok(sim)
    }

    fn compute_force_floor(&self) -> f64 {
        let mut f: f64 = 0.0;
        for b in &self.blocks {
            let sec = &self.model.sections[b.section];
            for g in &b.geoms {
                let v = match (g, &sec.kind) {
                    (ElemGeom::Solid(g), SectionKind::Solid { material, .. }) => {
                        let (mu, k) = material.small_strain_moduli();
                        (3.0 * k).max(2.0 * mu) * g.volume().abs().powf(2.0 / 3.0)
                    }
                    (ElemGeom::Membrane(g), SectionKind::Membrane { material, .. }) => {
                        let d = material.resultant_tangent();
                        d[(0, 0)].max(d[(1, 1)]) * g.area().abs().sqrt()
                    }
                    _ => 0.0,
                };
                f = f.max(v);
            }
        }
        1e3 * f64::EPSILON * f
    }

    /// Number of equations.
    pub fn n_equations(&self) -> usize {
        self.n_eq
    }

    /// Equation-space tangent from the last assembly.
    pub fn tangent(&self) -> &SymMatrix {
        &self.kmat
    }

    /// Nodes DOFs per node.
    pub fn ndf(&self) -> usize {
        self.ndf
    }

    /// Human-readable name of equation `eq` (node and component, or rigid-body coordinate).
    pub fn equation_name(&self, eq: usize) -> String {
        for (d, k) in self.kinds.iter().enumerate() {
            if *k == DofKind::Free(eq) {
                let n = d / self.ndf;
                let x = self.model.mesh.nodes[n];
                return format!(
                    "node {n} component {} (at {:.3}, {:.3}, {:.3} m)",
                    d % self.ndf,
                    x[0],
                    x[1],
                    x[2]
                );
            }
        }
        for (b, eqs) in self.rigid_eq.iter().enumerate() {
            for (k, e) in eqs.iter().enumerate() {
                if *e == Some(eq) {
                    return format!(
                        "rigid body `{}` coordinate {}",
                        self.model.rigid_bodies[b].name,
                        ["T_x", "T_y", "T_z", "θ"][k]
                    );
                }
            }
        }
        format!("equation {eq}")
    }

    /// Explanation appended to a failure when the tangent was not positive definite.
    pub(crate) fn indefinite_note(&self) -> String {
        match self.linear.numeric.as_ref().and_then(|n| n.non_positive_pivot()) {
            Some(eq) => format!(
                "; the tangent is not positive definite (first non-positive pivot at {}): an unsupported rigid-body mode, buckling or a material instability",
                self.equation_name(eq)
            ),
            None => String::new(),
        }
    }

    /// Equations each node DOF of a rigid body may link to.
    fn static_eqs(&self, d: usize) -> Vec<usize> {
        match self.kinds[d] {
            DofKind::Free(e) => vec![e],
            DofKind::Prescribed => vec![],
            DofKind::Rigid(b) => self.rigid_eq[b].iter().flatten().copied().collect(),
            DofKind::Tied(t) => self.static_eqs(t),
        }
    }

    fn build_base_groups(&mut self) {
        let mut groups = Vec::new();
        for b in &self.blocks {
            for e in 0..b.geoms.len() {
                let mut g: Vec<usize> = b.dofs[e * b.nd..(e + 1) * b.nd]
                    .iter()
                    .flat_map(|&d| self.static_eqs(d))
                    .collect();
                g.sort_unstable();
                g.dedup();
                groups.push(g);
            }
        }
        let ndf = self.ndf;
        for n in 0..self.model.mesh.n_nodes() {
            let mut g: Vec<usize> = (0..ndf).flat_map(|c| self.static_eqs(n * ndf + c)).collect();
            g.sort_unstable();
            g.dedup();
            groups.push(g);
        }
        for s in &self.model.springs {
            let mut g: Vec<usize> = (0..ndf).flat_map(|c| self.static_eqs(s.a * ndf + c)).collect();
            if let Some(b) = s.b {
                g.extend((0..ndf).flat_map(|c| self.static_eqs(b * ndf + c)));
            }
            g.sort_unstable();
            g.dedup();
            groups.push(g);
        }
        for r in &self.rigid_eq {
            groups.push(r.iter().flatten().copied().collect());
        }
        self.base_groups = groups;
    }

    pub(crate) fn rebuild_pattern(&mut self) -> Result<()> {
        let p = SparsePattern::from_groups(
            self.n_eq,
            self.base_groups.iter().map(|g| g.as_slice()),
            &self.extra_pairs,
        );
        self.pattern = Arc::new(p);
        self.kmat = SymMatrix::zeros(self.pattern.clone());
        let unsym = self
            .model
            .sections
            .iter()
            .any(|s| matches!(&s.kind, SectionKind::Solid { material, .. } if !material.symmetric_tangent()));
        self.kcorr = unsym.then(|| SplitMatrix::zeros(self.pattern.clone()));
        self.linear
            .set_lu_pattern(&self.pattern, self.n_eq, unsym, self.options.nonsymmetric)?;
        self.scatter_pos = self.element_positions();
        self.linear.set_symbolic(&self.pattern, &self.options.ordering)?;
        self.stats.symbolic += 1;
        Ok(())
    }

    /// For each block, the position in the pattern's value array of every upper-triangle entry
    /// (i ≤ j, row order) of each element's matrix, [`SCATTER_SWAP`] set when the equations are
    /// in the opposite order (eq_i > eq_j); [`NO_POS`] when a DOF is not a free equation's
    /// (prescribed, rigid, tied to a rigid body: [`scatter_cached`] goes through the links), or
    /// both DOFs are the same equation's. Empty (no cache) for a pattern beyond 2³¹ entries.
    fn element_positions(&self) -> Vec<Vec<u32>> {
        if self.pattern.nnz() >= SCATTER_SWAP as usize {
            return Vec::new();
        }
        let eq = |d: usize| match self.kinds[d] {
            DofKind::Free(e) => Some(e),
            DofKind::Tied(t) => match self.kinds[t] {
                DofKind::Free(e) => Some(e),
                _ => None,
            },
            _ => None,
        };
        self.blocks
            .iter()
            .map(|b| {
                let nd = b.nd;
                let mut pos = Vec::with_capacity(b.geoms.len() * nd * (nd + 1) / 2);
                for ed in b.dofs.chunks(nd) {
                    for i in 0..nd {
                        for j in i..nd {
                            let p = match (eq(ed[i]), eq(ed[j])) {
                                (Some(a), Some(c)) if a != c || i == j => match self.pattern.position(a, c) {
                                    Some(p) => p as u32 | if a > c { SCATTER_SWAP } else { 0 },
                                    None => NO_POS,
                                },
                                _ => NO_POS,
                            };
                            pos.push(p);
                        }
                    }
                }
                pos
            })
            .collect()
    }

    /// Prescribed values at time `t` written into `u`.
    pub(crate) fn apply_prescribed(&self, t: f64, u: &mut [f64]) {
        let ndf = self.ndf;
        for &(d, src) in &self.presc {
            let n = d / ndf;
            let c = d % ndf;
            u[d] = match src {
                PrescSrc::Dirichlet(i) => {
                    let b = &self.model.dirichlet[i];
                    b.value * b.amplitude.at(t)
                }
                PrescSrc::Motion(i) => {
                    let m = &self.model.motions[i];
                    let s = m.translation_amplitude.at(t);
                    let ang = m.angle * m.angle_amplitude.at(t);
                    let x = self.model.mesh.nodes[n];
                    let r0 = Vector3::new(x[0] - m.center[0], x[1] - m.center[1], x[2] - m.center[2]);
                    let ax = Vector3::from(m.axis);
                    let rot = if ax.norm() > 0.0 && ang != 0.0 {
                        Rotation3::from_axis_angle(&Unit::new_normalize(ax), ang) * r0 - r0
                    } else {
                        Vector3::zeros()
                    };
                    m.translation[c] * s + rot[c]
                }
            };
        }
    }

    /// Rotated arm `R(θ)(X − c)` of a rigid node.
    fn rigid_arm(&self, b: usize, node: usize, theta: f64) -> (Vector3<f64>, Vector3<f64>) {
        let rb = &self.model.rigid_bodies[b];
        let x = self.model.mesh.nodes[node];
        let r0 = Vector3::new(x[0] - rb.center[0], x[1] - rb.center[1], x[2] - rb.center[2]);
        match rb.rotation_axis {
            Some(a) => {
                let ax = Unit::new_normalize(Vector3::from(a));
                (Rotation3::from_axis_angle(&ax, theta) * r0, ax.into_inner())
            }
            None => (r0, Vector3::zeros()),
        }
    }

    /// Recomputes rigid-body and tied node DOFs (u, v, a) from the independent ones.
    pub(crate) fn update_dependent(&self, st: &mut State) {
        let ndf = self.ndf;
        for (b, rb) in self.model.rigid_bodies.iter().enumerate() {
            let q = st.q[b];
            let qv = st.qv[b];
            let qa = st.qa[b];
            for &n in &rb.nodes {
                let (arm, ax) = self.rigid_arm(b, n, q[3]);
                let x = self.model.mesh.nodes[n];
                let r0 = Vector3::new(x[0] - rb.center[0], x[1] - rb.center[1], x[2] - rb.center[2]);
                let t1 = ax.cross(&arm);
                let t2 = ax.cross(&t1);
                for c in 0..ndf {
                    st.u[n * ndf + c] = q[c] + arm[c] - r0[c];
                    st.v[n * ndf + c] = qv[c] + t1[c] * qv[3];
                    st.a[n * ndf + c] = qa[c] + t1[c] * qa[3] + t2[c] * qv[3] * qv[3];
                }
            }
        }
        for d in 0..self.kinds.len() {
            if let DofKind::Tied(t) = self.kinds[d] {
                st.u[d] = st.u[t];
                st.v[d] = st.v[t];
                st.a[d] = st.a[t];
            }
        }
    }

    /// Adds an equation-space increment to the independent unknowns of `st`.
    pub(crate) fn add_increment(&self, st: &mut State, du: &[f64], s: f64) {
        for d in 0..self.kinds.len() {
            if let DofKind::Free(e) = self.kinds[d] {
                st.u[d] += s * du[e];
            }
        }
        for (b, eqs) in self.rigid_eq.iter().enumerate() {
            for (k, e) in eqs.iter().enumerate() {
                if let Some(e) = *e {
                    st.q[b][k] += s * du[e];
                }
            }
        }
    }

    fn compute_links(&mut self, st: &State) {
        let ndf = self.ndf;
        for d in 0..self.kinds.len() {
            self.links[d] = match self.kinds[d] {
                DofKind::Free(e) => Links::one(e),
                DofKind::Prescribed => Links::default(),
                DofKind::Tied(_) => Links::default(), // resolved below
                DofKind::Rigid(b) => {
                    let n = d / ndf;
                    let c = d % ndf;
                    let (arm, ax) = self.rigid_arm(b, n, st.q[b][3]);
                    let t1 = ax.cross(&arm);
                    let mut l = Links::default();
                    for k in 0..3 {
                        if let Some(e) = self.rigid_eq[b][k]
                            && k == c
                        {
                            l.eq[l.n as usize] = e as u32;
                            l.c[l.n as usize] = 1.0;
                            l.n += 1;
                        }
                    }
                    if let Some(e) = self.rigid_eq[b][3] {
                        l.eq[l.n as usize] = e as u32;
                        l.c[l.n as usize] = t1[c];
                        l.n += 1;
                    }
                    l
                }
            };
        }
        for d in 0..self.kinds.len() {
            if let DofKind::Tied(t) = self.kinds[d] {
                self.links[d] = self.links[t];
            }
        }
    }

    pub(crate) fn compute_links_public(&mut self, st: &State) {
        self.compute_links(st);
    }

    /// Maps an equation-space vector to node DOFs through the current links.
    pub(crate) fn eq_to_node(&self, x: &[f64]) -> Vec<f64> {
        self.links
            .iter()
            .map(|l| (0..l.n as usize).map(|k| l.c[k] * x[l.eq[k] as usize]).sum())
            .collect()
    }

    /// Computes and caches element mass matrices.
    pub(crate) fn ensure_mass(&mut self) {
        let lumped = self.options.mass == MassKind::Lumped;
        for b in self.blocks.iter_mut() {
            if !b.me.is_empty() || b.geoms.is_empty() {
                continue;
            }
            let nd = b.nd;
            let sec = &self.model.sections[b.section];
            let mut me = vec![0.0; b.geoms.len() * nd * nd];
            me.par_chunks_mut(nd * nd).zip(b.geoms.par_iter()).for_each(|(m, g)| {
                match (g, &sec.kind) {
                    (ElemGeom::Solid(g), SectionKind::Solid { material, .. }) => solid_mass(g, material.density(), m),
                    (ElemGeom::Membrane(g), SectionKind::Membrane { material, .. }) => {
                        membrane_mass(g, material.density * material.thickness, m)
                    }
                    _ => {}
                }
                if lumped {
                    for i in 0..nd {
                        let s: f64 = (0..nd).map(|j| m[i * nd + j]).sum();
                        for j in 0..nd {
                            m[i * nd + j] = 0.0;
                        }
                        m[i * nd + i] = s;
                    }
                }
            });
            b.me = me;
        }
    }

    /// Solves `K x = b` with the current tangent ([`LinearSolver::factor_and_solve`]).
    pub(crate) fn factor_and_solve(&mut self, rhs: &mut [f64]) -> Result<()> {
        self.linear_solve(false, rhs)
    }

    /// Solves `(K + Σ u vᵀ) x = b` with the rank-one terms
    /// ([`LinearSolver::factor_and_solve_corrected`]).
    pub(crate) fn factor_and_solve_corrected(&mut self, rhs: &mut [f64]) -> Result<()> {
        self.linear_solve(true, rhs)
    }

    /// One linear solve with the last tangent assembly's iteration matrix, its work counted.
    fn linear_solve(&mut self, corrected: bool, rhs: &mut [f64]) -> Result<()> {
        let mut work = SolveWork::default();
        let a = IterationMatrix {
            kmat: &self.kmat,
            kcorr: self.kcorr.as_ref(),
            low_rank: &self.low_rank,
        };
        let (pattern, mode) = (&self.pattern, self.options.nonsymmetric);
        let r = match corrected {
            false => self.linear.factor_and_solve(a, pattern, mode, rhs, &mut work),
            true => self.linear.factor_and_solve_corrected(a, pattern, mode, rhs, &mut work),
        };
        self.stats.add(work);
        r
    }

    /// Commits the trial state (history, contact tractions).
    pub(crate) fn commit(&mut self, st: State) {
        for b in self.blocks.iter_mut() {
            b.hist.copy_from_slice(&b.hist_trial);
        }
        for cs in self.contact_state.iter_mut() {
            for s in cs.iter_mut() {
                s.traction = s.trial;
            }
        }
        self.state = st;
    }

    /// A copy of the converged state and of everything that carries history (the elements'
    /// plastic history, the contact states, the last residual): `restore` continues from it as
    /// if nothing had been solved since. The model (amplitudes, springs, loads) is not part of
    /// it.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            state: self.state.clone(),
            contact_state: self.contact_state.clone(),
            hist: self.blocks.iter().map(|b| b.hist.clone()).collect(),
            residual: self.residual.clone(),
            g_committed: self.g_committed.clone(),
            extra_pairs: self.extra_pairs.clone(),
        }
    }

    /// Whether `c` has this simulation's sizes (DOFs, rigid bodies, contact slaves, history
    /// per element block): a checkpoint read from a file must, before `restore`.
    pub fn fits(&self, c: &Checkpoint) -> std::result::Result<(), String> {
        let s = &c.state;
        let n = self.state.u.len();
        let sizes = [
            ("displacements", s.u.len(), n),
            ("velocities", s.v.len(), n),
            ("accelerations", s.a.len(), n),
            ("residual", c.residual.len(), self.residual.len()),
            ("committed forces", c.g_committed.len(), self.g_committed.len()),
            ("rigid bodies", s.q.len(), self.state.q.len()),
        ];
        for (what, have, want) in sizes {
            if have != want {
                return Err(format!("the checkpoint has {have} {what}, the model {want}"));
            }
        }
        if s.qv.len() != s.q.len() || s.qa.len() != s.q.len() {
            return Err("the checkpoint's rigid-body rates do not match its coordinates".into());
        }
        let slaves = |v: &[Vec<SlaveState>]| v.iter().map(Vec::len).collect::<Vec<_>>();
        if slaves(&c.contact_state) != slaves(&self.contact_state) {
            return Err(format!(
                "the checkpoint's contact slaves per pair {:?} are not the model's {:?}",
                slaves(&c.contact_state),
                slaves(&self.contact_state)
            ));
        }
        if let Some(p) = c.extra_pairs.iter().find(|p| p.0 >= self.n_eq || p.1 >= self.n_eq) {
            return Err(format!(
                "the checkpoint's sparsity pattern couples equation {} and {}, the model has {}",
                p.0, p.1, self.n_eq
            ));
        }
        let points: Vec<usize> = self.blocks.iter().map(|b| b.hist.len()).collect();
        if c.hist.iter().map(Vec::len).collect::<Vec<_>>() != points {
            return Err(format!(
                "the checkpoint's integration points per element block {:?} are not the model's {points:?}",
                c.hist.iter().map(Vec::len).collect::<Vec<_>>()
            ));
        }
        Ok(())
    }

    /// Returns to a `checkpoint` of this simulation (same model structure; [`Simulation::fits`]
    /// for one read from a file). The sparsity pattern grows by the checkpoint's contact
    /// couplings it lacks (one restored into a simulation built again) and never shrinks (an
    /// earlier checkpoint of this one changes nothing). Errors: the pattern's factorization
    /// cannot be set up.
    pub fn restore(&mut self, c: &Checkpoint) -> Result<()> {
        let before = self.extra_pairs.len();
        self.extra_pairs.extend(
            c.extra_pairs
                .iter()
                .filter(|p| self.extra_pairs.binary_search(p).is_err())
                .copied()
                .collect::<Vec<_>>(),
        );
        if self.extra_pairs.len() != before {
            self.extra_pairs.sort_unstable();
            self.extra_pairs.dedup();
            self.rebuild_pattern()?;
        }
        self.state = c.state.clone();
        self.trial = c.state.clone();
        self.contact_state.clone_from(&c.contact_state);
        for (b, h) in self.blocks.iter_mut().zip(&c.hist) {
            b.hist.clone_from(h);
            b.hist_trial.clone_from(h);
        }
        self.residual.clone_from(&c.residual);
        self.g_committed.clone_from(&c.g_committed);
        Ok(())
    }

    /// Reaction (sum of residual forces) on component `c` of a node set.
    pub fn reaction(&self, nodes: &[usize], c: usize) -> f64 {
        nodes.iter().map(|&n| self.residual[n * self.ndf + c]).sum()
    }

    /// The converged state of contact pair `ci`'s slave nodes (gaps, stick/slip, anchors).
    pub fn contact_state(&self, ci: usize) -> &[SlaveState] {
        &self.contact_state[ci]
    }

    /// Total force that the contact surface of pair `ci` exerts on its slave nodes
    /// (`Σ A (p n − t)`, normal pressure plus friction) at the converged state.
    pub fn contact_force(&self, ci: usize) -> [f64; 3] {
        let c = &self.model.contacts[ci];
        let mut f = [0.0; 3];
        for (k, s) in self.contact_state[ci].iter().enumerate() {
            if !s.active {
                continue;
            }
            for (i, fi) in f.iter_mut().enumerate() {
                *fi += c.slave_areas[k] * (s.pressure * s.normal[i] - s.traction[i]);
            }
        }
        f
    }

    /// Contact pressure at each slave node of pair `ci` (0 when open).
    pub fn contact_pressures(&self, ci: usize) -> Vec<f64> {
        self.contact_state[ci]
            .iter()
            .map(|s| if s.active { s.pressure } else { 0.0 })
            .collect()
    }

    /// True when the slave node `k` of contact `ci` is sliding.
    pub fn contact_sliding(&self, ci: usize) -> Vec<bool> {
        self.contact_state[ci].iter().map(|s| s.active && s.sliding).collect()
    }

    /// Current position of a node.
    pub fn position(&self, n: usize) -> [f64; 3] {
        nodes_pos(&self.model.mesh.nodes, &self.state.u, n, self.ndf)
    }

    /// Displacement of a node (3 components; the third is 0 for axisymmetric).
    pub fn displacement(&self, n: usize) -> [f64; 3] {
        let mut d = [0.0; 3];
        for (c, dc) in d.iter_mut().enumerate().take(self.ndf) {
            *dc = self.state.u[n * self.ndf + c];
        }
        d
    }

    /// Per-element averages over the Gauss points for block `bi`: Cauchy stress (Voigt
    /// `[xx, yy, zz, xy, yz, xz]`; axisymmetric `[rr, zz, θθ, rz, 0, 0]`) and the
    /// equivalent plastic strain. For membranes: the Cauchy stress resultant per unit length.
    pub fn element_stress(&self, bi: usize) -> Vec<([f64; 6], f64)> {
        let b = &self.blocks[bi];
        let sec = &self.model.sections[b.section];
        let nd = b.nd;
        let ndf = self.ndf;
        let ngp = b.ngp;
        (0..b.geoms.len())
            .into_par_iter()
            .map_init(SolidScratch::default, |sc, e| {
                let ed = &b.dofs[e * nd..(e + 1) * nd];
                let ue: Vec<f64> = ed.iter().map(|&d| self.state.u[d]).collect();
                let mut fe = vec![0.0; nd];
                let mut s = [0.0; 6];
                let mut eps = 0.0;
                match (&b.geoms[e], &sec.kind) {
                    (ElemGeom::Solid(g), SectionKind::Solid { material, formulation }) => {
                        let ho = &b.hist[e * ngp..(e + 1) * ngp];
                        let mut hn = ho.to_vec();
                        let mut out = vec![GaussStress::default(); ngp];
                        if solid_element(
                            g,
                            &ue,
                            material,
                            *formulation,
                            ho,
                            SolidOut {
                                hist_new: &mut hn,
                                fe: &mut fe,
                                ke: None,
                                stress: Some(&mut out),
                            },
                            sc,
                        )
                        .is_ok()
                        {
                            for o in &out {
                                let v = crate::material::sym_to_voigt(&o.cauchy);
                                for k in 0..6 {
                                    s[k] += v[k] / ngp as f64;
                                }
                            }
                        }
                        eps = ho.iter().map(|h| h[6]).sum::<f64>() / ngp as f64;
                    }
                    (ElemGeom::Membrane(g), SectionKind::Membrane { material, .. }) => {
                        let nn = g.n_nodes();
                        let x: Vec<[f64; 3]> = (0..nn).map(|a| self.model.mesh.nodes[ed[a * ndf] / ndf]).collect();
                        let mut out = vec![MembraneStress::default(); g.n_gp];
                        if membrane_element(g, &x, &ue, material, &mut fe, None, Some(&mut out)).is_ok() {
                            for o in &out {
                                let v = crate::material::sym_to_voigt(&o.resultant);
                                for k in 0..6 {
                                    s[k] += v[k] / g.n_gp as f64;
                                }
                            }
                        }
                    }
                    _ => {}
                }
                (s, eps)
            })
            .collect()
    }

    /// Debugging aid: compares the assembled static tangent with central differences of the
    /// assembled residual at the converged state, for the equations `cols` (all if empty).
    /// Returns `max |K − K_FD| / max |K|` over the checked columns.
    pub fn check_tangent(&mut self, h: f64, cols: &[usize]) -> Result<f64> {
        let st = self.state.clone();
        self.assemble(&st, Coeffs::stat(), true, None, None)?;
        let k = self.kmat.clone();
        let kmax = k.values.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let cols: Vec<usize> = if cols.is_empty() {
            (0..self.n_eq).collect()
        } else {
            cols.to_vec()
        };
        let mut err: f64 = 0.0;
        for &j in &cols {
            let mut e = vec![0.0; self.n_eq];
            e[j] = h;
            let mut sp = st.clone();
            self.add_increment(&mut sp, &e, 1.0);
            self.update_dependent(&mut sp);
            let rp = self.assemble(&sp, Coeffs::stat(), false, None, None)?.r_eq;
            let mut sm = st.clone();
            self.add_increment(&mut sm, &e, -1.0);
            self.update_dependent(&mut sm);
            let rm = self.assemble(&sm, Coeffs::stat(), false, None, None)?.r_eq;
            for i in 0..self.n_eq {
                let fd = (rp[i] - rm[i]) / (2.0 * h);
                let d = (fd - k.get(i, j)).abs() / kmax;
                if d > err {
                    err = d;
                    if crate::log::enabled() {
                        crate::log::line(
                            "tangent",
                            format_args!("K[{i},{j}] = {:.6e}, FD = {fd:.6e}", k.get(i, j)),
                        );
                    }
                }
            }
        }
        self.reset_trial();
        Ok(err)
    }

    /// Kind of element block `bi`.
    pub fn block_kind(&self, bi: usize) -> ElementKind {
        self.model.mesh.blocks[bi].kind
    }

    /// Memory held by the matrices and factor (bytes, approximate).
    pub fn matrix_bytes(&self) -> usize {
        let f = self.linear.numeric.as_ref().map(|n| n.bytes()).unwrap_or(0);
        let k = self.kmat.values.len() * 8 + self.pattern.row_idx.len() * 8;
        let e: usize = self
            .blocks
            .iter()
            .map(|b| (b.ke.len() + b.me.len() + b.fe.len()) * 8)
            .sum();
        f + k + e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cached element positions ([`Simulation::element_positions`]) give the matrices of the
    /// search through the links: a yielding non-associative soil box (the split matrix too) with
    /// a rotating rigid body on part of its top (two links per DOF) and prescribed DOFs.
    #[test]
    fn cached_scatter_matches_links() {
        let mut model = crate::bench::soil_box_model(4, 3, 3).unwrap();
        if let SectionKind::Solid { material, .. } = &mut model.sections[0].kind {
            *material = crate::element::tests::non_associative_yielding(&[[0.0; 3]; 8]).0;
        }
        let top: Vec<usize> = (0..model.mesh.nodes.len())
            .filter(|&n| model.mesh.nodes[n][2] > -1e-9 && model.mesh.nodes[n][0] > 0.8)
            .collect();
        model.mesh.node_sets.insert("lid".into(), top);
        model
            .rigid_body(
                "lid",
                "lid",
                [1.0, 0.25, 0.0],
                [true, false, true],
                Some([0.0, 1.0, 0.0]),
            )
            .unwrap();
        let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
        let mut st = sim.state.clone();
        st.time = 1.0;
        for (d, u) in st.u.iter_mut().enumerate() {
            *u = 0.004 * ((d as f64) * 0.7).sin();
        }
        st.q[0] = [0.001, 0.0, -0.002, 0.01];
        sim.update_dependent(&mut st);
        let du_p: Vec<f64> = (0..st.u.len()).map(|d| 1e-4 * ((d as f64) * 1.3).cos()).collect();
        let mut run = |cached: bool| {
            if !cached {
                sim.scatter_pos.clear();
            }
            let a = sim.assemble(&st, Coeffs::stat(), true, Some(&du_p), None).unwrap();
            let kc = sim.kcorr.as_ref().unwrap();
            (
                sim.kmat.values.clone(),
                kc.upper.values.clone(),
                kc.lower.values.clone(),
                a.kp.unwrap(),
            )
        };
        let with = run(true);
        let without = run(false);
        let rel = |a: &[f64], b: &[f64]| {
            let m = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(m > 0.0);
            a.iter().zip(b).fold(0.0f64, |e, (x, y)| e.max((x - y).abs() / m))
        };
        for (e, what) in [
            (rel(&with.0, &without.0), "kmat"),
            (rel(&with.1, &without.1), "kcorr upper"),
            (rel(&with.2, &without.2), "kcorr lower"),
            (rel(&with.3, &without.3), "K_fp Δu_p"),
        ] {
            assert!(e < 1e-14, "{what}: {e}");
        }
    }

    /// A transient's effective tangent is the derivative of its residual
    /// `M a + (1+α) [f(u) + β K_e(u) v] − α gₙ` with `a`, `v` following `u` through Newmark:
    /// central differences of the residual match `K δ` on a strained, moving Mooney–Rivlin
    /// F-bar block (the tire's rubber) with strong Rayleigh damping once the `(∂K_e/∂u)[v]`
    /// term is engaged, and miss it by the size of that term without it.
    #[test]
    fn transient_tangent_matches_the_residual_derivative() {
        use crate::material::{MooneyRivlin, SolidMaterial};
        use crate::model::Section;
        use crate::solver::Newmark;
        let mesh = crate::mesh::Mesh::hex_grid(
            &[0.0, 0.02, 0.04, 0.06],
            &[0.0, 0.02, 0.04],
            &[0.0, 0.015, 0.03],
            "rubber",
        );
        let mut model = Model::new(mesh);
        let rubber = SolidMaterial::MooneyRivlin(MooneyRivlin {
            c10: 0.8e6,
            c01: 0.2e6,
            bulk: 2e8,
            density: 1100.0,
        });
        let mut sec = Section::solid("rubber", rubber);
        sec.beta = 2e-3;
        model.add_section(sec);
        model.fix("xmin", &[0, 1, 2]).unwrap();
        let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
        let wave = |d: usize, a: f64, k: f64| a * ((d as f64) * k).sin();
        let mut old = sim.state.clone();
        for d in 0..old.u.len() {
            if matches!(sim.kinds[d], DofKind::Free(_)) {
                old.u[d] = wave(d, 2e-3, 0.7);
                old.v[d] = wave(d, 0.8, 1.1);
                old.a[d] = wave(d, 40.0, 0.3);
            }
        }
        sim.state = old.clone();
        let nm = Newmark {
            dt: 2e-3,
            beta: 0.2601,
            gamma: 0.52,
        };
        let co = Coeffs {
            cm: 1.0 / (nm.beta * nm.dt * nm.dt),
            ck: 0.98,
            cc: nm.gamma / (nm.beta * nm.dt),
            dynamic: true,
            damping_derivative: false,
        };
        let g_old = vec![0.0; sim.g_committed.len()];
        let at = |sim: &mut Simulation, du: &[f64], engaged: bool, need_k: bool| {
            let mut st = old.clone();
            st.time = nm.dt;
            for d in 0..st.u.len() {
                if let DofKind::Free(e) = sim.kinds[d] {
                    st.u[d] += wave(d, 1e-3, 0.9) + du[e];
                }
            }
            sim.newmark(&mut st, nm);
            sim.assemble(
                &st,
                Coeffs {
                    damping_derivative: engaged,
                    ..co
                },
                need_k,
                None,
                Some(&g_old),
            )
            .unwrap()
            .r_eq
        };
        let n = sim.n_eq;
        let delta: Vec<f64> = (0..n).map(|e| ((e as f64) * 2.3).cos()).collect();
        let h = 1e-7;
        let plus: Vec<f64> = delta.iter().map(|x| h * x).collect();
        let minus: Vec<f64> = delta.iter().map(|x| -h * x).collect();
        let rp = at(&mut sim, &plus, false, false);
        let rm = at(&mut sim, &minus, false, false);
        let fd: Vec<f64> = rp.iter().zip(&rm).map(|(p, m)| (p - m) / (2.0 * h)).collect();
        let scale = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut err = |engaged: bool| {
            at(&mut sim, &vec![0.0; n], engaged, true);
            let mut kd = vec![0.0; n];
            sim.kmat.mul_vec(&delta, &mut kd);
            kd.iter().zip(&fd).fold(0.0f64, |e, (k, f)| e.max((k - f).abs())) / scale
        };
        let (with, without) = (err(true), err(false));
        assert!(with < 1e-6, "with the (dK/du)[v] term: relative error {with:.2e}");
        assert!(without > 1e3 * with, "without it: {without:.2e} (with: {with:.2e})");
    }
}
