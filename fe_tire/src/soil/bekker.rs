//! Bekker's pressure–sinkage law `p = (kc/b + kφ) zⁿ` (b = the smaller plate dimension, for a
//! circular plate its radius; z = sinkage in m), Wong's terrain values (Slade 2009, §3, from
//! *Theory of Ground Vehicles*, Table 2.3) and the least-squares fit of n, kc, kφ to
//! pressure–sinkage curves of two or more plate sizes.

/// Bekker constants of a terrain, SI: kc in N/m^(n+1), kφ in N/m^(n+2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BekkerTerrain {
    pub n: f64,
    pub kc: f64,
    pub kphi: f64,
}

impl BekkerTerrain {
    /// Pressure (Pa) under a plate of radius (smaller half-dimension) `b` at sinkage `z` (m).
    pub fn pressure(&self, b: f64, z: f64) -> f64 {
        (self.kc / b + self.kphi) * z.max(0.0).powf(self.n)
    }

    /// Sinkage (m) at pressure `p` (Pa) under a plate of radius `b`.
    pub fn sinkage(&self, b: f64, p: f64) -> f64 {
        (p / (self.kc / b + self.kphi)).powf(1.0 / self.n)
    }
}

/// The terrains of Wong's table that Slade 2009 quotes (§3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WongTerrain {
    /// Dry sand (Land Locomotion Lab), 0 % moisture: n 1.1, kc 0.99, kφ 1528.43, c 1.04 kPa, φ 28°.
    DrySand,
    /// Sandy loam (LLL), 15 % moisture: n 0.7, kc 5.27, kφ 1515.04, c 1.72 kPa, φ 29°.
    SandyLoam,
    /// Heavy clay (WES), 25 % moisture: n 0.13, kc 12.7, kφ 1555.95, c 68.95 kPa, φ 28° (Slade 2009, §3).
    HeavyClay,
}

impl WongTerrain {
    pub const ALL: [WongTerrain; 3] = [WongTerrain::DrySand, WongTerrain::SandyLoam, WongTerrain::HeavyClay];

    pub fn name(self) -> &'static str {
        match self {
            WongTerrain::DrySand => "dry_sand",
            WongTerrain::SandyLoam => "sandy_loam",
            WongTerrain::HeavyClay => "heavy_clay",
        }
    }

    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == s)
    }

    /// Bekker constants (kN/m^(n+1), kN/m^(n+2) in the table → SI).
    pub fn terrain(self) -> BekkerTerrain {
        let (n, kc, kphi) = match self {
            WongTerrain::DrySand => (1.1, 0.99, 1528.43),
            WongTerrain::SandyLoam => (0.7, 5.27, 1515.04),
            WongTerrain::HeavyClay => (0.13, 12.7, 1555.95),
        };
        BekkerTerrain {
            n,
            kc: kc * 1e3,
            kphi: kphi * 1e3,
        }
    }

    /// Mohr–Coulomb cohesion (Pa) and friction angle (rad) of the table.
    pub fn cohesion_friction(self) -> (f64, f64) {
        match self {
            WongTerrain::DrySand => (1.04e3, 28f64.to_radians()),
            WongTerrain::SandyLoam => (1.72e3, 29f64.to_radians()),
            WongTerrain::HeavyClay => (68.95e3, 28f64.to_radians()),
        }
    }
}

/// Result of a Bekker fit.
#[derive(Clone, Debug, PartialEq)]
pub struct BekkerFit {
    /// Constants with kc ≥ 0 (what a parameter table may hold).
    pub terrain: BekkerTerrain,
    /// Unconstrained least-squares kc and kφ (kc may be negative: a soil whose pressure at a
    /// given sinkage grows with the plate size, the opposite of Bekker's cohesive term).
    pub kc_free: f64,
    pub kphi_free: f64,
    /// `kc/b + kφ` fitted for each plate.
    pub k_per_plate: Vec<(f64, f64)>,
    /// RMS of `ln p_fit − ln p` over the fitted points.
    pub rms_log_error: f64,
    /// Number of points fitted.
    pub points: usize,
}

/// Fits `ln p = ln k_i + n ln z` (common n, one k per plate) to the curves `(b, [(z, p)])`,
/// using the points with `z ≥ z_min` and `p > 0`; then `k_i = kc/b_i + kφ` by least squares.
/// Needs two plate sizes for kc and kφ (one plate gives kc = 0, kφ = k).
pub fn fit(curves: &[(f64, Vec<(f64, f64)>)], z_min: f64) -> Option<BekkerFit> {
    // unknowns: n, ln k_1 .. ln k_m  — normal equations of a small dense system
    let m = curves.len();
    if m == 0 {
        return None;
    }
    let dim = m + 1;
    let mut a = vec![vec![0.0f64; dim]; dim];
    let mut r = vec![0.0f64; dim];
    let mut npts = 0;
    for (i, (_, pts)) in curves.iter().enumerate() {
        for &(z, p) in pts {
            if z >= z_min && p > 0.0 && z > 0.0 {
                let (x, y) = (z.ln(), p.ln());
                // row: [x, e_i]
                a[0][0] += x * x;
                a[0][1 + i] += x;
                a[1 + i][0] += x;
                a[1 + i][1 + i] += 1.0;
                r[0] += x * y;
                r[1 + i] += y;
                npts += 1;
            }
        }
    }
    if npts < dim + 1 {
        return None;
    }
    let sol = solve_dense(a, r)?;
    let n = sol[0];
    let ks: Vec<(f64, f64)> = curves
        .iter()
        .enumerate()
        .map(|(i, (b, _))| (*b, sol[1 + i].exp()))
        .collect();
    // k_i = kc (1/b_i) + kphi
    let (kc_free, kphi_free) = if m >= 2 {
        let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for &(b, k) in &ks {
            let x = 1.0 / b;
            sx += x;
            sy += k;
            sxx += x * x;
            sxy += x * k;
        }
        let mf = m as f64;
        let d = mf * sxx - sx * sx;
        if d.abs() < 1e-300 {
            return None;
        }
        let kc = (mf * sxy - sx * sy) / d;
        (kc, (sy - kc * sx) / mf)
    } else {
        (0.0, ks[0].1)
    };
    let (kc, kphi) = if kc_free >= 0.0 && kphi_free > 0.0 {
        (kc_free, kphi_free)
    } else if kc_free < 0.0 {
        (0.0, ks.iter().map(|k| k.1).sum::<f64>() / m as f64)
    } else {
        // kφ ≤ 0: all of the size effect is cohesive; keep a tiny positive kφ
        let kc = ks.iter().map(|&(b, k)| k * b).sum::<f64>() / m as f64;
        (kc, 1e-9 * kc)
    };
    let terrain = BekkerTerrain { n, kc, kphi };
    let mut se = 0.0;
    for (b, pts) in curves {
        for &(z, p) in pts {
            if z >= z_min && p > 0.0 && z > 0.0 {
                se += (terrain.pressure(*b, z).ln() - p.ln()).powi(2);
            }
        }
    }
    Some(BekkerFit {
        terrain,
        kc_free,
        kphi_free,
        k_per_plate: ks,
        rms_log_error: (se / npts as f64).sqrt(),
        points: npts,
    })
}

/// Gaussian elimination with partial pivoting on a small dense system.
fn solve_dense(mut a: Vec<Vec<f64>>, mut r: Vec<f64>) -> Option<Vec<f64>> {
    let n = r.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-300 {
            return None;
        }
        a.swap(c, p);
        r.swap(c, p);
        for i in c + 1..n {
            let f = a[i][c] / a[c][c];
            let (pivot_rows, rest) = a.split_at_mut(i);
            for (x, &y) in rest[0][c..n].iter_mut().zip(&pivot_rows[c][c..n]) {
                *x -= f * y;
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i][j] * x[j]).sum();
        x[i] = (r[i] - s) / a[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_bekker_constants_from_two_plates() {
        let t = WongTerrain::SandyLoam.terrain();
        let curves: Vec<(f64, Vec<(f64, f64)>)> = [0.05, 0.075]
            .iter()
            .map(|&b| {
                (
                    b,
                    (1..40)
                        .map(|i| {
                            let z = i as f64 * 0.004;
                            (z, t.pressure(b, z))
                        })
                        .collect(),
                )
            })
            .collect();
        let f = fit(&curves, 0.0).unwrap();
        assert!((f.terrain.n - 0.7).abs() < 1e-10);
        assert!((f.terrain.kc / t.kc - 1.0).abs() < 1e-8, "{}", f.terrain.kc);
        assert!((f.terrain.kphi / t.kphi - 1.0).abs() < 1e-10);
        assert!(f.rms_log_error < 1e-10);
    }

    #[test]
    fn sandy_loam_sinkage_at_the_goal_pressures() {
        // 15 cm plate (b = 0.075 m): 0.1 MPa at 19.3 mm, 0.4 MPa at 140 mm
        let t = WongTerrain::SandyLoam.terrain();
        assert!((t.sinkage(0.075, 1e5) - 0.01929).abs() < 1e-4);
        assert!((t.sinkage(0.075, 4e5) - 0.1399).abs() < 1e-3);
        let z = 0.05;
        assert!((t.pressure(0.075, t.sinkage(0.075, 2e5)) - 2e5).abs() < 1e-6);
        assert!(t.pressure(0.075, z) > 0.0);
    }
}
