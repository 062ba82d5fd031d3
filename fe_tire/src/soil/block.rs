//! The 3D soil block under a tire: a structured hex grid, fine (`h_fine`) where the tire touches
//! and rolls, graded to `h_coarse` toward the boundaries; rollers on the sides, fixed base;
//! gravity as nodal forces from the consistent mass (the soil only, so that the tire's own
//! gravity stays a separate choice).

use super::plate::spaced;
use fe_engine::element::SolidGeom;
use fe_engine::error::Result;
use fe_engine::mesh::{ElementKind, Mesh};
use fe_engine::model::{Amplitude, Load, Model};

/// Geometry and mesh of the block. x forward, y lateral (axle), z up; the top at `top_z`.
#[derive(Clone, Debug)]
pub struct BlockSpec {
    /// x extent `[x_min, x_max]` of the block.
    pub x: [f64; 2],
    /// x extent of the fine zone.
    pub x_fine: [f64; 2],
    /// Half width of the block (y ∈ [−w, w], or [0, w] for a half model).
    pub half_width: f64,
    /// Half width of the fine zone.
    pub half_width_fine: f64,
    pub depth: f64,
    /// Depth of the fine zone below the top.
    pub depth_fine: f64,
    pub h_fine: f64,
    /// Growth ratio of the graded elements.
    pub growth: f64,
    /// Height of the top surface.
    pub top_z: f64,
    /// Half model (symmetry plane y = 0, rollers there).
    pub half: bool,
    /// Full block only: the y grid is the half block's mirrored (a node line on the mid-plane,
    /// the fine spacing of the half model) instead of one uniform fine zone across.
    pub mid_line: bool,
}

/// Grid lines `lo … hi` with a uniform fine zone `[f0, f1]` (spacing ≈ h) graded outward.
fn line(lo: f64, f0: f64, f1: f64, hi: f64, h: f64, growth: f64) -> Vec<f64> {
    let nf = ((f1 - f0) / h).round().max(1.0) as usize;
    let hf = (f1 - f0) / nf as f64;
    let mut v = Vec::new();
    if f0 > lo + 1e-9 {
        let left = spaced(0.0, f0 - lo, hf * growth, growth);
        for d in left.iter().rev() {
            v.push(f0 - d);
        }
        v.pop();
    }
    for i in 0..=nf {
        v.push(f0 + hf * i as f64);
    }
    if hi > f1 + 1e-9 {
        let right = spaced(f1, hi, hf * growth, growth);
        v.extend_from_slice(&right[1..]);
    }
    v
}

/// The soil block: mesh with the block `soil`, node sets `soil_xmin … soil_zmax`, `soil_all`,
/// and the top surface `soil_top` (outward normal +z).
pub fn block_mesh(s: &BlockSpec) -> Mesh {
    let xs = line(s.x[0], s.x_fine[0], s.x_fine[1], s.x[1], s.h_fine, s.growth);
    let ys = if s.half {
        line(0.0, 0.0, s.half_width_fine, s.half_width, s.h_fine, s.growth)
    } else if s.mid_line {
        let h = line(0.0, 0.0, s.half_width_fine, s.half_width, s.h_fine, s.growth);
        h.iter().rev().map(|y| -y).chain(h.iter().skip(1).copied()).collect()
    } else {
        line(
            -s.half_width,
            -s.half_width_fine,
            s.half_width_fine,
            s.half_width,
            s.h_fine,
            s.growth,
        )
    };
    let d = line(0.0, 0.0, s.depth_fine, s.depth, s.h_fine, s.growth);
    let mut zs: Vec<f64> = d.iter().map(|v| s.top_z - v).collect();
    zs.reverse();
    let mut m = Mesh::hex_grid(&xs, &ys, &zs, "soil");
    let rename = |k: &str| format!("soil_{k}");
    m.node_sets = std::mem::take(&mut m.node_sets)
        .into_iter()
        .map(|(k, v)| (rename(&k), v))
        .collect();
    let mut surfaces = std::mem::take(&mut m.surfaces);
    m.surfaces
        .insert("soil_top".into(), surfaces.remove("zmax").unwrap_or_default());
    m
}

/// Consistent-mass nodal gravity forces `∫ N_i ρ g dV` of the elements of block `block`
/// (each node once, summed over its elements), pushed as dead nodal loads along −z.
pub fn push_gravity(m: &mut Model, block: &str, density: f64, g: f64, amp: Amplitude) -> Result<f64> {
    let bi = m.mesh.block_index(block)?;
    let b = &m.mesh.blocks[bi];
    let mut f = std::collections::BTreeMap::<usize, f64>::new();
    let mut total = 0.0;
    for e in 0..b.len() {
        let el = b.element(e);
        let x: Vec<[f64; 3]> = el.iter().map(|&n| m.mesh.nodes[n]).collect();
        let geo = SolidGeom::new(ElementKind::Hex8, &x)
            .map_err(|i| fe_engine::FeError::InvalidMesh(format!("soil element {e}: Jacobian {:.3e}", i.det)))?;
        for gp in 0..geo.n_gp {
            for (a, &node) in el.iter().enumerate() {
                let v = geo.n[gp * 8 + a] * geo.w[gp] * density * g;
                *f.entry(node).or_insert(0.0) += v;
                total += v;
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
    Ok(total)
}

/// Rollers on the block's sides and a fixed base.
pub fn support(m: &mut Model, half: bool) -> Result<()> {
    m.fix("soil_zmin", &[0, 1, 2])?;
    m.fix("soil_xmin", &[0])?;
    m.fix("soil_xmax", &[0])?;
    m.fix("soil_ymax", &[1])?;
    m.fix("soil_ymin", &[1])?;
    let _ = half; // the symmetry plane of a half model is the ymin roller
    Ok(())
}
