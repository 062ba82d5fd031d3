//! What the application needs to know of a virtual test besides how to run it: its name, the
//! revision of its method, whether its result depends on the static load, and what it costs.
//! Each test family lists its tests with these in one table (`tire::RoadTest`,
//! `on_soil::SoilTest`) next to the function that runs each.

/// A virtual test's identity and properties, as the command line, the table regeneration, the
/// reuse of earlier results and the report use them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestSpec {
    /// The test's name: the command line's spelling (`fea_offline test load-deflection`) and the
    /// `test` field of every result, checkpoint and output file name.
    pub name: &'static str,
    /// Expected wall time at Quick fidelity on one thread, s (measured at 18.911 kN with two
    /// jobs at a time): only orders the regeneration's job queue, longest first.
    pub cost_s: f64,
    /// Revision of the test's method: raised when the method changes so that an earlier run's
    /// results of the old method are not reused (results written before revisions were
    /// recorded are revision 0).
    pub method_revision: u64,
    /// The procedure does not involve the static load (the rim is fixed and the forces are the
    /// thesis's fixed ones, or there is no load at all): the result at one load stands for
    /// every load.
    pub load_independent: bool,
}
