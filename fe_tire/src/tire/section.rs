//! The axisymmetric cross-section: mesh, parts and materials from a [`TireDescription`].
//!
//! Coordinates `(r, z)`: `r` from the axle, `z` along the axle (the 3D `y` after revolving),
//! mid-plane `z = 0`. The section is built symmetric about the mid-plane:
//!
//! * **crown**: a structured grid of axial *stations* (tread centre to shoulder, mirrored) and
//!   radial *levels* measured from the crown carcass line `r_c(z) = R_c0 − z²/(2 R_cr)`:
//!   level 0 carries the crown carcass (part 9) and the inner belts (11, 12), level 1 the outer
//!   belts (13, 14), level 2 is the tread base, the last level the tread surface. Solids: the
//!   belts' skim rubber between levels 0–1 (`belt_rubber`: the belts' parent sheet of Table 2.3,
//!   E and ν), undertread between levels 1–2 (`undertread_outer`), tread above level 2
//!   except in the full-depth circumferential grooves, tread shoulders in the outer columns
//!   (`tread_shoulder_inner` below level 1, `tread_shoulder` above). Stations are placed at the
//!   groove edges, the tread edge and every belt edge, and subdivided to `axial_element_m`.
//! * **sidewall**: the carcass line from the bead point B to the shoulder junction S (the crown
//!   carcass's outer end), two parabolic arcs meeting with an axial tangent at the maximum
//!   width W; nodes at the part boundaries of the sidewall membranes (Table 2.3 parts 10, 1–8,
//!   from the bead up), each part in `sidewall_elements_per_part` elements.
//! * **bead filler**: Mooney–Rivlin quads on the outer side of the lowest carcass elements,
//!   tapering from `bead_filler_thickness_m` to `bead_filler_top_thickness_m`.
//!
//! Every membrane part is two coincident blocks on the same nodes: `mNN_matrix` (the rubber
//! parent sheet, its mass and the rubber damping) and `mNN_cords` (the two fibre layers, no
//! mass, cord damping). Node sets: `rim` (bead points and the filler's base: fixed to the rigid
//! rim), `crown`, `belt_nodes` (levels 0–1), `tread_nodes` (levels ≥ 2), `band_backing` (level 1),
//! `tread_band` (levels ≥ 1), `sidewall`, `center_top`. Surfaces: `inner` (the cavity, normals
//! into the cavity: a positive pressure inflates), `tread_surface` (every outer face of the
//! crown solids: rib tops, groove walls and bottoms, shoulders) and `sidewall_surface` (outer side of the
//! sidewall above the bead filler, and the filler's outer face).

use super::desc::{Geometry, MembraneLocation, MembranePart, MeshSettings, SolidPart, TireDescription};
use fe_engine::error::FeError;
use fe_engine::material::{LayeredMembrane, LinearElastic, MembraneLayer, MooneyRivlin, SolidMaterial};
use fe_engine::mesh::{Block, Dim, ElementKind, Mesh};
use fe_engine::model::Section;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Mould corrections applied to the nominal shape (the inflated FE tire must have the
/// Table 2.1 dimensions).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mold {
    /// Added to the outer radius of the mould at the crown centre, m.
    pub crown_radius_shift: f64,
    /// Added to the axial half-width of the carcass line at its maximum width, m.
    pub width_shift: f64,
}

/// What a block is.
#[derive(Clone, Debug, PartialEq)]
pub enum PartKind {
    /// A Mooney–Rivlin solid part (`tread`, `tread_shoulder`, `undertread`, `bead_filler`).
    Solid(&'static str),
    /// The rubber parent sheet of membrane part `id`.
    MembraneMatrix(u32),
    /// The fibre layers of membrane part `id`.
    MembraneCords(u32),
    /// The parent sheet of sidewall part `id` as a solid layer.
    SidewallRubber(u32),
}

/// One block of the section.
#[derive(Clone, Debug)]
pub struct PartInfo {
    pub block: String,
    pub kind: PartKind,
    /// Mass density used for the block's mass (0 for the cord blocks).
    pub density: f64,
    /// Membrane thickness (0 for solids).
    pub thickness: f64,
}

/// The built section.
#[derive(Clone, Debug)]
pub struct AxiSection {
    pub mesh: Mesh,
    pub sections: Vec<Section>,
    pub parts: Vec<PartInfo>,
    /// Axial station coordinates (mould), full width, increasing.
    pub stations: Vec<f64>,
    /// Radial level offsets from the crown carcass line.
    pub levels: Vec<f64>,
    /// Sidewall chain nodes, bead → shoulder, on the +z side and on the −z side.
    pub chain_pos: Vec<usize>,
    pub chain_neg: Vec<usize>,
    /// Outer line of the sidewall rubber layer (empty without it), bead → shoulder.
    pub outer_pos: Vec<usize>,
    pub outer_neg: Vec<usize>,
    /// Arc-length fraction of each chain node.
    pub chain_s: Vec<f64>,
    /// Membrane part of each chain element (bead → shoulder).
    pub chain_part: Vec<u32>,
    /// Node at the crown centre on the tread surface.
    pub center_top: usize,
    /// Number of solid elements per block name (for stats).
    pub notes: Vec<String>,
}

fn mr(p: &SolidPart) -> SolidMaterial {
    SolidMaterial::MooneyRivlin(MooneyRivlin::from_poisson(p.c10, p.c01, p.poisson, p.density))
}

/// The transverse modulus of each fibre layer (not in Table 2.3): the thesis's smallest layer
/// modulus, 0.0003 MPa; the parent sheet carries the stiffness across the fibres.
pub const LAYER_TRANSVERSE_MODULUS: f64 = 300.0;

/// Builds the section for a mesh preset and mould correction, in the order of its parts: the
/// crown grid (stations, levels, nodes and solids), the sidewall carcass line and its chain of
/// nodes, the sidewall rubber layer, the bead filler, the membrane elements, the blocks'
/// sections, the surfaces and the node sets.
pub fn build_section(desc: &TireDescription, ms: &MeshSettings, mold: Mold) -> Result<AxiSection, FeError> {
    let g = &desc.geometry;
    let crown = Crown::new(desc, ms, mold)?;
    let ns = crown.stations.len();
    let top = crown.top();
    let mut b = Builder {
        mesh: Mesh::new(Dim::Axisymmetric),
        blocks: BTreeMap::new(),
    };
    let grid = crown.solids(&mut b);
    let center_top = grid[crown.i_center][top]
        .ok_or_else(|| bad("the crown centre has no tread (a groove at the centre line is not supported)".into()))?;
    let s_node = grid[ns - 1][0].unwrap();
    let line = CarcassLine::new(desc, mold, b.mesh.nodes[s_node])?;
    let mut sw = Sidewall::chain(desc, ms, &line, [s_node, grid[0][0].unwrap()], &mut b);
    let solid_sidewall = g.sidewall_parent_as_solid;
    if solid_sidewall {
        sw.rubber_layer(desc, &line, &mut b);
    }
    let filler = BeadFiller::build(desc, ms, &line, &sw, &mut b);
    let mem_blocks = membrane_elements(desc, &crown, &grid, &sw);
    let Builder { mut mesh, blocks } = b;
    let parts = block_sections(desc, blocks, mem_blocks, solid_sidewall, &mut mesh);
    let level_of: BTreeMap<usize, usize> = grid
        .iter()
        .flat_map(|col| col.iter().enumerate().filter_map(|(j, n)| n.map(|n| (n, j))))
        .collect();
    add_surfaces(&mut mesh, &grid, &level_of, &sw, &filler);
    add_node_sets(&mut mesh, &level_of, filler.rim_nodes, &sw, center_top);
    mesh.validate()?;
    let notes = vec![format!(
        "section: {} nodes, {} stations x {} levels in the crown, {} sidewall elements per side, bead filler {} x {}",
        mesh.nodes.len(),
        ns,
        crown.levels.len(),
        sw.s.len() - 1,
        filler.kf,
        ms.bead_filler_elements
    )];
    Ok(AxiSection {
        mesh,
        sections: parts.sections,
        parts: parts.parts,
        stations: crown.stations,
        levels: crown.levels,
        chain_pos: sw.pos,
        chain_neg: sw.neg,
        outer_pos: sw.outer_pos,
        outer_neg: sw.outer_neg,
        chain_s: sw.s,
        chain_part: sw.part,
        center_top,
        notes,
    })
}

/// The error of an invalid section: `tire section: <why>`.
fn bad(m: String) -> FeError {
    FeError::InvalidModel(format!("tire section: {m}"))
}

/// The section under construction: the mesh (its nodes so far) and the quad blocks by name.
struct Builder {
    mesh: Mesh,
    blocks: BTreeMap<String, Block>,
}

impl Builder {
    /// Adds a node at `p`; its number.
    fn node(&mut self, p: [f64; 3]) -> usize {
        let n = self.mesh.nodes.len();
        self.mesh.nodes.push(p);
        n
    }

    /// Adds the quad `q` to block `name` (created on first use), ordered counter-clockwise in
    /// `(r, z)`.
    fn quad(&mut self, name: &str, q: [usize; 4]) {
        let nodes = &self.mesh.nodes;
        let mut a = 0.0;
        for k in 0..4 {
            let (p0, p1) = (nodes[q[k]], nodes[q[(k + 1) % 4]]);
            a += p0[0] * p1[1] - p1[0] * p0[1];
        }
        let q = if a > 0.0 { q } else { [q[0], q[3], q[2], q[1]] };
        self.blocks
            .entry(name.to_string())
            .or_insert_with(|| Block::new(name, ElementKind::Quad4Axi))
            .push(&q);
    }
}

/// The crown grid: axial stations, radial levels from the crown carcass line
/// `r_c(z) = R_c0 − z²/(2 R_cr)`, and the shoulder columns' shape.
struct Crown<'a> {
    g: &'a Geometry,
    /// Axial station coordinates (mould), full width, increasing.
    stations: Vec<f64>,
    /// The grooves' half-width intervals `[a, b]`.
    groove_iv: Vec<(f64, f64)>,
    /// Radial level offsets from the crown carcass line.
    levels: Vec<f64>,
    /// Crown carcass radius at the centre `R_c0`, m.
    rc0: f64,
    /// The station at the centre line.
    i_center: usize,
}

impl<'a> Crown<'a> {
    /// The stations (at the groove edges, the tread edge and every crown membrane's edge,
    /// subdivided to `axial_element_m`, the shoulder column's end last; mirrored) and the levels
    /// (inner belts, outer belts, tread base, `tread_layers` tread levels) for the mould.
    fn new(desc: &'a TireDescription, ms: &MeshSettings, mold: Mold) -> Result<Self, FeError> {
        let g = &desc.geometry;
        let Stations {
            stations,
            groove_iv,
            n_half,
        } = crown_stations(desc, ms)?;
        let nl_tread = ms.tread_layers;
        let mut levels = vec![0.0, g.belt_spacing, g.belt_spacing + g.undertread_thickness];
        for k in 1..=nl_tread {
            levels.push(levels[2] + g.tread_depth * k as f64 / nl_tread as f64);
        }
        let top = levels.len() - 1;
        let r_outer = g.outer_diameter / 2.0 + mold.crown_radius_shift;
        let rc0 = r_outer - levels[top];
        Ok(Crown {
            g,
            stations,
            groove_iv,
            levels,
            rc0,
            i_center: n_half - 1,
        })
    }

    /// The tread surface's level.
    fn top(&self) -> usize {
        self.levels.len() - 1
    }

    /// The crown carcass line's radius at `z`.
    fn rc(&self, z: f64) -> f64 {
        self.rc0 - z * z / (2.0 * self.g.crown_transverse_radius)
    }

    /// The shoulder column's half-width at level `j`.
    fn shoulder_z(&self, j: usize) -> f64 {
        let (g, levels) = (self.g, &self.levels);
        if j <= 2 {
            let f = (levels[j] / levels[2]).min(1.0);
            g.carcass_shoulder_axial + (g.shoulder_axial - g.carcass_shoulder_axial) * f
        } else {
            let f = (levels[j] - levels[2]) / g.tread_depth;
            g.shoulder_axial - 0.3 * (g.shoulder_axial - g.tread_width / 2.0) * f * f
        }
    }

    /// The rounding of the shoulder's outer corner at level `j` (radial drop).
    fn shoulder_drop(&self, j: usize) -> f64 {
        if j <= 2 {
            0.0
        } else {
            let f = (self.levels[j] - self.levels[2]) / self.g.tread_depth;
            self.g.shoulder_drop * f * f
        }
    }

    /// Whether column `c` (between stations `c` and `c + 1`) is a shoulder column.
    fn is_shoulder_col(&self, c: usize) -> bool {
        c == 0 || c == self.stations.len() - 2
    }

    /// The middle of column `c`.
    fn col_mid(&self, c: usize) -> f64 {
        0.5 * (self.stations[c] + self.stations[c + 1])
    }

    /// Whether column `c` is in a groove.
    fn is_groove_col(&self, c: usize) -> bool {
        let zm = self.col_mid(c).abs();
        self.groove_iv.iter().any(|(a, b)| zm > *a && zm < *b)
    }

    /// The position of grid node `(i, j)` (station, level); the outer stations follow the
    /// shoulder's shape.
    fn node_pos(&self, i: usize, j: usize) -> [f64; 3] {
        let (levels, ns) = (&self.levels, self.stations.len());
        if i == 0 || i == ns - 1 {
            let sgn = if i == 0 { -1.0 } else { 1.0 };
            let z = self.shoulder_z(j);
            [self.rc(z) + levels[j] - self.shoulder_drop(j), sgn * z, 0.0]
        } else {
            let z = self.stations[i];
            [self.rc(z) + levels[j], z, 0.0]
        }
    }

    /// The crown's solids, column by column from the −z shoulder and level by level from the
    /// carcass: skim rubber between the belt levels (`belt_rubber`), undertread, tread except
    /// in the grooves, tread shoulders in the outer columns. Their nodes are created as the
    /// solids first use them; the grid of node numbers `[station][level]`.
    fn solids(&self, b: &mut Builder) -> Vec<Vec<Option<usize>>> {
        let (ns, top) = (self.stations.len(), self.top());
        let mut grid: Vec<Vec<Option<usize>>> = vec![vec![None; self.levels.len()]; ns];
        let mut get = |b: &mut Builder, i: usize, j: usize| -> usize {
            if let Some(n) = grid[i][j] {
                return n;
            }
            let n = b.node(self.node_pos(i, j));
            grid[i][j] = Some(n);
            n
        };
        for c in 0..ns - 1 {
            for j in 0..top {
                let name = if self.is_shoulder_col(c) {
                    if j == 0 {
                        "tread_shoulder_inner"
                    } else {
                        "tread_shoulder"
                    }
                } else if j == 0 {
                    "belt_rubber"
                } else if j == 1 {
                    "undertread_outer"
                } else if self.is_groove_col(c) {
                    continue;
                } else {
                    "tread"
                };
                let q = [get(b, c, j), get(b, c, j + 1), get(b, c + 1, j + 1), get(b, c + 1, j)];
                b.quad(name, q);
            }
        }
        grid
    }
}

/// The crown's axial stations (full width, increasing), the grooves' half-width intervals and
/// the number of stations on the half width (centre line included).
struct Stations {
    stations: Vec<f64>,
    groove_iv: Vec<(f64, f64)>,
    n_half: usize,
}

/// The crown's [`Stations`]. A crown membrane must end at or inside the tread edge, outside
/// the grooves, or at the shoulder junction.
fn crown_stations(desc: &TireDescription, ms: &MeshSettings) -> Result<Stations, FeError> {
    let g = &desc.geometry;
    let tread_half = g.tread_width / 2.0;
    let mut breaks: Vec<(f64, bool)> = vec![(0.0, false)]; // (z, next interval is a groove)
    for gr in &desc.grooves {
        breaks.push((gr.center - gr.width / 2.0, true));
        breaks.push((gr.center + gr.width / 2.0, false));
    }
    breaks.push((tread_half, false));
    for m in &desc.membranes {
        if m.location != MembraneLocation::Sidewall {
            let w = m.span[1];
            if (w - g.carcass_shoulder_axial).abs() < 1e-9 {
                continue;
            }
            if w > tread_half + 1e-9 {
                return Err(bad(format!(
                    "membrane {} half-width {w} m lies between the tread edge ({tread_half} m) and the shoulder junction ({} m): a crown part must end at or inside the tread edge, or at the shoulder junction",
                    m.id, g.carcass_shoulder_axial
                )));
            }
            if desc
                .grooves
                .iter()
                .any(|gr| w > gr.center - gr.width / 2.0 + 1e-9 && w < gr.center + gr.width / 2.0 - 1e-9)
            {
                return Err(bad(format!(
                    "membrane {} ends inside a groove (half-width {w} m)",
                    m.id
                )));
            }
            if !breaks.iter().any(|b| (b.0 - w).abs() < 1e-9) {
                // a belt edge inside a rib: a station there, the rib stays a rib
                let groove = false;
                breaks.push((w, groove));
            }
        }
    }
    breaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    // an interval is a groove when its start is a groove start
    let mut half: Vec<f64> = vec![0.0];
    let mut groove_iv: Vec<(f64, f64)> = Vec::new();
    for w in breaks.windows(2) {
        let (a, b) = (w[0].0, w[1].0);
        if b - a < 1e-9 {
            continue;
        }
        let is_groove = desc
            .grooves
            .iter()
            .any(|gr| (gr.center - gr.width / 2.0 - a).abs() < 1e-9);
        let n = if is_groove {
            1
        } else {
            (((b - a) / ms.axial_element) - 1e-6).ceil().max(1.0) as usize
        };
        if is_groove {
            groove_iv.push((a, b));
        }
        for k in 1..=n {
            half.push(a + (b - a) * k as f64 / n as f64);
        }
    }
    // shoulder column end (its z varies with level; the nominal value marks the station)
    half.push(g.shoulder_axial);
    let nh = half.len();
    let mut stations: Vec<f64> = half.iter().rev().map(|z| -z).collect();
    stations.extend_from_slice(&half[1..]);
    Ok(Stations {
        stations,
        groove_iv,
        n_half: nh,
    })
}

/// Segments of the polyline that stands for the sidewall carcass line.
const CARCASS_POLYLINE_SEGMENTS: usize = 2000;

/// The sidewall carcass line from the bead point B to the shoulder junction S (the crown
/// carcass's outer end) as a fine polyline with its arc length, positions by arc-length
/// fraction.
struct CarcassLine {
    poly: Vec<[f64; 2]>,
    arc: Vec<f64>,
    total: f64,
}

impl CarcassLine {
    /// The line B–S plus an axial bulge `sin(π f^q)` that peaks at the maximum-width height
    /// (`f_W^q = ½`); its amplitude gives the nominal half-width `z_W` (the outer surface is the
    /// carcass line plus the rubber layer, solid, or half the membrane), and the mould
    /// correction adds to it. `shoulder` is the node S.
    fn new(desc: &TireDescription, mold: Mold, shoulder: [f64; 3]) -> Result<Self, FeError> {
        let g = &desc.geometry;
        let r_b = g.bead_seat_diameter / 2.0 + g.bead_height;
        let z_b = g.rim_width / 2.0 - g.bead_axial_inset;
        let (r_s, z_s) = (shoulder[0], shoulder[1]);
        let section_height = (g.outer_diameter - g.bead_seat_diameter) / 2.0;
        let r_w = g.bead_seat_diameter / 2.0 + g.max_width_height_fraction * section_height;
        let t_mid = desc
            .membranes
            .iter()
            .find(|m| m.location == MembraneLocation::Sidewall && m.span[0] <= 0.5 && m.span[1] >= 0.5)
            .map(|m| m.thickness)
            .unwrap_or(0.0);
        let z_w =
            g.section_width / 2.0 - if g.sidewall_parent_as_solid { t_mid } else { t_mid / 2.0 } + mold.width_shift;
        if !(r_b < r_w && r_w < r_s) {
            return Err(bad(format!(
                "bead radius {r_b:.4} m, maximum-width radius {r_w:.4} m and shoulder radius {r_s:.4} m must increase"
            )));
        }
        let f_w = (r_w - r_b) / (r_s - r_b);
        let q = 0.5f64.ln() / f_w.ln();
        let z_lin = |f: f64| z_b + (z_s - z_b) * f;
        let bulge = z_w - z_lin(f_w);
        let curve = |r: f64| -> f64 {
            let f = ((r - r_b) / (r_s - r_b)).clamp(0.0, 1.0);
            z_lin(f) + bulge * (PI * f.powf(q)).sin()
        };
        if !(0..=100).all(|k| curve(r_b + (r_s - r_b) * k as f64 / 100.0) > 0.01) {
            return Err(bad(format!(
                "the carcass line crosses the mid-plane (bulge {bulge:.4} m)"
            )));
        }
        let npoly = CARCASS_POLYLINE_SEGMENTS;
        let poly: Vec<[f64; 2]> = (0..=npoly)
            .map(|k| {
                let r = r_b + (r_s - r_b) * k as f64 / npoly as f64;
                [r, curve(r)]
            })
            .collect();
        let mut arc = vec![0.0];
        for w in poly.windows(2) {
            let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            arc.push(arc.last().unwrap() + d);
        }
        let total = *arc.last().unwrap();
        Ok(CarcassLine { poly, arc, total })
    }

    /// The point `(r, z)` at arc-length fraction `s` from the bead.
    fn at(&self, s: f64) -> [f64; 2] {
        let (poly, arc) = (&self.poly, &self.arc);
        let target = s * self.total;
        let k = arc.partition_point(|&a| a < target).clamp(1, CARCASS_POLYLINE_SEGMENTS);
        let f = (target - arc[k - 1]) / (arc[k] - arc[k - 1]).max(1e-300);
        [
            poly[k - 1][0] + f * (poly[k][0] - poly[k - 1][0]),
            poly[k - 1][1] + f * (poly[k][1] - poly[k - 1][1]),
        ]
    }

    /// The unit tangent `(t_r, t_z)` at arc-length fraction `s` (bead → shoulder).
    fn tangent_at(&self, s: f64) -> (f64, f64) {
        let (p0, p1) = (self.at((s - 1e-4).max(0.0)), self.at((s + 1e-4).min(1.0)));
        let (tr, tz) = (p1[0] - p0[0], p1[1] - p0[1]);
        let tn = (tr * tr + tz * tz).sqrt();
        (tr / tn, tz / tn)
    }
}

/// The sidewall: the chain of nodes on the carcass line on both sides and the outer line of its
/// rubber layer (empty without it).
struct Sidewall {
    /// Arc-length fraction of each chain node.
    s: Vec<f64>,
    /// Membrane part of each chain element (bead → shoulder).
    part: Vec<u32>,
    pos: Vec<usize>,
    neg: Vec<usize>,
    outer_pos: Vec<usize>,
    outer_neg: Vec<usize>,
}

impl Sidewall {
    /// Nodes at the part boundaries of the sidewall membranes (from the bead up), each part in
    /// `sidewall_elements_per_part` elements, on the +z and the −z side; the last node on each
    /// side is the crown's (`ends`: the +z and −z shoulder junctions).
    fn chain(desc: &TireDescription, ms: &MeshSettings, line: &CarcassLine, ends: [usize; 2], b: &mut Builder) -> Self {
        let mut sw: Vec<&MembranePart> = desc
            .membranes
            .iter()
            .filter(|m| m.location == MembraneLocation::Sidewall)
            .collect();
        sw.sort_by(|x, y| x.span[0].total_cmp(&y.span[0]));
        let mut chain_s = vec![0.0];
        let mut chain_part = Vec::new();
        for m in &sw {
            let n = ms.sidewall_elements_per_part;
            for k in 1..=n {
                chain_s.push(m.span[0] + (m.span[1] - m.span[0]) * k as f64 / n as f64);
                chain_part.push(m.id);
            }
        }
        let nch = chain_s.len();
        let mut chain_pos = Vec::with_capacity(nch);
        let mut chain_neg = Vec::with_capacity(nch);
        for (k, &s) in chain_s.iter().enumerate() {
            if k == nch - 1 {
                chain_pos.push(ends[0]);
                chain_neg.push(ends[1]);
                continue;
            }
            let p = line.at(s);
            chain_pos.push(b.node([p[0], p[1], 0.0]));
            chain_neg.push(b.node([p[0], -p[1], 0.0]));
        }
        Sidewall {
            s: chain_s,
            part: chain_part,
            pos: chain_pos,
            neg: chain_neg,
            outer_pos: Vec::new(),
            outer_neg: Vec::new(),
        }
    }

    /// The parent sheet of every sidewall part as a solid layer of the part's thickness on the
    /// outer side of the carcass line (blocks `mNN_rubber`): a membrane alone has no bending
    /// stiffness and wrinkles where the hoop stress is compressive, as in the lower sidewall at
    /// 85 psi. A node's layer thickness is the mean of its elements' parts.
    fn rubber_layer(&mut self, desc: &TireDescription, line: &CarcassLine, b: &mut Builder) {
        let nch = self.s.len();
        let part_thickness = |id: u32| desc.membrane(id).map(|m| m.thickness).unwrap_or(0.0);
        let node_thickness: Vec<f64> = (0..nch)
            .map(|k| {
                let mut t = Vec::new();
                if k > 0 {
                    t.push(part_thickness(self.part[k - 1]));
                }
                if k < nch - 1 {
                    t.push(part_thickness(self.part[k]));
                }
                t.iter().sum::<f64>() / t.len() as f64
            })
            .collect();
        for (chain, outer, sgn) in [
            (&self.pos, &mut self.outer_pos, 1.0f64),
            (&self.neg, &mut self.outer_neg, -1.0f64),
        ] {
            for k in 0..nch {
                let (tr, tz) = line.tangent_at(self.s[k]);
                let (nr, nz) = (-tz, tr);
                let base = b.mesh.nodes[chain[k]];
                let d = node_thickness[k];
                outer.push(b.node([base[0] + nr * d, base[1] + sgn * nz * d, 0.0]));
            }
            for e in 0..nch - 1 {
                let q = [chain[e], chain[e + 1], outer[e + 1], outer[e]];
                b.quad(&format!("m{:02}_rubber", self.part[e]), q);
            }
        }
    }

    /// The sidewall's outer lines on the +z and −z sides: the rubber layer's, or the chain.
    fn outer_lines(&self) -> (&[usize], &[usize]) {
        if self.outer_pos.is_empty() {
            (&self.pos, &self.neg)
        } else {
            (&self.outer_pos, &self.outer_neg)
        }
    }
}

/// The bead filler: Mooney–Rivlin quads on the outer side of the lowest sidewall elements.
struct BeadFiller {
    /// The chain node at the filler's top.
    kf: usize,
    /// The bead points and the filler's base (fixed to the rigid rim).
    rim_nodes: Vec<usize>,
}

impl BeadFiller {
    /// `bead_filler_elements` layers on the sidewall's outer line from the bead to the chain
    /// node nearest `bead_filler_span`, tapering from `bead_filler_thickness_m` to
    /// `bead_filler_top_thickness_m` (block `bead_filler`).
    fn build(desc: &TireDescription, ms: &MeshSettings, line: &CarcassLine, sw: &Sidewall, b: &mut Builder) -> Self {
        let g = &desc.geometry;
        let chain_s = &sw.s;
        let kf = chain_s
            .iter()
            .enumerate()
            .min_by(|x, y| {
                (x.1 - g.bead_filler_span)
                    .abs()
                    .total_cmp(&(y.1 - g.bead_filler_span).abs())
            })
            .map(|(k, _)| k)
            .unwrap_or(1)
            .max(1);
        let mut rim_nodes = vec![sw.pos[0], sw.neg[0]];
        if !sw.outer_pos.is_empty() {
            rim_nodes.push(sw.outer_pos[0]);
            rim_nodes.push(sw.outer_neg[0]);
        }
        let nlf = ms.bead_filler_elements;
        let (line_pos, line_neg) = sw.outer_lines();
        for (chain, sgn) in [(line_pos, 1.0f64), (line_neg, -1.0f64)] {
            // layer nodes: lay[l][k], l = 0 is the line the filler sits on
            let mut lay: Vec<Vec<usize>> = vec![chain[..=kf].to_vec()];
            for l in 1..=nlf {
                let mut row = Vec::new();
                for k in 0..=kf {
                    let s = chain_s[k];
                    let (tr, tz) = line.tangent_at(s);
                    // outward normal on the +z side: (−t_z, t_r)
                    let (nr, nz) = (-tz, tr);
                    let th = g.bead_filler_thickness
                        + (g.bead_filler_top_thickness - g.bead_filler_thickness) * s / chain_s[kf];
                    let d = th * l as f64 / nlf as f64;
                    let base = b.mesh.nodes[chain[k]];
                    row.push(b.node([base[0] + nr * d, base[1] + sgn * nz * d, 0.0]));
                    if k == 0 {
                        rim_nodes.push(*row.last().unwrap());
                    }
                }
                lay.push(row);
            }
            for l in 0..nlf {
                for k in 0..kf {
                    let q = [lay[l][k], lay[l + 1][k], lay[l + 1][k + 1], lay[l][k + 1]];
                    b.quad("bead_filler", q);
                }
            }
        }
        BeadFiller { kf, rim_nodes }
    }
}

/// The membrane elements of each part, by part id in order of first use: the sidewall parts on
/// the chain (+z side, then −z), the crown parts on level 0 (`CrownInner`) or 1 across the
/// columns they span (a part that reaches the shoulder junction spans every column).
fn membrane_elements(
    desc: &TireDescription,
    crown: &Crown,
    grid: &[Vec<Option<usize>>],
    sw: &Sidewall,
) -> Vec<(u32, Vec<[usize; 2]>)> {
    let g = &desc.geometry;
    let nch = sw.s.len();
    let ns = crown.stations.len();
    let mut mem_blocks: Vec<(u32, Vec<[usize; 2]>)> = Vec::new();
    let mut add_mem = |id: u32, e: [usize; 2]| {
        if let Some(b) = mem_blocks.iter_mut().find(|b| b.0 == id) {
            b.1.push(e);
        } else {
            mem_blocks.push((id, vec![e]));
        }
    };
    for chain in [&sw.pos, &sw.neg] {
        for e in 0..nch - 1 {
            add_mem(sw.part[e], [chain[e], chain[e + 1]]);
        }
    }
    for m in desc
        .membranes
        .iter()
        .filter(|m| m.location != MembraneLocation::Sidewall)
    {
        let j = if m.location == MembraneLocation::CrownInner {
            0
        } else {
            1
        };
        let full = (m.span[1] - g.carcass_shoulder_axial).abs() < 1e-9;
        for c in 0..ns - 1 {
            let inside = if full {
                true
            } else {
                !crown.is_shoulder_col(c) && crown.col_mid(c).abs() < m.span[1]
            };
            if inside {
                add_mem(m.id, [grid[c][j].unwrap(), grid[c + 1][j].unwrap()]);
            }
        }
    }
    mem_blocks
}

/// The sections and part records of the blocks, in the mesh's block order.
#[derive(Default)]
struct Parts {
    sections: Vec<Section>,
    parts: Vec<PartInfo>,
}

impl Parts {
    fn push(&mut self, sec: Section, kind: PartKind, density: f64, thickness: f64) {
        self.parts.push(PartInfo {
            block: sec.block.clone(),
            kind,
            density,
            thickness,
        });
        self.sections.push(sec);
    }
}

/// The stiffness-proportional Rayleigh β of the rubber and of the cords (loss factor over
/// `2π f_ref`).
struct RayleighBeta {
    rubber: f64,
    cords: f64,
}

/// Moves the quad blocks (by name) and then the membrane blocks (by part id) into the mesh with
/// their sections: the solids' materials, each membrane part as its parent sheet `mNN_matrix`
/// (unless it is the solid layer `mNN_rubber`) and its cords `mNN_cords`.
fn block_sections(
    desc: &TireDescription,
    blocks: BTreeMap<String, Block>,
    mut mem_blocks: Vec<(u32, Vec<[usize; 2]>)>,
    solid_sidewall: bool,
    mesh: &mut Mesh,
) -> Parts {
    let eta = desc.damping.loss_factor;
    let beta = RayleighBeta {
        rubber: eta / (2.0 * std::f64::consts::PI * desc.damping.reference_frequency),
        cords: desc.damping.cord_loss_factor / (2.0 * std::f64::consts::PI * desc.damping.reference_frequency),
    };
    let mut parts = Parts::default();
    for (name, b) in blocks {
        let (mut sec, kind, density) = solid_block(desc, &name);
        sec.beta = beta.rubber;
        parts.push(sec, kind, density, 0.0);
        mesh.blocks.push(b);
    }
    mem_blocks.sort_by_key(|b| b.0);
    for (id, elems) in mem_blocks {
        membrane_blocks(desc, id, &elems, solid_sidewall, &beta, mesh, &mut parts);
    }
    parts
}

/// The section (without damping), part kind and density of the solid block `name`.
fn solid_block(desc: &TireDescription, name: &str) -> (Section, PartKind, f64) {
    if let Some(id) = name
        .strip_prefix('m')
        .and_then(|r| r.strip_suffix("_rubber"))
        .and_then(|n| n.parse::<u32>().ok())
    {
        // a sidewall part's parent sheet as a solid: Table 2.3's E, ν and ρ (SVK)
        let m = desc.membrane(id).unwrap();
        let sec = Section::solid(
            name,
            SolidMaterial::LinearElastic(LinearElastic {
                young: m.parent_young.max(1.0),
                poisson: m.parent_poisson,
                density: m.density,
            }),
        );
        return (sec, PartKind::SidewallRubber(id), m.density);
    }
    if name == "belt_rubber" {
        // the rubber between the two belt levels: the belts' own parent sheet (Table 2.3,
        // parts 11–14: E, ν), with the undertread's density (its volume is rubber)
        let belts: Vec<&MembranePart> = desc
            .membranes
            .iter()
            .filter(|m| m.location != MembraneLocation::Sidewall && m.layer2_young > 1e9)
            .collect();
        let (e, nu) = if belts.is_empty() {
            (
                3.0 * 2.0 * (desc.undertread.c10 + desc.undertread.c01),
                desc.undertread.poisson,
            )
        } else {
            (
                belts.iter().map(|m| m.parent_young).sum::<f64>() / belts.len() as f64,
                belts.iter().map(|m| m.parent_poisson).sum::<f64>() / belts.len() as f64,
            )
        };
        let sec = Section::solid(
            name,
            SolidMaterial::LinearElastic(LinearElastic {
                young: e,
                poisson: nu,
                density: desc.undertread.density,
            }),
        );
        return (sec, PartKind::Solid("belt_rubber"), desc.undertread.density);
    }
    let (key, p): (&'static str, &SolidPart) = match name {
        "tread" => ("tread", &desc.tread),
        "tread_shoulder" | "tread_shoulder_inner" => ("tread_shoulder", &desc.tread_shoulder),
        "undertread_outer" => ("undertread", &desc.undertread),
        _ => ("bead_filler", &desc.bead_filler),
    };
    (Section::solid(name, mr(p)), PartKind::Solid(key), p.density)
}

/// Membrane part `id`'s blocks on the elements `elems`: the parent sheet `mNN_matrix` (rubber
/// damping; not when the sheet is the solid layer `mNN_rubber` or has no modulus) and the two
/// fibre layers `mNN_cords` (cord damping; the part's mass when it has no parent sheet).
fn membrane_blocks(
    desc: &TireDescription,
    id: u32,
    elems: &[[usize; 2]],
    solid_sidewall: bool,
    beta: &RayleighBeta,
    mesh: &mut Mesh,
    parts: &mut Parts,
) {
    let m = desc.membrane(id).unwrap();
    let a0 = m.reference_angle_deg.to_radians();
    let as_solid = solid_sidewall && m.location == MembraneLocation::Sidewall;
    let layer = |angle: f64, e1: f64| MembraneLayer {
        angle,
        e1,
        e2: LAYER_TRANSVERSE_MODULUS,
        g12: m.layer_shear,
        thickness: m.thickness,
    };
    let cords = LayeredMembrane {
        parent_young: 0.0,
        parent_poisson: m.parent_poisson,
        thickness: m.thickness,
        density: if m.parent_young > 0.0 || as_solid {
            0.0
        } else {
            m.density
        },
        layers: vec![
            layer(a0, m.layer1_young),
            layer(a0 + std::f64::consts::FRAC_PI_2, m.layer2_young),
        ],
    };
    let block = |name: &str| {
        let mut b = Block::new(name, ElementKind::MembraneAxi2);
        for e in elems {
            b.push(e);
        }
        b
    };
    if as_solid {
        // the parent sheet is the solid block `mNN_rubber`; the cords carry no mass
    } else if m.parent_young > 0.0 {
        let matrix = LayeredMembrane {
            parent_young: m.parent_young,
            parent_poisson: m.parent_poisson,
            thickness: m.thickness,
            density: m.density,
            layers: vec![],
        };
        let name = format!("m{id:02}_matrix");
        mesh.blocks.push(block(&name));
        let mut sec = Section::membrane(&name, matrix, [0.0; 3]);
        sec.beta = beta.rubber;
        parts.push(sec, PartKind::MembraneMatrix(id), m.density, m.thickness);
    }
    let name = format!("m{id:02}_cords");
    mesh.blocks.push(block(&name));
    let density = cords.density;
    let mut sec = Section::membrane(&name, cords, [0.0; 3]);
    sec.beta = beta.cords;
    parts.push(sec, PartKind::MembraneCords(id), density, m.thickness);
}

/// The surfaces: `inner` (the cavity: +z sidewall up, the crown carcass from +z to −z, −z
/// sidewall down; normals into the cavity), `tread_surface` (every free edge of the crown solids
/// but the carcass level's), `sidewall_surface` (the sidewall's outer line above the bead
/// filler, outward, and the filler's free outer faces).
fn add_surfaces(
    mesh: &mut Mesh,
    grid: &[Vec<Option<usize>>],
    level_of: &BTreeMap<usize, usize>,
    sw: &Sidewall,
    filler: &BeadFiller,
) {
    let (ns, nch, kf) = (grid.len(), sw.s.len(), filler.kf);
    let (chain_pos, chain_neg) = (&sw.pos, &sw.neg);
    let mut inner = Vec::new();
    for e in 0..nch - 1 {
        inner.push(vec![chain_pos[e], chain_pos[e + 1]]);
    }
    for c in (0..ns - 1).rev() {
        inner.push(vec![grid[c + 1][0].unwrap(), grid[c][0].unwrap()]);
    }
    for e in (0..nch - 1).rev() {
        inner.push(vec![chain_neg[e + 1], chain_neg[e]]);
    }
    let mut edge_count: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let quads: Vec<[usize; 4]> = mesh
        .blocks
        .iter()
        .filter(|b| b.kind == ElementKind::Quad4Axi && b.name != "bead_filler" && !b.name.ends_with("_rubber"))
        .flat_map(|b| {
            (0..b.len()).map(move |e| {
                let el = b.element(e);
                [el[0], el[1], el[2], el[3]]
            })
        })
        .collect();
    for q in &quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            *edge_count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut tread_surface = Vec::new();
    for q in &quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            if edge_count[&(a.min(b), a.max(b))] == 1 && !(level_of.get(&a) == Some(&0) && level_of.get(&b) == Some(&0))
            {
                tread_surface.push(vec![a, b]);
            }
        }
    }
    let mut sidewall_surface = Vec::new();
    let (line_pos, line_neg) = sw.outer_lines();
    for (chain, sgn) in [(line_pos, 1.0), (line_neg, -1.0)] {
        for e in kf..nch - 1 {
            // outward: opposite of the inner orientation
            if sgn > 0.0 {
                sidewall_surface.push(vec![chain[e + 1], chain[e]])
            } else {
                sidewall_surface.push(vec![chain[e], chain[e + 1]])
            }
        }
    }
    if let Some(b) = mesh.blocks.iter().find(|b| b.name == "bead_filler") {
        let mut ec: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        for e in 0..b.len() {
            let el = b.element(e);
            for k in 0..4 {
                let (a, c) = (el[k], el[(k + 1) % 4]);
                *ec.entry((a.min(c), a.max(c))).or_insert(0) += 1;
            }
        }
        let chain_set: std::collections::BTreeSet<usize> = line_pos.iter().chain(line_neg).copied().collect();
        let rim_set: std::collections::BTreeSet<usize> = filler.rim_nodes.iter().copied().collect();
        for e in 0..b.len() {
            let el = b.element(e);
            for k in 0..4 {
                let (a, c) = (el[k], el[(k + 1) % 4]);
                let on_chain = chain_set.contains(&a) && chain_set.contains(&c);
                let on_rim = rim_set.contains(&a) && rim_set.contains(&c);
                if ec[&(a.min(c), a.max(c))] == 1 && !on_chain && !on_rim {
                    sidewall_surface.push(vec![a, c]);
                }
            }
        }
    }
    mesh.surfaces.insert("inner".into(), inner);
    mesh.surfaces.insert("tread_surface".into(), tread_surface);
    mesh.surfaces.insert("sidewall_surface".into(), sidewall_surface);
}

/// The node sets: `rim`, `crown` (every crown grid node), `belt_nodes` (levels 0–1),
/// `tread_nodes` (levels ≥ 2), `band_backing` (level 1), `tread_band` (levels ≥ 1), `sidewall`
/// (the chains and the rubber layer's outer lines), `center_top`, `all`.
fn add_node_sets(
    mesh: &mut Mesh,
    level_of: &BTreeMap<usize, usize>,
    mut rim_nodes: Vec<usize>,
    sw: &Sidewall,
    center_top: usize,
) {
    let crown: Vec<usize> = level_of.keys().copied().collect();
    let by_level = |f: &dyn Fn(usize) -> bool| -> Vec<usize> {
        level_of.iter().filter(|(_, j)| f(**j)).map(|(n, _)| *n).collect()
    };
    rim_nodes.sort_unstable();
    rim_nodes.dedup();
    mesh.node_sets.insert("rim".into(), rim_nodes);
    mesh.node_sets.insert("crown".into(), crown);
    mesh.node_sets.insert("belt_nodes".into(), by_level(&|j| j <= 1));
    mesh.node_sets.insert("tread_nodes".into(), by_level(&|j| j >= 2));
    mesh.node_sets.insert("band_backing".into(), by_level(&|j| j == 1));
    mesh.node_sets.insert("tread_band".into(), by_level(&|j| j >= 1));
    let mut sidewall: Vec<usize> = sw
        .pos
        .iter()
        .chain(&sw.neg)
        .chain(&sw.outer_pos)
        .chain(&sw.outer_neg)
        .copied()
        .collect();
    sidewall.sort_unstable();
    mesh.node_sets.insert("sidewall".into(), sidewall);
    mesh.node_sets.insert("center_top".into(), vec![center_top]);
    mesh.node_sets.insert("all".into(), (0..mesh.nodes.len()).collect());
}
