//! Meshes: nodes, element blocks, node sets and surfaces, structured builders and the TOML
//! mesh file reader.
//!
//! Conventions. Coordinates are in metres. In an axisymmetric mesh a node is `(r, z, 0)`.
//! Hex8 nodes follow the VTK order (bottom face 0-1-2-3 counter-clockwise seen from +ζ, then
//! the top face 4-5-6-7). Axisymmetric quads are counter-clockwise in the (r, z) plane.
//! Surface faces are ordered so that the right-hand normal points out of the body.

use crate::error::{FeError, Result};
use serde::Deserialize;
use std::collections::BTreeMap;

/// Space dimension of the analysis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dim {
    /// 3D, three displacement DOFs per node.
    ThreeD,
    /// Axisymmetric about the z (second coordinate) axis: DOFs (u_r, u_z).
    Axisymmetric,
}

impl Dim {
    /// DOFs per node.
    pub fn ndf(self) -> usize {
        match self {
            Dim::ThreeD => 3,
            Dim::Axisymmetric => 2,
        }
    }
}

/// Element topology.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElementKind {
    /// 8-node trilinear hexahedron (3D solid).
    Hex8,
    /// 4-node bilinear axisymmetric quadrilateral (solid of revolution).
    Quad4Axi,
    /// 4-node membrane quadrilateral in 3D (cord/rubber layers).
    Membrane4,
    /// 3-node membrane triangle in 3D.
    Membrane3,
    /// 2-node axisymmetric membrane (a cone frustum of a shell of revolution).
    MembraneAxi2,
}

impl ElementKind {
    pub fn nodes(self) -> usize {
        match self {
            ElementKind::Hex8 => 8,
            ElementKind::Quad4Axi | ElementKind::Membrane4 => 4,
            ElementKind::Membrane3 => 3,
            ElementKind::MembraneAxi2 => 2,
        }
    }

    pub fn dim(self) -> Dim {
        match self {
            ElementKind::Hex8 | ElementKind::Membrane4 | ElementKind::Membrane3 => Dim::ThreeD,
            ElementKind::Quad4Axi | ElementKind::MembraneAxi2 => Dim::Axisymmetric,
        }
    }

    pub fn is_membrane(self) -> bool {
        matches!(
            self,
            ElementKind::Membrane4 | ElementKind::Membrane3 | ElementKind::MembraneAxi2
        )
    }
}

/// A block of elements of one kind (materials are assigned per block).
#[derive(Clone, Debug)]
pub struct Block {
    pub name: String,
    pub kind: ElementKind,
    /// Flat connectivity, `kind.nodes()` entries per element.
    pub conn: Vec<usize>,
}

impl Block {
    pub fn new(name: impl Into<String>, kind: ElementKind) -> Self {
        Self {
            name: name.into(),
            kind,
            conn: Vec::new(),
        }
    }
    pub fn len(&self) -> usize {
        self.conn.len() / self.kind.nodes()
    }
    pub fn is_empty(&self) -> bool {
        self.conn.is_empty()
    }
    pub fn element(&self, e: usize) -> &[usize] {
        let n = self.kind.nodes();
        &self.conn[e * n..(e + 1) * n]
    }
    pub fn push(&mut self, nodes: &[usize]) {
        assert_eq!(nodes.len(), self.kind.nodes());
        self.conn.extend_from_slice(nodes);
    }
}

/// A finite element mesh.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub dim: Dim,
    pub nodes: Vec<[f64; 3]>,
    pub blocks: Vec<Block>,
    pub node_sets: BTreeMap<String, Vec<usize>>,
    /// Surfaces: faces (4 nodes for 3D quads, 3 for triangles, 2 for axisymmetric edges).
    pub surfaces: BTreeMap<String, Vec<Vec<usize>>>,
}

/// Outward faces of a Hex8 (local node numbers).
pub const HEX_FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [3, 0, 4, 7],
];

impl Mesh {
    pub fn new(dim: Dim) -> Self {
        Self {
            dim,
            nodes: Vec::new(),
            blocks: Vec::new(),
            node_sets: BTreeMap::new(),
            surfaces: BTreeMap::new(),
        }
    }

    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Total number of elements.
    pub fn n_elements(&self) -> usize {
        self.blocks.iter().map(|b| b.len()).sum()
    }

    pub fn block_index(&self, name: &str) -> Result<usize> {
        self.blocks
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| FeError::InvalidModel(format!("unknown element block `{name}`")))
    }

    pub fn node_set(&self, name: &str) -> Result<&[usize]> {
        self.node_sets
            .get(name)
            .map(|v| v.as_slice())
            .ok_or_else(|| FeError::InvalidModel(format!("unknown node set `{name}`")))
    }

    pub fn surface(&self, name: &str) -> Result<&[Vec<usize>]> {
        self.surfaces
            .get(name)
            .map(|v| v.as_slice())
            .ok_or_else(|| FeError::InvalidModel(format!("unknown surface `{name}`")))
    }

    /// Nodes of a surface (sorted, unique).
    pub fn surface_nodes(&self, name: &str) -> Result<Vec<usize>> {
        let mut v: Vec<usize> = self.surface(name)?.iter().flatten().copied().collect();
        v.sort_unstable();
        v.dedup();
        Ok(v)
    }

    /// Nodes whose coordinates satisfy `pred`.
    pub fn select_nodes(&self, pred: impl Fn(&[f64; 3]) -> bool) -> Vec<usize> {
        (0..self.nodes.len()).filter(|&i| pred(&self.nodes[i])).collect()
    }

    /// Applies `f` to every node coordinate (mapping a structured grid to a curved shape).
    pub fn map_nodes(&mut self, f: impl Fn([f64; 3]) -> [f64; 3]) {
        for x in self.nodes.iter_mut() {
            *x = f(*x);
        }
    }

    /// Checks connectivity, sets, coordinates and element orientation.
    pub fn validate(&self) -> Result<()> {
        let nn = self.nodes.len();
        for (i, x) in self.nodes.iter().enumerate() {
            if x.iter().any(|c| !c.is_finite()) {
                return Err(FeError::InvalidMesh(format!(
                    "node {i} has a non-finite coordinate {x:?}"
                )));
            }
        }
        for b in &self.blocks {
            let k = b.kind.nodes();
            if b.conn.len() % k != 0 {
                return Err(FeError::InvalidMesh(format!(
                    "block `{}`: connectivity length {} is not a multiple of {k} ({:?})",
                    b.name,
                    b.conn.len(),
                    b.kind
                )));
            }
            if b.kind.dim() != self.dim {
                return Err(FeError::InvalidMesh(format!(
                    "block `{}`: {:?} elements in a {:?} mesh",
                    b.name, b.kind, self.dim
                )));
            }
            for e in 0..b.len() {
                let el = b.element(e);
                for &n in el {
                    if n >= nn {
                        return Err(FeError::InvalidMesh(format!(
                            "block `{}` element {e}: node {n} does not exist (mesh has {nn} nodes)",
                            b.name
                        )));
                    }
                }
                let mut s = el.to_vec();
                s.sort_unstable();
                s.dedup();
                if s.len() != el.len() && b.kind != ElementKind::Hex8 {
                    return Err(FeError::InvalidMesh(format!(
                        "block `{}` element {e}: repeated node in {el:?}",
                        b.name
                    )));
                }
                if let Some(det) = self.orientation(b.kind, el)
                    && (det.is_nan() || det <= 0.0)
                {
                    return Err(FeError::InvalidMesh(format!(
                        "block `{}` element {e}: non-positive Jacobian ({det:.3e}) — wrong node order or degenerate element",
                        b.name
                    )));
                }
            }
        }
        for (name, set) in &self.node_sets {
            if let Some(&n) = set.iter().find(|&&n| n >= nn) {
                return Err(FeError::InvalidMesh(format!(
                    "node set `{name}`: node {n} does not exist"
                )));
            }
        }
        for (name, faces) in &self.surfaces {
            for f in faces {
                let ok = match self.dim {
                    Dim::ThreeD => f.len() == 3 || f.len() == 4,
                    Dim::Axisymmetric => f.len() == 2,
                };
                if !ok {
                    return Err(FeError::InvalidMesh(format!(
                        "surface `{name}`: face {f:?} has the wrong number of nodes"
                    )));
                }
                if let Some(&n) = f.iter().find(|&&n| n >= nn) {
                    return Err(FeError::InvalidMesh(format!(
                        "surface `{name}`: node {n} does not exist"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Signed Jacobian of a solid element at its centre (None for membranes).
    fn orientation(&self, kind: ElementKind, el: &[usize]) -> Option<f64> {
        match kind {
            ElementKind::Hex8 => {
                let x = |a: usize| nalgebra::Vector3::from(self.nodes[el[a]]);
                // centre Jacobian columns
                let dxi = (x(1) - x(0) + x(2) - x(3) + x(5) - x(4) + x(6) - x(7)) * 0.25;
                let deta = (x(3) - x(0) + x(2) - x(1) + x(7) - x(4) + x(6) - x(5)) * 0.25;
                let dzeta = (x(4) - x(0) + x(5) - x(1) + x(6) - x(2) + x(7) - x(3)) * 0.25;
                Some(dxi.cross(&deta).dot(&dzeta))
            }
            ElementKind::Quad4Axi => {
                let p = |a: usize| self.nodes[el[a]];
                // twice the signed area of the quad (shoelace)
                let mut a = 0.0;
                for k in 0..4 {
                    let (p0, p1) = (p(k), p((k + 1) % 4));
                    a += p0[0] * p1[1] - p1[0] * p0[1];
                }
                let rmin = el.iter().map(|&n| self.nodes[n][0]).fold(f64::INFINITY, f64::min);
                if rmin < 0.0 {
                    return Some(-1.0);
                }
                Some(a)
            }
            _ => None,
        }
    }

    /// Structured hex grid on the tensor product of coordinate lines `xs × ys × zs`.
    /// Creates node sets and outward surfaces `xmin, xmax, ymin, ymax, zmin, zmax` and the
    /// block `name`.
    pub fn hex_grid(xs: &[f64], ys: &[f64], zs: &[f64], name: &str) -> Self {
        let (nx, ny, nz) = (xs.len(), ys.len(), zs.len());
        let id = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
        let mut m = Mesh::new(Dim::ThreeD);
        for &z in zs {
            for &y in ys {
                for &x in xs {
                    m.nodes.push([x, y, z]);
                }
            }
        }
        let mut b = Block::new(name, ElementKind::Hex8);
        let mut faces: BTreeMap<String, Vec<Vec<usize>>> = BTreeMap::new();
        for k in 0..nz - 1 {
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    let el = [
                        id(i, j, k),
                        id(i + 1, j, k),
                        id(i + 1, j + 1, k),
                        id(i, j + 1, k),
                        id(i, j, k + 1),
                        id(i + 1, j, k + 1),
                        id(i + 1, j + 1, k + 1),
                        id(i, j + 1, k + 1),
                    ];
                    b.push(&el);
                    let fsel = |f: usize| HEX_FACES[f].iter().map(|&a| el[a]).collect::<Vec<_>>();
                    if k == 0 {
                        faces.entry("zmin".into()).or_default().push(fsel(0));
                    }
                    if k == nz - 2 {
                        faces.entry("zmax".into()).or_default().push(fsel(1));
                    }
                    if j == 0 {
                        faces.entry("ymin".into()).or_default().push(fsel(2));
                    }
                    if i == nx - 2 {
                        faces.entry("xmax".into()).or_default().push(fsel(3));
                    }
                    if j == ny - 2 {
                        faces.entry("ymax".into()).or_default().push(fsel(4));
                    }
                    if i == 0 {
                        faces.entry("xmin".into()).or_default().push(fsel(5));
                    }
                }
            }
        }
        m.blocks.push(b);
        m.surfaces = faces;
        let sel = |f: &dyn Fn(usize, usize, usize) -> bool| {
            let mut v = Vec::new();
            for k in 0..nz {
                for j in 0..ny {
                    for i in 0..nx {
                        if f(i, j, k) {
                            v.push(id(i, j, k));
                        }
                    }
                }
            }
            v
        };
        m.node_sets.insert("xmin".into(), sel(&|i, _, _| i == 0));
        m.node_sets.insert("xmax".into(), sel(&|i, _, _| i == nx - 1));
        m.node_sets.insert("ymin".into(), sel(&|_, j, _| j == 0));
        m.node_sets.insert("ymax".into(), sel(&|_, j, _| j == ny - 1));
        m.node_sets.insert("zmin".into(), sel(&|_, _, k| k == 0));
        m.node_sets.insert("zmax".into(), sel(&|_, _, k| k == nz - 1));
        m.node_sets.insert("all".into(), (0..m.nodes.len()).collect());
        m
    }

    /// Structured axisymmetric quad grid on `rs × zs` (r ≥ 0), with node sets and outward
    /// edge surfaces `rmin, rmax, zmin, zmax`.
    pub fn axi_grid(rs: &[f64], zs: &[f64], name: &str) -> Self {
        let (nr, nz) = (rs.len(), zs.len());
        let id = |i: usize, j: usize| i + nr * j;
        let mut m = Mesh::new(Dim::Axisymmetric);
        for &z in zs {
            for &r in rs {
                m.nodes.push([r, z, 0.0]);
            }
        }
        let mut b = Block::new(name, ElementKind::Quad4Axi);
        let mut faces: BTreeMap<String, Vec<Vec<usize>>> = BTreeMap::new();
        for j in 0..nz - 1 {
            for i in 0..nr - 1 {
                let el = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                b.push(&el);
                if j == 0 {
                    faces.entry("zmin".into()).or_default().push(vec![el[0], el[1]]);
                }
                if i == nr - 2 {
                    faces.entry("rmax".into()).or_default().push(vec![el[1], el[2]]);
                }
                if j == nz - 2 {
                    faces.entry("zmax".into()).or_default().push(vec![el[2], el[3]]);
                }
                if i == 0 {
                    faces.entry("rmin".into()).or_default().push(vec![el[3], el[0]]);
                }
            }
        }
        m.blocks.push(b);
        m.surfaces = faces;
        m.node_sets.insert("rmin".into(), (0..nz).map(|j| id(0, j)).collect());
        m.node_sets
            .insert("rmax".into(), (0..nz).map(|j| id(nr - 1, j)).collect());
        m.node_sets.insert("zmin".into(), (0..nr).map(|i| id(i, 0)).collect());
        m.node_sets
            .insert("zmax".into(), (0..nr).map(|i| id(i, nz - 1)).collect());
        m.node_sets.insert("all".into(), (0..m.nodes.len()).collect());
        m
    }

    /// Structured membrane grid on `us × vs` mapped through `f(u, v) -> x` (quads).
    /// Node sets `umin, umax, vmin, vmax`; the block's faces are also registered as the
    /// surface `name` (normal `∂x/∂u × ∂x/∂v`).
    pub fn membrane_grid(us: &[f64], vs: &[f64], name: &str, f: impl Fn(f64, f64) -> [f64; 3]) -> Self {
        let (nu, nv) = (us.len(), vs.len());
        let id = |i: usize, j: usize| i + nu * j;
        let mut m = Mesh::new(Dim::ThreeD);
        for &v in vs {
            for &u in us {
                m.nodes.push(f(u, v));
            }
        }
        let mut b = Block::new(name, ElementKind::Membrane4);
        let mut faces = Vec::new();
        for j in 0..nv - 1 {
            for i in 0..nu - 1 {
                let el = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                b.push(&el);
                faces.push(el.to_vec());
            }
        }
        m.blocks.push(b);
        m.surfaces.insert(name.into(), faces);
        m.node_sets.insert("umin".into(), (0..nv).map(|j| id(0, j)).collect());
        m.node_sets
            .insert("umax".into(), (0..nv).map(|j| id(nu - 1, j)).collect());
        m.node_sets.insert("vmin".into(), (0..nu).map(|i| id(i, 0)).collect());
        m.node_sets
            .insert("vmax".into(), (0..nu).map(|i| id(i, nv - 1)).collect());
        m.node_sets.insert("all".into(), (0..m.nodes.len()).collect());
        m
    }

    /// Appends another mesh (node numbers of `other` are shifted; names must not clash).
    /// Returns the node offset.
    pub fn append(&mut self, other: &Mesh) -> Result<usize> {
        if other.dim != self.dim {
            return Err(FeError::InvalidMesh(
                "cannot append meshes of different dimension".into(),
            ));
        }
        let off = self.nodes.len();
        self.nodes.extend_from_slice(&other.nodes);
        for b in &other.blocks {
            if self.blocks.iter().any(|c| c.name == b.name) {
                return Err(FeError::InvalidMesh(format!("duplicate block name `{}`", b.name)));
            }
            let mut nb = b.clone();
            nb.conn.iter_mut().for_each(|n| *n += off);
            self.blocks.push(nb);
        }
        for (k, v) in &other.node_sets {
            let e = self.node_sets.entry(k.clone()).or_default();
            e.extend(v.iter().map(|n| n + off));
        }
        for (k, v) in &other.surfaces {
            let e = self.surfaces.entry(k.clone()).or_default();
            e.extend(v.iter().map(|f| f.iter().map(|n| n + off).collect()));
        }
        Ok(off)
    }

    /// Outward boundary faces of the Hex8 blocks (faces used by one element only).
    pub fn boundary_faces(&self) -> Vec<Vec<usize>> {
        let mut count: std::collections::HashMap<[usize; 4], (usize, Vec<usize>)> = std::collections::HashMap::new();
        for b in self.blocks.iter().filter(|b| b.kind == ElementKind::Hex8) {
            for e in 0..b.len() {
                let el = b.element(e);
                for f in HEX_FACES {
                    let face: Vec<usize> = f.iter().map(|&a| el[a]).collect();
                    let mut key = [face[0], face[1], face[2], face[3]];
                    key.sort_unstable();
                    let ent = count.entry(key).or_insert((0, face));
                    ent.0 += 1;
                }
            }
        }
        let mut v: Vec<Vec<usize>> = count.into_values().filter(|(c, _)| *c == 1).map(|(_, f)| f).collect();
        v.sort();
        v
    }

    /// Parses a TOML mesh file (see `ENGINE.md` for the format); `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct BlockFile {
            name: String,
            kind: ElementKind,
            elements: Vec<Vec<usize>>,
        }
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct MeshFile {
            dim: Dim,
            nodes: Vec<Vec<f64>>,
            blocks: Vec<BlockFile>,
            #[serde(default)]
            node_sets: BTreeMap<String, Vec<usize>>,
            #[serde(default)]
            surfaces: BTreeMap<String, Vec<Vec<usize>>>,
        }
        let mf: MeshFile = toml::from_str(text).map_err(|e| FeError::Input {
            file: file.into(),
            message: e.to_string().replace('\n', " "),
        })?;
        let mut m = Mesh::new(mf.dim);
        for (i, x) in mf.nodes.iter().enumerate() {
            let want = match mf.dim {
                Dim::ThreeD => 3,
                Dim::Axisymmetric => 2,
            };
            if x.len() != want {
                return Err(FeError::Input {
                    file: file.into(),
                    message: format!("nodes[{i}] has {} coordinates, expected {want}", x.len()),
                });
            }
            m.nodes.push([x[0], x[1], if want == 3 { x[2] } else { 0.0 }]);
        }
        for bf in mf.blocks {
            let mut b = Block::new(bf.name.clone(), bf.kind);
            for (e, el) in bf.elements.iter().enumerate() {
                if el.len() != bf.kind.nodes() {
                    return Err(FeError::Input {
                        file: file.into(),
                        message: format!(
                            "block `{}` element {e} has {} nodes, a {:?} needs {}",
                            bf.name,
                            el.len(),
                            bf.kind,
                            bf.kind.nodes()
                        ),
                    });
                }
                b.push(el);
            }
            m.blocks.push(b);
        }
        m.node_sets = mf.node_sets;
        m.surfaces = mf.surfaces;
        m.validate().map_err(|e| FeError::Input {
            file: file.into(),
            message: e.to_string(),
        })?;
        Ok(m)
    }

    /// Reads a TOML mesh file.
    pub fn from_toml_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| FeError::Input {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }
}

/// Result of [`Mesh::revolve`].
#[derive(Clone, Debug)]
pub struct Revolved {
    pub mesh: Mesh,
    /// `node_map[k][n]`: 3D node of axisymmetric node `n` at angle index `k`.
    pub node_map: Vec<Vec<usize>>,
    /// The angles (rad).
    pub angles: Vec<f64>,
}

impl Revolved {
    /// Maps an axisymmetric displacement field `(u_r, u_z)` per node to the 3D mesh.
    pub fn displacements(&self, u_axi: &[f64]) -> Vec<f64> {
        let mut u = vec![0.0; self.mesh.n_nodes() * 3];
        for (k, map) in self.node_map.iter().enumerate() {
            let th = self.angles[k];
            for (n, &m) in map.iter().enumerate() {
                let (ur, uz) = (u_axi[2 * n], u_axi[2 * n + 1]);
                u[3 * m] = ur * th.cos();
                u[3 * m + 1] = uz;
                u[3 * m + 2] = ur * th.sin();
            }
        }
        u
    }
}

impl Mesh {
    /// Revolves an axisymmetric mesh `(r, z)` about its axis into 3D: `x = r cos θ`, `y = z`
    /// (the axle), `z = r sin θ`, at the given angles (increasing). With `closed = true` the
    /// last sector joins the first (the angles then must not repeat 0 and 2π). Quad4Axi
    /// blocks become Hex8, MembraneAxi2 become Membrane4 (same block names); node sets are
    /// revolved; edge surfaces become quad faces (outward normals kept), and the sector
    /// boundary faces of `closed = false` meshes are added as `theta_min` / `theta_max`.
    pub fn revolve(&self, angles: &[f64], closed: bool) -> Result<Revolved> {
        if self.dim != Dim::Axisymmetric {
            return Err(FeError::InvalidMesh("revolve needs an axisymmetric mesh".into()));
        }
        if angles.len() < 2
            || angles
                .windows(2)
                .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(FeError::InvalidMesh("revolve: the angles must increase".into()));
        }
        let nn = self.nodes.len();
        let na = angles.len();
        let mut out = Mesh::new(Dim::ThreeD);
        let mut node_map = vec![vec![0usize; nn]; na];
        // nodes on the axis (r = 0) are shared by all angles
        let mut axis_node = vec![None; nn];
        for (k, &th) in angles.iter().enumerate() {
            for (n, x) in self.nodes.iter().enumerate() {
                if x[0] == 0.0 {
                    if let Some(m) = axis_node[n] {
                        node_map[k][n] = m;
                        continue;
                    }
                    axis_node[n] = Some(out.nodes.len());
                }
                node_map[k][n] = out.nodes.len();
                out.nodes.push([x[0] * th.cos(), x[1], x[0] * th.sin()]);
            }
        }
        let sectors = if closed { na } else { na - 1 };
        let next = |k: usize| (k + 1) % na;
        for b in &self.blocks {
            let kind = match b.kind {
                ElementKind::Quad4Axi => ElementKind::Hex8,
                ElementKind::MembraneAxi2 => ElementKind::Membrane4,
                other => {
                    return Err(FeError::InvalidMesh(format!(
                        "revolve: block `{}` has {other:?} elements",
                        b.name
                    )));
                }
            };
            let mut nb = Block::new(b.name.clone(), kind);
            for e in 0..b.len() {
                let el = b.element(e);
                for k in 0..sectors {
                    let (m0, m1) = (&node_map[k], &node_map[next(k)]);
                    if kind == ElementKind::Hex8 {
                        nb.push(&[
                            m0[el[0]], m0[el[1]], m0[el[2]], m0[el[3]], m1[el[0]], m1[el[1]], m1[el[2]], m1[el[3]],
                        ]);
                    } else {
                        nb.push(&[m0[el[0]], m0[el[1]], m1[el[1]], m1[el[0]]]);
                    }
                }
            }
            out.blocks.push(nb);
        }
        for (name, set) in &self.node_sets {
            let mut v: Vec<usize> = node_map.iter().flat_map(|m| set.iter().map(move |&n| m[n])).collect();
            v.sort_unstable();
            v.dedup();
            out.node_sets.insert(name.clone(), v);
        }
        for (name, faces) in &self.surfaces {
            let mut v = Vec::new();
            for f in faces {
                for k in 0..sectors {
                    let (m0, m1) = (&node_map[k], &node_map[next(k)]);
                    // edge a→b with outward normal (t_z, −t_r) in (r, z): the quad
                    // (a_k, b_k, b_k+1, a_k+1) has the outward right-hand normal
                    v.push(vec![m0[f[0]], m0[f[1]], m1[f[1]], m1[f[0]]]);
                }
            }
            out.surfaces.insert(name.clone(), v);
        }
        if !closed {
            for (label, k, flip) in [("theta_min", 0usize, true), ("theta_max", na - 1, false)] {
                let mut v = Vec::new();
                for b in self.blocks.iter().filter(|b| b.kind == ElementKind::Quad4Axi) {
                    for e in 0..b.len() {
                        let el = b.element(e);
                        let q: Vec<usize> = el.iter().map(|&n| node_map[k][n]).collect();
                        v.push(if flip { vec![q[0], q[3], q[2], q[1]] } else { q });
                    }
                }
                out.surfaces.insert(label.into(), v);
            }
        }
        out.node_sets.insert("all".into(), (0..out.nodes.len()).collect());
        out.validate()?;
        Ok(Revolved {
            mesh: out,
            node_map,
            angles: angles.to_vec(),
        })
    }
}

/// `n + 1` points from `a` to `b` with geometric grading: successive spacings grow by `ratio`.
pub fn graded(a: f64, b: f64, n: usize, ratio: f64) -> Vec<f64> {
    let mut w = Vec::with_capacity(n);
    let mut h = 1.0;
    for _ in 0..n {
        w.push(h);
        h *= ratio;
    }
    let tot: f64 = w.iter().sum();
    let mut x = vec![a];
    let mut acc = 0.0;
    for wi in w {
        acc += wi;
        x.push(a + (b - a) * acc / tot);
    }
    x
}

/// `n + 1` evenly spaced points from `a` to `b`.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_grid_counts_and_faces() {
        let m = Mesh::hex_grid(
            &linspace(0.0, 1.0, 3),
            &linspace(0.0, 1.0, 2),
            &linspace(0.0, 1.0, 1),
            "b",
        );
        assert_eq!(m.n_nodes(), 4 * 3 * 2);
        assert_eq!(m.n_elements(), 6);
        m.validate().unwrap();
        assert_eq!(m.boundary_faces().len(), 2 * (6 + 3 + 2));
        assert_eq!(m.surface("xmax").unwrap().len(), 2);
    }

    #[test]
    fn revolve_axisymmetric_section_into_hexes() {
        let axi = Mesh::axi_grid(&linspace(1.0, 2.0, 2), &linspace(0.0, 0.5, 1), "s");
        let ang: Vec<f64> = (0..12).map(|k| k as f64 * std::f64::consts::PI / 6.0).collect();
        let r = axi.revolve(&ang, true).unwrap();
        assert_eq!(r.mesh.n_nodes(), 6 * 12);
        assert_eq!(r.mesh.blocks[0].kind, ElementKind::Hex8);
        assert_eq!(r.mesh.n_elements(), 2 * 12);
        // (the Hex8 volume of the revolved ring: `element::tests::revolved_ring_volume`)
        // outward faces: the inner surface normal points to the axis
        let f = &r.mesh.surfaces["rmin"][0];
        let p: Vec<nalgebra::Vector3<f64>> = f.iter().map(|&n| nalgebra::Vector3::from(r.mesh.nodes[n])).collect();
        let nrm = (p[1] - p[0]).cross(&(p[3] - p[0]));
        let c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        assert!(nrm.dot(&nalgebra::Vector3::new(c[0], 0.0, c[2])) < 0.0);
        let u = r.displacements(&[0.1, 0.0].repeat(6));
        assert!((u[3 * r.node_map[3][0]] - 0.1 * (std::f64::consts::PI / 2.0).cos()).abs() < 1e-15);
    }

    #[test]
    fn malformed_mesh_file_names_the_cause() {
        let bad = r#"
dim = "three_d"
nodes = [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,1],[1,0,1],[1,1,1],[0,1,1]]
[[blocks]]
name = "b"
kind = "hex8"
elements = [[0,1,2,3,4,5,6,9]]
"#;
        let e = Mesh::from_toml_str(bad, "bad.toml").unwrap_err().to_string();
        assert!(e.contains("bad.toml") && e.contains("node 9"), "{e}");
        let short = bad.replace("[0,1,2,3,4,5,6,9]", "[0,1,2,3]");
        let e = Mesh::from_toml_str(&short, "s.toml").unwrap_err().to_string();
        assert!(e.contains("4 nodes") && e.contains("Hex8"), "{e}");
        let inverted = bad.replace("[0,1,2,3,4,5,6,9]", "[4,5,6,7,0,1,2,3]");
        let e = Mesh::from_toml_str(&inverted, "i.toml").unwrap_err().to_string();
        assert!(e.contains("Jacobian"), "{e}");
        let garbage = "dim = \"three_d\"\nnodes = [[0,0]]\nblocks = []\n";
        let e = Mesh::from_toml_str(garbage, "g.toml").unwrap_err().to_string();
        assert!(e.contains("nodes[0]"), "{e}");
    }
}
