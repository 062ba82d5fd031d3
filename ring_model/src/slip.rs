//! The contact element's slip damper: elastic tread spring in series with a nonlinear damper.
//!
//! The thesis's (Zegelaar's) contact is a tread spring k in series with a slip damper of
//! coefficient k0/V (k0 = kk or kf): `F = k u`, `du/dt = −V_s − |V| F/k0`, which relaxes to
//! `F = k0 κ` over σ = k0/k. The project makes the damper nonlinear so that the steady state
//! follows a saturating characteristic `F = F_cap φ(k0 s / F_cap)` ([`crate::curves`]):
//!
//! ```text
//!   F_e = k u                                   (elastic tread force, linear)
//!   s_d = (F_cap / k0) ψ(|F_e| / F_cap) sign F_e    (sliding slip of the damper, ψ = φ⁻¹)
//!   du/dt = −V_s − |V| s_d
//! ```
//!
//! In steady rolling `s_d = κ`, hence `F = F_cap φ(k0 κ/F_cap)`; at standstill the tread is a
//! linear spring up to the friction cap (stick, then slide), so a standing tire pushed sideways
//! has the contact stiffness k, as the thesis's spindle test assumes; and the deflection can never
//! wind up beyond the cap. Near the cap ψ' grows without bound (the relaxation length shrinks,
//! as Pacejka's nonlinear relaxation has it); it is capped at [`SLOPE_MAX`] so the equation stays
//! non-stiff for the fixed-step integrator up to ≈ 60 m/s: beyond the point where ψ' reaches the
//! cap, ψ continues linearly, and the force is clipped at the cap.
//!
//! ψ is tabulated once per model (cubic Hermite on 129 points, from φ and φ′ by bisection), so a
//! model step costs no transcendental function for it.

/// Largest slope ψ′ of the slip damper's inverse characteristic (relaxation length ≥ σ/10).
pub const SLOPE_MAX: f64 = 10.0;

const N: usize = 129;

/// The inverse ψ of a normalised characteristic φ (φ(0) = 0, φ′(0) = 1, rising to 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipShape {
    y_max: f64,
    z_max: f64,
    psi: [f64; N],
    dpsi: [f64; N],
    /// Normalised slip at the peak of φ (∞ when φ only approaches 1).
    pub z_peak: f64,
    linear: bool,
}

impl SlipShape {
    /// The linear damper of the thesis: ψ(y) = y, no cap.
    pub fn linear() -> Self {
        Self {
            y_max: f64::INFINITY,
            z_max: f64::INFINITY,
            psi: [0.0; N],
            dpsi: [0.0; N],
            z_peak: f64::INFINITY,
            linear: true,
        }
    }

    /// Tabulate ψ = φ⁻¹ from φ and φ′ on [0, y_max], where ψ′ = 1/φ′ reaches [`SLOPE_MAX`].
    /// `z_peak` is where φ reaches 1 (or ∞).
    pub fn from_curve(phi: impl Fn(f64) -> f64, dphi: impl Fn(f64) -> f64, z_peak: f64) -> Self {
        let target = 1.0 / SLOPE_MAX;
        // march up to the first z past which φ′ stays below 1/SLOPE_MAX, then bisect
        let z_hi_limit = if z_peak.is_finite() { z_peak } else { 1e4 };
        let mut z = 0.0;
        let step = 1e-3;
        while z < z_hi_limit && !(dphi(z) < target && z > 0.0) {
            z += step * (1.0 + z);
        }
        let (mut lo, mut hi) = ((z - step * (1.0 + z)).max(0.0), z.min(z_hi_limit));
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if dphi(mid) < target { hi = mid } else { lo = mid }
        }
        let z_max = hi;
        let y_max = phi(z_max);
        let mut psi = [0.0; N];
        let mut dpsi = [0.0; N];
        for i in 0..N {
            let y = y_max * i as f64 / (N - 1) as f64;
            let (mut a, mut b) = (0.0, z_max);
            for _ in 0..64 {
                let m = 0.5 * (a + b);
                if phi(m) < y { a = m } else { b = m }
            }
            let zi = 0.5 * (a + b);
            psi[i] = zi;
            dpsi[i] = 1.0 / dphi(zi).max(target);
        }
        Self {
            y_max,
            z_max,
            psi,
            dpsi,
            z_peak,
            linear: false,
        }
    }

    /// ψ(y) for y ≥ 0.
    #[inline]
    pub fn psi(&self, y: f64) -> f64 {
        if self.linear {
            return y;
        }
        if y >= self.y_max {
            return self.z_max + SLOPE_MAX * (y - self.y_max);
        }
        let h = self.y_max / (N - 1) as f64;
        let s = y / h;
        let i = (s as usize).min(N - 2);
        let t = s - i as f64;
        // cubic Hermite
        let (p0, p1, m0, m1) = (self.psi[i], self.psi[i + 1], self.dpsi[i] * h, self.dpsi[i + 1] * h);
        let t2 = t * t;
        let t3 = t2 * t;
        (2.0 * t3 - 3.0 * t2 + 1.0) * p0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * p1 + (t3 - t2) * m1
    }

    /// The slope of ψ at large y (1 for the linear damper, [`SLOPE_MAX`] for the others): the
    /// limit of the sliding slip per unit of force as the friction cap goes to zero.
    #[inline]
    pub fn final_slope(&self) -> f64 {
        if self.linear { 1.0 } else { SLOPE_MAX }
    }

    /// Whether this is the thesis's linear damper.
    pub fn is_linear(&self) -> bool {
        self.linear
    }
}

/// φ of the Magic-Formula rising branch, normalised: `φ(z) = sin(C atan(X(z/C)))`,
/// `X(x) = x − E (x − atan x)`, and its derivative; the peak at `z_p = C X⁻¹(tan(π/(2C)))`.
pub fn mf_shape(c: f64, e: f64) -> SlipShape {
    let x_of = |z: f64| z / c;
    let big_x = |x: f64| x - e * (x - x.atan());
    let zp = peak_z(c, e);
    let phi = |z: f64| {
        let zz = z.min(zp);
        (c * big_x(x_of(zz)).atan()).sin()
    };
    let dphi = |z: f64| {
        if z >= zp {
            return 0.0;
        }
        let x = x_of(z);
        let xe = big_x(x);
        let dx = 1.0 - e + e / (1.0 + x * x);
        (c * xe.atan()).cos() * dx / (1.0 + xe * xe)
    };
    SlipShape::from_curve(phi, dphi, zp)
}

fn peak_z(c: f64, e: f64) -> f64 {
    if c <= 1.0 + 1e-12 {
        return f64::INFINITY;
    }
    let target = (std::f64::consts::FRAC_PI_2 / c).tan();
    // X is increasing: bisect X(x) = target
    let big_x = |x: f64| x - e * (x - x.atan());
    let (mut a, mut b) = (0.0, 1.0);
    while big_x(b) < target {
        b *= 2.0;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if big_x(m) < target { a = m } else { b = m }
    }
    c * 0.5 * (a + b)
}

/// φ of the soil: `φ(z) = z / sqrt(1 + z²)` (the Magic Formula with C = 1, E = 0): slope 1 at
/// zero with a cubic (not quadratic) departure from it, rising without a peak toward the
/// Janosi–Hanamoto shear limit F_cap = A c + F_z tan φ. (The exponential Janosi–Hanamoto shape
/// itself bends away from its tangent at once: its secant from 0 to 1° is 6 % below the tangent
/// for the dense-sand values, so the thesis's "slope 0 → 1°" would not return kf,soil.)
pub fn soil_shape() -> SlipShape {
    SlipShape::from_curve(
        |z| z / (1.0 + z * z).sqrt(),
        |z| (1.0 + z * z).powf(-1.5),
        f64::INFINITY,
    )
}

/// φ of a Janosi–Hanamoto patch (the deformable terrain, [`crate::deformable`]): a patch of
/// length L whose shear `τmax (1 − e^(−j/K))` grows with the shear displacement j = s x from
/// its leading edge carries `F/F_cap = G(x) = 1 − (1 − e^(−x))/x` at slip s, x = s L/K (Wong,
/// *Theory of Ground Vehicles*, 2008, §2.5). Its slope at zero is `F_cap L/(2K)`, so with
/// z = k0 s/F_cap the normalised curve is `φ(z) = G(2z)`; it rises toward the Mohr–Coulomb limit
/// without a peak.
pub fn janosi_shape() -> SlipShape {
    // G and G′ by their series below x = 1e-3, where the closed forms lose digits
    let g = |x: f64| {
        if x < 1e-3 {
            x / 2.0 - x * x / 6.0 + x * x * x / 24.0
        } else {
            1.0 - (-(-x).exp_m1()) / x
        }
    };
    let dg = |x: f64| {
        if x < 1e-3 {
            0.5 - x / 3.0 + x * x / 8.0
        } else {
            let e = (-x).exp();
            (-(-x).exp_m1() - x * e) / (x * x)
        }
    };
    SlipShape::from_curve(move |z| g(2.0 * z), move |z| 2.0 * dg(2.0 * z), f64::INFINITY)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curves::MfShape;

    #[test]
    fn psi_inverts_the_janosi_patch() {
        let shape = janosi_shape();
        for i in 1..400 {
            let z = i as f64 * 0.01;
            let x = 2.0 * z;
            let y = 1.0 - (1.0 - (-x).exp()) / x;
            if y < shape.y_max {
                assert!((shape.psi(y) / z - 1.0).abs() < 1e-5, "z {z}: ψ {}", shape.psi(y));
            }
        }
        assert!(shape.y_max > 0.75, "{}", shape.y_max);
    }

    #[test]
    fn psi_inverts_the_mf_curve() {
        let (k0, d) = (100.624e3, 15.13e3);
        let mf = MfShape::fit(k0, d, 0.2, 0.9);
        let shape = mf_shape(mf.c, mf.e);
        // for slips below where the slope cap starts, ψ(F/D) gives back k0 κ / D
        for i in 1..40 {
            let kappa = i as f64 * 0.003;
            let f = mf.eval(kappa, k0, d);
            let z = shape.psi(f / d);
            if f / d < shape.y_max {
                assert!((z / (k0 * kappa / d) - 1.0).abs() < 1e-6, "κ {kappa}: {z}");
            }
        }
        // the peak lies where the curve peaks (κ = 0.2 asked; E bounded, so later)
        assert!((shape.z_peak * d / k0 - mf.peak_slip(k0, d)).abs() < 1e-6);
    }

    #[test]
    fn psi_inverts_the_soil_curve() {
        let shape = soil_shape();
        for i in 1..200 {
            let y = i as f64 * 0.005;
            let exact = y / (1.0 - y * y).sqrt();
            if y < shape.y_max {
                assert!(
                    (shape.psi(y) / exact - 1.0).abs() < 1e-5,
                    "y {y}: {}",
                    shape.psi(y) / exact - 1.0
                );
            }
        }
        // the natural curve is used up to 85 % of the shear limit, i.e. beyond 50 % slip on dense sand
        assert!(shape.y_max > 0.85);
    }

    #[test]
    fn linear_shape_is_the_thesis_damper() {
        let s = SlipShape::linear();
        assert_eq!(s.psi(0.37), 0.37);
    }
}
