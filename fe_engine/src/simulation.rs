//! The simulation: DOF map (free, prescribed, rigid-body, tied), state, sparse pattern and
//! the parallel assembly of residual and tangent. The solvers ([`crate::solver`],
//! [`crate::dynamics`], [`crate::eigen`]) drive it.
//!
//! Equations: the free node DOFs, then the free generalized coordinates of the rigid bodies.
//! A node DOF `d` is tied to the equations by its *links* `u_d = Σ c_k q_k + ...`: one link
//! `(eq, 1)` for a free DOF; for a rigid-body node `∂u/∂T = I`, `∂u/∂θ = a × R(θ)(X − c)`;
//! none for a prescribed DOF. Element quantities are assembled through these links:
//! `R = Tᵀ r`, `K = Tᵀ k T + Σ_i r_i · ∂²u_i/∂θ²` (the last term exact for one fixed axis).

use crate::contact::{
    CHATTER_SWITCHES, NodeContact, NodeMotion, SegmentPoint, SlaveState, SteadyCoupling, SteadyPair, TriGrid,
    closest_triangle, node_rigid, node_segment, steady_line,
};
use crate::element::{
    GaussStress, Inverted, MembraneGeom, MembraneStress, SolidGeom, SolidOut, SolidScratch, membrane_element,
    membrane_mass, pressure_face, solid_element, solid_mass,
};
use crate::error::{FeError, Result};
use crate::material::{History, N_HIST};
use crate::mesh::{Dim, ElementKind};
use crate::model::{ContactTarget, Load, Model, SectionKind};
use crate::sparse::{NumericFactor, Ordering, SparsePattern, SplitMatrix, SymMatrix, SymbolicFactor};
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

/// Linear solver for a tangent with a non-symmetric material part (non-associative
/// Drucker–Prager, modified Cam-clay).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NonsymmetricSolve {
    /// Sparse LU of the whole matrix (partial pivoting; the rank-one contact terms by
    /// Woodbury): exact, ≈ 2× the fill of the symmetric factor. An LU is kept over later
    /// iterations and increments as the preconditioner of GMRES on the new tangent, to a
    /// linear residual of 1e-6, until that takes many iterations ([`Simulation::factor_and_solve`]).
    #[default]
    Lu,
    /// As `Lu`, but factorizing at every solve (the reference for the reuse).
    LuEverySolve,
    /// Restarted GMRES preconditioned by the factor of the materials' symmetric
    /// preconditioner tangents (less memory; can stagnate when the tangent is far from
    /// symmetric, e.g. Cam-clay under a plate edge).
    Gmres,
}

impl NonsymmetricSolve {
    /// Every solver, the default first.
    pub const ALL: [NonsymmetricSolve; 3] = [
        NonsymmetricSolve::Lu,
        NonsymmetricSolve::LuEverySolve,
        NonsymmetricSolve::Gmres,
    ];

    /// The name on the command line (`regenerate --nonsymmetric`).
    pub fn name(self) -> &'static str {
        match self {
            NonsymmetricSolve::Lu => "lu",
            NonsymmetricSolve::LuEverySolve => "lu-every-solve",
            NonsymmetricSolve::Gmres => "gmres",
        }
    }

    /// The solver of a [`Self::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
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
    pub(crate) symbolic: Option<SymbolicFactor>,
    pub(crate) numeric: Option<NumericFactor>,
    pub(crate) kmat: SymMatrix,
    /// When a material's tangent is not symmetric (non-associative Drucker–Prager, Cam-clay):
    /// the tangent is `kmat + kcorr`. For the sparse LU (default) `kmat` holds the element
    /// matrices' symmetric parts and `kcorr` the rest ([`symmetric_part_into`]); for GMRES,
    /// `kmat` is assembled with the materials' symmetric positive semi-definite preconditioner
    /// tangents and `kcorr` the rest, and GMRES on `kmat + kcorr` is preconditioned by `kmat`'s
    /// factorization ([`Self::factor_and_solve`]).
    pub(crate) kcorr: Option<SplitMatrix>,
    /// LU of `kmat + kcorr` ([`NonsymmetricSolve::Lu`]): the last factorization, kept as the
    /// preconditioner of later solves ([`Self::factor_and_solve`]), also across a pattern
    /// change (then `lu_current` is false and the next factorization builds a new one).
    pub(crate) lu: Option<crate::sparse::GeneralLu>,
    /// Whether `lu` was built on the current pattern.
    lu_current: bool,
    /// Solves to factorize directly before the next reuse of `lu` is tried: 1 after a reuse
    /// that needed many Krylov iterations, `lu_backoff` after a failed one.
    lu_skip: u32,
    /// Doubles (1, 2, 4, up to 8) with each failed reuse in a row, 0 after a successful one:
    /// where the tangent changes much between iterations (yield spreading, contact switching)
    /// a reuse mostly fails, and each failure costs most of a factorization.
    lu_backoff: u32,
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

/// A rank-one term `u vᵀ` of the iteration matrix in equation space, both vectors sparse as
/// (equation, coefficient) pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct RankOne {
    pub u: Vec<(usize, f64)>,
    pub v: Vec<(usize, f64)>,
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

impl Simulation {
    /// Validates the model, numbers the equations and computes the sparsity pattern and the
    /// symbolic factorization.
    pub fn new(model: Model, options: SolverOptions) -> Result<Self> {
        model.validate()?;
        let ndf = model.ndf();
        let nn = model.mesh.n_nodes();
        let ndof = nn * ndf;
        let mut kinds = vec![DofKind::Free(usize::MAX); ndof];
        let mut presc = Vec::new();
        let mut owner: Vec<Option<String>> = vec![None; ndof];
        let claim = |d: usize, what: String, owner: &mut Vec<Option<String>>| -> Result<()> {
            if let Some(o) = &owner[d]
                && *o != what
            {
                return Err(FeError::InvalidModel(format!(
                    "node {} component {} is constrained twice ({o} and {what})",
                    d / ndf,
                    d % ndf
                )));
            }
            owner[d] = Some(what);
            Ok(())
        };
        for (i, dbc) in model.dirichlet.iter().enumerate() {
            for &n in &dbc.nodes {
                let d = n * ndf + dbc.component;
                if matches!(kinds[d], DofKind::Prescribed) {
                    // a later prescription overrides an earlier one on the same DOF
                    presc.retain(|(pd, _)| *pd != d);
                }
                claim(d, "prescribed".into(), &mut owner)?;
                kinds[d] = DofKind::Prescribed;
                presc.push((d, PrescSrc::Dirichlet(i)));
            }
        }
        for (i, m) in model.motions.iter().enumerate() {
            for &n in &m.nodes {
                for c in 0..ndf {
                    let d = n * ndf + c;
                    claim(d, format!("prescribed motion {i}"), &mut owner)?;
                    kinds[d] = DofKind::Prescribed;
                    presc.push((d, PrescSrc::Motion(i)));
                }
            }
        }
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
                    claim(d, format!("rigid body `{}`", rb.name), &mut owner)?;
                    kinds[d] = DofKind::Rigid(b);
                }
            }
        }
        for &(s, m) in &model.ties {
            if s >= nn || m >= nn {
                return Err(FeError::InvalidModel(format!("tie ({s}, {m}): node does not exist")));
            }
            for c in 0..ndf {
                let d = s * ndf + c;
                claim(d, "tie".into(), &mut owner)?;
                kinds[d] = DofKind::Tied(m * ndf + c);
            }
        }
        for d in 0..ndof {
            if let DofKind::Tied(t) = kinds[d]
                && matches!(kinds[t], DofKind::Tied(_))
            {
                return Err(FeError::InvalidModel(format!(
                    "tie chain at node {}: a tie master is itself tied",
                    d / ndf
                )));
            }
        }
        // number equations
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
        // element blocks
        let mut blocks = Vec::new();
        for (bi, b) in model.mesh.blocks.iter().enumerate() {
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
            let _ = bi;
            let unsym = matches!(&model.sections[si].kind, SectionKind::Solid { material, .. } if !material.symmetric_tangent());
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
            blocks.push(BlockData {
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
            });
        }
        let nb = model.rigid_bodies.len();
        let state = State {
            time: 0.0,
            u: vec![0.0; ndof],
            v: vec![0.0; ndof],
            a: vec![0.0; ndof],
            q: vec![[0.0; 4]; nb],
            qv: vec![[0.0; 4]; nb],
            qa: vec![[0.0; 4]; nb],
        };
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
            symbolic: None,
            numeric: None,
            kmat: SymMatrix {
                pattern: Arc::new(SparsePattern {
                    n: 0,
                    col_ptr: vec![0],
                    row_idx: vec![],
                }),
                values: vec![],
            },
            kcorr: None,
            lu: None,
            lu_current: false,
            lu_skip: 0,
            lu_backoff: 0,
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
        match self.numeric.as_ref().and_then(|n| n.non_positive_pivot()) {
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
        // a factored LU of the old pattern stays the preconditioner (same equations): the
        // symbolic LU of the new pattern is built at its first factorization
        let wants_lu = unsym && self.options.nonsymmetric != NonsymmetricSolve::Gmres;
        let keep = wants_lu && self.lu.as_ref().is_some_and(|l| l.is_factored() && l.n() == self.n_eq);
        if !keep {
            self.lu = match wants_lu {
                true => Some(crate::sparse::GeneralLu::new(&self.pattern)?),
                false => None,
            };
        }
        self.lu_current = !keep;
        self.scatter_pos = self.element_positions();
        let sym = SymbolicFactor::new(self.pattern.clone(), &self.options.ordering)?;
        self.numeric = Some(NumericFactor::new(&sym));
        self.symbolic = Some(sym);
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

    /// Assembles the residual (and the tangent into `self.kmat` if `need_k`) at state `st`.
    /// `du_p`: prescribed increments for the predictor product `K_fp Δu_p`.
    pub(crate) fn assemble(
        &mut self,
        st: &State,
        co: Coeffs,
        need_k: bool,
        du_p: Option<&[f64]>,
        g_old: Option<&[f64]>,
    ) -> Result<Assembled> {
        self.stats.assemblies += 1;
        let t = st.time;
        let ndf = self.ndf;
        let ndof = self.kinds.len();
        let axi = self.model.mesh.dim == Dim::Axisymmetric;
        self.compute_links(st);
        // element tangents are also needed for the β-damping forces C v = β K v
        let any_beta = self.model.sections.iter().any(|s| s.beta != 0.0);
        let want_k_elem = need_k || (co.dynamic && any_beta) || du_p.is_some();
        let dynamic = co.dynamic;
        if dynamic || co.cm != 0.0 || self.model.loads.iter().any(|l| matches!(l, Load::Gravity { .. })) {
            self.ensure_mass();
        }
        // ---- element loop (parallel) ----
        let nodes = &self.model.mesh.nodes;
        // the elements of a non-symmetric material form the preconditioner's matrix for GMRES
        let gmres = self.options.nonsymmetric == NonsymmetricSolve::Gmres;
        for (bi, b) in self.blocks.iter_mut().enumerate() {
            let sec = &self.model.sections[b.section];
            let nd = b.nd;
            let ngp = b.ngp.max(1);
            let ne = b.geoms.len();
            let with_kdv = kdv_wanted(co, need_k, sec.beta, b.unsym);
            let kd_len = if with_kdv { nd * nd } else { 1 };
            if b.kdv.len() < ne * kd_len {
                b.kdv.resize(ne * kd_len, 0.0);
            }
            let BlockData {
                geoms,
                dofs,
                fe,
                ke,
                unsym,
                kdv,
                hist,
                hist_trial,
                ..
            } = b;
            let stride = nd * nd * if *unsym { 2 } else { 1 };
            let res: std::result::Result<(), (usize, f64)> = fe
                .par_chunks_mut(nd)
                .zip(ke.par_chunks_mut(stride))
                .zip(kdv[..ne * kd_len].par_chunks_mut(kd_len))
                .zip(hist_trial.par_chunks_mut(ngp))
                .enumerate()
                .try_for_each_init(
                    || {
                        (
                            SolidScratch::new(gmres),
                            vec![0.0; nd],
                            vec![0.0; nd],
                            vec![[0.0; N_HIST]; ngp],
                        )
                    },
                    |(sc, ue, fe_p, hn_p), (e, (((fe, ke), kd), hn))| {
                        let ed = &dofs[e * nd..(e + 1) * nd];
                        for i in 0..nd {
                            ue[i] = st.u[ed[i]];
                        }
                        let ho = &hist[e * ngp..(e + 1) * ngp];
                        let eval = |u: &[f64],
                                    fe: &mut [f64],
                                    k: Option<&mut [f64]>,
                                    hn: &mut [History],
                                    sc: &mut SolidScratch| {
                            match (&geoms[e], &sec.kind) {
                                (ElemGeom::Solid(g), SectionKind::Solid { material, formulation }) => solid_element(
                                    g,
                                    u,
                                    material,
                                    *formulation,
                                    ho,
                                    SolidOut {
                                        hist_new: hn,
                                        fe,
                                        ke: k,
                                        stress: None,
                                    },
                                    sc,
                                ),
                                (ElemGeom::Membrane(g), SectionKind::Membrane { material, .. }) => {
                                    let nn = g.n_nodes();
                                    let mut x = [[0.0; 3]; 4];
                                    for a in 0..nn {
                                        x[a] = nodes[ed[a * ndf] / ndf];
                                    }
                                    membrane_element(g, &x[..nn], u, material, fe, k, None)
                                }
                                _ => Ok(()),
                            }
                        };
                        fe.iter_mut().for_each(|v| *v = 0.0);
                        if want_k_elem {
                            ke.iter_mut().for_each(|v| *v = 0.0);
                        }
                        let (ke, ke_pre) = ke.split_at_mut(nd * nd);
                        let kopt = if want_k_elem { Some(&mut ke[..]) } else { None };
                        let r = eval(ue, fe, kopt, hn, sc);
                        if r.is_ok() && want_k_elem && !ke_pre.is_empty() {
                            if sc.preconditioner {
                                ke_pre.copy_from_slice(&sc.ke_pre);
                            } else {
                                symmetric_part_into(ke, ke_pre, nd);
                            }
                        }
                        if r.is_ok() && with_kdv {
                            // K_e along the velocity, by a forward difference of one element
                            // evaluation (its step moves no DOF by more than KDV_STEP)
                            let vmax = ed.iter().fold(0.0f64, |m, &d| m.max(st.v[d].abs()));
                            kd.iter_mut().for_each(|v| *v = 0.0);
                            if vmax > 0.0 && sec.beta * deformation_rate(ed, ndf, nodes, &st.u, &st.v) >= KDV_MIN {
                                let eps = KDV_STEP / vmax;
                                for i in 0..nd {
                                    ue[i] += eps * st.v[ed[i]];
                                }
                                fe_p.iter_mut().for_each(|v| *v = 0.0);
                                if eval(ue, fe_p, Some(&mut kd[..]), hn_p, sc).is_ok() {
                                    for k in 0..nd * nd {
                                        kd[k] = (kd[k] - ke[k]) / eps;
                                    }
                                } else {
                                    kd.iter_mut().for_each(|v| *v = 0.0);
                                }
                            }
                        }
                        r.map_err(|i| (e, i.det))
                    },
                );
            if let Err((e, det)) = res {
                return Err(FeError::ElementInverted {
                    block: self.model.mesh.blocks[bi].name.clone(),
                    element: e,
                    det,
                    time: t,
                });
            }
        }
        // ---- scatter ----
        let mut r_node = vec![0.0; ndof];
        let mut g_node = vec![0.0; ndof];
        let mut kp = du_p.map(|_| vec![0.0; self.n_eq]);
        if need_k {
            self.kmat.fill_zero();
            if let Some(k) = self.kcorr.as_mut() {
                k.fill_zero();
            }
            self.low_rank.clear();
        }
        let mut fscale = 0.0f64;
        let mut missing = false;
        let alpha_m = self.model.alpha_damping;
        for (bi, b) in self.blocks.iter().enumerate() {
            let nd = b.nd;
            let npos = nd * (nd + 1) / 2;
            let bpos = self.scatter_pos.get(bi).map(|p| p.as_slice());
            let beta = self.model.sections[b.section].beta;
            let unsym = b.unsym;
            let with_kdv = kdv_wanted(co, need_k, beta, unsym);
            let stride = b.ke_stride();
            let mut kel = vec![0.0; nd * nd];
            let mut kcorr_el = if unsym { vec![0.0; nd * nd] } else { Vec::new() };
            let mut fel = vec![0.0; nd];
            let mut gel = vec![0.0; nd];
            for e in 0..b.geoms.len() {
                let ed = &b.dofs[e * nd..(e + 1) * nd];
                let fe = &b.fe[e * nd..(e + 1) * nd];
                let ke = &b.ke[e * stride..e * stride + nd * nd];
                for f in fe {
                    fscale = fscale.max(f.abs());
                }
                // g_e = f + C v ; r_e = M a + ck g_e
                gel.copy_from_slice(fe);
                if dynamic {
                    let me = &b.me[e * nd * nd..(e + 1) * nd * nd];
                    for i in 0..nd {
                        let mut cv = 0.0;
                        let mut ma = 0.0;
                        for j in 0..nd {
                            let vj = st.v[ed[j]];
                            cv += (beta * ke[i * nd + j] + alpha_m * me[i * nd + j]) * vj;
                            ma += me[i * nd + j] * st.a[ed[j]];
                        }
                        gel[i] += cv;
                        fel[i] = ma + co.ck * gel[i];
                    }
                } else {
                    fel.copy_from_slice(&gel);
                }
                for i in 0..nd {
                    r_node[ed[i]] += fel[i];
                    g_node[ed[i]] += gel[i];
                }
                if need_k || kp.is_some() {
                    if dynamic || co.cm != 0.0 {
                        let me = &b.me[e * nd * nd..(e + 1) * nd * nd];
                        for k in 0..nd * nd {
                            kel[k] = co.cm * me[k] + co.ck * (ke[k] * (1.0 + co.cc * beta) + co.cc * alpha_m * me[k]);
                        }
                        if with_kdv {
                            let kd = &b.kdv[e * nd * nd..(e + 1) * nd * nd];
                            for k in 0..nd * nd {
                                kel[k] += co.ck * beta * kd[k];
                            }
                        }
                    } else {
                        for k in 0..nd * nd {
                            kel[k] = co.ck * ke[k];
                        }
                    }
                    if unsym {
                        // kel (with the true tangent) = kel_pre + kcorr_el: the preconditioner's
                        // symmetric matrix to kmat, the rest to kcorr
                        let ke_pre = &b.ke[e * stride + nd * nd..(e + 1) * stride];
                        let fk = if dynamic || co.cm != 0.0 {
                            co.ck * (1.0 + co.cc * beta)
                        } else {
                            co.ck
                        };
                        for k in 0..nd * nd {
                            kcorr_el[k] = fk * (ke[k] - ke_pre[k]);
                            kel[k] -= kcorr_el[k];
                        }
                    }
                    let kc = if unsym {
                        self.kcorr.as_mut().map(|kc| (kc, &kcorr_el[..]))
                    } else {
                        None
                    };
                    if let Some(pos) = bpos {
                        if need_k {
                            missing |= scatter_cached(
                                &self.links,
                                &mut self.kmat,
                                kc,
                                ed,
                                &kel,
                                &pos[e * npos..(e + 1) * npos],
                            );
                        }
                        if let (Some(kp), Some(dp)) = (kp.as_deref_mut(), du_p) {
                            if unsym {
                                scatter_prescribed(&self.links, ed, &kcorr_el, kp, dp);
                            }
                            scatter_prescribed(&self.links, ed, &kel, kp, dp);
                        }
                    } else {
                        if let Some((kc, kcorr_el)) = kc {
                            missing |= scatter_general(&self.links, kc, need_k, ed, kcorr_el, kp.as_deref_mut(), du_p);
                        }
                        missing |= scatter(&self.links, &mut self.kmat, need_k, ed, &kel, kp.as_deref_mut(), du_p);
                    }
                }
            }
        }
        // ---- springs and point masses ----
        for s in &self.model.springs {
            let mut ed = vec![];
            for c in 0..ndf {
                ed.push(s.a * ndf + c);
            }
            if let Some(bn) = s.b {
                for c in 0..ndf {
                    ed.push(bn * ndf + c);
                }
            }
            let nd = ed.len();
            let mut kel = vec![0.0; nd * nd];
            let two = s.b.is_some();
            for c in 0..ndf {
                let du = st.u[ed[c]] - if two { st.u[ed[ndf + c]] } else { 0.0 };
                let dv = st.v[ed[c]] - if two { st.v[ed[ndf + c]] } else { 0.0 };
                let f = s.stiffness[c] * du + if dynamic { s.damping[c] * dv } else { 0.0 };
                let kk = co.ck * (s.stiffness[c] + co.cc * s.damping[c]);
                r_node[ed[c]] += co.ck * f;
                g_node[ed[c]] += f;
                kel[c * nd + c] += kk;
                if two {
                    r_node[ed[ndf + c]] -= co.ck * f;
                    g_node[ed[ndf + c]] -= f;
                    kel[(ndf + c) * nd + ndf + c] += kk;
                    kel[c * nd + ndf + c] -= kk;
                    kel[(ndf + c) * nd + c] -= kk;
                }
                fscale = fscale.max(f.abs());
            }
            if need_k || kp.is_some() {
                missing |= scatter(&self.links, &mut self.kmat, need_k, &ed, &kel, kp.as_deref_mut(), du_p);
            }
        }
        if dynamic || co.cm != 0.0 {
            for pm in &self.model.point_masses {
                let ed_all = node_dofs(pm.node, ndf);
                let ed = &ed_all[..ndf];
                let mut kel_all = [0.0; 9];
                let kel = &mut kel_all[..ndf * ndf];
                for c in 0..ndf {
                    let ma = pm.mass * st.a[ed[c]];
                    let cv = alpha_m * pm.mass * st.v[ed[c]];
                    r_node[ed[c]] += ma + co.ck * cv;
                    g_node[ed[c]] += cv;
                    kel[c * ndf + c] = co.cm * pm.mass + co.ck * co.cc * alpha_m * pm.mass;
                }
                if need_k || kp.is_some() {
                    missing |= scatter(&self.links, &mut self.kmat, need_k, ed, kel, kp.as_deref_mut(), du_p);
                }
            }
        }
        // ---- external loads ----
        let mut fext_norm = 0.0f64;
        for load in &self.model.loads {
            match load {
                Load::Nodal {
                    nodes,
                    force,
                    amplitude,
                } => {
                    let s = amplitude.at(t);
                    for &n in nodes {
                        for c in 0..ndf {
                            let f = force[c] * s;
                            r_node[n * ndf + c] -= co.ck * f;
                            g_node[n * ndf + c] -= f;
                            fext_norm = fext_norm.max(f.abs());
                        }
                    }
                }
                Load::Gravity {
                    acceleration,
                    amplitude,
                } => {
                    let s = amplitude.at(t);
                    for b in &self.blocks {
                        let nd = b.nd;
                        for e in 0..b.geoms.len() {
                            let ed = &b.dofs[e * nd..(e + 1) * nd];
                            let me = &b.me[e * nd * nd..(e + 1) * nd * nd];
                            for i in 0..nd {
                                let rs: f64 = (0..nd).filter(|j| j % ndf == i % ndf).map(|j| me[i * nd + j]).sum();
                                let f = rs * acceleration[i % ndf] * s;
                                r_node[ed[i]] -= co.ck * f;
                                g_node[ed[i]] -= f;
                                fext_norm = fext_norm.max(f.abs());
                            }
                        }
                    }
                    for pm in &self.model.point_masses {
                        for c in 0..ndf {
                            let f = pm.mass * acceleration[c] * s;
                            r_node[pm.node * ndf + c] -= co.ck * f;
                            g_node[pm.node * ndf + c] -= f;
                        }
                    }
                }
                Load::Pressure {
                    faces,
                    pressure,
                    amplitude,
                } => {
                    let p = pressure * amplitude.at(t);
                    if p == 0.0 {
                        continue;
                    }
                    for f in faces {
                        let nn = f.len();
                        let mut x = [[0.0; 3]; 4];
                        let mut ed = Vec::with_capacity(nn * ndf);
                        for (a, &n) in f.iter().enumerate() {
                            x[a] = nodes_pos(&self.model.mesh.nodes, &st.u, n, ndf);
                            for c in 0..ndf {
                                ed.push(n * ndf + c);
                            }
                        }
                        let nd = nn * ndf;
                        let mut fe = vec![0.0; nd];
                        let mut ke = vec![0.0; nd * nd];
                        pressure_face(
                            &x[..nn],
                            axi,
                            p,
                            &mut fe,
                            if need_k || kp.is_some() { Some(&mut ke) } else { None },
                        );
                        for i in 0..nd {
                            r_node[ed[i]] -= co.ck * fe[i];
                            g_node[ed[i]] -= fe[i];
                            fext_norm = fext_norm.max(fe[i].abs());
                        }
                        if need_k || kp.is_some() {
                            // stiffness −∂f_ext/∂u, symmetric part
                            let mut ks = vec![0.0; nd * nd];
                            for i in 0..nd {
                                for j in 0..nd {
                                    ks[i * nd + j] = -0.5 * co.ck * (ke[i * nd + j] + ke[j * nd + i]);
                                }
                            }
                            missing |= scatter(&self.links, &mut self.kmat, need_k, &ed, &ks, kp.as_deref_mut(), du_p);
                        }
                    }
                }
                Load::RigidBody { .. } => {}
            }
        }
        // ---- contact ----
        let t_old = self.state.time;
        let mut new_pairs: Vec<(usize, usize)> = Vec::new();
        for (ci, c) in self.model.contacts.iter().enumerate() {
            let states = &mut self.contact_state[ci];
            let committed = &self.state;
            match &c.target {
                ContactTarget::Rigid(surf) => {
                    let mut evaluated: Vec<(usize, NodeContact)> = Vec::new();
                    let mut couplings: Vec<SteadyCoupling> = Vec::new();
                    if let Some(tr) = &c.steady {
                        let mesh_nodes = &self.model.mesh.nodes;
                        let pos = |k: usize| Vector3::from(nodes_pos(mesh_nodes, &st.u, c.slave_nodes[k], ndf));
                        for line in &tr.lines {
                            steady_line(
                                SteadyPair {
                                    surf,
                                    law: &c.law,
                                    transport: tr,
                                    areas: &c.slave_areas,
                                },
                                line,
                                &pos,
                                t,
                                states,
                                &mut evaluated,
                                &mut couplings,
                            );
                        }
                    } else {
                        for (k, &n) in c.slave_nodes.iter().enumerate() {
                            let x = Vector3::from(nodes_pos(&self.model.mesh.nodes, &st.u, n, ndf));
                            let xo = Vector3::from(nodes_pos(&self.model.mesh.nodes, &committed.u, n, ndf));
                            if let Some(nc) = node_rigid(
                                surf,
                                &c.law,
                                c.slave_areas[k],
                                NodeMotion {
                                    x: &x,
                                    x_old: &xo,
                                    t,
                                    t_old,
                                },
                                &mut states[k],
                            ) {
                                evaluated.push((k, nc));
                            }
                        }
                    }
                    // node k's 3-vector `v` (times `s`) as equation coefficients
                    let to_eq = |k: usize, v: &Vector3<f64>, s: f64, out: &mut Vec<(usize, f64)>| {
                        let n = c.slave_nodes[k];
                        for i in 0..ndf.min(3) {
                            let l = self.links[n * ndf + i];
                            for m in 0..l.n as usize {
                                out.push((l.eq[m] as usize, s * l.c[m] * v[i]));
                            }
                        }
                    };
                    for (k, nc) in evaluated {
                        let ed_all = node_dofs(c.slave_nodes[k], ndf);
                        let ed = &ed_all[..ndf];
                        let mut kel_all = [0.0; 9];
                        let kel = &mut kel_all[..ndf * ndf];
                        for i in 0..ndf {
                            r_node[ed[i]] += co.ck * nc.f[i];
                            g_node[ed[i]] += nc.f[i];
                            fscale = fscale.max(nc.f[i].abs());
                            for j in 0..ndf {
                                kel[i * ndf + j] = co.ck * nc.k[(i, j)];
                            }
                        }
                        if need_k || kp.is_some() {
                            missing |= scatter(&self.links, &mut self.kmat, need_k, ed, kel, kp.as_deref_mut(), du_p);
                        }
                        if let Some((a, nv)) = nc.slip_coupling
                            && need_k
                            && states[k].switches >= CHATTER_SWITCHES
                        {
                            let (mut u, mut v) = (Vec::new(), Vec::new());
                            to_eq(k, &a, co.ck, &mut u);
                            to_eq(k, &nv, 1.0, &mut v);
                            self.low_rank.push(RankOne { u, v });
                        }
                    }
                    if need_k {
                        for cp in couplings {
                            let (mut u, mut v) = (Vec::new(), Vec::new());
                            for (k, x) in &cp.u {
                                to_eq(*k, x, co.ck, &mut u);
                            }
                            for (k, x) in &cp.v {
                                to_eq(*k, x, 1.0, &mut v);
                            }
                            if !u.is_empty() && !v.is_empty() {
                                self.low_rank.push(RankOne { u, v });
                            }
                        }
                    }
                }
                ContactTarget::Deformable(master) => {
                    let mesh_nodes = &self.model.mesh.nodes;
                    let pos = |n: usize| Vector3::from(nodes_pos(mesh_nodes, &st.u, n, 3));
                    let pos_old = |n: usize| Vector3::from(nodes_pos(mesh_nodes, &committed.u, n, 3));
                    let grid = TriGrid::new(&master.triangles, &pos);
                    for (k, &n) in c.slave_nodes.iter().enumerate() {
                        let xs = pos(n);
                        let cand = grid.candidates(&xs);
                        let found =
                            closest_triangle(&xs, &master.triangles, &pos, &cand, c.search_depth, states[k].segment);
                        let Some((ti, _g, bary)) = found else {
                            states[k].segment = None;
                            states[k].active = false;
                            states[k].pressure = 0.0;
                            states[k].trial = [0.0; 3];
                            continue;
                        };
                        let tri = master.triangles[ti];
                        states[k].segment = Some(ti);
                        if let Some(sc) = node_segment(
                            SegmentPoint { slave: n, tri, bary },
                            &c.law,
                            c.slave_areas[k],
                            &pos,
                            &pos_old,
                            &mut states[k],
                        ) {
                            let ed: Vec<usize> = sc
                                .nodes
                                .iter()
                                .flat_map(|&m| (0..3).map(move |cc| m * 3 + cc))
                                .collect();
                            let mut kel = vec![0.0; 144];
                            for i in 0..12 {
                                r_node[ed[i]] += co.ck * sc.f[i];
                                g_node[ed[i]] += sc.f[i];
                                fscale = fscale.max(sc.f[i].abs());
                                for j in 0..12 {
                                    kel[i * 12 + j] = co.ck * sc.k[i * 12 + j];
                                }
                            }
                            if (need_k || kp.is_some())
                                && scatter(&self.links, &mut self.kmat, need_k, &ed, &kel, kp.as_deref_mut(), du_p)
                            {
                                missing = true;
                                for &a in &ed {
                                    for &bb in &ed {
                                        let la = self.links[a];
                                        let lb = self.links[bb];
                                        for x in 0..la.n as usize {
                                            for y in 0..lb.n as usize {
                                                new_pairs.push((la.eq[x] as usize, lb.eq[y] as usize));
                                            }
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        // HHT history term (node space)
        if let Some(go) = g_old {
            for d in 0..ndof {
                r_node[d] -= (co.ck - 1.0) * go[d];
            }
        }
        // ---- to equation space ----
        let mut r_eq = vec![0.0; self.n_eq];
        for (l, r) in self.links.iter().zip(&r_node) {
            for k in 0..l.n as usize {
                r_eq[l.eq[k] as usize] += l.c[k] * r;
            }
        }
        // rigid bodies: own inertia and damping, generalized loads (stored after the node
        // DOFs in g), geometric stiffness of the rotation
        g_node.resize(ndof + 4 * self.model.rigid_bodies.len(), 0.0);
        for (b, rb) in self.model.rigid_bodies.iter().enumerate() {
            let eqs = self.rigid_eq[b];
            for k in 0..4 {
                let Some(e) = eqs[k] else { continue };
                let m = if k < 3 { rb.mass } else { rb.inertia };
                let mut g = if dynamic { alpha_m * m * st.qv[b][k] } else { 0.0 };
                for load in &self.model.loads {
                    if let Load::RigidBody { body, force, amplitude } = load
                        && *body == b
                    {
                        let f = force[k] * amplitude.at(t);
                        g -= f;
                        fext_norm = fext_norm.max(f.abs());
                    }
                }
                g_node[ndof + 4 * b + k] = g;
                let mut r = co.ck * g;
                if dynamic || co.cm != 0.0 {
                    r += m * st.qa[b][k];
                    if need_k {
                        self.kmat.add(e, e, co.cm * m + co.ck * co.cc * alpha_m * m);
                    }
                }
                if let Some(go) = g_old {
                    r -= (co.ck - 1.0) * go.get(ndof + 4 * b + k).copied().unwrap_or(0.0);
                }
                r_eq[e] += r;
            }
            if let Some(e) = eqs[3]
                && need_k
            {
                let mut kg = 0.0;
                for &n in &rb.nodes {
                    let (arm, ax) = self.rigid_arm(b, n, st.q[b][3]);
                    let t2 = ax.cross(&ax.cross(&arm));
                    for c in 0..ndf {
                        kg += r_node[n * ndf + c] * t2[c];
                    }
                }
                self.kmat.add(e, e, kg);
            }
        }
        if missing {
            // the contact connectivity grew: enlarge the pattern and assemble again
            self.extra_pairs.extend(new_pairs);
            self.extra_pairs.sort_unstable();
            self.extra_pairs.dedup();
            self.rebuild_pattern()?;
            return self.assemble(st, co, need_k, du_p, g_old);
        }
        self.residual.copy_from_slice(&r_node);
        Ok(Assembled {
            r_eq,
            g_node,
            force_scale: fscale.max(fext_norm),
            kp,
        })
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

    /// True when the last tangent has a non-symmetric material part: the solves are GMRES.
    fn nonsymmetric_solve(&self) -> bool {
        self.kcorr.as_ref().is_some_and(|k| !k.is_zero())
    }

    /// Solves `K x = b` with the current tangent (factorizing it): directly when it is the
    /// symmetric `kmat`, else by GMRES on `kmat + kcorr` (+ the contact's rank-one terms)
    /// preconditioned by `kmat`'s factor.
    ///
    /// The LU of a non-symmetric tangent is reused: GMRES on the current `kmat + kcorr` (+ the
    /// rank-one terms), right-preconditioned by the last LU, to [`LU_REUSE_TOLERANCE`]. The
    /// matrix is factorized again at the next solve after a reuse that took more than
    /// [`LU_REUSE_REFACTOR_AFTER`] iterations, and at once when a reuse fails within
    /// [`LU_REUSE_MAX_ITERATIONS`]; failures in a row back off (the next 1, 2, 4, 8 solves
    /// factorize). Between Newton iterations and increments only the elements that yield or
    /// unload and the contact nodes that switch change the tangent, so `A M⁻¹` is the identity
    /// plus a perturbation of low rank and GMRES converges in a few iterations, each one
    /// triangular solve with the LU: a fraction of a factorization.
    pub(crate) fn factor_and_solve(&mut self, rhs: &mut [f64]) -> Result<()> {
        if self.lu.is_some()
            && let Some(kcorr) = self.kcorr.as_ref().filter(|k| !k.is_zero())
        {
            let (kmat, low_rank) = (&self.kmat, &self.low_rank);
            let lu = self.lu.as_mut().expect("LU");
            if self.lu_skip == 0 && lu.is_factored() && self.options.nonsymmetric == NonsymmetricSolve::Lu {
                // the right-hand side, kept to start over if the reuse fails
                let b = rhs.to_vec();
                let matvec = iteration_matvec(kmat, kcorr, low_rank);
                let t0 = std::time::Instant::now();
                let (its, rel) = crate::sparse::gmres(
                    matvec,
                    |v: &mut [f64]| lu.solve_in_place(v),
                    &b,
                    rhs,
                    crate::sparse::GmresParams {
                        tolerance: LU_REUSE_TOLERANCE,
                        restart: LU_REUSE_MAX_ITERATIONS,
                        max_iterations: LU_REUSE_MAX_ITERATIONS,
                    },
                );
                self.stats.krylov_iterations += its;
                if crate::log::enabled() {
                    eprintln!(
                        "    LU reused: {its} GMRES iterations, relative residual {rel:.1e} ({:.3} s)",
                        t0.elapsed().as_secs_f64()
                    );
                }
                if rel <= LU_REUSE_TOLERANCE {
                    self.stats.lu_reuses += 1;
                    self.lu_skip = (its > LU_REUSE_REFACTOR_AFTER) as u32;
                    self.lu_backoff = 0;
                    return Ok(());
                }
                self.stats.lu_reuse_failures += 1;
                self.lu_backoff = (2 * self.lu_backoff).clamp(1, 8);
                self.lu_skip = self.lu_backoff + 1;
                rhs.copy_from_slice(&b);
            }
            self.lu_skip = self.lu_skip.saturating_sub(1);
            if !self.lu_current {
                *lu = crate::sparse::GeneralLu::new(&self.pattern)?;
                self.lu_current = true;
            }
            let t0 = std::time::Instant::now();
            lu.factor(kmat, kcorr)?;
            if crate::log::enabled() {
                eprintln!(
                    "    LU factorized ({} entries, {:.3} s)",
                    lu.nnz(),
                    t0.elapsed().as_secs_f64()
                );
            }
            self.stats.factorizations += 1;
            self.stats.lu_factorizations += 1;
            lu.solve_in_place(rhs);
            apply_woodbury(low_rank, rhs, |v| lu.solve_in_place(v));
            return Ok(());
        }
        let sym = self.symbolic.as_ref().expect("symbolic factor");
        let num = self.numeric.as_mut().expect("numeric factor");
        num.factor(sym, &self.kmat, false)?;
        self.stats.factorizations += 1;
        match self.kcorr.as_ref().filter(|k| !k.is_zero()) {
            None => num.solve_in_place(sym, rhs),
            Some(kcorr) => {
                let b = rhs.to_vec();
                let (kmat, low_rank) = (&self.kmat, &self.low_rank);
                let matvec = iteration_matvec(kmat, kcorr, low_rank);
                let (its, rel) = crate::sparse::gmres(
                    matvec,
                    |v: &mut [f64]| num.solve_in_place(sym, v),
                    &b,
                    rhs,
                    crate::sparse::GmresParams {
                        tolerance: GMRES_TOLERANCE,
                        restart: GMRES_RESTART,
                        max_iterations: GMRES_MAX_ITERATIONS,
                    },
                );
                self.stats.krylov_iterations += its;
                if crate::log::enabled() {
                    eprintln!(
                        "    GMRES: {its} iterations, relative residual {rel:.1e} ({:?} preconditioner)",
                        num.kind()
                    );
                }
            }
        }
        Ok(())
    }

    /// Solves `(K + Σ u vᵀ) x = b` with the rank-one terms of `low_rank` (Woodbury: one extra
    /// solve per term with the factor of the symmetric `K`); as `factor_and_solve` when there
    /// are none, or when the small capacitance system is singular.
    pub(crate) fn factor_and_solve_corrected(&mut self, rhs: &mut [f64]) -> Result<()> {
        self.factor_and_solve(rhs)?;
        let m = self.low_rank.len();
        // the non-symmetric (GMRES) solve has already applied the rank-one terms
        if m == 0 || self.nonsymmetric_solve() {
            return Ok(());
        }
        let sym = self.symbolic.as_ref().expect("symbolic factor");
        let num = self.numeric.as_mut().expect("numeric factor");
        apply_woodbury(&self.low_rank, rhs, |v| num.solve_in_place(sym, v));
        Ok(())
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
                        eprintln!("check_tangent: K[{i},{j}] = {:.6e}, FD = {fd:.6e}", k.get(i, j));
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
        let f = self.numeric.as_ref().map(|n| n.bytes()).unwrap_or(0);
        let k = self.kmat.values.len() * 8 + self.pattern.row_idx.len() * 8;
        let e: usize = self
            .blocks
            .iter()
            .map(|b| (b.ke.len() + b.me.len() + b.fe.len()) * 8)
            .sum();
        f + k + e
    }
}

/// Largest DOF move of the forward difference that gives `(∂K_e/∂u)[v]` [m]: small against
/// the elements (≥ 1 mm, so strains move by ≲ 1e-5) and large against round-off.
const KDV_STEP: f64 = 1e-8;

/// The symmetric part `(K + Kᵀ)/2` of the n×n element matrix `ke` into `out`: with the sparse
/// LU, `kmat` takes it and `kcorr` the rest (the LU factors their sum, so any split is exact).
/// An antisymmetric part at round-off (an elastic point of a non-associative material) is left
/// in `kmat` with the rest (`out` = `ke`), so that a model elastic everywhere keeps the
/// symmetric factorization.
fn symmetric_part_into(ke: &[f64], out: &mut [f64], n: usize) {
    let (mut kmax, mut amax) = (0.0f64, 0.0f64);
    for i in 0..n {
        for j in 0..n {
            let (a, b) = (ke[i * n + j], ke[j * n + i]);
            out[i * n + j] = 0.5 * (a + b);
            kmax = kmax.max(a.abs());
            amax = amax.max((a - b).abs());
        }
    }
    if amax <= 1e-12 * kmax {
        out.copy_from_slice(ke);
    }
}

/// Whether a transient's tangent gets the derivative of the Rayleigh force `β K_e(u) v` with
/// respect to `u` through `K_e`: `β (∂K_e/∂u)[Δu] v`. For an element with an energy
/// (hyperelastic, the F-bar solid as well as the membranes) `K_e` is its Hessian, whose
/// derivative is symmetric in all three slots, so the term equals `β (∂K_e/∂u)[v] Δu`: the
/// matrix `β dK_e(u + s v)/ds`, one more element evaluation. Without it Newton converges only
/// linearly once the contact has settled. Not for non-symmetric tangents (no energy).
fn kdv_wanted(co: Coeffs, need_k: bool, beta: f64, unsym: bool) -> bool {
    co.dynamic && co.damping_derivative && co.ck != 0.0 && need_k && beta != 0.0 && !unsym
}

/// Smallest `β × deformation rate` of an element for which the `(∂K_e/∂u)[v]` term is formed:
/// the term is `≈ β |∇v| K_e` (zero for a translation), and a tangent error of relative size
/// 1e-3 slows Newton by no more than a factor 1e-3 per iteration.
const KDV_MIN: f64 = 1e-3;

/// An element's velocity spread over its size [1/s]: the largest difference of a velocity
/// component between its nodes over the largest extent of its current positions.
fn deformation_rate(ed: &[usize], ndf: usize, nodes: &[[f64; 3]], u: &[f64], v: &[f64]) -> f64 {
    let (mut spread, mut size) = (0.0f64, 0.0f64);
    for c in 0..ndf.min(3) {
        let (mut vlo, mut vhi, mut xlo, mut xhi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for a in 0..ed.len() / ndf {
            let d = ed[a * ndf + c];
            let x = nodes[ed[a * ndf] / ndf][c] + u[d];
            vlo = vlo.min(v[d]);
            vhi = vhi.max(v[d]);
            xlo = xlo.min(x);
            xhi = xhi.max(x);
        }
        spread = spread.max(vhi - vlo);
        size = size.max(xhi - xlo);
    }
    if size > 0.0 { spread / size } else { f64::INFINITY }
}

/// Current position of node `n`.
pub(crate) fn nodes_pos(x0: &[[f64; 3]], u: &[f64], n: usize, ndf: usize) -> [f64; 3] {
    let mut p = x0[n];
    for c in 0..ndf {
        p[c] += u[n * ndf + c];
    }
    p
}

/// The DOFs of node `n` in its first `ndf` entries (ndf ≤ 3): the per-node assemblies (rigid
/// contact nodes, point masses) take fixed-size buffers instead of allocating per node.
fn node_dofs(n: usize, ndf: usize) -> [usize; 3] {
    std::array::from_fn(|c| n * ndf + c)
}

/// Scatters an element matrix through the DOF links. Returns true if an entry was missing
/// from the pattern.
fn scatter(
    links: &[Links],
    k: &mut SymMatrix,
    need_k: bool,
    ed: &[usize],
    kel: &[f64],
    kp: Option<&mut [f64]>,
    du_p: Option<&[f64]>,
) -> bool {
    // a symmetric element matrix: its upper-triangle entries only
    scatter_into(links, need_k, ed, kel, kp, du_p, |ea, eb, v| {
        ea > eb || k.add(ea, eb, v)
    })
}

/// Scatters a general (non-symmetric) element matrix through the DOF links into `k`, and its
/// product with the prescribed increments into `kp`.
fn scatter_general(
    links: &[Links],
    k: &mut SplitMatrix,
    need_k: bool,
    ed: &[usize],
    kel: &[f64],
    kp: Option<&mut [f64]>,
    du_p: Option<&[f64]>,
) -> bool {
    scatter_into(links, need_k, ed, kel, kp, du_p, |ea, eb, v| k.add(ea, eb, v))
}

/// The element matrix's entries through the DOF links into `add(eq_i, eq_j, value)` (false:
/// not in the pattern), and `kel · du_p` over the prescribed DOFs into `kp`.
fn scatter_into(
    links: &[Links],
    need_k: bool,
    ed: &[usize],
    kel: &[f64],
    kp: Option<&mut [f64]>,
    du_p: Option<&[f64]>,
    mut add: impl FnMut(usize, usize, f64) -> bool,
) -> bool {
    let nd = ed.len();
    let mut missing = false;
    if need_k {
        for i in 0..nd {
            for j in 0..nd {
                missing |= scatter_entry(links, ed, i, j, kel[i * nd + j], &mut add);
            }
        }
    }
    if let (Some(kp), Some(dp)) = (kp, du_p) {
        scatter_prescribed(links, ed, kel, kp, dp);
    }
    missing
}

/// Entry `(i, j)` of an element matrix, value `v`, through the DOF links into `add` (see
/// [`scatter_into`]); true if an entry was missing.
#[inline]
fn scatter_entry(
    links: &[Links],
    ed: &[usize],
    i: usize,
    j: usize,
    v: f64,
    add: &mut impl FnMut(usize, usize, f64) -> bool,
) -> bool {
    let (li, lj) = (links[ed[i]], links[ed[j]]);
    let mut missing = false;
    if v == 0.0 {
        return false;
    }
    for a in 0..li.n as usize {
        for b in 0..lj.n as usize {
            if !add(li.eq[a] as usize, lj.eq[b] as usize, li.c[a] * lj.c[b] * v) {
                missing = true;
            }
        }
    }
    missing
}

/// `kel · du_p` over the element's prescribed DOFs, through the links into `kp`.
fn scatter_prescribed(links: &[Links], ed: &[usize], kel: &[f64], kp: &mut [f64], dp: &[f64]) {
    let nd = ed.len();
    for j in 0..nd {
        let dj = dp[ed[j]];
        if dj == 0.0 || links[ed[j]].n != 0 {
            continue;
        }
        for i in 0..nd {
            let li = links[ed[i]];
            for a in 0..li.n as usize {
                kp[li.eq[a] as usize] += li.c[a] * kel[i * nd + j] * dj;
            }
        }
    }
}

/// [`Simulation::element_positions`]: flag of a position whose equations are in the opposite
/// order to the element's DOFs, and the entry that goes through the links instead.
const SCATTER_SWAP: u32 = 1 << 31;
const NO_POS: u32 = u32::MAX;

/// [`scatter`] of a block element's symmetric `kel` into `k` and, with `kc`, [`scatter_general`]
/// of its non-symmetric part into the split matrix, through the element's cached positions
/// `pos` (its upper-triangle entries, [`Simulation::element_positions`]): the same sums without
/// a search. Entries without a position go through the links. True if an entry was missing.
fn scatter_cached(
    links: &[Links],
    k: &mut SymMatrix,
    mut kc: Option<(&mut SplitMatrix, &[f64])>,
    ed: &[usize],
    kel: &[f64],
    pos: &[u32],
) -> bool {
    let nd = ed.len();
    let mut missing = false;
    let mut pi = pos.iter();
    for i in 0..nd {
        for j in i..nd {
            let p = *pi.next().unwrap();
            if p == NO_POS {
                let mut add_k = |ea: usize, eb: usize, v: f64| ea > eb || k.add(ea, eb, v);
                missing |= scatter_entry(links, ed, i, j, kel[i * nd + j], &mut add_k);
                if j != i {
                    missing |= scatter_entry(links, ed, j, i, kel[j * nd + i], &mut add_k);
                }
                if let Some((kc, kcel)) = kc.as_mut() {
                    let mut add_c = |ea: usize, eb: usize, v: f64| kc.add(ea, eb, v);
                    missing |= scatter_entry(links, ed, i, j, kcel[i * nd + j], &mut add_c);
                    if j != i {
                        missing |= scatter_entry(links, ed, j, i, kcel[j * nd + i], &mut add_c);
                    }
                }
                continue;
            }
            let swap = p & SCATTER_SWAP != 0;
            let p = (p & !SCATTER_SWAP) as usize;
            let (ij, ji) = (i * nd + j, j * nd + i);
            // the upper triangle's (eq_i ≤ eq_j) entry of kel; of kc's, upper and lower
            k.values[p] += if swap { kel[ji] } else { kel[ij] };
            if let Some((kc, kcel)) = kc.as_mut() {
                if i == j {
                    kc.upper.values[p] += kcel[ij];
                } else {
                    let (up, lo) = if swap {
                        (kcel[ji], kcel[ij])
                    } else {
                        (kcel[ij], kcel[ji])
                    };
                    kc.upper.values[p] += up;
                    kc.lower.values[p] += lo;
                }
            }
        }
    }
    missing
}

/// GMRES of the non-symmetric solves: relative residual, restart length, iteration cap.
/// An inexact Newton correction: a linear residual of 1e-5 of the right-hand side keeps the
/// Newton reduction per iteration ≈ 1e-5 or better (the Newton tolerances are 1e-3…1e-6 of
/// the force level), at about half the Krylov iterations that 1e-8 took.
const GMRES_TOLERANCE: f64 = 1e-5;
const GMRES_RESTART: usize = 40;
const GMRES_MAX_ITERATIONS: usize = 200;

/// Reuse of an earlier LU as the preconditioner ([`Simulation::factor_and_solve`]): the linear
/// residual asked of the Newton correction, far below the Newton tolerances (1e-3…1e-6 of the
/// force level), so that the iterates are those of the factorized solve; the Krylov iterations
/// allowed (one restart cycle) before the matrix is factorized after all; and the count past
/// which the next solve factorizes. A triangular solve with the LU costs a small fraction of
/// the factorization (Quick spindle test on soil: 26 732 equations), so a reuse of up to
/// 15 iterations is still the cheaper solve.
const LU_REUSE_TOLERANCE: f64 = 1e-6;
const LU_REUSE_MAX_ITERATIONS: usize = 20;
const LU_REUSE_REFACTOR_AFTER: usize = 10;

/// `y = (kmat + kcorr + Σ u vᵀ) x`: the whole iteration matrix, the contact's rank-one terms
/// included.
fn iteration_matvec<'a>(
    kmat: &'a SymMatrix,
    kcorr: &'a SplitMatrix,
    low_rank: &'a [RankOne],
) -> impl Fn(&[f64], &mut [f64]) + 'a {
    move |x: &[f64], y: &mut [f64]| {
        kmat.mul_vec(x, y);
        kcorr.add_mul_vec(x, y);
        for RankOne { u, v } in low_rank {
            let vx: f64 = v.iter().map(|&(e, c)| c * x[e]).sum();
            u.iter().for_each(|&(e, c)| y[e] += c * vx);
        }
    }
}

/// Woodbury update: given `x = K⁻¹ b` in `rhs` and `solve` = `K⁻¹`, turns it into
/// `(K + Σ u vᵀ)⁻¹ b` for the rank-one terms `low_rank` (one extra solve per term and an m×m
/// capacitance system); leaves `x` as it is when that system is singular.
fn apply_woodbury(low_rank: &[RankOne], rhs: &mut [f64], mut solve: impl FnMut(&mut [f64])) {
    let m = low_rank.len();
    if m == 0 {
        return;
    }
    let mut z = Vec::with_capacity(m);
    for RankOne { u, .. } in low_rank {
        let mut zj = vec![0.0; rhs.len()];
        for &(e, x) in u {
            zj[e] += x;
        }
        solve(&mut zj);
        z.push(zj);
    }
    let dot = |v: &[(usize, f64)], x: &[f64]| v.iter().map(|&(e, c)| c * x[e]).sum::<f64>();
    let cap = nalgebra::DMatrix::from_fn(m, m, |i, j| (i == j) as u8 as f64 + dot(&low_rank[i].v, &z[j]));
    let w = nalgebra::DVector::from_fn(m, |i, _| dot(&low_rank[i].v, rhs));
    if let Some(c) = cap.lu().solve(&w)
        && c.iter().all(|x| x.is_finite())
    {
        for (j, zj) in z.iter().enumerate() {
            for (r, zz) in rhs.iter_mut().zip(zj) {
                *r -= c[j] * zz;
            }
        }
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
