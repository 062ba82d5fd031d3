//! The verification suite: each case builds a model with this engine, solves it and compares
//! a quantity with its analytic (or semi-analytic) reference. `fea_offline verify` prints the
//! rows; every row is also a test (`tests/verification.rs`).

use crate::contact::{ContactLaw, NodeMotion, RigidSurface, SegmentPoint, SlaveState, node_rigid, node_segment};
use crate::element::*;
use crate::error::Result;
use crate::material::*;
use crate::mesh::{Dim, ElementKind, Mesh, graded, linspace};
use crate::model::{Amplitude, Load, Model, PointMass, Section, Spring};
use crate::{DynamicStep, EigenOptions, Simulation, SolverOptions, StaticStep};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// One verification row.
#[derive(Clone, Debug)]
pub struct Row {
    pub case: String,
    pub quantity: String,
    pub fe: f64,
    pub reference: f64,
    /// Relative error (or the absolute normalized error when the reference is 0).
    pub error: f64,
    /// Tolerance on `error`; `None` for informative rows (shown, not checked).
    pub tolerance: Option<f64>,
}

impl Row {
    fn rel(case: &str, quantity: &str, fe: f64, reference: f64, tol: Option<f64>) -> Row {
        let error = if reference != 0.0 {
            ((fe - reference) / reference).abs()
        } else {
            fe.abs()
        };
        Row {
            case: case.into(),
            quantity: quantity.into(),
            fe,
            reference,
            error,
            tolerance: tol,
        }
    }
    fn abs(case: &str, quantity: &str, err: f64, tol: Option<f64>) -> Row {
        Row {
            case: case.into(),
            quantity: quantity.into(),
            fe: err,
            reference: 0.0,
            error: err.abs(),
            tolerance: tol,
        }
    }
    /// Passes when informative or within tolerance (NaN fails).
    pub fn pass(&self) -> bool {
        match self.tolerance {
            None => true,
            Some(t) => self.error <= t,
        }
    }
}

/// A verification case: a name and the function producing its rows.
pub struct Case {
    pub name: &'static str,
    pub run: fn() -> Result<Vec<Row>>,
}

/// All cases, in the order of the table (`fea_offline verify`; its `--only` selects among
/// their names).
pub fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "patch",
            run: patch_tests,
        },
        Case {
            name: "tangents",
            run: tangent_checks,
        },
        Case {
            name: "cantilever",
            run: cantilever,
        },
        Case {
            name: "thick_cylinder",
            run: thick_cylinder,
        },
        Case {
            name: "inflated_cylinder",
            run: inflated_cylinder,
        },
        Case {
            name: "hertz",
            run: hertz,
        },
        Case {
            name: "beam_modes",
            run: beam_modes,
        },
        Case {
            name: "free_vibration",
            run: free_vibration,
        },
        Case {
            name: "plasticity",
            run: plasticity_paths,
        },
        Case {
            name: "strip_footing",
            run: strip_footing,
        },
        Case {
            name: "friction_block",
            run: friction_block,
        },
        Case {
            name: "drum_friction",
            run: drum_friction,
        },
        Case {
            name: "segment_contact",
            run: segment_contact,
        },
        Case {
            name: "rigid_body",
            run: rigid_body_torsion,
        },
    ]
}

/// The cases' names ([`cases`]), in their order.
pub fn case_names() -> Vec<&'static str> {
    cases().iter().map(|c| c.name).collect()
}

/// Runs every case (or the ones whose name contains `filter`); a case that errors yields a
/// failing row carrying the error message, and so does a filter that selects no case (the
/// row lists the cases' names).
pub fn run(filter: Option<&str>) -> Vec<Row> {
    let mut rows = Vec::new();
    let mut selected = 0;
    for c in cases() {
        if let Some(f) = filter
            && !c.name.contains(f)
        {
            continue;
        }
        selected += 1;
        match (c.run)() {
            Ok(r) => rows.extend(r),
            Err(e) => rows.push(failure(c.name, format!("error: {e}"))),
        }
    }
    if selected == 0 {
        rows.push(failure(
            "verify",
            format!(
                "no case matches `{}` (cases: {})",
                filter.unwrap_or_default(),
                case_names().join(", ")
            ),
        ));
    }
    rows
}

/// A failing row of case `case` saying `quantity` (an error instead of a result).
fn failure(case: &str, quantity: String) -> Row {
    Row {
        case: case.into(),
        quantity,
        fe: f64::NAN,
        reference: f64::NAN,
        error: f64::NAN,
        tolerance: Some(0.0),
    }
}

fn le(e: f64, nu: f64, rho: f64) -> SolidMaterial {
    SolidMaterial::LinearElastic(LinearElastic {
        young: e,
        poisson: nu,
        density: rho,
    })
}

fn tight() -> StaticStep {
    StaticStep {
        tolerance: 1e-13,
        ..StaticStep::increments(1.0, 1)
    }
}

// ---------------------------------------------------------------- 1. patch tests

/// Patch tests: a homogeneous deformation imposed on the boundary of a distorted patch must
/// be reproduced exactly at the interior nodes (to round-off), for the nonlinear elements.
pub fn patch_tests() -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    // --- Hex8: 2×2×2 elements, interior and face nodes moved
    for (form, mat, label) in [
        (
            Formulation::Standard,
            le(1e7, 0.3, 1.0),
            "hex8 standard, linear elastic",
        ),
        (
            Formulation::FBar,
            SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 1.0)),
            "hex8 F-bar, Mooney-Rivlin",
        ),
    ] {
        rows.extend(patch_hex(form, mat, label)?);
    }
    rows.push(patch_axisymmetric()?);
    rows.push(patch_membrane()?);
    Ok(rows)
}

/// Hex8 patch: 2×2×2 elements of formulation `form` with their interior and face nodes
/// moved, a homogeneous deformation `u = A X` imposed on the boundary. Rows: the interior
/// displacement error and the element stress error (against the material's stress at
/// `F = I + A`).
fn patch_hex(form: Formulation, mat: SolidMaterial, label: &str) -> Result<[Row; 2]> {
    let l = linspace(0.0, 1.0, 2);
    let mut mesh = Mesh::hex_grid(&l, &l, &l, "patch");
    let mut rng = 0.137;
    for (i, x) in mesh.nodes.iter_mut().enumerate() {
        for xk in x.iter_mut() {
            let on_bnd = *xk == 0.0 || *xk == 1.0;
            if !on_bnd {
                rng = (rng * 7.31 + 0.29) % 1.0;
                *xk += 0.15 * (rng - 0.5) * (1.0 + (i % 3) as f64 * 0.3);
            }
        }
    }
    let a = Matrix3::new(0.02, -0.01, 0.015, 0.005, -0.012, 0.008, -0.006, 0.01, 0.018);
    let mut model = Model::new(mesh.clone());
    model.add_section(Section::solid("patch", mat.clone()).with_formulation(form));
    let bnd: Vec<usize> = mesh.select_nodes(|x| x.iter().any(|&c| c == 0.0 || c == 1.0));
    for &n in &bnd {
        let x = Vector3::from(mesh.nodes[n]);
        let u = a * x;
        for c in 0..3 {
            model.dirichlet.push(crate::model::Dirichlet {
                nodes: vec![n],
                component: c,
                value: u[c],
                amplitude: Amplitude::ramp(),
            });
        }
    }
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(&tight(), |_| Ok(()))?;
    let inner: Vec<usize> = (0..mesh.n_nodes()).filter(|n| !bnd.contains(n)).collect();
    let umax = (a * Vector3::new(1.0, 1.0, 1.0)).abs().max();
    let mut err: f64 = 0.0;
    for &n in &inner {
        let x = Vector3::from(mesh.nodes[n]);
        let ue = a * x;
        let u = sim.displacement(n);
        for c in 0..3 {
            err = err.max((u[c] - ue[c]).abs() / umax);
        }
    }
    let displacement = Row::abs(
        "1 patch",
        &format!("{label}: interior |u - u_exact|/|u|max"),
        err,
        Some(1e-10),
    );
    // uniform stress
    let f = Matrix3::identity() + a;
    let mut h = [0.0; N_HIST];
    let (s, _) = mat.stress(&f, &[0.0; N_HIST], &mut h);
    let sig = f * s * f.transpose() / f.determinant();
    let sv = sym_to_voigt(&sig);
    let smax = sv.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut serr: f64 = 0.0;
    for (st, _) in sim.element_stress(0) {
        for k in 0..6 {
            serr = serr.max((st[k] - sv[k]).abs() / smax);
        }
    }
    let stress = Row::abs(
        "1 patch",
        &format!("{label}: element stress error / max stress"),
        serr,
        Some(1e-10),
    );
    Ok([displacement, stress])
}

/// Axisymmetric Quad4 patch: 2×2 elements with the interior node moved, `u_r = a r`,
/// `u_z = b z` imposed on the boundary; the row is the interior node's displacement error.
fn patch_axisymmetric() -> Result<Row> {
    let mut mesh = Mesh::axi_grid(&linspace(1.0, 2.0, 2), &linspace(0.0, 1.0, 2), "axi");
    mesh.nodes[4] = [1.58, 0.43, 0.0];
    mesh.nodes[1] = [1.45, 0.0, 0.0];
    mesh.nodes[7] = [1.55, 1.0, 0.0];
    let (aa, bb) = (0.012, -0.007);
    let mut model = Model::new(mesh.clone());
    model.add_section(Section::solid(
        "axi",
        SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.499, 1.0)),
    ));
    for n in 0..mesh.n_nodes() {
        if n == 4 {
            continue;
        }
        let x = mesh.nodes[n];
        model.dirichlet.push(crate::model::Dirichlet {
            nodes: vec![n],
            component: 0,
            value: aa * x[0],
            amplitude: Amplitude::ramp(),
        });
        model.dirichlet.push(crate::model::Dirichlet {
            nodes: vec![n],
            component: 1,
            value: bb * x[1],
            amplitude: Amplitude::ramp(),
        });
    }
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(&tight(), |_| Ok(()))?;
    let u = sim.displacement(4);
    let x = mesh.nodes[4];
    let err = ((u[0] - aa * x[0]).abs().max((u[1] - bb * x[1]).abs())) / (aa * 2.0);
    Ok(Row::abs(
        "1 patch",
        "axisymmetric quad4 F-bar: interior |u - u_exact|/|u|max",
        err,
        Some(1e-10),
    ))
}

/// Membrane patch: a flat distorted 2×2 patch of ±20° cord layers, an in-plane homogeneous
/// stretch imposed on the boundary; the row is the interior node's displacement error.
fn patch_membrane() -> Result<Row> {
    let mut mesh = Mesh::membrane_grid(&linspace(0.0, 1.0, 2), &linspace(0.0, 1.0, 2), "mem", |u, v| {
        [u, v, 0.0]
    });
    mesh.nodes[4] = [0.57, 0.41, 0.0];
    let mat = LayeredMembrane {
        parent_young: 14e6,
        parent_poisson: 0.3,
        thickness: 0.015,
        density: 1000.0,
        layers: vec![
            MembraneLayer {
                angle: 20f64.to_radians(),
                e1: 10.5e9,
                e2: 300.0,
                g12: 100.0,
                thickness: 0.015,
            },
            MembraneLayer {
                angle: -20f64.to_radians(),
                e1: 10.5e9,
                e2: 300.0,
                g12: 100.0,
                thickness: 0.015,
            },
        ],
    };
    let mut model = Model::new(mesh.clone());
    model.add_section(Section::membrane("mem", mat, [1.0, 0.0, 0.0]));
    let a = nalgebra::Matrix2::new(0.003, 0.001, -0.002, 0.004);
    for n in 0..mesh.n_nodes() {
        model.dirichlet.push(crate::model::Dirichlet {
            nodes: vec![n],
            component: 2,
            value: 0.0,
            amplitude: Amplitude::Constant,
        });
        if n == 4 {
            continue;
        }
        let x = nalgebra::Vector2::new(mesh.nodes[n][0], mesh.nodes[n][1]);
        let u = a * x;
        for c in 0..2 {
            model.dirichlet.push(crate::model::Dirichlet {
                nodes: vec![n],
                component: c,
                value: u[c],
                amplitude: Amplitude::ramp(),
            });
        }
    }
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(&tight(), |_| Ok(()))?;
    let x = nalgebra::Vector2::new(mesh.nodes[4][0], mesh.nodes[4][1]);
    let ue = a * x;
    let u = sim.displacement(4);
    let err = ((u[0] - ue[0]).abs().max((u[1] - ue[1]).abs())) / 0.005;
    Ok(Row::abs(
        "1 patch",
        "membrane quad4 (±20° cords): interior |u - u_exact|/|u|max",
        err,
        Some(1e-10),
    ))
}

// ---------------------------------------------------------------- 2. tangents vs FD

fn fd_max_rel(k: &[f64], nd: usize, f: &mut dyn FnMut(&[f64], &mut [f64]), u: &[f64], h: f64) -> f64 {
    let kmax = k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let mut err: f64 = 0.0;
    for j in 0..nd {
        let mut up = u.to_vec();
        let mut um = u.to_vec();
        up[j] += h;
        um[j] -= h;
        let mut fp = vec![0.0; nd];
        let mut fm = vec![0.0; nd];
        f(&up, &mut fp);
        f(&um, &mut fm);
        for i in 0..nd {
            err = err.max(((fp[i] - fm[i]) / (2.0 * h) - k[i * nd + j]).abs() / kmax);
        }
    }
    err
}

fn distorted_hex() -> Vec<[f64; 3]> {
    HEX_NODES
        .iter()
        .enumerate()
        .map(|(a, c)| {
            let s = ((a as f64) * 1.7).sin();
            [
                0.5 * (c[0] + 1.0) + 0.1 * s,
                0.5 * (c[1] + 1.0) - 0.05 * s,
                0.5 * (c[2] + 1.0) + 0.07 * s,
            ]
        })
        .collect()
}

/// Every element/material tangent (and the pressure and contact stiffnesses) against central
/// differences of the internal force: `max |K − K_FD| / max |K|`.
pub fn tangent_checks() -> Result<Vec<Row>> {
    let tol = Some(1e-6);
    let x = distorted_hex();
    let mut rows: Vec<Row> = tangent_solids()
        .into_iter()
        .map(|(label, mat, form, amp)| Row::abs("2 tangent", label, tangent_hex(&x, &mat, form, amp), tol))
        .collect();
    rows.push(Row::abs(
        "2 tangent",
        "axisymmetric quad4 F-bar / Mooney-Rivlin",
        tangent_axisymmetric_quad(),
        tol,
    ));
    let mem = tangent_membrane_material();
    rows.push(Row::abs(
        "2 tangent",
        "membrane quad4 / layered orthotropic",
        tangent_membrane_quad(&mem),
        tol,
    ));
    rows.push(Row::abs(
        "2 tangent",
        "axisymmetric membrane / layered orthotropic",
        tangent_membrane_axisymmetric(&mem),
        tol,
    ));
    rows.push(Row::abs(
        "2 tangent",
        "follower pressure, 3D quad face (full load stiffness)",
        tangent_pressure_face(),
        tol,
    ));
    rows.push(Row::abs(
        "2 tangent",
        "follower pressure, axisymmetric edge",
        tangent_pressure_edge(),
        tol,
    ));
    for (label, e) in tangent_rigid_contact() {
        rows.push(Row::abs("2 tangent", label, e, tol));
    }
    rows.push(Row::abs(
        "2 tangent",
        "contact node-to-segment (deformable master), normal penalty",
        tangent_segment_contact(),
        tol,
    ));
    Ok(rows)
}

/// The solid material and formulation pairs whose Hex8 tangents are checked, each with the
/// amplitude of the displacement field it is checked at (large enough to yield the plastic
/// ones).
fn tangent_solids() -> Vec<(&'static str, SolidMaterial, Formulation, f64)> {
    vec![
        (
            "hex8 standard / linear elastic",
            le(1e7, 0.3, 1.0),
            Formulation::Standard,
            0.03,
        ),
        (
            "hex8 F-bar / linear elastic nu=0.499",
            le(1e7, 0.499, 1.0),
            Formulation::FBar,
            0.03,
        ),
        (
            "hex8 standard / Mooney-Rivlin",
            SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 1.0)),
            Formulation::Standard,
            0.05,
        ),
        (
            "hex8 F-bar / Mooney-Rivlin nu=0.499",
            SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.499, 1.0)),
            Formulation::FBar,
            0.05,
        ),
        (
            "hex8 F-bar / J2 plastic, Green-Lagrange strain (yielding)",
            SolidMaterial::J2Plastic(J2Plastic {
                young: 22e6,
                poisson: 0.25,
                yield_stress: 16e3,
                hardening: 0.0,
                density: 1.0,
                strain: StrainMeasure::GreenLagrange,
            }),
            Formulation::FBar,
            0.01,
        ),
        (
            "hex8 F-bar / J2 plastic, Hencky strain (yielding, 25% strain)",
            SolidMaterial::J2Plastic(J2Plastic {
                young: 22e6,
                poisson: 0.25,
                yield_stress: 16e3,
                hardening: 0.0,
                density: 1.0,
                strain: StrainMeasure::Logarithmic,
            }),
            Formulation::FBar,
            0.25,
        ),
        (
            "hex8 F-bar / Drucker-Prager, Hencky strain (yielding, 20% strain)",
            SolidMaterial::DruckerPrager(DruckerPrager {
                young: 22e6,
                poisson: 0.25,
                cohesion: 5e3,
                friction_angle: 30f64.to_radians(),
                dilatancy_angle: 30f64.to_radians(),
                dilation_limit: f64::INFINITY,
                matching: DpMatch::PlaneStrain,
                density: 1.0,
                strain: StrainMeasure::Logarithmic,
            }),
            Formulation::FBar,
            0.2,
        ),
        (
            "hex8 F-bar / Drucker-Prager, Green-Lagrange strain (yielding)",
            SolidMaterial::DruckerPrager(DruckerPrager {
                young: 22e6,
                poisson: 0.25,
                cohesion: 5e3,
                friction_angle: 30f64.to_radians(),
                dilatancy_angle: 30f64.to_radians(),
                dilation_limit: f64::INFINITY,
                matching: DpMatch::PlaneStrain,
                density: 1.0,
                strain: StrainMeasure::GreenLagrange,
            }),
            Formulation::FBar,
            0.01,
        ),
    ]
}

/// The Hex8 tangent on the distorted element `x` at the displacement field of amplitude
/// `amp`; NaN when a plastic material did not yield (the check must exercise the plastic
/// branch).
fn tangent_hex(x: &[[f64; 3]], mat: &SolidMaterial, form: Formulation, amp: f64) -> f64 {
    let g = SolidGeom::new(ElementKind::Hex8, x).expect("geometry");
    let u: Vec<f64> = (0..24).map(|i| amp * ((i as f64) * 0.9).sin()).collect();
    let hist = zero_history(8);
    let mut hn = hist.clone();
    let mut sc = SolidScratch::default();
    let mut f0 = vec![0.0; 24];
    let mut k = vec![0.0; 576];
    solid_element(
        &g,
        &u,
        mat,
        form,
        &hist,
        SolidOut {
            hist_new: &mut hn,
            fe: &mut f0,
            ke: Some(&mut k),
            stress: None,
        },
        &mut sc,
    )
    .expect("element");
    let plastic = hn.iter().filter(|h| h[6] > 0.0).count();
    let mut f = |uu: &[f64], out: &mut [f64]| {
        let mut hh = hist.clone();
        solid_element(
            &g,
            uu,
            mat,
            form,
            &hist,
            SolidOut {
                hist_new: &mut hh,
                fe: out,
                ke: None,
                stress: None,
            },
            &mut SolidScratch::default(),
        )
        .expect("element");
    };
    let mut e = fd_max_rel(&k, 24, &mut f, &u, 1e-7 * amp.max(1e-3) * 10.0);
    if mat.has_history() && plastic == 0 {
        e = f64::NAN; // the check must exercise the plastic branch
    }
    e
}

/// The axisymmetric Quad4 F-bar tangent (Mooney–Rivlin, ν = 0.499).
fn tangent_axisymmetric_quad() -> f64 {
    let xa = vec![[0.5, 0.0, 0.0], [0.8, 0.05, 0.0], [0.85, 0.3, 0.0], [0.45, 0.25, 0.0]];
    let g = SolidGeom::new(ElementKind::Quad4Axi, &xa).expect("geometry");
    let mat = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.499, 1.0));
    let u: Vec<f64> = (0..8).map(|i| 0.02 * ((i as f64) * 1.3).cos()).collect();
    let hist = zero_history(4);
    let mut hn = hist.clone();
    let mut k = vec![0.0; 64];
    let mut f0 = vec![0.0; 8];
    solid_element(
        &g,
        &u,
        &mat,
        Formulation::FBar,
        &hist,
        SolidOut {
            hist_new: &mut hn,
            fe: &mut f0,
            ke: Some(&mut k),
            stress: None,
        },
        &mut SolidScratch::default(),
    )
    .expect("element");
    let mut f = |uu: &[f64], out: &mut [f64]| {
        let mut hh = hist.clone();
        solid_element(
            &g,
            uu,
            &mat,
            Formulation::FBar,
            &hist,
            SolidOut {
                hist_new: &mut hh,
                fe: out,
                ke: None,
                stress: None,
            },
            &mut SolidScratch::default(),
        )
        .expect("element");
    };
    fd_max_rel(&k, 8, &mut f, &u, 1e-7)
}

/// The layered orthotropic membrane of the membrane tangent checks (cords at 0° and 70°).
fn tangent_membrane_material() -> LayeredMembrane {
    LayeredMembrane {
        parent_young: 14e6,
        parent_poisson: 0.3,
        thickness: 0.015,
        density: 1000.0,
        layers: vec![
            MembraneLayer {
                angle: 0.0,
                e1: 20.2e6,
                e2: 300.0,
                g12: 100.0,
                thickness: 0.015,
            },
            MembraneLayer {
                angle: 70f64.to_radians(),
                e1: 10.7e9,
                e2: 300.0,
                g12: 100.0,
                thickness: 0.015,
            },
        ],
    }
}

/// The 3D membrane Quad4 tangent (a warped element).
fn tangent_membrane_quad(mem: &LayeredMembrane) -> f64 {
    let xm = vec![[0.0, 0.0, 0.0], [1.0, 0.1, 0.05], [1.1, 0.9, 0.1], [-0.1, 1.0, -0.05]];
    let g = MembraneGeom::new(ElementKind::Membrane4, &xm, [1.0, 0.0, 0.0]).expect("geometry");
    let u: Vec<f64> = (0..12).map(|i| 0.01 * ((i as f64) * 0.7).sin()).collect();
    let mut k = vec![0.0; 144];
    let mut f0 = vec![0.0; 12];
    membrane_element(&g, &xm, &u, mem, &mut f0, Some(&mut k), None).expect("element");
    let mut f = |uu: &[f64], out: &mut [f64]| {
        membrane_element(&g, &xm, uu, mem, out, None, None).expect("element");
    };
    fd_max_rel(&k, 12, &mut f, &u, 1e-8)
}

/// The axisymmetric membrane tangent.
fn tangent_membrane_axisymmetric(mem: &LayeredMembrane) -> f64 {
    let xm = vec![[0.4, 0.1, 0.0], [0.6, 0.3, 0.0]];
    let g = MembraneGeom::new(ElementKind::MembraneAxi2, &xm, [0.0; 3]).expect("geometry");
    let u = vec![0.01, -0.004, 0.012, 0.003];
    let mut k = vec![0.0; 16];
    let mut f0 = vec![0.0; 4];
    membrane_element(&g, &xm, &u, mem, &mut f0, Some(&mut k), None).expect("element");
    let mut f = |uu: &[f64], out: &mut [f64]| {
        membrane_element(&g, &xm, uu, mem, out, None, None).expect("element");
    };
    fd_max_rel(&k, 4, &mut f, &u, 1e-8)
}

/// The follower pressure's load stiffness on a warped 3D quad face.
fn tangent_pressure_face() -> f64 {
    let x0 = [[0.0, 0.0, 0.0], [1.0, 0.1, 0.2], [1.1, 0.9, 0.1], [-0.1, 1.0, -0.1]];
    let u: Vec<f64> = vec![0.0; 12];
    let mut k = vec![0.0; 144];
    let mut f0 = vec![0.0; 12];
    pressure_face(&x0, false, 2.0e5, &mut f0, Some(&mut k));
    let mut f = |uu: &[f64], out: &mut [f64]| {
        let mut xx = x0;
        for a in 0..4 {
            for c in 0..3 {
                xx[a][c] += uu[3 * a + c];
            }
        }
        pressure_face(&xx, false, 2.0e5, out, None);
    };
    fd_max_rel(&k, 12, &mut f, &u, 1e-7)
}

/// The follower pressure's load stiffness on an axisymmetric edge.
fn tangent_pressure_edge() -> f64 {
    let xa = [[0.4, 0.1, 0.0], [0.7, 0.3, 0.0]];
    let mut k = vec![0.0; 16];
    let mut f0 = vec![0.0; 4];
    pressure_face(&xa, true, 2.0e5, &mut f0, Some(&mut k));
    let mut f = |uu: &[f64], out: &mut [f64]| {
        let mut xx = xa;
        for a in 0..2 {
            for c in 0..2 {
                xx[a][c] += uu[2 * a + c];
            }
        }
        pressure_face(&xx, true, 2.0e5, out, None);
    };
    fd_max_rel(&k, 4, &mut f, &[0.0; 4], 1e-7)
}

/// The node-to-rigid-surface contact tangents, per case its label and error.
fn tangent_rigid_contact() -> Vec<(&'static str, f64)> {
    let mut out = Vec::new();
    // penalty contact: (a) a drum without friction (curved: exercises ∂²g), (b) an inclined
    // moving plane with sticking friction (the stick tangent ε_T A P is exact on a plane;
    // on curved surfaces the ∂P/∂x term is omitted to keep K symmetric)
    let cases: [(&str, RigidSurface, ContactLaw, [f64; 3]); 2] = [
        (
            "contact node-to-drum (cylinder), normal penalty",
            RigidSurface::Cylinder {
                center: [0.0, 0.0, -1.7],
                axis: [0.0, 1.0, 0.0],
                radius: 1.7,
                velocity: [0.0; 3],
                omega: 0.0,
                outside: true,
            },
            ContactLaw {
                penalty_normal: 1e9,
                penalty_tangent: 0.0,
                friction: 0.0,
            },
            [0.0002, 0.0001, -0.003],
        ),
        (
            "contact node-to-plane (moving, inclined), penalty + sticking friction",
            RigidSurface::Plane {
                point: [0.0, 0.0, 0.02],
                normal: [0.1, -0.2, 1.0],
                velocity: [0.001, 0.0, 0.0],
            },
            ContactLaw {
                penalty_normal: 1e9,
                penalty_tangent: 1e8,
                friction: 0.8,
            },
            [0.0002, 0.0001, -0.0003],
        ),
    ];
    for (label, surf, law, u0) in cases {
        let xo = Vector3::new(0.1, 0.0, 0.0);
        let eval = |uu: &[f64], st: &mut SlaveState| {
            let x = Vector3::new(0.1 + uu[0], uu[1], uu[2]);
            node_rigid(
                &surf,
                &law,
                0.01,
                NodeMotion {
                    x: &x,
                    x_old: &xo,
                    t: 1.0,
                    t_old: 0.0,
                },
                st,
            )
        };
        let mut st = SlaveState::default();
        let mut e = f64::NAN;
        if let Some(c) = eval(&u0, &mut st) {
            let mut k = vec![0.0; 9];
            for i in 0..3 {
                for j in 0..3 {
                    k[i * 3 + j] = c.k[(i, j)];
                }
            }
            let mut f = |uu: &[f64], out: &mut [f64]| {
                let mut s = SlaveState::default();
                if let Some(c) = eval(uu, &mut s) {
                    out.copy_from_slice(c.f.as_slice());
                }
            };
            e = fd_max_rel(&k, 3, &mut f, &u0, 1e-9);
            if law.friction > 0.0 && st.sliding {
                e = f64::NAN; // must exercise the stick branch
            }
        }
        out.push((label, e));
    }
    out
}

/// The node-to-segment contact tangent (a deformable triangle as master).
fn tangent_segment_contact() -> f64 {
    let law = ContactLaw {
        penalty_normal: 1e9,
        penalty_tangent: 0.0,
        friction: 0.0,
    };
    let p0: Vec<Vector3<f64>> = vec![
        Vector3::new(0.3, 0.2, -0.002),
        Vector3::new(0.0, 0.0, 0.001),
        Vector3::new(1.0, 0.1, 0.0),
        Vector3::new(0.1, 0.9, 0.003),
    ];
    let eval = |uu: &[f64]| {
        let p: Vec<Vector3<f64>> = (0..4)
            .map(|a| p0[a] + Vector3::new(uu[3 * a], uu[3 * a + 1], uu[3 * a + 2]))
            .collect();
        let pos = |n: usize| p[n];
        let mut st = SlaveState::default();
        node_segment(
            SegmentPoint {
                slave: 0,
                tri: [1, 2, 3],
                bary: [0.4, 0.3, 0.3],
            },
            &law,
            0.01,
            &pos,
            &pos,
            &mut st,
        )
        .expect("contact")
    };
    let u0 = vec![0.0; 12];
    let c = eval(&u0);
    let mut f = |uu: &[f64], out: &mut [f64]| {
        out.copy_from_slice(&eval(uu).f);
    };
    fd_max_rel(&c.k, 12, &mut f, &u0, 1e-8)
}

// ---------------------------------------------------------------- 3. cantilever

fn cantilever_tip(nx: usize, ny: usize, nz: usize) -> Result<(f64, f64)> {
    let (l, b, h, e, nu) = (10.0, 1.0, 1.0, 1e7, 0.3);
    let mesh = Mesh::hex_grid(
        &linspace(0.0, l, nx),
        &linspace(0.0, b, ny),
        &linspace(0.0, h, nz),
        "beam",
    );
    let mut model = Model::new(mesh);
    model.add_section(Section::solid("beam", le(e, nu, 1.0)));
    model.fix("xmin", &[0, 1, 2])?;
    let i = b * h * h * h / 12.0;
    let p = 1e-4 * l * 3.0 * e * i / (l * l * l); // tip deflection ≈ L/10⁴: linear regime
    model.nodal_force_total("xmax", [0.0, 0.0, -p], Amplitude::ramp())?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 1)
        },
        |_| Ok(()),
    )?;
    let tip = sim.model.mesh.node_set("xmax")?.to_vec();
    let w = tip.iter().map(|&n| sim.displacement(n)[2]).sum::<f64>() / tip.len() as f64;
    let g = e / (2.0 * (1.0 + nu));
    let kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu);
    let reference = p * l * l * l / (3.0 * e * i) + p * l / (kappa * g * b * h);
    Ok((-w, reference))
}

/// Cantilever tip deflection vs Timoshenko beam theory under mesh refinement.
pub fn cantilever() -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let meshes = [(10, 1, 1), (20, 2, 2), (40, 4, 4), (80, 4, 6)];
    let mut errs = Vec::new();
    for (k, &(nx, ny, nz)) in meshes.iter().enumerate() {
        let (w, r) = cantilever_tip(nx, ny, nz)?;
        let fine = k == meshes.len() - 1;
        let row = Row::rel(
            "3 cantilever",
            &format!("tip deflection [m], hex8 {nx}x{ny}x{nz}"),
            w,
            r,
            if fine { Some(0.02) } else { None },
        );
        errs.push(row.error);
        rows.push(row);
    }
    let monotone = errs.windows(2).all(|w| w[1] < w[0]);
    rows.push(Row::abs(
        "3 cantilever",
        "error decreases at every refinement (0 = yes)",
        if monotone { 0.0 } else { 1.0 },
        Some(0.0),
    ));
    Ok(rows)
}

// ---------------------------------------------------------------- 4. thick cylinder

fn lame_ur(r: f64, a: f64, b: f64, p: f64, e: f64, nu: f64) -> f64 {
    (1.0 + nu) * p * a * a / (e * (b * b - a * a)) * ((1.0 - 2.0 * nu) * r + b * b / r)
}

/// Thick-walled cylinder, plane strain, ν = 0.499: inner radial displacement vs Lamé.
pub fn thick_cylinder() -> Result<Vec<Row>> {
    let (a, b, e, nu, p) = (1.0, 2.0, 1e7, 0.499, 1e4);
    let reference = lame_ur(a, a, b, p, e, nu);
    let mut rows = Vec::new();
    let axi = |mat: SolidMaterial, form: Formulation| -> Result<f64> {
        let mesh = Mesh::axi_grid(&linspace(a, b, 16), &linspace(0.0, 0.25, 2), "cyl");
        let mut model = Model::new(mesh);
        model.add_section(Section::solid("cyl", mat).with_formulation(form));
        model.fix("zmin", &[1])?;
        model.fix("zmax", &[1])?;
        model.pressure("rmin", p, Amplitude::ramp())?;
        let mut sim = Simulation::new(model, SolverOptions::default())?;
        sim.solve_static(&StaticStep::increments(1.0, 2), |_| Ok(()))?;
        let n = sim.model.mesh.node_set("rmin")?[0];
        Ok(sim.displacement(n)[0])
    };
    rows.push(Row::rel(
        "4 thick cylinder",
        "u_r(a), axisymmetric quad4 F-bar, linear elastic",
        axi(le(e, nu, 1.0), Formulation::FBar)?,
        reference,
        Some(0.03),
    ));
    let mu = e / (2.0 * (1.0 + nu));
    let mr = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.25 * mu, 0.25 * mu, nu, 1.0));
    rows.push(Row::rel(
        "4 thick cylinder",
        "u_r(a), axisymmetric quad4 F-bar, Mooney-Rivlin",
        axi(mr, Formulation::FBar)?,
        reference,
        Some(0.03),
    ));
    rows.push(Row::rel(
        "4 thick cylinder",
        "u_r(a), axisymmetric standard (locks; informative)",
        axi(le(e, nu, 1.0), Formulation::Standard)?,
        reference,
        None,
    ));
    // 3D quarter ring
    let hexu = |form: Formulation| -> Result<f64> {
        let mut mesh = Mesh::hex_grid(
            &linspace(a, b, 12),
            &linspace(0.0, PI / 2.0, 16),
            &linspace(0.0, 0.2, 1),
            "ring",
        );
        mesh.map_nodes(|x| [x[0] * x[1].cos(), x[0] * x[1].sin(), x[2]]);
        let mut model = Model::new(mesh);
        model.add_section(Section::solid("ring", le(e, nu, 1.0)).with_formulation(form));
        model.fix("ymin", &[1])?;
        model.fix("ymax", &[0])?;
        model.fix("zmin", &[2])?;
        model.fix("zmax", &[2])?;
        model.pressure("xmin", p, Amplitude::ramp())?;
        let mut sim = Simulation::new(model, SolverOptions::default())?;
        sim.solve_static(&StaticStep::increments(1.0, 2), |_| Ok(()))?;
        let inner = sim.model.mesh.node_set("xmin")?.to_vec();
        let mut s = 0.0;
        for &n in &inner {
            let x = sim.model.mesh.nodes[n];
            let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
            let u = sim.displacement(n);
            s += (u[0] * x[0] + u[1] * x[1]) / r;
        }
        Ok(s / inner.len() as f64)
    };
    rows.push(Row::rel(
        "4 thick cylinder",
        "u_r(a), hex8 F-bar quarter ring, linear elastic",
        hexu(Formulation::FBar)?,
        reference,
        Some(0.03),
    ));
    Ok(rows)
}

// ---------------------------------------------------------------- 5. inflated cylinder

/// Inflated cord-reinforced cylinder (membranes, follower pressure): hoop stress vs p·r/t and
/// radial growth vs the exact membrane solution of the layered material.
pub fn inflated_cylinder() -> Result<Vec<Row>> {
    let (r0, len, p) = (0.5, 0.5, 586_054.0); // 85 psi
    // thesis Table 2.3 part 12: parent E 14 MPa, layer 1 (0°) 15.5 MPa, layer 2 (90°) 10550 MPa, t = 15 mm
    let mat = LayeredMembrane {
        parent_young: 14e6,
        parent_poisson: 0.3,
        thickness: 0.015,
        density: 1065.0,
        layers: vec![
            MembraneLayer {
                angle: 0.0,
                e1: 15.5e6,
                e2: 300.0,
                g12: 100.0,
                thickness: 0.015,
            },
            MembraneLayer {
                angle: PI / 2.0,
                e1: 10.55e9,
                e2: 300.0,
                g12: 100.0,
                thickness: 0.015,
            },
        ],
    };
    let t = mat.thickness;
    let mesh = Mesh::membrane_grid(&linspace(0.0, PI / 2.0, 24), &linspace(0.0, len, 6), "cyl", |u, v| {
        [r0 * u.cos(), r0 * u.sin(), v]
    });
    let mut model = Model::new(mesh);
    model.add_section(Section::membrane("cyl", mat.clone(), [0.0, 0.0, 1.0]));
    model.fix("umin", &[1])?;
    model.fix("umax", &[0])?;
    model.fix("vmin", &[2])?;
    // the grid normal points outwards: a negative pressure pushes outwards (inflation)
    model.pressure("cyl", -p, Amplitude::ramp())?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(&StaticStep::increments(1.0, 4), |_| Ok(()))?;
    // element in the middle
    let stresses = sim.element_stress(0);
    let nu_el = 24;
    let e = 2 * nu_el + nu_el / 2;
    let el = sim.model.mesh.blocks[0].element(e).to_vec();
    let mut c = [0.0; 3];
    let mut rdef = 0.0;
    for &n in &el {
        let x = sim.position(n);
        rdef += (x[0] * x[0] + x[1] * x[1]).sqrt() / 4.0;
        for k in 0..3 {
            c[k] += x[k] / 4.0;
        }
    }
    let th = c[1].atan2(c[0]);
    let eth = Vector3::new(-th.sin(), th.cos(), 0.0);
    let nres = voigt_to_sym(&stresses[e].0);
    let hoop = eth.dot(&(nres * eth)) / t;
    let mut rows = rows_push_inflated(hoop, p * rdef / t, &sim, &mat, r0, p)?;
    // the same cylinder with axisymmetric 2-node membranes (the tire's inflation model)
    let mut mesh = Mesh::new(Dim::Axisymmetric);
    let nz = 8;
    for k in 0..=nz {
        mesh.nodes.push([r0, len * k as f64 / nz as f64, 0.0]);
    }
    let mut blk = crate::mesh::Block::new("axi", ElementKind::MembraneAxi2);
    let mut faces = Vec::new();
    for k in 0..nz {
        blk.push(&[k, k + 1]);
        faces.push(vec![k, k + 1]);
    }
    mesh.blocks.push(blk);
    mesh.surfaces.insert("axi".into(), faces);
    mesh.node_sets.insert("bottom".into(), vec![0]);
    let mut model = Model::new(mesh);
    // the membrane reference direction is the meridian (z): layer 2 at 90° is the hoop cord
    model.add_section(Section::membrane("axi", mat.clone(), [0.0; 3]));
    model.fix("bottom", &[1])?;
    model.pressure("axi", -p, Amplitude::ramp())?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(&StaticStep::increments(1.0, 4), |_| Ok(()))?;
    let s = sim.element_stress(0);
    let r_def = sim.position(nz / 2)[0];
    rows.push(Row::rel(
        "5 inflated cylinder",
        "axisymmetric membrane: hoop stress [Pa] vs p r/t",
        s[nz / 2].0[2] / t,
        p * r_def / t,
        Some(0.02),
    ));
    Ok(rows)
}

fn rows_push_inflated(
    hoop: f64,
    reference: f64,
    sim: &Simulation,
    mat: &LayeredMembrane,
    r0: f64,
    p: f64,
) -> Result<Vec<Row>> {
    let mut rows = vec![Row::rel(
        "5 inflated cylinder",
        "hoop stress [Pa] vs p r/t (cords 0/90°, 85 psi)",
        hoop,
        reference,
        Some(0.02),
    )];
    // exact membrane state: N_zz = 0, N_θθ = p R λ_z (reference direction = axis: index 0 = z)
    let d = mat.resultant_tangent();
    let mut eth: f64 = 0.001;
    for _ in 0..50 {
        let ez = -d[(0, 1)] / d[(0, 0)] * eth;
        let lz = (1.0 + 2.0 * ez).sqrt();
        let deff = d[(1, 1)] - d[(0, 1)] * d[(0, 1)] / d[(0, 0)];
        eth = p * r0 * lz / deff;
    }
    let r_exact = r0 * (1.0 + 2.0 * eth).sqrt();
    let mid: Vec<usize> = sim.model.mesh.select_nodes(|x| (x[2] - 0.25).abs() < 1e-9);
    let rfe = mid
        .iter()
        .map(|&n| {
            let x = sim.position(n);
            (x[0] * x[0] + x[1] * x[1]).sqrt()
        })
        .sum::<f64>()
        / mid.len() as f64;
    rows.push(Row::rel(
        "5 inflated cylinder",
        "radial growth r - R [m] vs layered membrane theory",
        rfe - r0,
        r_exact - r0,
        Some(0.02),
    ));
    Ok(rows)
}

// ---------------------------------------------------------------- 6. Hertz

/// Hertz contact of a cylinder on a rigid plane (plane strain): half-width and peak pressure.
pub fn hertz() -> Result<Vec<Row>> {
    let (r, e, nu, thick) = (1.0, 1e7, 0.3, 0.05);
    let th = graded(-PI / 2.0, 0.0, 60, 1.06);
    let mut rs = graded(r, 0.25 * r, 28, 1.12);
    rs.reverse();
    let mut mesh = Mesh::hex_grid(&rs, &th, &[0.0, thick], "disc");
    mesh.map_nodes(|x| [x[0] * x[1].cos(), x[0] * x[1].sin(), x[2]]);
    let mut model = Model::new(mesh.clone());
    model.add_section(Section::solid("disc", le(e, nu, 1.0)));
    model.fix("all", &[2])?; // plane strain
    // symmetry x = 0 (θ = −90°): u_x = 0
    model.fix("ymin", &[0])?;
    // loaded through the flat edge (θ = 0) and the inner arc
    let estar = e / (1.0 - nu * nu);
    let delta = 0.004 * r;
    let mut top: Vec<usize> = mesh.node_set("ymax")?.to_vec();
    top.extend_from_slice(mesh.node_set("xmin")?);
    top.sort_unstable();
    top.dedup();
    top.retain(|n| !mesh.node_set("ymin").unwrap().contains(n));
    model.mesh.node_sets.insert("load".into(), top);
    model.prescribe("load", 1, -delta, Amplitude::ramp())?;
    let law = ContactLaw {
        penalty_normal: 2e3 * e / r,
        penalty_tangent: 0.0,
        friction: 0.0,
    };
    model.contact_rigid(
        "plane",
        "xmax",
        RigidSurface::Plane {
            point: [0.0, -r, 0.0],
            normal: [0.0, 1.0, 0.0],
            velocity: [0.0; 3],
        },
        law,
    )?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-9,
            ..StaticStep::increments(1.0, 5)
        },
        |_| Ok(()),
    )?;
    let c = &sim.model.contacts[0];
    let pr = sim.contact_pressures(0);
    let mut sf = 0.0;
    let mut sfx2 = 0.0;
    let mut p0 = 0.0;
    let mut xs = Vec::new();
    for (k, &n) in c.slave_nodes.iter().enumerate() {
        let f = pr[k] * c.slave_areas[k];
        let x = sim.position(n)[0];
        sf += f;
        sfx2 += f * x * x;
        if sim.model.mesh.nodes[n][0].abs() < 1e-12 {
            p0 = p0_max(p0, pr[k]);
        }
        if pr[k] > 0.0 {
            xs.push(x);
        }
    }
    let pline = 2.0 * sf / thick; // full cylinder, per unit length
    let b_h = (4.0 * pline * r / (PI * estar)).sqrt();
    let p0_h = 2.0 * pline / (PI * b_h);
    let b_fe = 2.0 * (sfx2 / sf).sqrt();
    Ok(vec![
        Row::rel(
            "6 Hertz",
            "contact half-width b [m] (from ∫p x²/∫p)",
            b_fe,
            b_h,
            Some(0.05),
        ),
        Row::rel("6 Hertz", "peak pressure p0 [Pa]", p0, p0_h, Some(0.05)),
        Row::rel(
            "6 Hertz",
            "last node in contact x [m] vs b (informative)",
            xs.iter().fold(0.0f64, |a, &b| a.max(b)),
            b_h,
            None,
        ),
    ])
}

fn p0_max(a: f64, b: f64) -> f64 {
    a.max(b)
}

// ---------------------------------------------------------------- 7. beam modes

/// First three bending frequencies of a clamped–free beam vs Euler–Bernoulli.
pub fn beam_modes() -> Result<Vec<Row>> {
    let (l, h, b, e, rho) = (1.0, 0.025, 0.025, 2.1e11, 7850.0);
    let mesh = Mesh::hex_grid(
        &linspace(0.0, l, 320),
        &linspace(0.0, b, 1),
        &linspace(0.0, h, 8),
        "beam",
    );
    let mut model = Model::new(mesh);
    // ν = 0 and u_y = 0 everywhere: exact 2D beam kinematics, no Poisson coupling
    model.add_section(Section::solid("beam", le(e, 0.0, rho)).with_formulation(Formulation::Standard));
    model.fix("xmin", &[0, 1, 2])?;
    model.fix("all", &[1])?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    let modes = sim.eigen(&EigenOptions {
        n_modes: 6,
        ..Default::default()
    })?;
    let i = b * h * h * h / 12.0;
    let a = b * h;
    let bl = [1.875_104_068_711_961, 4.694_091_132_974_175, 7.854_757_438_237_613];
    let mut rows = Vec::new();
    let mut k = 0;
    for (m, shape) in modes.shapes.iter().enumerate() {
        if k == 3 {
            break;
        }
        let wz: f64 = shape.iter().skip(2).step_by(3).map(|x| x * x).sum();
        let wx: f64 = shape.iter().step_by(3).map(|x| x * x).sum();
        if wz < wx {
            continue; // axial mode
        }
        let f_ref = bl[k] * bl[k] / (2.0 * PI) * (e * i / (rho * a * l.powi(4))).sqrt();
        rows.push(Row::rel(
            "7 beam modes",
            &format!("bending frequency {} [Hz]", k + 1),
            modes.frequency[m],
            f_ref,
            Some(0.02),
        ));
        k += 1;
    }
    Ok(rows)
}

// ---------------------------------------------------------------- 8. free vibration

/// Peaks (parabolic interpolation) of a sampled signal: (time, value).
pub fn peaks(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        if x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0.0 {
            let (y0, y1, y2) = (x[i - 1], x[i], x[i + 1]);
            let h = t[i] - t[i - 1];
            let den = y0 - 2.0 * y1 + y2;
            let s = if den != 0.0 { 0.5 * (y0 - y2) / den } else { 0.0 };
            out.push((t[i] + s * h, y1 - 0.25 * (y0 - y2) * s));
        }
    }
    out
}

/// Damped period and damping ratio (log decrement) from the peaks of a free decay.
pub fn period_and_damping(t: &[f64], x: &[f64]) -> (f64, f64) {
    let pk = peaks(t, x);
    let n = pk.len();
    if n < 2 {
        return (f64::NAN, f64::NAN);
    }
    let td = (pk[n - 1].0 - pk[0].0) / (n - 1) as f64;
    let delta = (pk[0].1 / pk[n - 1].1).ln() / (n - 1) as f64;
    (td, delta / (4.0 * PI * PI + delta * delta).sqrt())
}

/// HHT-α free vibration: damped SDOF (spring + dashpot + point mass) and the first mode of
/// a hex bar with stiffness-proportional (loss-factor) damping.
pub fn free_vibration() -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    {
        let (k, m, xi): (f64, f64, f64) = (1e4, 1.0, 0.05);
        let c = 2.0 * xi * (k * m).sqrt();
        let mut mesh = Mesh::new(Dim::ThreeD);
        mesh.nodes.push([0.0; 3]);
        mesh.node_sets.insert("n".into(), vec![0]);
        let mut model = Model::new(mesh);
        model.springs.push(Spring {
            a: 0,
            b: None,
            stiffness: [k, 0.0, 0.0],
            damping: [c, 0.0, 0.0],
        });
        model.point_masses.push(PointMass { node: 0, mass: m });
        model.fix("n", &[1, 2])?;
        let mut sim = Simulation::new(model, SolverOptions::default())?;
        sim.state.u[0] = 0.01;
        let wn = (k / m).sqrt();
        let td_ref = 2.0 * PI / (wn * (1.0 - xi * xi).sqrt());
        let mut t = vec![0.0];
        let mut x = vec![0.01];
        let step = DynamicStep {
            t_end: 5.0 * td_ref,
            dt: td_ref / 500.0,
            alpha: -0.05,
            ..Default::default()
        };
        sim.solve_dynamic(&step, |s| {
            t.push(s.state.time);
            x.push(s.state.u[0]);
            Ok(())
        })?;
        let (td, xi_fe) = period_and_damping(&t, &x);
        rows.push(Row::rel(
            "8 free vibration",
            "SDOF damped period [s] (HHT α=-0.05, T/500)",
            td,
            td_ref,
            Some(0.02),
        ));
        rows.push(Row::rel(
            "8 free vibration",
            "SDOF damping ratio (log decrement)",
            xi_fe,
            xi,
            Some(0.02),
        ));
    }
    {
        let (l, e, rho): (f64, f64, f64) = (1.0, 2.0e11, 7800.0);
        let mesh = Mesh::hex_grid(
            &linspace(0.0, l, 20),
            &linspace(0.0, 0.05, 1),
            &linspace(0.0, 0.05, 1),
            "bar",
        );
        let c = (e / rho).sqrt();
        let w1 = PI / 2.0 * c / l;
        let xi = 0.02;
        let mut model = Model::new(mesh);
        let mut sec = Section::solid("bar", le(e, 0.0, rho)).with_formulation(Formulation::Standard);
        sec.beta = 2.0 * xi / w1; // ξ₁ = β ω₁ / 2
        model.add_section(sec);
        model.fix("xmin", &[0])?;
        model.fix("all", &[1, 2])?;
        let mut sim = Simulation::new(model, SolverOptions::default())?;
        let modes = sim.eigen(&EigenOptions {
            n_modes: 1,
            ..Default::default()
        })?;
        let tip = sim.model.mesh.node_set("xmax")?[0];
        let s = 1e-4 / modes.shapes[0][tip * 3];
        for (u, m) in sim.state.u.iter_mut().zip(&modes.shapes[0]) {
            *u = s * m;
        }
        let td_ref = 2.0 * PI / (w1 * (1.0 - xi * xi).sqrt());
        let mut t = vec![0.0];
        let mut x = vec![sim.state.u[tip * 3]];
        let step = DynamicStep {
            t_end: 4.0 * td_ref,
            dt: td_ref / 1000.0,
            alpha: -0.05,
            ..Default::default()
        };
        sim.solve_dynamic(&step, |s| {
            t.push(s.state.time);
            x.push(s.state.u[tip * 3]);
            Ok(())
        })?;
        let (td, xi_fe) = period_and_damping(&t, &x);
        rows.push(Row::rel(
            "8 free vibration",
            "hex bar mode 1 damped period [s] vs 4L/c",
            td,
            td_ref,
            Some(0.02),
        ));
        rows.push(Row::rel(
            "8 free vibration",
            "hex bar damping ratio (β = 2ξ/ω₁)",
            xi_fe,
            xi,
            Some(0.02),
        ));
    }
    Ok(rows)
}

// ---------------------------------------------------------------- 9. plasticity

fn one_hex(mat: SolidMaterial) -> Model {
    let l = linspace(0.0, 1.0, 1);
    let mesh = Mesh::hex_grid(&l, &l, &l, "el");
    let mut model = Model::new(mesh);
    model.add_section(Section::solid("el", mat));
    model
}

/// Uniaxial-stress path on one element (compression to `strain`): returns the Kirchhoff
/// stress `τ11 = λ1 P11` at the end (from the reaction on the unit reference face) and the
/// ratio of the lateral to axial logarithmic strain increments in the last increment.
fn uniaxial(mat: SolidMaterial, strain: f64) -> Result<(f64, f64)> {
    let mut model = one_hex(mat);
    model.fix("xmin", &[0])?;
    model.fix("ymin", &[1])?;
    model.fix("zmin", &[2])?;
    model.prescribe("xmax", 0, strain, Amplitude::ramp())?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    let mut hist = Vec::new();
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 20)
        },
        |s| {
            hist.push(s.displacement(7));
            Ok(())
        },
    )?;
    let nodes = sim.model.mesh.node_set("xmax")?.to_vec();
    let p11 = sim.reaction(&nodes, 0);
    let tau11 = (1.0 + strain) * p11;
    let n = hist.len();
    let ln = |u: f64| (1.0 + u).ln();
    let ratio = (ln(hist[n - 1][1]) - ln(hist[n - 2][1])) / (ln(hist[n - 1][0]) - ln(hist[n - 2][0]));
    Ok((tau11, ratio))
}

/// Material-point driver with mixed control: the Voigt strain components with `Some(target)`
/// follow `target · k/steps`, the others have zero stress (Newton on the consistent tangent).
/// Returns the final PK2 stress (Voigt) and the history.
pub fn mixed_point(mat: &SolidMaterial, control: [Option<f64>; 6], steps: usize) -> ([f64; 6], History) {
    let sqrt_spd = |c: &Matrix3<f64>| {
        let eig = c.symmetric_eigen();
        eig.eigenvectors * Matrix3::from_diagonal(&eig.eigenvalues.map(|x| x.sqrt())) * eig.eigenvectors.transpose()
    };
    let to_tensor = |e: &[f64; 6]| voigt_to_sym(&[e[0], e[1], e[2], 0.5 * e[3], 0.5 * e[4], 0.5 * e[5]]);
    let mut e = [0.0; 6];
    let mut hist = [0.0; N_HIST];
    let mut s_out = [0.0; 6];
    for k in 1..=steps {
        let frac = k as f64 / steps as f64;
        for i in 0..6 {
            if let Some(t) = control[i] {
                e[i] = t * frac;
            }
        }
        let mut hn = hist;
        for _ in 0..50 {
            let f = sqrt_spd(&(to_tensor(&e) * 2.0 + Matrix3::identity()));
            let (s, c) = mat.stress(&f, &hist, &mut hn);
            let sv = sym_to_voigt(&s);
            s_out = sv;
            let free: Vec<usize> = (0..6).filter(|&i| control[i].is_none()).collect();
            let r = free.iter().map(|&i| sv[i].abs()).fold(0.0f64, f64::max);
            if r <= 1e-12 * sv.iter().fold(1e-300f64, |m, v| m.max(v.abs())) || free.is_empty() {
                break;
            }
            let n = free.len();
            let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut b = nalgebra::DVector::<f64>::zeros(n);
            for (p, &i) in free.iter().enumerate() {
                b[p] = -sv[i];
                for (q, &j) in free.iter().enumerate() {
                    a[(p, q)] = c[(i, j)];
                }
            }
            let Some(x) = a.lu().solve(&b) else { break };
            for (p, &i) in free.iter().enumerate() {
                e[i] += x[p];
            }
        }
        hist = hn;
    }
    (s_out, hist)
}

/// Simple shear at a material point (engineering shear γ, all other stresses zero).
fn shear(mat: SolidMaterial, gamma: f64) -> Result<f64> {
    let (s, _) = mixed_point(&mat, [None, None, None, Some(gamma), None, None], 40);
    Ok(s[3])
}

/// J2 and Drucker–Prager stress paths vs closed form: single-element uniaxial compression
/// to large strain (Hencky formulation: Kirchhoff stress = yield value, isochoric plastic
/// flow), and the return mapping itself at a material point under mixed control (pure shear)
/// and hydrostatic tension (Drucker–Prager apex).
pub fn plasticity_paths() -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    let (e, nu, sy) = (22e6, 0.25, 16e3);
    let j2 = |strain| {
        SolidMaterial::J2Plastic(J2Plastic {
            young: e,
            poisson: nu,
            yield_stress: sy,
            hardening: 0.0,
            density: 1.0,
            strain,
        })
    };
    let (tau, ratio) = uniaxial(j2(StrainMeasure::Logarithmic), -0.2)?;
    rows.push(Row::rel(
        "9 plasticity",
        "J2, one hex, 20% uniaxial compression: |τ11| vs σy",
        tau.abs(),
        sy,
        Some(1e-6),
    ));
    rows.push(Row::rel(
        "9 plasticity",
        "J2 plastic flow: lateral/axial log-strain increment vs -0.5",
        ratio,
        -0.5,
        Some(1e-6),
    ));
    let tau = shear(j2(StrainMeasure::GreenLagrange), 6.0 * sy / e)?;
    rows.push(Row::rel(
        "9 plasticity",
        "J2 return mapping, pure shear (material point) τ vs σy/√3",
        tau,
        sy / 3f64.sqrt(),
        Some(1e-6),
    ));
    let (c, phi) = (5e3, 30f64.to_radians());
    let dpm = |strain| DruckerPrager {
        young: e,
        poisson: nu,
        cohesion: c,
        friction_angle: phi,
        dilatancy_angle: phi,
        dilation_limit: f64::INFINITY,
        matching: DpMatch::PlaneStrain,
        density: 1.0,
        strain,
    };
    let (eta, xi) = dpm(StrainMeasure::Logarithmic).eta_xi();
    let sc = xi * c / (1.0 / 3f64.sqrt() - eta / 3.0);
    let (tau, _) = uniaxial(SolidMaterial::DruckerPrager(dpm(StrainMeasure::Logarithmic)), -0.05)?;
    rows.push(Row::rel(
        "9 plasticity",
        "Drucker-Prager, one hex, 5% uniaxial compression: |τ11| vs strength",
        tau.abs(),
        sc,
        Some(1e-6),
    ));
    // plastic flow along the potential √J2 + η̄ p: under uniaxial compression at constant
    // stress the strain increments are plastic, Δε ∝ n/√2 + η̄/3 I with n = (−2, 1, 1)/√6,
    // lateral/axial = (1/(2√3) + η̄/3) / (−1/√3 + η̄/3): −0.5 at ψ = 0 (isochoric)
    for psi in [phi, 0.0] {
        let m = DruckerPrager {
            dilatancy_angle: psi,
            ..dpm(StrainMeasure::Logarithmic)
        };
        let ef = m.eta_flow();
        let expect = (0.5 / 3f64.sqrt() + ef / 3.0) / (-1.0 / 3f64.sqrt() + ef / 3.0);
        let (tau, ratio) = uniaxial(SolidMaterial::DruckerPrager(m), -0.05)?;
        rows.push(Row::rel(
            "9 plasticity",
            &format!(
                "Drucker-Prager ψ = {:.0}°, 5% uniaxial compression: lateral/axial log-strain increment",
                psi.to_degrees()
            ),
            ratio,
            expect,
            Some(1e-6),
        ));
        if psi == 0.0 {
            rows.push(Row::rel(
                "9 plasticity",
                "Drucker-Prager ψ = 0°, 5% uniaxial compression: |τ11| vs strength (as ψ = φ)",
                tau.abs(),
                sc,
                Some(1e-6),
            ));
        }
    }
    let tau = shear(
        SolidMaterial::DruckerPrager(dpm(StrainMeasure::GreenLagrange)),
        6.0 * xi * c / e,
    )?;
    rows.push(Row::rel(
        "9 plasticity",
        "Drucker-Prager return mapping, pure shear τ vs ξc",
        tau,
        xi * c,
        Some(1e-6),
    ));
    let f = Matrix3::identity() * 1.01;
    let mut h = [0.0; N_HIST];
    let (s, _) = SolidMaterial::DruckerPrager(dpm(StrainMeasure::Logarithmic)).stress(&f, &[0.0; N_HIST], &mut h);
    let kirchhoff = f * s * f.transpose();
    rows.push(Row::rel(
        "9 plasticity",
        "Drucker-Prager apex (hydrostatic tension) τ_m vs ξc/η",
        kirchhoff.trace() / 3.0,
        xi * c / eta,
        Some(1e-9),
    ));
    Ok(rows)
}

/// Load–settlement of a smooth rigid strip footing (half model, plane strain) on a weightless
/// J2 soil with σy = √3 c: returns the footing pressures q/c at each increment.
/// `nf` elements under the half footing, `e_over_c` stiffness ratio, `settle` / B.
pub fn strip_footing_curve(
    nf: usize,
    e_over_c: f64,
    settle: f64,
    increments: usize,
    strain: StrainMeasure,
) -> Result<Vec<f64>> {
    let (bw, c, nu) = (1.0, 10e3, 0.3);
    let e = e_over_c * c;
    let half = 0.5 * bw;
    let h0 = half / nf as f64;
    let mut xs = linspace(0.0, half, nf);
    let nr = ((1.0 + (4.5 * bw / h0) * 0.18).ln() / 1.18f64.ln()).ceil() as usize;
    let xr = graded(half, 5.0 * bw, nr, 1.18);
    xs.extend_from_slice(&xr[1..]);
    let ny = ((1.0 + (4.0 * bw / h0) * 0.15).ln() / 1.15f64.ln()).ceil() as usize;
    let mut ys = graded(0.0, -4.0 * bw, ny, 1.15);
    ys.reverse();
    let mesh = Mesh::hex_grid(&xs, &ys, &[0.0, 0.1], "soil");
    let mut model = Model::new(mesh.clone());
    let mat = SolidMaterial::J2Plastic(J2Plastic {
        young: e,
        poisson: nu,
        yield_stress: 3f64.sqrt() * c,
        hardening: 0.0,
        density: 0.0,
        strain,
    });
    model.add_section(Section::solid("soil", mat));
    model.fix("all", &[2])?;
    model.fix("xmin", &[0])?;
    model.fix("xmax", &[0])?;
    model.fix("ymin", &[0, 1])?;
    let foot: Vec<usize> = mesh.select_nodes(|x| x[1] == 0.0 && x[0] <= half + 1e-9);
    model.mesh.node_sets.insert("footing".into(), foot.clone());
    model.prescribe("footing", 1, -settle * bw, Amplitude::ramp())?;
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    let mut loads = Vec::new();
    let dt = 1.0 / increments as f64;
    sim.solve_static(
        &StaticStep {
            t_end: 1.0,
            dt,
            dt_min: 1e-4 * dt,
            dt_max: dt,
            max_iterations: 30,
            tolerance: 1e-7,
            line_search: true,
        },
        |s| {
            loads.push(-s.reaction(&foot, 1) / 0.1 / half / c);
            Ok(())
        },
    )?;
    Ok(loads)
}

/// Strip footing on a weightless cohesive soil (plane strain, J2 with σy = √3 c, smooth
/// rigid footing by prescribed settlement): collapse pressure vs Prandtl (2 + π) c.
/// Prandtl's value is a small-deformation (rigid–plastic) limit load, so the case runs with
/// E/c = 10⁶ and a settlement of 3·10⁻⁴ B: the collapse is reached with negligible geometry
/// change (at E/c = 10³ and 8 % B settlement the large local strains at the footing edge are
/// outside the moderate-strain range of the Green–Lagrange plasticity, see ENGINE.md).
pub fn strip_footing() -> Result<Vec<Row>> {
    let loads = strip_footing_curve(10, 1e6, 3e-4, 20, StrainMeasure::Logarithmic)?;
    let qmax = loads.iter().fold(0.0f64, |a, &b| a.max(b));
    let n = loads.len();
    let plateau = (loads[n - 1] - loads[n - 2]).abs() / loads[n - 1];
    Ok(vec![
        Row::rel(
            "9 strip footing",
            "collapse pressure q_u / c vs Prandtl 2+π",
            qmax,
            2.0 + PI,
            Some(0.10),
        ),
        Row::abs(
            "9 strip footing",
            "plateau: relative load change over the last increment",
            plateau,
            Some(0.01),
        ),
    ])
}

// ---------------------------------------------------------------- 10. friction block

/// Block on a rigid plane with Coulomb friction: sticks below μN, slides above.
pub fn friction_block() -> Result<Vec<Row>> {
    // a flat block (0.1 × 0.1 × 0.02 m, 1 kg) so that the overturning moment of the
    // tangential load keeps every contact node pressed
    let (s, hgt, e, rho, mu) = (0.1, 0.02, 1e9, 5000.0, 0.5);
    let area = s * s;
    let normal = 1000.0;
    let et = 1e8;
    let build = |f_t: f64, f_amp: Amplitude| -> Result<Simulation> {
        let mut mesh = Mesh::hex_grid(
            &linspace(0.0, s, 2),
            &linspace(0.0, s, 2),
            &linspace(0.0, hgt, 1),
            "block",
        );
        mesh.map_nodes(|x| [x[0], x[1], x[2] - 1e-7]);
        let mut model = Model::new(mesh);
        model.add_section(Section::solid("block", le(e, 0.3, rho)));
        model.pressure("zmax", normal / area, Amplitude::Ramp { t0: 0.0, t1: 0.5 })?;
        model.nodal_force_total("zmax", [f_t, 0.0, 0.0], f_amp)?;
        let law = ContactLaw {
            penalty_normal: 1e12,
            penalty_tangent: et,
            friction: mu,
        };
        model.contact_rigid(
            "floor",
            "zmin",
            RigidSurface::Plane {
                point: [0.0; 3],
                normal: [0.0, 0.0, 1.0],
                velocity: [0.0; 3],
            },
            law,
        )?;
        Simulation::new(model, SolverOptions::default())
    };
    let mut rows = Vec::new();
    // stick: F = 0.5 μN, static
    let f_stick = 0.5 * mu * normal;
    let mut sim = build(f_stick, Amplitude::Ramp { t0: 0.5, t1: 1.0 })?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 4)
        },
        |_| Ok(()),
    )?;
    let bottom = sim.model.mesh.node_set("zmin")?.to_vec();
    let slip = bottom.iter().map(|&n| sim.displacement(n)[0]).sum::<f64>() / bottom.len() as f64;
    rows.push(Row::rel(
        "10 friction block",
        "F = 0.5 μN: tangential slip vs elastic-stick F/(ε_T A)",
        slip,
        f_stick / (et * area),
        Some(0.02),
    ));
    let sliding = sim.contact_sliding(0).iter().filter(|&&b| b).count();
    rows.push(Row::abs(
        "10 friction block",
        "F = 0.5 μN: number of sliding contact nodes",
        sliding as f64,
        Some(0.0),
    ));
    let ft = sim.contact_force(0);
    // the follower top pressure tilts with the block's ~1e-5 rad rotation: 1e-4 tolerance
    rows.push(Row::rel(
        "10 friction block",
        "F = 0.5 μN: friction force [N] vs applied",
        -ft[0],
        f_stick,
        Some(1e-4),
    ));
    // slide: F = 1.5 μN, dynamic after the normal load is on
    let f_slide = 1.5 * mu * normal;
    let mut sim = build(
        f_slide,
        Amplitude::Table(vec![(0.0, 0.0), (0.5, 0.0), (0.5 + 1e-9, 1.0)]),
    )?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(0.5, 2)
        },
        |_| Ok(()),
    )?;
    let m = rho * s * s * hgt;
    let a_ref = (f_slide - mu * normal) / m;
    let mut rec = Vec::new();
    let step = DynamicStep {
        t_end: 0.58,
        dt: 2e-4,
        alpha: -0.1,
        ..Default::default()
    };
    let centre = |s: &Simulation| {
        let n = s.model.mesh.n_nodes();
        (0..n).map(|i| s.displacement(i)[0]).sum::<f64>() / n as f64
    };
    sim.solve_dynamic(&step, |s| {
        rec.push((s.state.time, centre(s)));
        Ok(())
    })?;
    // fit x = x0 + v0 t + a t²/2 on the second half of the window
    let pts: Vec<(f64, f64)> = rec.iter().filter(|(t, _)| *t >= 0.54).copied().collect();
    let a_fe = quad_fit_accel(&pts);
    rows.push(Row::rel(
        "10 friction block",
        "F = 1.5 μN: sliding acceleration [m/s²] vs (F - μN)/m",
        a_fe,
        a_ref,
        Some(0.02),
    ));
    Ok(rows)
}

/// Least-squares `x = c0 + c1 t + c2 t²`; returns `2 c2`.
fn quad_fit_accel(p: &[(f64, f64)]) -> f64 {
    let t0 = p[0].0;
    let mut a = nalgebra::Matrix3::<f64>::zeros();
    let mut b = nalgebra::Vector3::<f64>::zeros();
    for &(t, x) in p {
        let tt = t - t0;
        let phi = [1.0, tt, tt * tt];
        for i in 0..3 {
            for j in 0..3 {
                a[(i, j)] += phi[i] * phi[j];
            }
            b[i] += phi[i] * x;
        }
    }
    let c = a.lu().solve(&b).unwrap_or_default();
    2.0 * c[2]
}

// ---------------------------------------------------------------- extra: node-to-segment

/// Two stacked elastic blocks with non-matching meshes (6×6 slave on 4×4 master) in
/// frictionless node-to-segment contact under a uniform pressure: the exact solution is a
/// uniform uniaxial stress, so the top settles by `2 p h / E + p / ε_N` and the surfaces
/// transmit `p A`.
pub fn segment_contact() -> Result<Vec<Row>> {
    let (h, e, p) = (0.5, 1e7, 1e4);
    let eps = 10.0 * e / 0.25; // ten times the master element stiffness E/h_el
    let mut mesh = Mesh::hex_grid(
        &linspace(0.0, 1.0, 4),
        &linspace(0.0, 1.0, 4),
        &linspace(0.0, h, 2),
        "soil",
    );
    let mut upper = Mesh::hex_grid(
        &linspace(0.0, 1.0, 6),
        &linspace(0.0, 1.0, 6),
        &linspace(h, 2.0 * h, 2),
        "block",
    );
    upper.node_sets = upper
        .node_sets
        .into_iter()
        .map(|(k, v)| (format!("b_{k}"), v))
        .collect();
    upper.surfaces = upper.surfaces.into_iter().map(|(k, v)| (format!("b_{k}"), v)).collect();
    mesh.append(&upper)?;
    let mut model = Model::new(mesh);
    let mat = le(e, 0.3, 1.0);
    model.add_section(Section::solid("soil", mat.clone()));
    model.add_section(Section::solid("block", mat));
    model.fix("zmin", &[2])?;
    model.fix("xmin", &[0])?;
    model.fix("ymin", &[1])?;
    model.fix("b_xmin", &[0])?;
    model.fix("b_ymin", &[1])?;
    model.pressure("b_zmax", p, Amplitude::ramp())?;
    let law = ContactLaw {
        penalty_normal: eps,
        penalty_tangent: 0.0,
        friction: 0.0,
    };
    model.contact_deformable("stack", "b_zmin", "zmax", law, 0.05)?;
    // the upper block rests on the penalty springs only: start with a tiny overlap
    let slaves: Vec<usize> = model.mesh.surface_nodes("b_zmin")?;
    for &n in &slaves {
        model.mesh.nodes[n][2] -= 1e-9;
    }
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 2)
        },
        |_| Ok(()),
    )?;
    let top = sim.model.mesh.node_set("b_zmax")?.to_vec();
    let w = top.iter().map(|&n| sim.displacement(n)[2]).sum::<f64>() / top.len() as f64;
    let w_ref = -(2.0 * p * h / e + p / eps) - 1e-9;
    let pr = sim.contact_pressures(0);
    let force = sim.contact_force(0)[2];
    let dev = pr.iter().map(|&q| ((q - p) / p).abs()).fold(0.0f64, f64::max);
    // the follower pressure acts on the current top area (Poisson expansion)
    let mut f_ref = 0.0;
    for face in sim.model.mesh.surface("b_zmax")? {
        let x: Vec<[f64; 3]> = face.iter().map(|&n| sim.position(n)).collect();
        let mut fe = vec![0.0; 12];
        pressure_face(&x, false, p, &mut fe, None);
        f_ref -= fe[2] + fe[5] + fe[8] + fe[11];
    }
    Ok(vec![
        Row::rel(
            "10b segment contact",
            "stacked blocks, non-matching: transmitted force [N] vs p A",
            force,
            f_ref,
            Some(1e-6),
        ),
        Row::rel(
            "10b segment contact",
            "stacked blocks, non-matching: top settlement [m]",
            w,
            w_ref,
            Some(0.02),
        ),
        // one-pass node-to-segment does not pass the contact patch test on non-matching
        // meshes: the nodal pressures oscillate about p (informative, see ENGINE.md)
        Row::rel(
            "10b segment contact",
            "max nodal pressure deviation |p_node - p|/p (informative)",
            p * (1.0 + dev),
            p,
            None,
        ),
    ])
}

// ---------------------------------------------------------------- extra: rigid body

/// The tire's rotational test in miniature: an annular disc, inner edge fixed (rim), outer
/// edge a rigid body free only to rotate about the axis (the "rigid tread"), loaded by a
/// moment. Static rotation vs the torsion solution `θ = M/(4πGh) (1/a² − 1/b²)`; then the
/// moment is released and the free rotational vibration of the rigid inertia `I` on the disc
/// (loss-factor damping β) is compared with `T = 2π √(I/k_θ)` and `ξ = β ω / 2`.
/// The 0/360° seam is closed with tie constraints.
pub fn rigid_body_torsion() -> Result<Vec<Row>> {
    let (a, b, h, e, nu) = (0.3, 0.5, 0.05, 1e7, 0.3);
    let g = e / (2.0 * (1.0 + nu));
    let (nr, nt) = (4, 48);
    let mut mesh = Mesh::hex_grid(
        &linspace(a, b, nr),
        &linspace(0.0, 2.0 * PI, nt),
        &linspace(0.0, h, 2),
        "disc",
    );
    mesh.map_nodes(|x| [x[0] * x[1].cos(), x[0] * x[1].sin(), x[2]]);
    // seam: nodes at θ = 2π are tied to those at θ = 0
    let (nx, ny) = (nr + 1, nt + 1);
    let mut ties = Vec::new();
    for k in 0..3 {
        for i in 0..nx {
            ties.push((i + nx * (nt + ny * k), i + nx * (ny * k)));
        }
    }
    let slaves: Vec<usize> = ties.iter().map(|t| t.0).collect();
    for set in ["xmin", "xmax"] {
        let v: Vec<usize> = mesh.node_sets[set]
            .iter()
            .copied()
            .filter(|n| !slaves.contains(n))
            .collect();
        mesh.node_sets.insert(set.into(), v);
    }
    let mut model = Model::new(mesh);
    let beta = 2e-4;
    let mut sec = Section::solid("disc", le(e, nu, 1e-3));
    sec.beta = beta;
    model.add_section(sec);
    model.ties = ties;
    model.fix("xmin", &[0, 1, 2])?;
    let body = model.rigid_body("tread", "xmax", [0.0; 3], [false; 3], Some([0.0, 0.0, 1.0]))?;
    let inertia = 12.073; // the thesis's belt inertia Iby [kg m²]
    model.rigid_bodies[body].inertia = inertia;
    let m = 500.0;
    model.loads.push(Load::RigidBody {
        body,
        force: [0.0, 0.0, 0.0, m],
        amplitude: Amplitude::Table(vec![(0.0, 0.0), (1.0, 1.0), (1.0 + 1e-12, 0.0)]),
    });
    let mut sim = Simulation::new(model, SolverOptions::default())?;
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 2)
        },
        |_| Ok(()),
    )?;
    let theta = sim.state.q[body][3];
    let k_ref = 4.0 * PI * g * h / (1.0 / (a * a) - 1.0 / (b * b));
    let theta_ref = m / k_ref;
    let mut rows = vec![Row::rel(
        "11 rigid body",
        "static rotation of the rigid tread [rad] vs torsion theory",
        theta,
        theta_ref,
        Some(0.01),
    )];
    let w = (k_ref / inertia).sqrt();
    let xi = beta * w / 2.0;
    let td_ref = 2.0 * PI / (w * (1.0 - xi * xi).sqrt());
    let mut t = Vec::new();
    let mut x = Vec::new();
    let step = DynamicStep {
        t_end: 1.0 + 4.0 * td_ref,
        dt: td_ref / 100.0,
        alpha: -0.05,
        initial_acceleration: false,
        ..Default::default()
    };
    sim.solve_dynamic(&step, |s| {
        t.push(s.state.time);
        x.push(s.state.q[body][3]);
        Ok(())
    })?;
    let (td, xi_fe) = period_and_damping(&t, &x);
    rows.push(Row::rel(
        "11 rigid body",
        "released rotation: damped period [s] vs 2π√(I/kθ)",
        td,
        td_ref,
        Some(0.02),
    ));
    rows.push(Row::rel(
        "11 rigid body",
        "released rotation: damping ratio vs β ω/2",
        xi_fe,
        xi,
        Some(0.02),
    ));
    Ok(rows)
}

// ---------------------------------------------------------------- extra: spinning drum

/// Friction against moving rigid surfaces (the drum tests): a block pressed on a surface that
/// moves under it — a conveyor plane translating at `v`, and a drum (R = 1.7 m) spinning at ω —
/// held back by stiff springs attached at the contact level (no overturning couple). The
/// surface drags the block until the springs carry μN, then it slides: the spring force settles
/// at μN whatever the surface travel (17 mm here, against 0.5 mm of elastic slip).
pub fn drum_friction() -> Result<Vec<Row>> {
    let (s, hgt, e, mu, normal, k) = (0.1, 0.02, 1e9, 0.5, 1000.0, 1e9);
    let r = 1.7;
    let mut rows = Vec::new();
    for (label, surf) in [
        (
            "conveyor plane (v = 0.017 m per unit time)",
            RigidSurface::Plane {
                point: [0.0; 3],
                normal: [0.0, 0.0, 1.0],
                velocity: [0.017, 0.0, 0.0],
            },
        ),
        (
            "spinning drum (R = 1.7 m, ω = 0.01 rad per unit time)",
            RigidSurface::Cylinder {
                center: [0.0, 0.0, -r],
                axis: [0.0, 1.0, 0.0],
                radius: r,
                velocity: [0.0; 3],
                omega: 0.01,
                outside: true,
            },
        ),
    ] {
        let curved = matches!(surf, RigidSurface::Cylinder { .. });
        let mut mesh = Mesh::hex_grid(
            &linspace(-s / 2.0, s / 2.0, 2),
            &linspace(-s / 2.0, s / 2.0, 2),
            &linspace(0.0, hgt, 1),
            "block",
        );
        // sit the block on the surface with a small overlap
        mesh.map_nodes(|x| {
            let drop = if curved { r - (r * r - x[0] * x[0]).sqrt() } else { 0.0 };
            [x[0], x[1], x[2] - 1e-6 - drop]
        });
        let mut model = Model::new(mesh);
        model.add_section(Section::solid("block", le(e, 0.3, 1000.0)));
        model.pressure("zmax", normal / (s * s), Amplitude::Ramp { t0: 0.0, t1: 0.1 })?;
        let bottom = model.mesh.node_set("zmin")?.to_vec();
        let kn = k / bottom.len() as f64;
        for &n in &bottom {
            // x: the restraint; y: a weak spring against the free lateral drift
            model.springs.push(Spring {
                a: n,
                b: None,
                stiffness: [kn, 1e3, 0.0],
                damping: [0.0; 3],
            });
        }
        let law = ContactLaw {
            penalty_normal: 1e12,
            penalty_tangent: 1e8,
            friction: mu,
        };
        model.contact_rigid("surface", "zmin", surf, law)?;
        let mut sim = Simulation::new(model, SolverOptions::default())?;
        sim.solve_static(
            &StaticStep {
                tolerance: 1e-9,
                ..StaticStep::increments(1.0, 40)
            },
            |_| Ok(()),
        )?;
        let spring: f64 = bottom.iter().map(|&n| kn * sim.displacement(n)[0]).sum();
        let sliding = sim.contact_sliding(0).iter().filter(|&&b| b).count();
        let n_contact = sim.contact_pressures(0).iter().filter(|&&p| p > 0.0).count();
        // second-order curvature terms (x/R)² ≈ 2e-4 across the block on the drum
        rows.push(Row::rel(
            "10c moving surface",
            &format!("{label}: spring force [N] vs μN"),
            spring,
            mu * normal,
            Some(1e-3),
        ));
        rows.push(Row::abs(
            "10c moving surface",
            &format!("{label}: contact nodes not sliding"),
            (n_contact - sliding) as f64 + if n_contact == 0 { 1.0 } else { 0.0 },
            Some(0.0),
        ));
    }
    Ok(rows)
}
