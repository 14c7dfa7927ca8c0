//! `summary.md`: the paper's claims set beside the study's numbers, and the physics checks.
//!
//! Gains are ratios of RMS errors, `baseline / ml_fusion` (above 1: fusion is better), averaged
//! geometrically over the low rates (at most 0.01 deg/s) and over the high rates (at least 100
//! deg/s). The paper claims 25-30 % over switching at low rates and more than 10x at high
//! rates; a claim "holds" here when the gain against that baseline is at least 1.25 (low) or
//! above 10 (high). Monte Carlo error: the RMS of `n` trials has a relative standard error of
//! about `1 / sqrt(2 n)`; the checks allow three of them.

use std::fmt::{self, Write as _};

use crate::experiment::{DEG, MethodRow, SensorRow, Study, scenario_name};

/// Rates at or below this are "low", deg/s.
pub const LOW: f64 = 0.0101;
/// Rates at or above this are "high", deg/s.
pub const HIGH: f64 = 99.0;

fn method<'a>(s: &'a Study, sc: &str, w: f64, r: f64, m: &str) -> Option<&'a MethodRow> {
    s.methods
        .iter()
        .find(|x| x.scenario == sc && x.window_s == w && x.rate_deg_s == r && x.method == m)
}

fn sensor<'a>(s: &'a Study, sc: &str, w: f64, r: f64, k: &str, e: &str) -> Option<&'a SensorRow> {
    s.sensors.iter().find(|x| {
        x.scenario == sc
            && x.window_s == w
            && x.rate_deg_s == r
            && x.sensor == k
            && x.estimator == e
    })
}

/// The best single sensor's ML RMS at a point (gyro, encoder, centripetal), with its name.
pub fn best_single(s: &Study, sc: &str, w: f64, r: f64) -> Option<(f64, &'static str)> {
    ["gyro", "encoder", "centripetal"]
        .iter()
        .filter_map(|&k| sensor(s, sc, w, r, k, "ml").map(|x| (x.rms_error_deg_s, k)))
        .filter(|x| x.0.is_finite())
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

fn geo_mean(v: &[f64]) -> f64 {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite() && *x > 0.0).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp()
    }
}

/// Gain of fusion over `baseline` (a method name, or `best_single`) over the rates in `range`.
pub fn gain(s: &Study, sc: &str, w: f64, baseline: &str, low: bool) -> f64 {
    let rates: Vec<f64> = s
        .config
        .rates_deg_s
        .iter()
        .copied()
        .filter(|&r| if low { r <= LOW } else { r >= HIGH })
        .collect();
    let ratios: Vec<f64> = rates
        .iter()
        .filter_map(|&r| {
            let f = method(s, sc, w, r, "ml_fusion")?.rms_error_deg_s;
            let b = if baseline == "best_single" {
                best_single(s, sc, w, r)?.0
            } else {
                method(s, sc, w, r, baseline)?.rms_error_deg_s
            };
            Some(b / f)
        })
        .collect();
    geo_mean(&ratios)
}

/// The gain over switching at which the paper's low-rate claim (25-30 % lower error) holds.
pub const LOW_CLAIM: f64 = 1.25;
/// The gain over switching above which the paper's high-rate claim (more than 10x) holds.
pub const HIGH_CLAIM: f64 = 10.0;

/// The paper's two claims against the study at one scenario and window length: the gains of
/// ML fusion (see [`gain`]) over switching and over the best single ML sensor, at the low and
/// the high rates.
///
/// Its `Display` is the line of `summary.md`'s "Verdicts" (without the list's `- `).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// `random_only` or `with_systematic`.
    pub scenario: &'static str,
    /// Window length, s.
    pub window_s: f64,
    /// Gain over switching at the low rates.
    pub low_vs_switching: f64,
    /// Gain over the best single ML sensor at the low rates.
    pub low_vs_best_single: f64,
    /// Gain over switching at the high rates.
    pub high_vs_switching: f64,
    /// Gain over the best single ML sensor at the high rates.
    pub high_vs_best_single: f64,
    /// The low-rate claim holds: `low_vs_switching >= LOW_CLAIM` (false for NaN).
    pub low_claim_met: bool,
    /// The high-rate claim holds: `high_vs_switching > HIGH_CLAIM` (false for NaN).
    pub high_claim_met: bool,
}

impl Verdict {
    /// The verdict at one scenario and window length.
    pub fn of(s: &Study, scenario: &'static str, window_s: f64) -> Self {
        let low_vs_switching = gain(s, scenario, window_s, "switching", true);
        let high_vs_switching = gain(s, scenario, window_s, "switching", false);
        Self {
            scenario,
            window_s,
            low_vs_switching,
            low_vs_best_single: gain(s, scenario, window_s, "best_single", true),
            high_vs_switching,
            high_vs_best_single: gain(s, scenario, window_s, "best_single", false),
            low_claim_met: low_vs_switching >= LOW_CLAIM,
            high_claim_met: high_vs_switching > HIGH_CLAIM,
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lo = self.low_vs_switching;
        let change = if lo >= 1.0 {
            format!("{:.0} % lower error", 100.0 * (1.0 - 1.0 / lo))
        } else {
            format!("{:.0} % higher error", 100.0 * (1.0 / lo - 1.0))
        };
        let met = |m: bool| if m { "is met" } else { "is not met" };
        write!(
            f,
            "{}, T = {} s: low rates {lo:.2}x over switching ({change}: the paper's 25-30 % {}), {:.2}x over the best single ML sensor; high rates {:.2}x over switching (the paper's >10x {}), {:.2}x over the best single ML sensor.",
            self.scenario,
            self.window_s,
            met(self.low_claim_met),
            self.low_vs_best_single,
            self.high_vs_switching,
            met(self.high_claim_met),
            self.high_vs_best_single,
        )
    }
}

/// The verdicts, one per scenario and window length in the study's order.
pub fn verdicts(s: &Study) -> Vec<Verdict> {
    let c = &s.config;
    c.scenarios
        .iter()
        .flat_map(|&sc| c.windows_s.iter().map(move |&w| Verdict::of(s, scenario_name(sc), w)))
        .collect()
}

/// The "Verdicts" section of `summary.md`: its heading, a blank line, and one list item per
/// verdict, each ending in a newline.
pub fn verdicts_md(v: &[Verdict]) -> String {
    let mut o = String::from("### Verdicts\n\n");
    for x in v {
        let _ = writeln!(o, "- {x}");
    }
    o
}

/// The physics checks: a list of violations (empty when all hold).
pub fn violations(s: &Study) -> Vec<String> {
    let mut out = Vec::new();
    let tol = |n: usize| 3.0 / (2.0 * n.max(1) as f64).sqrt();
    for m in &s.methods {
        let (sc, w, r) = (m.scenario, m.window_s, m.rate_deg_s);
        if m.method != "crlb"
            && let Some(b) = method(s, sc, w, r, "crlb")
            && m.rms_error_deg_s < b.rms_error_deg_s * (1.0 - tol(m.n))
        {
            out.push(format!(
                "{sc} T={w} s {r:.3e} deg/s: {} RMS {:.3e} is below the CRLB {:.3e}",
                m.method, m.rms_error_deg_s, b.rms_error_deg_s
            ));
        }
        if m.method == "ml_fusion" {
            if let Some(mean) = method(s, sc, w, r, "mean")
                && m.rms_error_deg_s > mean.rms_error_deg_s * (1.0 + tol(m.n))
            {
                out.push(format!(
                    "{sc} T={w} s {r:.3e} deg/s: ml_fusion {:.3e} is worse than the mean {:.3e}",
                    m.rms_error_deg_s, mean.rms_error_deg_s
                ));
            }
            if let Some((best, _)) = best_single(s, sc, w, r) {
                let k = ["gyro", "encoder", "centripetal"]
                    .iter()
                    .filter(|&&k| {
                        sensor(s, sc, w, r, k, "ml")
                            .is_some_and(|x| x.rms_error_deg_s < 10.0 * best)
                    })
                    .count()
                    .max(1);
                let g = best / m.rms_error_deg_s;
                // with per-window variances that differ (a quantised sensor's information
                // depends on its grid phase) inverse-variance weights can gain more than
                // sqrt(K) over a sensor's RMS; the fused error must then still sit at or above
                // the Cramér-Rao bound, which the first check tests
                let at_bound = method(s, sc, w, r, "crlb")
                    .is_some_and(|b| m.rms_error_deg_s >= b.rms_error_deg_s * (1.0 - tol(m.n)));
                if g > (k as f64).sqrt() * (1.0 + tol(m.n)) && !at_bound {
                    out.push(format!(
                        "{sc} T={w} s {r:.3e} deg/s: fusion gains {g:.2}x over the best sensor, more than sqrt({k})"
                    ));
                }
            }
        }
    }
    out
}

/// The Markdown summary.
pub fn summary_md(s: &Study, command: &str, elapsed_s: f64) -> String {
    let mut o = String::new();
    let c = &s.config;
    let _ = writeln!(o, "# ratefuse reproduce: summary\n");
    let _ = writeln!(
        o,
        "Made by `{command}` in {elapsed_s:.1} s: {} windows per point, seed {}, {} rates from {:.0e} to {:.0e} deg/s, windows {:?} s.\n",
        c.trials,
        c.seed,
        c.rates_deg_s.len(),
        c.rates_deg_s.first().unwrap_or(&0.0),
        c.rates_deg_s.last().unwrap_or(&0.0),
        c.windows_s
    );
    let _ = writeln!(o, "## The paper's claims against this study\n");
    let _ = writeln!(
        o,
        "Gain = RMS error of the baseline / RMS error of ML fusion (geometric mean over the low rates, <= 0.01 deg/s, or the high rates, >= 100 deg/s). The paper (Ermakov et al., 2019) claims 25-30 % over switching at low rates and more than 10x at high rates.\n"
    );
    let _ = writeln!(
        o,
        "| scenario | T, s | rates | vs switching | vs mean | vs ivw_classical | vs kalman | vs best single ML sensor |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|");
    for &sc in &c.scenarios {
        let name = scenario_name(sc);
        for &w in &c.windows_s {
            for low in [true, false] {
                let g: Vec<String> =
                    ["switching", "mean", "ivw_classical", "kalman", "best_single"]
                        .iter()
                        .map(|b| format!("{:.2}", gain(s, name, w, b, low)))
                        .collect();
                let _ = writeln!(
                    o,
                    "| {name} | {w} | {} | {} |",
                    if low { "low" } else { "high" },
                    g.join(" | ")
                );
            }
        }
    }
    o.push('\n');
    o.push_str(&verdicts_md(&verdicts(s)));
    let _ = writeln!(
        o,
        "\nWhy: inverse-variance fusion of K independent estimates can beat the best single one by at most sqrt(K) (1.41 for two comparable sensors, 1.73 for three). Large gains over switching come from what the switch uses (the gyro's sample mean, or the encoder's two-point difference, whose error falls like 1/T where a straight-line fit's falls like T^-3/2) and from adding sensors, not from the weighting. The gains over the best single ML sensor are the honest measure of the fusion itself.\n"
    );
    let _ = writeln!(o, "## Fusion with and without systematic budgets\n");
    let _ = writeln!(
        o,
        "Worst ratio over the sweep of the fused RMS error to the best single ML sensor's (1.00 = as good as the best sensor), with the budgets in the weights (`ml_fusion`) and with random variances alone (`ml_fusion_random`).\n"
    );
    let _ = writeln!(
        o,
        "| scenario | T, s | ml_fusion / best, worst | at deg/s | ml_fusion_random / best, worst | at deg/s |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|");
    for &sc in &c.scenarios {
        let name = scenario_name(sc);
        for &w in &c.windows_s {
            let worst = |m: &str| {
                c.rates_deg_s
                    .iter()
                    .filter_map(|&r| {
                        let f = method(s, name, w, r, m)?.rms_error_deg_s;
                        Some((f / best_single(s, name, w, r)?.0, r))
                    })
                    .max_by(|a, b| a.0.total_cmp(&b.0))
                    .unwrap_or((f64::NAN, f64::NAN))
            };
            let (a, ra) = worst("ml_fusion");
            let (b, rb) = worst("ml_fusion_random");
            let _ = writeln!(o, "| {name} | {w} | {a:.3} | {ra:.0e} | {b:.3} | {rb:.0e} |");
        }
    }
    let _ = writeln!(o, "\n## Coverage of the 95 % intervals\n");
    let _ = writeln!(
        o,
        "The fused interval (`ml_fusion`, methods.csv) and each sensor's ML interval with its own systematic budget (per_sensor.csv's `coverage95`), over the rates. At {} windows a point a coverage's binomial standard error is {:.4}; an interval that covers 95 % leaves [0.925, 0.975] at about one of 78 points in 40 runs.\n",
        c.trials,
        (0.95 * 0.05 / c.trials.max(1) as f64).sqrt()
    );
    let _ = writeln!(
        o,
        "| scenario | T, s | fused: mean | lowest | at deg/s | highest | at deg/s | gyro ML: range | encoder ML: range |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|");
    for &sc in &c.scenarios {
        let name = scenario_name(sc);
        for &w in &c.windows_s {
            let cov: Vec<(f64, f64)> = s
                .methods
                .iter()
                .filter(|m| m.scenario == name && m.window_s == w && m.method == "ml_fusion")
                .map(|m| (m.coverage95, m.rate_deg_s))
                .collect();
            let mean = cov.iter().map(|x| x.0).sum::<f64>() / cov.len().max(1) as f64;
            let low = cov
                .iter()
                .copied()
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((f64::NAN, f64::NAN));
            let high = cov
                .iter()
                .copied()
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((f64::NAN, f64::NAN));
            let range = |sensor: &str| {
                let v: Vec<f64> = s
                    .sensors
                    .iter()
                    .filter(|x| {
                        x.scenario == name
                            && x.window_s == w
                            && x.sensor == sensor
                            && x.estimator == "ml"
                    })
                    .map(|x| x.coverage95)
                    .collect();
                let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                format!("{lo:.3}-{hi:.3}")
            };
            let _ = writeln!(
                o,
                "| {name} | {w} | {mean:.3} | {:.3} | {:.0e} | {:.3} | {:.0e} | {} | {} |",
                low.0,
                low.1,
                high.0,
                high.1,
                range("gyro"),
                range("encoder")
            );
        }
    }
    let v = violations(s);
    let _ = writeln!(o, "\n## Physics checks\n");
    let _ = writeln!(
        o,
        "No method below the `crlb` row in either scenario (the random errors' bound averaged over the output grids' phase, which is random per trial; in the systematic scenario with the systematic errors the simulator drew added), ML fusion never worse than the arithmetic mean, and fusion's gain over the best single ML sensor within sqrt(number of informative sensors) unless the fused error sits at the bound (per-window weights of a quantised sensor whose information varies with its grid phase can gain more than sqrt(K) over its RMS), each within three Monte Carlo standard errors.\n"
    );
    if v.is_empty() {
        let _ = writeln!(o, "All hold.");
    } else {
        let _ = writeln!(o, "{} violation(s):\n", v.len());
        for x in &v {
            let _ = writeln!(o, "- {x}");
        }
    }
    let _ = writeln!(o, "\n## Notes\n");
    let _ = writeln!(
        o,
        "- The tangential accelerometer sees no constant rate. Its rows (`ml_runup`, `mean_runup`) are the rate it gives after a {:.1} s run-up from rest to each rate, as the integral of its angular-acceleration estimates over consecutive windows of length T; it is not part of the windowed fusion.",
        c.runup_s
    );
    let _ = writeln!(
        o,
        "- `crlb` is the bound of the fused estimate, `1 / sum_k 1 / (CRLB_k + s_k)`: `CRLB_k` each sensor's Cramér-Rao bound of its random errors averaged over the grid phase (over the first {} trials of a point), `s_k` the mean square, over the point's trials, of the systematic rate error the simulator drew for that sensor (bias, scale factor and nonlinearity against the nominal calibration, the gyro's bias instability, the encoder's periodic error left after each stand's harmonic calibration), 0 in the random-only scenario, where the row is the Cramér-Rao bound proper. It comes from the errors drawn, not from the budgets the estimators are told.",
        crate::experiment::BOUND_TRIALS
    );
    let _ = writeln!(
        o,
        "- With systematic errors each trial's stand first calibrates its encoder's harmonics (once and twice per revolution, and the interpolation error per line) from a run of one revolution at 360 deg/s of its own; the windows are estimated with them subtracted, and the encoder's budget keeps their standard errors (`ratefuse_sim::harmonic_cal`)."
    );
    let _ = writeln!(
        o,
        "- The centripetal sensor enters the fusion only where it is informative (its acceleration at the pilot rate above three standard errors); its variance is taken at the pilot rate from gyro and encoder."
    );
    let _ = writeln!(o, "- Unit: {DEG:.4} deg per rad.");
    o
}
