//! The assembly of the residual and the tangent at a trial state, along its steps: the
//! parallel element loop, the scatter of the element matrices through the DOF links, the
//! springs and point masses, the external loads, the contacts, the HHT history term and the
//! rigid bodies' generalized coordinates. Each step adds to the node-space sums ([`Sums`]) in
//! this order, so that the round-off is the same whatever the model holds.

use super::{Assembled, BlockData, Coeffs, ElemGeom, Links, Simulation, State};
use crate::contact::{
    CHATTER_SWITCHES, NodeContact, NodeMotion, SegmentPoint, SteadyCoupling, SteadyPair, TriGrid, closest_triangle,
    node_rigid, node_segment, steady_line,
};
use crate::element::{SolidOut, SolidScratch, membrane_element, pressure_face, solid_element};
use crate::error::{FeError, Result};
use crate::linsolve::{NonsymmetricSolve, RankOne};
use crate::material::{History, N_HIST};
use crate::mesh::Dim;
use crate::model::{ContactTarget, Load, SectionKind};
use crate::sparse::{SplitMatrix, SymMatrix};
use nalgebra::Vector3;
use rayon::prelude::*;

/// What one assembly is asked for: the time-integration coefficients, whether the tangent is
/// wanted, and the prescribed increments for the predictor product `K_fp Δu_p`.
#[derive(Clone, Copy)]
struct Request<'a> {
    co: Coeffs,
    need_k: bool,
    du_p: Option<&'a [f64]>,
}

impl Request<'_> {
    /// Whether element matrices are scattered at all (into the tangent or into `K_fp Δu_p`).
    fn any_matrix(&self) -> bool {
        self.need_k || self.du_p.is_some()
    }

    /// Whether the mass enters (a transient, or a static step with a mass term).
    fn with_mass(&self) -> bool {
        self.co.dynamic || self.co.cm != 0.0
    }
}

/// The node-space sums of one assembly.
struct Sums {
    /// Residual `r = M a + c_k g` per node DOF.
    r_node: Vec<f64>,
    /// Internal minus external force `g = f + C v − f_ext` per node DOF.
    g_node: Vec<f64>,
    /// `K_fp Δu_p` in equation space, when asked.
    kp: Option<Vec<f64>>,
    /// Largest internal force component: the residual's scale.
    fscale: f64,
    /// Largest external force component.
    fext_norm: f64,
    /// Whether an entry was missing from the sparsity pattern.
    missing: bool,
    /// The equation pairs a node-to-segment contact needs and the pattern lacks.
    new_pairs: Vec<(usize, usize)>,
}

impl Sums {
    /// Scatters the matrix `kel` of the DOFs `ed` (a spring, point mass, pressure or contact
    /// term) through the links, into the tangent and/or `K_fp Δu_p` as the assembly asks;
    /// returns whether an entry was missing from the pattern (also recorded in `missing`).
    fn add_matrix(&mut self, rq: Request, links: &[Links], kmat: &mut SymMatrix, ed: &[usize], kel: &[f64]) -> bool {
        if !rq.any_matrix() {
            return false;
        }
        let missing = scatter(links, kmat, rq.need_k, ed, kel, self.kp.as_deref_mut(), rq.du_p);
        self.missing |= missing;
        missing
    }
}

impl Simulation {
    /// Assembles the residual (and the tangent into `self.kmat` if `need_k`) at state `st`.
    /// `du_p`: prescribed increments for the predictor product `K_fp Δu_p`; `g_old`: the last
    /// converged `g` of an HHT-α step.
    pub(crate) fn assemble(
        &mut self,
        st: &State,
        co: Coeffs,
        need_k: bool,
        du_p: Option<&[f64]>,
        g_old: Option<&[f64]>,
    ) -> Result<Assembled> {
        self.stats.assemblies += 1;
        self.compute_links(st);
        // element tangents are also needed for the β-damping forces C v = β K v
        let any_beta = self.model.sections.iter().any(|s| s.beta != 0.0);
        let want_k_elem = need_k || (co.dynamic && any_beta) || du_p.is_some();
        if co.dynamic || co.cm != 0.0 || self.model.loads.iter().any(|l| matches!(l, Load::Gravity { .. })) {
            self.ensure_mass();
        }
        self.evaluate_elements(st, co, need_k, want_k_elem)?;
        let rq = Request { co, need_k, du_p };
        let ndof = self.kinds.len();
        let mut s = Sums {
            r_node: vec![0.0; ndof],
            g_node: vec![0.0; ndof],
            kp: du_p.map(|_| vec![0.0; self.n_eq]),
            fscale: 0.0,
            fext_norm: 0.0,
            missing: false,
            new_pairs: Vec::new(),
        };
        if need_k {
            self.kmat.fill_zero();
            if let Some(k) = self.kcorr.as_mut() {
                k.fill_zero();
            }
            self.low_rank.clear();
        }
        self.scatter_elements(st, rq, &mut s);
        self.add_springs(st, rq, &mut s);
        if rq.with_mass() {
            self.add_point_masses(st, rq, &mut s);
        }
        self.add_loads(st, rq, &mut s);
        for ci in 0..self.model.contacts.len() {
            match &self.model.contacts[ci].target {
                ContactTarget::Rigid(_) => self.add_rigid_contact(ci, st, rq, &mut s),
                ContactTarget::Deformable(_) => self.add_deformable_contact(ci, st, rq, &mut s),
            }
        }
        // HHT history term (node space)
        if let Some(go) = g_old {
            for (r, g) in s.r_node.iter_mut().zip(go) {
                *r -= (co.ck - 1.0) * g;
            }
        }
        let r_eq = self.equation_residual(st, rq, g_old, &mut s);
        if s.missing {
            // the contact connectivity grew: enlarge the pattern and assemble again
            self.extra_pairs.extend(s.new_pairs);
            self.extra_pairs.sort_unstable();
            self.extra_pairs.dedup();
            self.rebuild_pattern()?;
            return self.assemble(st, co, need_k, du_p, g_old);
        }
        self.residual.copy_from_slice(&s.r_node);
        Ok(Assembled {
            r_eq,
            g_node: s.g_node,
            force_scale: s.fscale.max(s.fext_norm),
            kp: s.kp,
        })
    }

    /// The element loop (parallel over each block's elements): internal forces into `fe`, the
    /// tangents into `ke` (with the preconditioner's or the symmetric part of a non-symmetric
    /// one after it), the `(∂K_e/∂u)[v]` matrices into `kdv`, the trial history.
    fn evaluate_elements(&mut self, st: &State, co: Coeffs, need_k: bool, want_k_elem: bool) -> Result<()> {
        let ndf = self.ndf;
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
                    time: st.time,
                });
            }
        }
        Ok(())
    }

    /// The element terms into the sums and the matrices: `r_e = M a + c_k (f + C v)` with the
    /// Rayleigh damping `C = β K_e + α M`, and the iteration matrix
    /// `c_m M + c_k ((1 + c_c β) K_e + c_c α M + β (∂K_e/∂u)[v])`; of a non-symmetric tangent
    /// the preconditioner's (or symmetric) part to `kmat` and the rest to `kcorr`.
    fn scatter_elements(&mut self, st: &State, rq: Request, sums: &mut Sums) {
        let Request { co, need_k, du_p } = rq;
        let dynamic = co.dynamic;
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
                    sums.fscale = sums.fscale.max(f.abs());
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
                    sums.r_node[ed[i]] += fel[i];
                    sums.g_node[ed[i]] += gel[i];
                }
                if rq.any_matrix() {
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
                            sums.missing |= scatter_cached(
                                &self.links,
                                &mut self.kmat,
                                kc,
                                ed,
                                &kel,
                                &pos[e * npos..(e + 1) * npos],
                            );
                        }
                        if let (Some(kp), Some(dp)) = (sums.kp.as_deref_mut(), du_p) {
                            if unsym {
                                scatter_prescribed(&self.links, ed, &kcorr_el, kp, dp);
                            }
                            scatter_prescribed(&self.links, ed, &kel, kp, dp);
                        }
                    } else {
                        if let Some((kc, kcorr_el)) = kc {
                            sums.missing |=
                                scatter_general(&self.links, kc, need_k, ed, kcorr_el, sums.kp.as_deref_mut(), du_p);
                        }
                        sums.missing |= scatter(
                            &self.links,
                            &mut self.kmat,
                            need_k,
                            ed,
                            &kel,
                            sums.kp.as_deref_mut(),
                            du_p,
                        );
                    }
                }
            }
        }
    }

    /// The springs (node to ground or node to node, per DOF, with their dampers).
    fn add_springs(&mut self, st: &State, rq: Request, sums: &mut Sums) {
        let Request { co, .. } = rq;
        let (ndf, dynamic) = (self.ndf, co.dynamic);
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
                sums.r_node[ed[c]] += co.ck * f;
                sums.g_node[ed[c]] += f;
                kel[c * nd + c] += kk;
                if two {
                    sums.r_node[ed[ndf + c]] -= co.ck * f;
                    sums.g_node[ed[ndf + c]] -= f;
                    kel[(ndf + c) * nd + ndf + c] += kk;
                    kel[c * nd + ndf + c] -= kk;
                    kel[(ndf + c) * nd + c] -= kk;
                }
                sums.fscale = sums.fscale.max(f.abs());
            }
            sums.add_matrix(rq, &self.links, &mut self.kmat, &ed, &kel);
        }
    }

    /// The point masses' inertia and mass-proportional damping.
    fn add_point_masses(&mut self, st: &State, rq: Request, sums: &mut Sums) {
        let Request { co, .. } = rq;
        let ndf = self.ndf;
        let alpha_m = self.model.alpha_damping;
        for pm in &self.model.point_masses {
            let ed_all = node_dofs(pm.node, ndf);
            let ed = &ed_all[..ndf];
            let mut kel_all = [0.0; 9];
            let kel = &mut kel_all[..ndf * ndf];
            for c in 0..ndf {
                let ma = pm.mass * st.a[ed[c]];
                let cv = alpha_m * pm.mass * st.v[ed[c]];
                sums.r_node[ed[c]] += ma + co.ck * cv;
                sums.g_node[ed[c]] += cv;
                kel[c * ndf + c] = co.cm * pm.mass + co.ck * co.cc * alpha_m * pm.mass;
            }
            sums.add_matrix(rq, &self.links, &mut self.kmat, ed, kel);
        }
    }

    /// The external loads at the trial time: nodal forces, gravity on the element and point
    /// masses, follower pressure on faces (with the symmetric part of its stiffness).
    fn add_loads(&mut self, st: &State, rq: Request, sums: &mut Sums) {
        let Request { co, .. } = rq;
        let (ndf, t) = (self.ndf, st.time);
        let axi = self.model.mesh.dim == Dim::Axisymmetric;
        for load in &self.model.loads {
            match load {
                Load::Nodal {
                    nodes,
                    force,
                    amplitude,
                } => {
                    let s = amplitude.at(t);
                    for &n in nodes {
                        for (c, fc) in force.iter().enumerate().take(ndf) {
                            let f = fc * s;
                            sums.r_node[n * ndf + c] -= co.ck * f;
                            sums.g_node[n * ndf + c] -= f;
                            sums.fext_norm = sums.fext_norm.max(f.abs());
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
                                sums.r_node[ed[i]] -= co.ck * f;
                                sums.g_node[ed[i]] -= f;
                                sums.fext_norm = sums.fext_norm.max(f.abs());
                            }
                        }
                    }
                    for pm in &self.model.point_masses {
                        for (c, ac) in acceleration.iter().enumerate().take(ndf) {
                            let f = pm.mass * ac * s;
                            sums.r_node[pm.node * ndf + c] -= co.ck * f;
                            sums.g_node[pm.node * ndf + c] -= f;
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
                            if rq.any_matrix() { Some(&mut ke) } else { None },
                        );
                        for i in 0..nd {
                            sums.r_node[ed[i]] -= co.ck * fe[i];
                            sums.g_node[ed[i]] -= fe[i];
                            sums.fext_norm = sums.fext_norm.max(fe[i].abs());
                        }
                        if rq.any_matrix() {
                            // stiffness −∂f_ext/∂u, symmetric part
                            let mut ks = vec![0.0; nd * nd];
                            for i in 0..nd {
                                for j in 0..nd {
                                    ks[i * nd + j] = -0.5 * co.ck * (ke[i * nd + j] + ke[j * nd + i]);
                                }
                            }
                            sums.add_matrix(rq, &self.links, &mut self.kmat, &ed, &ks);
                        }
                    }
                }
                Load::RigidBody { .. } => {}
            }
        }
    }

    /// A rigid contact's node forces and tangents at `st`: along the lines of a steady-state
    /// transport (with its slip couplings), or node by node from the committed positions.
    fn evaluate_rigid_contact(&mut self, ci: usize, st: &State) -> (Vec<(usize, NodeContact)>, Vec<SteadyCoupling>) {
        let (ndf, t, t_old) = (self.ndf, st.time, self.state.time);
        let c = &self.model.contacts[ci];
        let ContactTarget::Rigid(surf) = &c.target else {
            return (Vec::new(), Vec::new());
        };
        let states = &mut self.contact_state[ci];
        let committed = &self.state;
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
        (evaluated, couplings)
    }

    /// A rigid contact's terms: the node forces and tangents, and as rank-one terms of the
    /// iteration matrix the slip coupling of chattering nodes and the transport's couplings.
    fn add_rigid_contact(&mut self, ci: usize, st: &State, rq: Request, sums: &mut Sums) {
        let (evaluated, couplings) = self.evaluate_rigid_contact(ci, st);
        let Request { co, need_k, .. } = rq;
        let ndf = self.ndf;
        let c = &self.model.contacts[ci];
        let states = &self.contact_state[ci];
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
                sums.r_node[ed[i]] += co.ck * nc.f[i];
                sums.g_node[ed[i]] += nc.f[i];
                sums.fscale = sums.fscale.max(nc.f[i].abs());
                for j in 0..ndf {
                    kel[i * ndf + j] = co.ck * nc.k[(i, j)];
                }
            }
            sums.add_matrix(rq, &self.links, &mut self.kmat, ed, kel);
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

    /// A node-to-segment contact's terms; the equation pairs it needs beyond the pattern are
    /// collected for the pattern's rebuild.
    fn add_deformable_contact(&mut self, ci: usize, st: &State, rq: Request, sums: &mut Sums) {
        let Request { co, .. } = rq;
        let c = &self.model.contacts[ci];
        let ContactTarget::Deformable(master) = &c.target else {
            return;
        };
        let states = &mut self.contact_state[ci];
        let committed = &self.state;
        let mesh_nodes = &self.model.mesh.nodes;
        let pos = |n: usize| Vector3::from(nodes_pos(mesh_nodes, &st.u, n, 3));
        let pos_old = |n: usize| Vector3::from(nodes_pos(mesh_nodes, &committed.u, n, 3));
        let grid = TriGrid::new(&master.triangles, &pos);
        for (k, &n) in c.slave_nodes.iter().enumerate() {
            let xs = pos(n);
            let cand = grid.candidates(&xs);
            let found = closest_triangle(&xs, &master.triangles, &pos, &cand, c.search_depth, states[k].segment);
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
                    sums.r_node[ed[i]] += co.ck * sc.f[i];
                    sums.g_node[ed[i]] += sc.f[i];
                    sums.fscale = sums.fscale.max(sc.f[i].abs());
                    for j in 0..12 {
                        kel[i * 12 + j] = co.ck * sc.k[i * 12 + j];
                    }
                }
                if sums.add_matrix(rq, &self.links, &mut self.kmat, &ed, &kel) {
                    for &a in &ed {
                        for &bb in &ed {
                            let la = self.links[a];
                            let lb = self.links[bb];
                            for x in 0..la.n as usize {
                                for y in 0..lb.n as usize {
                                    sums.new_pairs.push((la.eq[x] as usize, lb.eq[y] as usize));
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// The node-space residual to equation space through the links, and the rigid bodies'
    /// generalized coordinates: their own inertia and damping, the generalized loads (stored
    /// after the node DOFs in `g`), the geometric stiffness of the rotation.
    fn equation_residual(&mut self, st: &State, rq: Request, g_old: Option<&[f64]>, sums: &mut Sums) -> Vec<f64> {
        let Request { co, need_k, .. } = rq;
        let (ndf, t, dynamic) = (self.ndf, st.time, co.dynamic);
        let ndof = self.kinds.len();
        let alpha_m = self.model.alpha_damping;
        let mut r_eq = vec![0.0; self.n_eq];
        for (l, r) in self.links.iter().zip(&sums.r_node) {
            for k in 0..l.n as usize {
                r_eq[l.eq[k] as usize] += l.c[k] * r;
            }
        }
        // rigid bodies: own inertia and damping, generalized loads (stored after the node
        // DOFs in g), geometric stiffness of the rotation
        sums.g_node.resize(ndof + 4 * self.model.rigid_bodies.len(), 0.0);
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
                        sums.fext_norm = sums.fext_norm.max(f.abs());
                    }
                }
                sums.g_node[ndof + 4 * b + k] = g;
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
                        kg += sums.r_node[n * ndf + c] * t2[c];
                    }
                }
                self.kmat.add(e, e, kg);
            }
        }
        r_eq
    }
}

/// Largest DOF move of the forward difference that gives `(∂K_e/∂u)[v]` (m): small against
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

/// An element's velocity spread over its size (1/s): the largest difference of a velocity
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
pub(super) const SCATTER_SWAP: u32 = 1 << 31;
pub(super) const NO_POS: u32 = u32::MAX;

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
