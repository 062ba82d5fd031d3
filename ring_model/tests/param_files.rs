//! Parameter files: every bad input names the file, the key and the value; tables interpolate.

use ring_model::paramfile::{BUILTIN, ParamSet, SurfaceParams};

fn corrected() -> String {
    BUILTIN[0].2.to_string()
}

fn err(text: &str) -> String {
    ParamSet::from_toml_str(text, "bad.toml").unwrap_err().to_string()
}

#[test]
fn builtin_sets_parse_and_default_is_the_corrected_set() {
    for (name, _, _) in BUILTIN {
        let s = ParamSet::builtin(name).unwrap();
        assert_eq!(s.name, *name);
        assert_eq!(s.surface_names(), vec!["rigid_road", "dense_sand"]);
    }
    let d = ParamSet::default_set();
    assert_eq!(d.name, "rhd_315_80r22_5_corrected");
    // SI inside: kbz 802.1806 kN/m → N/m
    assert!((d.tire[0].kbz - 802_180.6).abs() < 1e-6);
    assert!((d.nominal_load() - 18_911.0).abs() < 1e-9);
}

#[test]
fn unknown_key_is_named_with_a_suggestion() {
    let e = err(&corrected().replace("kbtheta = {", "kbteta = {"));
    assert!(
        e.contains("bad.toml") && e.contains("kbteta") && e.contains("kbtheta"),
        "{e}"
    );
}

#[test]
fn missing_key_is_named_with_its_unit() {
    let text: String = corrected()
        .lines()
        .filter(|l| !l.starts_with("kvr "))
        .collect::<Vec<_>>()
        .join("\n");
    let e = err(&text);
    assert!(
        e.contains("bad.toml") && e.contains("missing key `kvr`") && e.contains("N/m"),
        "{e}"
    );
}

#[test]
fn wrong_type_nan_nonpositive_and_bad_unit_are_rejected() {
    let e = err(&corrected().replace("mb = { value = 72.0, unit = \"kg\" }", "mb = \"heavy\""));
    assert!(e.contains("`mb`") && e.contains("heavy"), "{e}");
    let e = err(&corrected().replace("mb = { value = 72.0, unit = \"kg\" }", "mb = 72.0"));
    assert!(e.contains("`mb`") && e.contains("unit"), "{e}");
    let e = err(&corrected().replace(
        "kvr = { value = 16910.0, unit = \"kN/m\" }",
        "kvr = { value = nan, unit = \"kN/m\" }",
    ));
    assert!(e.contains("`kvr`") && e.contains("NaN") && e.contains("finite"), "{e}");
    let e = err(&corrected().replace(
        "kvr = { value = 16910.0, unit = \"kN/m\" }",
        "kvr = { value = -5.0, unit = \"kN/m\" }",
    ));
    assert!(e.contains("`kvr`") && e.contains("-5") && e.contains("> 0"), "{e}");
    let e = err(&corrected().replace(
        "mb = { value = 72.0, unit = \"kg\" }",
        "mb = { value = 0.0, unit = \"kg\" }",
    ));
    assert!(e.contains("`mb`") && e.contains("> 0"), "{e}");
    let e = err(&corrected().replace(
        "kvr = { value = 16910.0, unit = \"kN/m\" }",
        "kvr = { value = 16910.0, unit = \"kN s/m\" }",
    ));
    assert!(e.contains("`kvr`") && e.contains("kN s/m") && e.contains("N/m"), "{e}");
    let e = err(&corrected().replace("type = \"soil\"", "type = \"mud\""));
    assert!(e.contains("mud") && e.contains("rigid"), "{e}");
    let e = err("[set\nname=");
    assert!(e.contains("bad.toml") && e.contains("TOML"), "{e}");
}

#[test]
fn missing_file_and_unknown_name_are_errors() {
    let e = ParamSet::load("no/such/file.toml").unwrap_err().to_string();
    assert!(e.contains("no/such/file.toml"), "{e}");
    let e = ParamSet::load("no_such_set").unwrap_err().to_string();
    assert!(
        e.contains("no_such_set") && e.contains("rhd_315_80r22_5_corrected"),
        "{e}"
    );
    let e = ParamSet::default_set().resolve("mud", 18911.0).unwrap_err().to_string();
    assert!(e.contains("mud") && e.contains("dense_sand"), "{e}");
}

#[test]
fn load_tables_interpolate_linearly_and_clamp() {
    let text = corrected()
        .replace(
            "loads = { value = [18.911], unit = \"kN\" }",
            "loads = { value = [10.0, 30.0], unit = \"kN\" }",
        )
        .replace(
            "kbz = { value = 802.1806, unit = \"kN/m\" }",
            "kbz = { value = [700.0, 900.0], unit = \"kN/m\" }",
        )
        .replace(
            "kk = { value = 100.624, unit = \"kN\" }",
            "kk = { value = [60.0, 140.0], unit = \"kN\" }",
        );
    let set = ParamSet::from_toml_str(&text, "table.toml").unwrap();
    let r = set.resolve("rigid_road", 20e3).unwrap();
    assert!((r.tire.kbz - 800e3).abs() < 1e-6);
    let SurfaceParams::Rigid(c) = r.surface else {
        panic!("rigid")
    };
    assert!((c.kk - 100e3).abs() < 1e-6);
    let r = set.resolve("rigid_road", 40e3).unwrap();
    assert!(
        (r.tire.kbz - 900e3).abs() < 1e-6 && (r.load - 30e3).abs() < 1e-9 && (r.requested_load - 40e3).abs() < 1e-9
    );
    // a table with the wrong number of entries is refused
    let e = err(&text.replace("[700.0, 900.0]", "[700.0, 800.0, 900.0]"));
    assert!(e.contains("`kbz`") && e.contains("2 values"), "{e}");
    let e = err(&text.replace("[10.0, 30.0]", "[30.0, 10.0]"));
    assert!(e.contains("ascending"), "{e}");
}

#[test]
fn written_sets_read_back_identically() {
    for (name, _, _) in BUILTIN {
        let set = ParamSet::builtin(name).unwrap();
        let text = set.to_toml_string();
        let mut back = ParamSet::from_toml_str(&text, "written").unwrap();
        back.origin = set.origin.clone();
        assert_eq!(back, set, "{name}");
    }
}

#[test]
fn builder_writes_a_set_that_validates_like_a_file() {
    use ring_model::paramfile::SetBuilder;
    use ring_model::params::{RigidParams, TireParams};
    let base = ParamSet::default_set();
    let to_vec = |specs: &[ring_model::params::ParamSpec], vals: &[f64]| {
        specs
            .iter()
            .zip(vals)
            .map(|(s, v)| (s.key.to_string(), *v))
            .collect::<Vec<_>>()
    };
    let ring_model::paramfile::SurfaceTable::Rigid(r) = &base.surfaces[0].table else {
        panic!()
    };
    let mut b = SetBuilder {
        name: "built".into(),
        loads: vec![10e3, 30e3],
        tire: vec![
            to_vec(&TireParams::SPECS, &base.tire[0].to_array()),
            to_vec(&TireParams::SPECS, &base.tire[0].to_array()),
        ],
        surfaces: vec![(
            "rigid_road".into(),
            None,
            vec![to_vec(&RigidParams::SPECS, &r[0].to_array()); 2],
        )],
        provenance: vec![("commit".into(), "abc".into())],
        ..SetBuilder::default()
    };
    b.tire[1].iter_mut().find(|(k, _)| k == "kbz").unwrap().1 = 900e3;
    let set = b.build("builder").unwrap();
    assert!((set.resolve("rigid_road", 20e3).unwrap().tire.kbz - 0.5 * (base.tire[0].kbz + 900e3)).abs() < 1e-6);
    assert_eq!(set.provenance, vec![("commit".to_string(), "abc".to_string())]);
    // a missing value is an error naming the key, not a silent default
    b.tire[0].retain(|(k, _)| k != "kvr");
    let e = b.build("builder").unwrap_err().to_string();
    assert!(e.contains("kvr"), "{e}");
}
