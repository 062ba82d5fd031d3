//! VTK XML unstructured-grid output (`.vtu`, ASCII) for ParaView, and `.pvd` time series.
//!
//! Written by hand: the `vtkio` crate's current release is a pre-release and its default
//! features pull C compression libraries, while the XML format needs only a few lines.
//! Points are the reference coordinates (axisymmetric: `(r, z, 0)`); the point field
//! `displacement` lets ParaView's *Warp By Vector* show the deformed shape. Cell fields:
//! `block`, `stress` (Cauchy, Voigt `xx yy zz xy yz xz`; membranes: stress resultant per unit
//! length), `von_mises`, `pressure` (−tr σ/3) and `eq_plastic_strain`.

use crate::error::{FeError, Result};
use crate::mesh::ElementKind;
use crate::simulation::Simulation;
use std::fmt::Write as _;
use std::path::Path;

fn vtk_type(k: ElementKind) -> u8 {
    match k {
        ElementKind::Hex8 => 12,
        ElementKind::Quad4Axi | ElementKind::Membrane4 => 9,
        ElementKind::Membrane3 => 5,
        ElementKind::MembraneAxi2 => 3,
    }
}

fn io_err(path: &Path, e: std::io::Error) -> FeError {
    FeError::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// Extra point field: name, components, values (`n_nodes × components`).
pub struct PointField<'a> {
    pub name: &'a str,
    pub components: usize,
    pub values: &'a [f64],
}

/// Writes the mesh and the current state of `sim` to `path`.
pub fn write_vtu(path: &Path, sim: &Simulation, extra: &[PointField<'_>]) -> Result<()> {
    let mesh = &sim.model.mesh;
    let nn = mesh.n_nodes();
    let ne = mesh.n_elements();
    let mut s = String::with_capacity(64 * (nn + ne));
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{nn}\" NumberOfCells=\"{ne}\">");
    s.push_str("<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for x in &mesh.nodes {
        let _ = writeln!(s, "{:e} {:e} {:e}", x[0], x[1], x[2]);
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for b in &mesh.blocks {
        for e in 0..b.len() {
            for n in b.element(e) {
                let _ = write!(s, "{n} ");
            }
            s.push('\n');
        }
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    let mut off = 0;
    for b in &mesh.blocks {
        for _ in 0..b.len() {
            off += b.kind.nodes();
            let _ = write!(s, "{off} ");
        }
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for b in &mesh.blocks {
        for _ in 0..b.len() {
            let _ = write!(s, "{} ", vtk_type(b.kind));
        }
    }
    s.push_str("\n</DataArray>\n</Cells>\n<PointData Vectors=\"displacement\">\n");
    let vec3 = |s: &mut String, name: &str, v: &[f64], ndf: usize| {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for n in 0..nn {
            let mut c = [0.0; 3];
            c[..ndf].copy_from_slice(&v[n * ndf..n * ndf + ndf]);
            let _ = writeln!(s, "{:e} {:e} {:e}", c[0], c[1], c[2]);
        }
        s.push_str("</DataArray>\n");
    };
    let ndf = sim.ndf();
    vec3(&mut s, "displacement", &sim.state.u, ndf);
    vec3(&mut s, "velocity", &sim.state.v, ndf);
    vec3(&mut s, "residual_force", &sim.residual, ndf);
    for f in extra {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">",
            f.name, f.components
        );
        for v in f.values {
            let _ = write!(s, "{v:e} ");
        }
        s.push_str("\n</DataArray>\n");
    }
    s.push_str("</PointData>\n<CellData>\n");
    let mut block = String::new();
    let mut stress = String::new();
    let mut vm = String::new();
    let mut pr = String::new();
    let mut ep = String::new();
    for (bi, b) in mesh.blocks.iter().enumerate() {
        let st = sim.element_stress(bi);
        for (sv, eps) in st.iter().take(b.len()) {
            let _ = write!(block, "{bi} ");
            let _ = writeln!(
                stress,
                "{:e} {:e} {:e} {:e} {:e} {:e}",
                sv[0], sv[1], sv[2], sv[3], sv[4], sv[5]
            );
            let p = (sv[0] + sv[1] + sv[2]) / 3.0;
            let d = [sv[0] - p, sv[1] - p, sv[2] - p];
            let j2 = 0.5 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) + sv[3] * sv[3] + sv[4] * sv[4] + sv[5] * sv[5];
            let _ = write!(vm, "{:e} ", (3.0 * j2).sqrt());
            let _ = write!(pr, "{:e} ", -p);
            let _ = write!(ep, "{eps:e} ");
        }
    }
    let _ = write!(
        s,
        "<DataArray type=\"Int32\" Name=\"block\" format=\"ascii\">\n{block}\n</DataArray>\n"
    );
    let _ = write!(
        s,
        "<DataArray type=\"Float64\" Name=\"stress\" NumberOfComponents=\"6\" format=\"ascii\">\n{stress}</DataArray>\n"
    );
    let _ = write!(
        s,
        "<DataArray type=\"Float64\" Name=\"von_mises\" format=\"ascii\">\n{vm}\n</DataArray>\n"
    );
    let _ = write!(
        s,
        "<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n{pr}\n</DataArray>\n"
    );
    let _ = write!(
        s,
        "<DataArray type=\"Float64\" Name=\"eq_plastic_strain\" format=\"ascii\">\n{ep}\n</DataArray>\n"
    );
    s.push_str("</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

/// Writes a ParaView collection (`.pvd`) of `(time, file)` entries.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> Result<()> {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
    for (t, f) in entries {
        let _ = writeln!(s, "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>");
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{LinearElastic, SolidMaterial};
    use crate::mesh::{Mesh, linspace};
    use crate::model::{Model, Section};
    use crate::simulation::SolverOptions;

    #[test]
    fn vtu_has_consistent_counts() {
        let l = linspace(0.0, 1.0, 2);
        let mesh = Mesh::hex_grid(&l, &l, &l, "b");
        let mut model = Model::new(mesh);
        model.add_section(Section::solid(
            "b",
            SolidMaterial::LinearElastic(LinearElastic {
                young: 1e6,
                poisson: 0.3,
                density: 1.0,
            }),
        ));
        model.fix("xmin", &[0, 1, 2]).unwrap();
        let sim = crate::Simulation::new(model, SolverOptions::default()).unwrap();
        let dir = std::env::temp_dir().join(format!("fea_vtu_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.vtu");
        write_vtu(&p, &sim, &[]).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains("NumberOfPoints=\"27\" NumberOfCells=\"8\""));
        // 8 hex cells of type 12
        let types = text
            .split("Name=\"types\" format=\"ascii\">")
            .nth(1)
            .unwrap()
            .split("</DataArray>")
            .next()
            .unwrap();
        assert_eq!(types.split_whitespace().filter(|t| *t == "12").count(), 8);
        let offs = text
            .split("Name=\"offsets\" format=\"ascii\">")
            .nth(1)
            .unwrap()
            .split("</DataArray>")
            .next()
            .unwrap();
        assert_eq!(offs.split_whitespace().last().unwrap(), "64");
        std::fs::remove_dir_all(&dir).ok();
    }
}
