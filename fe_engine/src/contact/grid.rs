//! The node-to-segment search grid: a uniform grid of cell size the longest triangle edge, each
//! triangle listed in the cells its bounding box covers; a point's candidates are the triangles
//! of the 27 cells around it.

use nalgebra::Vector3;

/// Uniform grid of triangle bounding boxes for the node-to-segment search.
pub(crate) struct TriGrid {
    h: f64,
    cells: std::collections::HashMap<(i64, i64, i64), Vec<usize>>,
}

impl TriGrid {
    pub(crate) fn new(tris: &[[usize; 3]], pos: &dyn Fn(usize) -> Vector3<f64>) -> Self {
        let mut h: f64 = 0.0;
        for t in tris {
            let (a, b, c) = (pos(t[0]), pos(t[1]), pos(t[2]));
            h = h.max((b - a).norm()).max((c - a).norm()).max((c - b).norm());
        }
        let h = h.max(1e-12);
        let mut cells: std::collections::HashMap<(i64, i64, i64), Vec<usize>> = std::collections::HashMap::new();
        for (i, t) in tris.iter().enumerate() {
            let ps = [pos(t[0]), pos(t[1]), pos(t[2])];
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for p in &ps {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let c = |v: f64| (v / h).floor() as i64;
            for x in c(lo[0])..=c(hi[0]) {
                for y in c(lo[1])..=c(hi[1]) {
                    for z in c(lo[2])..=c(hi[2]) {
                        cells.entry((x, y, z)).or_default().push(i);
                    }
                }
            }
        }
        TriGrid { h, cells }
    }

    pub(crate) fn candidates(&self, x: &Vector3<f64>) -> Vec<usize> {
        let c = |v: f64| (v / self.h).floor() as i64;
        let (cx, cy, cz) = (c(x[0]), c(x[1]), c(x[2]));
        let mut v = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(l) = self.cells.get(&(cx + dx, cy + dy, cz + dz)) {
                        v.extend_from_slice(l);
                    }
                }
            }
        }
        v.sort_unstable();
        v.dedup();
        v
    }
}
