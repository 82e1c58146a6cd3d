//! The virtual bevameter on the DEM gravel, and the soil fitted to it: the plate
//! never pulls on the gravel, the loaded plate carries its load (vertical force balance
//! during the drag), and the fitted soil is a valid Soil Contact Model soil whose law follows the measured curve.

use glissade::regolith::fit::fit_pressure_sinkage;
use glissade::study::soil_calibration::{CalibrationSettings, calibrate, loading_branch};

/// The default calibration's bed and plate (the plate must span several particles: on a
/// 0.12 x 0.1 m plate, six particles by five, single force chains decide the curve), with
/// quicker tests: pressed at 20 mm/s, dragged 5 cm at 40 mm/s (a third of the default's
/// simulated time).
fn quick_settings(cache: &std::path::Path) -> CalibrationSettings {
    CalibrationSettings {
        cache_dir: cache.to_path_buf(),
        press: (0.02, 0.03),
        drag: (0.04, 0.05),
        ..CalibrationSettings::default()
    }
}

#[test]
fn the_bevameter_on_dem_gravel_gives_a_physical_soil() {
    let cache = std::env::temp_dir().join(format!("glissade-bevameter-{}", std::process::id()));
    let settings = quick_settings(&cache);
    let c = calibrate(&settings, &mut |_, _| {}).expect("calibration");
    let _ = std::fs::remove_dir_all(&cache);
    // Contact forces never pull: no sample of any test has a negative normal pressure.
    assert!(c.press.iter().all(|&(_, p)| p >= 0.0));
    for (_, _, normal) in c.soil_shear.iter().chain(&c.interface_shear) {
        assert!(*normal >= 0.0);
    }
    // The plate is free to sink under its 1 kPa load: over the second half of each drag the
    // particles carry it, on average, within 5 %.
    for curve in [&c.soil_shear, &c.interface_shear] {
        let half = &curve[curve.len() / 2..];
        let mean = half.iter().map(|s| s.2).sum::<f64>() / half.len() as f64;
        assert!(
            (mean / settings.shear_pressure - 1.0).abs() < 0.05,
            "mean normal pressure {mean} Pa under a 1000 Pa load"
        );
    }
    // Both drags mobilise a strength, and the calibration turned it into friction and K.
    assert!(c.soil.friction_angle_deg > 0.0 && c.soil.shear_modulus > 0.0);
    assert!(c.shell_interface.friction > 0.0 && c.shell_interface.shear_modulus > 0.0);
    // The fitted soil is cohesionless, valid, and its law follows the loading curve it was
    // fitted to: the fit through the same points again, and the power law within a factor
    // of 1.5 of them (root mean square of the log ratio).
    c.soil.validate().expect("valid soil");
    assert_eq!((c.soil.k_c, c.soil.cohesion), (0.0, 0.0));
    let branch = loading_branch(&c.press, settings.shear_pressure);
    let law = fit_pressure_sinkage(&branch).expect("fit");
    assert!((law.k / c.soil.k_phi - 1.0).abs() < 1e-9 && (law.n - c.soil.n).abs() < 1e-9);
    let residuals: Vec<f64> = branch
        .iter()
        .map(|&(z, p)| (c.soil.bekker_pressure(z, 0.1) / p).ln())
        .collect();
    let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len() as f64).sqrt();
    assert!(
        residuals.len() >= 5 && rms < 1.5f64.ln(),
        "{} points, rms log residual {rms}",
        residuals.len()
    );
}
