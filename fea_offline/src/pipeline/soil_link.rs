//! The soil side of `regenerate`: which tests run on a soil (the soil's shear strength for the
//! ring model's Janosi–Hanamoto limit is read with the soil, `regenerate::SoilInput`).

use fe_engine::FeError;
use fe_tire::on_soil::{SoilRole, SoilTest};
use fe_tire::soil::{Soil, SoilModel};
use fe_tire::tire::{FeTire, TestOptions, VirtualTestResult};
use std::sync::Arc;

/// A test the pipeline runs.
pub type JobFn = Box<dyn Fn(&FeTire, &TestOptions) -> Result<VirtualTestResult, FeError> + Send + Sync>;

/// The tests on `soil` at a load (with `model`, or the soil file's `default_model`) that give
/// the table's soil parameters: load–sinkage (ksoil) and the spindle lateral test on soil
/// (kl,tot,soil, cl,soil) ([`SoilRole::Table`]), and the rolling tests named in `rolling`
/// (traction: kk,soil, a_soil, Rr,soil, fr,soil; steering: kf,soil, kM,soil).
pub fn table_jobs(s: &Arc<Soil>, model: Option<SoilModel>, rolling: &[SoilTest]) -> Vec<(SoilTest, JobFn)> {
    // the material the soil file names unless one is asked for
    let model = model.unwrap_or(s.default_model);
    let job = |t: SoilTest| -> (SoilTest, JobFn) {
        let s = s.clone();
        // ktot,soil in the table is recomputed from the FE tire's own kbz and kvr; the test's
        // own figure uses the corrected set's (it runs in parallel with them)
        (
            t,
            Box::new(move |tire: &FeTire, o: &TestOptions| t.run(tire, &s, model, o)) as JobFn,
        )
    };
    // the rolling tests only when asked for: ≈ 25–45 min each at Quick (SOIL.md); without
    // them their keys come from the corrected set (table::soil_group)
    let mut v: Vec<_> = SoilTest::ALL
        .into_iter()
        .filter(|t| t.role() == SoilRole::Table)
        .map(job)
        .collect();
    v.extend(rolling.iter().map(|&t| job(t)));
    v
}

/// The soil survey, independent of the table's loads: the 15 cm plate pressure–sinkage test
/// (`soil::plate::plate_survey`, compared with the soil's reference Bekker curve) and the
/// motion resistance at the thesis's 1.5 bar, 6 kN, 25 km/h.
pub fn survey_jobs(s: &Arc<Soil>, model: Option<SoilModel>) -> Vec<(SoilTest, JobFn)> {
    // the material the soil file names unless one is asked for
    let model = model.unwrap_or(s.default_model);
    // both are filed under the table's first load: the plate has no load, and the motion
    // resistance runs at its fixed 6 kN (`resistance::MR_LOAD`)
    let job = |t: SoilTest| -> (SoilTest, JobFn) {
        let s = s.clone();
        (
            t,
            Box::new(move |tire: &FeTire, o: &TestOptions| {
                let mut r = t.run(tire, &s, model, o)?;
                r.load = o.load;
                Ok(r)
            }) as JobFn,
        )
    };
    SoilTest::ALL
        .into_iter()
        .filter(|t| t.role() == SoilRole::Survey)
        .map(job)
        .collect()
}

#[cfg(test)]
mod tests {
    use fe_tire::on_soil::SoilTest;

    /// The survey runs the 15 cm plate and the motion resistance on each soil.
    #[test]
    fn survey_has_the_plate_and_the_motion_resistance() {
        let names: Vec<&str> =
            super::survey_jobs(&std::sync::Arc::new(fe_tire::soil::load("dense_sand").unwrap()), None)
                .iter()
                .map(|(t, _)| t.name())
                .collect();
        assert_eq!(names, ["plate", "motion-resistance"]);
    }

    /// The table's tests on a soil: load–sinkage and spindle lateral, the rolling ones only
    /// when asked for.
    #[test]
    fn rolling_tests_only_when_asked_for() {
        let s = std::sync::Arc::new(fe_tire::soil::load("dense_sand").unwrap());
        let names =
            |r: &[SoilTest]| -> Vec<&str> { super::table_jobs(&s, None, r).iter().map(|(t, _)| t.name()).collect() };
        assert_eq!(names(&[]), ["load-sinkage", "spindle-lateral-soil"]);
        assert_eq!(
            names(&[SoilTest::TractionSoil]),
            ["load-sinkage", "spindle-lateral-soil", "traction-soil"]
        );
    }
}
