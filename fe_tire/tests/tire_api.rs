//! The FE tire's construction: description file, section, inflation, 3D model, masses.

use fe_tire::tire::*;
use std::path::PathBuf;

fn tire_file() -> PathBuf {
    tires_dir().join("rhd_315_80r22_5.toml")
}

#[test]
fn build_quick_tire_and_report() {
    let d = TireDescription::from_file(&tire_file()).unwrap();
    let t0 = std::time::Instant::now();
    let tire = FeTire::build(&d, d.inflation_pressure, Fidelity::Quick).unwrap();
    eprintln!(
        "build {:.2} s; r0 {:.5} width {:.5}; mold {:?}",
        t0.elapsed().as_secs_f64(),
        tire.r0,
        tire.section_width,
        tire.mold
    );
    eprintln!("masses {:#?}", tire.masses);
    for n in &tire.notes {
        eprintln!("{n}");
    }
    let t0 = std::time::Instant::now();
    let t3 = tire.model_3d(&Tire3dOptions::default()).unwrap();
    eprintln!(
        "3d {:.2} s; {:?}; bottom {:.5}",
        t0.elapsed().as_secs_f64(),
        t3.stats,
        t3.bottom_z
    );
}

#[test]
#[ignore]
fn dev_load_deflection_unfitted() {
    let mut d = TireDescription::from_file(&tire_file()).unwrap();
    d.geometry.fit_inflated_width = std::env::var("FIT").is_ok();
    if let Ok(v) = std::env::var("MU") {
        d.contact.friction = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("PN") {
        d.contact.penalty_normal = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("PT") {
        d.contact.penalty_tangent = v.parse().unwrap();
    }
    let fid = if std::env::var("FULL").is_ok() {
        Fidelity::Full
    } else {
        Fidelity::Quick
    };
    let tire = FeTire::build(&d, d.inflation_pressure, fid).unwrap();
    eprintln!(
        "r0 {:.5} width {:.5} mass {:.2}",
        tire.r0, tire.section_width, tire.masses.total
    );
    let mut o = TestOptions::new(18911.0, fid);
    o.verbose = true;
    o.out_dir = Some(std::env::temp_dir().join("tire_dev"));
    let r = load_deflection(&tire, &o).unwrap();
    eprintln!("{:?}\n{:?}\n{:?}\n{:.1} s", r.values, r.info, r.mesh, r.wall_time_s);
    for n in &r.notes {
        eprintln!("{n}");
    }
}

#[test]
#[ignore]
fn dev_iteration_cost() {
    let d = TireDescription::from_file(&tire_file()).unwrap();
    for fid in [Fidelity::Quick, Fidelity::Full] {
        let tire = FeTire::build(&d, d.inflation_pressure, fid).unwrap();
        let t0 = std::time::Instant::now();
        let mut t3 = tire.model_3d(&Tire3dOptions::default()).unwrap();
        let t3d = t0.elapsed().as_secs_f64();
        t3.fix_rim().unwrap();
        let mut sim = fe_engine::Simulation::new(t3.model.clone(), fe_engine::SolverOptions::default()).unwrap();
        sim.state.u = t3.u0.clone();
        // perturb: a few Newton iterations from a 1 % pressure change
        sim.model.loads.clear();
        sim.model
            .pressure(
                "inner",
                d.inflation_pressure * 1.01,
                fe_engine::model::Amplitude::Constant,
            )
            .unwrap();
        let t0 = std::time::Instant::now();
        sim.solve_static(
            &fe_engine::StaticStep {
                t_end: 1.0,
                dt: 1.0,
                dt_max: 1.0,
                tolerance: 1e-12,
                ..Default::default()
            },
            |_| Ok(()),
        )
        .unwrap();
        let el = t0.elapsed().as_secs_f64();
        let mut m = t3.model.clone();
        m.contact_rigid("road", "tread_surface", t3.road_plane(0.0), t3.contact_law())
            .unwrap();
        let tb = fe_engine::bench::time_newton_iteration(m, fe_engine::sparse::Ordering::Amd, 1).unwrap();
        eprintln!("split: {tb:?}");
        eprintln!(
            "{fid:?}: {} eq, 3D build {t3d:.2} s, {} iterations, {} assemblies in {el:.2} s -> {:.3} s per iteration",
            sim.n_equations(),
            sim.stats.newton_iterations,
            sim.stats.assemblies,
            el / sim.stats.newton_iterations.max(1) as f64
        );
    }
}

#[test]
#[ignore]
fn dev_section_stresses() {
    use fe_engine::model::{Amplitude, Model};
    let d = TireDescription::from_file(&tire_file()).unwrap();
    let fid = if std::env::var("FULL").is_ok() {
        Fidelity::Full
    } else {
        Fidelity::Quick
    };
    let tire = FeTire::build(&d, d.inflation_pressure, fid).unwrap();
    let sec = &tire.section;
    let mut m = Model::new(sec.mesh.clone());
    for s in &sec.sections {
        m.add_section(s.clone());
    }
    m.fix("rim", &[0, 1]).unwrap();
    m.pressure("inner", d.inflation_pressure, Amplitude::ramp()).unwrap();
    let mut sim = fe_engine::Simulation::new(m, fe_engine::SolverOptions::default()).unwrap();
    sim.state.u = tire.u_inflated.clone();
    sim.state.time = 1.0;
    for (bi, b) in sim.model.mesh.blocks.iter().enumerate() {
        if !b.name.starts_with('m') {
            continue;
        }
        let st = sim.element_stress(bi);
        for (e, se) in st.iter().enumerate().take(b.len()) {
            let el = b.element(e);
            let x = sim.model.mesh.nodes[el[0]];
            let u = sim.displacement(el[0]);
            eprintln!(
                "{:>12} e{e:2} nodes {:?} X ({:.4},{:.4}) u ({:+.4},{:+.4}) N_rr {:10.1} N_zz {:10.1} N_tt {:10.1} N_rz {:10.1}",
                b.name, el, x[0], x[1], u[0], u[1], se.0[0], se.0[1], se.0[2], se.0[3]
            );
        }
    }
    eprintln!("section nodes {}", sec.mesh.n_nodes());
}

#[test]
#[ignore]
fn dev_run() {
    let mut d = TireDescription::from_file(&tire_file()).unwrap();
    if std::env::var("MEMBRANE").is_ok() {
        d.geometry.sidewall_parent_as_solid = false;
    }
    if let Ok(v) = std::env::var("MU") {
        d.contact.friction = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("PN") {
        d.contact.penalty_normal = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("PT") {
        d.contact.penalty_tangent = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("SWE") {
        let f: f64 = v.parse().unwrap();
        for m in d.membranes.iter_mut() {
            if m.id <= 8 || m.id == 10 {
                m.parent_young *= f;
            }
        }
    }
    let fid = if std::env::var("FULL").is_ok() {
        Fidelity::Full
    } else {
        Fidelity::Quick
    };
    let tire = FeTire::build(&d, d.inflation_pressure, fid).unwrap();
    let mut o = TestOptions::new(18911.0, fid);
    o.verbose = true;
    o.out_dir = Some(std::env::temp_dir().join("tire_dev"));
    let which = std::env::var("TEST").unwrap();
    for name in which.split(',') {
        let r = match name {
            "ld" => load_deflection(&tire, &o),
            "fp" => footprint(&tire, &o),
            "mass" => masses(&tire, &o),
            "tread" => tread_only(&tire, &o),
            "tdrop" => tread_drop(&tire, &o),
            "drop" => drop_test(&tire, &o),
            "rot" => rotation(&tire, &o),
            "lat" => lateral(&tire, &o),
            "tilt" => tilt(&tire, &o),
            "spindle" => spindle_lateral(&tire, &o),
            "drum" => drum_slip(&tire, &o),
            "steer" => steering(&tire, &o),
            _ => panic!("unknown {name}"),
        }
        .unwrap();
        eprintln!(
            "== {} ({:.1} s)\nvalues {:?}\ninfo {:?}\nmesh {:?}\nsolver {}",
            r.test, r.wall_time_s, r.values, r.info, r.mesh, r.solver
        );
        for n in &r.notes {
            eprintln!("  {n}");
        }
        if std::env::var("CURVES").is_ok() {
            for c in &r.curves {
                eprintln!(
                    "  curve {}: {:?} / {:?}",
                    c.name,
                    c.x.iter().map(|v| (v * 1e4).round() / 1e4).collect::<Vec<_>>(),
                    c.y.iter().map(|v| v.round()).collect::<Vec<_>>()
                );
            }
        }
        for t in &r.targets {
            eprintln!(
                "  target {:?}: {} samples, t {:.3}..{:.3}",
                t.test,
                t.time.len(),
                t.time[0],
                t.time.last().unwrap()
            );
        }
    }
}

#[test]
#[ignore]
fn dev_nodes() {
    let d = TireDescription::from_file(&tire_file()).unwrap();
    let tire = FeTire::build(&d, d.inflation_pressure, Fidelity::Quick).unwrap();
    let sec = &tire.section;
    let nn = sec.mesh.n_nodes();
    for n3 in std::env::var("NODES")
        .unwrap()
        .split(',')
        .map(|v| v.parse::<usize>().unwrap())
    {
        let n = n3 % nn;
        let sets: Vec<&String> = sec
            .mesh
            .node_sets
            .iter()
            .filter(|(k, v)| k.as_str() != "all" && v.contains(&n))
            .map(|(k, _)| k)
            .collect();
        let blocks: Vec<&String> = sec
            .mesh
            .blocks
            .iter()
            .filter(|b| b.conn.contains(&n))
            .map(|b| &b.name)
            .collect();
        eprintln!(
            "3D node {n3}: angle index {}, section node {n} at {:?}, sets {sets:?}, blocks {blocks:?}",
            n3 / nn,
            sec.mesh.nodes[n]
        );
    }
}
