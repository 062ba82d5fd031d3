//! The tire-on-soil rig: the FE tire (`crate::tire::Tire3d`) on a soil block, the rim a rigid
//! body (free vertically under the spindle load, optionally free to roll, towed or pushed
//! sideways through stiff springs from a driven node), node-to-segment contact of the tread and
//! sidewall faces on the soil top with Coulomb friction.
//!
//! Conventions (those of the tire module): x forward, y along the axle (left), z up, hub at the
//! origin; a positive rotation about +y is forward rolling. Pseudo-time: `t ∈ [0, 1]` gravity
//! (soil and tire), then the test's stages. Forces are those of the ground on the tire
//! (`contact_force`), doubled for a half model.

use crate::soil::block::{BlockSpec, block_mesh, push_gravity, support};
use crate::soil::file::{Soil, SoilModel};
use crate::tire::Tire3d;
use fe_engine::error::{FeError, Result};
use fe_engine::model::{Amplitude, Dirichlet, Load, Model, RigidBody, Section, Spring};
use fe_engine::{Simulation, SolverOptions};
use std::collections::BTreeSet;

/// Gravitational acceleration (ring_model's), m/s².
pub const G: f64 = ring_model::params::GRAVITY;

/// Stiffness of the towing / steering springs between the driven node and the hub, N/m: the
/// hub lags the driven node by F/k ≈ 0.1 mm at 10 kN.
pub const TOW_STIFFNESS: f64 = 1e8;

/// Soft vertical spring from the hub to the ground, N/m, that keeps the free vertical
/// coordinate of the rim defined if a Newton iterate lifts the tire off the soil; its force
/// (≈ 1e3 N/m × the hub's travel, < 0.5 % of the load) is reported, the soil reaction is
/// measured directly.
pub const HUB_SPRING: f64 = 1e3;

/// Stiffness of the spin-restraint spring on the topmost rim node (full tire), N/m: holds the
/// free spin of a rolling rig while it settles and is pressed (friction gives no stiffness at
/// zero contact pressure).
pub const SPIN_RESTRAINT: f64 = 1e7;

/// Initial overlap of the tire's lowest point into the soil top, m (contact from the start).
pub const INITIAL_OVERLAP: f64 = 1e-4;

pub use crate::vtest::options::{RigOptions, SOIL_PENALTY_FACTOR};

/// The tire–soil contact law: the tire file's friction coefficient (0.8, the thesis's), normal
/// penalty `penalty_factor · M / h` ([`RigOptions::penalty_factor`]), tangential half of it.
pub fn soil_contact_law(t3: &Tire3d, soil: &Soil, h: f64, penalty_factor: f64) -> fe_engine::contact::ContactLaw {
    let eps = penalty_factor * soil.oedometric() / h;
    fe_engine::contact::ContactLaw {
        penalty_normal: eps,
        penalty_tangent: 0.5 * eps,
        friction: t3.contact.friction,
    }
}

/// How the rim moves.
#[derive(Clone, Debug, Default)]
pub struct RimFreedom {
    /// Towed along x through a spring from a driven node whose x displacement is the
    /// amplitude's value (metres), otherwise x fixed.
    pub tow_x: Option<Amplitude>,
    /// Pushed along y through a spring from the driven node (its y displacement, metres).
    pub tow_y: Option<Amplitude>,
    /// Vertical position control: the hub follows the driven node's z (its displacement,
    /// metres) through a spring of stiffness `z_stiffness` (stiff: displacement control; soft:
    /// a suspension that stabilises load control).
    pub tow_z: Option<Amplitude>,
    pub z_stiffness: f64,
    /// Free laterally (a lateral force may act); excludes `tow_y`.
    pub free_y: bool,
    /// Free to spin about the axle (rolling).
    pub spin: bool,
    /// Rim mass and spin inertia (transients).
    pub mass: f64,
    pub inertia: f64,
}

/// The assembled rig: the simulation and what is needed to read it.
pub struct SoilRig {
    pub sim: Simulation,
    pub info: RigInfo,
}

/// Indices and reference values of a rig (read-only during a solve).
#[derive(Clone, Debug)]
pub struct RigInfo {
    /// Rim rigid body index.
    pub body: usize,
    /// Nodes of the tire (the first `n_tire` nodes).
    pub n_tire: usize,
    /// Extra node at the hub (part of the rim body).
    pub hub_node: usize,
    /// Driven node of the towing springs.
    pub driver_node: usize,
    /// Contact pair index of the soil contact.
    pub contact: usize,
    /// Soil top nodes.
    pub top_nodes: Vec<usize>,
    /// Their z displacement after gravity (the settled surface).
    pub top_settled: Vec<f64>,
    /// Height of the settled surface far from the tire (median of the settled top), m.
    pub far_level: f64,
    /// Index of the spindle load in `sim.model.loads`.
    pub load_index: usize,
    /// Index in `sim.model.springs` of the driven node–hub spring (x, y, z stiffnesses).
    pub tow_spring: usize,
    /// Index of the spin-restraint spring (with `spin`), to be zeroed before rolling.
    pub spin_spring: Option<usize>,
    /// Lateral spindle load index (if free in y).
    pub lateral_index: Option<usize>,
    /// Torque load index (if spinning).
    pub torque_index: Option<usize>,
    /// Half model (symmetry plane y = 0): forces are doubled on output.
    pub half: bool,
    /// The soil nodes are the contact slaves (forces on the tire are minus the slave forces).
    pub soil_slave: bool,
    pub top_z: f64,
    pub spec: BlockSpec,
}

/// Keeps the half `y ≥ 0` of a revolved tire: elements with a node at y < 0 are dropped, the
/// orphaned nodes fixed, the sets, surfaces and loads filtered, the mid-plane nodes held in y.
/// Fails if an element straddles the mid-plane.
pub fn half_tire(t3: &Tire3d) -> Result<(Model, Vec<usize>, Vec<usize>)> {
    let mut m = t3.model.clone();
    let eps = 1e-9;
    let y = |n: usize| m.mesh.nodes[n][1];
    let mut used = vec![false; m.mesh.n_nodes()];
    let mut blocks = Vec::new();
    for b in &m.mesh.blocks {
        let mut nb = fe_engine::mesh::Block::new(b.name.clone(), b.kind);
        for e in 0..b.len() {
            let el = b.element(e);
            let lo = el.iter().map(|&n| y(n)).fold(f64::INFINITY, f64::min);
            let hi = el.iter().map(|&n| y(n)).fold(f64::NEG_INFINITY, f64::max);
            if lo < -eps && hi > eps {
                return Err(FeError::InvalidModel(format!(
                    "half tire: element {e} of block `{}` straddles the mid-plane",
                    b.name
                )));
            }
            if lo >= -eps {
                nb.push(el);
                for &n in el {
                    used[n] = true;
                }
            }
        }
        blocks.push(nb);
    }
    m.mesh.blocks = blocks;
    let keep = |n: &usize| used[*n];
    for v in m.mesh.node_sets.values_mut() {
        v.retain(keep);
    }
    for v in m.mesh.surfaces.values_mut() {
        v.retain(|f| f.iter().all(keep));
    }
    for l in m.loads.iter_mut() {
        if let Load::Pressure { faces, .. } = l {
            faces.retain(|f| f.iter().all(keep));
        }
    }
    let orphans: Vec<usize> = (0..m.mesh.n_nodes()).filter(|&n| !used[n]).collect();
    let mid: Vec<usize> = (0..m.mesh.n_nodes())
        .filter(|&n| used[n] && y(n).abs() <= eps)
        .collect();
    if !orphans.is_empty() {
        for c in 0..3 {
            m.dirichlet.push(Dirichlet {
                nodes: orphans.clone(),
                component: c,
                value: 0.0,
                amplitude: Amplitude::Constant,
            });
        }
    }
    Ok((m, mid, orphans))
}

/// Options of the rig.
#[derive(Clone, Debug)]
pub struct RigSpec {
    pub block: BlockSpec,
    pub freedom: RimFreedom,
    /// Vertical spindle load (full tire), N, and its amplitude.
    pub load: f64,
    pub load_amplitude: Amplitude,
    /// Lateral spindle force (full tire), N, and its amplitude (with `freedom.free_y`).
    pub lateral: f64,
    pub lateral_amplitude: Amplitude,
    /// Driving torque (full tire), N m, and its amplitude (with `freedom.spin`).
    pub torque: f64,
    pub torque_amplitude: Amplitude,
    /// Gravity on the tire as well (the spindle load then excludes the tire's weight).
    pub tire_gravity: bool,
    /// Search depth of the node-to-segment contact, m.
    pub search_depth: f64,
    /// Contact direction: the soil surface nodes are the slaves against the tire's tread and
    /// sidewall faces (true, the default: the softer body slaves, so that its nodal contact
    /// forces do not punch dimples into a plastic master surface), or the tire's nodes against
    /// the soil surface (false).
    pub soil_slave: bool,
    /// The sidewall faces are contact slaves too (besides the tread and shoulder faces).
    pub sidewall_contact: bool,
    /// Normal contact penalty factor ([`RigOptions::penalty_factor`]).
    pub penalty_factor: f64,
    /// The soil starts at rest under its weight ([`RigOptions::at_rest`]).
    pub at_rest: bool,
    /// Linear solver of the non-symmetric tangents ([`crate::tire::TestOptions::nonsymmetric`]).
    pub nonsymmetric: fe_engine::NonsymmetricSolve,
}

impl RigSpec {
    /// A rig on `block` with the rim moving as `freedom` and no spindle force, lateral force or
    /// torque; gravity on the tire too; the tire's nodes as the contact slaves (with the
    /// sidewall faces, the contact penalty and the initial state as `opts.soil_rig` says), 30 mm
    /// search depth, the non-symmetric solver `opts.nonsymmetric` (the reused LU if none).
    pub fn new(block: BlockSpec, freedom: RimFreedom, opts: &crate::tire::TestOptions) -> Self {
        let rig = &opts.soil_rig;
        RigSpec {
            block,
            freedom,
            load: 0.0,
            load_amplitude: Amplitude::Constant,
            lateral: 0.0,
            lateral_amplitude: Amplitude::Constant,
            torque: 0.0,
            torque_amplitude: Amplitude::Constant,
            tire_gravity: true,
            search_depth: 0.03,
            soil_slave: false,
            sidewall_contact: rig.sidewall_contact,
            penalty_factor: rig.penalty_factor,
            at_rest: rig.at_rest,
            nonsymmetric: opts.nonsymmetric.unwrap_or_default(),
        }
    }
}

/// The tire (halved on the mid-plane for a half block, its mid-plane nodes held in y) with its
/// soil contact faces, and the soil block under it with its supports and gravity: the model,
/// the tire nodes without an element after halving, the number of tire nodes, the block's top
/// and its spec.
struct TireOnSoil {
    m: Model,
    orphans: Vec<usize>,
    n_tire: usize,
    top_z: f64,
    bs: BlockSpec,
}

/// The tire and the soil block of the rig (see [`TireOnSoil`]).
fn tire_on_soil(t3: &Tire3d, soil: &Soil, model: SoilModel, spec: &RigSpec) -> Result<TireOnSoil> {
    let half = spec.block.half;
    let (mut m, mid, orphans) = if half {
        half_tire(t3)?
    } else {
        (t3.model.clone(), Vec::new(), Vec::new())
    };
    if !mid.is_empty() {
        m.dirichlet.push(Dirichlet {
            nodes: mid,
            component: 1,
            value: 0.0,
            amplitude: Amplitude::Constant,
        });
    }
    let n_tire = m.mesh.n_nodes();
    // slave faces: tread and sidewall
    let mut slave = m.mesh.surface(&t3.sets.tread_surface)?.to_vec();
    if spec.sidewall_contact
        && let Ok(s) = m.mesh.surface("sidewall_surface")
    {
        slave.extend_from_slice(s);
    }
    m.mesh.surfaces.insert("soil_slave".into(), slave);
    // soil block
    let top_z = t3.bottom_z + INITIAL_OVERLAP;
    let mut bs = spec.block.clone();
    bs.top_z = top_z;
    let soil_mesh = block_mesh(&bs);
    m.mesh.append(&soil_mesh)?;
    m.add_section(Section::solid("soil", soil.material(model)?));
    support(&mut m, half)?;
    let grav = Amplitude::Ramp { t0: 0.0, t1: 1.0 };
    // the soil starts at rest under its weight (geostatic stress, gravity on from the start)
    // or stress-free, settling under gravity ramped with the tire's
    let soil_grav = if spec.at_rest {
        m.initial_stress.push(soil.initial_stress("soil", 2, top_z));
        Amplitude::Constant
    } else {
        grav.clone()
    };
    push_gravity(&mut m, "soil", soil.density, G, soil_grav)?;
    if spec.tire_gravity {
        // the tire's blocks only: nodal forces of its consistent masses through Load::Gravity
        // would also load the soil, so the tire's weight goes on as nodal forces too
        tire_gravity(&mut m, n_tire, grav.clone())?;
    }
    Ok(TireOnSoil {
        m,
        orphans,
        n_tire,
        top_z,
        bs,
    })
}

/// The rim's parts in the model: the hub and driven nodes, the rim body, the tow spring (hub to
/// driven node) and, for a spinning rim, the spin restraint.
struct RimParts {
    hub_node: usize,
    driver_node: usize,
    body: usize,
    tow_spring: usize,
    spin_spring: Option<usize>,
}

/// Adds the hub and the driven node, the rim as a rigid body with the spec's freedom (its mass
/// and inertia halved on a half block), the driven node's prescribed motion, the tow spring,
/// the hub's ground spring and, for a spinning rim, the spin restraint.
fn rim_parts(m: &mut Model, t3: &Tire3d, spec: &RigSpec) -> Result<RimParts> {
    let half = spec.block.half;
    let share = if half { 0.5 } else { 1.0 };
    // hub and driver nodes
    let hub = t3.sets.hub;
    let hub_node = m.mesh.nodes.len();
    m.mesh.nodes.push(hub);
    let driver_node = m.mesh.nodes.len();
    m.mesh.nodes.push(hub);
    let mut rim: Vec<usize> = m.mesh.node_set(&t3.sets.rim)?.to_vec();
    rim.push(hub_node);
    let f = &spec.freedom;
    let free_x = f.tow_x.is_some();
    let free_y = f.free_y || f.tow_y.is_some();
    m.rigid_bodies.push(RigidBody {
        name: "rim".into(),
        nodes: rim,
        center: hub,
        free_translation: [free_x, free_y && !half, true],
        rotation_axis: if f.spin { Some([0.0, 1.0, 0.0]) } else { None },
        mass: f.mass * share,
        inertia: f.inertia * share,
    });
    let body = m.rigid_bodies.len() - 1;
    // driven node: prescribed in all components
    for (c, fun) in [(0usize, f.tow_x.clone()), (1, f.tow_y.clone()), (2, f.tow_z.clone())] {
        m.dirichlet.push(Dirichlet {
            nodes: vec![driver_node],
            component: c,
            value: if fun.is_some() { 1.0 } else { 0.0 },
            amplitude: fun.unwrap_or(Amplitude::Constant),
        });
    }
    let kt = TOW_STIFFNESS * share;
    let tow_spring = m.springs.len();
    m.springs.push(Spring {
        a: hub_node,
        b: Some(driver_node),
        stiffness: [
            if free_x { kt } else { 0.0 },
            if f.tow_y.is_some() && !half { kt } else { 0.0 },
            if f.tow_z.is_some() { f.z_stiffness * share } else { 0.0 },
        ],
        damping: [0.0; 3],
    });
    m.springs.push(Spring {
        a: hub_node,
        b: None,
        stiffness: [0.0, 0.0, HUB_SPRING * share],
        damping: [0.0; 3],
    });
    // spin restraint: a ground spring along x on the topmost rim node (`k r²` about the axle),
    // for the stages before rolling; the test sets it to zero
    let spin_spring = if f.spin {
        let rim_nodes = &m.rigid_bodies[body].nodes;
        let top = rim_nodes
            .iter()
            .copied()
            .filter(|&n| n != hub_node)
            .max_by(|&a, &b| m.mesh.nodes[a][2].total_cmp(&m.mesh.nodes[b][2]))
            .ok_or_else(|| FeError::InvalidModel("rig: the rim has no nodes".into()))?;
        m.springs.push(Spring {
            a: top,
            b: None,
            stiffness: [SPIN_RESTRAINT * share, 0.0, 0.0],
            damping: [0.0; 3],
        });
        Some(m.springs.len() - 1)
    } else {
        None
    };
    Ok(RimParts {
        hub_node,
        driver_node,
        body,
        tow_spring,
        spin_spring,
    })
}

/// The rim body's loads: the vertical load, the lateral force (rim free in y, full block) and
/// the driving torque (spinning rim); their indices in the model's loads.
fn rim_loads(m: &mut Model, spec: &RigSpec, body: usize) -> (usize, Option<usize>, Option<usize>) {
    let half = spec.block.half;
    let share = if half { 0.5 } else { 1.0 };
    let f = &spec.freedom;
    m.loads.push(Load::RigidBody {
        body,
        force: [0.0, 0.0, -spec.load * share, 0.0],
        amplitude: spec.load_amplitude.clone(),
    });
    let load_index = m.loads.len() - 1;
    let lateral_index = if f.free_y && !half {
        m.loads.push(Load::RigidBody {
            body,
            force: [0.0, spec.lateral, 0.0, 0.0],
            amplitude: spec.lateral_amplitude.clone(),
        });
        Some(m.loads.len() - 1)
    } else {
        None
    };
    let torque_index = if f.spin {
        m.loads.push(Load::RigidBody {
            body,
            force: [0.0, 0.0, 0.0, spec.torque * share],
            amplitude: spec.torque_amplitude.clone(),
        });
        Some(m.loads.len() - 1)
    } else {
        None
    };
    (load_index, lateral_index, torque_index)
}

/// Builds the rig: `t3` (optionally halved), the soil block under it, supports, gravity, rim
/// body, springs, loads and contact; the state starts at the inflated tire.
pub fn build(t3: &Tire3d, soil: &Soil, model: SoilModel, spec: &RigSpec) -> Result<SoilRig> {
    let half = spec.block.half;
    let TireOnSoil {
        mut m,
        orphans,
        n_tire,
        top_z,
        bs,
    } = tire_on_soil(t3, soil, model, spec)?;
    let RimParts {
        hub_node,
        driver_node,
        body,
        tow_spring,
        spin_spring,
    } = rim_parts(&mut m, t3, spec)?;
    let (load_index, lateral_index, torque_index) = rim_loads(&mut m, spec, body);
    let law = soil_contact_law(t3, soil, bs.h_fine, spec.penalty_factor);
    if spec.soil_slave {
        m.contact_deformable("soil", "soil_top", "soil_slave", law, spec.search_depth)?;
    } else {
        m.contact_deformable("soil", "soil_slave", "soil_top", law, spec.search_depth)?;
    }
    let contact = m.contacts.len() - 1;
    let top_nodes = m.mesh.surface_nodes("soil_top")?;
    let mut sim = Simulation::new(
        m,
        SolverOptions {
            nonsymmetric: spec.nonsymmetric,
            ..SolverOptions::default()
        },
    )?;
    sim.state.u[..3 * n_tire].copy_from_slice(&t3.u0[..3 * n_tire]);
    for &n in &orphans {
        sim.state.u[3 * n..3 * n + 3].fill(0.0);
    }
    let ntop = top_nodes.len();
    Ok(SoilRig {
        sim,
        info: RigInfo {
            body,
            n_tire,
            hub_node,
            driver_node,
            contact,
            top_nodes,
            top_settled: vec![0.0; ntop],
            far_level: top_z,
            load_index,
            tow_spring,
            spin_spring,
            lateral_index,
            torque_index,
            half,
            soil_slave: spec.soil_slave,
            top_z,
            spec: bs,
        },
    })
}

/// Dead nodal gravity loads on the tire's blocks (nodes `< n_tire`) from their consistent masses.
fn tire_gravity(m: &mut Model, n_tire: usize, amp: Amplitude) -> Result<()> {
    use fe_engine::element::{MembraneGeom, SolidGeom};
    use fe_engine::model::SectionKind;
    let mut f = std::collections::BTreeMap::<usize, f64>::new();
    for b in &m.mesh.blocks {
        if b.name == "soil" {
            continue;
        }
        let sec = m
            .sections
            .iter()
            .find(|s| s.block == b.name)
            .ok_or_else(|| FeError::InvalidModel(format!("block `{}` has no section", b.name)))?;
        for e in 0..b.len() {
            let el = b.element(e);
            if el.iter().any(|&n| n >= n_tire) {
                continue;
            }
            let x: Vec<[f64; 3]> = el.iter().map(|&n| m.mesh.nodes[n]).collect();
            let nn = el.len();
            let (w, sh, rho): (Vec<f64>, Vec<f64>, f64) = match &sec.kind {
                SectionKind::Solid { material, .. } => {
                    let g = SolidGeom::new(b.kind, &x)
                        .map_err(|i| FeError::InvalidMesh(format!("block `{}` element {e}: det {}", b.name, i.det)))?;
                    (g.w.clone(), g.n.clone(), material.density())
                }
                SectionKind::Membrane { material, .. } => {
                    let g = MembraneGeom::new(b.kind, &x, [0.0; 3])
                        .map_err(|i| FeError::InvalidMesh(format!("block `{}` element {e}: det {}", b.name, i.det)))?;
                    (g.w.clone(), g.n.clone(), material.density * material.thickness)
                }
            };
            for gp in 0..w.len() {
                for a in 0..nn {
                    *f.entry(el[a]).or_insert(0.0) += sh[gp * nn + a] * w[gp] * rho * G;
                }
            }
        }
    }
    for (n, w) in f {
        m.loads.push(Load::Nodal {
            nodes: vec![n],
            force: [0.0, 0.0, -w],
            amplitude: amp.clone(),
        });
    }
    Ok(())
}

/// What the rig measures at a converged state.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    pub time: f64,
    /// Force of the ground on the tire (full tire), N.
    pub force: [f64; 3],
    /// Aligning moment of the contact forces about the vertical through the hub, N m.
    pub mz: f64,
    /// Rim coordinates (T_x, T_y, T_z, θ).
    pub q: [f64; 4],
    /// Deepest point of the soil surface below its settled level, m.
    pub sinkage: f64,
    /// Projected contact: x extent of the active contact nodes relative to the hub, m.
    pub x_front: f64,
    pub x_rear: f64,
    /// Lateral half-extent of the active contact nodes about the hub, m (the larger side).
    pub y_half: f64,
    /// Contact nodes active.
    pub active: usize,
    /// Force in the hub's ground spring (vertical), N (full tire).
    pub hub_spring: f64,
}

impl SoilRig {
    /// Records the settled soil surface (call after the gravity stage).
    pub fn record_settled(&mut self) {
        let u = &self.sim.state.u;
        self.info.top_settled = self.info.top_nodes.iter().map(|&n| u[3 * n + 2]).collect();
        let mut v = self.info.top_settled.clone();
        v.sort_by(f64::total_cmp);
        self.info.far_level = self.info.top_z + v[v.len() / 2];
    }

    /// The measured quantities of the current state.
    pub fn sample(&self) -> Sample {
        self.info.sample(&self.sim)
    }
}

impl RigInfo {
    /// Scale of forces (2 for a half model).
    pub fn scale(&self) -> f64 {
        if self.half { 2.0 } else { 1.0 }
    }

    /// The measured quantities of `s`'s current state.
    pub fn sample(&self, s: &Simulation) -> Sample {
        let sign = if self.soil_slave { -1.0 } else { 1.0 };
        let sc = self.scale() * sign;
        let f = s.contact_force(self.contact);
        let q = s.state.q[self.body];
        let hub = [q[0], q[1], q[2]];
        let c = &s.model.contacts[self.contact];
        let st = s.contact_state(self.contact);
        let mut mz = 0.0;
        let (mut xf, mut xr) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut active = 0;
        let mut y_half: f64 = 0.0;
        for (k, &n) in c.slave_nodes.iter().enumerate() {
            if !st[k].active {
                continue;
            }
            let a = c.slave_areas[k] * sign;
            let fi: Vec<f64> = (0..3)
                .map(|i| a * (st[k].pressure * st[k].normal[i] - st[k].traction[i]))
                .collect();
            let x = s.position(n);
            mz += (x[0] - hub[0]) * fi[1] - (x[1] - hub[1]) * fi[0];
            xf = xf.max(x[0] - hub[0]);
            xr = xr.min(x[0] - hub[0]);
            y_half = y_half.max((x[1] - hub[1]).abs());
            active += 1;
        }
        // sinkage: the soil surface under the deepest tire contact node below the settled
        // far-field surface (the node's height plus its penalty penetration)
        let mut sinkage: f64 = 0.0;
        if !self.soil_slave {
            let eps = c.law.penalty_normal;
            for (k, &n) in c.slave_nodes.iter().enumerate() {
                if st[k].active {
                    let z = s.position(n)[2] + st[k].pressure / eps;
                    sinkage = sinkage.max(self.far_level - z);
                }
            }
        } else {
            let u = &s.state.u;
            for (k, (&n, z0)) in self.top_nodes.iter().zip(&self.top_settled).enumerate() {
                let _ = k;
                sinkage = sinkage.max(z0 - u[3 * n + 2]);
            }
        }
        Sample {
            time: s.state.time,
            force: [f[0] * sc, if self.half { 0.0 } else { f[1] * sign }, f[2] * sc],
            mz: if self.half { 0.0 } else { mz },
            q,
            sinkage,
            x_front: if active > 0 { xf } else { 0.0 },
            x_rear: if active > 0 { xr } else { 0.0 },
            y_half,
            active,
            hub_spring: HUB_SPRING * q[2] * self.scale(),
        }
    }

    /// Soil surface profile along the wheel's centre line (y = 0 row): `(x, z − settled)`,
    /// sorted by x.
    pub fn rut_profile(&self, s: &Simulation) -> Vec<(f64, f64)> {
        let u = &s.state.u;
        let y0 = self
            .top_nodes
            .iter()
            .map(|&n| s.model.mesh.nodes[n][1].abs())
            .fold(f64::INFINITY, f64::min);
        let mut v: Vec<(f64, f64)> = self
            .top_nodes
            .iter()
            .zip(&self.top_settled)
            .filter(|(n, _)| (s.model.mesh.nodes[**n][1].abs() - y0).abs() < 1e-9)
            .map(|(&n, z0)| (s.model.mesh.nodes[n][0] + u[3 * n], u[3 * n + 2] - z0))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }

    /// Soil-side nodes as a set (for output filters).
    pub fn soil_nodes(&self) -> BTreeSet<usize> {
        (self.n_tire..self.hub_node).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No setting: the documented defaults; each setting parsed; each bad value an error
    /// naming the option and the value.
    #[test]
    fn rig_options_from_settings() {
        let from = |pairs: &[(&str, &str)]| {
            let m: std::collections::HashMap<String, String> =
                pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
            RigOptions::from_settings(|k| m.get(k).cloned())
        };
        assert_eq!(from(&[]).unwrap(), RigOptions::default());
        assert_eq!(RigOptions::default().penalty_factor, SOIL_PENALTY_FACTOR);
        let o = from(&[
            ("pf", "0.5"),
            ("sidewall", "0"),
            ("k0", "jaky"),
            ("roll", "0.9, 60"),
            ("torques", "0,0.1"),
            ("fine-depth", "0.28"),
        ])
        .unwrap();
        assert_eq!(
            o,
            RigOptions {
                penalty_factor: 0.5,
                sidewall_contact: false,
                at_rest: true,
                roll: Some((0.9, 60)),
                torques: Some(vec![0.0, 0.1]),
                fine_depth: Some(0.28)
            }
        );
        for (k, v) in [
            ("pf", "-1"),
            ("sidewall", "no"),
            ("k0", "rest"),
            ("roll", "0.9"),
            ("roll", "0.9,0"),
            ("torques", "0,x"),
            ("fine-depth", "0"),
        ] {
            let e = from(&[(k, v)]).unwrap_err();
            assert!(e.starts_with(&format!("--{k}={v}:")), "{e}");
        }
    }
}
