//! The FE truck tire (Goodyear RHD 315/80R22.5 after Slade 2009) and its virtual tests on rigid
//! surfaces. See `TIRE.md` for the model, the layout choices and the results.
//!
//! # Using the tire (API for the other virtual tests)
//!
//! ```no_run
//! use fe_tire::tire::*;
//! use fe_engine::{contact::RigidSurface, model::Amplitude, Simulation, SolverOptions, StaticStep};
//! # fn main() -> Result<(), fe_engine::FeError> {
//! let desc = TireDescription::from_file("fea_offline/tires/rhd_315_80r22_5_calibrated.toml".as_ref())?;
//! // inflated axisymmetric section at any pressure (the mould is the one fitted at the file's
//! // reference pressure, so a 1.5 bar tire is the same tire less inflated)
//! let tire = FeTire::build(&desc, 1.5e5, Fidelity::Quick)?;
//! // revolved 3D model: fine hoop mesh over a window centred at the bottom (−90°), extended
//! // forward by `window_ahead_deg` for rolling; `u0` is the inflated state, in equilibrium
//! // with the rim fixed; the model holds the sections and the inflation pressure (constant
//! // amplitude) and no boundary condition yet
//! let mut t3 = tire.model_3d(&Tire3dOptions { window_ahead_deg: 30.0, ..Default::default() })?;
//! let sets = t3.sets.clone();                        // node sets / surfaces of the 3D mesh
//! t3.rim_motion([0.0, 0.0, -0.02], Amplitude::ramp(), 0.0, Amplitude::Constant)?; // or fix_rim, rigid_rim
//! let law = t3.contact_law();                        // μ = 0.8 and the tire file's penalties
//! let road = t3.road_plane(0.0);                     // a plane touching the lowest tread point
//! t3.model.contact_rigid("road", &sets.tread_surface, road, law)?;
//! // (soil: t3.model.mesh.append(&soil_mesh) then contact_deformable("soil", &sets.tread_surface, "soil_top", law, depth))
//! let mut sim = Simulation::new(t3.model.clone(), SolverOptions::default())?;
//! sim.state.u = t3.u0.clone();
//! sim.solve_static(&StaticStep::increments(1.0, 10), |_| Ok(()))?;
//! # Ok(()) }
//! ```
//!
//! Frames and units: SI. The axisymmetric section is `(r, z)` with the axle along `z`; the 3D
//! mesh is the section revolved about the axle: `x = r cos θ` (forward), `y = z` (the axle, ISO
//! y to the left), `z = r sin θ` (up); the hub is the origin and the bottom of the wheel is at
//! θ = −90°. A rotation `+φ` about `+y` is forward rolling (the top moves to `+x`).
//! Node sets (3D, all angles): [`TireSets`] (`rim`, `tread_surface`, `tread_nodes`,
//! `belt_nodes`) plus `crown` (every crown node: the "rigid tread" body of the sidewall tests),
//! `band_backing`, `tread_band`, `sidewall`, `center_top`; surfaces `inner` (cavity),
//! `tread_surface`, `sidewall_surface`.
//!
//! The virtual tests ([`load_deflection`], [`tread_only`], [`drop_test`], [`tread_drop`],
//! [`rotation`], [`lateral`], [`tilt`], [`spindle_lateral`], [`drum_slip`], [`steering`],
//! [`modes`], [`masses`]) each return a [`VirtualTestResult`]; [`RoadTest`] names them and runs
//! one by name ([`run_test`]); [`calibrate()`] adjusts the
//! quantities the thesis names so that ktot at 18.911 kN is 765.85 kN/m.

pub mod calibrate;
pub(crate) mod common;
pub mod desc;
pub mod dynamic;
pub mod road_test;
pub mod rolling;
pub mod section;
pub mod sizing;
pub mod statics;

pub use crate::vtest::{Curve, Fidelity, MeshStats, RATED_LOAD, TestOptions, VirtualTestResult};
pub use calibrate::{CalibrateOptions, CalibrationResult, MassCalibrationResult, calibrate, calibrate_mass};
pub use desc::TireDescription;
pub use dynamic::{drop_test, lateral, rotation, spindle_lateral, tilt, tread_drop};
pub use road_test::{RoadTest, run_test};
pub use rolling::{drum_slip, steering};
pub use section::{AxiSection, Mold, PartInfo, PartKind};
pub use statics::{footprint, load_deflection, masses, modes, tread_only};

use fe_engine::contact::{ContactLaw, RigidSurface};
use fe_engine::error::FeError;
use fe_engine::mesh::{ElementKind, Revolved};
use fe_engine::model::{Amplitude, Load, Model, PrescribedMotion};
use fe_engine::{Simulation, SolverOptions, StaticStep};

/// The directory of the shipped tire files (`fea_offline/tires`).
pub fn tires_dir() -> std::path::PathBuf {
    crate::workspace_dir().join("fea_offline").join("tires")
}

/// Masses and inertias of the FE tire (from the section, exact for the discretized ring).
#[derive(Clone, Debug, PartialEq)]
pub struct TireMasses {
    /// The whole tire without rim, `mb` (Σ ρ V over every part).
    pub total: f64,
    /// The tread band of the tread-only test (solids above the outer belt level), `mtread`.
    pub tread_band: f64,
    /// The crown (every element whose nodes are all crown nodes: the rigid tread body).
    pub crown: f64,
    /// Spin inertia of the crown about the axle, `Iby`.
    pub crown_iby: f64,
    /// Tilt inertia of the crown about a diameter, `Ibx`.
    pub crown_ibx: f64,
    /// Spin inertia of the whole tire about the axle.
    pub total_iby: f64,
    /// Mass per block.
    pub parts: Vec<(String, f64)>,
}

/// The inflated axisymmetric section of the FE tire.
#[derive(Clone, Debug)]
pub struct FeTire {
    pub desc: TireDescription,
    pub fidelity: Fidelity,
    /// Inflation pressure of this tire, Pa.
    pub pressure: f64,
    /// The section (mesh in the mould shape, sections, parts).
    pub section: AxiSection,
    /// The mould correction found at the reference pressure.
    pub mold: Mold,
    /// Inflated displacement of the section nodes `(u_r, u_z)`.
    pub u_inflated: Vec<f64>,
    /// Inflated outer radius at the crown centre, m.
    pub r0: f64,
    /// Inflated overall width (sidewall outer surfaces), m.
    pub section_width: f64,
    pub masses: TireMasses,
    pub notes: Vec<String>,
}

/// Options of the revolved 3D model.
#[derive(Clone, Debug)]
pub struct Tire3dOptions {
    /// Centre of the fine hoop window, degrees (−90: the bottom of the wheel).
    pub window_center_deg: f64,
    /// Extra fine window ahead of the contact (material that enters the contact when the
    /// wheel rolls forward by that angle), degrees.
    pub window_ahead_deg: f64,
    /// Extra fine window behind the contact, degrees.
    pub window_behind_deg: f64,
    /// Override the preset's fine / coarse hoop spacings, degrees.
    pub fine_deg: Option<f64>,
    pub coarse_deg: Option<f64>,
    /// Re-equilibrate the revolved inflated state in 3D (rim fixed); `u0` is then exact.
    pub equilibrate: bool,
}

impl Default for Tire3dOptions {
    fn default() -> Self {
        Tire3dOptions {
            window_center_deg: -90.0,
            window_ahead_deg: 0.0,
            window_behind_deg: 0.0,
            fine_deg: None,
            coarse_deg: None,
            equilibrate: true,
        }
    }
}

/// Node-set and surface names of the 3D tire.
#[derive(Clone, Debug, PartialEq)]
pub struct TireSets {
    /// Bead nodes fixed to the rigid rim.
    pub rim: String,
    /// Every outer face of the tread and shoulders (rib tops, groove walls and bottoms).
    pub tread_surface: String,
    /// Tread nodes (tread base and above).
    pub tread_nodes: String,
    /// Belt-package nodes (the two belt levels).
    pub belt_nodes: String,
    /// Every crown node (belts, undertread, tread, shoulders): the rigid tread of the sidewall tests.
    pub crown: String,
    /// The cavity surface (inflation).
    pub cavity: String,
    /// Wheel centre.
    pub hub: [f64; 3],
}

impl Default for TireSets {
    fn default() -> Self {
        TireSets {
            rim: "rim".into(),
            tread_surface: "tread_surface".into(),
            tread_nodes: "tread_nodes".into(),
            belt_nodes: "belt_nodes".into(),
            crown: "crown".into(),
            cavity: "inner".into(),
            hub: [0.0; 3],
        }
    }
}

/// The revolved, inflated 3D tire.
#[derive(Clone, Debug)]
pub struct Tire3d {
    /// Mesh, sections and the inflation pressure (constant); no boundary conditions.
    pub model: Model,
    /// Inflated displacement (node-major, 3 per node).
    pub u0: Vec<f64>,
    pub sets: TireSets,
    pub stats: MeshStats,
    /// The revolve map (`node_map[k][n]`: 3D node of section node `n` at angle `k`).
    pub revolved: Revolved,
    /// z of the lowest tread point of the inflated tire (the road touches there), m.
    pub bottom_z: f64,
    /// Inflated radius at the bottom (`−bottom_z`), m.
    pub r0: f64,
    pub contact: desc::ContactSettings,
}

/// The hoop angles (radians, increasing, one full turn, a node at the window centre).
pub fn hoop_angles(center_deg: f64, behind_deg: f64, ahead_deg: f64, fine: f64, coarse: f64, grading: f64) -> Vec<f64> {
    let nb = (behind_deg / fine - 1e-9).ceil().max(1.0) as i64;
    let na = (ahead_deg / fine - 1e-9).ceil().max(1.0) as i64;
    let mut deg: Vec<f64> = (-nb..=na).map(|k| center_deg + k as f64 * fine).collect();
    let lo = deg[0];
    let hi = *deg.last().unwrap();
    let out = 360.0 - (hi - lo);
    // graded spacings from each side until the coarse spacing
    let mut grade = Vec::new();
    let mut s = fine * grading;
    let mut tot = 0.0;
    while s < coarse && 2.0 * (tot + s) + coarse <= out {
        grade.push(s);
        tot += s;
        s *= grading;
    }
    let mid = out - 2.0 * tot;
    let nm = (mid / coarse).round().max(1.0) as usize;
    let sm = mid / nm as f64;
    let mut a = hi;
    for &g in &grade {
        a += g;
        deg.push(a);
    }
    if grade.is_empty() {
        // the closing spacing (back to lo + 360) is the last mid spacing
        for _ in 0..nm - 1 {
            a += sm;
            deg.push(a);
        }
    } else {
        for _ in 0..nm {
            a += sm;
            deg.push(a);
        }
        // descending grading; the closing spacing is the first grading step
        for &g in grade.iter().skip(1).rev() {
            a += g;
            deg.push(a);
        }
    }
    // the last spacing closes the ring back to `lo + 360`
    deg.iter().map(|d| d.to_radians()).collect()
}

/// The mould is fitted when the inflated outer radius and half width are this close to the
/// nominal ones (Slade 2009, Table 2.1), m: 0.05 mm, a tenth of the half millimetre to which
/// the table's dimensions are rounded.
const MOULD_FIT_TOLERANCE: f64 = 5e-5;

/// Most corrections of the mould (each one a section build and an inflation): the fixed point
/// on the radius and the secant on the width meet the tolerance in a few; a fit that has not
/// after these stops with a note.
const MOULD_FIT_ITERATIONS: usize = 10;

impl FeTire {
    /// Builds the section (mould fitted at the description's reference pressure so that the
    /// inflated tire has the Table 2.1 dimensions), inflates it to `pressure` (axisymmetric,
    /// follower pressure, rim fixed) and computes masses and inertias.
    pub fn build(desc: &TireDescription, pressure: f64, fidelity: Fidelity) -> Result<Self, FeError> {
        Self::build_for(desc, pressure, &TestOptions::new(RATED_LOAD, fidelity))
    }

    /// [`FeTire::build`] at `opts.fidelity`, with the mould fit's iterations as progress lines
    /// when `opts.verbose`.
    pub fn build_for(desc: &TireDescription, pressure: f64, opts: &TestOptions) -> Result<Self, FeError> {
        let fidelity = opts.fidelity;
        if !(pressure.is_finite() && pressure >= 0.0) {
            return Err(FeError::InvalidModel(format!(
                "tire: inflation pressure {pressure} Pa must be finite and >= 0"
            )));
        }
        let ms = desc.mesh(fidelity).clone();
        let g = &desc.geometry;
        let mut mold = Mold::default();
        let mut notes = Vec::new();
        if g.fit_inflated_diameter || g.fit_inflated_width {
            // fixed point on the crown radius (the belts hardly stretch), secant on the width
            // (the sidewall meridian stretches: the bulge grows by more than the mould's)
            let mut prev: Option<(f64, f64)> = None;
            let mut fitted = false;
            for it in 0..MOULD_FIT_ITERATIONS {
                let sec = section::build_section(desc, &ms, mold)?;
                let u = inflate(&sec, desc.inflation_pressure)?;
                let (r0, w) = inflated_dimensions(desc, &sec, &u);
                let dr = if g.fit_inflated_diameter {
                    r0 - g.outer_diameter / 2.0
                } else {
                    0.0
                };
                let dw = if g.fit_inflated_width {
                    w / 2.0 - g.section_width / 2.0
                } else {
                    0.0
                };
                crate::vtest::progress(
                    opts,
                    "tire",
                    &format!("mould iteration {it}: {mold:?} -> r0 {r0:.5} width {w:.5}"),
                );
                if dr.abs() < MOULD_FIT_TOLERANCE && dw.abs() < MOULD_FIT_TOLERANCE {
                    notes.push(format!(
                        "mould fitted in {it} corrections: outer radius {:+.2} mm, carcass bulge {:+.2} mm from nominal",
                        mold.crown_radius_shift * 1e3,
                        mold.width_shift * 1e3
                    ));
                    fitted = true;
                    break;
                }
                let slope = match prev {
                    Some((s0, w0)) if (mold.width_shift - s0).abs() > 1e-9 => {
                        ((w / 2.0 - w0) / (mold.width_shift - s0)).clamp(0.2, 5.0)
                    }
                    _ => 1.5,
                };
                prev = Some((mold.width_shift, w / 2.0));
                mold.crown_radius_shift -= dr;
                mold.width_shift -= dw / slope;
            }
            if !fitted {
                notes.push(format!(
                    "the mould correction did not reach the inflated dimensions (last {mold:?})"
                ));
            }
        }
        let sec = section::build_section(desc, &ms, mold)?;
        let u = if pressure > 0.0 {
            inflate(&sec, pressure)?
        } else {
            vec![0.0; 2 * sec.mesh.n_nodes()]
        };
        let (r0, w) = inflated_dimensions(desc, &sec, &u);
        let masses = section_masses(&sec)?;
        notes.extend(sec.notes.iter().cloned());
        Ok(FeTire {
            desc: desc.clone(),
            fidelity,
            pressure,
            section: sec,
            mold,
            u_inflated: u,
            r0,
            section_width: w,
            masses,
            notes,
        })
    }

    /// The revolved 3D model (see the module documentation).
    pub fn model_3d(&self, opts: &Tire3dOptions) -> Result<Tire3d, FeError> {
        let ms = self.desc.mesh(self.fidelity);
        let fine = opts.fine_deg.unwrap_or(ms.hoop_fine_deg);
        let coarse = opts.coarse_deg.unwrap_or(ms.hoop_coarse_deg).max(fine);
        let half = ms.window_half_deg;
        let angles = hoop_angles(
            opts.window_center_deg,
            half + opts.window_behind_deg,
            half + opts.window_ahead_deg,
            fine,
            coarse,
            ms.grading,
        );
        let rev = self.section.mesh.revolve(&angles, true)?;
        let mut model = Model::new(rev.mesh.clone());
        for s in &self.section.sections {
            model.add_section(s.clone());
        }
        model.pressure("inner", self.pressure, Amplitude::Constant)?;
        let mut u0 = rev.displacements(&self.u_inflated);
        if opts.equilibrate && self.pressure > 0.0 {
            let mut m = model.clone();
            m.fix("rim", &[0, 1, 2])?;
            let mut sim = Simulation::new(m, SolverOptions::default())?;
            sim.state.u = u0.clone();
            sim.solve_static(
                &StaticStep {
                    t_end: 1.0,
                    dt: 1.0,
                    dt_min: 1e-3,
                    dt_max: 1.0,
                    ..Default::default()
                },
                |_| Ok(()),
            )?;
            u0 = sim.state.u.clone();
        }
        let mesh = &model.mesh;
        let tread = mesh.surface_nodes("tread_surface")?;
        let bottom_z = tread
            .iter()
            .map(|&n| mesh.nodes[n][2] + u0[3 * n + 2])
            .fold(f64::INFINITY, f64::min);
        let rim = mesh.node_set("rim")?.len();
        let lo = angles[0].to_degrees();
        let hi_fine = {
            // last fine angle
            let d: Vec<f64> = angles.iter().map(|a| a.to_degrees()).collect();
            let mut h = d[0];
            for w in d.windows(2) {
                if w[1] - w[0] <= fine * 1.0001 {
                    h = w[1];
                } else {
                    break;
                }
            }
            h
        };
        let stats = MeshStats {
            fidelity: self.fidelity.name().into(),
            nodes: mesh.n_nodes(),
            elements: mesh.n_elements(),
            equations: 3 * (mesh.n_nodes() - rim),
            section_nodes: self.section.mesh.n_nodes(),
            hoop_sectors: angles.len(),
            hoop_fine_deg: fine,
            hoop_coarse_deg: coarse,
            window_deg: [lo, hi_fine],
        };
        Ok(Tire3d {
            model,
            u0,
            sets: TireSets::default(),
            stats,
            revolved: rev,
            bottom_z,
            r0: -bottom_z,
            contact: self.desc.contact.clone(),
        })
    }
}

impl Tire3d {
    /// Nodes of the rim set.
    pub fn rim_nodes(&self) -> Vec<usize> {
        self.model.mesh.node_sets["rim"].clone()
    }

    /// Fixes the rim (all components).
    pub fn fix_rim(&mut self) -> Result<(), FeError> {
        self.model.fix("rim", &[0, 1, 2])?;
        Ok(())
    }

    /// Prescribed rigid rim motion about the hub: translation `t · amp_t(time)` and rotation
    /// `angle · amp_a(time)` about the axle (+y, forward rolling for positive angles).
    pub fn rim_motion(
        &mut self,
        translation: [f64; 3],
        translation_amplitude: Amplitude,
        angle: f64,
        angle_amplitude: Amplitude,
    ) -> Result<(), FeError> {
        let nodes = self.rim_nodes();
        self.model.motions.push(PrescribedMotion {
            nodes,
            center: self.sets.hub,
            translation,
            translation_amplitude,
            axis: [0.0, 1.0, 0.0],
            angle,
            angle_amplitude,
        });
        Ok(())
    }

    /// The rim as a rigid body with the given free translations (no rotation) and `mass`;
    /// returns the body index (its generalized force is `Load::RigidBody`).
    pub fn rigid_rim(&mut self, free: [bool; 3], mass: f64) -> Result<usize, FeError> {
        let b = self.model.rigid_body("rim", "rim", self.sets.hub, free, None)?;
        self.model.rigid_bodies[b].mass = mass;
        Ok(b)
    }

    /// The rim as a rigid body in another model built from this one (same node numbering).
    pub fn rigid_rim_in(&self, m: &mut Model, free: [bool; 3], mass: f64) -> Result<usize, FeError> {
        let b = m.rigid_body("rim", &self.sets.rim, self.sets.hub, free, None)?;
        m.rigid_bodies[b].mass = mass;
        Ok(b)
    }

    /// The tire file's contact law (μ and penalties).
    pub fn contact_law(&self) -> ContactLaw {
        ContactLaw {
            penalty_normal: self.contact.penalty_normal,
            penalty_tangent: self.contact.penalty_tangent,
            friction: self.contact.friction,
        }
    }

    /// A flat road `gap` below the lowest tread point (normal +z).
    pub fn road_plane(&self, gap: f64) -> RigidSurface {
        RigidSurface::Plane {
            point: [0.0, 0.0, self.bottom_z - gap],
            normal: [0.0, 0.0, 1.0],
            velocity: [0.0; 3],
        }
    }

    /// Adds gravity (−z) on the whole tire.
    pub fn gravity(&mut self) {
        self.model.loads.push(Load::Gravity {
            acceleration: [0.0, 0.0, -ring_model::params::GRAVITY],
            amplitude: Amplitude::Constant,
        });
    }
}

/// Inflates a section (axisymmetric, rim fixed, follower pressure ramped in 5 increments).
pub fn inflate(sec: &AxiSection, pressure: f64) -> Result<Vec<f64>, FeError> {
    let mut m = Model::new(sec.mesh.clone());
    for s in &sec.sections {
        m.add_section(s.clone());
    }
    m.fix("rim", &[0, 1])?;
    m.pressure("inner", pressure, Amplitude::ramp())?;
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-9,
            ..StaticStep::increments(1.0, 5)
        },
        |_| Ok(()),
    )
    .map_err(|e| FeError::InvalidModel(format!("tire inflation to {pressure:.0} Pa failed: {e}")))?;
    Ok(sim.state.u.clone())
}

/// Inflated outer radius at the centre and overall width (carcass line + half the local
/// membrane thickness on each side).
fn inflated_dimensions(desc: &TireDescription, sec: &AxiSection, u: &[f64]) -> (f64, f64) {
    let n = sec.center_top;
    let r0 = sec.mesh.nodes[n][0] + u[2 * n];
    let mut wmax: f64 = 0.0;
    if !sec.outer_pos.is_empty() {
        for &node in &sec.outer_pos {
            wmax = wmax.max(sec.mesh.nodes[node][1] + u[2 * node + 1]);
        }
    } else {
        for (k, &node) in sec.chain_pos.iter().enumerate() {
            let z = sec.mesh.nodes[node][1] + u[2 * node + 1];
            let t = [k.checked_sub(1), (k < sec.chain_part.len()).then_some(k)]
                .iter()
                .flatten()
                .filter_map(|&e| desc.membrane(sec.chain_part[e]).map(|m| m.thickness))
                .fold(0.0f64, f64::max);
            wmax = wmax.max(z + t / 2.0);
        }
    }
    (r0, 2.0 * wmax)
}

/// Masses and inertias of the section's blocks (full rings).
pub fn section_masses(sec: &AxiSection) -> Result<TireMasses, FeError> {
    use fe_engine::element::{MembraneGeom, SolidGeom};
    let mesh = &sec.mesh;
    let crown: std::collections::BTreeSet<usize> = mesh.node_sets["crown"].iter().copied().collect();
    let (mut total, mut band, mut crown_m, mut iby, mut ibx, mut tiby) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut parts = Vec::new();
    for b in &mesh.blocks {
        let info = sec
            .parts
            .iter()
            .find(|p| p.block == b.name)
            .ok_or_else(|| FeError::InvalidModel(format!("block `{}` has no part", b.name)))?;
        let mut mb = 0.0;
        for e in 0..b.len() {
            let el = b.element(e);
            let x: Vec<[f64; 3]> = el.iter().map(|&n| mesh.nodes[n]).collect();
            let in_crown = el.iter().all(|n| crown.contains(n));
            let (w, nsh, nn): (Vec<f64>, Vec<f64>, usize) = match b.kind {
                ElementKind::Quad4Axi => {
                    let g = SolidGeom::new(b.kind, &x)
                        .map_err(|i| FeError::InvalidMesh(format!("block `{}` element {e}: det {}", b.name, i.det)))?;
                    (g.w.iter().map(|w| w * info.density).collect(), g.n.clone(), 4)
                }
                _ => {
                    let g = MembraneGeom::new(b.kind, &x, [0.0; 3])
                        .map_err(|i| FeError::InvalidMesh(format!("block `{}` element {e}: det {}", b.name, i.det)))?;
                    (
                        g.w.iter().map(|w| w * info.density * info.thickness).collect(),
                        g.n.clone(),
                        2,
                    )
                }
            };
            for (gp, &m) in w.iter().enumerate() {
                let (mut r, mut z) = (0.0, 0.0);
                for a in 0..nn {
                    r += nsh[gp * nn + a] * x[a][0];
                    z += nsh[gp * nn + a] * x[a][1];
                }
                mb += m;
                tiby += m * r * r;
                if in_crown {
                    crown_m += m;
                    iby += m * r * r;
                    ibx += m * (z * z + 0.5 * r * r);
                }
            }
        }
        if matches!(b.name.as_str(), "tread" | "tread_shoulder" | "undertread_outer") {
            band += mb;
        }
        total += mb;
        parts.push((b.name.clone(), mb));
    }
    Ok(TireMasses {
        total,
        tread_band: band,
        crown: crown_m,
        crown_iby: iby,
        crown_ibx: ibx,
        total_iby: tiby,
        parts,
    })
}
