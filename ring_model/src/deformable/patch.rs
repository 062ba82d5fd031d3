//! One wheel's contact patch on the cells: the normal force of the soil in series with the
//! tread, its linearisation for the integrator's step, the shear the patch can carry and its
//! slip stiffness, the compaction resistance, and the plastic sinkage the cells keep.

use super::grid::{Base, CellRef, Grid, TileCache};
use super::law::{Cell, SoilLaw};

/// What the patch needs of the tire: the ring's radius and width, the tread's residual spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireOnSoil {
    /// Unloaded radius R0, m.
    pub r0: f64,
    /// Contact width b (Bekker's b), m.
    pub b: f64,
    /// Residual (tread) vertical stiffness kvr, N/m.
    pub kvr: f64,
    /// Residual vertical damping cvr, N s/m.
    pub cvr: f64,
}

/// Where the belt is at the start of a step, global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeltPose {
    /// Belt centre, m.
    pub centre: [f64; 3],
    /// Unit vector of the wheel's heading in the ground plane (the C frame's x axis).
    pub heading: [f64; 2],
    /// Forward speed of the wheel centre over the ground, m/s (its sign tells the leading edge).
    pub forward_speed: f64,
}

/// The soil's answer for one step: the normal force and its linearisation in the belt height,
/// and what the tread's slip law needs. Forces act on the tire, along the C frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SoilPatch {
    /// Belt-centre height the patch was solved at, m.
    pub belt_height: f64,
    /// Normal force, N.
    pub force: f64,
    /// −dF/dz of the belt height as the belt goes down (the cells on the virgin curve load
    /// along it): the soil in series with the tread, N/m.
    pub stiffness: f64,
    /// −dF/dz as the belt goes up (every cell unloads along its unloading line), N/m.
    pub unloading_stiffness: f64,
    /// Damping of the tread's residual damper seen through the series as the belt goes down, N s/m.
    pub damping: f64,
    /// … as it goes up, N s/m.
    pub unloading_damping: f64,
    /// Tread (residual spring) compression, m.
    pub tread: f64,
    /// Deepest sinkage of the tire surface below the undisturbed ground, m.
    pub sinkage: f64,
    /// Shear the patch can carry, Σ (c + p tan φ) A, N.
    pub shear_cap: f64,
    /// Slip stiffness dF/ds at zero slip of the Janosi–Hanamoto patch, N (per unit slip ratio
    /// along, per unit tan α across).
    pub slip_stiffness: f64,
    /// Pneumatic trail of the shear at small slip, behind the belt centre, m.
    pub trail: f64,
    /// Compaction resistance: the soil pressure's component along the heading, N.
    pub resistance: f64,
    /// Contact length along the heading, m.
    pub length: f64,
    /// Contact area, m².
    pub area: f64,
    /// Largest soil pressure in the patch, Pa.
    pub max_pressure: f64,
    /// Rut depth left behind the patch (the soil's plastic sinkage just behind its trailing edge), m.
    pub rut_depth: f64,
}

/// A run of cells under the patch during a solve: cells next to each other across the tread
/// that share their position along the heading, depth and state (for a wheel heading along the
/// grid, a row across the tread is one run until a rut's cross-section differs), so that the
/// Newton iteration visits each run once.
#[derive(Debug, Clone, Copy)]
struct PatchCell {
    /// The run's cells: `refs[first..first + count]` of the scratch space.
    first: u32,
    count: u32,
    /// The cells' state at the start of the step.
    cell: Cell,
    /// Depth of the ring's circle below the cells' undisturbed surface, before the tread lifts it, m.
    depth: f64,
    /// Area of the run under the tire (each cell's lateral overlap with the tread width), m².
    area: f64,
    /// Position along the heading from the belt centre, m.
    xi: f64,
    /// Slope of the tire surface along the heading, dz/dξ.
    slope: f64,
    /// Pressure, its slope and whether on the virgin curve, at the last tread compression tried.
    p: f64,
    dp: f64,
    virgin: bool,
}

/// Scratch space of the patch solve, reused from step to step (no allocation once it has grown
/// to the largest patch).
#[derive(Debug, Clone, Default)]
pub struct PatchScratch {
    cells: Vec<PatchCell>,
    refs: Vec<CellRef>,
}

/// Largest Newton iterations of the tread compression (it converges in 3).
const MAX_ITERATIONS: usize = 60;

/// Solve the patch of `tire` at `pose` on `grid` and commit the plastic sinkage (see the module
/// documentation of [`crate::deformable`] for the equations).
pub fn solve(grid: &mut Grid, tire: &TireOnSoil, pose: &BeltPose, scratch: &mut PatchScratch) -> SoilPatch {
    solve_with(grid, tire, pose, scratch, true)
}

/// [`solve`] without committing: what the soil would answer at `pose` (cells reached are
/// created, their state is not changed).
pub fn probe(grid: &mut Grid, tire: &TireOnSoil, pose: &BeltPose, scratch: &mut PatchScratch) -> SoilPatch {
    solve_with(grid, tire, pose, scratch, false)
}

fn solve_with(
    grid: &mut Grid,
    tire: &TireOnSoil,
    pose: &BeltPose,
    scratch: &mut PatchScratch,
    keep: bool,
) -> SoilPatch {
    let law = *grid.law();
    let k = law.modulus(tire.b);
    gather(grid, tire, pose, scratch);
    if scratch.cells.is_empty() {
        return SoilPatch {
            belt_height: pose.centre[2],
            ..SoilPatch::default()
        };
    }
    let tread = tread_compression(&law, k, tire.kvr, &mut scratch.cells);
    let patch = integrate(grid, &law, tire, pose, tread, &scratch.cells);
    if keep {
        commit(grid, tread, scratch);
    }
    patch
}

/// The cells the ring's circle reaches: those whose undisturbed surface lies above it.
fn gather(grid: &mut Grid, tire: &TireOnSoil, pose: &BeltPose, scratch: &mut PatchScratch) {
    scratch.cells.clear();
    scratch.refs.clear();
    let [xc, yc, zb] = pose.centre;
    let [cx, cy] = pose.heading;
    let d = grid.cell_size();
    let half_b = 0.5 * tire.b;
    // the circle is below the ground near the wheel only within ±ξmax (cells are never raised
    // above the base: no heave)
    let margin = match grid.base() {
        Base::Flat(_) => 0.0,
        Base::Map(_) => SEARCH_MARGIN,
    };
    let reach = zb - (grid.base().height(xc, yc) + margin);
    if reach >= tire.r0 {
        return;
    }
    let xi_max = (tire.r0 * tire.r0 - reach * reach).max(0.0).sqrt() + d;
    // a cell overlaps the tread when its centre is within half a cell of it
    let eta_max = half_b + 0.5 * d;
    let (ex, ey) = (
        xi_max * cx.abs() + eta_max * cy.abs(),
        xi_max * cy.abs() + eta_max * cx.abs(),
    );
    let (i0, i1) = (grid.index_of(xc - ex), grid.index_of(xc + ex));
    let (j0, j1) = (grid.index_of(yc - ey), grid.index_of(yc + ey));
    let r2 = tire.r0 * tire.r0;
    let mut tiles = TileCache::default();
    let (mut last_xi, mut root) = (f64::NAN, 0.0);
    // along x outer, across y inner: for a wheel heading along x the cells of one inner run
    // share their depth and, off a rut's edges, their state (one `PatchCell` run)
    for i in i0..=i1 {
        let dx = grid.centre_of(i) - xc;
        for j in j0..=j1 {
            let dy = grid.centre_of(j) - yc;
            let xi = dx * cx + dy * cy;
            let eta = -dx * cy + dy * cx;
            let overlap = ((eta + 0.5 * d).min(half_b) - (eta - 0.5 * d).max(-half_b)).max(0.0);
            let h2 = r2 - xi * xi;
            if overlap <= 0.0 || h2 <= 0.0 {
                continue;
            }
            // the cells of one run across the tread share ξ when the wheel heads along x
            if xi != last_xi {
                (last_xi, root) = (xi, h2.sqrt());
            }
            let at = grid.cell_ref_cached(i, j, &mut tiles);
            let cell = grid.cell(at);
            let depth = cell.h0 + root - zb;
            if !grid.law().can_press(cell, depth) {
                continue;
            }
            scratch.refs.push(at);
            let area = overlap * d;
            match scratch.cells.last_mut() {
                Some(run) if run.xi == xi && run.depth == depth && run.cell == *cell => {
                    run.count += 1;
                    run.area += area;
                }
                _ => scratch.cells.push(PatchCell {
                    first: (scratch.refs.len() - 1) as u32,
                    count: 1,
                    cell: *cell,
                    depth,
                    area,
                    xi,
                    slope: xi / root,
                    p: 0.0,
                    dp: 0.0,
                    virgin: false,
                }),
            }
        }
    }
}

/// How far above a height map's height at the wheel the search for cells reaches, m (covers a
/// base that rises within the patch; a flat base needs none).
const SEARCH_MARGIN: f64 = 0.05;

/// The tread compression ρ_t with `kvr ρ_t = F_soil(ρ_t)`: the circle lifted by ρ_t presses
/// the cells to `z = depth − ρ_t`. The left side rises and `F_soil` falls with ρ_t, so the root
/// in `[0, max depth]` is unique; safeguarded Newton from ρ_t = 0, to a force balance within
/// [`FORCE_TOLERANCE`]. Each run's pressure at the root is left in `cells`.
fn tread_compression(law: &SoilLaw, k: f64, kvr: f64, cells: &mut [PatchCell]) -> f64 {
    let mut hi = cells.iter().fold(0.0f64, |m, c| m.max(c.depth));
    let (mut lo, mut rho) = (0.0, 0.0);
    for _ in 0..MAX_ITERATIONS {
        let (mut f, mut df) = (0.0, 0.0);
        for c in cells.iter_mut() {
            (c.p, c.dp, c.virgin) = law.pressure(&c.cell, c.depth - rho, k);
            f += c.p * c.area;
            df += c.dp * c.area;
        }
        let g = kvr * rho - f;
        if g.abs() <= FORCE_TOLERANCE * f.max(1.0) || hi - lo <= TOLERANCE {
            break;
        }
        if g < 0.0 {
            lo = rho;
        } else {
            hi = rho;
        }
        let next = rho - g / (kvr + df);
        // near a cell's change of branch Newton may alternate: the bracket then closes on the root
        rho = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
    }
    rho
}

/// Relative force balance of the tread compression (a millinewton in ten kilonewtons).
const FORCE_TOLERANCE: f64 = 1e-7;

/// Smallest bracket of the tread compression, m.
const TOLERANCE: f64 = 1e-13;

/// Sums over the patch at the solved tread compression (the cells hold their pressures there).
fn integrate(
    grid: &Grid,
    law: &SoilLaw,
    tire: &TireOnSoil,
    pose: &BeltPose,
    tread: f64,
    cells: &[PatchCell],
) -> SoilPatch {
    let d = grid.cell_size();
    let tan_phi = law.friction_angle.tan();
    let forward = pose.forward_speed >= 0.0;
    let (mut k_soil, mut k_up, mut area, mut resistance) = (0.0, 0.0, 0.0, 0.0);
    let (mut sinkage, mut p_max) = (0.0f64, 0.0f64);
    let (mut xi_lo, mut xi_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in cells.iter().filter(|c| c.p > 0.0) {
        let z = c.depth - tread;
        k_soil += c.dp * c.area;
        // a cell on the virgin curve unloads along the line from where it is
        k_up += if c.virgin {
            law.unloading_stiffness(z).max(c.dp)
        } else {
            c.dp
        } * c.area;
        area += c.area;
        resistance -= c.p * c.area * c.slope;
        sinkage = sinkage.max(z);
        p_max = p_max.max(c.p);
        xi_lo = xi_lo.min(c.xi - 0.5 * d);
        xi_hi = xi_hi.max(c.xi + 0.5 * d);
    }
    if area <= 0.0 {
        return SoilPatch {
            belt_height: pose.centre[2],
            ..SoilPatch::default()
        };
    }
    // Janosi–Hanamoto along the patch: the shear displacement grows from the leading edge
    let lead = if forward { xi_hi } else { xi_lo };
    let (mut cap, mut first, mut moment) = (0.0, 0.0, 0.0);
    for c in cells.iter().filter(|c| c.p > 0.0) {
        let tau = law.shear_strength(c.p, tan_phi) * c.area;
        let dist = (lead - c.xi).abs();
        cap += tau;
        first += tau * dist;
        moment += tau * dist * c.xi;
    }
    let split = k_soil / (tire.kvr + k_soil);
    let split_up = k_up / (tire.kvr + k_up);
    SoilPatch {
        belt_height: pose.centre[2],
        force: tire.kvr * tread,
        stiffness: tire.kvr * split,
        unloading_stiffness: tire.kvr * split_up,
        damping: tire.cvr * split * split,
        unloading_damping: tire.cvr * split_up * split_up,
        tread,
        sinkage,
        shear_cap: cap,
        slip_stiffness: first / law.terrain.shear_k,
        trail: if first > 0.0 { -moment / first } else { 0.0 },
        resistance,
        length: xi_hi - xi_lo,
        area,
        max_pressure: p_max,
        rut_depth: rut_behind(grid, pose, if forward { xi_lo } else { xi_hi }),
    }
}

/// The plastic sinkage one cell behind the trailing edge, on the wheel's centre line.
fn rut_behind(grid: &Grid, pose: &BeltPose, trailing: f64) -> f64 {
    let back = trailing - pose.forward_speed.signum() * grid.cell_size();
    let x = pose.centre[0] + back * pose.heading[0];
    let y = pose.centre[1] + back * pose.heading[1];
    grid.rut_depth(x, y)
}

/// The cells pressed beyond their deepest sinkage keep it.
fn commit(grid: &mut Grid, tread: f64, scratch: &PatchScratch) {
    for c in scratch.cells.iter().filter(|c| c.virgin) {
        let run = c.first as usize..(c.first + c.count) as usize;
        for &at in &scratch.refs[run] {
            grid.cell_mut(at).commit(c.depth - tread, c.p);
        }
    }
}
