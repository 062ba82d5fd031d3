//! SVG heat maps: a value on a regular grid of cells (a terrain's height, a rut's depth), each
//! cell coloured on a perceptual scale (viridis), with a colour bar.

use crate::write_atomic;
use plotters::prelude::*;
use std::path::Path;

/// A map of `values` on `nx` × `ny` cells of size `cell`, the first cell's lower-left corner at
/// `origin`; `values` row by row (`ny` rows of `nx`, row `j` at `origin.1 + j cell.1`). A
/// non-finite value leaves its cell blank. `range` `None` spans the finite values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HeatMap<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// What the colour means (the colour bar's label).
    pub value_label: &'a str,
    pub origin: (f64, f64),
    pub cell: (f64, f64),
    pub nx: usize,
    pub ny: usize,
    pub values: Vec<f64>,
    pub range: Option<(f64, f64)>,
}

/// Colours a value takes: the scale is cut into this many steps, and neighbouring cells of a row
/// in the same step are drawn as one rectangle (a map of a few thousand cells stays small).
const LEVELS: usize = 64;

/// Viridis (matplotlib's default scale, perceptually uniform), sampled at five points.
const VIRIDIS: [(f64, f64, f64); 5] = [
    (68.0, 1.0, 84.0),
    (59.0, 82.0, 139.0),
    (33.0, 145.0, 140.0),
    (94.0, 201.0, 98.0),
    (253.0, 231.0, 37.0),
];

/// The colour (RGB) of `t` in [0, 1] (clamped), linear between the scale's points.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let f = t * (VIRIDIS.len() - 1) as f64;
    let i = (f as usize).min(VIRIDIS.len() - 2);
    let w = f - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: f64, q: f64| (p + w * (q - p)).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl HeatMap<'_> {
    /// Draws the map at `size` (SVG pixels) and writes it to `path` ([`write_atomic`]); the
    /// error names the path.
    pub fn write_svg(&self, path: &Path, size: (u32, u32)) -> Result<(), String> {
        let svg = self
            .svg(size)
            .map_err(|e| format!("{}: cannot draw: {e}", path.display()))?;
        write_atomic(path, svg)?;
        Ok(())
    }

    /// The map as an SVG document.
    pub fn svg(&self, size: (u32, u32)) -> Result<String, String> {
        if self.nx == 0 || self.ny == 0 || self.values.len() != self.nx * self.ny {
            return Err(format!(
                "a heat map of {} × {} cells needs {} values, found {}",
                self.nx,
                self.ny,
                self.nx * self.ny,
                self.values.len()
            ));
        }
        let mut svg = String::new();
        self.draw(SVGBackend::with_string(&mut svg, size))
            .map_err(|e| e.to_string())?;
        Ok(svg)
    }

    /// The colour scale's span: `range`, or the finite values' (widened if they are all equal).
    fn span(&self) -> (f64, f64) {
        let (lo, hi) = self.range.unwrap_or_else(|| {
            self.values
                .iter()
                .filter(|v| v.is_finite())
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)))
        });
        if lo > hi {
            (0.0, 1.0)
        } else if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, hi + 0.5)
        }
    }

    /// The step of the scale a value falls in, `None` for a blank cell.
    fn level(v: f64, (lo, hi): (f64, f64)) -> Option<usize> {
        v.is_finite()
            .then(|| (((v - lo) / (hi - lo)) * LEVELS as f64).clamp(0.0, (LEVELS - 1) as f64) as usize)
    }

    fn colour_of(level: usize) -> RGBColor {
        let (r, g, b) = viridis((level as f64 + 0.5) / LEVELS as f64);
        RGBColor(r, g, b)
    }

    fn draw(&self, backend: SVGBackend) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
        let root = backend.into_drawing_area();
        root.fill(&WHITE)?;
        let (w, _) = root.dim_in_pixel();
        let (map_area, bar_area) = root.split_horizontally(w.saturating_sub(130));
        let span = self.span();
        let (x0, y0) = self.origin;
        let (x1, y1) = (x0 + self.nx as f64 * self.cell.0, y0 + self.ny as f64 * self.cell.1);
        let mut chart = ChartBuilder::on(&map_area)
            .caption(self.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .draw()?;
        for j in 0..self.ny {
            let row = &self.values[j * self.nx..(j + 1) * self.nx];
            let ya = y0 + j as f64 * self.cell.1;
            let mut i = 0;
            while i < self.nx {
                let level = Self::level(row[i], span);
                let mut k = i + 1;
                while k < self.nx && Self::level(row[k], span) == level {
                    k += 1;
                }
                if let Some(l) = level {
                    let xa = x0 + i as f64 * self.cell.0;
                    let xb = x0 + k as f64 * self.cell.0;
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(xa, ya), (xb, ya + self.cell.1)],
                        Self::colour_of(l).filled(),
                    )))?;
                }
                i = k;
            }
        }
        self.draw_bar(&bar_area, span)?;
        root.present()
    }

    /// The colour bar: the scale's steps from `lo` (bottom) to `hi` (top), labelled.
    fn draw_bar(
        &self,
        area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
        (lo, hi): (f64, f64),
    ) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
        let mut bar = ChartBuilder::on(area)
            .margin_top(45)
            .margin_bottom(60)
            .margin_right(10)
            .y_label_area_size(90)
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.value_label)
            .y_label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()?;
        let step = (hi - lo) / LEVELS as f64;
        bar.draw_series((0..LEVELS).map(|l| {
            let a = lo + l as f64 * step;
            Rectangle::new([(0.0, a), (1.0, a + step)], Self::colour_of(l).filled())
        }))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    /// Cells of one step merge along a row; a blank cell draws nothing; the bar has every step.
    #[test]
    fn a_map_draws_its_cells_merged_by_row_and_its_bar() {
        let map = HeatMap {
            title: "a rut",
            x_label: "x_m",
            y_label: "y_m",
            value_label: "depth_m",
            origin: (0.0, -0.1),
            cell: (0.1, 0.1),
            nx: 4,
            ny: 2,
            values: vec![0.0, 0.0, 0.0, f64::NAN, 1.0, 1.0, 0.5, 0.0],
            range: None,
        };
        let svg = map.svg((600, 300)).unwrap();
        for text in ["a rut", "x_m", "y_m", "depth_m"] {
            assert!(svg.contains(text), "no `{text}`");
        }
        // row 0: one run; row 1: three runs; the bar: LEVELS steps
        assert_eq!(svg.matches("<rect").count() - 1, 1 + 3 + LEVELS, "{svg}");
        let bad = HeatMap {
            values: vec![0.0; 3],
            ..map
        };
        assert!(bad.svg((600, 300)).unwrap_err().contains("needs 8 values"));
    }
}
