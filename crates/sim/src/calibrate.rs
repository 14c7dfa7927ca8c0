//! Calibrating a stand from recordings (paper section 3, METHOD.md section 4).
//!
//! 1. At rest (a static recording): each uniform + Gaussian sensor's bias is its ML location
//!    and its `sigma` the ML noise scale (`d` is the output step detected from the data's
//!    grid, or the profile's when the data show none); the gyro's overlapping Allan deviation
//!    at octave averaging times, with its white-noise (angle random walk) and
//!    bias-instability read-outs.
//! 2. Rotations at known constant rates, both directions: each sensor's mean output at each
//!    rate (its ML location with its variance), then the scale factor and bias by weighted
//!    least squares on `g(omega)` (`omega` for the gyro, `omega^2 R` for the centripetal
//!    accelerometer), with standard errors, the IEEE 952 nonlinearity, and the CW/CCW
//!    asymmetry from separate fits; the encoder's continuous error mixture by EM for
//!    whole counts with BIC (up to 3 components, `crate::count_em`) on the residuals of a straight line through each rotation's counts.
//! 3. The budgets: a sensor's residual bias and scale-factor budgets are the standard errors of
//!    its calibration (at least the profile's budgets, which stand for what drifts between
//!    calibrations).

use std::fmt::Write as _;

use ratefuse_core::GaussMixture;
use ratefuse_core::allan::{allan_readout, oadev};
use ratefuse_core::calibration::{ScaleFit, asymmetry_ppm, fit_scale_and_bias};
use ratefuse_core::estimate::NoiseScale;
use ratefuse_core::location::UniformGaussLocation;

use crate::calibration::{Calibration, UgSensor};
use crate::profile::StandProfile;
use crate::recording::Recording;
use crate::stand::Scenario;

/// A rotation recording at a known constant rate.
#[derive(Clone, Debug)]
pub struct Rotation {
    /// The recording.
    pub recording: Recording,
    /// Its commanded rate, rad/s.
    pub rate: f64,
    /// Its name, for the report.
    pub name: String,
}

/// What calibration found, for the report.
#[derive(Clone, Debug)]
pub struct CalibrationReport {
    /// The calibration.
    pub calibration: Calibration,
    /// The report in Markdown.
    pub markdown: String,
}

/// The output step of `y`, if its values lie on a grid `k q` (to 1e-6 of a step): the smallest
/// positive difference between sorted distinct values, checked against every value.
pub fn detect_grid(y: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = y.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    if v.len() < 2 {
        return None;
    }
    let q = v.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    if !(q > 0.0) {
        return None;
    }
    let on_grid = v.iter().all(|x| {
        let k = x / q;
        (k - k.round()).abs() < 1e-6 * k.abs().max(1.0)
    });
    // a continuous output has no grid: every gap is a coincidence of two samples
    (on_grid && v.len() * 4 < y.len().max(8)).then_some(q)
}

fn location(y: &[f64], d: f64, what: &str) -> Result<(f64, f64, f64), String> {
    let est = UniformGaussLocation::new(d)
        .and_then(|l| l.with_noise(NoiseScale::Estimated))
        .map_err(|e| format!("{what}: {e}"))?
        .fit(y, None)
        .map_err(|e| format!("{what}: {e}"))?;
    Ok((est.value, est.variance, est.noise_scale))
}

/// Calibrates from a static recording and rotations at known rates.
///
/// # Errors
/// A message naming the recording and what could not be determined.
pub fn calibrate(
    profile: &StandProfile,
    rest: &Recording,
    rotations: &[Rotation],
) -> Result<CalibrationReport, String> {
    if rotations.len() < 3 {
        return Err(format!(
            "need at least 3 rotations at known rates (both directions), got {}",
            rotations.len()
        ));
    }
    // every recording of the stand the profile describes (its encoder's resolution, its radius)
    let (cpr, radius) = (profile.encoder.counts_per_revolution(), profile.radius);
    let what = format!("the stand profile ({:?})", profile.name);
    crate::pipeline::check_geometry(rest, cpr, radius, &what)
        .map_err(|why| format!("static recording {why}"))?;
    for r in rotations {
        crate::pipeline::check_geometry(&r.recording, cpr, radius, &what)
            .map_err(|why| format!("{}: the recording {why}", r.name))?;
    }
    let mut md = String::from("# ratefuse calibration report\n\n");
    let unit = Calibration::from_profile(
        profile,
        Scenario::WithSystematic,
        &GaussMixture::gaussian(1.0).map_err(|e| e.to_string())?,
    );
    let mut cal = unit.clone();
    let _ = writeln!(md, "Stand profile `{}`; {} rotations.\n", profile.name, rotations.len());
    let _ = writeln!(md, "## At rest\n");
    let _ = writeln!(md, "| sensor | samples | output step (detected) | bias | sigma |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    for (name, rec_y, sensor) in [
        ("gyro", rest.gyro.values(), &mut cal.gyro),
        ("centripetal", rest.centripetal.values(), &mut cal.centripetal),
        ("tangential", rest.tangential.values(), &mut cal.tangential),
    ] {
        let step = detect_grid(rec_y);
        let d = step.map_or(sensor.half_width, |q| 0.5 * q);
        let (b, vb, s) = location(rec_y, d, &format!("static recording, {name}"))?;
        sensor.half_width = d;
        sensor.bias = b;
        sensor.bias_se = vb.sqrt();
        if s > 0.0 {
            sensor.sigma = s;
        }
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {b:.6e} +- {:.1e} | {:.3e} |",
            rec_y.len(),
            step.map_or("none (profile's)".to_owned(), |q| format!("{q:.3e}")),
            vb.sqrt(),
            sensor.sigma
        );
    }
    // Allan deviation of the static gyro
    let g = rest.gyro.values();
    let tau0 = match (rest.gyro.times().first(), rest.gyro.times().last()) {
        (Some(a), Some(b)) if g.len() > 1 && b > a => (b - a) / (g.len() - 1) as f64,
        _ => return Err("static recording: gyro needs at least 2 samples".into()),
    };
    let mut taus = Vec::new();
    let mut adevs = Vec::new();
    let mut m = 1;
    while 2 * m <= g.len() / 2 {
        if let Ok((a, _)) = oadev(g, tau0, m) {
            taus.push(m as f64 * tau0);
            adevs.push(a);
        }
        m *= 2;
    }
    let _ = writeln!(md, "\nOverlapping Allan deviation of the static gyro:\n");
    let _ = writeln!(md, "| tau, s | ADEV, rad/s |");
    let _ = writeln!(md, "|---|---|");
    for (t, a) in taus.iter().zip(&adevs) {
        let _ = writeln!(md, "| {t:.4} | {a:.3e} |");
    }
    if let Ok(r) = allan_readout(&taus, &adevs) {
        let _ = writeln!(
            md,
            "\nAngle random walk N = {:.3e} rad/s/sqrt(Hz) (per-sample noise {:.3e} rad/s at {:.0} Hz); bias instability B = {:.3e} rad/s at tau = {:.2} s.",
            r.arw,
            r.arw / tau0.sqrt(),
            1.0 / tau0,
            r.bias_instability,
            r.tau_min
        );
    }

    // rotations: per-rate means, then scale factors
    let _ = writeln!(md, "\n## Rotations\n");
    let mut resid = Vec::new();
    // the encoder's harmonics from every rotation covering a revolution, and the residuals of
    // line and harmonics from those (of the line alone from the others, unless some covered)
    let orders = cal.periodic_orders();
    let mut harmonic_fits: Vec<crate::harmonic_cal::HarmonicFit> = Vec::new();
    let mut line_resid = Vec::new();
    let k = cal.counts_per_rad();
    let mut rows: Vec<(f64, [(f64, f64); 2])> = Vec::new();
    for r in rotations {
        let (gm, gv, _) =
            location(r.recording.gyro.values(), cal.gyro.half_width, &format!("{}: gyro", r.name))?;
        let (cm, cv, _) = location(
            r.recording.centripetal.values(),
            cal.centripetal.half_width,
            &format!("{}: centripetal", r.name),
        )?;
        rows.push((r.rate, [(gm, gv), (cm, cv)]));
        let t = r.recording.encoder.times();
        let c = r.recording.encoder.values();
        let Some(&c0) = c.first() else {
            return Err(format!("{}: no encoder samples", r.name));
        };
        let y: Vec<f64> = c.iter().map(|&v| (v - c0) as f64).collect();
        let (slope, _, ybar, tbar) = ratefuse_core::baselines::ls_slope(t, &y)
            .map_err(|e| format!("{}: encoder: {e}", r.name))?;
        line_resid.extend(t.iter().zip(&y).map(|(&ti, &yi)| yi - ybar - slope * (ti - tbar)));
        if !orders.is_empty()
            && let Ok(fit) = crate::harmonic_cal::fit_recording(&r.recording, &cal)
        {
            resid.extend_from_slice(&fit.residuals);
            harmonic_fits.push(fit);
        }
        let _ = writeln!(
            md,
            "- {}: {:.4} deg/s commanded, encoder {:.6} deg/s; gyro mean output {gm:.6e}, centripetal {cm:.6e}",
            r.name,
            r.rate.to_degrees(),
            (slope / k).to_degrees()
        );
    }
    let fit_sensor = |idx: usize,
                      g_of: &dyn Fn(f64) -> f64,
                      sensor: &mut UgSensor,
                      name: &str,
                      md: &mut String|
     -> Result<(), String> {
        let g: Vec<f64> = rows.iter().map(|r| g_of(r.0)).collect();
        let y: Vec<f64> = rows.iter().map(|r| r.1[idx].0).collect();
        let v: Vec<f64> = rows.iter().map(|r| r.1[idx].1).collect();
        let all =
            fit_scale_and_bias(&g, &y, &v).map_err(|e| format!("{name} scale factor: {e}"))?;
        let side = |pos: bool| -> Option<ScaleFit<f64>> {
            let pick: Vec<usize> =
                (0..rows.len()).filter(|&i| (rows[i].0 > 0.0) == pos && rows[i].0 != 0.0).collect();
            let gs: Vec<f64> = pick.iter().map(|&i| g[i]).collect();
            let ys: Vec<f64> = pick.iter().map(|&i| y[i]).collect();
            let vs: Vec<f64> = pick.iter().map(|&i| v[i]).collect();
            ratefuse_core::calibration::fit_scale_through_origin(&gs, &ys, &vs, all.bias).ok()
        };
        let asym = match (side(true), side(false)) {
            (Some(cw), Some(ccw)) => asymmetry_ppm(&cw, &ccw).ok(),
            _ => None,
        };
        sensor.scale_factor = all.scale;
        sensor.scale_factor_se = all.scale_se;
        sensor.nonlinearity_ppm = all.nonlinearity_ppm;
        sensor.asymmetry_ppm = asym.map_or(0.0, |a| a.0);
        let _ = writeln!(
            md,
            "| {name} | {:.8} +- {:.2e} | {:.3e} +- {:.1e} | {:.1} | {} | {:.2} on {} |",
            all.scale,
            all.scale_se,
            all.bias,
            all.bias_se,
            all.nonlinearity_ppm,
            asym.map_or("n/a (needs both directions)".to_owned(), |a| format!(
                "{:.1} +- {:.1}",
                a.0, a.1
            )),
            all.chi2,
            all.dof
        );
        Ok(())
    };
    let _ = writeln!(
        md,
        "\n| sensor | scale factor | bias (rotations) | nonlinearity, ppm FS | CW/CCW asymmetry, ppm | chi2 |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    let radius = cal.radius;
    fit_sensor(0, &|w| w, &mut cal.gyro, "gyro", &mut md)?;
    fit_sensor(1, &|w| w * w * radius, &mut cal.centripetal, "centripetal", &mut md)?;

    if harmonic_fits.is_empty() {
        resid = line_resid;
    } else {
        let h = crate::harmonic_cal::combine(&harmonic_fits);
        let _ = writeln!(
            md,
            "\n## Encoder harmonics\n\nFrom {} rotations covering a revolution, combined by inverse variance; compensated in every estimate, their standard errors kept in the budget.\n\n| order | sin, arcsec | cos, arcsec | amplitude, arcsec | se, arcsec |\n|---|---|---|---|---|",
            harmonic_fits.len()
        );
        let arcsec = 1.0 / crate::encoder::RAD_PER_ARCSEC;
        for x in &h {
            let _ = writeln!(
                md,
                "| {} | {:.4} | {:.4} | {:.4} | {:.4} |",
                x.order,
                x.sin_rad * arcsec,
                x.cos_rad * arcsec,
                x.amplitude() * arcsec,
                x.residual_amplitude() * arcsec
            );
        }
        cal.compensate(&h);
    }
    let fit = crate::count_em::fit_count_mixture(&resid, 3)
        .map_err(|e| format!("encoder mixture: {e}"))?;
    cal.encoder.weights = fit.mixture.weights().to_vec();
    cal.encoder.means = fit.mixture.means().to_vec();
    cal.encoder.sigmas = fit.mixture.sigmas().to_vec();
    cal.encoder.counting = true;
    let _ = writeln!(
        md,
        "\nEncoder continuous error mixture (EM for whole counts, BIC over 1-3 components; the counts are fitted under the count law): {} components, weights {:?}, means {:?} counts, sigmas {:?} counts; BIC {:.1}.",
        fit.mixture.len(),
        fit.mixture.weights().iter().map(|w| (w * 1e4).round() / 1e4).collect::<Vec<_>>(),
        fit.mixture.means().iter().map(|w| (w * 1e3).round() / 1e3).collect::<Vec<_>>(),
        fit.mixture.sigmas().iter().map(|w| (w * 1e3).round() / 1e3).collect::<Vec<_>>(),
        fit.bic
    );
    // budgets: at least the profile's, and at least the calibration's own uncertainty
    for (s, u) in [(&mut cal.gyro, &unit.gyro), (&mut cal.centripetal, &unit.centripetal)] {
        s.bias_budget = u.bias_budget.max(s.bias_se);
        s.scale_budget = u.scale_budget.max(s.scale_factor_se / s.scale_factor.abs());
    }
    cal.validate().map_err(|e| format!("calibration result: {e}"))?;
    let _ = writeln!(
        md,
        "\nSystematic budgets written: gyro bias {:.2e} rad/s, scale {:.1} ppm; centripetal bias {:.2e} m/s^2, scale {:.1} ppm.",
        cal.gyro.bias_budget,
        cal.gyro.scale_budget * 1e6,
        cal.centripetal.bias_budget,
        cal.centripetal.scale_budget * 1e6
    );
    Ok(CalibrationReport { calibration: cal, markdown: md })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Motion;
    use crate::simulate::simulate;

    #[test]
    fn grid_detection() {
        let y: Vec<f64> = (0..100).map(|i| f64::from(i % 5 - 2) * 0.25).collect();
        assert_eq!(detect_grid(&y), Some(0.25));
        let cont: Vec<f64> = (0..100).map(|i| f64::from(i).sin()).collect();
        assert_eq!(detect_grid(&cont), None);
    }

    #[test]
    fn recovers_the_gyro_scale_factor_of_a_simulated_stand() {
        let p = StandProfile::default();
        let rest =
            simulate(&p, &Motion::Rest { duration: 20.0 }, Scenario::RandomOnly, 20.0, 5).unwrap();
        let rotations: Vec<Rotation> = [-20.0_f64, -5.0, 5.0, 20.0, 60.0]
            .iter()
            .enumerate()
            .map(|(i, &deg)| {
                let rate = deg.to_radians();
                Rotation {
                    recording: simulate(
                        &p,
                        &Motion::Constant { rate, duration: 5.0 },
                        Scenario::RandomOnly,
                        5.0,
                        10 + i as u64,
                    )
                    .unwrap(),
                    rate,
                    name: format!("r{i}"),
                }
            })
            .collect();
        let r = calibrate(&p, &rest, &rotations).unwrap();
        let g = &r.calibration.gyro;
        // random-only: the true scale factor is the nominal 1 and the bias 1e-5 rad/s
        assert!(
            (g.scale_factor - 1.0).abs() < 4.0 * g.scale_factor_se,
            "{} +- {}",
            g.scale_factor,
            g.scale_factor_se
        );
        assert!((g.bias - p.gyro.bias).abs() < 4.0 * g.bias_se.max(1e-9));
        assert!((g.sigma / p.gyro.sigma - 1.0).abs() < 0.1);
        assert!(r.markdown.contains("Allan"));
        let back =
            Calibration::from_toml_str(&r.calibration.to_toml_string().unwrap(), "x").unwrap();
        assert_eq!(back, r.calibration);
    }
}
