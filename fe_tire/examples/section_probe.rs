//! The inflated axisymmetric section for diagnosis.
//!
//! `cargo run --release -p fe_tire --example section_probe -- stresses [--full]`: the stress
//! resultants (N_rr, N_zz, N_θθ, N_rz, N/m) of every membrane element of the inflated section, with
//! its first node's position and displacement (m).
//!
//! `cargo run --release -p fe_tire --example section_probe -- nodes N[,N…] [--full]`: for node
//! numbers of the revolved 3D mesh (Quick by default), the hoop-angle index, the section node,
//! its position and the node sets and blocks it is in.
//!
//! Both on the uncalibrated tire unless `--tire FILE`.

use fe_engine::model::{Amplitude, Model};
use fe_tire::tire::*;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut what: Option<String> = None;
    let mut nodes: Vec<usize> = Vec::new();
    let mut fidelity = Fidelity::Quick;
    let mut tire_file = tires_dir().join("rhd_315_80r22_5.toml");
    while let Some(a) = args.next() {
        match a.as_str() {
            "--full" => fidelity = Fidelity::Full,
            "--tire" => tire_file = args.next().unwrap_or_else(|| fail("--tire: expected a file")).into(),
            "stresses" => what = Some(a),
            "nodes" => {
                what = Some(a);
                let list = args.next().unwrap_or_else(|| fail("nodes: expected N[,N…]"));
                nodes = list
                    .split(',')
                    .map(|v| v.trim().parse().unwrap_or_else(|_| fail(&format!("node number: {v}"))))
                    .collect();
            }
            s => fail(&format!(
                "unknown argument {s} (stresses | nodes N[,N…], --full, --tire FILE)"
            )),
        }
    }
    let d = TireDescription::from_file(&tire_file).unwrap_or_else(|e| fail(&e.to_string()));
    let tire = FeTire::build(&d, d.inflation_pressure, fidelity).unwrap_or_else(|e| fail(&e.to_string()));
    match what.as_deref() {
        Some("stresses") => membrane_stresses(&tire),
        Some("nodes") => node_lookup(&tire, &nodes),
        _ => fail("name what to print: stresses | nodes N[,N…]"),
    }
}

/// The membrane stress resultants of the inflated section (the inflated state put back on the
/// section's model, rim fixed, pressure on).
fn membrane_stresses(tire: &FeTire) {
    let sec = &tire.section;
    let mut m = Model::new(sec.mesh.clone());
    for s in &sec.sections {
        m.add_section(s.clone());
    }
    m.fix("rim", &[0, 1]).unwrap();
    m.pressure("inner", tire.pressure, Amplitude::ramp()).unwrap();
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
            println!(
                "{:>12} e{e:2} nodes {:?} X ({:.4},{:.4}) u ({:+.4},{:+.4}) N_rr {:10.1} N_zz {:10.1} N_tt {:10.1} N_rz {:10.1}",
                b.name, el, x[0], x[1], u[0], u[1], se.0[0], se.0[1], se.0[2], se.0[3]
            );
        }
    }
    println!("section nodes {}", sec.mesh.n_nodes());
}

/// Where nodes of the revolved mesh come from: the 3D node `n3` is section node `n3 mod n` at
/// hoop-angle index `n3 / n` (`n` section nodes).
fn node_lookup(tire: &FeTire, nodes: &[usize]) {
    let sec = &tire.section;
    let nn = sec.mesh.n_nodes();
    for &n3 in nodes {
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
        println!(
            "3D node {n3}: angle index {}, section node {n} at {:?}, sets {sets:?}, blocks {blocks:?}",
            n3 / nn,
            sec.mesh.nodes[n]
        );
    }
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}
