//! Sets tabulated over load and inflation pressure: the file forms, bilinear interpolation,
//! clamping and the refusal of a pressure outside the table, stacking and slicing.

use ring_model::paramfile::{BUILTIN, ParamSet, SurfaceParams};

/// The corrected set over loads 10 / 30 kN and pressures 500 / 700 kPa, with kbz and kk
/// tabulated as the bilinear function `f(F, p) = a + b F + c p + d F p` (so interpolation is
/// exact) and kvr per load only.
fn grid_set() -> String {
    let f = |load_kn: f64, p_kpa: f64| 300.0 + 10.0 * load_kn + 0.5 * p_kpa + 0.02 * load_kn * p_kpa;
    let row = |p: f64| format!("[{}, {}]", f(10.0, p), f(30.0, p));
    BUILTIN[0]
        .2
        .replace(
            "loads = { value = [18.911], unit = \"kN\" }",
            "loads = { value = [10.0, 30.0], unit = \"kN\" }\npressures = { value = [500, 700], unit = \"kPa\" }\nnominal_pressure = { value = 600, unit = \"kPa\" }",
        )
        .replace(
            "kbz = { value = 802.1806, unit = \"kN/m\" }",
            &format!("kbz = {{ value = [{}, {}], unit = \"kN/m\" }}", row(500.0), row(700.0)),
        )
        .replace(
            "kk = { value = 100.624, unit = \"kN\" }",
            &format!("kk = {{ value = [{}, {}], unit = \"kN\" }}", row(500.0), row(700.0)),
        )
        .replace(
            "kvr = { value = 16910.0, unit = \"kN/m\" }",
            "kvr = { value = [15000.0, 19000.0], unit = \"kN/m\" }",
        )
}

fn bilinear(load: f64, p: f64) -> f64 {
    // the same function in SI: load N, pressure Pa, value N/m (kN/m × 1e3)
    let (fk, pk) = (load / 1e3, p / 1e3);
    1e3 * (300.0 + 10.0 * fk + 0.5 * pk + 0.02 * fk * pk)
}

fn err(text: &str) -> String {
    ParamSet::from_toml_str(text, "grid.toml").unwrap_err().to_string()
}

#[test]
fn the_three_value_forms_fill_the_grid() {
    let set = ParamSet::from_toml_str(&grid_set(), "grid.toml").unwrap();
    assert_eq!(set.pressures, vec![500e3, 700e3]);
    assert_eq!(set.nominal_pressure, Some(600e3));
    assert_eq!(set.tire.len(), 4);
    // rows per pressure
    assert_eq!(set.tire[set.node(1, 0)].kbz, bilinear(30e3, 500e3));
    assert_eq!(set.tire[set.node(0, 1)].kbz, bilinear(10e3, 700e3));
    // one array over the loads: the same at every pressure; a scalar: every node
    assert_eq!(set.tire[set.node(1, 0)].kvr, set.tire[set.node(1, 1)].kvr);
    assert!(set.tire.iter().all(|t| t.mb == set.tire[0].mb));
}

#[test]
fn interpolation_is_bilinear_and_exact_for_a_bilinear_table() {
    let set = ParamSet::from_toml_str(&grid_set(), "grid.toml").unwrap();
    for (load, p) in [(10e3, 500e3), (20e3, 600e3), (17.3e3, 523e3), (28e3, 690e3)] {
        let r = set.resolve_at("rigid_road", load, Some(p)).unwrap();
        let want = bilinear(load, p);
        assert!(
            (r.tire.kbz - want).abs() < 1e-6 * want,
            "{load} {p}: {} vs {want}",
            r.tire.kbz
        );
        let SurfaceParams::Rigid(road) = r.surface else {
            panic!("rigid")
        };
        assert!((road.kk - want).abs() < 1e-6 * want);
        assert_eq!(r.pressure, Some(p));
    }
    // no pressure asked for: the nominal one
    let r = set.resolve("rigid_road", 20e3).unwrap();
    assert_eq!(r.pressure, Some(600e3));
    assert!((r.tire.kbz - bilinear(20e3, 600e3)).abs() < 1e-6);
}

#[test]
fn interpolation_clamps_and_the_check_refuses_outside_the_table() {
    let set = ParamSet::from_toml_str(&grid_set(), "grid.toml").unwrap();
    let r = set.resolve_at("rigid_road", 20e3, Some(900e3)).unwrap();
    assert_eq!(r.pressure, Some(700e3));
    assert!((r.tire.kbz - bilinear(20e3, 700e3)).abs() < 1e-6);
    assert_eq!(set.check_pressure(650e3).unwrap(), 650e3);
    assert_eq!(set.check_pressure(700e3).unwrap(), 700e3);
    let e = set.check_pressure(450e3).unwrap_err().to_string();
    assert!(e.contains("450.0 kPa") && e.contains("500.0–700.0 kPa"), "{e}");
    assert!(set.check_pressure(f64::NAN).is_err());
    // a set at one pressure refuses any pressure, and its interpolation has none
    let one = ParamSet::default_set();
    let e = one.check_pressure(586e3).unwrap_err().to_string();
    assert!(
        e.contains("rhd_315_80r22_5_corrected") && e.contains("one pressure"),
        "{e}"
    );
    assert_eq!(one.resolve("rigid_road", 18_911.0).unwrap().pressure, None);
}

#[test]
fn bad_pressure_tables_are_named() {
    let text = grid_set();
    let e = err(&text.replace("[500, 700]", "[700, 500]"));
    assert!(e.contains("`pressures`") && e.contains("ascending"), "{e}");
    let e = err(&text.replace("value = 600, unit = \"kPa\"", "value = 900, unit = \"kPa\""));
    assert!(e.contains("nominal_pressure") && e.contains("500–700 kPa"), "{e}");
    let e = err(&text.replace("[500, 700], unit = \"kPa\"", "[500, 600, 700], unit = \"kPa\""));
    assert!(e.contains("`kbz`") && e.contains("3 rows"), "{e}");
    let e = err(&text.replace("unit = \"kPa\" }\nnominal", "unit = \"kN\" }\nnominal"));
    assert!(e.contains("`pressures`") && e.contains("kN"), "{e}");
    let single = BUILTIN[0].2.replace(
        "loads = { value = [18.911], unit = \"kN\" }",
        "loads = { value = [18.911], unit = \"kN\" }\nnominal_pressure = { value = 600, unit = \"kPa\" }",
    );
    let e = err(&single);
    assert!(
        e.contains("nominal_pressure") && e.contains("without `pressures`"),
        "{e}"
    );
    // a row of the wrong length
    let e = err(&text.replacen("], [", ", 1.0], [", 1));
    assert!(e.contains("`kbz`") && e.contains("in each row"), "{e}");
}

#[test]
fn a_grid_set_is_written_and_read_back_identically() {
    let set = ParamSet::from_toml_str(&grid_set(), "grid.toml").unwrap();
    let text = set.to_toml_string();
    assert!(
        text.contains("pressures = { value = [500.0, 700.0], unit = \"kPa\" }"),
        "{text}"
    );
    assert!(text.contains("nominal_pressure = { value = 600.0, unit = \"kPa\" }"));
    let mut back = ParamSet::from_toml_str(&text, "written").unwrap();
    back.origin = set.origin.clone();
    assert_eq!(back, set);
}

#[test]
fn slices_stack_back_into_the_grid() {
    let set = ParamSet::from_toml_str(&grid_set(), "grid.toml").unwrap();
    let low = set.at_pressure(Some(500e3));
    let high = set.at_pressure(Some(700e3));
    assert!(low.pressures.is_empty() && low.tire.len() == 2);
    assert_eq!(low.tire[1].kbz, bilinear(30e3, 500e3));
    assert_eq!(low.name, "rhd_315_80r22_5_corrected_500.0kPa");
    // between the nodes: the set at the pressure resolves to the bilinear value
    let mid = set.at_pressure(Some(640e3));
    let r = mid.resolve("rigid_road", 23e3).unwrap();
    assert!((r.tire.kbz - bilinear(23e3, 640e3)).abs() < 1e-6 * r.tire.kbz);
    assert_eq!(r.pressure, None);
    // the nominal pressure; clamped outside
    assert_eq!(set.at_pressure(None).tire, set.at_pressure(Some(600e3)).tire);
    assert_eq!(set.at_pressure(Some(1e6)).tire, high.tire);
    // any order of the slices
    let mut stacked =
        ParamSet::stack_pressures(&set.name, &[(700e3, high.clone()), (500e3, low.clone())], 600e3).unwrap();
    stacked.provenance = set.provenance.clone();
    stacked.origin = set.origin.clone();
    assert_eq!(stacked, set);
    // refused: a repeated pressure, a nominal outside, slices of other loads
    assert!(ParamSet::stack_pressures("x", &[(500e3, low.clone()), (500e3, high.clone())], 500e3).is_err());
    assert!(ParamSet::stack_pressures("x", &[(500e3, low.clone()), (700e3, high.clone())], 800e3).is_err());
    let mut other = high.clone();
    other.loads = vec![11e3, 30e3];
    let e = ParamSet::stack_pressures("x", &[(500e3, low), (700e3, other)], 600e3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("other loads"), "{e}");
}

/// The shipped RHD table over pressure (70, 85, 100, 110 psi): each interior pressure computed
/// from its two neighbours stacked alone gives the FE's own node within 2 % for the stiffnesses
/// of the inflated carcass (ktot, kbx, kbθ, kby, kbγ, kl; a power law p^e with |e| ≤ 1 misses by
/// at most 0.6 % over these spans, the rest is the FE's scatter). The contact's quantities (a,
/// kk, kf, kM) are not smooth in pressure on the Quick mesh (its contact length moves in whole
/// elements) and are left out.
#[test]
fn the_shipped_rhd_table_interpolates_its_interior_pressures() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../param_sets/rhd_315_80r22_5_fe_pressures.toml"
    );
    let set = ParamSet::from_file(std::path::Path::new(path)).unwrap();
    let p = set.pressures.clone();
    assert!(p.len() >= 3, "{p:?}");
    assert!(set.between_neighbours(0).is_err() && set.between_neighbours(p.len() - 1).is_err());
    for (k, &pk) in p.iter().enumerate().take(p.len() - 1).skip(1) {
        let two = set.between_neighbours(k).unwrap();
        for &load in &set.loads {
            let fe = set.resolve_at("rigid_road", load, Some(pk)).unwrap();
            let between = two.resolve_at("rigid_road", load, None).unwrap();
            let (SurfaceParams::Rigid(a), SurfaceParams::Rigid(b)) = (fe.surface, between.surface) else {
                panic!("rigid")
            };
            for (name, x, y) in [
                ("ktot", a.ktot, b.ktot),
                ("kl", a.kl, b.kl),
                ("kbx", fe.tire.kbx, between.tire.kbx),
                ("kbtheta", fe.tire.kbtheta, between.tire.kbtheta),
                ("kby", fe.tire.kby, between.tire.kby),
                ("kbgamma", fe.tire.kbgamma, between.tire.kbgamma),
            ] {
                let e = y / x - 1.0;
                assert!(
                    e.abs() < 0.02,
                    "{name} at {load} N, {pk} Pa: interpolated {:+.2} % off the FE node",
                    100.0 * e
                );
            }
        }
    }
}
