//! The FE tire's construction from the uncalibrated description file: the mould fit, the
//! inflated section, the masses and inertias, the revolved 3D model.

use fe_tire::tire::*;
use std::path::PathBuf;

fn tire_file() -> PathBuf {
    tires_dir().join("rhd_315_80r22_5.toml")
}

/// The Quick tire: the mould is fitted to Table 2.1's outer diameter, the nominal section is the
/// stress-free shape and bulges under pressure, the crown's inertias are those of a body of
/// revolution inside R0, and the revolved mesh is the section on every hoop station with the
/// contact window at the bottom.
#[test]
fn quick_tire_is_built_to_the_table_dimensions() {
    let d = TireDescription::from_file(&tire_file()).unwrap();
    let tire = FeTire::build(&d, d.inflation_pressure, Fidelity::Quick).unwrap();
    let g = &d.geometry;
    // the inflated outer radius is Table 2.1's 546 mm to 0.1 mm (`fit_inflated_diameter`)
    assert!(g.fit_inflated_diameter && !g.fit_inflated_width);
    assert!((tire.r0 - g.outer_diameter / 2.0).abs() < 1e-4, "r0 {}", tire.r0);
    assert!(
        tire.notes.iter().any(|n| n.starts_with("mould fitted")),
        "{:?}",
        tire.notes
    );
    assert_eq!(tire.mold.width_shift, 0.0);
    // without the width fit the sidewall stretches at 85 psi: wider than the nominal 315 mm,
    // by less than 30 %
    let w = tire.section_width;
    assert!(w > g.section_width && w < 1.3 * g.section_width, "inflated width {w} m");
    // masses: the tread band is part of the crown, the crown of the tire
    let m = &tire.masses;
    assert!(
        0.0 < m.tread_band && m.tread_band < m.crown && m.crown < m.total,
        "{m:?}"
    );
    // the crown lies between 0.8 R0 and R0 from the axle: its spin inertia's radius of gyration
    // too; a body of revolution's inertia about a diameter is half its spin inertia plus
    // ∫ z² dm, with |z| below half the inflated width
    let r_gyr = (m.crown_iby / m.crown).sqrt();
    assert!(
        r_gyr > 0.8 * tire.r0 && r_gyr < tire.r0,
        "crown radius of gyration {r_gyr} m"
    );
    let axial = m.crown_ibx - 0.5 * m.crown_iby;
    assert!(
        axial > 0.0 && axial < m.crown * (w / 2.0).powi(2),
        "∫ z² dm = {axial} kg m²"
    );
    assert!(m.total_iby > m.crown_iby && m.total_iby < m.total * tire.r0.powi(2));
    // the 3D model: every hoop station carries a copy of the section's nodes, the bottom of the
    // inflated tire is at −R0 (to 1 mm: the 3D re-equilibration of the revolved state), the fine
    // window is centred at the bottom
    let t3 = tire.model_3d(&Tire3dOptions::default()).unwrap();
    let s = &t3.stats;
    assert_eq!(s.section_nodes, tire.section.mesh.n_nodes());
    assert!(s.hoop_sectors > 0);
    assert_eq!(s.nodes, s.section_nodes * s.hoop_sectors);
    assert!((t3.bottom_z + tire.r0).abs() < 1e-3, "bottom {} m", t3.bottom_z);
    assert!(
        (0.5 * (s.window_deg[0] + s.window_deg[1]) + 90.0).abs() < 1e-9,
        "{:?}",
        s.window_deg
    );
    assert!(s.hoop_fine_deg < s.hoop_coarse_deg);
}

/// The Fine preset: without `[mesh.fine]` Full's mesh 1.5× finer (hoop spacings and the axial
/// element divided, the element counts through the tread, the sidewall parts and the bead
/// filler multiplied and rounded up, the window and grading kept), written back only when the
/// file gives it; a file's own `[mesh.fine]` is read, written and checked like the others.
#[test]
fn the_fine_preset_is_full_refined_unless_the_file_gives_one() {
    let text = std::fs::read_to_string(tire_file()).unwrap();
    let d = TireDescription::from_toml_str(&text, "t.toml").unwrap();
    let (full, fine) = (d.mesh(Fidelity::Full), d.mesh(Fidelity::Fine));
    assert!(d.mesh_fine.is_none() && !d.to_toml_string().contains("[mesh.fine]"));
    assert!((fine.hoop_fine_deg * 1.5 - full.hoop_fine_deg).abs() < 1e-12);
    assert!((fine.hoop_coarse_deg * 1.5 - full.hoop_coarse_deg).abs() < 1e-12);
    assert!((fine.axial_element * 1.5 - full.axial_element).abs() < 1e-12);
    assert_eq!(fine.tread_layers, (full.tread_layers as f64 * 1.5).ceil() as usize);
    assert!(fine.sidewall_elements_per_part as f64 >= 1.5 * full.sidewall_elements_per_part as f64);
    assert_eq!(
        (fine.window_half_deg, fine.grading),
        (full.window_half_deg, full.grading)
    );
    for f in [Fidelity::Quick, Fidelity::Full, Fidelity::Fine] {
        assert_eq!(Fidelity::from_name(f.name()), Some(f));
    }
    let given = format!(
        "{text}\n[mesh.fine]\nhoop_fine_deg = 1.0\nhoop_coarse_deg = 4.0\nwindow_half_deg = 36.0\ngrading = 1.2\ntread_layers = 4\naxial_element_m = 0.01\nsidewall_elements_per_part = 3\nbead_filler_elements = 2\n"
    );
    let g = TireDescription::from_toml_str(&given, "t.toml").unwrap();
    assert_eq!(g.mesh(Fidelity::Fine).tread_layers, 4);
    assert_eq!(
        TireDescription::from_toml_str(&g.to_toml_string(), "back.toml").unwrap(),
        g
    );
    let bad = given.replacen("hoop_fine_deg = 1.0", "hoop_fine_deg = -1.0", 1);
    let e = TireDescription::from_toml_str(&bad, "t.toml").unwrap_err().to_string();
    assert!(
        e.contains("fine") && e.contains("hoop_fine_deg") && e.contains("-1"),
        "{e}"
    );
}
