//! Engine behaviour outside the verification table: bad input, non-convergence reporting,
//! constraints (ties, prescribed rigid motion, rigid bodies), eigen and HHT options.

use fe_engine::contact::{ContactLaw, RigidSurface};
use fe_engine::material::{LinearElastic, MooneyRivlin, SolidMaterial};
use fe_engine::mesh::{Mesh, linspace};
use fe_engine::model::{Amplitude, Load, Model, PointMass, PrescribedMotion, Section, Spring};
use fe_engine::{DynamicStep, EigenOptions, FeError, Simulation, SolverOptions, StaticStep};

fn le(e: f64, nu: f64) -> SolidMaterial {
    SolidMaterial::LinearElastic(LinearElastic {
        young: e,
        poisson: nu,
        density: 1000.0,
    })
}

fn cube(n: usize) -> Mesh {
    let l = linspace(0.0, 1.0, n);
    Mesh::hex_grid(&l, &l, &l, "b")
}

#[test]
fn negative_modulus_is_rejected_with_its_name() {
    let mut model = Model::new(cube(1));
    model.add_section(Section::solid("b", le(-2e9, 0.3)));
    model.fix("xmin", &[0, 1, 2]).unwrap();
    let e = Simulation::new(model, SolverOptions::default())
        .err()
        .expect("must fail")
        .to_string();
    assert!(
        e.contains("`b`") && e.contains("young") && e.contains("-2000000000"),
        "{e}"
    );
}

#[test]
fn missing_section_and_unknown_set_are_named() {
    let model = Model::new(cube(1));
    let e = Simulation::new(model, SolverOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("block `b` has 0 sections"), "{e}");
    let mut model = Model::new(cube(1));
    let e = model.fix("nowhere", &[0]).err().unwrap().to_string();
    assert!(e.contains("unknown node set `nowhere`"), "{e}");
}

#[test]
fn conflicting_constraints_are_rejected() {
    let mut model = Model::new(cube(1));
    model.add_section(Section::solid("b", le(2e9, 0.3)));
    model.fix("xmin", &[0]).unwrap();
    model.rigid_body("r", "xmin", [0.0; 3], [false; 3], None).unwrap();
    let e = Simulation::new(model, SolverOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("constrained twice"), "{e}");
}

#[test]
fn sliding_block_in_statics_reports_non_convergence_with_increment_and_residual() {
    // F = 1.5 μN has no static equilibrium: the solver must stop with a clear error
    let mut mesh = Mesh::hex_grid(
        &linspace(0.0, 0.1, 1),
        &linspace(0.0, 0.1, 1),
        &linspace(0.0, 0.02, 1),
        "b",
    );
    mesh.map_nodes(|x| [x[0], x[1], x[2] - 1e-7]);
    let mut model = Model::new(mesh);
    model.add_section(Section::solid("b", le(1e9, 0.3)));
    model.pressure("zmax", 1e5, Amplitude::Constant).unwrap();
    model
        .nodal_force_total("zmax", [750.0, 0.0, 0.0], Amplitude::ramp())
        .unwrap();
    let law = ContactLaw {
        penalty_normal: 1e12,
        penalty_tangent: 1e8,
        friction: 0.5,
    };
    model
        .contact_rigid(
            "floor",
            "zmin",
            RigidSurface::Plane {
                point: [0.0; 3],
                normal: [0.0, 0.0, 1.0],
                velocity: [0.0; 3],
            },
            law,
        )
        .unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    let step = StaticStep {
        dt_min: 1e-3,
        max_iterations: 15,
        ..StaticStep::increments(1.0, 4)
    };
    let err = sim.solve_static(&step, |_| Ok(())).unwrap_err();
    match &err {
        FeError::NonConvergence {
            increment,
            time,
            residual,
            ..
        } => {
            assert!(*increment >= 1 && *time > 0.5 && *time <= 1.0, "{err}");
            assert!(residual.is_finite() && *residual > 0.0, "{err}");
        }
        other => panic!("unexpected error {other}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("increment") && msg.contains("residual"), "{msg}");
    // every cut-back increment's iterations are counted as such (15 each, or fewer when an
    // increment fails otherwise)
    let st = &sim.stats;
    assert!(
        st.cutbacks > 0
            && st.failed_iterations > 0
            && st.failed_iterations <= 15 * st.cutbacks
            && st.failed_iterations < st.newton_iterations,
        "{st:?}"
    );
    // the converged part of the path is kept: the block sticks until F reaches μN
    assert!(
        sim.state.time >= 0.5 && sim.state.time < 2.0 / 3.0 + 1e-9,
        "t = {}",
        sim.state.time
    );
}

#[test]
fn unsupported_model_reports_a_singular_tangent() {
    let mut model = Model::new(cube(1));
    model.add_section(Section::solid("b", le(2e9, 0.3)));
    model
        .nodal_force_total("xmax", [1.0, 0.0, 0.0], Amplitude::ramp())
        .unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    let e = sim
        .solve_static(
            &StaticStep {
                dt_min: 0.05,
                ..StaticStep::increments(1.0, 1)
            },
            |_| Ok(()),
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no convergence") && e.contains("not positive definite") && e.contains("node "),
        "{e}"
    );
}

fn cantilever_tip(tied: bool) -> f64 {
    // two blocks of a cantilever meshed separately and tied at their common face
    let mut mesh = Mesh::hex_grid(
        &linspace(0.0, 2.0, 8),
        &linspace(0.0, 0.5, 2),
        &linspace(0.0, 0.5, 2),
        "a",
    );
    let mut ties = Vec::new();
    if tied {
        let mut right = Mesh::hex_grid(
            &linspace(2.0, 4.0, 8),
            &linspace(0.0, 0.5, 2),
            &linspace(0.0, 0.5, 2),
            "b",
        );
        right.node_sets = right
            .node_sets
            .into_iter()
            .map(|(k, v)| (format!("b_{k}"), v))
            .collect();
        right.surfaces.clear();
        let off = mesh.append(&right).unwrap();
        for &s in &mesh.node_sets["b_xmin"].clone() {
            let x = mesh.nodes[s];
            let m = mesh.node_sets["xmax"].iter().copied().find(|&n| {
                let y = mesh.nodes[n];
                (y[0] - x[0]).abs() + (y[1] - x[1]).abs() + (y[2] - x[2]).abs() < 1e-12
            });
            ties.push((s, m.unwrap()));
        }
        let _ = off;
    } else {
        mesh = Mesh::hex_grid(
            &linspace(0.0, 4.0, 16),
            &linspace(0.0, 0.5, 2),
            &linspace(0.0, 0.5, 2),
            "a",
        );
    }
    let tip_set = if tied { "b_xmax" } else { "xmax" };
    let mut model = Model::new(mesh);
    model.add_section(Section::solid("a", le(1e8, 0.3)));
    if tied {
        model.add_section(Section::solid("b", le(1e8, 0.3)));
    }
    model.ties = ties;
    model.fix("xmin", &[0, 1, 2]).unwrap();
    model
        .nodal_force_total(tip_set, [0.0, 0.0, -10.0], Amplitude::ramp())
        .unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    sim.solve_static(&StaticStep::increments(1.0, 1), |_| Ok(())).unwrap();
    let tip = sim.model.mesh.node_set(tip_set).unwrap().to_vec();
    tip.iter().map(|&n| sim.displacement(n)[2]).sum::<f64>() / tip.len() as f64
}

#[test]
fn tied_meshes_behave_like_one_mesh() {
    let a = cantilever_tip(false);
    let b = cantilever_tip(true);
    assert!(((a - b) / a).abs() < 1e-9, "{a} vs {b}");
}

#[test]
fn prescribed_rigid_rotation_is_stress_free() {
    // finite rotation of 60° imposed on the boundary of a Mooney-Rivlin cube: the interior node
    // follows the rotation and the stress stays zero (objectivity of the formulation)
    let mut mesh = cube(2);
    let centre = 13;
    let bnd: Vec<usize> = (0..mesh.n_nodes()).filter(|&n| n != centre).collect();
    mesh.node_sets.insert("bnd".into(), bnd);
    let mut model = Model::new(mesh);
    model.add_section(Section::solid(
        "b",
        SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.5e6, 0.1e6, 0.49, 1000.0)),
    ));
    let nodes = model.mesh.node_set("bnd").unwrap().to_vec();
    let angle = 60f64.to_radians();
    model.motions.push(PrescribedMotion {
        nodes,
        center: [0.0; 3],
        translation: [0.1, 0.0, 0.0],
        translation_amplitude: Amplitude::ramp(),
        axis: [1.0, 1.0, 0.0],
        angle,
        angle_amplitude: Amplitude::ramp(),
    });
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    sim.solve_static(&StaticStep::increments(1.0, 6), |_| Ok(())).unwrap();
    let rot = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(1.0, 1.0, 0.0)),
        angle,
    );
    let x0 = nalgebra::Vector3::new(0.5, 0.5, 0.5);
    let expect = rot * x0 + nalgebra::Vector3::new(0.1, 0.0, 0.0);
    let p = sim.position(centre);
    for k in 0..3 {
        assert!((p[k] - expect[k]).abs() < 1e-9, "{p:?} vs {expect:?}");
    }
    for (s, _) in sim.element_stress(0) {
        assert!(
            s.iter().all(|v| v.abs() < 1e-3),
            "stress {s:?} Pa after a rigid rotation"
        );
    }
}

#[test]
fn rigid_body_translation_on_springs_and_its_eigenfrequency() {
    // a stiff block made rigid, free only in z, on 4 ground springs: static z = F/k_total
    // and the single rigid-body mode ω² = k_total / (m_block + m_added)
    let mut model = Model::new(cube(1));
    model.add_section(Section::solid("b", le(2e11, 0.3)));
    let all: Vec<usize> = (0..8).collect();
    model.mesh.node_sets.insert("body".into(), all);
    let body = model
        .rigid_body("block", "body", [0.5; 3], [false, false, true], None)
        .unwrap();
    model.rigid_bodies[body].mass = 9.0;
    for n in 0..4 {
        model.springs.push(Spring {
            a: n,
            b: None,
            stiffness: [0.0, 0.0, 2.5e4],
            damping: [0.0; 3],
        });
    }
    model.loads.push(Load::RigidBody {
        body,
        force: [0.0, 0.0, -100.0, 0.0],
        amplitude: Amplitude::ramp(),
    });
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    assert_eq!(sim.n_equations(), 1);
    sim.solve_static(&StaticStep::increments(1.0, 1), |_| Ok(())).unwrap();
    assert!((sim.state.q[body][2] + 100.0 / 1e5).abs() < 1e-12);
    assert!((sim.displacement(7)[2] + 1e-3).abs() < 1e-12);
    let modes = sim
        .eigen(&EigenOptions {
            n_modes: 1,
            ..Default::default()
        })
        .unwrap();
    let w2 = 1e5 / (9.0 + 1000.0);
    // the (rigid) block stiffness, 2e11 × round-off, enters Tᵀ K T: 1e-8
    assert!((modes.omega2[0] - w2).abs() / w2 < 1e-8, "{} vs {w2}", modes.omega2[0]);
}

#[test]
fn point_mass_spring_eigenvalue_and_invalid_hht_alpha() {
    let mut mesh = Mesh::new(fe_engine::mesh::Dim::ThreeD);
    mesh.nodes.push([0.0; 3]);
    mesh.node_sets.insert("n".into(), vec![0]);
    let mut model = Model::new(mesh);
    model.springs.push(Spring {
        a: 0,
        b: None,
        stiffness: [4.0e4, 9.0e4, 1.6e5],
        damping: [0.0; 3],
    });
    model.point_masses.push(PointMass { node: 0, mass: 1.0 });
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    let m = sim
        .eigen(&EigenOptions {
            n_modes: 3,
            ..Default::default()
        })
        .unwrap();
    for (k, w2) in [4.0e4, 9.0e4, 1.6e5].iter().enumerate() {
        assert!((m.omega2[k] - w2).abs() / w2 < 1e-10, "{:?}", m.omega2);
    }
    let e = sim
        .solve_dynamic(
            &DynamicStep {
                alpha: -0.5,
                ..Default::default()
            },
            |_| Ok(()),
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("alpha"), "{e}");
}

#[test]
fn vtu_output_of_a_solved_model() {
    let mut model = Model::new(cube(2));
    model.add_section(Section::solid("b", le(2e9, 0.3)));
    model.fix("xmin", &[0, 1, 2]).unwrap();
    model.pressure("xmax", 1e6, Amplitude::ramp()).unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    sim.solve_static(&StaticStep::increments(1.0, 1), |_| Ok(())).unwrap();
    let dir = std::env::temp_dir().join(format!("fea_engine_vtu_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    fe_engine::output::write_vtu(&dir.join("a.vtu"), &sim, &[]).unwrap();
    fe_engine::output::write_pvd(&dir.join("a.pvd"), &[(1.0, "a.vtu".into())]).unwrap();
    let text = std::fs::read_to_string(dir.join("a.vtu")).unwrap();
    assert!(text.contains("Name=\"displacement\"") && text.contains("Name=\"von_mises\""));
    // compressive load: the mean pressure field is positive
    let pr = text
        .split("Name=\"pressure\" format=\"ascii\">")
        .nth(1)
        .unwrap()
        .split("</DataArray>")
        .next()
        .unwrap();
    let vals: Vec<f64> = pr.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert_eq!(vals.len(), 8);
    assert!(vals.iter().all(|&p| p > 0.0), "{vals:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn axisymmetric_inflation_revolved_to_3d_stays_in_equilibrium() {
    // the tire workflow: inflate an axisymmetric section, revolve it, start the 3D model from
    // the transferred displacements; the 3D model must already be (nearly) in equilibrium
    let p = 2e5;
    let mr = SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(0.67e6, 2.46e6, 0.49, 700.0));
    let axi = Mesh::axi_grid(&linspace(0.4, 0.45, 3), &linspace(0.0, 0.1, 3), "ring");
    let mut m = Model::new(axi.clone());
    m.add_section(Section::solid("ring", mr.clone()));
    m.fix("zmin", &[1]).unwrap();
    m.pressure("rmin", p, Amplitude::ramp()).unwrap();
    let mut sim = Simulation::new(m, SolverOptions::default()).unwrap();
    sim.solve_static(&StaticStep::increments(1.0, 4), |_| Ok(())).unwrap();
    let ur_axi = sim.displacement(0)[0];
    assert!(ur_axi > 1e-3, "inflation should expand the ring: {ur_axi}");
    let n = 48;
    let angles: Vec<f64> = (0..n)
        .map(|k| 2.0 * std::f64::consts::PI * k as f64 / n as f64)
        .collect();
    let rev = axi.revolve(&angles, true).unwrap();
    let mut m3 = Model::new(rev.mesh.clone());
    m3.add_section(Section::solid("ring", mr));
    m3.fix("zmin", &[1]).unwrap(); // the axisymmetric z is the 3D y (axle)
    // remove the rigid rotation/translations consistently with the axisymmetric state
    let at = |k: usize| -> Vec<usize> { rev.node_map[k].clone() };
    m3.mesh.node_sets.insert("theta0".into(), at(0));
    m3.mesh.node_sets.insert("theta90".into(), at(n / 4));
    m3.fix("theta0", &[2]).unwrap();
    m3.fix("theta90", &[0]).unwrap();
    m3.pressure("rmin", p, Amplitude::Constant).unwrap();
    let mut sim3 = Simulation::new(m3, SolverOptions::default()).unwrap();
    sim3.state.u = rev.displacements(&sim.state.u);
    sim3.state.time = 1.0;
    let reports = sim3
        .solve_static(
            &StaticStep {
                t_end: 2.0,
                ..StaticStep::increments(1.0, 1)
            },
            |_| Ok(()),
        )
        .unwrap();
    // 48 flat sectors: the polygon differs from the circle by O(Δθ²) ≈ 0.3 %
    let node = rev.node_map[5][0];
    let x = rev.mesh.nodes[node];
    let u = sim3.displacement(node);
    let ur3 = (u[0] * x[0] + u[2] * x[2]) / (x[0] * x[0] + x[2] * x[2]).sqrt();
    assert!(
        ((ur3 - ur_axi) / ur_axi).abs() < 0.01,
        "3D {ur3} vs axisymmetric {ur_axi}"
    );
    eprintln!(
        "revolve check: u_r 3D {ur3:.6e} vs axisymmetric {ur_axi:.6e}, {} iterations",
        reports[0].iterations
    );
    assert!(reports[0].iterations <= 6, "{reports:?}");
}

#[test]
fn checkpoint_restores_state_and_plastic_history() {
    // a J2 cube compressed past yield (t 0 → 1), then unloaded (t 1 → 2): solving the unloading
    // again from a checkpoint at t = 1 gives the same state, which needs the plastic history
    use fe_engine::material::{J2Plastic, StrainMeasure};
    use fe_engine::model::Dirichlet;
    let mut mesh = cube(2);
    let bottom = mesh.select_nodes(|x| x[2].abs() < 1e-9);
    let top = mesh.select_nodes(|x| (x[2] - 1.0).abs() < 1e-9);
    mesh.node_sets.insert("bottom".into(), bottom);
    let mut model = Model::new(mesh);
    model.add_section(Section::solid(
        "b",
        SolidMaterial::J2Plastic(J2Plastic {
            young: 1e7,
            poisson: 0.3,
            yield_stress: 1e4,
            hardening: 0.0,
            density: 1000.0,
            strain: StrainMeasure::GreenLagrange,
        }),
    ));
    model.fix("bottom", &[0, 1, 2]).unwrap();
    model.dirichlet.push(Dirichlet {
        nodes: top.clone(),
        component: 2,
        value: 1.0,
        amplitude: Amplitude::Table(vec![(0.0, 0.0), (1.0, -0.01), (2.0, 0.0)]),
    });
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    sim.solve_static(&StaticStep::increments(1.0, 4), |_| Ok(())).unwrap();
    let cp = sim.checkpoint();
    let u1 = sim.state.u.clone();
    sim.solve_static(
        &StaticStep {
            t_end: 2.0,
            ..StaticStep::increments(1.0, 4)
        },
        |_| Ok(()),
    )
    .unwrap();
    let u2 = sim.state.u.clone();
    // unloaded after yielding: a residual (plastic) deformation remains
    let residual = u2.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(residual > 1e-6, "no residual deformation after the unloading");
    sim.restore(&cp).unwrap();
    assert_eq!(sim.state.time, 1.0);
    assert_eq!(sim.state.u, u1);
    sim.solve_static(
        &StaticStep {
            t_end: 2.0,
            ..StaticStep::increments(1.0, 4)
        },
        |_| Ok(()),
    )
    .unwrap();
    for (a, b) in sim.state.u.iter().zip(&u2) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b} after the restore");
    }
}

/// Drucker–Prager with ψ = 0 (non-associative: the tangent is non-symmetric), c 2 kPa, φ 30°.
fn non_associative_sand() -> SolidMaterial {
    use fe_engine::material::{DpMatch, DruckerPrager, StrainMeasure};
    SolidMaterial::DruckerPrager(DruckerPrager {
        young: 22e6,
        poisson: 0.25,
        cohesion: 2e3,
        friction_angle: 30f64.to_radians(),
        dilatancy_angle: 0.0,
        dilation_limit: f64::INFINITY,
        matching: DpMatch::PlaneStrain,
        density: 0.0,
        strain: StrainMeasure::Logarithmic,
    })
}

/// The step the solver would take next is reported with each increment, so that a caller
/// stepping in chunks can carry it on: on an elastic cube stepped 0.3 at most (easy
/// increments: the step stays at its maximum) to t = 1, the last increment is cut short to
/// 0.1 by the end of the step and reports the 0.3 it was cut from, not a step grown from 0.1.
#[test]
fn increments_report_the_next_step() {
    let mut model = Model::new(cube(2));
    model.add_section(Section::solid("b", le(1e7, 0.3)));
    model.fix("zmin", &[0, 1, 2]).unwrap();
    model.prescribe("zmax", 2, -0.01, Amplitude::ramp()).unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    let step = StaticStep {
        t_end: 1.0,
        dt: 0.3,
        dt_min: 1e-3,
        dt_max: 0.3,
        tolerance: 1e-9,
        ..Default::default()
    };
    let reports = sim.solve_static(&step, |_| Ok(())).unwrap();
    let dts: Vec<f64> = reports.iter().map(|r| r.dt).collect();
    assert_eq!(dts.len(), 4, "{dts:?}");
    assert!((dts[3] - 0.1).abs() < 1e-12, "{dts:?}");
    for r in &reports {
        assert!(r.iterations <= 5 && (r.next_dt - 0.3).abs() < 1e-12, "{r:?}");
    }
    assert_eq!(sim.stats.failed_iterations, 0);
}

/// A non-associative Drucker–Prager block pressed 4 % between a fixed base and a rough top:
/// the non-symmetric solve (sparse LU, or GMRES preconditioned by the associative cone's
/// factor) keeps Newton quadratic, so every increment converges to 1e-10 in a few
/// iterations (with the symmetric part alone the plate test stalled at 1e-3 after 25).
#[test]
fn non_associative_drucker_prager_converges_quadratically() {
    let mat = non_associative_sand();
    let mut model = Model::new(cube(3));
    model.add_section(Section::solid("b", mat));
    model.fix("zmin", &[0, 1, 2]).unwrap();
    model.fix("zmax", &[0, 1]).unwrap();
    model.prescribe("zmax", 2, -0.04, Amplitude::ramp()).unwrap();
    assert_quadratic_nonsymmetric(&model);
}

/// The non-symmetric solvers (sparse LU reused as GMRES preconditioner, LU at every solve,
/// GMRES) are used and converge quadratically: ≤ 8 Newton iterations to 1e-10 per increment,
/// no cutbacks; the same solution.
fn assert_quadratic_nonsymmetric(model: &Model) {
    let mut u = Vec::new();
    for solver in [
        fe_engine::NonsymmetricSolve::LuEverySolve,
        fe_engine::NonsymmetricSolve::Lu,
        fe_engine::NonsymmetricSolve::Gmres,
    ] {
        let mut sim = Simulation::new(
            model.clone(),
            SolverOptions {
                nonsymmetric: solver,
                ..Default::default()
            },
        )
        .unwrap();
        let reports = sim
            .solve_static(
                &StaticStep {
                    tolerance: 1e-10,
                    max_iterations: 12,
                    ..StaticStep::increments(1.0, 8)
                },
                |_| Ok(()),
            )
            .unwrap();
        let its: Vec<usize> = reports.iter().map(|r| r.iterations).collect();
        assert_eq!(its.len(), 8, "{solver:?}: no cutbacks: {its:?}");
        match solver {
            fe_engine::NonsymmetricSolve::LuEverySolve => assert!(
                sim.stats.lu_factorizations > 0
                    && sim.stats.krylov_iterations == 0
                    && sim.stats.lu_reuses == 0
                    && sim.stats.lu_reuse_failures == 0,
                "{solver:?}: the LU solve was used"
            ),
            // fewer factorizations than solves: the LU was reused
            // (a failed reuse factorizes: failures are among the factorizations)
            fe_engine::NonsymmetricSolve::Lu => assert!(
                sim.stats.lu_factorizations > 0
                    && sim.stats.lu_reuses > 0
                    && sim.stats.lu_reuse_failures <= sim.stats.lu_factorizations,
                "{solver:?}: the LU was reused ({:?})",
                sim.stats
            ),
            fe_engine::NonsymmetricSolve::Gmres => assert!(
                sim.stats.krylov_iterations > 0 && sim.stats.lu_factorizations == 0,
                "{solver:?}: GMRES was used"
            ),
        }
        assert!(
            its.iter().all(|&n| n <= 8),
            "{solver:?}: Newton iterations per increment {its:?}"
        );
        u.push(sim.state.u.clone());
    }
    let scale = u[0].iter().fold(0f64, |a, x| a.max(x.abs()));
    for (name, v) in ["reused LU", "GMRES"].iter().zip(&u[1..]) {
        let diff = u[0].iter().zip(v).fold(0f64, |a, (x, y)| a.max((x - y).abs()));
        assert!(
            diff <= 1e-6 * scale,
            "LU and {name} solutions differ by {diff:e} (scale {scale:e})"
        );
    }
}

/// Each non-symmetric solver has one command-line name (`regenerate --nonsymmetric`), and the
/// default is the reused LU.
#[test]
fn nonsymmetric_solvers_are_named_once() {
    use fe_engine::NonsymmetricSolve as N;
    assert_eq!(N::ALL.len(), 3);
    for s in N::ALL {
        assert_eq!(N::from_name(s.name()), Some(s));
    }
    assert_eq!(N::default(), N::Lu);
    assert_eq!(N::from_name("cholesky"), None);
}

/// An element of a non-symmetric material that inverts is reported as an error (here: the
/// step fails), never a panic.
#[test]
fn inverting_a_non_associative_block_is_an_error() {
    let mat = non_associative_sand();
    let mut model = Model::new(cube(2));
    model.add_section(Section::solid("b", mat));
    model.fix("zmin", &[0, 1, 2]).unwrap();
    model.prescribe("zmax", 2, -1.5, Amplitude::ramp()).unwrap();
    let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
    let r = sim.solve_static(
        &StaticStep {
            dt_min: 0.2,
            ..StaticStep::increments(1.0, 1)
        },
        |_| Ok(()),
    );
    assert!(r.is_err(), "a block pressed through its own height cannot converge");
}

fn cam_clay_material() -> SolidMaterial {
    use fe_engine::material::{ModifiedCamClay, StrainMeasure};
    SolidMaterial::ModifiedCamClay(ModifiedCamClay {
        young: 22.5e6,
        poisson: 0.25,
        critical_state_slope: 0.8086,
        tension_strength: 3.1e3,
        preconsolidation: 36.5e3,
        plastic_compression_index: 0.0415,
        density: 0.0,
        strain: StrainMeasure::Logarithmic,
    })
}

/// A modified Cam-clay cube compressed equally on three faces follows the normal compression
/// line in Kirchhoff pressure and Hencky volume: `−ln J = P/K + λₚ ln(P/P_c0)` (the return is
/// exact on this path, so the only error is Newton's tolerance); pressed in uniaxial strain
/// (the oedometer: deviatoric stress, non-symmetric tangent) Newton still converges
/// quadratically through the GMRES solve.
#[test]
fn cam_clay_compression_follows_the_normal_compression_line_and_converges_quadratically() {
    let (k, pc0, lp) = (22.5e6 / (3.0 * (1.0 - 0.5)), 36.5e3, 0.0415);
    let d = 1.0 - (-0.02f64).exp(); // ln J = 3 ln(1 − d) = −0.06
    let mut model = Model::new(cube(2));
    model.add_section(Section::solid("b", cam_clay_material()));
    for (face, c) in [("xmin", 0), ("ymin", 1), ("zmin", 2)] {
        model.fix(face, &[c]).unwrap();
    }
    for (face, c) in [("xmax", 0), ("ymax", 1), ("zmax", 2)] {
        model.prescribe(face, c, -d, Amplitude::ramp()).unwrap();
    }
    let mut sim = Simulation::new(model.clone(), SolverOptions::default()).unwrap();
    sim.solve_static(
        &StaticStep {
            tolerance: 1e-10,
            ..StaticStep::increments(1.0, 6)
        },
        |_| Ok(()),
    )
    .unwrap();
    let top = model.mesh.node_set("zmax").unwrap().to_vec();
    // Cauchy σ_zz over the current area (1 − d)², Kirchhoff = J σ
    let fz = sim.reaction(&top, 2).abs();
    let p = fz / (1.0 - d).powi(2) * (1.0 - d).powi(3);
    let ln_j = -0.06;
    let line = p / k + lp * (p / pc0).ln();
    assert!(
        (line + ln_j).abs() < 1e-7,
        "P {p:.1} Pa: NCL gives ln J {:.6e}, applied {ln_j}",
        -line
    );
    assert!(p > 3.0 * pc0, "compacted well past P_c0: {p:.0} Pa");

    let mut model = Model::new(cube(2));
    model.add_section(Section::solid("b", cam_clay_material()));
    model.fix("zmin", &[0, 1, 2]).unwrap();
    for face in ["xmin", "xmax"] {
        model.fix(face, &[0]).unwrap();
    }
    for face in ["ymin", "ymax"] {
        model.fix(face, &[1]).unwrap();
    }
    model.prescribe("zmax", 2, -0.06, Amplitude::ramp()).unwrap();
    assert_quadratic_nonsymmetric(&model);
}

/// `solve_dynamic_until` ends after the increment whose callback breaks, with a state from
/// which the transient continues exactly as an uninterrupted one (mass on a spring released
/// from 10 mm: at half a period it is at the trough).
#[test]
fn a_transient_ended_early_continues_as_an_uninterrupted_one() {
    use std::ops::ControlFlow;
    let sim_at_rest = || {
        let mut mesh = Mesh::new(fe_engine::mesh::Dim::ThreeD);
        mesh.nodes.push([0.0; 3]);
        let mut model = Model::new(mesh);
        model.springs.push(Spring {
            a: 0,
            b: None,
            stiffness: [4.0e4; 3],
            damping: [0.0; 3],
        });
        model.point_masses.push(PointMass { node: 0, mass: 1.0 });
        let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
        sim.state.u[0] = 0.01;
        sim
    };
    let period = 2.0 * std::f64::consts::PI / 200.0;
    let step = |t_end: f64, initial_acceleration: bool| DynamicStep {
        t_end,
        dt: period / 100.0,
        dt_min: 1e-9,
        alpha: 0.0,
        max_iterations: 10,
        tolerance: 1e-12,
        initial_acceleration,
    };
    let mut whole = sim_at_rest();
    whole.solve_dynamic(&step(period, true), |_| Ok(())).unwrap();
    let mut early = sim_at_rest();
    let reports = early
        .solve_dynamic_until(&step(period, true), |s| {
            Ok(if s.state.time >= 0.5 * period - 1e-12 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            })
        })
        .unwrap();
    assert_eq!(reports.len(), 50);
    assert!((early.state.time - 0.5 * period).abs() < 1e-12);
    // the trapezoidal rule's period error at ωΔt = 2π/100 is (ωΔt)²/12 ≈ 3e-4
    assert!(
        (early.state.u[0] + 0.01).abs() < 1e-6,
        "u at T/2 = {}",
        early.state.u[0]
    );
    early.solve_dynamic(&step(period, false), |_| Ok(())).unwrap();
    assert!((early.state.time - whole.state.time).abs() < 1e-12);
    for (a, b) in [
        (early.state.u[0], whole.state.u[0]),
        (early.state.v[0], whole.state.v[0]),
    ] {
        assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
    }
}

/// A level Drucker–Prager soil column (rollers on the sides, fixed base, graded layers) that
/// starts from the geostatic stress with Jaky's K₀ = 1 − sin φ and carries its weight from
/// the start: nothing moves (|u| < 1e-6 of the elastic settlement ρ g H²/(2M) of the same
/// column started stress-free, which the second run reproduces within 1 %: the 1-D solution
/// of a confined column under its weight), and every element keeps σ_h/σ_v = K₀ and
/// σ_v = −ρ g d at its centroid's depth.
#[test]
fn geostatic_soil_carries_its_weight_without_moving() {
    use fe_engine::material::{DpMatch, DruckerPrager, StrainMeasure};
    use fe_engine::model::InitialStress;
    let (rho, g, e, nu, phi) = (1600.0, 9.81, 22e6, 0.25, 29f64.to_radians());
    let mat = SolidMaterial::DruckerPrager(DruckerPrager {
        young: e,
        poisson: nu,
        cohesion: 1.72e3,
        friction_angle: phi,
        dilatancy_angle: phi,
        dilation_limit: f64::INFINITY,
        matching: DpMatch::PlaneStrain,
        density: rho,
        strain: StrainMeasure::Logarithmic,
    });
    let k0 = 1.0 - phi.sin();
    let depth = 0.7;
    let zs = [-0.7, -0.45, -0.28, -0.16, -0.08, -0.04, 0.0];
    let column = |geostatic: bool| {
        let l = linspace(0.0, 0.2, 3);
        let mut model = Model::new(Mesh::hex_grid(&l, &l, &zs, "soil"));
        model.add_section(Section::solid("soil", mat.clone()));
        model.fix("zmin", &[0, 1, 2]).unwrap();
        for (set, c) in [("xmin", 0), ("xmax", 0), ("ymin", 1), ("ymax", 1)] {
            model.fix(set, &[c]).unwrap();
        }
        let amplitude = if geostatic {
            Amplitude::Constant
        } else {
            Amplitude::ramp()
        };
        model.loads.push(Load::Gravity {
            acceleration: [0.0, 0.0, -g],
            amplitude,
        });
        if geostatic {
            model.initial_stress.push(InitialStress {
                block: "soil".into(),
                vertical: 2,
                surface: 0.0,
                unit_weight: rho * g,
                k0,
            });
        }
        let mut sim = Simulation::new(model, SolverOptions::default()).unwrap();
        sim.solve_static(&StaticStep::increments(1.0, 2), |_| Ok(())).unwrap();
        sim
    };
    let m_oed = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let settlement = rho * g * depth * depth / (2.0 * m_oed);
    let top = |s: &Simulation| s.state.u.chunks(3).map(|u| u[2]).fold(0.0, f64::min);
    let free = column(false);
    assert!(
        (-top(&free) / settlement - 1.0).abs() < 0.01,
        "stress-free column settles {:.4e} m, 1-D {settlement:.4e} m",
        -top(&free)
    );
    let sim = column(true);
    let umax = sim.state.u.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(umax < 1e-6 * settlement, "the geostatic column moved {umax:.3e} m");
    let mesh = &sim.model.mesh;
    let b = &mesh.blocks[0];
    for (el, (s, _)) in sim.element_stress(0).iter().enumerate() {
        let zc = b.element(el).iter().map(|&n| mesh.nodes[n][2]).sum::<f64>() / 8.0;
        let sv = -rho * g * -zc;
        assert!(
            (s[2] - sv).abs() < 1e-9 * rho * g * depth,
            "element {el}: σ_v {} vs {sv}",
            s[2]
        );
        assert!(
            (s[0] - k0 * sv).abs() < 1e-9 * rho * g * depth && (s[1] - k0 * sv).abs() < 1e-9 * rho * g * depth,
            "element {el}: σ_h {} {} vs {}",
            s[0],
            s[1],
            k0 * sv
        );
    }
}

/// A plastic block on a rough rigid floor, pressed and dragged by its top through tables
/// extended before every step (as the rolling rigs' driven nodes are), `n`³ elements.
fn dragged_block(mat: SolidMaterial, n: usize) -> Model {
    let l = linspace(0.0, 0.2, n);
    let mut mesh = Mesh::hex_grid(&l, &l, &l, "b");
    mesh.map_nodes(|x| [x[0], x[1], x[2] - 1e-7]);
    let mut model = Model::new(mesh);
    model.add_section(Section::solid("b", mat));
    model
        .prescribe("zmax", 2, 1.0, Amplitude::Table(vec![(0.0, 0.0)]))
        .unwrap();
    model
        .prescribe("zmax", 0, 1.0, Amplitude::Table(vec![(0.0, 0.0)]))
        .unwrap();
    model.fix("zmax", &[1]).unwrap();
    let law = ContactLaw {
        penalty_normal: 1e10,
        penalty_tangent: 1e8,
        friction: 0.3,
    };
    model
        .contact_rigid(
            "floor",
            "zmin",
            RigidSurface::Plane {
                point: [0.0; 3],
                normal: [0.0, 0.0, 1.0],
                velocity: [0.0; 3],
            },
            law,
        )
        .unwrap();
    // a bottom corner held along x by a spring that `drag` removes after step 3
    model.springs.push(Spring {
        a: 0,
        b: None,
        stiffness: [1e6, 0.0, 0.0],
        damping: [0.0; 3],
    });
    model
}

/// Steps `from + 1 ..= to` of the dragged block: before step k the top's tables get
/// (k, −1 mm k) down and (k, 0.4 mm k) along x, then one increment to t = k; the corner's
/// spring is removed after step 3.
fn drag(sim: &mut Simulation, from: usize, to: usize) {
    for k in from + 1..=to {
        let t = k as f64;
        for (d, v) in [(0, -1e-3 * t), (1, 4e-4 * t)] {
            if let Amplitude::Table(tab) = &mut sim.model.dirichlet[d].amplitude {
                tab.push((t, v));
            }
        }
        let step = StaticStep {
            t_end: t,
            dt: 1.0,
            dt_min: 1e-3,
            dt_max: 1.0,
            tolerance: 1e-10,
            ..Default::default()
        };
        sim.solve_static(&step, |_| Ok(())).unwrap();
        if k == 3 {
            sim.model.springs[0].stiffness = [0.0; 3];
        }
    }
}

/// A run stopped after 3 of 6 steps, stored on disk (the model's loading — its extended
/// tables — and the checkpoint: state, plastic history, contact states) and continued in a
/// simulation built again from the original model, ends bit for bit where the run that was
/// not stopped ends (LU at every solve: nothing else carries over between increments; the
/// spring the first part removed stays removed through the stored loading). The
/// block did yield (its top force is under half the elastic block's), so the plastic history
/// is what the continuation depends on. The stored state does not fit another mesh.
#[test]
fn a_run_continued_from_a_checkpoint_file_ends_where_the_uninterrupted_run_ends() {
    let opts = SolverOptions {
        nonsymmetric: fe_engine::NonsymmetricSolve::LuEverySolve,
        ..Default::default()
    };
    let model = dragged_block(non_associative_sand(), 2);
    let mut whole = Simulation::new(model.clone(), opts.clone()).unwrap();
    drag(&mut whole, 0, 6);
    let mut first = Simulation::new(model.clone(), opts.clone()).unwrap();
    drag(&mut first, 0, 3);
    let dir = std::env::temp_dir().join(format!("fe_engine_ckpt_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("block_run.postcard");
    std::fs::write(
        &file,
        postcard::to_stdvec(&(first.model.loading(), first.checkpoint())).unwrap(),
    )
    .unwrap();
    drop(first);
    let stored: (fe_engine::model::Loading, fe_engine::Checkpoint) =
        postcard::from_bytes(&std::fs::read(&file).unwrap()).unwrap();
    let mut rest = Simulation::new(model.clone(), opts.clone()).unwrap();
    rest.model.set_loading(&stored.0).unwrap();
    rest.fits(&stored.1).unwrap();
    rest.restore(&stored.1).unwrap();
    drag(&mut rest, 3, 6);
    let bytes = |s: &Simulation| postcard::to_stdvec(&s.checkpoint()).unwrap();
    assert!(bytes(&rest) == bytes(&whole), "the continued run differs");
    let top = model.mesh.node_set("zmax").unwrap().to_vec();
    let mut elastic = Simulation::new(dragged_block(le(22e6, 0.25), 2), opts.clone()).unwrap();
    drag(&mut elastic, 0, 6);
    let (fp, fe) = (whole.reaction(&top, 2), elastic.reaction(&top, 2));
    assert!(fp.abs() < 0.5 * fe.abs(), "plastic top force {fp} N, elastic {fe} N");
    let finer = Simulation::new(dragged_block(non_associative_sand(), 3), opts).unwrap();
    let e = finer.fits(&stored.1).unwrap_err();
    assert!(e.contains("81 displacements, the model 192"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
