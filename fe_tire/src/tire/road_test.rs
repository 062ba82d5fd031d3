//! The virtual tests on rigid surfaces, each named once with its properties
//! ([`TestSpec`]) and the function that runs it.

use super::{
    FeTire, drop_test, drum_slip, footprint, lateral, load_deflection, masses, modes, rotation, spindle_lateral,
    steering, tilt, tread_drop, tread_only,
};
use crate::vtest::{TestOptions, TestSpec, VirtualTestResult};
use fe_engine::error::FeError;

/// A virtual test of the tire on a rigid surface (Slade 2009, ch. 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RoadTest {
    Masses,
    LoadDeflection,
    Footprint,
    TreadOnly,
    TreadDrop,
    Drop,
    Rotation,
    Lateral,
    Tilt,
    SpindleLateral,
    DrumSlip,
    Steering,
    Modes,
}

/// A rigid-surface test's function.
pub type RoadRun = fn(&FeTire, &TestOptions) -> Result<VirtualTestResult, FeError>;

/// One row of the table of the rigid-surface tests.
struct Row {
    spec: TestSpec,
    /// One of the table regeneration's tests (`fea_offline regenerate`): the footprint and the
    /// tread drop are diagnoses run by name only.
    in_table: bool,
    run: RoadRun,
}

const fn row(name: &'static str, cost_s: f64, method_revision: u64, load_independent: bool, run: RoadRun) -> Row {
    Row {
        spec: TestSpec {
            name,
            cost_s,
            method_revision,
            load_independent,
        },
        in_table: true,
        run,
    }
}

/// Expected cost of a test the regeneration does not run: not measured, counted as long.
const UNMEASURED_COST_S: f64 = 300.0;

impl RoadTest {
    /// Every rigid-surface test, in the thesis's order.
    pub const ALL: [RoadTest; 13] = [
        RoadTest::Masses,
        RoadTest::LoadDeflection,
        RoadTest::Footprint,
        RoadTest::TreadOnly,
        RoadTest::TreadDrop,
        RoadTest::Drop,
        RoadTest::Rotation,
        RoadTest::Lateral,
        RoadTest::Tilt,
        RoadTest::SpindleLateral,
        RoadTest::DrumSlip,
        RoadTest::Steering,
        RoadTest::Modes,
    ];

    /// The table: name, expected Quick cost (s), method revision, load independence, function.
    /// Revision 1 of the drum-slip and steering tests: steady-state transport, replacing the
    /// extrapolated 30° Lagrangian rolls. Load independent: the masses (no load), the lateral
    /// and tilt tests (rim fixed, the thesis's fixed 2 × 15 kN).
    const fn row(self) -> Row {
        match self {
            RoadTest::Masses => row("masses", 0.0, 0, true, masses),
            RoadTest::LoadDeflection => row("load-deflection", 8.0, 0, false, load_deflection),
            RoadTest::Footprint => Row {
                in_table: false,
                ..row("footprint", UNMEASURED_COST_S, 0, false, footprint)
            },
            RoadTest::TreadOnly => row("tread-only", 1.0, 0, false, tread_only),
            RoadTest::TreadDrop => Row {
                in_table: false,
                ..row("tread-drop", UNMEASURED_COST_S, 0, false, tread_drop)
            },
            RoadTest::Drop => row("drop", 54.0, 0, false, drop_test),
            RoadTest::Rotation => row("rotation", 13.0, 0, false, rotation),
            RoadTest::Lateral => row("lateral", 12.0, 0, true, lateral),
            RoadTest::Tilt => row("tilt", 30.0, 0, true, tilt),
            RoadTest::SpindleLateral => row("spindle-lateral", 35.0, 0, false, spindle_lateral),
            RoadTest::DrumSlip => row("drum-slip", 30.0, 1, false, drum_slip),
            RoadTest::Steering => row("steering", 66.0, 1, false, steering),
            RoadTest::Modes => row("modes", 3.0, 0, false, modes),
        }
    }

    /// The test's name and properties.
    pub const fn spec(self) -> TestSpec {
        self.row().spec
    }

    /// The test's name (`"load-deflection"`).
    pub const fn name(self) -> &'static str {
        self.row().spec.name
    }

    /// Whether the table regeneration runs it (every test but the footprint and the tread drop).
    pub fn in_table(self) -> bool {
        self.row().in_table
    }

    /// The test of that name.
    pub fn from_name(name: &str) -> Option<RoadTest> {
        RoadTest::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Runs the test.
    pub fn run(self, tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
        (self.row().run)(tire, opts)
    }

    /// The function that runs it.
    pub fn run_fn(self) -> RoadRun {
        self.row().run
    }
}

/// The rigid-surface tests' names, in the thesis's order.
pub fn names() -> Vec<&'static str> {
    RoadTest::ALL.iter().map(|t| t.name()).collect()
}

/// Runs one rigid-surface test by name.
pub fn run_test(name: &str, tire: &FeTire, opts: &TestOptions) -> Result<VirtualTestResult, FeError> {
    match RoadTest::from_name(name) {
        Some(t) => t.run(tire, opts),
        None => Err(FeError::InvalidModel(format!(
            "unknown tire test `{name}` (known: {}, all)",
            names().join(", ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::RoadTest;

    /// The names are unique and each one leads back to its test.
    #[test]
    fn names_are_unique_and_found() {
        for t in RoadTest::ALL {
            assert_eq!(RoadTest::from_name(t.name()), Some(t));
        }
        assert_eq!(RoadTest::from_name("drum"), None);
    }

    /// The regeneration's rigid-road tests, in the order its results list them.
    #[test]
    fn table_tests() {
        let table: Vec<&str> = RoadTest::ALL
            .iter()
            .filter(|t| t.in_table())
            .map(|t| t.name())
            .collect();
        assert_eq!(
            table,
            [
                "masses",
                "load-deflection",
                "tread-only",
                "drop",
                "rotation",
                "lateral",
                "tilt",
                "spindle-lateral",
                "drum-slip",
                "steering",
                "modes"
            ]
        );
    }
}
