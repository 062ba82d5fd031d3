//! The terrain's cells: a sparse grid of square tiles, created where a wheel first touches.

use super::TerrainError;
use super::law::{Cell, SoilLaw};
use std::collections::HashMap;

/// Cells along one side of a tile.
pub const TILE: usize = 16;
const TILE_CELLS: usize = TILE * TILE;

/// The undisturbed surface the cells start from.
#[derive(Debug, Clone, PartialEq)]
pub enum Base {
    /// Level at this height, m.
    Flat(f64),
    /// A measured or designed surface.
    Map(HeightMap),
}

impl Base {
    /// Undisturbed height at `(x, y)` (global), m.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        match self {
            Base::Flat(h) => *h,
            Base::Map(m) => m.height(x, y),
        }
    }
}

/// Heights on a regular grid, bilinear between the nodes and clamped to the edge values outside.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightMap {
    x0: f64,
    y0: f64,
    spacing: f64,
    nx: usize,
    ny: usize,
    z: Vec<f64>,
}

impl HeightMap {
    /// A map from its node heights, row by row (`ny` rows of `nx` heights, row `j` at
    /// `y0 + j spacing`), m.
    pub fn new(x0: f64, y0: f64, spacing: f64, nx: usize, ny: usize, z: Vec<f64>) -> Result<Self, TerrainError> {
        if !(spacing.is_finite() && spacing > 0.0 && x0.is_finite() && y0.is_finite()) {
            return Err(TerrainError::HeightMap(format!(
                "origin ({x0}, {y0}) m and spacing {spacing} m must be finite, the spacing > 0"
            )));
        }
        if nx < 2 || ny < 2 || z.len() != nx * ny {
            return Err(TerrainError::HeightMap(format!(
                "{nx} × {ny} nodes (at least 2 × 2) need {} heights, found {}",
                nx * ny,
                z.len()
            )));
        }
        if let Some(bad) = z.iter().find(|v| !v.is_finite()) {
            return Err(TerrainError::HeightMap(format!("height {bad} is not a finite number")));
        }
        Ok(Self {
            x0,
            y0,
            spacing,
            nx,
            ny,
            z,
        })
    }

    /// Read a height map in CSV: `#` comment lines, a header line `x0_m,y0_m,spacing_m,nx,ny`
    /// with its values on the next line, then `ny` lines of `nx` heights in m. `origin` names
    /// the file in errors.
    pub fn from_csv(text: &str, origin: &str) -> Result<Self, TerrainError> {
        let err = |line: usize, msg: String| TerrainError::HeightMap(format!("{origin}:{line}: {msg}"));
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (hl, header) = lines.next().ok_or_else(|| err(1, "empty height map".into()))?;
        if header.replace(' ', "") != "x0_m,y0_m,spacing_m,nx,ny" {
            return Err(err(
                hl,
                format!("expected the header `x0_m,y0_m,spacing_m,nx,ny`, found `{header}`"),
            ));
        }
        let numbers = |(n, l): (usize, &str)| -> Result<Vec<f64>, TerrainError> {
            l.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| err(n, format!("`{}` is not a number", v.trim())))
                })
                .collect()
        };
        let (vl, vline) = lines
            .next()
            .ok_or_else(|| err(hl, "the header's values are missing".into()))?;
        let v = numbers((vl, vline))?;
        if v.len() != 5 || v[3].fract() != 0.0 || v[4].fract() != 0.0 || v[3] < 2.0 || v[4] < 2.0 {
            return Err(err(
                vl,
                format!("expected x0, y0, spacing and whole nx, ny ≥ 2, found `{vline}`"),
            ));
        }
        let (nx, ny) = (v[3] as usize, v[4] as usize);
        let mut z = Vec::with_capacity(nx * ny);
        let mut rows = 0;
        for (n, l) in lines {
            let row = numbers((n, l))?;
            if row.len() != nx {
                return Err(err(n, format!("a row of {} heights, expected nx = {nx}", row.len())));
            }
            z.extend(row);
            rows += 1;
        }
        if rows != ny {
            return Err(err(vl, format!("{rows} rows of heights, expected ny = {ny}")));
        }
        Self::new(v[0], v[1], v[2], nx, ny, z).map_err(|e| TerrainError::HeightMap(format!("{origin}: {e}")))
    }

    /// Height at `(x, y)`, m.
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let fx = ((x - self.x0) / self.spacing).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y - self.y0) / self.spacing).clamp(0.0, (self.ny - 1) as f64);
        let (i, j) = ((fx as usize).min(self.nx - 2), (fy as usize).min(self.ny - 2));
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let z = |i: usize, j: usize| self.z[j * self.nx + i];
        let a = z(i, j) + tx * (z(i + 1, j) - z(i, j));
        let b = z(i, j + 1) + tx * (z(i + 1, j + 1) - z(i, j + 1));
        a + ty * (b - a)
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Tile {
    key: (i32, i32),
    cells: [Cell; TILE_CELLS],
}

/// The soil of one terrain and the cells wheels have touched.
///
/// Cells are squares of side [`Grid::cell_size`] in the global x–y plane, cell `(i, j)` centred
/// at `((i + ½) d, (j + ½) d)`. They live in tiles of [`TILE`] × [`TILE`] cells, created (with
/// the [`Base`] heights) the first time a wheel's patch reaches them, so a long track costs
/// memory only along the wheels' paths, and stepping allocates nothing once a wheel's cells
/// exist. Tiles are kept in creation order, which is deterministic, so the state serializes
/// the same way every run.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    law: SoilLaw,
    cell: f64,
    base: Base,
    index: HashMap<(i32, i32), u32>,
    tiles: Vec<Tile>,
}

/// The last few tiles [`Grid::cell_ref_cached`] looked up (a patch's cells span two to four).
#[derive(Debug, Clone, Copy)]
pub struct TileCache {
    entries: [((i32, i32), u32); 4],
    next: usize,
}

impl Default for TileCache {
    fn default() -> Self {
        // a key no tile of a grid within ±10⁶ km has
        Self {
            entries: [((i32::MIN, i32::MIN), 0); 4],
            next: 0,
        }
    }
}

/// Where a cell is stored: its tile and its place in the tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellRef {
    tile: u32,
    cell: u32,
}

impl Grid {
    /// Smallest and largest cell sizes accepted, m.
    pub const CELL_RANGE: (f64, f64) = (0.002, 0.25);

    /// The cell size the tools use unless told otherwise, m. For the truck tire of the corrected
    /// set towed on dense sand (`cargo run -p ring_model --example terrain_cells`) the steady
    /// sinkage and the motion resistance at 4 cm are within 0.1 % of their values at 5 mm, at a
    /// small fraction of the cost (64 times fewer cells); a patch some 0.4 m long spans ten cells.
    pub const DEFAULT_CELL: f64 = 0.04;

    /// An untouched terrain of soil `law` on `base`, cells of side `cell` m.
    pub fn new(law: SoilLaw, cell: f64, base: Base) -> Result<Self, TerrainError> {
        let (lo, hi) = Self::CELL_RANGE;
        if !(cell.is_finite() && (lo..=hi).contains(&cell)) {
            return Err(TerrainError::CellSize(cell));
        }
        Ok(Self {
            law,
            cell,
            base,
            index: HashMap::new(),
            tiles: Vec::new(),
        })
    }

    /// The soil.
    pub fn law(&self) -> &SoilLaw {
        &self.law
    }

    /// Cell side, m.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// The undisturbed surface.
    pub fn base(&self) -> &Base {
        &self.base
    }

    /// Index of the cell containing global coordinate `x` (or `y`).
    #[inline]
    pub fn index_of(&self, x: f64) -> i64 {
        (x / self.cell).floor() as i64
    }

    /// Centre of cell index `i` along one axis, m.
    #[inline]
    pub fn centre_of(&self, i: i64) -> f64 {
        (i as f64 + 0.5) * self.cell
    }

    fn split(i: i64) -> (i32, usize) {
        let t = i.div_euclid(TILE as i64);
        (t as i32, i.rem_euclid(TILE as i64) as usize)
    }

    /// The cell `(i, j)`, its tile created if it does not exist yet.
    pub fn cell_ref(&mut self, i: i64, j: i64) -> CellRef {
        let ((ti, li), (tj, lj)) = (Self::split(i), Self::split(j));
        let tile = match self.index.get(&(ti, tj)) {
            Some(&t) => t,
            None => self.create_tile(ti, tj),
        };
        CellRef {
            tile,
            cell: (lj * TILE + li) as u32,
        }
    }

    /// [`Grid::cell_ref`] through a small cache of the tiles looked up last, so that a patch's
    /// cells (which span two or three tiles) cost almost no tile lookups.
    #[inline]
    pub fn cell_ref_cached(&mut self, i: i64, j: i64, cache: &mut TileCache) -> CellRef {
        let ((ti, li), (tj, lj)) = (Self::split(i), Self::split(j));
        let key = (ti, tj);
        let tile = match cache.entries.iter().find(|e| e.0 == key) {
            Some(&(_, t)) => t,
            None => {
                let t = match self.index.get(&key) {
                    Some(&t) => t,
                    None => self.create_tile(ti, tj),
                };
                cache.entries[cache.next] = (key, t);
                cache.next = (cache.next + 1) % cache.entries.len();
                t
            }
        };
        CellRef {
            tile,
            cell: (lj * TILE + li) as u32,
        }
    }

    fn create_tile(&mut self, ti: i32, tj: i32) -> u32 {
        let mut cells = [Cell::default(); TILE_CELLS];
        for (k, c) in cells.iter_mut().enumerate() {
            let i = ti as i64 * TILE as i64 + (k % TILE) as i64;
            let j = tj as i64 * TILE as i64 + (k / TILE) as i64;
            *c = Cell::fresh(self.base.height(self.centre_of(i), self.centre_of(j)));
        }
        let id = self.tiles.len() as u32;
        self.tiles.push(Tile { key: (ti, tj), cells });
        self.index.insert((ti, tj), id);
        id
    }

    /// A stored cell.
    #[inline]
    pub fn cell(&self, r: CellRef) -> &Cell {
        &self.tiles[r.tile as usize].cells[r.cell as usize]
    }

    /// A stored cell, to update.
    #[inline]
    pub fn cell_mut(&mut self, r: CellRef) -> &mut Cell {
        &mut self.tiles[r.tile as usize].cells[r.cell as usize]
    }

    /// The cell `(i, j)` if it exists (no tile is created).
    pub fn get(&self, i: i64, j: i64) -> Option<&Cell> {
        let ((ti, li), (tj, lj)) = (Self::split(i), Self::split(j));
        self.index
            .get(&(ti, tj))
            .map(|&t| &self.tiles[t as usize].cells[lj * TILE + li])
    }

    /// Current surface height at global `(x, y)`: the undisturbed height less the sinkage the
    /// soil keeps after unloading (the rut), m.
    pub fn surface_height(&self, x: f64, y: f64) -> f64 {
        match self.get(self.index_of(x), self.index_of(y)) {
            Some(c) => c.h0 - self.law.rest_sinkage(c),
            None => self.base.height(x, y),
        }
    }

    /// Depth of the rut at `(x, y)`: undisturbed minus current height, m.
    pub fn rut_depth(&self, x: f64, y: f64) -> f64 {
        match self.get(self.index_of(x), self.index_of(y)) {
            Some(c) => self.law.rest_sinkage(c),
            None => 0.0,
        }
    }

    /// Number of tiles created.
    pub fn tiles(&self) -> usize {
        self.tiles.len()
    }

    /// Memory the cells and their index take, bytes.
    pub fn memory_bytes(&self) -> usize {
        let tile = std::mem::size_of::<Tile>();
        let entry = std::mem::size_of::<((i32, i32), u32)>() + 8;
        self.tiles.capacity() * tile + self.index.capacity() * entry
    }

    /// Values per tile in [`Grid::write_state`]: its key and three per cell.
    const TILE_VALUES: usize = 2 + 3 * TILE_CELLS;

    /// Append the cells' state (the tile count, then each tile in creation order) as f64s.
    pub fn write_state(&self, out: &mut Vec<f64>) {
        out.reserve(1 + self.tiles.len() * Self::TILE_VALUES);
        out.push(self.tiles.len() as f64);
        for t in &self.tiles {
            out.push(t.key.0 as f64);
            out.push(t.key.1 as f64);
            for c in &t.cells {
                out.extend([c.h0, c.z_max, c.p_max]);
            }
        }
    }

    /// Restore the cells from [`Grid::write_state`]'s values; returns how many values were read.
    /// The grid is left unchanged if the values are not a state of this form.
    pub fn read_state(&mut self, values: &[f64]) -> Result<usize, TerrainError> {
        let bad = |why: &str| TerrainError::State(why.to_string());
        let n = *values.first().ok_or_else(|| bad("no tile count"))?;
        if !(n >= 0.0 && n.fract() == 0.0 && n < u32::MAX as f64) {
            return Err(bad("the tile count is not a whole number"));
        }
        let n = n as usize;
        let len = 1 + n * Self::TILE_VALUES;
        if values.len() < len {
            return Err(bad("fewer values than the tile count needs"));
        }
        let mut tiles = Vec::with_capacity(n);
        let mut index = HashMap::with_capacity(n);
        for (k, chunk) in values[1..len].chunks_exact(Self::TILE_VALUES).enumerate() {
            let key = (chunk[0], chunk[1]);
            if key.0.fract() != 0.0
                || key.1.fract() != 0.0
                || key.0.abs() > i32::MAX as f64
                || key.1.abs() > i32::MAX as f64
            {
                return Err(bad("a tile key is not a whole number"));
            }
            let key = (key.0 as i32, key.1 as i32);
            if index.insert(key, k as u32).is_some() {
                return Err(bad("a tile appears twice"));
            }
            let mut cells = [Cell::default(); TILE_CELLS];
            for (c, v) in cells.iter_mut().zip(chunk[2..].chunks_exact(3)) {
                if !v.iter().all(|x| x.is_finite()) || v[1] < 0.0 || v[2] < 0.0 {
                    return Err(bad("a cell value is not finite or a sinkage or pressure is negative"));
                }
                *c = Cell {
                    h0: v[0],
                    z_max: v[1],
                    p_max: v[2],
                };
            }
            tiles.push(Tile { key, cells });
        }
        self.tiles = tiles;
        self.index = index;
        Ok(len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deformable::law::tests_support::sandy_loam;

    #[test]
    fn tiles_appear_where_touched_and_the_state_round_trips() {
        let mut g = Grid::new(sandy_loam(), 0.025, Base::Flat(0.1)).unwrap();
        assert_eq!(g.tiles(), 0);
        let r = g.cell_ref(-3, 40);
        assert_eq!(g.tiles(), 1);
        assert_eq!(g.cell(r).h0, 0.1);
        g.cell_mut(r).commit(0.05, 2e5);
        let r2 = g.cell_ref(100, 40);
        assert_eq!(g.tiles(), 2);
        assert_ne!(r, r2);
        assert!(g.rut_depth(g.centre_of(-3), g.centre_of(40)) > 0.04);
        let mut state = Vec::new();
        g.write_state(&mut state);
        let mut h = Grid::new(sandy_loam(), 0.025, Base::Flat(0.1)).unwrap();
        assert_eq!(h.read_state(&state).unwrap(), state.len());
        assert_eq!(g, h);
        assert!(h.read_state(&state[..state.len() - 1]).is_err());
        assert_eq!(g, h, "a failed restore leaves the grid as it was");
    }

    #[test]
    fn a_bad_cell_size_or_height_map_is_refused() {
        assert!(matches!(
            Grid::new(sandy_loam(), 0.0, Base::Flat(0.0)),
            Err(TerrainError::CellSize(_))
        ));
        let text = "# a ramp\nx0_m,y0_m,spacing_m,nx,ny\n0,0,1,3,2\n0,0.1,0.2\n0,0.1,0.2\n";
        let m = HeightMap::from_csv(text, "ramp.csv").unwrap();
        assert!((m.height(0.5, 0.3) - 0.05).abs() < 1e-12);
        assert_eq!(m.height(-5.0, 9.0), 0.0);
        let short = "x0_m,y0_m,spacing_m,nx,ny\n0,0,1,3,2\n0,0.1,0.2\n0,0.1\n";
        let e = HeightMap::from_csv(short, "ramp.csv").unwrap_err().to_string();
        assert!(e.contains("ramp.csv:4") && e.contains("nx = 3"), "{e}");
        let rows = "x0_m,y0_m,spacing_m,nx,ny\n0,0,1,3,3\n0,0.1,0.2\n0,0.1,0.2\n";
        let e = HeightMap::from_csv(rows, "ramp.csv").unwrap_err().to_string();
        assert!(e.contains("2 rows") && e.contains("ny = 3"), "{e}");
    }
}
