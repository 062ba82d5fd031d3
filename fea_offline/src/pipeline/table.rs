//! From virtual-test results to a rigid ring parameter table (the `param_sets/` format).
//!
//! Every value comes from a virtual test, through `ring_model`'s identification formulas (the
//! tests call them) and the mapping of `ring_model.md`:
//! `kbz = kbx = 1/(1/ktot − 1/kvr)`, `cbz = cbx = 1/(1/Ctot − 1/cvr)` (thesis method) or the
//! fitted dampers, `kcx = kk/a`, `σ = kf/kl`, `ktot,soil = ksoil ⊕ kbz ⊕ kvr`,
//! `kl,soil = 1/(1/kl,tot,soil − 1/kl)`, `kcx,soil = kk,soil/a_soil`, `σ_soil = kf,soil/kl,tot,soil`.
//! What no FE test can give (the rim, which is rigid and not modelled; μ, the FE's friction
//! coefficient) is taken from the tire file and says so in the provenance.

use super::Identified;
use ring_model::identify::{series, series_remainder, series3};
use ring_model::paramfile::{SetBuilder, SoilModel};
use ring_model::params::{RigidParams, SoilParams, TireParams};

/// A value, or an error naming what is missing.
fn need(map: &Identified, key: &str, what: &str) -> Result<f64, String> {
    map.get(key)
        .ok_or_else(|| format!("no `{key}` from {what}: that test did not run or did not identify it"))
}

/// The sidewall's radial spring `kbz = ktot ⊖ kvr` (ring_model.md) from the road results.
pub fn kbz_of(road: &Identified) -> Result<f64, String> {
    let ktot = need(road, RigidParams::KTOT, "the load-deflection test")?;
    let kvr = need(road, TireParams::KVR, "the tread-only test")?;
    let kbz = series_remainder(ktot, kvr);
    if !kbz.is_finite() {
        return Err(format!(
            "kvr {kvr:.0} N/m is not stiffer than ktot {ktot:.0} N/m: no sidewall spring kbz can be in series"
        ));
    }
    Ok(kbz)
}

/// One load's tire group (`[tire]`), from the rigid-road results.
pub fn tire_group(road: &Identified, rim: &RimValues, b: f64) -> Result<Group, String> {
    let kvr = need(road, TireParams::KVR, "the tread-only test")?;
    let kbz = kbz_of(road)?;
    let cbz = match road.get(TireParams::CBZ) {
        Some(c) => c,
        None => {
            let ctot = need(road, RigidParams::CTOT, "the drop test")?;
            let cvr = need(road, TireParams::CVR, "the tread drop test")?;
            let c = series_remainder(ctot, cvr);
            if !c.is_finite() {
                return Err(format!(
                    "Ctot {ctot:.1} N s/m is not smaller than cvr {cvr:.1} N s/m: the dampers in series have no solution (the single-mass formula's bias; use --identify fit)"
                ));
            }
            c
        }
    };
    let mut v = vec![
        (
            TireParams::R0.to_string(),
            need(road, TireParams::R0, "the tire description")?,
        ),
        (TireParams::B.to_string(), b),
        (TireParams::MA.to_string(), rim.mass),
        (
            TireParams::MB.to_string(),
            need(road, TireParams::MB, "the mass properties")?,
        ),
        (
            TireParams::MTREAD.to_string(),
            need(road, TireParams::MTREAD, "the mass properties")?,
        ),
        (TireParams::IAY.to_string(), rim.spin_inertia),
        (TireParams::IAX.to_string(), rim.tilt_inertia),
        (
            TireParams::IBY.to_string(),
            need(road, TireParams::IBY, "the mass properties")?,
        ),
        (
            TireParams::IBX.to_string(),
            need(road, TireParams::IBX, "the mass properties")?,
        ),
        // kbx = kbz and cbx = cbz (the thesis's) unless the fit gave its own (the vertical split)
        (TireParams::KBX.to_string(), road.get(TireParams::KBX).unwrap_or(kbz)),
        (TireParams::KBZ.to_string(), kbz),
        (TireParams::CBX.to_string(), road.get(TireParams::CBX).unwrap_or(cbz)),
        (TireParams::CBZ.to_string(), cbz),
        (TireParams::KVR.to_string(), kvr),
        (
            TireParams::CVR.to_string(),
            need(road, TireParams::CVR, "the tread drop test")?,
        ),
    ];
    for k in [
        TireParams::KBTHETA,
        TireParams::CBTHETA,
        TireParams::KBY,
        TireParams::CBY,
        TireParams::KBGAMMA,
        TireParams::CBGAMMA,
    ] {
        v.push((k.to_string(), need(road, k, "the sidewall tests")?));
    }
    Ok(v)
}

/// The rim: rigid and not modelled in the FE; its values come from the tire file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimValues {
    /// Mass, kg.
    pub mass: f64,
    /// Spin inertia, kg m².
    pub spin_inertia: f64,
    /// Tilt inertia, kg m².
    pub tilt_inertia: f64,
}

/// One load's rigid-road group.
pub fn rigid_group(road: &Identified, mu: f64, fallback: &Identified) -> Result<(Group, Vec<String>), String> {
    let mut notes = Vec::new();
    let kk = need(road, RigidParams::KK, "the drum slip test")?;
    let a = need(road, RigidParams::A, "the drum slip test (footprint)")?;
    let kl = need(road, RigidParams::KL, "the spindle lateral test")?;
    let kf = need(road, RigidParams::KF, "the steering test")?;
    let mut v = vec![
        (RigidParams::MU.to_string(), mu),
        (
            RigidParams::KTOT.to_string(),
            need(road, RigidParams::KTOT, "the load-deflection test")?,
        ),
        (RigidParams::KK.to_string(), kk),
        (RigidParams::KCX.to_string(), kk / a),
        (RigidParams::A.to_string(), a),
        (RigidParams::KL.to_string(), kl),
        (
            RigidParams::CL.to_string(),
            need(road, RigidParams::CL, "the spindle lateral test")?,
        ),
        (RigidParams::KF.to_string(), kf),
        (
            RigidParams::KM.to_string(),
            need(road, RigidParams::KM, "the steering test")?,
        ),
        (RigidParams::SIGMA.to_string(), kf / kl),
    ];
    if let Some(c) = road.get(RigidParams::CTOT) {
        v.push((RigidParams::CTOT.to_string(), c));
    }
    for (k, what) in [
        (RigidParams::FR, "rolling resistance"),
        (RigidParams::RR, "effective rolling radius"),
    ] {
        match road.get(k) {
            Some(x) => v.push((k.to_string(), x)),
            None => {
                let x = fallback
                    .get(k)
                    .ok_or_else(|| format!("no `{k}` from the FE and none to fall back on"))?;
                notes.push(format!("{k} ({what}) is not from the FE (the quasi-static FE rolling has no hysteresis); kept from the corrected thesis set: {x}"));
                v.push((k.to_string(), x));
            }
        }
    }
    Ok((v, notes))
}

/// The soil keys that come from the rolling tests on soil (traction, steering). Those tests run
/// only when asked for (`regenerate --soil-rolling`: tens of minutes each); at a load where one
/// did not run, the table takes its keys from the corrected thesis set's soil group and says so
/// ([`Borrowed`], [`borrowed_notes`]).
pub const SOIL_ROLLING_KEYS: [(&str, &str); 6] = [
    (SoilParams::KK_SOIL, "the traction test on soil"),
    (SoilParams::A_SOIL, "the traction test on soil (contact length)"),
    (SoilParams::FR_SOIL, "the traction test on soil"),
    (SoilParams::RR_SOIL, "the traction test on soil"),
    (SoilParams::KF_SOIL, "the steering test on soil"),
    (SoilParams::KM_SOIL, "the steering test on soil"),
];

/// A key of a load's soil group that the FE did not give, taken from the corrected set.
#[derive(Clone, Debug, PartialEq)]
pub struct Borrowed {
    pub key: String,
    /// The table surface (soil) it is borrowed on.
    pub surface: String,
    /// The FE test that would give it.
    pub test: String,
    /// Load, N.
    pub load: f64,
    /// The corrected set's value at that load.
    pub value: f64,
}

/// One parameter group's values in the table's order: (key, value).
pub type Group = Vec<(String, f64)>;

/// What a soil group is made of at one load.
pub struct SoilGroupInputs<'a> {
    /// The soil's name (its table surface).
    pub surface: &'a str,
    /// The soil tests' values.
    pub soil: &'a Identified,
    /// The road tests' values (kl, kvr).
    pub road: &'a Identified,
    /// The tire's kbz, N/m.
    pub kbz: f64,
    /// The soil's cohesion, Pa.
    pub cohesion: f64,
    /// The soil's friction angle, rad.
    pub friction_angle: f64,
    /// The tire–soil friction coefficient.
    pub mu: f64,
    /// The values a missing soil key falls back on.
    pub fallback: &'a Identified,
    /// The load, N.
    pub load: f64,
}

/// One load's soil group, its notes and the keys borrowed from the fallback.
pub struct SoilGroup {
    pub values: Group,
    pub notes: Vec<String>,
    pub borrowed: Vec<Borrowed>,
}

/// One load's soil group (`type = "soil"`): soil results plus the road's kl, kbz, kvr; the keys
/// of [`SOIL_ROLLING_KEYS`] the FE did not give come from `fallback` and are returned as
/// [`Borrowed`] (at `load`; [`borrowed_notes`] writes one note per key over the loads), the
/// other notes as text; `surface` names the soil in both.
pub fn soil_group(inputs: SoilGroupInputs) -> Result<SoilGroup, String> {
    let SoilGroupInputs {
        surface,
        soil,
        road,
        kbz,
        cohesion,
        friction_angle,
        mu,
        fallback,
        load,
    } = inputs;
    let mut borrowed = Vec::new();
    let mut take = |k: &str, what: &str| -> Result<f64, String> {
        match soil.get(k) {
            Some(x) => Ok(x),
            None => {
                let x = fallback
                    .get(k)
                    .ok_or_else(|| format!("no `{k}` from {what} and none to fall back on"))?;
                borrowed.push(Borrowed {
                    key: k.into(),
                    surface: surface.into(),
                    test: what.into(),
                    load,
                    value: x,
                });
                Ok(x)
            }
        }
    };
    let ksoil = need(soil, SoilParams::KSOIL, "the load-sinkage test")?;
    let kvr = need(road, TireParams::KVR, "the tread-only test")?;
    let kl = need(road, RigidParams::KL, "the spindle lateral test on road")?;
    let mut extra = Vec::new();
    // kl,tot,soil and cl,soil from the spindle lateral test on soil; without its result the
    // corrected set's soil spring kl,soil in series with the FE tire's kl
    let klts = match soil.get(SoilParams::KL_TOT_SOIL) {
        Some(x) => x,
        None => {
            let kls = fallback
                .get(SoilParams::KL_SOIL)
                .ok_or("no `kl_tot_soil` from the spindle lateral test on soil and no kl_soil to fall back on")?;
            let x = series(kl, kls);
            extra.push(format!("kl_tot_soil on {surface} (the spindle lateral test on soil) is not from the FE (no spindle lateral result on this soil): the corrected thesis set's soil spring kl_soil = {kls} N/m in series with the FE tire's kl"));
            x
        }
    };
    let kks = take(SoilParams::KK_SOIL, SOIL_ROLLING_KEYS[0].1)?;
    let a_s = take(SoilParams::A_SOIL, SOIL_ROLLING_KEYS[1].1)?;
    let frs = take(SoilParams::FR_SOIL, SOIL_ROLLING_KEYS[2].1)?;
    let rrs = take(SoilParams::RR_SOIL, SOIL_ROLLING_KEYS[3].1)?;
    let kfs = take(SoilParams::KF_SOIL, SOIL_ROLLING_KEYS[4].1)?;
    let kms = take(SoilParams::KM_SOIL, SOIL_ROLLING_KEYS[5].1)?;
    let kls = series_remainder(klts, kl);
    if !kls.is_finite() {
        return Err(format!(
            "kl,tot,soil {klts:.0} N/m is not softer than kl {kl:.0} N/m: no soil spring kl,soil can be in series"
        ));
    }
    let mut v = vec![
        (RigidParams::MU.to_string(), mu),
        (SoilParams::KSOIL.to_string(), ksoil),
        (SoilParams::KTOT_SOIL.to_string(), series3(ksoil, kbz, kvr)),
        (SoilParams::KK_SOIL.to_string(), kks),
        (SoilParams::KCX_SOIL.to_string(), kks / a_s),
        (SoilParams::A_SOIL.to_string(), a_s),
        (SoilParams::FR_SOIL.to_string(), frs),
        (SoilParams::RR_SOIL.to_string(), rrs),
        (SoilParams::KL_TOT_SOIL.to_string(), klts),
        (SoilParams::KL_SOIL.to_string(), kls),
        (
            SoilParams::CL_SOIL.to_string(),
            take(SoilParams::CL_SOIL, "the spindle lateral test on soil")?,
        ),
        (SoilParams::KF_SOIL.to_string(), kfs),
        (SoilParams::KM_SOIL.to_string(), kms),
        (SoilParams::SIGMA_SOIL.to_string(), kfs / klts),
        (SoilParams::COHESION.to_string(), cohesion),
        (SoilParams::FRICTION_ANGLE.to_string(), friction_angle),
    ];
    v.retain(|(_, x)| x.is_finite());
    Ok(SoilGroup {
        values: v,
        notes: extra,
        borrowed,
    })
}

/// The words of a table note that names the loads where a key is not from the FE.
pub const NOT_FE_AT: &str = "is not from the FE at ";

/// One note per borrowed key (and surface and test) naming the loads where the FE did not
/// give it, and the corrected set's value there (one value when it is the same at those
/// loads), e.g. `kk_soil on dense_sand (the traction test on soil) is not from the FE at 10000,
/// 30000 N (…); kept from the corrected thesis set: 23635` — the form [`note_borrows`] reads
/// back from a table file.
pub fn borrowed_notes(borrowed: &[Borrowed]) -> Vec<String> {
    let mut keys: Vec<(&str, &str, &str)> = Vec::new();
    for b in borrowed {
        if !keys.contains(&(b.key.as_str(), b.surface.as_str(), b.test.as_str())) {
            keys.push((&b.key, &b.surface, &b.test));
        }
    }
    keys.iter()
        .map(|&(key, surface, test)| {
            let mut at: Vec<&Borrowed> = borrowed.iter().filter(|b| b.key == key && b.surface == surface && b.test == test).collect();
            at.sort_by(|a, b| a.load.total_cmp(&b.load));
            at.dedup_by(|a, b| a.load == b.load);
            let loads: Vec<String> = at.iter().map(|b| format!("{:.0}", b.load)).collect();
            let values = if at.iter().all(|b| b.value == at[0].value) {
                format!("{}", at[0].value)
            } else {
                at.iter().map(|b| format!("{} ({:.0} N)", b.value, b.load)).collect::<Vec<_>>().join(", ")
            };
            format!("{key} on {surface} ({test}) {NOT_FE_AT}{} N (that FE test on soil was not run there: `regenerate --soil-rolling`, SOIL.md); kept from the corrected thesis set: {values}", loads.join(", "))
        })
        .collect()
}

/// Whether a table note says that `key` on `surface` is not from the FE at `load` (N): a note
/// that names loads ([`NOT_FE_AT`]) covers those, one that names none every load; one that
/// names no surface (`key (…`) every surface.
pub fn note_borrows(note: &str, key: &str, surface: &str, load: f64) -> bool {
    let on_surface = note.starts_with(&format!("{key} on {surface} (")) || note.starts_with(&format!("{key} ("));
    if !(on_surface && note.contains("not from the FE")) {
        return false;
    }
    match note.split_once(NOT_FE_AT).and_then(|(_, rest)| rest.split_once(" N ")) {
        Some((loads, _)) => loads
            .split(", ")
            .any(|l| l.parse::<f64>().is_ok_and(|x| (x - load).abs() < 0.5)),
        None => true,
    }
}

/// A builder for the whole set.
pub fn builder(name: &str, tire_name: &str, description: &str, loads: &[f64]) -> SetBuilder {
    SetBuilder {
        name: name.to_string(),
        tire_name: tire_name.to_string(),
        description: description.to_string(),
        loads: loads.to_vec(),
        ..SetBuilder::default()
    }
}

/// Surface kind for the builder.
pub fn soil_kind() -> Option<SoilModel> {
    Some(SoilModel::Linear)
}

#[cfg(test)]
mod tests {
    use super::{Borrowed, borrowed_notes, note_borrows};

    /// A key borrowed at two loads gives one note listing them (one value when equal, each
    /// load's otherwise); the report reads it back per load.
    #[test]
    fn borrowed_keys_make_one_note_per_key_read_per_load() {
        let b = |key: &str, surface: &str, load: f64, value: f64| Borrowed {
            key: key.into(),
            surface: surface.into(),
            test: "the traction test on soil".into(),
            load,
            value,
        };
        let notes = borrowed_notes(&[
            b("kk_soil", "dense_sand", 30_000.0, 23635.0),
            b("rr_soil", "dense_sand", 10_000.0, 0.458),
            b("kk_soil", "dense_sand", 10_000.0, 23635.0),
            b("rr_soil", "dense_sand", 30_000.0, 0.47),
            b("kk_soil", "loose_sand", 10_000.0, 23635.0),
        ]);
        assert_eq!(notes.len(), 3, "{notes:?}");
        let kk = &notes[0];
        assert!(
            kk.starts_with("kk_soil on dense_sand (the traction test on soil) is not from the FE at 10000, 30000 N ("),
            "{kk}"
        );
        assert!(kk.ends_with("kept from the corrected thesis set: 23635"), "{kk}");
        assert!(notes[1].ends_with("0.458 (10000 N), 0.47 (30000 N)"), "{}", notes[1]);
        assert!(
            note_borrows(kk, "kk_soil", "dense_sand", 30_000.0) && note_borrows(kk, "kk_soil", "dense_sand", 10_000.0)
        );
        assert!(!note_borrows(kk, "kk_soil", "dense_sand", 18_911.0));
        assert!(!note_borrows(kk, "kk", "dense_sand", 30_000.0));
        // each surface's own note
        assert!(!note_borrows(kk, "kk_soil", "loose_sand", 30_000.0));
        assert!(
            note_borrows(&notes[2], "kk_soil", "loose_sand", 10_000.0)
                && !note_borrows(&notes[2], "kk_soil", "dense_sand", 10_000.0)
        );
        // a note that names no load covers every load, one that names no surface every surface
        assert!(note_borrows(
            "mu (friction) is not from the FE (no friction test)",
            "mu",
            "rigid_road",
            18_911.0
        ));
    }
}
