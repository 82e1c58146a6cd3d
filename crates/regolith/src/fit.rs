//! Fitting the Soil Contact Model's parameters to measured soil-test curves (a bevameter's
//! pressure-sinkage and shear curves, real or from a DEM).
//!
//! - [`fit_pressure_sinkage`]: `p = k z^n` by least squares on the logarithms; for one plate
//!   width `k` is `k_c / b + k_phi` and cannot be split (a cohesionless soil has k_c = 0).
//! - [`fit_janosi`]: `tau = tau_max (1 - exp(-j / K))`: `tau_max` the mean of the curve's
//!   last two thirds, `K` from the area between the curve and `tau_max` while it mobilises
//!   (an integral, so it is not fooled by the noise of a DEM's force samples the way a fit
//!   of single points would be).

/// A power law `p = k z^n`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw {
    /// Modulus k, Pa / m^n.
    pub k: f64,
    /// Exponent n.
    pub n: f64,
}

/// Janosi-Hanamoto shear: `tau = tau_max (1 - exp(-j / K))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JanosiCurve {
    /// Shear strength at full mobilisation, Pa.
    pub tau_max: f64,
    /// Shear modulus K, m.
    pub shear_modulus: f64,
}

/// The power law through the points `(z, p)` with `z > 0` and `p > 0` (least squares of
/// `ln p` on `ln z`); `None` with fewer than three such points or a degenerate spread.
pub fn fit_pressure_sinkage(points: &[(f64, f64)]) -> Option<PowerLaw> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(z, p)| *z > 0.0 && *p > 0.0 && z.is_finite() && p.is_finite())
        .map(|(z, p)| (z.ln(), p.ln()))
        .collect();
    if logs.len() < 3 {
        return None;
    }
    let m = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / m, b + y / m));
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    if sxx < 1e-12 {
        return None;
    }
    let n = sxy / sxx;
    Some(PowerLaw {
        k: (my - n * mx).exp(),
        n,
    })
}

/// Fraction of the strength up to which the mobilisation area is taken.
const MOBILISED: f64 = 0.95;

/// Janosi's curve through the points `(j, tau)` in order of displacement, starting at
/// `j = 0`: `tau_max` the mean of the last two thirds (the residual strength; a granular
/// curve mobilises within a few millimetres and then fluctuates about it), `K` from the area
/// between `tau_max` and the curve up to where the curve first reaches 95 % of `tau_max`
/// (for Janosi's law that area is exactly `0.95 tau_max K`; the fluctuations of a granular
/// bed's force after it, and a peak above the residual strength, do not enter it). `None` with fewer than six
/// points, no positive strength, or a curve that never reaches 95 % of it.
pub fn fit_janosi(points: &[(f64, f64)]) -> Option<JanosiCurve> {
    if points.len() < 6 {
        return None;
    }
    let tail = &points[points.len() / 3..];
    let tau_max = tail.iter().map(|(_, t)| t).sum::<f64>() / tail.len() as f64;
    if !(tau_max.is_finite() && tau_max > 0.0) {
        return None;
    }
    // Trapezoidal area between tau_max and the curve from j = 0 (where tau = 0), up to the
    // first crossing of MOBILISED tau_max (interpolated).
    let target = MOBILISED * tau_max;
    let mut area = 0.0;
    let (mut j0, mut tau0) = (0.0, 0.0);
    for &(j, tau) in points {
        if tau >= target {
            let jc = j0 + (j - j0) * (target - tau0) / (tau - tau0);
            area += 0.5 * ((tau_max - tau0) + (tau_max - target)) * (jc - j0);
            let shear_modulus = area / target;
            return (shear_modulus > 0.0).then_some(JanosiCurve {
                tau_max,
                shear_modulus,
            });
        }
        area += 0.5 * ((tau_max - tau0) + (tau_max - tau)) * (j - j0);
        (j0, tau0) = (j, tau);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fits_recover_the_laws_they_fit() {
        let points: Vec<(f64, f64)> = (1..=30)
            .map(|i| {
                let z = 0.001 * i as f64;
                (z, 8.2e5 * z.powf(1.1))
            })
            .collect();
        let law = fit_pressure_sinkage(&points).expect("fit");
        assert!((law.n - 1.1).abs() < 1e-9 && (law.k / 8.2e5 - 1.0).abs() < 1e-9);
        // Janosi with K = 1.5 cm sampled every 2 mm to 30 cm (twenty K: the last two thirds
        // are saturated).
        let k = 0.015;
        let curve: Vec<(f64, f64)> = (1..=150)
            .map(|i| {
                let j = 0.002 * i as f64;
                (j, 500.0 * (1.0 - (-j / k).exp()))
            })
            .collect();
        let fit = fit_janosi(&curve).expect("fit");
        assert!((fit.tau_max / 500.0 - 1.0).abs() < 1e-3, "{fit:?}");
        // The trapezoidal rule over 2 mm steps on a 15 mm scale: within 1 %.
        assert!((fit.shear_modulus / k - 1.0).abs() < 0.01, "{fit:?}");
        // Force noise of +-10 % about the residual strength (a granular bed's) leaves it and
        // K within 1 %: the noise averages out of the strength, and K's area ends at the
        // first crossing.
        let noisy: Vec<(f64, f64)> = curve
            .iter()
            .enumerate()
            .map(|(i, &(j, t))| {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                (j, if j > 0.06 { t * (1.0 + 0.1 * sign) } else { t })
            })
            .collect();
        let fit_noisy = fit_janosi(&noisy).expect("fit");
        assert!(
            (fit_noisy.tau_max / fit.tau_max - 1.0).abs() < 0.01,
            "{fit_noisy:?}"
        );
        assert!(
            (fit_noisy.shear_modulus / k - 1.0).abs() < 0.01,
            "{fit_noisy:?}"
        );
        assert!(fit_pressure_sinkage(&points[..2]).is_none());
        assert!(fit_janosi(&[(0.01, -1.0); 8]).is_none());
    }
}
