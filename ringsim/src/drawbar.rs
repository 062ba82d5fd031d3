//! `ringsim drawbar`: drawbar pull and sinkage against slip on a soil, each slip case on fresh
//! soil with the spin prescribed (see [`crate::soil`] for the rig), against the Mohr–Coulomb
//! limit of the patch `A c + W tan φ` (Wong, *Theory of Ground Vehicles*, 4th ed., 2008, §2.4.2).

use crate::Failure;
use crate::soil::{Drive, SoilChoice, SoilRig, Steady, Track, info, settings};
use ring_model::virtual_tests::{History, Plot, Report};

/// The default track of each slip case: 2 m/s over 3 m, steady beyond 1.5 m.
pub const TRACK: Track = Track {
    speed: 2.0,
    length: 3.0,
    settle: 1.5,
};

/// The default slips `i = 1 − V/(Ω R_e)`.
pub const SLIPS: [f64; 10] = [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];

/// One slip case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Slip i.
    pub slip: f64,
    /// Means over the steady part (NaN if the run failed).
    pub steady: Steady,
    /// Mohr–Coulomb limit `A c + W tan φ`, N.
    pub limit: f64,
    /// Why the run failed, if it did (the other cases are still run and reported).
    pub failed: Option<String>,
}

impl Case {
    /// The drawbar pull with the compaction resistance added back: what the tread's shear
    /// carries, less the tire's own rolling resistance, N.
    pub fn gross_traction(&self) -> f64 {
        self.steady.fx - self.steady.compaction
    }

    fn failed(slip: f64, why: String) -> Self {
        Self {
            slip,
            steady: Steady::missing(),
            limit: f64::NAN,
            failed: Some(why),
        }
    }
}

/// Run every slip case of `slips` on fresh soil of `choice`.
pub fn run(rig: &SoilRig, choice: &SoilChoice, slips: &[f64]) -> Result<Vec<Case>, Failure> {
    if let Some(bad) = slips.iter().find(|s| !(s.is_finite() && (0.0..0.95).contains(*s))) {
        return Err(Failure(format!("--slips: slip {bad} must be within [0, 0.95)")));
    }
    if slips.is_empty() {
        return Err(Failure("--slips: give at least one slip".into()));
    }
    let law = &choice.soil.law;
    let tan_phi = law.friction_angle.tan();
    let rr = rig.model.contact.rr;
    slips
        .iter()
        .map(|&slip| {
            let mut terrain = choice.terrain()?;
            let spin = rig.track.speed / (rr * (1.0 - slip));
            Ok(match rig.roll(&mut terrain, Drive::Spin(spin)) {
                Ok(steady) => Case {
                    slip,
                    steady,
                    limit: steady.area * law.cohesion + steady.fz * tan_phi,
                    failed: None,
                },
                Err(Failure(why)) => Case::failed(slip, why),
            })
        })
        .collect()
}

/// The per-case columns: (CSV key, value of a case).
type Column = (&'static str, fn(&Case) -> f64);

const COLUMNS: [Column; 12] = [
    ("slip", |c| c.slip),
    ("kappa", |c| c.steady.kappa),
    ("drawbar_pull_N", |c| c.steady.fx),
    ("gross_traction_N", Case::gross_traction),
    ("mohr_coulomb_limit_N", |c| c.limit),
    ("patch_shear_limit_N", |c| c.steady.shear_cap),
    ("drawbar_coefficient", |c| c.steady.fx / c.steady.fz),
    ("sinkage_m", |c| c.steady.sinkage),
    ("fz_N", |c| c.steady.fz),
    ("contact_area_m2", |c| c.steady.area),
    ("compaction_resistance_N", |c| -c.steady.compaction),
    ("spin_rad_per_s", |c| c.steady.spin),
];

/// How far the pull may fall from one slip case to the next and still count as rising to
/// its limit: a share of the Mohr–Coulomb limit (the tread's slip states ring a little at the
/// cap; a tire on a road falls by a fifth or more past its peak).
pub const FALL_TOLERANCE: f64 = 0.01;

/// Whether the drawbar pull rises with slip toward its limit, case after case (the slips
/// ascending; the cases that ran): it never falls by more than [`FALL_TOLERANCE`] of the limit.
pub fn rises(cases: &[Case]) -> bool {
    let mut sorted: Vec<&Case> = cases.iter().filter(|c| c.failed.is_none()).collect();
    sorted.sort_by(|a, b| a.slip.total_cmp(&b.slip));
    sorted
        .windows(2)
        .all(|w| w[1].steady.fx > w[0].steady.fx - FALL_TOLERANCE * w[0].limit)
}

/// The curve as a [`Report`]: one history row per case (CSV, plot), the columns as JSON lists
/// `drawbar_<key>` (the case order), and the run's settings.
pub fn report(cases: &[Case], rig: &SoilRig, choice: &SoilChoice) -> Report {
    let names: Vec<&str> = COLUMNS.iter().map(|c| c.0).collect();
    let mut history = History::new(&names);
    for c in cases {
        history.push(&COLUMNS.iter().map(|col| col.1(c)).collect::<Vec<_>>());
    }
    let lists = COLUMNS
        .iter()
        .map(|(k, f)| {
            let key = if k.starts_with("drawbar_") {
                k.to_string()
            } else {
                format!("drawbar_{k}")
            };
            (key, cases.iter().map(f).collect())
        })
        .collect();
    let last = cases
        .iter()
        .filter(|c| c.failed.is_none())
        .max_by(|a, b| a.slip.total_cmp(&b.slip));
    let mut quantities = settings(&rig.track, choice);
    quantities.extend([
        info(
            "pull_to_limit_at_max_slip",
            "DP/(Ac + W tan φ)",
            "-",
            last.map_or(f64::NAN, |c| c.steady.fx / c.limit),
            "drawbar pull over the Mohr–Coulomb limit at the largest slip",
        ),
        info(
            "drawbar_rises_with_slip",
            "-",
            "-",
            if rises(cases) { 1.0 } else { 0.0 },
            "1 if the pull never falls from one slip case to the next by more than 1 % of the limit",
        ),
        info(
            "failed_cases",
            "-",
            "-",
            cases.iter().filter(|c| c.failed.is_some()).count() as f64,
            "slip cases whose run failed (their values are null)",
        ),
    ]);
    let notes = cases
        .iter()
        .filter_map(|c| c.failed.as_ref().map(|w| format!("slip {}: {w}", c.slip)))
        .collect();
    Report {
        test: "drawbar".into(),
        surface: choice.soil.name.clone(),
        quantities,
        lists,
        history,
        plot: Plot {
            title: format!("Drawbar pull against slip on {}", choice.soil.name),
            x: "slip".into(),
            ys: vec![
                "drawbar_pull_N".into(),
                "gross_traction_N".into(),
                "patch_shear_limit_N".into(),
                "mohr_coulomb_limit_N".into(),
            ],
            ys_right: Vec::new(),
            points: true,
        },
        notes,
    }
}

/// The summary: the run's settings and one line per slip case.
pub fn print(meta: &crate::output::Meta, cases: &[Case], rig: &SoilRig, choice: &SoilChoice) {
    rig.print_header(meta, choice, "spin prescribed per slip case, fresh soil per case");
    println!(
        "  {:>6} {:>8} {:>10} {:>12} {:>12} {:>14} {:>8} {:>11} {:>10}",
        "slip", "κ", "pull N", "pull+Rc N", "Σ τmax A N", "A c+W tanφ N", "pull/Fz", "sinkage mm", "Fz N"
    );
    for c in cases {
        if let Some(why) = &c.failed {
            println!("  {:>6.3}  failed: {why}", c.slip);
            continue;
        }
        println!(
            "  {:>6.3} {:>8.4} {:>10.1} {:>12.1} {:>12.1} {:>14.1} {:>8.4} {:>11.2} {:>10.1}",
            c.slip,
            c.steady.kappa,
            c.steady.fx,
            c.gross_traction(),
            c.steady.shear_cap,
            c.limit,
            c.steady.fx / c.steady.fz,
            1e3 * c.steady.sinkage,
            c.steady.fz
        );
    }
    println!(
        "  the pull {} with slip; pull+Rc: the pull with the compaction resistance added back",
        if rises(cases) {
            "rises toward its limit (no fall beyond 1 % of the limit)"
        } else {
            "falls from one case to the next by more than 1 % of the limit"
        }
    );
    if !rises(cases) || cases.iter().any(|c| c.failed.is_some()) {
        println!("  (a failed case or a fall is the tire model's: the soil's shear only rises with slip)");
    }
}
