//! Figures of the rut a multipass run leaves: a height map of the terrain's surface, and the
//! rut's depth along the track's centre line and across it at mid-track after each pass.

use crate::multipass::{Multipass, half_width};
use crate::output::{STYLE, check_directory};
use crate::soil::SoilRig;
use outfiles::{HeatMap, LinePlot, Series};
use std::path::Path;

/// The height map: the surface height of every cell over the track and the tire's width
/// either side of it (m; the undisturbed surface is at 0).
pub fn write_map(path: &Path, m: &Multipass, rig: &SoilRig, soil: &str) -> Result<(), String> {
    let g = &m.terrain.grid;
    let r0 = rig.model.tire.r0;
    let w = half_width(rig);
    let (i0, i1) = (g.index_of(-r0), g.index_of(rig.track.length + r0));
    let (j0, j1) = (g.index_of(-w), g.index_of(w));
    let d = g.cell_size();
    let mut values = Vec::new();
    for j in j0..=j1 {
        values.extend((i0..=i1).map(|i| g.surface_height(g.centre_of(i), g.centre_of(j))));
    }
    check_directory(path)?;
    let title = format!(
        "Surface height on {} after {} passes (m; undisturbed at 0)",
        soil,
        m.passes.len()
    );
    HeatMap {
        title: &title,
        x_label: "x_m (along the track)",
        y_label: "y_m",
        value_label: "surface_height_m",
        origin: (i0 as f64 * d, j0 as f64 * d),
        cell: (d, d),
        nx: (i1 - i0 + 1) as usize,
        ny: (j1 - j0 + 1) as usize,
        values,
        range: None,
    }
    .write_svg(path, (1200, 420))
}

/// One curve per pass of `(abscissa, depth per pass)` samples.
fn per_pass(samples: &[(f64, Vec<f64>)], passes: usize) -> Vec<Series> {
    (0..passes)
        .map(|k| Series {
            name: format!("after pass {}", k + 1),
            points: samples.iter().map(|(x, d)| (*x, d[k])).collect(),
        })
        .collect()
}

fn write_depths(
    path: &Path,
    title: &str,
    x_label: &str,
    samples: &[(f64, Vec<f64>)],
    passes: usize,
) -> Result<(), String> {
    check_directory(path)?;
    LinePlot {
        title,
        x_label,
        y_label: "rut_depth_m",
        left: per_pass(samples, passes),
        ..LinePlot::default()
    }
    .write_svg(path, &STYLE)
}

/// The rut's depth along the track's centre line (y = 0) after each pass.
pub fn write_profile(path: &Path, m: &Multipass, soil: &str) -> Result<(), String> {
    let title = format!("Rut depth along the centre line on {soil}");
    write_depths(path, &title, "x_m", &m.profile, m.passes.len())
}

/// The rut's depth across the track at mid-track after each pass.
pub fn write_section(path: &Path, m: &Multipass, soil: &str) -> Result<(), String> {
    let title = format!("Rut depth across the track at mid-track on {soil}");
    write_depths(path, &title, "y_m", &m.section, m.passes.len())
}
