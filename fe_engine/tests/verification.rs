//! One test per verification row (`fea_offline verify` prints the same rows). Each case runs
//! once per test binary (cached); each test asserts its row against the tolerance stated in
//! `fe_engine::verify`.

use fe_engine::verify::{self, Row};
use std::sync::OnceLock;

fn check(rows: &[Row], k: usize) {
    let r = rows
        .get(k)
        .unwrap_or_else(|| panic!("case produced only {} rows: {rows:#?}", rows.len()));
    assert!(
        r.tolerance.is_some(),
        "row {k} ({}) is informative, not a check",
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

macro_rules! case {
    ($cache:ident, $func:path) => {
        fn $cache() -> &'static Vec<Row> {
            static C: OnceLock<Vec<Row>> = OnceLock::new();
            C.get_or_init(|| $func().unwrap_or_else(|e| panic!("case failed: {e}")))
        }
    };
}

macro_rules! rows {
    ($cache:ident: $($name:ident = $k:expr),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                check($cache(), $k);
            }
        )*
    };
}

case!(patch, verify::patch_tests);
rows!(patch: patch_hex_standard_displacement = 0, patch_hex_standard_stress = 1, patch_hex_fbar_mooney_displacement = 2,
    patch_hex_fbar_mooney_stress = 3, patch_axisymmetric_quad = 4, patch_membrane = 5);

case!(tangents, verify::tangent_checks);
rows!(tangents: tangent_hex_standard_linear = 0, tangent_hex_fbar_linear_nu0499 = 1, tangent_hex_standard_mooney = 2,
    tangent_hex_fbar_mooney = 3, tangent_hex_fbar_j2_plastic_green_lagrange = 4, tangent_hex_fbar_j2_plastic_hencky = 5,
    tangent_hex_fbar_drucker_prager_hencky = 6, tangent_hex_fbar_drucker_prager_green_lagrange = 7,
    tangent_axisymmetric_quad_fbar_mooney = 8, tangent_membrane_quad_layered = 9, tangent_membrane_axisymmetric = 10,
    tangent_pressure_3d = 11, tangent_pressure_axisymmetric = 12, tangent_contact_drum = 13,
    tangent_contact_plane_sticking_friction = 14, tangent_contact_node_to_segment = 15);

case!(cantilever, verify::cantilever);
rows!(cantilever: cantilever_fine_mesh_within_2_percent = 3, cantilever_error_decreases_under_refinement = 4);

case!(thick, verify::thick_cylinder);
rows!(thick: thick_cylinder_axisymmetric_fbar_linear = 0, thick_cylinder_axisymmetric_fbar_mooney = 1, thick_cylinder_hex_fbar = 3);

#[test]
fn thick_cylinder_standard_element_locks() {
    // the informative row: the standard displacement element at ν = 0.499 is visibly too
    // stiff, which is why the F-bar formulation is the default
    let r = &thick()[2];
    assert!(r.tolerance.is_none());
    assert!(r.fe < r.reference && r.error > 0.05, "{r:?}");
}

case!(inflated, verify::inflated_cylinder);
rows!(inflated: inflated_cylinder_hoop_stress = 0, inflated_cylinder_radial_growth = 1, inflated_cylinder_axisymmetric_membrane = 2);

case!(hertz, verify::hertz);
rows!(hertz: hertz_half_width = 0, hertz_peak_pressure = 1);

case!(beam, verify::beam_modes);
rows!(beam: beam_mode_1 = 0, beam_mode_2 = 1, beam_mode_3 = 2);

case!(vibration, verify::free_vibration);
rows!(vibration: sdof_hht_period = 0, sdof_hht_damping_ratio = 1, bar_hht_period = 2, bar_hht_damping_ratio = 3);

case!(plasticity, verify::plasticity_paths);
rows!(plasticity: j2_uniaxial_large_strain_yield = 0, j2_plastic_flow_incompressible = 1, j2_return_mapping_pure_shear = 2,
    drucker_prager_uniaxial_compression = 3, drucker_prager_return_mapping_pure_shear = 4, drucker_prager_apex = 5);

case!(footing, verify::strip_footing);
rows!(footing: strip_footing_prandtl = 0, strip_footing_plateau = 1);

case!(friction, verify::friction_block);
rows!(friction: block_sticks_slip_is_elastic = 0, block_sticks_no_node_slides = 1, block_sticks_friction_balances_load = 2,
    block_slides_acceleration = 3);

case!(segment, verify::segment_contact);
rows!(segment: segment_contact_force = 0, segment_contact_settlement = 1);

case!(rigid, verify::rigid_body_torsion);
rows!(rigid: rigid_tread_static_rotation = 0, rigid_tread_release_period = 1, rigid_tread_release_damping = 2);

case!(drum, verify::drum_friction);
rows!(drum: conveyor_drags_block_to_mu_n = 0, conveyor_block_slides = 1, drum_drags_block_to_mu_n = 2, drum_block_slides = 3);
