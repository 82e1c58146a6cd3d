//! `glissade calibrate-soil`: the Soil Contact Model's parameters fitted to glissade's own
//! DEM gravel with a virtual bevameter (`glissade_granular::bevameter`).
//!
//! On a flat bed of the sweep's gravel (its particle size and stiffness, lunar gravity):
//! 1. a steel plate the width of the belly's contact is pressed in: `p = k z^n` fitted to
//!    the pressure-sinkage curve (sinkage from the first contact, pressures up to ten times
//!    the belly's) gives k_phi = k and n (one plate width cannot split k into
//!    k_c / b + k_phi, and cohesionless gravel has no k_c: k_c = 0);
//! 2. a plate coated with gravel is dragged under the belly's pressure: the shear curve's
//!    strength over the normal pressure is tan phi (no cohesion) and its Janosi fit K;
//! 3. the steel plate is dragged the same way: the shell-gravel interface's friction and K
//!    (the DEM's shell is steel on gravel, whatever the rigid run's torso friction was).
//!
//! Node stiffness and damping are not identified by these tests: they keep Chrono's values.

use std::path::PathBuf;

use glissade_granular::bed::{Bed, BedSpec, load_or_generate};
use glissade_granular::bevameter::{Plate, PressSample, ShearSample, press, shear};
use glissade_granular::material::SurfacePair;
use glissade_regolith::fit::{fit_janosi, fit_pressure_sinkage};
use glissade_regolith::{Interface, SoilParams};
use serde::Serialize;

use crate::error::StudyError;

/// What the calibration does, and on which bed.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationSettings {
    /// The flat bed (slope 0): the sweep's gravel, lunar gravity.
    pub bed: BedSpec,
    /// Where the settled bed is cached.
    pub cache_dir: PathBuf,
    /// Plate length along the drag and width, m.
    pub plate_size: (f64, f64),
    /// Pressing speed, m/s, and depth below the surface, m.
    pub press: (f64, f64),
    /// Normal pressure of the shear tests, Pa.
    pub shear_pressure: f64,
    /// Drag speed, m/s, and distance, m.
    pub drag: (f64, f64),
    /// One averaged sample per this much travel, m.
    pub resolution: f64,
}

impl Default for CalibrationSettings {
    /// The calibration of the `dem-gravel` preset: a 0.8 x 0.4 x 0.15 m bed of the sweep's
    /// 2 cm gravel (29 MPa) at 1.625 m/s^2; a 0.2 x 0.1 m plate (the width of the belly's
    /// contact patch in the hand calculation) pressed 3 cm at 10 mm/s; the drags under
    /// 1 kPa (the belly's weight over that plate) over 15 cm at 20 mm/s (the plate's front
    /// then stops 10 cm, five particles, short of the end wall).
    fn default() -> Self {
        Self {
            bed: BedSpec {
                slope_deg: 0.0,
                gravity: 1.625,
                length: 0.8,
                width: 0.4,
                depth: 0.15,
                ..BedSpec::default()
            },
            cache_dir: PathBuf::from("cache/granular"),
            plate_size: (0.2, 0.1),
            press: (0.01, 0.03),
            shear_pressure: 1000.0,
            drag: (0.02, 0.15),
            resolution: 0.001,
        }
    }
}

/// The fitted soil and the curves it was fitted to.
#[derive(Clone, Debug, Serialize)]
pub struct Calibration {
    /// The soil: k_c 0, k_phi and n from the press, phi and K from the gravel-coated drag.
    pub soil: SoilParams,
    /// The shell-gravel interface from the steel drag.
    pub shell_interface: Interface,
    /// Particles in the bed.
    pub particles: usize,
    /// Pressure-sinkage curve (sinkage m, pressure Pa).
    pub press: Vec<(f64, f64)>,
    /// Shear curve of the gravel-coated plate (displacement m, shear Pa, normal Pa).
    pub soil_shear: Vec<(f64, f64, f64)>,
    /// Shear curve of the steel plate.
    pub interface_shear: Vec<(f64, f64, f64)>,
}

fn unfit(what: &str) -> StudyError {
    StudyError::Output {
        what: "soil calibration".into(),
        message: format!(
            "the {what} curve could not be fitted (too few loaded samples, or a shear curve that never reaches 95 % of its strength)"
        ),
    }
}

/// The part of the pressing curve the fit uses, (sinkage from the plate's first contact,
/// pressure): the first contact is the first sample above 2 % of the belly's pressure
/// (before it the plate meets only the odd particle standing proud of the surface); the
/// points are those from 20 % of the belly's pressure (below, a few particles carry the
/// plate) up to the first above ten times it (the range of the belly's and the feet's
/// pressures; deeper, the thin bed's bearing capacity fails and recovers in jumps of a
/// particle's size, which no power law follows).
pub fn loading_branch(pressed: &[(f64, f64)], belly_pressure: f64) -> Vec<(f64, f64)> {
    let Some(first) = pressed.iter().position(|&(_, p)| p > 0.02 * belly_pressure) else {
        return Vec::new();
    };
    let contact = pressed[first.saturating_sub(1)].0;
    pressed[first..]
        .iter()
        .take_while(|&&(_, p)| p <= 10.0 * belly_pressure)
        .filter(|&&(_, p)| p >= 0.2 * belly_pressure)
        .map(|&(z, p)| (z - contact, p))
        .collect()
}

/// Mean normal pressure of a shear curve's samples, Pa.
fn mean_normal(curve: &[ShearSample]) -> f64 {
    curve.iter().map(|s| s.normal_pa).sum::<f64>() / curve.len().max(1) as f64
}

/// Janosi's fit of a shear curve: (tan of the mobilised friction angle, K).
fn shear_fit(curve: &[ShearSample], what: &str) -> Result<(f64, f64), StudyError> {
    let points: Vec<(f64, f64)> = curve
        .iter()
        .map(|s| (s.displacement_m, s.shear_pa))
        .collect();
    let fit = fit_janosi(&points).ok_or_else(|| unfit(what))?;
    Ok((fit.tau_max / mean_normal(curve), fit.shear_modulus))
}

/// Runs the three tests on the bed of `settings` (settled once, then cached) and fits the
/// soil. `progress` gets (test, fraction done).
pub fn calibrate(
    settings: &CalibrationSettings,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<Calibration, StudyError> {
    let bed: Bed = load_or_generate(&settings.bed, &settings.cache_dir, &mut |f| {
        progress("settling the bed", f)
    })?;
    let (length, width) = settings.plate_size;
    let steel = Plate {
        length,
        width,
        surface: SurfacePair::GRAVEL_STEEL,
    };
    let coated = Plate {
        surface: SurfacePair::GRAVEL_GRAVEL,
        ..steel
    };
    let (press_speed, depth) = settings.press;
    let pressed: Vec<PressSample> = press(
        &bed,
        &steel,
        press_speed,
        depth,
        settings.resolution,
        &mut |f| progress("pressing", f),
    );
    let press_curve: Vec<(f64, f64)> = pressed
        .iter()
        .map(|s| (s.sinkage_m, s.pressure_pa))
        .collect();
    let loaded = loading_branch(&press_curve, settings.shear_pressure);
    let law = fit_pressure_sinkage(&loaded).ok_or_else(|| unfit("pressure-sinkage"))?;
    let (drag_speed, distance) = settings.drag;
    let mut drag = |plate: &Plate, what: &str| {
        shear(
            &bed,
            plate,
            settings.shear_pressure,
            drag_speed,
            distance,
            settings.resolution,
            &mut |f| progress(what, f),
        )
    };
    let soil_curve = drag(&coated, "shearing the gravel");
    let interface_curve = drag(&steel, "shearing the steel interface");
    let (tan_phi, k_soil) = shear_fit(&soil_curve, "gravel shear")?;
    let (mu_interface, k_interface) = shear_fit(&interface_curve, "interface shear")?;
    let defaults = SoilParams::preset(glissade_regolith::SoilPreset::Lunar);
    let soil = SoilParams {
        k_c: 0.0,
        k_phi: law.k,
        n: law.n,
        cohesion: 0.0,
        friction_angle_deg: tan_phi.atan().to_degrees(),
        shear_modulus: k_soil,
        ..defaults
    };
    let shell_interface = Interface {
        cohesion: 0.0,
        friction: mu_interface,
        shear_modulus: k_interface,
    };
    let bad = |message: String| StudyError::Output {
        what: "soil calibration".into(),
        message,
    };
    soil.validate()
        .map_err(|e| bad(format!("the fitted soil: {e}")))?;
    shell_interface
        .validate()
        .map_err(|e| bad(format!("the fitted interface: {e}")))?;
    let shear_rows = |c: &[ShearSample]| -> Vec<(f64, f64, f64)> {
        c.iter()
            .map(|s| (s.displacement_m, s.shear_pa, s.normal_pa))
            .collect()
    };
    Ok(Calibration {
        soil,
        shell_interface,
        particles: bed.particles.len(),
        press: press_curve,
        soil_shear: shear_rows(&soil_curve),
        interface_shear: shear_rows(&interface_curve),
    })
}
