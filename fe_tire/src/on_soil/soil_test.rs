//! The virtual tests on soil, each named once with its properties ([`TestSpec`]), its part in
//! the table regeneration ([`SoilRole`]) and the function that runs it.

use super::{
    Soil, SoilModel, load_sinkage, motion_resistance, sinkage, spindle_lateral_soil, steering_soil, traction_soil,
};
use crate::tire::{FeTire, RoadTest};
use crate::vtest::{Fidelity, TestOptions, TestSpec, VirtualTestResult};
use fe_engine::error::{FeError, Result};

/// A virtual test on soil (Slade 2009, ch. 6; the plate after Bekker).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SoilTest {
    Plate,
    LoadSinkage,
    SpindleLateralSoil,
    TractionSoil,
    SteeringSoil,
    MotionResistance,
}

/// What the table regeneration does with a soil test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoilRole {
    /// Run on every table soil at every load: its keys are the table's soil parameters.
    Table,
    /// A rolling test, run on the table soils only when asked for (`regenerate
    /// --soil-rolling`): its keys otherwise come from the corrected set.
    Rolling,
    /// Part of the soil survey, run once per survey soil whatever the loads.
    Survey,
}

/// A soil test's function.
pub type SoilRun = fn(&FeTire, &Soil, SoilModel, &TestOptions) -> Result<VirtualTestResult>;

/// One row of the table of the soil tests.
struct Row {
    spec: TestSpec,
    role: SoilRole,
    run: SoilRun,
}

const fn row(name: &'static str, cost_s: f64, role: SoilRole, run: SoilRun) -> Row {
    Row {
        spec: TestSpec {
            name,
            cost_s,
            // no soil test's method has changed since the revisions were recorded
            method_revision: 0,
            // every soil test presses the tire with the static load, or runs at its own
            load_independent: false,
        },
        role,
        run,
    }
}

impl SoilTest {
    /// Every soil test, in the order `fea_offline test all --surface SOIL` runs them.
    pub const ALL: [SoilTest; 6] = [
        SoilTest::Plate,
        SoilTest::LoadSinkage,
        SoilTest::SpindleLateralSoil,
        SoilTest::TractionSoil,
        SoilTest::SteeringSoil,
        SoilTest::MotionResistance,
    ];

    /// The table: name, expected Quick cost (s), role, function. The rolling tests' costs:
    /// Cam-clay dense sand, pressing ≈ 135 s, the free roll of 0.48 m ≈ 1550 s, the driven
    /// continuation ≈ 0.6 of it; steering rolls the full model.
    const fn row(self) -> Row {
        match self {
            SoilTest::Plate => row("plate", 55.0, SoilRole::Survey, plate),
            SoilTest::LoadSinkage => row("load-sinkage", 31.0, SoilRole::Table, load_sinkage_corrected),
            SoilTest::SpindleLateralSoil => row("spindle-lateral-soil", 201.0, SoilRole::Table, spindle_lateral_soil),
            SoilTest::TractionSoil => row("traction-soil", 2600.0, SoilRole::Rolling, traction_soil),
            SoilTest::SteeringSoil => row("steering-soil", 4000.0, SoilRole::Rolling, steering_soil),
            SoilTest::MotionResistance => row("motion-resistance", 16.0, SoilRole::Survey, motion_resistance),
        }
    }

    /// The test's name and properties.
    pub const fn spec(self) -> TestSpec {
        self.row().spec
    }

    /// The test's name (`"load-sinkage"`).
    pub const fn name(self) -> &'static str {
        self.row().spec.name
    }

    /// What the table regeneration does with it.
    pub const fn role(self) -> SoilRole {
        self.row().role
    }

    /// The test of that name.
    pub fn from_name(name: &str) -> Option<SoilTest> {
        SoilTest::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Runs the test on `soil` with `model`. The load–sinkage test's `ktot_soil` combines ksoil
    /// with the corrected set's kbz and kvr ([`sinkage::TireVertical::corrected_set`];
    /// `regenerate` recomputes it from the FE tire's own); the plate needs no tire and runs the
    /// survey's 15 cm plate ([`crate::soil::plate::plate_survey`]); the motion resistance runs
    /// at its own 1.5 bar and 6 kN.
    pub fn run(self, tire: &FeTire, soil: &Soil, model: SoilModel, opts: &TestOptions) -> Result<VirtualTestResult> {
        (self.row().run)(tire, soil, model, opts)
    }
}

/// The survey's 15 cm plate at the options' fidelity (the tire is not used).
fn plate(_tire: &FeTire, soil: &Soil, model: SoilModel, opts: &TestOptions) -> Result<VirtualTestResult> {
    let base = match opts.fidelity {
        Fidelity::Quick => crate::soil::plate::PlateOptions::quick(),
        Fidelity::Full | Fidelity::Fine => crate::soil::plate::PlateOptions::full(),
    };
    let base = crate::soil::plate::PlateOptions {
        out_dir: opts.out_dir.clone(),
        at_rest: opts.soil_rig.at_rest,
        ..base
    };
    crate::soil::plate::plate_survey(soil, model, base, opts.fidelity.name())
}

/// Load–sinkage with the corrected set's kbz and kvr for its `ktot_soil`.
fn load_sinkage_corrected(
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
) -> Result<VirtualTestResult> {
    load_sinkage(tire, soil, model, opts, sinkage::TireVertical::corrected_set())
}

/// The soil tests' names, in [`SoilTest::ALL`]'s order.
pub fn names() -> Vec<&'static str> {
    SoilTest::ALL.iter().map(|t| t.name()).collect()
}

/// Runs one soil test by name ([`SoilTest::run`]).
pub fn run_test(
    name: &str,
    tire: &FeTire,
    soil: &Soil,
    model: SoilModel,
    opts: &TestOptions,
) -> Result<VirtualTestResult> {
    match SoilTest::from_name(name) {
        Some(t) => t.run(tire, soil, model, opts),
        None => Err(FeError::InvalidModel(format!(
            "unknown soil test `{name}` (known: {}, all)",
            names().join(", ")
        ))),
    }
}

/// The name and properties of any virtual test, on a rigid surface or on soil (the names of
/// the two families differ).
pub fn spec_by_name(name: &str) -> Option<TestSpec> {
    RoadTest::from_name(name)
        .map(RoadTest::spec)
        .or_else(|| SoilTest::from_name(name).map(SoilTest::spec))
}

#[cfg(test)]
mod tests {
    use super::{SoilRole, SoilTest, spec_by_name};
    use crate::tire::RoadTest;

    /// The names are unique across both families and each one leads back to its test.
    #[test]
    fn names_are_unique_and_found() {
        for t in SoilTest::ALL {
            assert_eq!(SoilTest::from_name(t.name()), Some(t));
            assert_eq!(RoadTest::from_name(t.name()), None);
        }
        for t in RoadTest::ALL {
            assert_eq!(spec_by_name(t.name()), Some(t.spec()));
        }
        assert_eq!(spec_by_name("plate").map(|s| s.name), Some("plate"));
        assert_eq!(spec_by_name("sinkage"), None);
    }

    /// The roles: load–sinkage and spindle lateral in the table, the rolling tests on request,
    /// the plate and the motion resistance in the survey.
    #[test]
    fn roles() {
        let of = |r: SoilRole| -> Vec<&str> {
            SoilTest::ALL
                .iter()
                .filter(|t| t.role() == r)
                .map(|t| t.name())
                .collect()
        };
        assert_eq!(of(SoilRole::Table), ["load-sinkage", "spindle-lateral-soil"]);
        assert_eq!(of(SoilRole::Rolling), ["traction-soil", "steering-soil"]);
        assert_eq!(of(SoilRole::Survey), ["plate", "motion-resistance"]);
    }
}
