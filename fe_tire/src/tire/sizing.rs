//! A tire description for a radial truck tire of any size: the construction of the template
//! (the RHD 315/80R22.5 of Slade 2009, Tables 2.1–2.3: its materials, cord angles, ply and belt
//! layout) scaled to the size by stated rules, from the size designation, the rim, the load
//! rating, the tread and the maker's figures.
//!
//! Each rule ([`Rule`]) is written next to its key in the file [`SizedTire::to_toml_string`]
//! writes, with its reason. Lengths scale with one of two ratios: the section width `S/S₀`
//! (what the sidewall and the crown's curvature follow) and the tread width `T/T₀` (what the
//! belts, the shoulders and the grooves follow); thicknesses and materials are the template's,
//! since the construction is the same. The maker's vertical stiffness and weighed mass are
//! calibration targets (`fea_offline calibrate --target`, `--mass`): neither changes a rule.

use super::desc::{KeyNotes, MembraneLocation, TireDescription};
use std::fmt;

/// An error of the sizing inputs: the input and why.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SizingError {
    /// A size designation that is not `W/AARD` (metric) or `NRD` (inch-coded).
    Designation { text: String, reason: String },
    /// An input out of its range.
    Input {
        key: &'static str,
        value: f64,
        reason: String,
    },
}

impl fmt::Display for SizingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Designation { text, reason } => write!(f, "size designation `{text}`: {reason}"),
            Self::Input { key, value, reason } => write!(f, "{key} = {value}: {reason}"),
        }
    }
}

impl std::error::Error for SizingError {}

/// Inch, m.
pub const INCH: f64 = 0.0254;

/// The nominal aspect ratio of inch-coded radial truck sizes (`11R22.5`, `12R22.5`): their
/// design section height over section width is 0.86–0.88; the code is the section width in
/// inches.
pub const INCH_CODED_ASPECT: f64 = 0.87;

/// Rim diameter codes of tubeless and tube-type truck tires, inches.
const RIM_CODES: [f64; 9] = [15.0, 16.0, 17.5, 19.5, 20.0, 22.0, 22.5, 24.0, 24.5];

/// A tire size designation.
#[derive(Debug, Clone, PartialEq)]
pub struct Designation {
    /// As written.
    pub text: String,
    /// Nominal section width S, m.
    pub section_width: f64,
    /// Section height over section width.
    pub aspect_ratio: f64,
    /// Rim diameter code, inches.
    pub rim_code: f64,
}

impl Designation {
    /// Parses `315/80R22.5` (metric: section width in mm, aspect ratio in percent) or
    /// `12R22.5` (inch-coded: section width in inches, aspect [`INCH_CODED_ASPECT`]); spaces
    /// are ignored.
    pub fn parse(text: &str) -> Result<Self, SizingError> {
        let bad = |reason: &str| SizingError::Designation {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let s: String = text
            .chars()
            .filter(|c| !c.is_whitespace())
            .collect::<String>()
            .to_uppercase();
        let (size, rim) = s
            .split_once('R')
            .ok_or_else(|| bad("expected W/AAR D (e.g. 315/80R22.5) or NR D (e.g. 12R22.5)"))?;
        let rim_code: f64 = rim.parse().map_err(|_| bad("the rim diameter code is not a number"))?;
        if !RIM_CODES.contains(&rim_code) {
            return Err(bad(&format!(
                "rim diameter code {rim} is not a truck rim's (one of {RIM_CODES:?} in)"
            )));
        }
        let (section_width, aspect_ratio) = match size.split_once('/') {
            Some((w, a)) => {
                let w: f64 = w.parse().map_err(|_| bad("the section width is not a number of mm"))?;
                let a: f64 = a.parse().map_err(|_| bad("the aspect ratio is not a number"))?;
                if !(150.0..=600.0).contains(&w) {
                    return Err(bad("the section width must be 150–600 mm"));
                }
                if !(30.0..=100.0).contains(&a) {
                    return Err(bad("the aspect ratio must be 30–100 %"));
                }
                (w * 1e-3, a / 100.0)
            }
            None => {
                let n: f64 = size
                    .parse()
                    .map_err(|_| bad("the section width is not a number of inches"))?;
                if !(6.0..=24.0).contains(&n) {
                    return Err(bad("an inch-coded section width must be 6–24 in"));
                }
                (n * INCH, INCH_CODED_ASPECT)
            }
        };
        Ok(Self {
            text: text.trim().to_string(),
            section_width,
            aspect_ratio,
            rim_code,
        })
    }

    /// Nominal section height, m.
    pub fn section_height(&self) -> f64 {
        self.aspect_ratio * self.section_width
    }

    /// Nominal outer diameter: the rim diameter plus twice the section height, m.
    pub fn outer_diameter(&self) -> f64 {
        self.rim_code * INCH + 2.0 * self.section_height()
    }
}

/// The tread's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TreadKind {
    /// Circumferential ribs (steer and trailer tires).
    Rib,
    /// Lugs with lateral grooves (drive tires).
    Lug,
    /// Mixed service (on/off road blocks).
    Mixed,
}

impl TreadKind {
    /// From its name (`rib`, `lug`, `mixed`).
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "rib" => Some(Self::Rib),
            "lug" => Some(Self::Lug),
            "mixed" => Some(Self::Mixed),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rib => "rib",
            Self::Lug => "lug",
            Self::Mixed => "mixed",
        }
    }

    /// New tread depth when the maker gives none, m: the middle of the usual range of new truck
    /// treads of the kind (steer ribs 14–17 mm, mixed service 18–24 mm; lugs: the template's
    /// 27 mm, Slade 2009 Table 2.1).
    pub fn typical_depth(self) -> f64 {
        match self {
            Self::Rib => 0.015,
            Self::Mixed => 0.021,
            Self::Lug => 0.027,
        }
    }
}

/// The load rating: an ISO 4209 load index or a rated load. It is recorded in the tire file's
/// header, not used by the FE tire (the virtual tests' loads are the table's), so a tire whose
/// rating is not known is still sized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadRating {
    /// Load index (single fitment).
    Index(u32),
    /// Rated load, N.
    Load(f64),
    /// Not known.
    NotGiven,
}

/// Load per tire of the load indices 100–180, kg (ISO 4209-1 / ETRTO; the series rises about
/// 3 % per index).
const LOAD_INDEX_KG: [f64; 81] = [
    800.0, 825.0, 850.0, 875.0, 900.0, 925.0, 950.0, 975.0, 1000.0, 1030.0, // 100–109
    1060.0, 1090.0, 1120.0, 1150.0, 1180.0, 1215.0, 1250.0, 1285.0, 1320.0, 1360.0, // 110–119
    1400.0, 1450.0, 1500.0, 1550.0, 1600.0, 1650.0, 1700.0, 1750.0, 1800.0, 1850.0, // 120–129
    1900.0, 1950.0, 2000.0, 2060.0, 2120.0, 2180.0, 2240.0, 2300.0, 2360.0, 2430.0, // 130–139
    2500.0, 2575.0, 2650.0, 2725.0, 2800.0, 2900.0, 3000.0, 3075.0, 3150.0, 3250.0, // 140–149
    3350.0, 3450.0, 3550.0, 3650.0, 3750.0, 3875.0, 4000.0, 4125.0, 4250.0, 4375.0, // 150–159
    4500.0, 4625.0, 4750.0, 4875.0, 5000.0, 5150.0, 5300.0, 5450.0, 5600.0, 5800.0, // 160–169
    6000.0, 6150.0, 6300.0, 6500.0, 6700.0, 6900.0, 7100.0, 7300.0, 7500.0, 7750.0, // 170–179
    8000.0, // 180
];

/// The load a load index stands for, N (indices 100–180: the truck tires').
pub fn load_index_load(index: u32) -> Result<f64, SizingError> {
    match index.checked_sub(100).and_then(|k| LOAD_INDEX_KG.get(k as usize)) {
        Some(kg) => Ok(kg * ring_model::params::GRAVITY),
        None => Err(SizingError::Input {
            key: "load_index",
            value: index as f64,
            reason: "truck tires' load indices are 100–180".into(),
        }),
    }
}

/// Standard widths of 15° drop-centre truck rims, inches.
const RIM_WIDTHS_IN: [f64; 11] = [6.0, 6.75, 7.5, 8.25, 9.0, 9.75, 10.5, 11.75, 13.0, 14.0, 15.0];

/// The measuring rim's width over the section width of truck radials: the measuring rims of
/// 315/80 (9.00 in), 11R (8.25), 12R (9.00) and 385/65 (11.75) are the standard rim widths
/// nearest 0.74 S (for 295/80 it gives 8.25 in, an approved rim beside its 9.00 measuring rim).
pub const RIM_TO_SECTION: f64 = 0.74;

/// The approved rims of a size span about 0.6–0.9 of its section width: a rim outside it does
/// not fit the tire.
pub const RIM_FIT: (f64, f64) = (0.6, 0.9);

/// The maker's figures for the tire.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MakerData {
    /// Vertical stiffness (N/m) at a load (N) and an inflation pressure (Pa).
    pub ktot: Option<(f64, f64, f64)>,
    /// The tire's weighed mass, kg.
    pub mass: Option<f64>,
    /// The unloaded outer diameter, m (the designation's nominal one if not given).
    pub outer_diameter: Option<f64>,
}

/// Everything `new-tire` is told about a tire.
#[derive(Debug, Clone, PartialEq)]
pub struct TireSpec {
    pub designation: Designation,
    /// Rim width, m (default: the standard rim nearest [`RIM_TO_SECTION`] S).
    pub rim_width: Option<f64>,
    pub rating: LoadRating,
    pub tread: TreadKind,
    /// New tread depth, m (default [`TreadKind::typical_depth`]).
    pub tread_depth: Option<f64>,
    /// Reference inflation pressure, Pa (default: the maker's ktot pressure).
    pub pressure: Option<f64>,
    pub maker: MakerData,
}

/// A value the sizing chose and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The file's key (`geometry.outer_diameter_m`).
    pub key: String,
    pub value: f64,
    pub reason: String,
}

/// The sized tire: its description and the rules that made it.
#[derive(Debug, Clone, PartialEq)]
pub struct SizedTire {
    pub spec: TireSpec,
    pub desc: TireDescription,
    pub rules: Vec<Rule>,
    /// Rated load, N (`None`: not given).
    pub rated_load: Option<f64>,
}

fn input(key: &'static str, value: f64, reason: &str) -> SizingError {
    SizingError::Input {
        key,
        value,
        reason: reason.into(),
    }
}

/// The standard rim width nearest [`RIM_TO_SECTION`] × the section width, m.
pub fn standard_rim_width(section_width: f64) -> f64 {
    let want = RIM_TO_SECTION * section_width / INCH;
    let best = RIM_WIDTHS_IN
        .iter()
        .copied()
        .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))
        .unwrap_or(want);
    best * INCH
}

/// Checks the inputs that do not depend on the template.
fn check(spec: &TireSpec) -> Result<(f64, Option<f64>, f64), SizingError> {
    let s = spec.designation.section_width;
    let rim = spec.rim_width.unwrap_or_else(|| standard_rim_width(s));
    let (lo, hi) = RIM_FIT;
    if !(rim.is_finite() && rim >= lo * s && rim <= hi * s) {
        return Err(input(
            "rim_width_m",
            rim,
            &format!(
                "does not fit a {} tire (its rims are {:.3}–{:.3} m wide, {lo}–{hi} of the section width)",
                spec.designation.text,
                lo * s,
                hi * s
            ),
        ));
    }
    let rated = match spec.rating {
        LoadRating::Index(i) => Some(load_index_load(i)?),
        LoadRating::Load(l) if l.is_finite() && l > 0.0 => Some(l),
        LoadRating::Load(l) => return Err(input("rated_load_N", l, "must be positive")),
        LoadRating::NotGiven => None,
    };
    let pressure = match (spec.pressure, spec.maker.ktot) {
        (Some(p), Some((_, _, pk))) if p != pk => {
            return Err(input(
                "pressure_Pa",
                p,
                &format!(
                    "differs from the maker's ktot pressure {pk} Pa: the tire is calibrated at its file's pressure"
                ),
            ));
        }
        (Some(p), _) | (None, Some((_, _, p))) => p,
        (None, None) => {
            return Err(input(
                "pressure_Pa",
                f64::NAN,
                "give the inflation pressure or the maker's ktot with its pressure",
            ));
        }
    };
    if !(pressure.is_finite() && pressure > 0.0) {
        return Err(input("pressure_Pa", pressure, "must be positive"));
    }
    if let Some((k, load, _)) = spec.maker.ktot {
        if !(k.is_finite() && k > 0.0) {
            return Err(input("ktot_N_per_m", k, "must be positive"));
        }
        if !(load.is_finite() && load > 0.0) {
            return Err(input("ktot_load_N", load, "must be positive"));
        }
    }
    if let Some(m) = spec.maker.mass.filter(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(input("mass_kg", m, "must be positive"));
    }
    let nominal = spec.designation.outer_diameter();
    if let Some(od) = spec
        .maker
        .outer_diameter
        .filter(|od| !(od.is_finite() && (od / nominal - 1.0).abs() <= 0.05))
    {
        return Err(input(
            "outer_diameter_m",
            od,
            &format!("more than 5 % from the designation's nominal {nominal:.4} m: not this size"),
        ));
    }
    if let Some(d) = spec.tread_depth.filter(|d| !(d.is_finite() && *d > 0.0 && *d < 0.1)) {
        return Err(input("tread_depth_m", d, "must be within (0, 0.1) m"));
    }
    Ok((rim, rated, pressure))
}

impl TireSpec {
    /// The template scaled to this size (see the module documentation).
    pub fn size(&self, template: &TireDescription) -> Result<SizedTire, SizingError> {
        let (rim_width, rated_load, pressure) = check(self)?;
        let d = &self.designation;
        let g0 = &template.geometry;
        let mut desc = template.clone();
        let mut rules = Vec::new();
        let mut rule = |key: &str, value: f64, reason: String| {
            rules.push(Rule {
                key: key.to_string(),
                value,
                reason,
            });
            value
        };
        let g = &mut desc.geometry;
        g.outer_diameter = rule(
            "geometry.outer_diameter_m",
            self.maker.outer_diameter.unwrap_or(d.outer_diameter()),
            match self.maker.outer_diameter {
                Some(_) => format!("the maker's (the designation's nominal: {:.4} m)", d.outer_diameter()),
                None => format!(
                    "rim diameter + 2 x section height ({} in + 2 x {:.3} x {:.3} m): the nominal design diameter",
                    d.rim_code, d.aspect_ratio, d.section_width
                ),
            },
        );
        g.section_width = rule("geometry.section_width_m", d.section_width, "the designation's".into());
        g.bead_seat_diameter = rule(
            "geometry.bead_seat_diameter_m",
            d.rim_code * INCH * g0.bead_seat_diameter / (22.5 * INCH),
            "the rim code's diameter less 0.17 %, as the template's 22.5 in 15-degree rim (570.5 of 571.5 mm)".into(),
        );
        g.rim_width = rule(
            "geometry.rim_width_m",
            rim_width,
            match self.rim_width {
                Some(_) => "given".into(),
                None => format!(
                    "the standard 15-degree truck rim width nearest {RIM_TO_SECTION} x the section width ({:.2} in)",
                    rim_width / INCH
                ),
            },
        );
        let s_ratio = d.section_width / g0.section_width;
        let tread_width = d.section_width * g0.tread_width / g0.section_width;
        let t_ratio = tread_width / g0.tread_width;
        g.tread_width = rule(
            "geometry.tread_width_m",
            tread_width,
            format!(
                "{:.3} x the section width, the template's ratio",
                g0.tread_width / g0.section_width
            ),
        );
        g.tread_depth = rule(
            "geometry.tread_depth_m",
            self.tread_depth.unwrap_or(self.tread.typical_depth()),
            match self.tread_depth {
                Some(_) => "given".into(),
                None => format!("typical new depth of a {} tread (no maker figure)", self.tread.name()),
            },
        );
        g.crown_transverse_radius = rule(
            "geometry.crown_transverse_radius_m",
            g0.crown_transverse_radius * s_ratio,
            "the template's, scaled with the section width (the crown's curvature follows the section)".into(),
        );
        g.shoulder_axial = rule(
            "geometry.shoulder_axial_m",
            g0.shoulder_axial * t_ratio,
            "the template's, scaled with the tread width".into(),
        );
        g.carcass_shoulder_axial = rule(
            "geometry.carcass_shoulder_axial_m",
            g0.carcass_shoulder_axial * t_ratio,
            "the template's, scaled with the tread width (the carcass leaves the crown at the belts' edge)".into(),
        );
        for groove in &mut desc.grooves {
            groove.center *= t_ratio;
            groove.width *= t_ratio;
        }
        rule(
            "tread_pattern",
            t_ratio,
            format!(
                "the template's grooves, centres and widths scaled with the tread width (the same void); the FE tread is circumferential grooves for every kind, a {} tread's as its ribs",
                self.tread.name()
            ),
        );
        for m in desc
            .membranes
            .iter_mut()
            .filter(|m| m.location != MembraneLocation::Sidewall)
        {
            m.span[1] *= t_ratio;
        }
        rule(
            "membrane.span (crown)",
            t_ratio,
            "the carcass crown and belt widths scaled with the tread width; the sidewall parts' spans are fractions of the meridian, kept".into(),
        );
        desc.inflation_pressure = rule(
            "inflation.pressure_Pa",
            pressure,
            match (self.pressure, self.maker.ktot) {
                (None, Some(_)) => "the maker's ktot pressure".into(),
                _ => "given".into(),
            },
        );
        let rim_ratio = (d.rim_code * rim_width) / (22.5 * template.geometry.rim_width);
        desc.rim_mass = rule(
            "rim.mass_kg",
            template.rim_mass * rim_ratio,
            "the template's steel disc wheel, scaled with its shell area (rim diameter x width)".into(),
        );
        let r2 = (d.rim_code / 22.5).powi(2);
        desc.rim_spin_inertia = rule(
            "rim.spin_inertia_kg_m2",
            template.rim_spin_inertia * rim_ratio * r2,
            "the template's, scaled with the mass and the rim diameter squared".into(),
        );
        desc.rim_tilt_inertia = rule(
            "rim.tilt_inertia_kg_m2",
            template.rim_tilt_inertia * rim_ratio * r2,
            "as the spin inertia".into(),
        );
        desc.name = d.text.clone();
        desc.description = format!(
            "{} radial truck tire, {} tread, {:.2} in rim: the construction of {} scaled to the size",
            d.text,
            self.tread.name(),
            rim_width / INCH,
            template.name
        );
        desc.calibration = None;
        desc.mass_calibration = None;
        Ok(SizedTire {
            spec: self.clone(),
            desc,
            rules,
            rated_load,
        })
    }
}

impl SizedTire {
    /// The rule for `key`, if the sizing chose it.
    pub fn rule(&self, key: &str) -> Option<&Rule> {
        self.rules.iter().find(|r| r.key == key)
    }

    /// The tire file: a header with the inputs, the maker's figures and the rules, then the
    /// description (which reads back to [`SizedTire::desc`]).
    pub fn to_toml_string(&self) -> String {
        let mut s = String::new();
        let d = &self.spec.designation;
        s.push_str(&format!(
            "# {} radial truck tire, written by `fea_offline new-tire`: the construction of the\n",
            d.text
        ));
        s.push_str("# template (the RHD 315/80R22.5 of Slade 2009: Table 2.2 solids, Table 2.3 membranes and cord\n");
        s.push_str("# angles, its ply and belt layout) scaled to the size by the rules below. SI units.\n#\n");
        s.push_str(&format!(
            "# size: section width {:.3} m, aspect ratio {:.2}, rim code {} in; {} tread\n",
            d.section_width,
            d.aspect_ratio,
            d.rim_code,
            self.spec.tread.name()
        ));
        match (self.spec.rating, self.rated_load) {
            (LoadRating::Index(i), Some(l)) => s.push_str(&format!("# rated load: {l:.0} N (load index {i})\n")),
            (_, Some(l)) => s.push_str(&format!("# rated load: {l:.0} N (given)\n")),
            (_, None) => s.push_str("# rated load: not given\n"),
        }
        if let Some((k, load, p)) = self.spec.maker.ktot {
            s.push_str(&format!(
                "# maker: ktot = {k} N/m at {load} N and {p} Pa; calibrate to it (one factor on the sidewall\n#   parent-sheet E and the undertread, as the thesis did):\n#   fea_offline calibrate --tire <this file> --target {k} --load {load}\n"
            ));
        }
        if let Some(m) = self.spec.maker.mass {
            s.push_str(&format!(
                "# maker: weighed mass {m} kg; calibrate to it (one factor on the densities but the steel's):\n#   fea_offline calibrate --tire <this file> --mass {m}\n"
            ));
        }
        s.push_str("#\n# rules (key: value, why); each is also the comment of its key below:\n");
        for r in &self.rules {
            s.push_str(&format!("#   {}: {}  ({})\n", r.key, fmt_value(r.value), r.reason));
        }
        s.push_str("# every other value is the template's (the same construction)\n\n");
        let mut notes = KeyNotes::new();
        for r in &self.rules {
            notes.insert(r.key.clone(), format!("sized: {}", r.reason));
        }
        // keys the sizing kept say so: the template's comments cite the template's sources
        for key in [
            "belt_spacing_m",
            "undertread_thickness_m",
            "shoulder_drop_m",
            "max_width_height_fraction",
            "bead_axial_inset_m",
            "bead_height_m",
            "bead_filler_thickness_m",
            "bead_filler_top_thickness_m",
            "bead_filler_span",
        ] {
            notes
                .entry(format!("geometry.{key}"))
                .or_insert_with(|| "the template's (the same construction)".into());
        }
        s.push_str(&self.desc.to_toml_string_with(&notes));
        s
    }
}

fn fmt_value(v: f64) -> String {
    format!("{v:.6}")
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tire::tires_dir;

    fn template() -> TireDescription {
        TireDescription::from_file(&tires_dir().join("rhd_315_80r22_5.toml")).unwrap()
    }

    fn spec(text: &str) -> TireSpec {
        TireSpec {
            designation: Designation::parse(text).unwrap(),
            rim_width: None,
            rating: LoadRating::Index(156),
            tread: TreadKind::Lug,
            tread_depth: None,
            pressure: Some(586_054.0),
            maker: MakerData::default(),
        }
    }

    #[test]
    fn designations_parse_and_bad_ones_say_why() {
        let d = Designation::parse("315/80R22.5").unwrap();
        assert_eq!((d.section_width, d.aspect_ratio, d.rim_code), (0.315, 0.8, 22.5));
        assert!((d.outer_diameter() - 1.0755).abs() < 1e-12);
        let d = Designation::parse("12 R 22.5").unwrap();
        assert!((d.section_width - 0.3048).abs() < 1e-12 && d.aspect_ratio == INCH_CODED_ASPECT);
        for ok in ["335/65R22.5", "385/65R22.5", "11R22.5", "295/80R22.5", "445/65R22.5"] {
            Designation::parse(ok).unwrap();
        }
        for (bad, why) in [
            ("315/80X22.5", "expected"),
            ("315/80R23.7", "rim diameter code"),
            ("990/80R22.5", "150–600 mm"),
            ("315/8R22.5", "30–100"),
            ("abcR22.5", "inches"),
        ] {
            let e = Designation::parse(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(why), "{e}");
        }
    }

    #[test]
    fn load_indices_follow_the_standard_series() {
        let kg = |i| load_index_load(i).unwrap() / ring_model::params::GRAVITY;
        assert!((kg(100) - 800.0).abs() < 1e-9 && (kg(156) - 4000.0).abs() < 1e-9 && (kg(180) - 8000.0).abs() < 1e-9);
        // each index about 3 % above the last (rounded to the series' steps)
        for i in 100..180 {
            let r = kg(i + 1) / kg(i);
            assert!((1.015..1.045).contains(&r), "LI {i} -> {}: ratio {r}", i + 1);
        }
        assert!(load_index_load(99).is_err() && load_index_load(181).is_err());
    }

    #[test]
    fn standard_rims_are_the_sizes_measuring_rims() {
        for (size, rim_in) in [
            ("315/80R22.5", 9.0),
            ("385/65R22.5", 11.75),
            ("11R22.5", 8.25),
            ("12R22.5", 9.0),
        ] {
            let w = standard_rim_width(Designation::parse(size).unwrap().section_width) / INCH;
            assert!((w - rim_in).abs() < 1e-9, "{size}: {w} in");
        }
    }

    /// The template's own size gives the template's geometry: within 2 % for the outer diameter
    /// (the nominal design diameter against Table 2.1's measured 1.092 m) and exactly for the rest.
    #[test]
    fn the_templates_size_reproduces_its_geometry() {
        let t = template();
        let sized = spec("315/80R22.5").size(&t).unwrap();
        let (g, g0) = (&sized.desc.geometry, &t.geometry);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(
            rel(g.outer_diameter, g0.outer_diameter) < 0.02,
            "{} vs {}",
            g.outer_diameter,
            g0.outer_diameter
        );
        for (name, a, b) in [
            ("section_width", g.section_width, g0.section_width),
            ("bead_seat_diameter", g.bead_seat_diameter, g0.bead_seat_diameter),
            ("rim_width", g.rim_width, g0.rim_width),
            ("tread_width", g.tread_width, g0.tread_width),
            ("tread_depth", g.tread_depth, g0.tread_depth),
            (
                "crown_transverse_radius",
                g.crown_transverse_radius,
                g0.crown_transverse_radius,
            ),
            ("shoulder_axial", g.shoulder_axial, g0.shoulder_axial),
            (
                "carcass_shoulder_axial",
                g.carcass_shoulder_axial,
                g0.carcass_shoulder_axial,
            ),
        ] {
            assert!(rel(a, b) < 0.005, "{name}: {a} vs {b}");
        }
        for (m, m0) in sized.desc.membranes.iter().zip(&t.membranes) {
            assert!(rel(m.span[1], m0.span[1]) < 0.005, "membrane {}", m.id);
        }
        assert!(rel(sized.desc.rim_mass, t.rim_mass) < 0.005);
    }

    #[test]
    fn the_file_reads_back_and_names_its_rules() {
        let mut sp = spec("335/65R22.5");
        sp.rim_width = Some(9.0 * INCH);
        sp.tread = TreadKind::Mixed;
        sp.pressure = None;
        sp.maker.ktot = Some((848.55e3, 29_912.0, 6.5e5));
        sp.maker.outer_diameter = Some(0.998);
        let sized = sp.size(&template()).unwrap();
        let text = sized.to_toml_string();
        let back = TireDescription::from_toml_str(&text, "new.toml").unwrap();
        assert_eq!(back, sized.desc);
        assert_eq!(back.inflation_pressure, 6.5e5);
        assert_eq!(back.geometry.outer_diameter, 0.998);
        assert!(
            sized
                .rule("geometry.outer_diameter_m")
                .unwrap()
                .reason
                .contains("1.0070")
        );
        for key in ["geometry.outer_diameter_m", "geometry.rim_width_m", "rim.mass_kg"] {
            assert!(text.contains(&format!("#   {key}: ")), "{key} not in the rules");
        }
        assert!(text.contains("--target 848550 --load 29912"), "{text}");
        // rewritten over itself (as `calibrate` writes a sized file), every word is kept
        assert_eq!(back.to_toml_string_over(&text), text);
        // and a file that is not `new-tire`'s is written as usual
        assert_eq!(back.to_toml_string_over("[tire]\n"), back.to_toml_string());
    }

    #[test]
    fn bad_inputs_name_the_key_and_value() {
        let t = template();
        let mut sp = spec("385/65R22.5");
        sp.rim_width = Some(6.0 * INCH);
        let e = sp.size(&t).unwrap_err().to_string();
        assert!(e.contains("rim_width_m") && e.contains("does not fit"), "{e}");
        let mut sp = spec("315/80R22.5");
        sp.pressure = Some(-1.0);
        let e = sp.size(&t).unwrap_err().to_string();
        assert!(e.contains("pressure_Pa = -1") && e.contains("positive"), "{e}");
        let mut sp = spec("315/80R22.5");
        sp.rating = LoadRating::Index(220);
        assert!(sp.size(&t).unwrap_err().to_string().contains("load_index = 220"));
        let mut sp = spec("315/80R22.5");
        sp.maker.ktot = Some((800e3, 20e3, 7e5));
        let e = sp.size(&t).unwrap_err().to_string();
        assert!(e.contains("differs from the maker's ktot pressure"), "{e}");
    }
}
