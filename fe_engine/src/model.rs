//! Model definition: a mesh plus sections (material per element block), boundary
//! conditions, constraints (prescribed motion, rigid bodies, ties), loads, discrete
//! springs/masses and contact pairs. Everything here is plain data; [`crate::Simulation`]
//! turns it into equations.

use crate::contact::{ContactLaw, MasterSurface, RigidSurface};
use crate::element::{Formulation, face_nodal_areas};
use crate::error::{FeError, Result};
use crate::material::{LayeredMembrane, SolidMaterial};
use crate::mesh::{Dim, Mesh};
use std::sync::Arc;

/// Time (or load-factor) function scaling a load or a prescribed value.
#[derive(Clone)]
pub enum Amplitude {
    /// Always 1.
    Constant,
    /// 0 before `t0`, linear to 1 at `t1`, 1 after.
    Ramp { t0: f64, t1: f64 },
    /// Piecewise linear table `(t, value)` (sorted by t), constant outside.
    Table(Vec<(f64, f64)>),
    /// Any function of time.
    Function(Arc<dyn Fn(f64) -> f64 + Send + Sync>),
}

impl std::fmt::Debug for Amplitude {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Amplitude::Constant => write!(f, "Constant"),
            Amplitude::Ramp { t0, t1 } => write!(f, "Ramp({t0}, {t1})"),
            Amplitude::Table(t) => write!(f, "Table({t:?})"),
            Amplitude::Function(_) => write!(f, "Function"),
        }
    }
}

impl Amplitude {
    /// Linear ramp from 0 at t = 0 to 1 at t = 1 (the usual static load factor).
    pub fn ramp() -> Self {
        Amplitude::Ramp { t0: 0.0, t1: 1.0 }
    }

    pub fn at(&self, t: f64) -> f64 {
        match self {
            Amplitude::Constant => 1.0,
            Amplitude::Ramp { t0, t1 } => {
                if t <= *t0 {
                    0.0
                } else if t >= *t1 {
                    1.0
                } else {
                    (t - t0) / (t1 - t0)
                }
            }
            Amplitude::Table(tab) => {
                if tab.is_empty() {
                    return 0.0;
                }
                if t <= tab[0].0 {
                    return tab[0].1;
                }
                for w in tab.windows(2) {
                    if t <= w[1].0 {
                        let s = (t - w[0].0) / (w[1].0 - w[0].0);
                        return w[0].1 + s * (w[1].1 - w[0].1);
                    }
                }
                tab[tab.len() - 1].1
            }
            Amplitude::Function(f) => f(t),
        }
    }
}

/// What a section gives to its block.
#[derive(Clone, Debug)]
pub enum SectionKind {
    Solid {
        material: SolidMaterial,
        formulation: Formulation,
    },
    /// Membrane; fibre angles are measured from `direction` projected on the surface
    /// (the thesis's "R-axis"); for axisymmetric membranes from the meridian.
    Membrane {
        material: LayeredMembrane,
        direction: [f64; 3],
    },
}

/// Material and formulation of one element block.
#[derive(Clone, Debug)]
pub struct Section {
    pub block: String,
    pub kind: SectionKind,
    /// Stiffness-proportional (Rayleigh β) damping (s): element damping `C = β K`.
    /// For a loss factor η at the circular frequency ω: `β = η / ω`.
    pub beta: f64,
}

impl Section {
    pub fn solid(block: &str, material: SolidMaterial) -> Self {
        Section {
            block: block.into(),
            kind: SectionKind::Solid {
                material,
                formulation: Formulation::FBar,
            },
            beta: 0.0,
        }
    }
    pub fn membrane(block: &str, material: LayeredMembrane, direction: [f64; 3]) -> Self {
        Section {
            block: block.into(),
            kind: SectionKind::Membrane { material, direction },
            beta: 0.0,
        }
    }
    pub fn with_formulation(mut self, f: Formulation) -> Self {
        if let SectionKind::Solid { formulation, .. } = &mut self.kind {
            *formulation = f;
        }
        self
    }
    /// Damping from a loss factor η at frequency `freq_hz`: `β = η / (2π f)`.
    pub fn with_loss_factor(mut self, eta: f64, freq_hz: f64) -> Self {
        self.beta = eta / (2.0 * std::f64::consts::PI * freq_hz);
        self
    }
    pub fn density(&self) -> f64 {
        match &self.kind {
            SectionKind::Solid { material, .. } => material.density(),
            SectionKind::Membrane { material, .. } => material.density,
        }
    }
}

/// Prescribed displacement component on nodes: `u_c = value · amplitude(t)`.
#[derive(Clone, Debug)]
pub struct Dirichlet {
    pub nodes: Vec<usize>,
    pub component: usize,
    pub value: f64,
    pub amplitude: Amplitude,
}

/// Prescribed rigid motion of a node set (a rigid rim, a footing):
/// `u = T amp_T(t) + (R(a, θ amp_θ(t)) − I)(X − c)`.
#[derive(Clone, Debug)]
pub struct PrescribedMotion {
    pub nodes: Vec<usize>,
    pub center: [f64; 3],
    pub translation: [f64; 3],
    pub translation_amplitude: Amplitude,
    pub axis: [f64; 3],
    pub angle: f64,
    pub angle_amplitude: Amplitude,
}

/// Rigid-body constraint on a node set: the nodes move as a rigid body with generalized
/// coordinates `q = (T_x, T_y, T_z, θ)`: `u_i = T + (R(a, θ) − I)(X_i − c)`. Only the listed
/// freedoms are unknowns; the others stay zero. At most one rotation (about the fixed axis
/// `rotation_axis` through `center`) is supported, which is exact for finite angles.
/// `mass` and `inertia` (about the axis) are added to the body (e.g. rim mass).
#[derive(Clone, Debug)]
pub struct RigidBody {
    pub name: String,
    pub nodes: Vec<usize>,
    pub center: [f64; 3],
    pub free_translation: [bool; 3],
    pub rotation_axis: Option<[f64; 3]>,
    pub mass: f64,
    pub inertia: f64,
}

/// Loads.
#[derive(Clone, Debug)]
pub enum Load {
    /// Dead force `force` on each node of `nodes`.
    Nodal {
        nodes: Vec<usize>,
        force: [f64; 3],
        amplitude: Amplitude,
    },
    /// Follower pressure on faces (positive pushes against the face normal).
    Pressure {
        faces: Vec<Vec<usize>>,
        pressure: f64,
        amplitude: Amplitude,
    },
    /// Body force from a gravitational acceleration.
    Gravity {
        acceleration: [f64; 3],
        amplitude: Amplitude,
    },
    /// Generalized force on a rigid body `(F_x, F_y, F_z, M_axis)`.
    RigidBody {
        body: usize,
        force: [f64; 4],
        amplitude: Amplitude,
    },
}

/// Linear spring/dashpot between node `a` and node `b` (or the ground), per global component.
#[derive(Clone, Debug)]
pub struct Spring {
    pub a: usize,
    pub b: Option<usize>,
    pub stiffness: [f64; 3],
    pub damping: [f64; 3],
}

/// Lumped point mass.
#[derive(Clone, Debug)]
pub struct PointMass {
    pub node: usize,
    pub mass: f64,
}

/// What the slave nodes of a contact pair touch.
#[derive(Clone, Debug)]
pub enum ContactTarget {
    Rigid(RigidSurface),
    /// A deformable master surface (node-to-segment).
    Deformable(MasterSurface),
}

/// Contact pair.
#[derive(Clone, Debug)]
pub struct Contact {
    pub name: String,
    pub slave_nodes: Vec<usize>,
    /// Tributary area of each slave node (m²) (full ring for axisymmetric).
    pub slave_areas: Vec<f64>,
    pub target: ContactTarget,
    pub law: ContactLaw,
    /// Deepest penetration still recognized for node-to-segment search (m).
    pub search_depth: f64,
    /// Steady-state transport (rigid surfaces only): the friction history runs along the
    /// material's streamlines instead of in time (steady rolling in the axle frame).
    pub steady: Option<crate::contact::SteadyTransport>,
}

/// The model.
#[derive(Clone, Debug)]
pub struct Model {
    pub mesh: Mesh,
    pub sections: Vec<Section>,
    pub dirichlet: Vec<Dirichlet>,
    pub motions: Vec<PrescribedMotion>,
    pub rigid_bodies: Vec<RigidBody>,
    /// `(slave, master)` node pairs whose displacements are equal.
    pub ties: Vec<(usize, usize)>,
    pub loads: Vec<Load>,
    pub springs: Vec<Spring>,
    pub point_masses: Vec<PointMass>,
    pub contacts: Vec<Contact>,
    /// Mass-proportional (Rayleigh α) damping (1/s): `C += α M`.
    pub alpha_damping: f64,
    /// Stress states the plastic solids start from (a soil's geostatic state).
    pub initial_stress: Vec<InitialStress>,
}

/// A geostatic initial stress in a block of a plastic solid (J2, Drucker–Prager, Cam-clay):
/// at depth `d = surface − x_vertical` of an element's centroid (reference configuration),
/// `σ_v = −γ d` on the vertical and `σ_h = K₀ σ_v` on the two other axes, no shear; with
/// gravity `γ = ρ g` on the block from the start (amplitude 1) it is in equilibrium with the
/// block's weight on a level, laterally confined layer, so nothing moves.
///
/// Stored as the elastic strain it needs: the history's plastic strain starts at
/// `εᵖ₀ = −ℂ⁻¹ : σ₀` (`ℂ` the material's small-strain isotropic elasticity), so that the
/// undeformed state (ε = 0) carries `σ₀`; the accumulated plastic strain starts at 0.
/// **Why:** gravity applied to an elastic soil gives `K₀ = ν/(1 − ν)` (1/3 for the thesis's
/// soils, ν = 0.25), close to the active limit of a frictional soil (`K_a` = 0.35 at
/// φ = 29°): the whole block then sits near yield and any load makes it flow far from the
/// load. A soil at rest has Jaky's `K₀ = 1 − sin φ` (geotechnical practice: Abaqus
/// `*GEOSTATIC`, Plaxis's K₀ procedure). The soil tests keep the stress-free start by default
/// (`soil::Soil::initial_stress`: tested, not adopted; SOIL.md).
#[derive(Clone, Debug, PartialEq)]
pub struct InitialStress {
    pub block: String,
    /// Index of the vertical axis (3D: 2, axisymmetric: 1).
    pub vertical: usize,
    /// The free surface's vertical coordinate, m.
    pub surface: f64,
    /// Unit weight γ = ρ g, N/m³.
    pub unit_weight: f64,
    /// Horizontal over vertical stress.
    pub k0: f64,
}

impl InitialStress {
    /// The stress at a point of vertical coordinate `x_vertical` (compression negative).
    pub fn stress(&self, x_vertical: f64) -> [f64; 3] {
        let sv = -self.unit_weight * (self.surface - x_vertical).max(0.0);
        let mut s = [self.k0 * sv; 3];
        s[self.vertical] = sv;
        s
    }
}

/// An amplitude as data ([`Loading`]): a `Function` is code and is not stored.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum AmplitudeData {
    Constant,
    Ramp {
        t0: f64,
        t1: f64,
    },
    Table(Vec<(f64, f64)>),
    /// The model's own function (kept as it is on [`Model::set_loading`]).
    Function,
}

impl AmplitudeData {
    fn of(a: &Amplitude) -> Self {
        match a {
            Amplitude::Constant => AmplitudeData::Constant,
            Amplitude::Ramp { t0, t1 } => AmplitudeData::Ramp { t0: *t0, t1: *t1 },
            Amplitude::Table(t) => AmplitudeData::Table(t.clone()),
            Amplitude::Function(_) => AmplitudeData::Function,
        }
    }

    /// Sets `a` to this data; a `Function` must meet a function (the same model's).
    fn apply(&self, a: &mut Amplitude, what: &str) -> Result<()> {
        *a = match (self, &*a) {
            (AmplitudeData::Function, Amplitude::Function(_)) => return Ok(()),
            (AmplitudeData::Function, _) | (_, Amplitude::Function(_)) => {
                return Err(FeError::InvalidModel(format!(
                    "loading: {what}'s amplitude is a function in one model and data in the other"
                )));
            }
            (AmplitudeData::Constant, _) => Amplitude::Constant,
            (AmplitudeData::Ramp { t0, t1 }, _) => Amplitude::Ramp { t0: *t0, t1: *t1 },
            (AmplitudeData::Table(t), _) => Amplitude::Table(t.clone()),
        };
        Ok(())
    }
}

/// What a test changes in a built model as it runs, as data: the magnitudes and amplitudes
/// of the prescribed values, motions and loads and the springs' stiffnesses and dampings
/// (`Model::loading`). With a [`crate::Checkpoint`] it is a test's whole state, so a rig built
/// again the same way continues from it (`soil::checkpoint`'s files).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Loading {
    dirichlet: Vec<(f64, AmplitudeData)>,
    /// Translation, its amplitude, angle, its amplitude.
    motions: Vec<([f64; 3], AmplitudeData, f64, AmplitudeData)>,
    /// The load's magnitudes (force components or pressure) and amplitude.
    loads: Vec<(Vec<f64>, AmplitudeData)>,
    springs: Vec<([f64; 3], [f64; 3])>,
}

impl Model {
    /// The loading as data (see [`Loading`]).
    pub fn loading(&self) -> Loading {
        Loading {
            dirichlet: self
                .dirichlet
                .iter()
                .map(|d| (d.value, AmplitudeData::of(&d.amplitude)))
                .collect(),
            motions: self
                .motions
                .iter()
                .map(|m| {
                    (
                        m.translation,
                        AmplitudeData::of(&m.translation_amplitude),
                        m.angle,
                        AmplitudeData::of(&m.angle_amplitude),
                    )
                })
                .collect(),
            loads: self
                .loads
                .iter()
                .map(|l| match l {
                    Load::Nodal { force, amplitude, .. } => (force.to_vec(), AmplitudeData::of(amplitude)),
                    Load::Pressure {
                        pressure, amplitude, ..
                    } => (vec![*pressure], AmplitudeData::of(amplitude)),
                    Load::Gravity {
                        acceleration,
                        amplitude,
                    } => (acceleration.to_vec(), AmplitudeData::of(amplitude)),
                    Load::RigidBody { force, amplitude, .. } => (force.to_vec(), AmplitudeData::of(amplitude)),
                })
                .collect(),
            springs: self.springs.iter().map(|s| (s.stiffness, s.damping)).collect(),
        }
    }

    /// Sets the loading of a model built like the one `l` was taken from (same counts and
    /// kinds of conditions, loads and springs; an error naming the first that differs otherwise).
    pub fn set_loading(&mut self, l: &Loading) -> Result<()> {
        let count = |what: &str, have: usize, want: usize| {
            if have == want {
                Ok(())
            } else {
                Err(FeError::InvalidModel(format!(
                    "loading: {want} {what} stored, the model has {have}"
                )))
            }
        };
        count("prescribed values", self.dirichlet.len(), l.dirichlet.len())?;
        count("prescribed motions", self.motions.len(), l.motions.len())?;
        count("loads", self.loads.len(), l.loads.len())?;
        count("springs", self.springs.len(), l.springs.len())?;
        for (i, (d, (v, a))) in self.dirichlet.iter_mut().zip(&l.dirichlet).enumerate() {
            d.value = *v;
            a.apply(&mut d.amplitude, &format!("prescribed value {i}"))?;
        }
        for (i, (m, (t, ta, ang, aa))) in self.motions.iter_mut().zip(&l.motions).enumerate() {
            m.translation = *t;
            m.angle = *ang;
            ta.apply(&mut m.translation_amplitude, &format!("motion {i}"))?;
            aa.apply(&mut m.angle_amplitude, &format!("motion {i}"))?;
        }
        for (i, (load, (v, a))) in self.loads.iter_mut().zip(&l.loads).enumerate() {
            let what = format!("load {i}");
            let (slot, amp): (&mut [f64], &mut Amplitude) = match load {
                Load::Nodal { force, amplitude, .. } => (force, amplitude),
                Load::Pressure {
                    pressure, amplitude, ..
                } => (std::slice::from_mut(pressure), amplitude),
                Load::Gravity {
                    acceleration,
                    amplitude,
                } => (acceleration, amplitude),
                Load::RigidBody { force, amplitude, .. } => (force, amplitude),
            };
            if slot.len() != v.len() {
                return Err(FeError::InvalidModel(format!(
                    "loading: {what} has {} components stored, {} in the model",
                    v.len(),
                    slot.len()
                )));
            }
            slot.copy_from_slice(v);
            a.apply(amp, &what)?;
        }
        for (s, (k, c)) in self.springs.iter_mut().zip(&l.springs) {
            s.stiffness = *k;
            s.damping = *c;
        }
        Ok(())
    }
}

impl Model {
    pub fn new(mesh: Mesh) -> Self {
        Model {
            mesh,
            sections: Vec::new(),
            dirichlet: Vec::new(),
            motions: Vec::new(),
            rigid_bodies: Vec::new(),
            ties: Vec::new(),
            loads: Vec::new(),
            springs: Vec::new(),
            point_masses: Vec::new(),
            contacts: Vec::new(),
            alpha_damping: 0.0,
            initial_stress: Vec::new(),
        }
    }

    pub fn ndf(&self) -> usize {
        self.mesh.dim.ndf()
    }

    pub fn add_section(&mut self, s: Section) -> &mut Self {
        self.sections.push(s);
        self
    }

    /// Fixes components `comps` of a node set.
    pub fn fix(&mut self, set: &str, comps: &[usize]) -> Result<&mut Self> {
        let nodes = self.mesh.node_set(set)?.to_vec();
        for &c in comps {
            self.dirichlet.push(Dirichlet {
                nodes: nodes.clone(),
                component: c,
                value: 0.0,
                amplitude: Amplitude::Constant,
            });
        }
        Ok(self)
    }

    /// Prescribes `u_c = value · amp(t)` on a node set.
    pub fn prescribe(&mut self, set: &str, comp: usize, value: f64, amplitude: Amplitude) -> Result<&mut Self> {
        let nodes = self.mesh.node_set(set)?.to_vec();
        self.dirichlet.push(Dirichlet {
            nodes,
            component: comp,
            value,
            amplitude,
        });
        Ok(self)
    }

    /// Follower pressure on a named surface.
    pub fn pressure(&mut self, surface: &str, p: f64, amplitude: Amplitude) -> Result<&mut Self> {
        let faces = self.mesh.surface(surface)?.to_vec();
        self.loads.push(Load::Pressure {
            faces,
            pressure: p,
            amplitude,
        });
        Ok(self)
    }

    /// Total force `total` spread equally on the nodes of a set.
    pub fn nodal_force_total(&mut self, set: &str, total: [f64; 3], amplitude: Amplitude) -> Result<&mut Self> {
        let nodes = self.mesh.node_set(set)?.to_vec();
        let n = nodes.len() as f64;
        self.loads.push(Load::Nodal {
            nodes,
            force: [total[0] / n, total[1] / n, total[2] / n],
            amplitude,
        });
        Ok(self)
    }

    /// Adds a rigid body on a node set; returns its index.
    pub fn rigid_body(
        &mut self,
        name: &str,
        set: &str,
        center: [f64; 3],
        free_translation: [bool; 3],
        rotation_axis: Option<[f64; 3]>,
    ) -> Result<usize> {
        let nodes = self.mesh.node_set(set)?.to_vec();
        self.rigid_bodies.push(RigidBody {
            name: name.into(),
            nodes,
            center,
            free_translation,
            rotation_axis,
            mass: 0.0,
            inertia: 0.0,
        });
        Ok(self.rigid_bodies.len() - 1)
    }

    /// Contact of the nodes of `slave_surface` (tributary areas from its faces) against a
    /// rigid surface.
    pub fn contact_rigid(
        &mut self,
        name: &str,
        slave_surface: &str,
        surface: RigidSurface,
        law: ContactLaw,
    ) -> Result<&mut Self> {
        let (nodes, areas) = self.slave_areas(slave_surface)?;
        self.contacts.push(Contact {
            name: name.into(),
            slave_nodes: nodes,
            slave_areas: areas,
            target: ContactTarget::Rigid(surface),
            law,
            search_depth: f64::INFINITY,
            steady: None,
        });
        Ok(self)
    }

    /// Makes the last added rigid-surface contact a steady-state transport one (see
    /// [`crate::contact::SteadyTransport`]); its streamlines index the pair's slave nodes.
    pub fn steady_transport(&mut self, transport: crate::contact::SteadyTransport) -> Result<&mut Self> {
        let c = self
            .contacts
            .last_mut()
            .ok_or_else(|| FeError::InvalidModel("steady transport: no contact pair".into()))?;
        if !matches!(c.target, ContactTarget::Rigid(_)) {
            return Err(FeError::InvalidModel(format!(
                "steady transport: contact '{}' is not against a rigid surface",
                c.name
            )));
        }
        let n = c.slave_nodes.len();
        if let Some(bad) = transport.lines.iter().flatten().find(|(k, _)| *k >= n) {
            return Err(FeError::InvalidModel(format!(
                "steady transport: streamline entry {} beyond the {n} slave nodes of '{}'",
                bad.0, c.name
            )));
        }
        c.steady = Some(transport);
        Ok(self)
    }

    /// Node-to-segment contact of `slave_surface` nodes against the faces of `master_surface`.
    pub fn contact_deformable(
        &mut self,
        name: &str,
        slave_surface: &str,
        master_surface: &str,
        law: ContactLaw,
        search_depth: f64,
    ) -> Result<&mut Self> {
        let (nodes, areas) = self.slave_areas(slave_surface)?;
        let master = MasterSurface::from_faces(self.mesh.surface(master_surface)?);
        if self.mesh.dim != Dim::ThreeD {
            return Err(FeError::InvalidModel(
                "node-to-segment contact is implemented for 3D meshes".into(),
            ));
        }
        self.contacts.push(Contact {
            name: name.into(),
            slave_nodes: nodes,
            slave_areas: areas,
            target: ContactTarget::Deformable(master),
            law,
            search_depth,
            steady: None,
        });
        Ok(self)
    }

    /// Slave nodes of a surface and their tributary areas.
    pub fn slave_areas(&self, surface: &str) -> Result<(Vec<usize>, Vec<f64>)> {
        let faces = self.mesh.surface(surface)?;
        let mut area = std::collections::BTreeMap::<usize, f64>::new();
        let axi = self.mesh.dim == Dim::Axisymmetric;
        for f in faces {
            let x: Vec<[f64; 3]> = f.iter().map(|&n| self.mesh.nodes[n]).collect();
            let a = face_nodal_areas(&x, axi);
            for (k, &n) in f.iter().enumerate() {
                *area.entry(n).or_insert(0.0) += a[k];
            }
        }
        Ok((area.keys().copied().collect(), area.values().copied().collect()))
    }

    /// Checks the model (sections cover blocks, materials valid, sets in range).
    pub fn validate(&self) -> Result<()> {
        self.mesh.validate()?;
        for b in &self.mesh.blocks {
            let n = self.sections.iter().filter(|s| s.block == b.name).count();
            if n != 1 {
                return Err(FeError::InvalidModel(format!(
                    "block `{}` has {n} sections (needs exactly one)",
                    b.name
                )));
            }
        }
        for s in &self.sections {
            let bi = self.mesh.block_index(&s.block)?;
            let kind = self.mesh.blocks[bi].kind;
            match &s.kind {
                SectionKind::Solid { material, .. } => {
                    if kind.is_membrane() {
                        return Err(FeError::InvalidModel(format!(
                            "block `{}` holds membranes but has a solid section",
                            s.block
                        )));
                    }
                    material.validate(&s.block)?;
                }
                SectionKind::Membrane { material, .. } => {
                    if !kind.is_membrane() {
                        return Err(FeError::InvalidModel(format!(
                            "block `{}` holds solids but has a membrane section",
                            s.block
                        )));
                    }
                    material.validate(&s.block)?;
                }
            }
            if s.beta.is_nan() || s.beta < 0.0 {
                return Err(FeError::InvalidModel(format!(
                    "section `{}`: damping beta = {} must be >= 0",
                    s.block, s.beta
                )));
            }
        }
        let nn = self.mesh.n_nodes();
        let ndf = self.ndf();
        for d in &self.dirichlet {
            if d.component >= ndf {
                return Err(FeError::InvalidModel(format!(
                    "prescribed component {} but nodes have {ndf} DOFs",
                    d.component
                )));
            }
            if let Some(&n) = d.nodes.iter().find(|&&n| n >= nn) {
                return Err(FeError::InvalidModel(format!("prescribed node {n} does not exist")));
            }
        }
        for c in &self.contacts {
            if c.law.penalty_normal <= 0.0 || c.law.penalty_tangent < 0.0 || c.law.friction < 0.0 {
                return Err(FeError::InvalidModel(format!(
                    "contact `{}`: penalties must be positive and μ ≥ 0",
                    c.name
                )));
            }
        }
        Ok(())
    }
}
