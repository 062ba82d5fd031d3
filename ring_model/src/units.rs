//! Physical dimensions of the parameters and the unit strings a parameter file may use.
//!
//! Everything inside the model is SI (N, m, s, kg, rad). Files may show scaled units
//! (`kN/m`, `kN m s/rad`, `mm`, `deg`, …) as long as the unit is written next to the number;
//! [`Dim::factor`] gives the factor that turns such a value into SI, and `None` for a unit that does not fit the dimension.

/// The physical dimension of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dim {
    /// m
    Length,
    /// kg
    Mass,
    /// kg m²
    Inertia,
    /// N/m (translational spring)
    Stiffness,
    /// N s/m (translational damper)
    Damping,
    /// N m/rad (rotational spring, aligning stiffness)
    RotStiffness,
    /// N m s/rad (rotational damper)
    RotDamping,
    /// N per unit slip ratio (longitudinal slip stiffness)
    SlipStiffness,
    /// N/rad (cornering stiffness)
    CorneringStiffness,
    /// N
    Force,
    /// Pa
    Pressure,
    /// rad
    Angle,
    /// dimensionless ratio or coefficient
    Ratio,
    /// Bekker cohesive modulus k_c, N/m^(n+1)
    BekkerKc,
    /// Bekker frictional modulus k_φ, N/m^(n+2)
    BekkerKphi,
    /// Pressure per unit sinkage (a soil's unloading stiffness per unit area), N/m³
    PressurePerLength,
    /// Pressure per unit sinkage per unit sinkage (growth of the unloading stiffness with depth), N/m⁴
    PressurePerArea,
}

impl Dim {
    /// The SI unit written in files and CSV headers.
    pub const fn si_unit(self) -> &'static str {
        match self {
            Dim::Length => "m",
            Dim::Mass => "kg",
            Dim::Inertia => "kg m^2",
            Dim::Stiffness => "N/m",
            Dim::Damping => "N s/m",
            Dim::RotStiffness => "N m/rad",
            Dim::RotDamping => "N m s/rad",
            Dim::SlipStiffness => "N",
            Dim::CorneringStiffness => "N/rad",
            Dim::Force => "N",
            Dim::Pressure => "Pa",
            Dim::Angle => "rad",
            Dim::Ratio => "-",
            Dim::BekkerKc => "N/m^(n+1)",
            Dim::BekkerKphi => "N/m^(n+2)",
            Dim::PressurePerLength => "N/m^3",
            Dim::PressurePerArea => "N/m^4",
        }
    }

    /// Accepted unit spellings (after [`normalize`]) and their factor to SI.
    pub fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Dim::Length => &[("m", 1.0), ("mm", 1e-3), ("cm", 1e-2), ("in", 0.0254)],
            Dim::Mass => &[("kg", 1.0), ("t", 1e3)],
            Dim::Inertia => &[("kg m^2", 1.0)],
            Dim::Stiffness => &[("N/m", 1.0), ("kN/m", 1e3), ("MN/m", 1e6), ("N/mm", 1e3)],
            Dim::Damping => &[("N s/m", 1.0), ("kN s/m", 1e3)],
            Dim::RotStiffness => &[("N m/rad", 1.0), ("kN m/rad", 1e3)],
            Dim::RotDamping => &[("N m s/rad", 1.0), ("kN m s/rad", 1e3)],
            Dim::SlipStiffness => &[("N", 1.0), ("kN", 1e3), ("N/unit slip", 1.0), ("kN/unit slip", 1e3)],
            Dim::CorneringStiffness => &[("N/rad", 1.0), ("kN/rad", 1e3)],
            Dim::Force => &[("N", 1.0), ("kN", 1e3)],
            Dim::Pressure => &[
                ("Pa", 1.0),
                ("kPa", 1e3),
                ("MPa", 1e6),
                ("bar", 1e5),
                ("psi", 6894.757293168),
            ],
            Dim::Angle => &[("rad", 1.0), ("deg", std::f64::consts::PI / 180.0)],
            Dim::Ratio => &[("-", 1.0), ("1", 1.0), ("%", 0.01)],
            Dim::BekkerKc => &[("N/m^(n+1)", 1.0), ("kN/m^(n+1)", 1e3)],
            Dim::BekkerKphi => &[("N/m^(n+2)", 1.0), ("kN/m^(n+2)", 1e3)],
            Dim::PressurePerLength => &[
                ("N/m^3", 1.0),
                ("kN/m^3", 1e3),
                ("MN/m^3", 1e6),
                ("Pa/m", 1.0),
                ("kPa/m", 1e3),
            ],
            Dim::PressurePerArea => &[("N/m^4", 1.0), ("kN/m^4", 1e3), ("MN/m^4", 1e6)],
        }
    }

    /// Factor that turns a value written in `unit` into SI, or `None` if `unit` does not fit.
    pub fn factor(self, unit: &str) -> Option<f64> {
        let u = normalize(unit);
        self.units().iter().find(|(name, _)| *name == u).map(|&(_, f)| f)
    }

    /// A value written as a number in SI (`586054`) or a number and one of the dimension's units
    /// (`85psi`, `586 kPa`, `5.86bar`), in SI. The error says what was expected.
    pub fn parse_value(self, text: &str) -> Result<f64, String> {
        let t = text.trim();
        let split = t
            .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
            .unwrap_or(t.len());
        let (number, unit) = t.split_at(split);
        let value: f64 = number.trim().parse().map_err(|_| {
            format!(
                "`{text}`: expected a number, optionally with a unit ({})",
                self.accepted()
            )
        })?;
        let factor = if unit.trim().is_empty() {
            1.0
        } else {
            self.factor(unit.trim()).ok_or_else(|| {
                format!(
                    "`{text}`: unknown unit `{}` (accepted: {})",
                    unit.trim(),
                    self.accepted()
                )
            })?
        };
        Ok(value * factor)
    }

    /// The accepted spellings, for error messages.
    pub fn accepted(self) -> String {
        self.units()
            .iter()
            .map(|(n, _)| format!("\"{n}\""))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Canonical spelling of a unit: `·`, `*` and runs of blanks become one blank, `²` becomes `^2`.
pub fn normalize(unit: &str) -> String {
    let replaced = unit.replace(['·', '*', '⋅'], " ").replace('²', "^2");
    replaced.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_units_convert_to_si() {
        assert_eq!(Dim::Stiffness.factor("kN/m"), Some(1e3));
        assert_eq!(Dim::RotDamping.factor("kN·m·s/rad"), Some(1e3));
        assert_eq!(Dim::Inertia.factor("kg m²"), Some(1.0));
        assert!((Dim::Angle.factor("deg").unwrap() - 0.017453292519943295).abs() < 1e-18);
        assert!((Dim::Pressure.factor("psi").unwrap() * 85.0 - 586_054.4).abs() < 1.0);
    }

    #[test]
    fn values_are_read_with_or_without_a_unit() {
        assert_eq!(Dim::Pressure.parse_value("586054"), Ok(586_054.0));
        assert_eq!(Dim::Pressure.parse_value("5.5e5"), Ok(550_000.0));
        assert_eq!(Dim::Pressure.parse_value("586 kPa"), Ok(586_000.0));
        assert_eq!(Dim::Pressure.parse_value("6.5bar"), Ok(650_000.0));
        assert!((Dim::Pressure.parse_value("85psi").unwrap() - 586_054.4).abs() < 1.0);
        let e = Dim::Pressure.parse_value("85 psig").unwrap_err();
        assert!(e.contains("unknown unit `psig`") && e.contains("\"kPa\""), "{e}");
        assert!(
            Dim::Pressure
                .parse_value("high")
                .unwrap_err()
                .contains("expected a number")
        );
    }

    #[test]
    fn wrong_dimension_is_rejected() {
        assert_eq!(Dim::Stiffness.factor("kN s/m"), None);
        assert_eq!(Dim::Mass.factor("N"), None);
    }
}
