//! One test per verification row (`fea_offline verify` prints the same rows). Each case of
//! [`verify::cases`] runs once per test binary (cached); each test finds its row by the
//! quantity it checks, so that adding or reordering rows cannot point a test at another row,
//! and asserts it against the tolerance stated in `fe_engine::verify`. Per case, one more test
//! asserts that every checked row has its test and that no quantity appears twice.

use fe_engine::verify::{self, Row};
use std::sync::OnceLock;

/// The rows of the case named `name` in [`verify::cases`].
fn run_case(name: &str) -> Vec<Row> {
    let cases = verify::cases();
    let case = cases.iter().find(|c| c.name == name).unwrap_or_else(|| {
        let names: Vec<_> = cases.iter().map(|c| c.name).collect();
        panic!("no verification case `{name}` (cases: {})", names.join(", "))
    });
    (case.run)().unwrap_or_else(|e| panic!("case `{name}` failed: {e}"))
}

/// The one row of `rows` whose quantity is `quantity`; a missing (or repeated) row fails with
/// the list of the case's rows.
fn row<'a>(rows: &'a [Row], quantity: &str) -> &'a Row {
    let found: Vec<&Row> = rows.iter().filter(|r| r.quantity == quantity).collect();
    match found[..] {
        [r] => r,
        _ => panic!(
            "{} rows with quantity `{quantity}`; the case's rows:\n{}",
            found.len(),
            listing(rows)
        ),
    }
}

/// The rows as `case / quantity` lines.
fn listing(rows: &[Row]) -> String {
    rows.iter()
        .map(|r| format!("  {} / {}", r.case, r.quantity))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Asserts that the row of `quantity` is a check and within its tolerance.
fn check(rows: &[Row], quantity: &str) {
    let r = row(rows, quantity);
    assert!(
        r.tolerance.is_some(),
        "{} / {} is informative, not a check",
        r.case,
        r.quantity
    );
    assert!(
        r.pass(),
        "{} / {}: FE {:.6e}, reference {:.6e}, error {:.3e} > tolerance {:?}",
        r.case,
        r.quantity,
        r.fe,
        r.reference,
        r.error,
        r.tolerance
    );
}

/// Asserts that the quantities of `rows` are distinct and that every checked row is among
/// `tested`.
fn check_coverage(rows: &[Row], tested: &[&str]) {
    for (i, r) in rows.iter().enumerate() {
        assert!(
            rows[..i].iter().all(|o| o.quantity != r.quantity),
            "{} / {} appears twice; the case's rows:\n{}",
            r.case,
            r.quantity,
            listing(rows)
        );
    }
    let untested: Vec<&Row> = rows
        .iter()
        .filter(|r| r.tolerance.is_some() && !tested.contains(&r.quantity.as_str()))
        .collect();
    assert!(
        untested.is_empty(),
        "checked rows without a test:\n{}",
        listing(&untested.into_iter().cloned().collect::<Vec<_>>())
    );
}

/// `case!(cache, "name")`: `cache()` runs the case `name` of [`verify::cases`] once.
macro_rules! case {
    ($cache:ident, $name:literal) => {
        fn $cache() -> &'static Vec<Row> {
            static C: OnceLock<Vec<Row>> = OnceLock::new();
            C.get_or_init(|| run_case($name))
        }
    };
}

/// `rows!(cache, coverage_test: test = "quantity", ...)`: one test per checked row, and the
/// coverage test of the case.
macro_rules! rows {
    ($cache:ident, $coverage:ident: $($name:ident = $quantity:literal),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                check($cache(), $quantity);
            }
        )*
        #[test]
        fn $coverage() {
            check_coverage($cache(), &[$($quantity),*]);
        }
    };
}

case!(patch, "patch");
rows!(patch, patch_rows_all_tested:
    patch_hex_standard_displacement = "hex8 standard, linear elastic: interior |u - u_exact|/|u|max",
    patch_hex_standard_stress = "hex8 standard, linear elastic: element stress error / max stress",
    patch_hex_fbar_mooney_displacement = "hex8 F-bar, Mooney-Rivlin: interior |u - u_exact|/|u|max",
    patch_hex_fbar_mooney_stress = "hex8 F-bar, Mooney-Rivlin: element stress error / max stress",
    patch_axisymmetric_quad = "axisymmetric quad4 F-bar: interior |u - u_exact|/|u|max",
    patch_membrane = "membrane quad4 (±20° cords): interior |u - u_exact|/|u|max",
);

case!(tangents, "tangents");
rows!(tangents, tangent_rows_all_tested:
    tangent_hex_standard_linear = "hex8 standard / linear elastic",
    tangent_hex_fbar_linear_nu0499 = "hex8 F-bar / linear elastic nu=0.499",
    tangent_hex_standard_mooney = "hex8 standard / Mooney-Rivlin",
    tangent_hex_fbar_mooney = "hex8 F-bar / Mooney-Rivlin nu=0.499",
    tangent_hex_fbar_j2_plastic_green_lagrange = "hex8 F-bar / J2 plastic, Green-Lagrange strain (yielding)",
    tangent_hex_fbar_j2_plastic_hencky = "hex8 F-bar / J2 plastic, Hencky strain (yielding, 25% strain)",
    tangent_hex_fbar_drucker_prager_hencky = "hex8 F-bar / Drucker-Prager, Hencky strain (yielding, 20% strain)",
    tangent_hex_fbar_drucker_prager_green_lagrange = "hex8 F-bar / Drucker-Prager, Green-Lagrange strain (yielding)",
    tangent_axisymmetric_quad_fbar_mooney = "axisymmetric quad4 F-bar / Mooney-Rivlin",
    tangent_membrane_quad_layered = "membrane quad4 / layered orthotropic",
    tangent_membrane_axisymmetric = "axisymmetric membrane / layered orthotropic",
    tangent_pressure_3d = "follower pressure, 3D quad face (full load stiffness)",
    tangent_pressure_axisymmetric = "follower pressure, axisymmetric edge",
    tangent_contact_drum = "contact node-to-drum (cylinder), normal penalty",
    tangent_contact_plane_sticking_friction = "contact node-to-plane (moving, inclined), penalty + sticking friction",
    tangent_contact_node_to_segment = "contact node-to-segment (deformable master), normal penalty",
);

case!(cantilever, "cantilever");
rows!(cantilever, cantilever_rows_all_tested:
    cantilever_fine_mesh_within_2_percent = "tip deflection [m], hex8 80x4x6",
    cantilever_error_decreases_under_refinement = "error decreases at every refinement (0 = yes)",
);

case!(thick, "thick_cylinder");
rows!(thick, thick_cylinder_rows_all_tested:
    thick_cylinder_axisymmetric_fbar_linear = "u_r(a), axisymmetric quad4 F-bar, linear elastic",
    thick_cylinder_axisymmetric_fbar_mooney = "u_r(a), axisymmetric quad4 F-bar, Mooney-Rivlin",
    thick_cylinder_hex_fbar = "u_r(a), hex8 F-bar quarter ring, linear elastic",
);

#[test]
fn thick_cylinder_standard_element_locks() {
    // the informative row: the standard displacement element at ν = 0.499 is visibly too
    // stiff, which is why the F-bar formulation is the default
    let r = row(thick(), "u_r(a), axisymmetric standard (locks; informative)");
    assert!(r.tolerance.is_none());
    assert!(r.fe < r.reference && r.error > 0.05, "{r:?}");
}

case!(inflated, "inflated_cylinder");
rows!(inflated, inflated_cylinder_rows_all_tested:
    inflated_cylinder_hoop_stress = "hoop stress [Pa] vs p r/t (cords 0/90°, 85 psi)",
    inflated_cylinder_radial_growth = "radial growth r - R [m] vs layered membrane theory",
    inflated_cylinder_axisymmetric_membrane = "axisymmetric membrane: hoop stress [Pa] vs p r/t",
);

case!(hertz, "hertz");
rows!(hertz, hertz_rows_all_tested:
    hertz_half_width = "contact half-width b [m] (from ∫p x²/∫p)",
    hertz_peak_pressure = "peak pressure p0 [Pa]",
);

case!(beam, "beam_modes");
rows!(beam, beam_rows_all_tested:
    beam_mode_1 = "bending frequency 1 [Hz]",
    beam_mode_2 = "bending frequency 2 [Hz]",
    beam_mode_3 = "bending frequency 3 [Hz]",
);

case!(vibration, "free_vibration");
rows!(vibration, vibration_rows_all_tested:
    sdof_hht_period = "SDOF damped period [s] (HHT α=-0.05, T/500)",
    sdof_hht_damping_ratio = "SDOF damping ratio (log decrement)",
    bar_hht_period = "hex bar mode 1 damped period [s] vs 4L/c",
    bar_hht_damping_ratio = "hex bar damping ratio (β = 2ξ/ω₁)",
);

case!(plasticity, "plasticity");
rows!(plasticity, plasticity_rows_all_tested:
    j2_uniaxial_large_strain_yield = "J2, one hex, 20% uniaxial compression: |τ11| vs σy",
    j2_plastic_flow_incompressible = "J2 plastic flow: lateral/axial log-strain increment vs -0.5",
    j2_return_mapping_pure_shear = "J2 return mapping, pure shear (material point) τ vs σy/√3",
    drucker_prager_uniaxial_compression = "Drucker-Prager, one hex, 5% uniaxial compression: |τ11| vs strength",
    drucker_prager_dilatant_flow = "Drucker-Prager ψ = 30°, 5% uniaxial compression: lateral/axial log-strain increment",
    drucker_prager_non_dilatant_flow = "Drucker-Prager ψ = 0°, 5% uniaxial compression: lateral/axial log-strain increment",
    drucker_prager_non_dilatant_strength = "Drucker-Prager ψ = 0°, 5% uniaxial compression: |τ11| vs strength (as ψ = φ)",
    drucker_prager_return_mapping_pure_shear = "Drucker-Prager return mapping, pure shear τ vs ξc",
    drucker_prager_apex = "Drucker-Prager apex (hydrostatic tension) τ_m vs ξc/η",
);

case!(footing, "strip_footing");
rows!(footing, strip_footing_rows_all_tested:
    strip_footing_prandtl = "collapse pressure q_u / c vs Prandtl 2+π",
    strip_footing_plateau = "plateau: relative load change over the last increment",
);

case!(friction, "friction_block");
rows!(friction, friction_block_rows_all_tested:
    block_sticks_slip_is_elastic = "F = 0.5 μN: tangential slip vs elastic-stick F/(ε_T A)",
    block_sticks_no_node_slides = "F = 0.5 μN: number of sliding contact nodes",
    block_sticks_friction_balances_load = "F = 0.5 μN: friction force [N] vs applied",
    block_slides_acceleration = "F = 1.5 μN: sliding acceleration [m/s²] vs (F - μN)/m",
);

case!(segment, "segment_contact");
rows!(segment, segment_contact_rows_all_tested:
    segment_contact_force = "stacked blocks, non-matching: transmitted force [N] vs p A",
    segment_contact_settlement = "stacked blocks, non-matching: top settlement [m]",
);

case!(rigid, "rigid_body");
rows!(rigid, rigid_body_rows_all_tested:
    rigid_tread_static_rotation = "static rotation of the rigid tread [rad] vs torsion theory",
    rigid_tread_release_period = "released rotation: damped period [s] vs 2π√(I/kθ)",
    rigid_tread_release_damping = "released rotation: damping ratio vs β ω/2",
);

case!(drum, "drum_friction");
rows!(drum, drum_friction_rows_all_tested:
    conveyor_drags_block_to_mu_n = "conveyor plane (v = 0.017 m per unit time): spring force [N] vs μN",
    conveyor_block_slides = "conveyor plane (v = 0.017 m per unit time): contact nodes not sliding",
    drum_drags_block_to_mu_n = "spinning drum (R = 1.7 m, ω = 0.01 rad per unit time): spring force [N] vs μN",
    drum_block_slides = "spinning drum (R = 1.7 m, ω = 0.01 rad per unit time): contact nodes not sliding",
);

/// Every case of [`verify::cases`] has its tests here (a new case needs its `case!` and
/// `rows!`).
#[test]
fn every_case_is_tested() {
    const TESTED: [&str; 14] = [
        "patch",
        "tangents",
        "cantilever",
        "thick_cylinder",
        "inflated_cylinder",
        "hertz",
        "beam_modes",
        "free_vibration",
        "plasticity",
        "strip_footing",
        "friction_block",
        "segment_contact",
        "rigid_body",
        "drum_friction",
    ];
    let names: Vec<&str> = verify::cases().iter().map(|c| c.name).collect();
    let untested: Vec<&&str> = names.iter().filter(|n| !TESTED.contains(n)).collect();
    assert!(untested.is_empty(), "verification cases without tests: {untested:?}");
}

/// A test whose row is missing fails, naming the case's rows.
#[test]
#[should_panic(expected = "0 rows with quantity `renamed`; the case's rows:\n  1 patch / kept")]
fn a_missing_row_fails_listing_the_rows() {
    let kept = Row {
        case: "1 patch".into(),
        quantity: "kept".into(),
        fe: 0.0,
        reference: 0.0,
        error: 0.0,
        tolerance: Some(1e-10),
    };
    check(&[kept], "renamed");
}
