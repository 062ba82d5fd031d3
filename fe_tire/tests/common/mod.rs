//! Helpers shared by the FE tire's integration tests.

use ring_model::fit::{FitTest, Target};

/// The release of a target happens where the ring model's own test releases (the fit
/// compares like with like): after the last pre-release sample the response leaves its hold.
pub fn check_release(t: &Target, test: FitTest, t_rel: f64) {
    assert_eq!(t.test, test);
    assert!(t.time.windows(2).all(|w| w[1] > w[0]), "time must increase");
    let i = t.time.iter().position(|&x| x >= t_rel - 1e-9).unwrap();
    assert!(
        (t.time[i] - t_rel).abs() < 1e-9,
        "a sample at the release time {t_rel}: {}",
        t.time[i]
    );
    // held (static) value just before, free vibration after
    let hold = t.value[i];
    assert!((t.value[i - 1] - hold).abs() <= 1e-9 * hold.abs().max(1e-12));
    assert!(
        t.value.iter().skip(i).any(|v| (v - hold).abs() > 0.5 * hold.abs()),
        "no free vibration after the release"
    );
}

/// Relative difference `|a − b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}
