//! Efficiency of the per-sensor ML estimators against the Cramér-Rao bound, by seeded Monte
//! Carlo, with the solver's iteration counts; writes `docs/efficiency.md`.
//!
//! ```text
//! cargo run -p ratefuse-core --release --example efficiency_table [-- --reps 4000 --out docs/efficiency.md]
//! ```
//!
//! Gyro: `y = M omega + b + U(-d, d) + N(0, sigma^2)` with `h = d / sigma`, `sigma` estimated
//! (and, in its own column, known). Encoder: counts `round(c0 + omega K t + e)` with `e` from a
//! 3-component mixture, times on a 10 kHz grid, `c0` near `2^31`. Each replicate estimates one
//! window from the standard start, then the window advanced by 5 % of its length (at least one
//! sample) from the first estimate (the warm start of a sliding window). A second table gives
//! the warm-start iterations against the hop, from one sample to disjoint windows.

#[path = "../tests/estimation/mod.rs"]
mod estimation;

use std::fmt::Write as _;
use std::time::Instant;

use estimation::{encoder, encoder_mixture, mean, mse, rng, uniform_gauss};
use rand_distr::{Distribution, StandardNormal};
use ratefuse_core::{Encoder, FitOptions, Gyro, NoiseScale};

const D: f64 = 0.5;
const M: f64 = 2.0;
const B: f64 = 0.3;
const OMEGA: f64 = 1.7;

struct Cell {
    label: String,
    n: usize,
    free: f64,
    calibrated: f64,
    /// Calibrated with its 5 % standard error as a prior (gyro only).
    prior: Option<f64>,
    known: f64,
    classical: f64,
    calib_free: f64,
    calib_calibrated: f64,
    calib_prior: Option<f64>,
    iterations: f64,
    evaluations: f64,
    warm_iterations: f64,
    warm_evaluations: f64,
    fallback: f64,
    not_converged: f64,
}

/// Accumulates one estimator variant over the replicates.
#[derive(Default)]
struct Acc {
    values: Vec<f64>,
    variances: Vec<f64>,
}

impl Acc {
    fn push(&mut self, value: f64, variance: f64) {
        self.values.push(value);
        self.variances.push(variance);
    }
    fn ratio(&self, crlb: f64) -> f64 {
        mse(&self.values, OMEGA) / crlb
    }
    fn calibration(&self) -> f64 {
        mean(&self.variances) / mse(&self.values, OMEGA)
    }
}

/// Iteration and fallback counts of the free-scale fits.
#[derive(Default)]
struct Counts {
    it: f64,
    ev: f64,
    wit: f64,
    wev: f64,
    fallback: usize,
    not_converged: usize,
}

impl Counts {
    fn add(&mut self, first: &ratefuse_core::Estimate<f64>, warm: &ratefuse_core::Estimate<f64>) {
        self.it += first.report.iterations as f64;
        self.ev += first.report.evaluations as f64;
        self.wit += warm.report.iterations as f64;
        self.wev += warm.report.evaluations as f64;
        if first.flags.fallback() {
            self.fallback += 1;
        } else if !first.report.converged() {
            self.not_converged += 1;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn cell(
    label: String,
    n: usize,
    reps: usize,
    crlb: f64,
    free: &Acc,
    cal: &Acc,
    prior: Option<&Acc>,
    known: &Acc,
    classical: &[f64],
    c: &Counts,
) -> Cell {
    let r = reps as f64;
    Cell {
        label,
        n,
        free: free.ratio(crlb),
        calibrated: cal.ratio(crlb),
        prior: prior.map(|p| p.ratio(crlb)),
        known: known.ratio(crlb),
        classical: mse(classical, OMEGA) / crlb,
        calib_free: free.calibration(),
        calib_calibrated: cal.calibration(),
        calib_prior: prior.map(Acc::calibration),
        iterations: c.it / r,
        evaluations: c.ev / r,
        warm_iterations: c.wit / r,
        warm_evaluations: c.wev / r,
        fallback: c.fallback as f64 / r,
        not_converged: c.not_converged as f64 / r,
    }
}

/// The hop of the main table's warm start: 5 % of the window, at least one sample.
fn main_hop(n: usize) -> usize {
    (n / 20).max(1)
}

/// The calibration's standard error of `ln sigma` in the prior column: each replicate's
/// calibrated `sigma` is drawn `sigma exp(PRIOR_SD z)`, and the fit is told that error.
const PRIOR_SD: f64 = 0.05;

fn gyro_cell(n: usize, h: f64, reps: usize, seed: u64) -> Cell {
    let sigma = D / h;
    let prior_options = FitOptions::new().with_scale_prior(PRIOR_SD).expect("a positive prior");
    let gyro = Gyro::new(D, M, B).unwrap();
    let calibrated = gyro.with_noise(NoiseScale::Calibrated(sigma)).unwrap();
    let known = gyro.with_noise(NoiseScale::Known(sigma)).unwrap();
    let crlb = gyro.crlb(sigma, n);
    let hop = main_hop(n);
    let mut r = rng(seed);
    let (mut f, mut c, mut k, mut means) = (Acc::default(), Acc::default(), Acc::default(), vec![]);
    let mut p = Acc::default();
    let mut counts = Counts::default();
    for _ in 0..reps {
        let y = uniform_gauss(&mut r, n + hop, M * OMEGA + B, D, sigma);
        let z: f64 = StandardNormal.sample(&mut r);
        let w1 = &y[..n];
        let e = gyro.estimate(w1, None).unwrap();
        f.push(e.value, e.variance);
        let w = gyro.estimate(&y[hop..], Some(&e)).unwrap();
        counts.add(&e, &w);
        let ec = calibrated.estimate(w1, None).unwrap();
        c.push(ec.value, ec.variance);
        let with_prior = gyro
            .with_noise(NoiseScale::Calibrated(sigma * (PRIOR_SD * z).exp()))
            .unwrap()
            .with_options(prior_options);
        let ep = with_prior.estimate(w1, None).unwrap();
        p.push(ep.value, ep.variance);
        let ek = known.estimate(w1, None).unwrap();
        k.push(ek.value, ek.variance);
        means.push((mean(w1) - B) / M);
    }
    cell(format!("gyro h = {h}"), n, reps, crlb, &f, &c, Some(&p), &k, &means, &counts)
}

/// Least-squares slope of counts on times (relative to the first sample).
fn ls_slope(times: &[f64], counts: &[i64]) -> f64 {
    let c0 = counts[0];
    let c: Vec<f64> = counts.iter().map(|&c| (c - c0) as f64).collect();
    let tb = mean(times);
    let cb = mean(&c);
    let num: f64 = times.iter().zip(&c).map(|(t, c)| (t - tb) * (c - cb)).sum();
    let den: f64 = times.iter().map(|t| (t - tb) * (t - tb)).sum();
    num / den
}

const K: f64 = 1.0e6; // counts per rad
const PERIOD: f64 = 1.0e-6; // s per tick
const STEP: i64 = 100; // ticks between samples: 10 kHz

/// Mean warm-start iterations (and passes) on the window advanced by `hop` samples.
fn warm_by_hop(sensor: &str, n: usize, h: f64, hop: usize, reps: usize, seed: u64) -> (f64, f64) {
    let mut r = rng(seed);
    let (mut it, mut ev, mut k) = (0.0, 0.0, 0.0);
    for _ in 0..reps {
        let report = if sensor == "gyro" {
            let gyro = Gyro::new(D, M, B).unwrap();
            let y = uniform_gauss(&mut r, n + hop, M * OMEGA + B, D, D / h);
            let e = gyro.estimate(&y[..n], None).unwrap();
            if e.flags.fallback() {
                continue;
            }
            gyro.estimate(&y[hop..], Some(&e)).unwrap().report
        } else {
            let mix = encoder_mixture();
            let enc = Encoder::new(mix, K).unwrap();
            let count0 = (1i64 << 31) - 1_000_000;
            let w = encoder(&mut r, &mix, n + hop, 0, STEP, 0, PERIOD, count0, OMEGA * K, 1.0);
            let (t1, c1) = (&w.ticks[..n], &w.counts[..n]);
            let (t2, c2) = (&w.ticks[hop..], &w.counts[hop..]);
            if sensor == "encoder" {
                let e = enc.estimate_ticks(t1, PERIOD, c1, None).unwrap();
                enc.estimate_ticks(t2, PERIOD, c2, Some(&e)).unwrap().rate.report
            } else {
                // the sliding solve: the previous solve's derivatives updated by the hop's
                // departures and arrivals (2 hop sample terms, not counted as passes)
                let s = enc.slide_ticks(t1, PERIOD, c1, None).unwrap();
                let left = (&w.ticks[..hop], &w.counts[..hop]);
                let next = enc.slide_ticks(t2, PERIOD, c2, Some((&s, left.0, left.1)));
                next.unwrap().estimate.rate.report
            }
        };
        it += report.iterations as f64;
        ev += report.evaluations as f64;
        k += 1.0;
    }
    (it / k, ev / k)
}

fn encoder_cell(n: usize, reps: usize, seed: u64) -> Cell {
    let mix = encoder_mixture();
    let calibrated = Encoder::new(mix, K).unwrap();
    let free = calibrated.with_noise(NoiseScale::Estimated).unwrap();
    let known = calibrated.with_noise(NoiseScale::Known(1.0)).unwrap();
    let hop = main_hop(n);
    let mut r = rng(seed);
    let (mut f, mut c, mut k, mut ls) = (Acc::default(), Acc::default(), Acc::default(), vec![]);
    let mut counts = Counts::default();
    let mut crlb = 0.0;
    for _ in 0..reps {
        let count0 = (1i64 << 31) - 1_000_000;
        let w =
            encoder(&mut r, &mix, n + hop, 7_000_000_000, STEP, 0, PERIOD, count0, OMEGA * K, 1.0);
        let (t1, c1) = (&w.ticks[..n], &w.counts[..n]);
        if crlb == 0.0 {
            crlb = calibrated.crlb(1.0, &w.times[..n]);
        }
        let e = free.estimate_ticks(t1, PERIOD, c1, None).unwrap();
        f.push(e.rate.value, e.rate.variance);
        let e2 = free.estimate_ticks(&w.ticks[hop..], PERIOD, &w.counts[hop..], Some(&e)).unwrap();
        counts.add(&e.rate, &e2.rate);
        let ec = calibrated.estimate_ticks(t1, PERIOD, c1, None).unwrap();
        c.push(ec.rate.value, ec.rate.variance);
        let ek = known.estimate_ticks(t1, PERIOD, c1, None).unwrap();
        k.push(ek.rate.value, ek.rate.variance);
        ls.push(ls_slope(&w.times[..n], c1) / K);
    }
    cell("encoder, 3-component mixture".into(), n, reps, crlb, &f, &c, None, &k, &ls, &counts)
}

/// What the table shows (the numbers it refers to are in the table above it).
const READING: &str = "## Reading the table

- **N = 1000.** Every ML row is within 10 % of the bound on a calibrated stand: the gyro at \
h = 0.01, 1, 10 and 100 with `sigma` calibrated to 5 % (1.024, 0.983, 1.002, 1.064) and the \
encoder's slope with the 3-component mixture (1.042, where the least-squares slope is 2.5 times \
the bound). With `sigma` estimated from the window alone, h = 100 is not (1.136): in about 5 % \
of windows the range is below `2d`, the joint likelihood increases monotonically as `sigma -> 0`, \
the joint ML does not exist, and the midrange fallback is about twice the bound on those windows; \
a calibrated `sigma` used only after the collapse (the calibrated column) recovers part of it \
(1.114). The calibration prior removes the collapse (the penalised maximum exists in every \
window) and uses the window's own edge information about `sigma` as well as the calibration's: \
the ratio is that of the known-`sigma` fit (1.065 against 1.064) although the calibrated `sigma` \
is itself 5 % off, and the reported variances are honest (0.99). With `d/sigma = 100` only about \
20 samples per window lie within the blurred edges that carry the information, so even the \
known-`sigma` ML is a few per cent above its asymptote. `tests/efficiency.rs` asserts 1.10 for \
these rows (release only, `-- --ignored`).
- **Small windows.** At N = 10 and h >= 10 almost every window collapses (range below 2d) and \
the estimate is the midrange or the fixed-`sigma` ML: 13 times the regular bound at h = 100, \
which no estimator can approach because the bound assumes samples in the edges. The observed \
information understates the variance there (var. calib. 0.8 with `sigma` free); the calibrated \
modes' expected information brings it to about 1. The encoder at N = 10 (three parameters from \
ten samples of a multi-modal law) is no better than least squares, its observed information \
understates the variance 4 times and even the expected information 2.5 times (the ML is not \
efficient there), so small encoder windows should be weighted by the least-squares variance or \
fitted with `lambda` fixed.
- **Iterations.** From the standard start the mean is at most 2.8 for the gyro and 4.7 for the \
encoder (N = 10); near-Gaussian windows need none (the pilot's moments are the ML). From a warm \
start (5 % hop) the gyro needs at most 1.9 in every cell and the encoder 2.0 at N = 1000, but \
2.2 at N = 100 and 3.9 at N = 10: its likelihood is far from quadratic and a slope moves by \
0.3 standard errors even for a one-sample hop. The second table shows the dependence on the hop. \
The encoder's sliding solve (`Encoder::slide_ticks`), which updates the previous solve's \
derivatives by the samples that left and entered instead of a pass at the start, takes 1.88 \
passes a window at N = 100 and 1.07 at N = 1000 for a one-sample hop (the usual warm start: \
2.93 and 2.05), and 2.19 and 1.97 for a 5 % hop.
";

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut reps = 4000;
    let mut out = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/efficiency.md").to_string();
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--reps" => {
                reps = args.get(i + 1).and_then(|s| s.parse().ok()).expect("--reps N");
                i += 1;
            }
            "--out" => {
                out.clone_from(args.get(i + 1).expect("--out PATH"));
                i += 1;
            }
            other => panic!("unknown argument {other}"),
        }
        i += 1;
    }
    let start = Instant::now();
    let mut cells = Vec::new();
    let mut seed = 20_250_000;
    for &h in &[0.01, 1.0, 10.0, 100.0] {
        for &n in &[10, 100, 1000] {
            seed += 1;
            let c = gyro_cell(n, h, reps, seed);
            eprintln!(
                "{} N={} ML/CRLB={:.3} iters={:.2}/{:.2}",
                c.label, c.n, c.free, c.iterations, c.warm_iterations
            );
            cells.push(c);
        }
    }
    for &n in &[10, 100, 1000] {
        seed += 1;
        let c = encoder_cell(n, reps, seed);
        eprintln!(
            "{} N={} ML/CRLB={:.3} iters={:.2}/{:.2}",
            c.label, c.n, c.free, c.iterations, c.warm_iterations
        );
        cells.push(c);
    }
    let hop_rows: [(&str, usize, f64); 8] = [
        ("gyro", 100, 10.0),
        ("gyro", 1000, 10.0),
        ("gyro", 100, 100.0),
        ("gyro", 1000, 100.0),
        ("encoder", 100, 0.0),
        ("encoder", 1000, 0.0),
        ("encoder, slide_ticks", 100, 0.0),
        ("encoder, slide_ticks", 1000, 0.0),
    ];
    let hop_reps = (reps / 4).max(50);
    let mut hop_table = Vec::new();
    for &(sensor, n, h) in &hop_rows {
        let hops = [1, n / 100, n / 20, n / 10, n / 4, n];
        let mut row = Vec::new();
        for &hop in &hops {
            seed += 1;
            row.push(warm_by_hop(sensor, n, h, hop.max(1), hop_reps, seed));
        }
        eprintln!("{sensor} N={n} h={h}: {row:.2?}");
        hop_table.push((sensor, n, h, row));
    }
    let secs = start.elapsed().as_secs_f64();

    let mut md = String::new();
    writeln!(md, "# Efficiency of the per-sensor ML estimators").unwrap();
    writeln!(md).unwrap();
    writeln!(
        md,
        "Seeded Monte Carlo, {reps} replicates per row (seeds 20250001.., xoshiro256++). Made by\n\n\
         ```\ncargo run -p ratefuse-core --release --example efficiency_table\n```\n\n\
         ({secs:.0} s on the build machine, one thread)."
    )
    .unwrap();
    writeln!(md).unwrap();
    writeln!(
        md,
        "- **ratio** = mean squared error of the rate over the replicates / Cramér-Rao bound \
         (`sigma^2 / (N J(h) M^2)` for the gyro, `lambda^2 / (I_mix sum (t - tbar)^2 K^2)` for the \
         encoder slope; the intercept and the scale are orthogonal to the slope once the times are \
         centred). With {reps} replicates a ratio carries a sampling error of about \
         {:.1} % (`sqrt(2/reps)`).\n\
         - **ML, scale free** fits the rate with the noise scale (`ln sigma`, `ln lambda`) from \
         the standard start (pilot: mean or midrange with a moment `sigma` for the gyro, least \
         squares for the encoder), nothing known about the scale; **ML, calibrated** is the same \
         fit told the true scale as its calibrated value (used only for collapsed or \
         non-identifiable windows and for the variance of windows below 30 samples); **ML, \
         calibrated ± 5 %** is the gyro's operating mode on a calibrated stand: each replicate's \
         calibrated `sigma` is drawn with a 5 % error (`sigma exp(0.05 z)`) and the fit is told \
         that error (`FitOptions::with_scale_prior(0.05)`), so the calibration enters as a prior \
         on `ln sigma` (the calibration record's likelihood to second order); **ML, known** fixes the scale; **classical** is the sample mean (gyro) or \
         the least-squares slope (encoder).\n\
         - **var. calib.** = mean reported variance / mean squared error (1 is honest).\n\
         - **iters / passes**: mean Newton iterations (accepted steps) and likelihood passes of the \
         free-scale fit from the standard start, then from a warm start (the previous estimate, \
         on the window advanced by 5 % of its length, at least one sample).\n\
         - **fallback**: fraction of free-scale windows where the joint fit collapsed or was not \
         identifiable (gyro: range below 2d, so that the joint ML does not exist; see \
         `location.rs`); **not conv.**: other windows where Newton stopped before its tolerance.",
        100.0 * (2.0 / reps as f64).sqrt()
    )
    .unwrap();
    writeln!(md).unwrap();
    writeln!(
        md,
        "| sensor | N | ML, scale free | ML, calibrated | ML, calibrated ± 5 % | ML, known | classical | var. calib. (free / calibrated / ± 5 %) | iters (std) | passes (std) | iters (warm) | passes (warm) | fallback | not conv. |"
    )
    .unwrap();
    writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|").unwrap();
    let opt =
        |x: Option<f64>, digits: usize| x.map_or("–".to_string(), |v| format!("{v:.digits$}"));
    for c in &cells {
        writeln!(
            md,
            "| {} | {} | {:.3} | {:.3} | {} | {:.3} | {:.3} | {:.2} / {:.2} / {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.3} | {:.3} |",
            c.label,
            c.n,
            c.free,
            c.calibrated,
            opt(c.prior, 3),
            c.known,
            c.classical,
            c.calib_free,
            c.calib_calibrated,
            opt(c.calib_prior, 2),
            c.iterations,
            c.evaluations,
            c.warm_iterations,
            c.warm_evaluations,
            c.fallback,
            c.not_converged
        )
        .unwrap();
    }
    writeln!(md).unwrap();
    writeln!(
        md,
        "## Warm start against the hop\n\n\
         Mean Newton iterations (passes in brackets) from the previous window's estimate on the \
         window advanced by the hop, {hop_reps} replicates per cell (gyro windows whose first \
         fit fell back are skipped). Newton's count is set by the distance of the start from \
         the new optimum in standard errors, which grows like the square root of the hop; \
         disjoint windows (hop = N) are no better than the pilot. The `slide_ticks` rows solve \
         the encoder's window from the previous solve's value, gradient and Hessian updated by \
         the samples that left and entered (`2 hop` sample terms, not counted as passes), so \
         the first Newton step costs no pass; a disjoint window renews the frame (so do windows \
         past half a window from the frame's, or whose updated solve is not usable) and is the \
         warm start above.\n"
    )
    .unwrap();
    writeln!(md, "| sensor | N | 1 sample | 1 % | 5 % | 10 % | 25 % | disjoint |").unwrap();
    writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|").unwrap();
    for (sensor, n, h, row) in &hop_table {
        let label = if *sensor == "gyro" { format!("gyro h = {h}") } else { (*sensor).to_string() };
        let entries: Vec<String> = row.iter().map(|(i, e)| format!("{i:.2} ({e:.2})")).collect();
        writeln!(md, "| {label} | {n} | {} |", entries.join(" | ")).unwrap();
    }
    let all_it = mean(&cells.iter().map(|c| c.iterations).collect::<Vec<_>>());
    let all_wit = mean(&cells.iter().map(|c| c.warm_iterations).collect::<Vec<_>>());
    writeln!(md).unwrap();
    writeln!(
        md,
        "Mean over all rows: {all_it:.2} iterations from the standard start, {all_wit:.2} from a warm start."
    )
    .unwrap();
    writeln!(md).unwrap();
    md.push_str(READING);
    print!("{md}");
    if let Some(dir) = std::path::Path::new(&out).parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(&out, md).unwrap();
    eprintln!("wrote {out}");
}
