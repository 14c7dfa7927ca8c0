//! Sensor faults, injected into a recorded window, and the study of fusion under them.
//!
//! A [`Fault`] acts on one sensor's stream of a [`Recording`] from a fraction of the window on:
//!
//! | kind | gyro / centripetal (outputs) | encoder (counts) |
//! |---|---|---|
//! | `Stuck` | output frozen at its value when the fault starts | count frozen |
//! | `Dead` | output 0 | count 0 (a reset counter) |
//! | `Saturated` | output pinned at `+range` | – (wraps, no rail) |
//! | `Dropout` | no samples | no samples |
//! | `NanBurst` | 10 % of the samples NaN (in a burst) | – (integers) |
//! | `Outliers` | 5 % of the samples off by `+-1000 (d + sigma)` | 5 % off by `+-10^4` counts |
//! | `BiasJump` | the bias jumps by `size` | the count jumps by `size` counts (missed lines) |
//!
//! [`fault_study`] runs seeded windows of constant rate with one fault each through the
//! [`Pipeline`] and counts how often the checked fusion's 95 % interval holds the true rate.

use std::fmt::Write as _;

use rayon::prelude::*;

use crate::calibration::Calibration;
use crate::experiment::{DEG, phased_trial, study_calibration};
use crate::motion::Motion;
use crate::pipeline::Pipeline;
use crate::profile::StandProfile;
use crate::recording::{Recording, Sensor};
use crate::rng::splitmix64;
use crate::simulate::Simulator;
use crate::stand::Scenario;

/// What goes wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// The output freezes at its value when the fault starts.
    Stuck,
    /// The output reads 0 (a dead or reset sensor).
    Dead,
    /// The output pins at `+level` (the range of the sensor).
    Saturated {
        /// The rail, output units.
        level: f64,
    },
    /// The sensor stops sending samples.
    Dropout,
    /// A burst of NaN samples: this fraction of the window's samples, consecutive.
    NanBurst {
        /// Fraction of the window's samples.
        fraction: f64,
    },
    /// Isolated outliers: this fraction of the samples, off by `+-size`.
    Outliers {
        /// Fraction of the samples.
        fraction: f64,
        /// Size, output units (counts for the encoder).
        size: f64,
    },
    /// The bias (the count, for the encoder) jumps by `size`.
    BiasJump {
        /// Size, output units (counts for the encoder).
        size: f64,
    },
}

impl FaultKind {
    /// A short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::Stuck => "stuck",
            FaultKind::Dead => "dead (reads 0)",
            FaultKind::Saturated { .. } => "saturated",
            FaultKind::Dropout => "dropout",
            FaultKind::NanBurst { .. } => "NaN burst",
            FaultKind::Outliers { .. } => "outliers",
            FaultKind::BiasJump { .. } => "bias jump",
        }
    }
}

/// One fault: which sensor, what, and from which fraction of the window on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fault {
    /// The sensor.
    pub sensor: Sensor,
    /// What goes wrong.
    pub kind: FaultKind,
    /// Where in the window it starts, as a fraction of the window's samples (0: from the start).
    pub start: f64,
}

/// Applies `fault` to `rec` in place. `seed` places the outliers and picks their signs. Faults
/// that do not apply to the sensor (a NaN in integer counts, a rail on a wrapping encoder) and
/// faults on the tangential sensor change nothing and return `false`.
pub fn inject(rec: &mut Recording, fault: &Fault, seed: u64) -> bool {
    let first = |n: usize| ((fault.start.clamp(0.0, 1.0) * n as f64).round() as usize).min(n);
    match fault.sensor {
        Sensor::Gyro | Sensor::Centripetal => {
            let s = if fault.sensor == Sensor::Gyro { &mut rec.gyro } else { &mut rec.centripetal };
            let t = s.times().to_vec();
            let mut v = s.values().to_vec();
            let n = v.len();
            let i0 = first(n);
            match fault.kind {
                FaultKind::Stuck => {
                    let x = v.get(i0).copied().unwrap_or(0.0);
                    v.iter_mut().skip(i0).for_each(|y| *y = x);
                }
                FaultKind::Dead => v.iter_mut().skip(i0).for_each(|y| *y = 0.0),
                FaultKind::Saturated { level } => v.iter_mut().skip(i0).for_each(|y| *y = level),
                FaultKind::Dropout => {
                    let (t, v) = (t[..i0].to_vec(), v[..i0].to_vec());
                    if let Some(x) = crate::recording::Samples::from_parts(t, v) {
                        *s = x;
                    }
                    return true;
                }
                FaultKind::NanBurst { fraction } => {
                    let k = (fraction * n as f64).round() as usize;
                    v.iter_mut().skip(i0).take(k).for_each(|y| *y = f64::NAN);
                }
                FaultKind::Outliers { fraction, size } => {
                    for (i, y) in v.iter_mut().enumerate().skip(i0) {
                        let h = splitmix64(seed ^ (i as u64).wrapping_mul(0x9E37_79B9));
                        if (h >> 11) as f64 / (1u64 << 53) as f64 <= fraction {
                            *y += if h & 1 == 0 { size } else { -size };
                        }
                    }
                }
                FaultKind::BiasJump { size } => v.iter_mut().skip(i0).for_each(|y| *y += size),
            }
            if let Some(x) = crate::recording::Samples::from_parts(t, v) {
                *s = x;
            }
            true
        }
        Sensor::Encoder => {
            let t = rec.encoder.times().to_vec();
            let mut c = rec.encoder.values().to_vec();
            let n = c.len();
            let i0 = first(n);
            match fault.kind {
                FaultKind::Stuck => {
                    let x = c.get(i0).copied().unwrap_or(0);
                    c.iter_mut().skip(i0).for_each(|y| *y = x);
                }
                FaultKind::Dead => c.iter_mut().skip(i0).for_each(|y| *y = 0),
                FaultKind::Dropout => {
                    if let Some(x) =
                        crate::recording::Samples::from_parts(t[..i0].to_vec(), c[..i0].to_vec())
                    {
                        rec.encoder = x;
                    }
                    return true;
                }
                FaultKind::Outliers { fraction, size } => {
                    for (i, y) in c.iter_mut().enumerate().skip(i0) {
                        let h = splitmix64(seed ^ (i as u64).wrapping_mul(0x9E37_79B9));
                        if (h >> 11) as f64 / (1u64 << 53) as f64 <= fraction {
                            let k = size.round() as i64;
                            *y += if h & 1 == 0 { k } else { -k };
                        }
                    }
                }
                FaultKind::BiasJump { size } => {
                    let k = size.round() as i64;
                    c.iter_mut().skip(i0).for_each(|y| *y += k);
                }
                FaultKind::Saturated { .. } | FaultKind::NanBurst { .. } => return false,
            }
            if let Some(x) = crate::recording::Samples::from_parts(t, c) {
                rec.encoder = x;
            }
            true
        }
        Sensor::Tangential => false,
    }
}

/// The faults of the study for a stand of `profile`, with their sizes.
pub fn standard_faults(profile: &StandProfile) -> Vec<Fault> {
    let g = &profile.gyro;
    let c = &profile.centripetal;
    let mut out = Vec::new();
    for (sensor, d, sigma, range, jump) in [
        // bias jumps: 1e-3 rad/s (17 gyro quanta) and 0.01 m/s^2 (100 quanta)
        (Sensor::Gyro, g.d(), g.sigma, g.range, 1e-3),
        (Sensor::Centripetal, c.d(), c.sigma, c.range, 1e-2),
    ] {
        for kind in [
            FaultKind::Stuck,
            FaultKind::Dead,
            FaultKind::Saturated { level: range },
            FaultKind::Dropout,
            FaultKind::NanBurst { fraction: 0.1 },
            FaultKind::Outliers { fraction: 0.05, size: 1000.0 * (d + sigma) },
            FaultKind::BiasJump { size: jump },
        ] {
            out.push(Fault { sensor, kind, start: 0.3 });
        }
    }
    for kind in [
        FaultKind::Stuck,
        FaultKind::Dead,
        FaultKind::Dropout,
        FaultKind::Outliers { fraction: 0.05, size: 1e4 },
        // 500 counts: about 0.17 deg
        FaultKind::BiasJump { size: 500.0 },
    ] {
        out.push(Fault { sensor: Sensor::Encoder, kind, start: 0.3 });
    }
    out
}

/// One cell of the study: a fault at a rate.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultRow {
    /// The fault.
    pub fault: Option<Fault>,
    /// Rate, deg/s.
    pub rate_deg_s: f64,
    /// Windows run.
    pub windows: usize,
    /// Fraction whose checked 95 % interval holds the true rate.
    pub coverage_checked: f64,
    /// The same for the plain ML fusion (no check).
    pub coverage_plain: f64,
    /// Fraction of windows where the failed sensor was set aside.
    pub excluded: f64,
    /// Fraction of windows flagged as a conflict.
    pub conflict: f64,
    /// Fraction where a healthy sensor was set aside.
    pub wrongly_excluded: f64,
    /// RMS error of the checked fusion, deg/s.
    pub rms_checked_deg_s: f64,
    /// Median standard error of the checked fusion, deg/s.
    pub median_se_deg_s: f64,
}

fn sensor_index(s: Sensor) -> Option<usize> {
    match s {
        Sensor::Gyro => Some(0),
        Sensor::Encoder => Some(1),
        Sensor::Centripetal => Some(2),
        Sensor::Tangential => None,
    }
}

/// Runs `windows` seeded windows of `window_s` at each rate with each fault (and once without),
/// random errors only, through the pipeline calibrated for the profile.
///
/// # Errors
/// The simulator's or the calibration's message.
pub fn fault_study(
    profile: &StandProfile,
    rates_deg_s: &[f64],
    faults: &[Fault],
    window_s: f64,
    windows: usize,
    seed: u64,
) -> Result<Vec<FaultRow>, String> {
    let scenario = Scenario::RandomOnly;
    let cal: Calibration = study_calibration(profile, scenario, seed)?;
    let pipe = Pipeline::new(&cal).map_err(|e| format!("calibration: {e}"))?;
    let mut rows = Vec::new();
    let cases: Vec<Option<Fault>> =
        std::iter::once(None).chain(faults.iter().copied().map(Some)).collect();
    for (ri, &rate) in rates_deg_s.iter().enumerate() {
        let omega = rate / DEG;
        let motion = Motion::Constant { rate: omega, duration: window_s };
        let sim = Simulator::new(profile, &motion, scenario, splitmix64(seed ^ ri as u64))
            .map_err(|e| e.to_string())?;
        for (fi, case) in cases.iter().enumerate() {
            let outs: Vec<(f64, f64, f64, f64, [bool; 4], bool)> = (0..windows as u64)
                .into_par_iter()
                .map_init(
                    || (sim.instance(0), sim.new_recording()),
                    |(inst, rec), trial| {
                        phased_trial(&sim, trial, window_s, inst, rec);
                        if let Some(f) = case {
                            inject(rec, f, splitmix64(seed ^ (fi as u64) << 32 ^ trial));
                        }
                        let w = pipe.run(rec, window_s);
                        let (c, cv) =
                            w.checked.map_or((f64::NAN, f64::NAN), |r| (r.rate, r.variance));
                        let (p, pv) =
                            w.ml_fusion.map_or((f64::NAN, f64::NAN), |r| (r.rate, r.variance));
                        let (ex, conflict) =
                            w.check.map_or(([false; 4], false), |k| (k.excluded, k.conflict));
                        (c - omega, cv, p - omega, pv, ex, conflict)
                    },
                )
                .collect();
            let n = outs.len().max(1) as f64;
            let inside = |e: f64, v: f64| e.abs() <= 1.959_964 * v.sqrt();
            let failed = case.and_then(|f| sensor_index(f.sensor));
            let mut ses: Vec<f64> =
                outs.iter().map(|o| o.1.sqrt()).filter(|x| x.is_finite()).collect();
            ses.sort_unstable_by(f64::total_cmp);
            let sq: Vec<f64> = outs.iter().map(|o| o.0 * o.0).filter(|x| x.is_finite()).collect();
            rows.push(FaultRow {
                fault: *case,
                rate_deg_s: rate,
                windows: outs.len(),
                coverage_checked: outs.iter().filter(|o| inside(o.0, o.1)).count() as f64 / n,
                coverage_plain: outs.iter().filter(|o| inside(o.2, o.3)).count() as f64 / n,
                excluded: failed.map_or(0.0, |k| outs.iter().filter(|o| o.4[k]).count() as f64 / n),
                conflict: outs.iter().filter(|o| o.5).count() as f64 / n,
                wrongly_excluded: outs
                    .iter()
                    .filter(|o| o.4.iter().enumerate().any(|(j, &e)| e && Some(j) != failed))
                    .count() as f64
                    / n,
                rms_checked_deg_s: (sq.iter().sum::<f64>() / sq.len().max(1) as f64).sqrt() * DEG,
                median_se_deg_s: ses.get(ses.len() / 2).copied().unwrap_or(f64::NAN) * DEG,
            });
        }
    }
    Ok(rows)
}

/// The study as a markdown table.
pub fn fault_table(rows: &[FaultRow]) -> String {
    let mut s = String::from(
        "| rate, deg/s | sensor | fault | windows | coverage, checked | coverage, plain | set aside | conflict | healthy set aside | RMS error, deg/s | median SE, deg/s |\n|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let (sensor, fault) = r.fault.map_or(("–", "none"), |f| (f.sensor.name(), f.kind.name()));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2e} | {:.2e} |",
            r.rate_deg_s,
            sensor,
            fault,
            r.windows,
            r.coverage_checked,
            r.coverage_plain,
            r.excluded,
            r.conflict,
            r.wrongly_excluded,
            r.rms_checked_deg_s,
            r.median_se_deg_s
        );
    }
    s
}
