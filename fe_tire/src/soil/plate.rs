//! Plate pressure–sinkage test (Slade 2009, §3): a rigid circular plate pressed into a soil block,
//! axisymmetric, after the block has settled under its own weight.
//!
//! Procedure. Block of radius `R` and depth `H` (rollers on the side, fixed base), meshed with
//! axisymmetric F-bar quads, fine (`b / n_under`) under and around the plate and graded
//! outward. Step 1 (t = 0 → 1): gravity; the plate nodes follow the free-field settlement
//! `ρ g H² / (2M)` of the laterally confined column (M = K + 4G/3), so the plate carries no
//! load. Step 2 (t = 1 → 2): the plate (the surface nodes with r ≤ b, rough: radial
//! displacement held) is pushed down to `z_max`; the pressure is the reaction on its nodes
//! (minus the one at t = 1) over π b². The sinkage is the plate's displacement from the
//! settled surface, Bekker's z. The soil element just outside the plate has its own node at
//! the plate's edge (the soil slides down the plate's side instead of being dragged by the
//! edge node); the sinkage runs in adaptive increments ([`solve_adaptive`]); a run that stalls
//! deep down keeps its curve so far, with a note.
//!
//! Two plate sizes give Bekker's kc and kφ separately (one size only gives kc/b + kφ); the FE
//! curve of the 15 cm plate is compared with Wong's Bekker curve of the soil's reference
//! terrain at the sinkages where that curve reaches 0.1, 0.2, 0.3, 0.4 MPa.

use super::bekker;
use super::file::{Soil, SoilModel};
use crate::vtest::record::{RunStats, VirtualTestResult, curve, new_result};
use fe_engine::contact::{ContactLaw, RigidSurface};
use fe_engine::error::Result;
use fe_engine::material::{LinearElastic, SolidMaterial};
use fe_engine::mesh::{Mesh, graded};
use fe_engine::model::{Amplitude, Dirichlet, Load, Model, Section};
use fe_engine::{Simulation, SolverOptions, StaticStep};
use rayon::prelude::*;
use ring_model::params::{BekkerParams, SoilParams};
use std::sync::Arc;

/// Gravitational acceleration (ring_model's), m/s².
pub const G: f64 = ring_model::params::GRAVITY;

/// Relative residual tolerance of the soil tests (of the largest nodal force): the pressures
/// and forces they report are converged to well below 0.1 %.
pub const PLATE_TOLERANCE: f64 = 1e-5;

/// Static solution from the current time to `t_end` in `n` equal chunks; each chunk starts
/// with its full length as the first increment (so that a cutback in one chunk does not keep
/// the rest of the run at the reduced step) and may cut back inside to 1/4096 of it.
pub fn solve_chunked(
    sim: &mut Simulation,
    t_end: f64,
    n: usize,
    tolerance: f64,
    mut on_increment: impl FnMut(&Simulation) -> Result<()>,
) -> Result<()> {
    let t0 = sim.state.time;
    let h = (t_end - t0) / n as f64;
    for k in 1..=n {
        let tk = if k == n { t_end } else { t0 + h * k as f64 };
        sim.solve_static(&chunk_step(tk, h, tolerance), &mut on_increment)?;
    }
    Ok(())
}

/// One chunk of [`solve_chunked`]: to `t_end`, first increment `h`, cutbacks down to h/4096.
pub(crate) fn chunk_step(t_end: f64, h: f64, tolerance: f64) -> StaticStep {
    StaticStep {
        t_end,
        dt: h,
        dt_min: h / 4096.0,
        dt_max: h,
        max_iterations: 30,
        tolerance,
        line_search: true,
    }
}

/// Adaptive static solution from the current time to `t_end` for the plate's sinkage step:
/// increments of at most `dt_max`, grown ×1.5 after an increment that converged in ≤ 8
/// Newton iterations, cut ×¼ after one that did not converge in 25; below `dt_max / 256` the
/// run has stalled (the soil at the plate edge is too distorted) and the error is returned.
/// Why not [`solve_chunked`]: there a cutback keeps the rest of the chunk at the reduced step
/// (the solver grows only after ≤ 5 iterations, which the plate's return mapping rarely gives:
/// 7–15 are usual), so one hard increment at depth left the run creeping at 1/64–1/4096 of the
/// chunk for thousands of increments (the > 15 min of the two-plate Drucker–Prager run).
/// (An extrapolated predictor, the last increment's displacement increment scaled, was
/// tried: it doubled the increments and the iterations to 50 mm.)
pub fn solve_adaptive(
    sim: &mut Simulation,
    t_end: f64,
    dt_max: f64,
    tolerance: f64,
    mut on_increment: impl FnMut(&Simulation) -> Result<()>,
) -> Result<()> {
    use fe_engine::error::FeError;
    let eps = 1e-12 * t_end.abs().max(1.0);
    let dt_min = dt_max / 256.0;
    let mut dt = dt_max;
    while sim.state.time < t_end - eps {
        let h = dt.min(t_end - sim.state.time);
        let step = StaticStep {
            t_end: sim.state.time + h,
            dt: h,
            // one increment per call: the cutback and growth are decided here
            dt_min: h,
            dt_max: h,
            max_iterations: 25,
            tolerance,
            line_search: true,
        };
        match sim.solve_static(&step, &mut on_increment) {
            Ok(reports) => {
                let its = reports.iter().map(|r| r.iterations).max().unwrap_or(0);
                dt = if its <= 8 { (1.5 * h).min(dt_max) } else { h };
            }
            Err(FeError::NonConvergence { .. }) if h * 0.25 >= dt_min => dt = h * 0.25,
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Mesh and load settings of the plate test.
#[derive(Clone, Debug)]
pub struct PlateOptions {
    /// Plate radii (m); the first is the one compared with Bekker (15 cm plate: 0.075).
    pub radii: Vec<f64>,
    /// Final sinkage (m).
    pub max_sinkage: f64,
    /// Block radius and depth as multiples of the first plate radius.
    pub block_radius_factor: f64,
    pub block_depth_factor: f64,
    /// Elements across the plate radius (the fine zone extends to `fine_factor · b`).
    pub n_under: usize,
    pub fine_factor: f64,
    /// Growth ratio of the graded elements outside the fine zone.
    pub growth: f64,
    /// Increments of the sinkage step (the solver may cut them).
    pub increments: usize,
    pub gravity: bool,
    /// Rough plate (radial displacement of the plate nodes held) or smooth.
    pub rough: bool,
    /// Replaces the soil material (e.g. linear elastic for the Boussinesq check).
    pub material: Option<SolidMaterial>,
    /// Relative residual tolerance of the sinkage step.
    pub tolerance: f64,
    /// The soil outside the plate has its own node at the plate's edge (see `split_edge_node`).
    pub split_edge: bool,
    /// Where each plate's final deformed state goes (`plate_b<radius mm>_end.vtu`), if set.
    pub out_dir: Option<std::path::PathBuf>,
    /// The soil starts at rest under its weight ([`crate::vtest::RigOptions::at_rest`];
    /// default stress-free).
    pub at_rest: bool,
}

impl PlateOptions {
    /// Quick fidelity: 6 elements under the plate, 25 increments.
    pub fn quick() -> Self {
        PlateOptions {
            radii: vec![0.075, 0.05],
            max_sinkage: 0.15,
            block_radius_factor: 8.0,
            block_depth_factor: 8.0,
            n_under: 6,
            fine_factor: 3.0,
            growth: 1.25,
            increments: 25,
            gravity: true,
            rough: true,
            material: None,
            tolerance: PLATE_TOLERANCE,
            split_edge: true,
            out_dir: None,
            at_rest: false,
        }
    }

    /// Full fidelity: 12 elements under the plate, 60 increments.
    pub fn full() -> Self {
        PlateOptions {
            n_under: 12,
            growth: 1.15,
            increments: 60,
            ..Self::quick()
        }
    }
}

/// One plate's pressure–sinkage curve.
#[derive(Clone, Debug)]
pub struct PlateCurve {
    pub radius: f64,
    /// Why the curve stops short of the requested sinkage (Newton failed at the smallest
    /// increment), if it does.
    pub stopped: Option<String>,
    /// `(z [m], p [Pa])`, starting at (0, 0).
    pub points: Vec<(f64, f64)>,
    pub stats: RunStats,
    /// The final deformed state (`PlateOptions::out_dir`).
    pub vtk: Option<std::path::PathBuf>,
}

impl PlateCurve {
    /// Pressure at sinkage `z` (linear interpolation; None beyond the curve).
    pub fn pressure_at(&self, z: f64) -> Option<f64> {
        interp(&self.points, z)
    }
}

/// Linear interpolation in a table sorted by x.
pub fn interp(pts: &[(f64, f64)], x: f64) -> Option<f64> {
    if pts.is_empty() || x < pts[0].0 || x > pts[pts.len() - 1].0 + 1e-12 {
        return None;
    }
    for w in pts.windows(2) {
        if x <= w[1].0 {
            let s = if w[1].0 > w[0].0 {
                (x - w[0].0) / (w[1].0 - w[0].0)
            } else {
                1.0
            };
            return Some(w[0].1 + s * (w[1].1 - w[0].1));
        }
    }
    Some(pts[pts.len() - 1].1)
}

/// Points from `a` to `b` (a < b) with first spacing ≈ `h0` growing by `ratio`.
pub fn spaced(a: f64, b: f64, h0: f64, ratio: f64) -> Vec<f64> {
    let l = b - a;
    let n = if ratio > 1.0 + 1e-9 {
        ((1.0 + l * (ratio - 1.0) / h0).ln() / ratio.ln()).round().max(1.0) as usize
    } else {
        (l / h0).round().max(1.0) as usize
    };
    graded(a, b, n, ratio)
}

/// Mesh of the axisymmetric block for plate radius `b`: returns the mesh and the plate nodes.
fn plate_mesh(b: f64, b_ref: f64, o: &PlateOptions) -> (Mesh, Vec<usize>, f64) {
    let h = b / o.n_under as f64;
    let rr = o.block_radius_factor * b_ref;
    let hh = o.block_depth_factor * b_ref;
    let mut rs: Vec<f64> = (0..=o.n_under).map(|i| b * i as f64 / o.n_under as f64).collect();
    let fine_end = (o.fine_factor * b_ref).max(b + 2.0 * h);
    let nf = ((fine_end - b) / h).round().max(1.0) as usize;
    for i in 1..=nf {
        rs.push(b + (fine_end - b) * i as f64 / nf as f64);
    }
    let h_last = (fine_end - b) / nf as f64;
    let out = spaced(fine_end, rr, h_last * o.growth, o.growth);
    rs.extend_from_slice(&out[1..]);
    // depth: fine to fine_factor·b_ref below the surface, then graded
    let dz_fine = (o.fine_factor * b_ref + o.max_sinkage).min(hh * 0.6);
    let nzf = (dz_fine / h).round().max(1.0) as usize;
    let mut depth: Vec<f64> = (0..=nzf).map(|i| dz_fine * i as f64 / nzf as f64).collect();
    let dh = dz_fine / nzf as f64;
    let deep = spaced(dz_fine, hh, dh * o.growth, o.growth);
    depth.extend_from_slice(&deep[1..]);
    let mut zs: Vec<f64> = depth.iter().map(|d| -d).collect();
    zs.reverse();
    let mut mesh = Mesh::axi_grid(&rs, &zs, "soil");
    let plate = mesh.select_nodes(|x| x[1].abs() < 1e-12 && x[0] <= b + 1e-9);
    if o.split_edge {
        split_edge_node(&mut mesh, b);
    }
    (mesh, plate, hh)
}

/// Gives the surface element just outside the plate its own node at the plate's edge (r = b,
/// z = 0), free of the plate: the soil outside then slides down the plate's side (held at
/// r ≥ b by the rim cylinder) instead of being dragged down by the edge node.
fn split_edge_node(mesh: &mut Mesh, b: f64) {
    let Some(e) = mesh
        .nodes
        .iter()
        .position(|x| x[1].abs() < 1e-12 && (x[0] - b).abs() < 1e-9)
    else {
        return;
    };
    let new = mesh.nodes.len();
    mesh.nodes.push(mesh.nodes[e]);
    let outside = |nodes: &[[f64; 3]], c: &[usize]| {
        c.iter()
            .all(|&n| n == e || nodes[n][0] > b + 1e-9 || (nodes[n][0] - b).abs() < 1e-9 && nodes[n][1] < -1e-12)
    };
    let nodes = mesh.nodes.clone();
    for blk in mesh.blocks.iter_mut() {
        let k = blk.kind.nodes();
        for el in blk.conn.chunks_mut(k) {
            if el.contains(&e) && outside(&nodes, el) && el.iter().any(|&n| nodes[n][0] > b + 1e-9) {
                el.iter_mut().filter(|n| **n == e).for_each(|n| *n = new);
            }
        }
    }
    for faces in mesh.surfaces.values_mut() {
        for f in faces.iter_mut() {
            if f.contains(&e) && f.iter().any(|&n| nodes[n][0] > b + 1e-9) {
                f.iter_mut().filter(|n| **n == e).for_each(|n| *n = new);
            }
        }
    }
}

/// Runs one plate: returns its pressure–sinkage curve.
pub fn plate_curve(soil: &Soil, model: SoilModel, b: f64, o: &PlateOptions) -> Result<PlateCurve> {
    let t0 = std::time::Instant::now();
    let b_ref = o.radii.first().copied().unwrap_or(b);
    let (mesh, plate, hh) = plate_mesh(b, b_ref, o);
    let mut m = Model::new(mesh);
    let mat = match &o.material {
        Some(m) => m.clone(),
        None => soil.material(model)?,
    };
    let m_oed = {
        let (mu, k) = mat.small_strain_moduli();
        k + 4.0 * mu / 3.0
    };
    m.add_section(Section::solid("soil", mat.clone()));
    m.fix("rmin", &[0])?;
    m.fix("rmax", &[0])?;
    m.fix("zmin", &[0, 1])?;
    // the soil starts at rest under its weight (geostatic stress, gravity on from the start:
    // nothing settles) or stress-free, settling elastically under gravity ramped over t 0 → 1
    let geostatic = (o.gravity && o.material.is_none() && o.at_rest).then(|| soil.initial_stress("soil", 1, 0.0));
    let settle = if o.gravity && geostatic.is_none() {
        mat.density() * G * hh * hh / (2.0 * m_oed)
    } else {
        0.0
    };
    if o.gravity {
        m.loads.push(Load::Gravity {
            acceleration: [0.0, -G, 0.0],
            amplitude: if geostatic.is_some() {
                Amplitude::Constant
            } else {
                Amplitude::ramp()
            },
        });
    }
    m.initial_stress.extend(geostatic);
    let zmax = o.max_sinkage;
    m.dirichlet.push(Dirichlet {
        nodes: plate.clone(),
        component: 1,
        value: -1.0,
        amplitude: Amplitude::Function(Arc::new(move |t| settle * t.min(1.0) + zmax * (t - 1.0).max(0.0))),
    });
    if o.rough {
        m.dirichlet.push(Dirichlet {
            nodes: plate.clone(),
            component: 0,
            value: 0.0,
            amplitude: Amplitude::Constant,
        });
    }
    // the plate's rim: the soil surface outside the plate may heave but not fold over the
    // plate (a frictionless rigid cylinder r = b, axis z, that the outer surface nodes stay
    // outside of)
    let outer: Vec<Vec<usize>> = m
        .mesh
        .surface("zmax")?
        .iter()
        .filter(|f| f.iter().all(|&n| m.mesh.nodes[n][0] >= b - 1e-9))
        .cloned()
        .collect();
    m.mesh.surfaces.insert("outer_surface".into(), outer);
    let (mu, k) = mat.small_strain_moduli();
    let h_el = b / o.n_under as f64;
    m.contact_rigid(
        "plate_rim",
        "outer_surface",
        RigidSurface::Cylinder {
            center: [0.0; 3],
            axis: [0.0, 1.0, 0.0],
            radius: b,
            velocity: [0.0; 3],
            omega: 0.0,
            outside: true,
        },
        ContactLaw {
            penalty_normal: 10.0 * (k + 4.0 * mu / 3.0) / h_el,
            penalty_tangent: 0.0,
            friction: 0.0,
        },
    )?;
    let mut sim = Simulation::new(m, SolverOptions::default())?;
    sim.solve_static(
        &StaticStep {
            t_end: 1.0,
            ..StaticStep::increments(1.0, 1)
        },
        |_| Ok(()),
    )?;
    let f_ref = sim.reaction(&plate, 1);
    let area = std::f64::consts::PI * b * b;
    let mut points = vec![(0.0, 0.0)];
    let rec = |s: &Simulation, points: &mut Vec<(f64, f64)>| {
        let z = zmax * (s.state.time - 1.0);
        points.push((z, -(s.reaction(&plate, 1) - f_ref) / area));
    };
    // a stall deep in the run (the soil at the plate edge distorts) keeps the curve so far
    let stopped = match solve_adaptive(&mut sim, 2.0, 1.0 / o.increments as f64, o.tolerance, |s| {
        rec(s, &mut points);
        Ok(())
    }) {
        Ok(()) => None,
        Err(e @ fe_engine::error::FeError::NonConvergence { .. }) if points.len() > 2 => Some(format!(
            "plate b = {b} m stopped at z = {:.1} mm of {:.0} mm: {e}",
            points.last().map_or(0.0, |p| p.0) * 1e3,
            zmax * 1e3
        )),
        Err(e) => return Err(e),
    };
    let vtk = crate::vtest::vtk_in(o.out_dir.as_deref(), &sim, &format!("plate_b{:.0}mm_end", b * 1e3))?;
    let stats = RunStats::from_sim(&sim, t0.elapsed().as_secs_f64());
    Ok(PlateCurve {
        radius: b,
        stopped,
        points,
        stats,
        vtk,
    })
}

/// Elastic (Boussinesq) pressure–sinkage slope of a rigid circular plate on a half-space:
/// `p/z = 2E / (π b (1 − ν²))` (Sneddon's flat punch, `F = 2 b E δ/(1 − ν²)`).
pub fn boussinesq_slope(young: f64, poisson: f64, b: f64) -> f64 {
    2.0 * young / (std::f64::consts::PI * b * (1.0 - poisson * poisson))
}

/// Collapse pressure of a rough rigid circular footing on a weightless Tresca soil of shear
/// strength k: `6.05 k` (Eason & Shield 1960; 5.69 k smooth).
pub fn circular_bearing_capacity_tresca(k: f64, rough: bool) -> f64 {
    if rough { 6.05 * k } else { 5.69 * k }
}

/// The elastic soil of the Boussinesq check (K, G of the soil).
pub fn elastic_of(soil: &Soil) -> SolidMaterial {
    SolidMaterial::LinearElastic(LinearElastic {
        young: soil.young(),
        poisson: soil.poisson(),
        density: soil.density,
    })
}

/// The plate test as a virtual test: both plates, the comparison with the Bekker curve of
/// the soil's reference terrain at 0.1–0.4 MPa, the fitted Bekker constants.
pub fn plate_test(soil: &Soil, model: SoilModel, o: &PlateOptions, fidelity: &str) -> Result<VirtualTestResult> {
    let t0 = std::time::Instant::now();
    // the plates are independent: one per core
    let curves: Vec<PlateCurve> = o
        .radii
        .par_iter()
        .map(|&b| plate_curve(soil, model, b, o))
        .collect::<Result<_>>()?;
    let mut r = plate_result(soil, model, o, curves);
    r.mesh.fidelity = fidelity.into();
    r.wall_time_s = t0.elapsed().as_secs_f64();
    Ok(r)
}

/// Sinkage to which the survey presses the 15 cm plate: 10 % beyond the sinkage where the soil's
/// reference Bekker curve reaches 0.4 MPa, at most [`SURVEY_MAX_SINKAGE`].
pub fn survey_sinkage(soil: &Soil) -> f64 {
    (1.1 * soil.bekker().sinkage(SURVEY_RADIUS, 0.4e6)).min(SURVEY_MAX_SINKAGE)
}

/// The survey's plate radius, m (the 15 cm plate).
pub const SURVEY_RADIUS: f64 = 0.075;
/// The deepest survey sinkage, m (2 b: Wong's dry sand reaches 0.4 MPa only at ≈ 290 mm, far
/// beyond what the Lagrangian mesh at the plate edge follows).
pub const SURVEY_MAX_SINKAGE: f64 = 0.15;

/// The plate test of the soil survey: the 15 cm plate alone (the comparison with Bekker needs
/// only it; the second size of [`plate_test`] only separates kc and kφ), pressed to
/// [`survey_sinkage`], increments no larger than the fidelity's 150 mm run's.
pub fn plate_survey(soil: &Soil, model: SoilModel, base: PlateOptions, fidelity: &str) -> Result<VirtualTestResult> {
    let z = survey_sinkage(soil);
    let o = PlateOptions {
        radii: vec![SURVEY_RADIUS],
        max_sinkage: z,
        increments: ((base.increments as f64 * z / base.max_sinkage).ceil() as usize).max(4),
        ..base
    };
    plate_test(soil, model, &o, fidelity)
}

/// Assembles the result of the plate test from its curves.
pub fn plate_result(soil: &Soil, model: SoilModel, o: &PlateOptions, curves: Vec<PlateCurve>) -> VirtualTestResult {
    let mut r = new_result("plate", &soil.name, 0.0);
    let b0 = curves[0].radius;
    let reference = soil.bekker();
    let mut stats = RunStats::default();
    for c in &curves {
        stats.add(&c.stats);
        r.notes.extend(c.stopped.clone());
        r.vtk.extend(c.vtk.clone());
        r.curves.push(curve(
            &format!("plate b = {:.3} m, FE {}", c.radius, model.name()),
            "sinkage_m",
            "pressure_Pa",
            &c.points,
        ));
    }
    // the soil's reference terrain only: the curve the FE is compared with
    let zmax = curves[0].points.last().map(|p| p.0).unwrap_or(0.0);
    let pts: Vec<(f64, f64)> = (0..=60)
        .map(|i| {
            let z = zmax * i as f64 / 60.0;
            (z, reference.pressure(b0, z))
        })
        .collect();
    r.curves.push(curve(
        &format!("Bekker {} (Wong), b = {b0:.3} m", soil.bekker_reference.name()),
        "sinkage_m",
        "pressure_Pa",
        &pts,
    ));
    // comparison at the Bekker sinkages of 0.1 … 0.4 MPa
    let mut worst: Option<f64> = None;
    for p_mpa in [0.1, 0.2, 0.3, 0.4] {
        let p = p_mpa * 1e6;
        let z = reference.sinkage(b0, p);
        r.info.push((format!("plate_bekker_sinkage_{p_mpa:.1}MPa_m"), z));
        match curves[0].pressure_at(z) {
            Some(pfe) => {
                let e = pfe / p - 1.0;
                worst = Some(worst.unwrap_or(0.0).max(e.abs()));
                r.info.push((format!("plate_pressure_at_bekker_{p_mpa:.1}MPa_Pa"), pfe));
                r.info.push((format!("plate_error_at_{p_mpa:.1}MPa"), e));
            }
            None => r.notes.push(format!(
                "the FE curve stops before z = {:.1} mm where Bekker gives {p_mpa} MPa",
                z * 1e3
            )),
        }
    }
    // a curve that stops before the first of them compares nothing (not a 0 % error)
    let compared = match worst {
        Some(w) => {
            r.info.push(("plate_worst_error_0.1_0.4MPa".into(), w));
            format!("worst |p_FE/p_Bekker − 1| = {:.1} %", w * 100.0)
        }
        None => "none reached: no comparison".into(),
    };
    r.notes.push(format!(
        "comparison with Wong's {} Bekker curve (b = {b0} m) at the sinkages where it reaches 0.1, 0.2, 0.3, 0.4 MPa: {compared}",
        soil.bekker_reference.name()
    ));
    if let Some(&(z1, p1)) = curves[0].points.get(1) {
        r.info.push(("plate_first_secant_Pa_per_m".into(), p1 / z1));
        r.info.push((
            "plate_boussinesq_slope_Pa_per_m".into(),
            boussinesq_slope(soil.young(), soil.poisson(), b0),
        ));
    }
    r.info.push((
        "plate_max_pressure_Pa".into(),
        curves[0].points.iter().map(|p| p.1).fold(0.0, f64::max),
    ));
    let zs: Vec<(f64, Vec<(f64, f64)>)> = curves.iter().map(|c| (c.radius, c.points.clone())).collect();
    let z_min = 0.1 * o.max_sinkage;
    // one plate size gives kc/b + kφ only: no Bekker constants from it
    let fitted = if curves.len() >= 2 {
        bekker::fit(&zs, z_min)
    } else {
        None
    };
    if curves.len() < 2 {
        r.notes
            .push("one plate size: kc and kφ are not separable (plate_test with two radii gives them)".into());
    }
    match fitted {
        Some(f) => {
            r.values.push((BekkerParams::N.into(), f.terrain.n));
            r.values.push((BekkerParams::KC.into(), f.terrain.kc));
            r.values.push((BekkerParams::KPHI.into(), f.terrain.kphi));
            r.info.push(("bekker_kc_unconstrained".into(), f.kc_free));
            r.info.push(("bekker_kphi_unconstrained".into(), f.kphi_free));
            r.info.push(("bekker_fit_rms_log_error".into(), f.rms_log_error));
            r.notes.push(format!(
                "Bekker n, kc, kφ: least squares of ln p = ln(kc/b + kφ) + n ln z over {} plates, z ≥ {:.0} mm ({} points, RMS log error {:.3}); kc ≥ 0 enforced (unconstrained kc = {:.4e}, kφ = {:.4e})",
                curves.len(),
                z_min * 1e3,
                f.points,
                f.rms_log_error,
                f.kc_free,
                f.kphi_free
            ));
        }
        None if curves.len() >= 2 => r
            .notes
            .push("Bekker fit failed (too few points with positive pressure)".into()),
        None => {}
    }
    match model {
        SoilModel::J2 => {
            r.values.push((SoilParams::COHESION.into(), soil.j2_shear_strength()));
            r.values.push((SoilParams::FRICTION_ANGLE.into(), 0.0));
            r.notes
                .push("J2 soil: cohesion = σy/√3 (its shear strength), friction angle 0 (pressure-independent)".into());
        }
        SoilModel::DruckerPrager | SoilModel::MohrCoulomb => {
            r.values.push((SoilParams::COHESION.into(), soil.cohesion));
            r.values.push((SoilParams::FRICTION_ANGLE.into(), soil.friction_angle));
            r.notes.push(format!("Mohr–Coulomb c, φ: {}", soil.dp_source));
        }
        SoilModel::CamClay => {
            r.values.push((SoilParams::COHESION.into(), soil.cohesion));
            r.values.push((SoilParams::FRICTION_ANGLE.into(), soil.friction_angle));
            let src = soil.cam_clay.as_ref().map_or("", |c| c.source.as_str());
            r.notes.push(format!(
                "modified Cam-clay on the Drucker–Prager cone (c, φ: {}); compression: {src}",
                soil.dp_source
            ));
        }
    }
    r.notes.push(format!(
        "soil {} ({}), plates b = {:?} m, rough, gravity {}, {} elements across b; {}",
        soil.name,
        model.name(),
        o.radii,
        o.gravity,
        o.n_under,
        stats.summary()
    ));
    r.mesh = stats.mesh("");
    r.solver = format!(
        "axisymmetric F-bar quads, Hencky-strain plasticity; static Newton (line search), adaptive increments ≤ {:.1} mm to {:.0} mm, tolerance {:.0e}",
        o.max_sinkage / o.increments as f64 * 1e3,
        o.max_sinkage * 1e3,
        o.tolerance
    );
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The split gives the outer surface element its own edge node; the plate keeps its nodes.
    #[test]
    fn edge_node_is_split_from_the_plate() {
        let o = PlateOptions {
            radii: vec![0.075],
            ..PlateOptions::quick()
        };
        let (m0, p0, _) = plate_mesh(
            0.075,
            0.075,
            &PlateOptions {
                split_edge: false,
                ..o.clone()
            },
        );
        let (m1, p1, _) = plate_mesh(0.075, 0.075, &o);
        assert_eq!(m1.nodes.len(), m0.nodes.len() + 1);
        assert_eq!(p0, p1);
        let edge = *p1.iter().find(|&&n| (m1.nodes[n][0] - 0.075).abs() < 1e-9).unwrap();
        let new = m1.nodes.len() - 1;
        let k = m1.blocks[0].kind.nodes();
        let els: Vec<&[usize]> = m1.blocks[0].conn.chunks(k).collect();
        // the element under the plate keeps the edge node, the one outside has the new node
        assert_eq!(els.iter().filter(|e| e.contains(&edge)).count(), 1);
        assert_eq!(els.iter().filter(|e| e.contains(&new)).count(), 1);
        let outer = els.iter().find(|e| e.contains(&new)).unwrap();
        assert!(outer.iter().all(|&n| m1.nodes[n][0] >= 0.075 - 1e-9));
    }
}
