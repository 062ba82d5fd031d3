//! Static virtual tests: load–deflection (ktot), tread only (kvr), footprint (a), masses and
//! inertias, prestressed modes of the loaded tire.

use super::common::{Pressed, Timer, deflection_step, pressed_model, progress, static_solver, stats, tire3d, vtk};
use super::{Curve, FeTire, RoadTest, TestOptions, VirtualTestResult};
use fe_engine::error::FeError;
use ring_model::identify;
use ring_model::params::{RigidParams, TireParams};

/// The thesis's maximum load of the load–deflection ramp: twice the test load (37.8 kN).
pub const RAMP_FACTOR: f64 = 2.0;

/// Slope of `F(δ)` at `F = load` from the staged curve: quadratic least squares about the
/// interpolated deflection `δ*` over the points within `half_band` of it.
pub fn slope_at_load(hist: &[(f64, f64)], load: f64, half_band: f64) -> Option<(f64, f64)> {
    let k = hist.windows(2).position(|w| w[0].1 <= load && w[1].1 >= load)?;
    let (a, b) = (hist[k], hist[k + 1]);
    let d_star = a.0 + (load - a.1) / (b.1 - a.1) * (b.0 - a.0);
    let x: Vec<f64> = hist.iter().map(|p| p.0 - d_star).collect();
    let y: Vec<f64> = hist.iter().map(|p| p.1).collect();
    identify::slope_at_zero(&x, &y, -half_band, half_band).map(|s| (s, d_star))
}

/// Load–deflection on the rigid road: inflated tire, rim displaced downward against the road
/// in steps up to `RAMP_FACTOR × load` (0 → 37.8 kN at the thesis's load), the vertical contact
/// force recorded at every step; `ktot` = slope at `load` (quadratic least squares over ±2.5
/// steps about the deflection at the load). The state at the load is staged exactly (VTK).
pub fn load_deflection(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::LoadDeflection.name();
    let timer = Timer::start();
    let t3 = tire3d(tire, 0.0)?;
    let mut p = pressed_model(&t3, t3.road_plane(0.0), |_| Ok(()))?;
    let step = deflection_step(opts);
    let fmax = RAMP_FACTOR * opts.load;
    let tol = 1e-7;
    let mut vtk_files = Vec::new();
    let mut at_load = None;
    while p.fz < fmax {
        // predict the next force; stage the test load exactly when it would be crossed
        let k = if p.history.len() >= 2 {
            let (a, b) = (p.history[p.history.len() - 2], p.history[p.history.len() - 1]);
            ((b.1 - a.1) / (b.0 - a.0)).max(1e3)
        } else {
            f64::NAN
        };
        let next = p.delta + step;
        if at_load.is_none() && k.is_finite() && p.fz + k * step > opts.load && p.fz < opts.load {
            p.press_to_load(opts.load, step, 2e-4, tol)?;
            at_load = Some((p.delta, p.fz));
            progress(
                opts,
                TEST,
                &format!("at the test load: deflection {:.2} mm, Fz {:.1} N", p.delta * 1e3, p.fz),
            );
            if let Some(f) = vtk(opts, &p.sim, "load_deflection_at_load")? {
                vtk_files.push(f);
            }
            continue;
        }
        p.stage(next, tol)?;
        progress(
            opts,
            TEST,
            &format!("deflection {:.1} mm: Fz {:.1} N", p.delta * 1e3, p.fz),
        );
    }
    if let Some(f) = vtk(opts, &p.sim, "load_deflection_max")? {
        vtk_files.push(f);
    }
    let (ktot, d_star) = slope_at_load(&p.history, opts.load, 2.5 * step)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: the load {:.0} N was not bracketed", opts.load)))?;
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((RigidParams::KTOT.into(), ktot));
    r.values.push((TireParams::R0.into(), t3.r0));
    r.info.push(("static_deflection_m".into(), d_star));
    r.info.push(("secant_stiffness_N_per_m".into(), opts.load / d_star));
    if let Some((d, f)) = at_load {
        r.info.push(("loaded_radius_m".into(), t3.r0 - d));
        r.info.push(("fz_at_load_N".into(), f));
    }
    let (x, y): (Vec<f64>, Vec<f64>) = p.history.iter().copied().unzip();
    r.curves
        .push(Curve::new("load-deflection", "deflection_m", "fz_N", x, y));
    r.vtk = vtk_files;
    r.mesh = stats(&t3, &p.sim);
    r.solver = static_solver(&format!(
        "rim displacement steps {:.1} mm, test load staged exactly, tolerance {tol:.0e}",
        step * 1e3
    ));
    r.notes.push(format!("ktot = dFz/dδ at {:.3} kN by a quadratic least-squares fit over ±{:.1} mm (ring_model::identify::slope_at_zero)", opts.load / 1e3, 2.5 * step * 1e3));
    r.notes.push(format!(
        "{} increments, {} Newton iterations, {} cutbacks",
        p.sim.stats.increments, p.sim.stats.newton_iterations, p.sim.stats.cutbacks
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// The loaded tire on the road at `load` (displacement-controlled rim), for other tests.
pub(crate) fn loaded(
    tire: &FeTire,
    t3: &super::Tire3d,
    surface: fe_engine::contact::RigidSurface,
    opts: &TestOptions,
) -> Result<Pressed, FeError> {
    let mut p = pressed_model(t3, surface, |_| Ok(()))?;
    p.press_to_load(opts.load, deflection_step(opts) * 2.0, 2e-4, 1e-7)?;
    let _ = tire;
    Ok(p)
}

/// Contact patch measures on a rigid surface from the node gaps: for every tread line (one
/// section node revolved), the leading and trailing contact edges are interpolated between the
/// last penetrating node and the next open one (sub-element resolution).
#[derive(Clone, Debug, Default)]
pub struct Patch {
    /// Largest half contact length over the tread lines, m.
    pub half_length: f64,
    /// Mean half length over the lines in contact, m.
    pub mean_half_length: f64,
    /// Lateral extent of the lines in contact, m.
    pub width: f64,
    /// Nodes in contact.
    pub nodes: usize,
    /// x of the patch centre (mean of the edges), m.
    pub center_x: f64,
}

/// The patch of contact pair `ci` against a rigid surface with gap function `gap(x)`.
pub(crate) fn patch(
    sim: &fe_engine::Simulation,
    t3: &super::Tire3d,
    ci: usize,
    gap: impl Fn(&[f64; 3]) -> f64,
) -> Patch {
    let slaves = &sim.model.contacts[ci].slave_nodes;
    let slave_set: std::collections::BTreeSet<usize> = slaves.iter().copied().collect();
    let map = &t3.revolved.node_map;
    let nsec = map[0].len();
    let mut out = Patch::default();
    let mut halves = Vec::new();
    let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut centers = Vec::new();
    for n in 0..nsec {
        if !slave_set.contains(&map[0][n]) {
            continue;
        }
        // the line's nodes near the bottom, sorted by x
        let mut line: Vec<([f64; 3], f64)> = map
            .iter()
            .map(|m| {
                let p = sim.position(m[n]);
                (p, gap(&p))
            })
            .filter(|(p, _)| p[2] < 0.0 && p[0].abs() < 0.45)
            .collect();
        line.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
        let active: Vec<usize> = (0..line.len()).filter(|&i| line[i].1 < 0.0).collect();
        if active.is_empty() {
            continue;
        }
        out.nodes += active.len();
        let (i0, i1) = (active[0], *active.last().unwrap());
        let edge = |a: usize, b: usize| -> f64 {
            let (xa, ga) = (line[a].0[0], line[a].1);
            let (xb, gb) = (line[b].0[0], line[b].1);
            xa + (xb - xa) * (0.0 - ga) / (gb - ga)
        };
        let rear = if i0 > 0 { edge(i0, i0 - 1) } else { line[i0].0[0] };
        let front = if i1 + 1 < line.len() {
            edge(i1, i1 + 1)
        } else {
            line[i1].0[0]
        };
        halves.push(0.5 * (front - rear));
        centers.push(0.5 * (front + rear));
        let y = line[i0].0[1];
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    if !halves.is_empty() {
        out.half_length = halves.iter().copied().fold(0.0, f64::max);
        out.mean_half_length = halves.iter().sum::<f64>() / halves.len() as f64;
        out.center_x = centers.iter().sum::<f64>() / centers.len() as f64;
        out.width = ymax - ymin;
    }
    out
}

/// Footprint on the rigid road at the test load: half contact length `a` (longest tread line,
/// edges interpolated from the node gaps), contact width, loaded radius.
pub fn footprint(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::Footprint.name();
    let timer = Timer::start();
    let t3 = tire3d(tire, 0.0)?;
    let zp = t3.bottom_z;
    let p = loaded(tire, &t3, t3.road_plane(0.0), opts)?;
    let pa = patch(&p.sim, &t3, 0, |x| x[2] - zp);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((RigidParams::A.into(), pa.half_length));
    r.values.push((TireParams::R0.into(), t3.r0));
    r.info.push(("mean_half_length_m".into(), pa.mean_half_length));
    r.info.push(("contact_width_m".into(), pa.width));
    r.info.push(("contact_nodes".into(), pa.nodes as f64));
    r.info.push(("static_deflection_m".into(), p.delta));
    r.info.push(("loaded_radius_m".into(), t3.r0 - p.delta));
    r.info.push(("fz_N".into(), p.fz));
    // contact pressure along the centre line for the report
    let pres = p.sim.contact_pressures(0);
    let slaves = p.sim.model.contacts[0].slave_nodes.clone();
    let mut xs: Vec<(f64, f64)> = slaves
        .iter()
        .zip(&pres)
        .filter(|(n, _)| {
            let x = p.sim.position(**n);
            x[1].abs() < 0.012 && x[2] < -0.4
        })
        .map(|(n, pr)| (p.sim.position(*n)[0], *pr))
        .collect();
    xs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x, y): (Vec<f64>, Vec<f64>) = xs.into_iter().unzip();
    r.curves.push(Curve::new(
        "contact pressure along the centre line",
        "x_m",
        "pressure_Pa",
        x,
        y,
    ));
    if let Some(f) = vtk(opts, &p.sim, "footprint")? {
        r.vtk.push(f);
    }
    r.mesh = stats(&t3, &p.sim);
    r.solver = static_solver("rim displacement pressed to the load by secant steps (Fz within 0.02 %)");
    r.notes.push(format!(
        "a from the longest tread line; hoop node spacing at the patch {:.1} mm, edges interpolated between the last penetrating and the first open node",
        t3.stats.hoop_fine_deg.to_radians() * t3.r0 * 1e3
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// Masses and inertias of the FE tire (mb, mtread, Iby, Ibx) and the rim's from the tire file
/// (the rim is rigid and not modelled: thesis Table 5.4).
pub fn masses(tire: &FeTire, _opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    let timer = Timer::start();
    let m = &tire.masses;
    let mut r = VirtualTestResult::new(RoadTest::Masses.name(), "rigid_road", _opts.load);
    r.values.push((TireParams::MB.into(), m.total));
    r.values.push((TireParams::MTREAD.into(), m.tread_band));
    r.values.push((TireParams::IBY.into(), m.crown_iby));
    r.values.push((TireParams::IBX.into(), m.crown_ibx));
    r.values.push((TireParams::MA.into(), tire.desc.rim_mass));
    r.values.push((TireParams::IAY.into(), tire.desc.rim_spin_inertia));
    r.values.push((TireParams::IAX.into(), tire.desc.rim_tilt_inertia));
    r.values.push((TireParams::R0.into(), tire.r0));
    r.info.push(("crown_mass_kg".into(), m.crown));
    r.info.push(("tire_spin_inertia_kg_m2".into(), m.total_iby));
    r.info.push(("section_width_m".into(), tire.section_width));
    for (b, v) in &m.parts {
        r.info.push((format!("mass_{b}_kg"), *v));
    }
    r.mesh.fidelity = tire.fidelity.name().into();
    r.mesh.section_nodes = tire.section.mesh.n_nodes();
    r.mesh.nodes = tire.section.mesh.n_nodes();
    r.mesh.elements = tire.section.mesh.n_elements();
    r.solver = "integration over the axisymmetric section (full rings, 2-point Gauss per direction)".into();
    r.notes.push("mb: every part (Σ ρ V); mtread: the tread band of the tread-only test (solids above the outer belt level); Iby, Ibx: the crown (the rigid tread of the sidewall tests) about the axle and a diameter; ma, Iay, Iax: thesis Table 5.4 (rim not modelled)".into());
    if let Some(c) = &tire.desc.mass_calibration {
        r.notes.push(format!(
            "densities calibrated to the weighed mass {} kg (factor {:.5} on {}; {:.3} kg before)",
            c.weighed_mass, c.factor, c.scaled, c.mass_before
        ));
    }
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// The tread band of the tread-only tests: the solids above the outer belt level (tread,
/// tread shoulders, outer undertread) in their inflated shape, revolved over a sector about
/// the bottom; its inner surface (the outer belt level) is the rigid backing.
pub(crate) struct Band {
    pub model: fe_engine::Model,
    /// Backing nodes (3D).
    pub backing: Vec<usize>,
    /// Mass of the full band ring (the test's `mtread`), kg.
    pub mass_full: f64,
    /// Mass of the modelled sector, kg.
    pub mass_sector: f64,
    /// z of the lowest tread node.
    pub bottom_z: f64,
    pub stats: super::MeshStats,
}

/// Half-angle of the band sector, degrees (the patch at 40 kN spans ±6°).
const BAND_SECTOR_DEG: f64 = 20.0;

pub(crate) fn band_model(tire: &FeTire) -> Result<Band, FeError> {
    use fe_engine::element::SolidGeom;
    use fe_engine::mesh::{Block, Dim, ElementKind, Mesh};
    let sec = &tire.section;
    let names = ["tread", "tread_shoulder", "undertread_outer"];
    let mut used = std::collections::BTreeMap::<usize, usize>::new();
    let mut mesh = Mesh::new(Dim::Axisymmetric);
    for b in sec.mesh.blocks.iter().filter(|b| names.contains(&b.name.as_str())) {
        let mut nb = Block::new(b.name.clone(), ElementKind::Quad4Axi);
        for e in 0..b.len() {
            let el: Vec<usize> = b
                .element(e)
                .iter()
                .map(|&n| {
                    *used.entry(n).or_insert_with(|| {
                        let x = sec.mesh.nodes[n];
                        mesh.nodes
                            .push([x[0] + tire.u_inflated[2 * n], x[1] + tire.u_inflated[2 * n + 1], 0.0]);
                        mesh.nodes.len() - 1
                    })
                })
                .collect();
            nb.push(&el);
        }
        mesh.blocks.push(nb);
    }
    let backing: Vec<usize> = sec.mesh.node_sets["band_backing"]
        .iter()
        .filter_map(|n| used.get(n).copied())
        .collect();
    mesh.node_sets.insert("backing".into(), backing);
    let faces: Vec<Vec<usize>> = sec.mesh.surfaces["tread_surface"]
        .iter()
        .filter(|f| f.iter().all(|n| used.contains_key(n)))
        .map(|f| f.iter().map(|n| used[n]).collect())
        .collect();
    mesh.surfaces.insert("tread_surface".into(), faces);
    mesh.validate()?;
    // full-ring mass of the band (inflated shape)
    let mut mass_full = 0.0;
    for b in &mesh.blocks {
        let rho = sec
            .sections
            .iter()
            .find(|s| s.block == b.name)
            .map(|s| s.density())
            .unwrap_or(0.0);
        for e in 0..b.len() {
            let x: Vec<[f64; 3]> = b.element(e).iter().map(|&n| mesh.nodes[n]).collect();
            mass_full += rho
                * SolidGeom::new(ElementKind::Quad4Axi, &x)
                    .map_err(|i| FeError::InvalidMesh(format!("band element det {}", i.det)))?
                    .volume();
        }
    }
    let ms = tire.desc.mesh(tire.fidelity);
    let fine = ms.hoop_fine_deg;
    let n = (BAND_SECTOR_DEG / fine).ceil() as i64;
    let angles: Vec<f64> = (-n..=n).map(|k| (-90.0 + k as f64 * fine).to_radians()).collect();
    let rev = mesh.revolve(&angles, false)?;
    let mut model = fe_engine::Model::new(rev.mesh.clone());
    for b in &rev.mesh.blocks {
        let s = sec.sections.iter().find(|s| s.block == b.name).unwrap().clone();
        model.add_section(s);
    }
    let mut mass_sector = 0.0;
    for b in &model.mesh.blocks {
        let rho = sec
            .sections
            .iter()
            .find(|s| s.block == b.name)
            .map(|s| s.density())
            .unwrap_or(0.0);
        for e in 0..b.len() {
            let x: Vec<[f64; 3]> = b.element(e).iter().map(|&n| model.mesh.nodes[n]).collect();
            mass_sector += rho
                * SolidGeom::new(ElementKind::Hex8, &x)
                    .map_err(|i| FeError::InvalidMesh(format!("band element det {}", i.det)))?
                    .volume();
        }
    }
    let tread = model.mesh.surface_nodes("tread_surface")?;
    let bottom_z = tread
        .iter()
        .map(|&n| model.mesh.nodes[n][2])
        .fold(f64::INFINITY, f64::min);
    let backing = model.mesh.node_set("backing")?.to_vec();
    let stats = super::MeshStats {
        fidelity: tire.fidelity.name().into(),
        nodes: model.mesh.n_nodes(),
        elements: model.mesh.n_elements(),
        equations: 0,
        section_nodes: mesh.n_nodes(),
        hoop_sectors: angles.len() - 1,
        hoop_fine_deg: fine,
        hoop_coarse_deg: fine,
        window_deg: [-90.0 - n as f64 * fine, -90.0 + n as f64 * fine],
    };
    Ok(Band {
        model,
        backing,
        mass_full,
        mass_sector,
        bottom_z,
        stats,
    })
}

/// Tread only: the tread band with its inner surface rigid, pressed on the rigid road by the
/// backing (displacement steps) up to 40 kN and beyond; `kvr` = least-squares slope of its
/// load–deflection over 10–40 kN (the thesis's range).
pub fn tread_only(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    use fe_engine::model::{Amplitude, PrescribedMotion};
    const TEST: &str = RoadTest::TreadOnly.name();
    let timer = Timer::start();
    let band = band_model(tire)?;
    let (lo, hi) = (10e3, 40e3);
    let mut m = band.model.clone();
    m.motions.push(PrescribedMotion {
        nodes: band.backing.clone(),
        center: [0.0; 3],
        translation: [0.0, 0.0, -1.0],
        translation_amplitude: Amplitude::Table(vec![(0.0, 0.0)]),
        axis: [0.0, 1.0, 0.0],
        angle: 0.0,
        angle_amplitude: Amplitude::Constant,
    });
    let law = fe_engine::contact::ContactLaw {
        penalty_normal: tire.desc.contact.penalty_normal,
        penalty_tangent: tire.desc.contact.penalty_tangent,
        friction: tire.desc.contact.friction,
    };
    let road = fe_engine::contact::RigidSurface::Plane {
        point: [0.0, 0.0, band.bottom_z],
        normal: [0.0, 0.0, 1.0],
        velocity: [0.0; 3],
    };
    m.contact_rigid("road", "tread_surface", road, law)?;
    let sim = fe_engine::Simulation::new(m, fe_engine::SolverOptions::default())?;
    let mut p = Pressed {
        sim,
        delta: 0.0,
        fz: 0.0,
        history: vec![(0.0, 0.0)],
        motion: 0,
    };
    let step = match opts.fidelity {
        super::Fidelity::Quick => 2.5e-4,
        super::Fidelity::Full | super::Fidelity::Fine => 1.5e-4,
    };
    while p.fz < 1.1 * hi {
        p.stage(p.delta + step, 1e-7)?;
        progress(
            opts,
            TEST,
            &format!("deflection {:.3} mm: Fz {:.1} N", p.delta * 1e3, p.fz),
        );
    }
    let pts: Vec<(f64, f64)> = p
        .history
        .iter()
        .copied()
        .filter(|(_, f)| *f >= lo && *f <= hi)
        .collect();
    let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let kvr = identify::slope(&x, &y, f64::NEG_INFINITY, f64::INFINITY)
        .ok_or_else(|| FeError::InvalidModel(format!("{TEST}: fewer than two points in 10–40 kN")))?;
    let tangent = slope_at_load(&p.history, opts.load, 2.5 * step).map(|s| s.0);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    r.values.push((TireParams::KVR.into(), kvr));
    r.values.push((TireParams::MTREAD.into(), band.mass_full));
    if let Some(k) = tangent {
        r.info.push(("kvr_tangent_at_load_N_per_m".into(), k));
    }
    r.info.push(("band_mass_kg".into(), band.mass_full));
    let (hx, hy): (Vec<f64>, Vec<f64>) = p.history.iter().copied().unzip();
    r.curves
        .push(Curve::new("tread-only load-deflection", "deflection_m", "fz_N", hx, hy));
    if let Some(f) = vtk(opts, &p.sim, "tread_only")? {
        r.vtk.push(f);
    }
    r.mesh = band.stats.clone();
    r.mesh.equations = p.sim.n_equations();
    r.solver = static_solver(&format!(
        "backing displacement steps {:.3} mm, ±{BAND_SECTOR_DEG}° sector of the band",
        step * 1e3
    ));
    r.notes.push(format!(
        "kvr: least-squares slope of Fz(δ) over the {} points with 10 kN ≤ Fz ≤ 40 kN (ring_model::identify::slope)",
        pts.len()
    ));
    r.notes.push(format!(
        "penalty compliance: the normal penalty {:.1e} Pa/m is in series with the ribs' compression (~1.6e9 Pa/m per area): about {:.0} % of the band's compliance",
        tire.desc.contact.penalty_normal,
        100.0 * 1.6e9 / tire.desc.contact.penalty_normal
    ));
    r.wall_time_s = timer.secs();
    Ok(r)
}

/// One classified mode of the loaded tire.
#[derive(Clone, Debug)]
pub struct ModeInfo {
    pub frequency_hz: f64,
    /// Crown motion fractions (mean over the crown nodes relative to their RMS): fore-aft
    /// translation, rotation about the axle (at R0), vertical, lateral.
    pub longitudinal: f64,
    pub rotation: f64,
    pub vertical: f64,
    pub lateral: f64,
    pub kind: &'static str,
}

/// Prestressed eigen-analysis of the loaded tire in contact (the cleat-drum spectrum's modes):
/// the tire pressed on the road to the test load (rim fixed at that height, the patch in stick:
/// the contact's penalty and stick-friction tangent in the stiffness), shift-invert Lanczos.
/// Each mode is classified by the mean motion of the crown: longitudinal (fore-aft translation
/// and rotation of the belt), vertical, lateral, or local; reported: the first longitudinal and
/// vertical modes and the second longitudinal mode.
pub fn modes(tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    const TEST: &str = RoadTest::Modes.name();
    let timer = Timer::start();
    let t3 = tire3d(tire, 0.0)?;
    let mut p = loaded(tire, &t3, t3.road_plane(0.0), opts)?;
    let n_modes = match opts.fidelity {
        super::Fidelity::Quick => 16,
        super::Fidelity::Full | super::Fidelity::Fine => 24,
    };
    let m = p.sim.eigen(&fe_engine::EigenOptions {
        n_modes,
        shift: 0.0,
        tolerance: 1e-8,
    })?;
    let crown = t3.model.mesh.node_set(&t3.sets.crown)?.to_vec();
    let r0 = t3.r0;
    let mut info = Vec::new();
    for (k, f) in m.frequency.iter().enumerate() {
        let sh = &m.shapes[k];
        let (mut tx, mut ty, mut tz, mut th, mut rms) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &n in &crown {
            let x = p.sim.position(n);
            let u = [sh[3 * n], sh[3 * n + 1], sh[3 * n + 2]];
            tx += u[0];
            ty += u[1];
            tz += u[2];
            let r2 = (x[0] * x[0] + x[2] * x[2]).max(1e-12);
            th += (x[2] * u[0] - x[0] * u[2]) / r2 * r0;
            rms += u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        }
        let nn = crown.len() as f64;
        let rms = (rms / nn).sqrt().max(1e-300);
        let (lx, ly, lz, lr) = (
            (tx / nn).abs() / rms,
            (ty / nn).abs() / rms,
            (tz / nn).abs() / rms,
            (th / nn).abs() / rms,
        );
        let long = lx.max(lr);
        let kind = if lz > 0.5 && lz >= long && lz >= ly {
            "vertical"
        } else if long > 0.5 && long >= ly {
            "longitudinal"
        } else if ly > 0.5 {
            "lateral"
        } else {
            "local"
        };
        info.push(ModeInfo {
            frequency_hz: *f,
            longitudinal: lx,
            rotation: lr,
            vertical: lz,
            lateral: ly,
            kind,
        });
    }
    let find = |kind: &str, nth: usize| info.iter().filter(|m| m.kind == kind).nth(nth).map(|m| m.frequency_hz);
    let mut r = VirtualTestResult::new(TEST, "rigid_road", opts.load);
    for (key, kind, nth) in [
        ("mode_longitudinal_1_Hz", "longitudinal", 0),
        ("mode_vertical_1_Hz", "vertical", 0),
        ("mode_longitudinal_2_Hz", "longitudinal", 1),
        ("mode_lateral_1_Hz", "lateral", 0),
    ] {
        if let Some(f) = find(kind, nth) {
            r.info.push((key.into(), f));
        }
    }
    for (k, mi) in info.iter().enumerate() {
        r.notes.push(format!(
            "mode {:2}: {:7.2} Hz  {:<12} (crown fore-aft {:.2}, rotation {:.2}, vertical {:.2}, lateral {:.2})",
            k + 1,
            mi.frequency_hz,
            mi.kind,
            mi.longitudinal,
            mi.rotation,
            mi.vertical,
            mi.lateral
        ));
    }
    r.curves.push(Curve::new(
        "mode frequencies",
        "mode",
        "frequency_Hz",
        (1..=info.len()).map(|k| k as f64).collect(),
        info.iter().map(|m| m.frequency_hz).collect(),
    ));
    if opts.out_dir.is_some() {
        // the first longitudinal and vertical shapes as displacement fields on the loaded state
        for (name, kind) in [
            ("modes_longitudinal_1", "longitudinal"),
            ("modes_vertical_1", "vertical"),
        ] {
            if let Some(k) = info.iter().position(|m| m.kind == kind) {
                let u_static = p.sim.state.u.clone();
                let amp = 0.01 / m.shapes[k].iter().fold(0.0f64, |a, b| a.max(b.abs())).max(1e-300);
                for (a, b) in p.sim.state.u.iter_mut().zip(&m.shapes[k]) {
                    *a += amp * b;
                }
                if let Some(f) = vtk(opts, &p.sim, name)? {
                    r.vtk.push(f);
                }
                p.sim.state.u = u_static;
            }
        }
    }
    r.mesh = stats(&t3, &p.sim);
    r.solver = format!(
        "prestressed shift-invert Lanczos ({n_modes} modes, tolerance 1e-8) about the loaded state: rim fixed, penalty contact with stick friction in the tangent"
    );
    r.notes.insert(0, "the thesis's cleat-drum FFT showed the first longitudinal and vertical modes and a second longitudinal mode; no frequencies of the thesis are compared here".into());
    r.wall_time_s = timer.secs();
    Ok(r)
}
