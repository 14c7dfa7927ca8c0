//! One window of stand data through every estimator and method (the data flow of DESIGN.md).
//!
//! Per window: each sensor's own ML estimate (gyro; encoder mixture line; centripetal at the
//! pilot rate of the other two) and the classical ones (gyro sample mean; encoder least-squares
//! slope and two-point difference; centripetal `sqrt((mean - b)/R)`), then the methods:
//!
//! - `ml_fusion`: inverse-variance fusion of the ML estimates with each sensor's systematic
//!   budget (the centripetal one entering at the pilot rate of gyro + encoder);
//! - `ml_fusion_random`: the same weighted by the random variances alone (no budgets), to show
//!   what the budgets are worth;
//! - `switching`: the paper's method 1, the gyro's sample mean below a threshold and the
//!   encoder's two-point difference above it, the threshold where their classical error
//!   budgets cross for this window length;
//! - `mean`: the arithmetic mean of the three ML rates (the paper's method 2);
//! - `ivw_classical`: inverse-variance fusion of the classical estimates, with the same budgets;
//! - `kalman`: a constant-velocity Kalman filter over the window's encoder angles and gyro
//!   rates (Joseph form), its rate at the window's end.
//!
//! - `checked`: the ML fusion with a consistency check that survives one failed sensor
//!   ([`fuse_checked`]: hypotheses "all consistent" and "sensor k failed", weighted by their
//!   evidence; a failed sensor is set aside and flagged, an unresolvable disagreement widens the
//!   interval to cover both readings).
//!
//! Before any estimator, each stream is screened ([`Screen`]): samples out of time order are
//! dropped (an encoder sample whose time is not after the previous kept one's, since the
//! encoder's line needs increasing times; a gyro or centripetal sample whose time goes back),
//! non-finite samples are dropped, and so are gross outliers, samples farther from a local
//! robust reference (the running median of the series detrended by its Theil-Sen slope) than
//! the calibrated law and the local rate of change allow (uniform + Gaussian sensors:
//! `6 d + 15 sigma + 10 MAD + 8 speed`, where the law itself has no mass beyond `d + 8 sigma`;
//! encoder: the mixture's extent in place of `d` and `sigma`). On clean data nothing is dropped
//! and the results are those of the plain pipeline; what was dropped is counted in
//! [`WindowResult::screen`].
//!
//! The tangential accelerometer sees no constant rate; it enters only through rate increments
//! (see `experiment::runup`).

use std::f64::consts::TAU;
use std::ops::Range;

use nalgebra::Matrix2;
use ratefuse_core::baselines::{ls_slope, mean, sample_mean_rate, two_point_rate};
use ratefuse_core::centripetal::Centripetal;
use ratefuse_core::encoder::Encoder;
use ratefuse_core::estimate::FitOptions;
use ratefuse_core::fusion::{Candidate, Checked, Consistency, fuse_checked};
use ratefuse_core::gyro::Gyro;
use ratefuse_core::policy::{Candidates, Fusion, Offer, Offers, Policy, window_duration};
use ratefuse_core::stream::StreamConfig;
use ratefuse_core::tangential::Tangential;
use ratefuse_core::{Error as CoreError, KalmanCv, PerSensor};

use crate::calibration::Calibration;
use crate::recording::Recording;
use crate::replay::{Estimators, estimators};

/// Process noise of the Kalman baseline: white angular acceleration PSD, rad^2/s^3. A
/// constant-rate table has none; this allows 1e-4 rad/s of drift over a second.
pub const KALMAN_Q: f64 = 1e-8;

/// A rate with its variance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateVar {
    /// Rate, rad/s.
    pub rate: f64,
    /// Variance, (rad/s)^2.
    pub variance: f64,
}

/// Everything one window gives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindowResult {
    /// Gyro ML.
    pub gyro_ml: Option<RateVar>,
    /// Gyro sample mean.
    pub gyro_mean: Option<RateVar>,
    /// Encoder ML line.
    pub encoder_ml: Option<RateVar>,
    /// Encoder least-squares slope.
    pub encoder_ls: Option<RateVar>,
    /// Encoder two-point difference.
    pub encoder_2pt: Option<RateVar>,
    /// Centripetal ML (at the pilot rate).
    pub centripetal_ml: Option<RateVar>,
    /// Centripetal from the sample mean.
    pub centripetal_mean: Option<RateVar>,
    /// ML fusion with systematic budgets.
    pub ml_fusion: Option<RateVar>,
    /// Its weights (the tangential one always 0: it enters no window).
    pub ml_weights: PerSensor<f64>,
    /// ML fusion weighted by random variances alone.
    pub ml_fusion_random: Option<RateVar>,
    /// Speed-range switching.
    pub switching: Option<RateVar>,
    /// Arithmetic mean of the ML rates.
    pub mean: Option<RateVar>,
    /// Inverse-variance fusion of classical estimates.
    pub ivw_classical: Option<RateVar>,
    /// Constant-velocity Kalman filter.
    pub kalman: Option<RateVar>,
    /// ML fusion with the consistency check (one failed sensor set aside or flagged).
    pub checked: Option<RateVar>,
    /// What the check concluded, per sensor in the order gyro, encoder, centripetal,
    /// tangential (its slots 0: the tangential sensor enters no window).
    pub check: Option<Checked<f64, 4>>,
    /// What screening dropped.
    pub screen: Screen,
    /// Each sensor's ML rate with the variance it states alone: its random variance plus its
    /// own systematic budget at its own rate ([`Candidate::stated_variance`]); the centripetal
    /// one whether or not it passed the fusion's gate. The tangential slot is `None`.
    pub ml_stated: PerSensor<Option<RateVar>>,
    /// The same for the classical estimators (gyro sample mean, encoder least-squares slope,
    /// centripetal rate from the sample mean).
    pub classical_stated: PerSensor<Option<RateVar>>,
}

/// Samples dropped from each stream before estimation (the tangential stream is not screened:
/// its counts are 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Screen {
    /// Samples out of time order, or with a non-finite time: for the encoder, a time that is
    /// not after the previous kept sample's (a duplicated timestamp: the first is kept, since
    /// the encoder's line needs increasing times); for the gyro and the centripetal sensor, a
    /// time before it (equal times are kept: their estimators do not use the times, and the
    /// Kalman baseline takes a step of 0). A recording read from CSV or built in Python has no
    /// decreasing times, but may repeat one.
    pub bad_time: PerSensor<usize>,
    /// Non-finite samples (NaN, +-inf).
    pub non_finite: PerSensor<usize>,
    /// Gross outliers (beyond what the calibrated law allows).
    pub outliers: PerSensor<usize>,
    /// Repeats of a stuck output (a run of equal readings the calibrated law cannot give).
    pub stuck: PerSensor<usize>,
}

impl Screen {
    /// Whether anything was dropped.
    pub fn any(&self) -> bool {
        self.dropped() > 0
    }

    /// Every sample dropped, all streams and reasons together (the `dropped_samples` column
    /// of `ratefuse estimate` and of Python's `ratefuse.estimate`).
    pub fn dropped(&self) -> usize {
        [self.bad_time, self.non_finite, self.outliers, self.stuck]
            .iter()
            .flat_map(|p| p.into_array())
            .sum()
    }
}

/// The samples of `s` at `keep`, in that order.
fn subset<T: Copy>(
    s: &crate::recording::Samples<T>,
    keep: &[usize],
) -> Option<crate::recording::Samples<T>> {
    crate::recording::Samples::from_parts(take(s.times(), keep), take(s.values(), keep))
}

/// Indices of the samples in time order: a finite time, after (`strict`) or not before the
/// previous kept sample's; of a run of equal (`strict`) or decreasing times the first is kept.
fn in_time_order(t: &[f64], strict: bool) -> Vec<usize> {
    let mut keep = Vec::with_capacity(t.len());
    let mut last = f64::NEG_INFINITY;
    for (i, &x) in t.iter().enumerate() {
        if x.is_finite() && (x > last || (!strict && x == last)) {
            keep.push(i);
            last = x;
        }
    }
    keep
}

/// `v[i]` for each `i` of `keep`.
fn take<T: Copy>(v: &[T], keep: &[usize]) -> Vec<T> {
    keep.iter().map(|&i| v[i]).collect()
}

/// Median of `v` (reordered); NaN when empty.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_unstable_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// Median of `v[lo..=hi]` (clipped to `v`), using `buf` as scratch.
fn window_median(v: &[f64], lo: usize, hi: usize, buf: &mut Vec<f64>) -> f64 {
    buf.clear();
    buf.extend_from_slice(&v[lo.min(v.len())..(hi + 1).min(v.len())]);
    median(buf)
}

/// Lower quartile of `v[lo..=hi]` (clipped to `v`), using `buf` as scratch; NaN when empty.
fn window_lower_quartile(v: &[f64], lo: usize, hi: usize, buf: &mut Vec<f64>) -> f64 {
    buf.clear();
    buf.extend_from_slice(&v[lo.min(v.len())..(hi + 1).min(v.len())]);
    buf.sort_unstable_by(f64::total_cmp);
    buf.get(buf.len() / 4).copied().unwrap_or(f64::NAN)
}

/// Which samples of a series `v` at abscissae `x` are gross outliers: farther from a local
/// robust reference than `base + 10 MAD + 8 speed` (see [`screen_ug`]). The series is first
/// detrended by its Theil-Sen slope (medians of the slopes of the pairs `i, i + n/2`), then
/// compared with its running median over 9 samples; `speed` is the running lower quartile of the
/// absolute first differences of the detrended series (8 around the sample), so that a change
/// of rate within the window (a ramp, a kink at its start: every difference is large) raises
/// the gate where it happens, while a spike (two large differences), or up to three spikes
/// among 9 samples, moves neither.
fn outlier_mask(x: &[f64], v: &[f64], base: f64) -> Vec<bool> {
    let n = v.len();
    if n < 5 {
        return vec![false; n];
    }
    let h = n / 2;
    let mut slopes: Vec<f64> = (0..n - h)
        .map(|i| (v[i + h] - v[i]) / (x[i + h] - x[i]))
        .filter(|s| s.is_finite())
        .collect();
    let b = median(&mut slopes);
    let b = if b.is_finite() { b } else { 0.0 };
    let r: Vec<f64> = (0..n).map(|i| v[i] - b * (x[i] - x[0])).collect();
    let diffs: Vec<f64> = r.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let mut buf = Vec::with_capacity(9);
    let dev: Vec<f64> =
        (0..n).map(|i| r[i] - window_median(&r, i.saturating_sub(4), i + 4, &mut buf)).collect();
    let mut abs_dev: Vec<f64> = dev.iter().map(|d| d.abs()).collect();
    let mad = median(&mut abs_dev);
    (0..n)
        .map(|i| {
            let speed = window_lower_quartile(&diffs, i.saturating_sub(4), i + 3, &mut buf);
            let gate = base + 10.0 * mad + 8.0 * speed;
            !(dev[i].abs() <= gate)
        })
        .collect()
}

/// Indices of the samples of a uniform(+-d) + Gaussian(sigma) stream to keep: finite, and not
/// a gross outlier, a reading farther from a local robust reference (the running median of 9
/// of the detrended series) than `6 d + 15 sigma + 10 MAD + 8 speed`: the law has no mass
/// beyond `d + 8 sigma` of its centre (probability below 1e-15), the MAD of clean data is at
/// most about `d + sigma`, and `speed`, the local rate of change of the detrended series,
/// keeps the samples of a ramp or a kink where the rate changes within the window.
///
/// A stuck output is screened too: a run of `L` equal consecutive readings, when the
/// calibrated law makes one impossible. A reading repeats its predecessor with probability at
/// most `p = erf(d / (sigma sqrt 2))` (the most a Gaussian of `sigma` puts on one output cell of
/// width `2d`), so a run of `L` anywhere in `N` samples has probability at most
/// `N p^(L - 1)`; below 1e-9 the run's repeats (all but its first reading) are dropped. For the
/// default gyro (`d / sigma = 3`, `p = 0.997`) no run inside 1000 samples is improbable, and a
/// stuck gyro is left to the consistency check; for the centripetal sensor (`p = 0.20`) a run
/// of 17 is.
fn screen_ug(y: &[f64], d: f64, sigma: f64) -> (Vec<usize>, usize, usize, usize) {
    let finite: Vec<usize> = (0..y.len()).filter(|&i| y[i].is_finite()).collect();
    let non_finite = y.len() - finite.len();
    let vals: Vec<f64> = finite.iter().map(|&i| y[i]).collect();
    let idx: Vec<f64> = finite.iter().map(|&i| i as f64).collect();
    let out = outlier_mask(&idx, &vals, 6.0 * d + 15.0 * sigma);
    let keep: Vec<usize> = finite.iter().zip(&out).filter(|&(_, &o)| !o).map(|(&i, _)| i).collect();
    let outliers = y.len() - non_finite - keep.len();
    // the longest run of equal readings among those kept
    let p = ratefuse_core::Real::erf(d / (sigma * core::f64::consts::SQRT_2));
    let (mut best, mut best_end, mut run) = (1_usize, 0_usize, 1_usize);
    for j in 1..keep.len() {
        run = if y[keep[j]] == y[keep[j - 1]] { run + 1 } else { 1 };
        if run > best {
            best = run;
            best_end = j;
        }
    }
    let ln_prob = (keep.len().max(1) as f64).ln() + (best - 1) as f64 * p.ln();
    if best > 2 && ln_prob < (1e-9_f64).ln() {
        let first = best_end + 1 - best;
        let kept: Vec<usize> = keep
            .iter()
            .enumerate()
            .filter(|&(j, _)| j <= first || j > best_end)
            .map(|(_, &i)| i)
            .collect();
        let stuck = keep.len() - kept.len();
        return (kept, non_finite, outliers, stuck);
    }
    (keep, non_finite, outliers, 0)
}

/// Indices of the encoder samples to keep: not a gross outlier ([`outlier_mask`] on the counts
/// against time, with `10 (mixture extent) + 1` counts as the base of the gate). Timestamps must
/// be finite and increasing (the time-order screen runs first).
fn screen_encoder(t: &[f64], c: &[i64], extent: f64) -> (Vec<usize>, usize) {
    let n = t.len();
    let Some(&c0) = c.first() else { return (Vec::new(), 0) };
    let y: Vec<f64> = c.iter().map(|&x| (x - c0) as f64).collect();
    let out = outlier_mask(t, &y, 10.0 * extent + 1.0);
    let keep: Vec<usize> = (0..n).filter(|&i| !out[i]).collect();
    let dropped = n - keep.len();
    (keep, dropped)
}

fn rv(rate: f64, variance: f64) -> Option<RateVar> {
    (rate.is_finite() && variance.is_finite() && variance > 0.0)
        .then_some(RateVar { rate, variance })
}

fn fused(f: Result<Fusion<f64>, CoreError>) -> Option<(RateVar, PerSensor<f64>)> {
    f.ok().and_then(|f| rv(f.rate, f.variance).map(|r| (r, f.weights)))
}

fn offer(r: Option<RateVar>) -> Option<Offer<f64>> {
    r.map(|r| Offer::new(r.rate, r.variance))
}

/// The consecutive windows of `window` seconds of a recording that
/// [`Pipeline::run_windows`] estimates over: `(start, end, samples)` of each, `samples` the
/// index ranges of the encoder's, the gyro's, the centripetal's and the tangential's samples
/// in it. The first window starts at the first sample (gyro, encoder or centripetal); the
/// last is the last full one (its last sample, one gyro sample period before its end, in the
/// recording). None for a recording without those samples or a window that is not positive
/// and finite. Lazy: a window's ranges are found (by bisection) when it is reached.
///
/// Window `i` is [first + i window, first + (i + 1) window): its edges are computed from `i`,
/// not summed window by window, and a sample within `tie` below an edge is taken as on it. A
/// sample logged on an edge (every 100th of a 1 kHz log in 0.1 s windows) then opens the next
/// window whatever the rounding of its time and of the edge, so every window of a regular log
/// holds the same number of samples at any time origin (an epoch's 1.8e9 s, or 0) and from
/// any time unit. `tie` (1e-9 of a window plus 4 ulp of the largest time) is far below any
/// sample period the times can resolve.
pub fn window_ranges(
    rec: &Recording,
    window: f64,
) -> impl Iterator<Item = (f64, f64, [Range<usize>; 4])> + '_ {
    let span = span(rec).filter(|_| window.is_finite() && window > 0.0);
    let (first, last) = span.unwrap_or((0.0, f64::NEG_INFINITY));
    let period =
        rec.gyro.times().windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min).min(window);
    let slack = if period.is_finite() { period } else { 0.0 };
    let tie = 1e-9 * window + 4.0 * f64::EPSILON * first.abs().max(last.abs());
    // the samples of `times` (non-decreasing) from the edge `t0` to the edge `t1`
    let range = move |times: &[f64], t0: f64, t1: f64| {
        let from = |edge: f64| times.partition_point(|&t| t < edge - tie);
        let lo = from(t0);
        lo..from(t1).max(lo)
    };
    (0_u64..)
        .map(move |i| (first + i as f64 * window, first + (i + 1) as f64 * window))
        .take_while(move |&(_, t1)| span.is_some() && t1 <= last + slack * 1.000001 + tie)
        .map(move |(t0, t1)| {
            let samples = [
                range(rec.encoder.times(), t0, t1),
                range(rec.gyro.times(), t0, t1),
                range(rec.centripetal.times(), t0, t1),
                range(rec.tangential.times(), t0, t1),
            ];
            (t0, t1, samples)
        })
}

/// Most windows one estimate over a recording makes (a guard against a window far shorter
/// than the recording's sample period).
pub const MAX_WINDOWS: f64 = 1e7;

/// Whether [`Pipeline::run_windows`] may cut `rec` into windows of `window` seconds, the rule
/// of `ratefuse estimate` and Python's `ratefuse.estimate`: `Err` with the reason, to follow
/// the recording's name, for a window that is not positive and finite, a recording without
/// gyro, encoder or centripetal samples, or more than [`MAX_WINDOWS`] windows (`"spans 0.299 s:
/// windows of 1e-9 s would cut it into 2.990e8, more than 1e7"`). `Ok(Some(note))` when the
/// recording is shorter than one full window: not an error (the table is empty), but the note
/// says why (`"the recording spans 0.299000 s, shorter than one window of 10 s (...)"`).
///
/// # Errors
/// As above.
pub fn check_window(rec: &Recording, window: f64) -> Result<Option<String>, String> {
    if !(window.is_finite() && window > 0.0) {
        return Err(format!("cannot be cut into windows of {window} s"));
    }
    let (first, last) = span(rec).ok_or("has no gyro, encoder or centripetal samples")?;
    let n = (last - first) / window;
    if !(n <= MAX_WINDOWS) {
        return Err(format!(
            "spans {:.3} s: windows of {window:e} s would cut it into {n:.3e}, more than \
             {MAX_WINDOWS:.0e}",
            last - first
        ));
    }
    Ok(window_ranges(rec, window).next().is_none().then(|| {
        format!(
            "the recording spans {:.6} s, shorter than one window of {window} s (a window is \
             full when its last sample, one gyro sample period before its end, is in the \
             recording)",
            last - first
        )
    }))
}

/// The first and the last time of the gyro, encoder and centripetal samples.
fn span(rec: &Recording) -> Option<(f64, f64)> {
    let streams = [rec.gyro.times(), rec.encoder.times(), rec.centripetal.times()];
    let first = streams.iter().filter_map(|t| t.first().copied()).fold(f64::INFINITY, f64::min);
    let last = streams.iter().filter_map(|t| t.last().copied()).fold(f64::NEG_INFINITY, f64::max);
    first.is_finite().then_some((first, last))
}

/// Whether `rec` has anything for [`Pipeline::run_windows`] to estimate from: `Err` with the
/// reason, to follow the recording's name (`"has no samples"`: a header and no rows; `"has no
/// gyro, encoder or centripetal samples"`: only the tangential stream, which enters no
/// window's estimate).
///
/// # Errors
/// As above.
pub fn check_samples(rec: &Recording) -> Result<(), &'static str> {
    if !(rec.gyro.is_empty() && rec.encoder.is_empty() && rec.centripetal.is_empty()) {
        Ok(())
    } else if rec.tangential.is_empty() {
        Err("has no samples")
    } else {
        Err("has no gyro, encoder or centripetal samples")
    }
}

/// The largest relative difference of two radii taken as the same stand's, 1 %: a radius
/// written to fewer digits in a log's column map than in its calibration (0.25 for 0.2512)
/// passes, a unit slip (mm for m) or another arm does not. (The centripetal rate goes as the
/// square root of the radius: a radius 1 % off is its rate 0.5 % off.)
pub const RADIUS_RTOL: f64 = 0.01;

/// Whether `rec` is a recording of a stand whose encoder has `counts_per_revolution` counts per
/// revolution and whose accelerometers sit at `radius` m: the encoder's rate is its counts
/// times `2 pi / counts_per_revolution`, the accelerometers' scales with the radius, so a
/// recording of another stand (a log whose column map says another resolution or radius than
/// the calibration or stand profile it is estimated with) would be read at the wrong scale,
/// silently: the encoder's rate off by the ratio of the resolutions, and fused against a gyro
/// that disagrees. `what` names the other side in the message.
///
/// # Errors
/// A message naming both values and what to do.
pub fn check_geometry(
    rec: &Recording,
    counts_per_revolution: u64,
    radius: f64,
    what: &str,
) -> Result<(), String> {
    if rec.counts_per_revolution != counts_per_revolution {
        return Err(format!(
            "has an encoder of {} counts per revolution and {what} {counts_per_revolution}: its \
             encoder's rate would be off by their ratio; estimate it with a calibration of this \
             stand (`ratefuse calibrate`) or a stand profile whose encoder has {} counts per \
             revolution (`encoder.lines` x `encoder.interpolation`)",
            rec.counts_per_revolution, rec.counts_per_revolution
        ));
    }
    if !((rec.radius - radius).abs() <= RADIUS_RTOL * radius) {
        return Err(format!(
            "has its accelerometers at a radius of {} m and {what} {radius} m: their rates \
             would be off by the ratio; estimate it with a calibration or stand profile of \
             this stand",
            rec.radius
        ));
    }
    Ok(())
}

/// A warning for a recording whose encoder angle was logged on a grid coarser than a count
/// (the reader's [`LOG_GRID_KEY`](crate::wide::LOG_GRID_KEY)): to fewer decimals than a count
/// needs, or in single precision (float32, [`LOG_SINGLE_KEY`](crate::wide::LOG_SINGLE_KEY):
/// one unit in the last place of the log's largest angle, on which its smaller angles, on
/// finer grids, are taken). `None` otherwise.
///
/// The angle is rounded to the recording's counts, but its values keep the log's coarser
/// grid. Where the log's steps are a whole number a revolution (deg, rev) the encoder is
/// estimated on them ([`on_log_grid`]) and the warning says so; otherwise (rad) the count law,
/// whose cells are one count, sees steps of several counts and its intervals are not right
/// (measured on 4 decimals of a radian, 16.7 counts: too wide; on 3 decimals of a degree read
/// as counts, before [`on_log_grid`], the fused interval covered 0.37-0.76, README "Wide
/// logs"). Not an error: the log says what it holds.
pub fn log_grid_warning(rec: &Recording) -> Option<String> {
    let grid: f64 = rec.metadata.get(crate::wide::LOG_GRID_KEY)?.parse().ok()?;
    if !(grid > 1.0 && grid.is_finite()) {
        return None;
    }
    let what = match rec.metadata.get(crate::wide::LOG_STEPS_KEY) {
        Some(steps) => format!(
            "the encoder is estimated on the log's own {steps} steps a revolution, a coarser \
             grid than its counts (its rate less precise than the counts would give)"
        ),
        None => "its steps are no whole number a revolution, and the encoder's count law, \
                 whose cells are a count, does not describe them: its intervals are not \
                 right"
            .to_owned(),
    };
    let cpr = rec.counts_per_revolution;
    if let Some(step) = rec.metadata.get(crate::wide::LOG_SINGLE_KEY) {
        // a float32 angle: its grid is its largest number's last bit (its smaller numbers,
        // on finer grids, are taken on it)
        return Some(format!(
            "the encoder's angle is logged in single precision (float32), at its largest on a \
             grid of {step} of its unit, {grid:.3} counts of its {cpr} per revolution: {what}. \
             Log counts, or the angle in double precision (float64)"
        ));
    }
    let decimals: u32 = rec.metadata.get(crate::wide::LOG_DECIMALS_KEY)?.parse().ok()?;
    // decimals that bring the grid to a count or finer
    let needed = decimals + grid.log10().ceil().max(1.0) as u32;
    Some(format!(
        "the encoder's angle is logged to {decimals} decimals, a grid of {grid:.3} counts of \
         its {cpr} per revolution: {what}. Log counts, or the angle to {needed} or more decimals"
    ))
}

/// The recording and calibration to estimate `rec` with, where it was logged to fewer decimals
/// than its sensors resolve: the gyro as a rate or the accelerometers as accelerations (see
/// `ug_on_log_grid` below), or the encoder
/// as an angle to fewer decimals than a count, where the log's steps are a whole number a
/// revolution (the
/// reader's [`LOG_STEPS_KEY`](crate::wide::LOG_STEPS_KEY): an angle in deg or rev, to a few
/// decimals or in single precision): the
/// encoder's counts taken back to the log's steps (each count is its step rounded to a
/// count, so the nearest step is exact) and the calibration on them
/// ([`Calibration::on_log_grid`]), so that the count law's cells are the log's. `None` where
/// the log is as fine as its counts, or its grid is not whole (rad: estimated as it is, with
/// [`log_grid_warning`]).
///
/// # Errors
/// A message for a malformed key, or [`check_stand`]'s for a recording of another stand.
pub fn on_log_grid(
    rec: &Recording,
    cal: &Calibration,
) -> Result<Option<(Recording, Calibration)>, String> {
    let mut out = encoder_on_log_grid(rec, cal)?;
    for sensor in [UgChannel::Gyro, UgChannel::Centripetal, UgChannel::Tangential] {
        let (base, base_cal) = out.as_ref().map_or((rec, cal), |(r, c)| (r, c));
        if let Some(next) = ug_on_log_grid(base, base_cal, sensor)? {
            out = Some(next);
        }
    }
    Ok(out)
}

/// The encoder's part of [`on_log_grid`].
fn encoder_on_log_grid(
    rec: &Recording,
    cal: &Calibration,
) -> Result<Option<(Recording, Calibration)>, String> {
    let Some(text) = rec.metadata.get(crate::wide::LOG_STEPS_KEY) else {
        return Ok(None);
    };
    let key = crate::wide::LOG_STEPS_KEY;
    let steps: u64 = text.parse().map_err(|_| format!("{key} = {text:?}: not a whole number"))?;
    check_stand(rec, cal)?;
    let cpr = rec.counts_per_revolution;
    if steps == 0 || steps >= cpr {
        return Err(format!("{key} = {steps}: must be between 1 and the {cpr} counts"));
    }
    // the nearest step of each count, in integers: round(c steps / cpr)
    let (s, n) = (i128::from(steps), i128::from(cpr));
    let mut encoder = crate::recording::Samples::with_capacity(rec.encoder.len());
    for (t, c) in rec.encoder.iter() {
        let k = (2 * i128::from(c) * s + n).div_euclid(2 * n);
        let k = i64::try_from(k).map_err(|_| format!("the count {c} on the log's grid"))?;
        encoder.push(t, k);
    }
    let mut out = rec.clone();
    out.encoder = encoder;
    out.counts_per_revolution = steps;
    Ok(Some((out, cal.on_log_grid(steps))))
}

/// The step of the decimals a gyro was logged with, from its values (rad/s): the coarsest of
/// one unit of the `d`-th decimal (`d` up to 9) of rad/s, deg/s or deg/h on which every value
/// lies (`wide::float_decimals`: to 1e-6 of a step and the rounding); `None` for values with more
/// digits (a float written in full) or a single value throughout. The same from a text
/// log and from the arrays of its numbers.
pub fn gyro_log_step(values: &[f64]) -> Option<f64> {
    let units = [1.0, core::f64::consts::PI / 180.0, core::f64::consts::PI / 648_000.0];
    log_step(values, &units)
}

/// As [`gyro_log_step`], for an accelerometer's values (m/s^2) logged in m/s^2, g or mg, with
/// the standard gravity (`wide::STANDARD_GRAVITY`) or the recording's own (`gravity_m_s2` in
/// its metadata, where its map set one).
pub fn accel_log_step(values: &[f64], gravity: Option<f64>) -> Option<f64> {
    let mut units = vec![1.0];
    for g in [Some(crate::wide::STANDARD_GRAVITY), gravity].into_iter().flatten() {
        units.extend([g, g / 1e3]);
    }
    log_step(values, &units)
}

/// The coarsest of one unit of the last decimal, over `units`, on which every value lies.
fn log_step(values: &[f64], units: &[f64]) -> Option<f64> {
    // a constant says nothing of its grid
    let first = *values.first()?;
    if values.iter().all(|&v| v == first) {
        return None;
    }
    // in each unit, the most decimals any value needs (the reader's rule for a number,
    // `wide::float_decimals`); the coarsest of the units' steps
    units
        .iter()
        .filter_map(|&unit| {
            let most = values.iter().try_fold(0, |most, &v| {
                crate::wide::float_decimals(v / unit).map(|d| most.max(d))
            })?;
            Some(unit * 10f64.powi(-(most as i32)))
        })
        .reduce(f64::max)
}

/// A uniform + Gaussian sensor's part of [`on_log_grid`]: a gyro logged as a rate, or an
/// accelerometer as an acceleration, to a few decimals ([`gyro_log_step`],
/// [`accel_log_step`]: `s` one unit of the last decimal) against its output step `q` (twice
/// the calibration's half-width). Finer than the step (`s < q`), each value of a log of the
/// gyro's codes `k q` (their grid anchored at 0) is within `s / 2 < q / 2` of its code, so the
/// code is the nearest one and the values are set back on it, provided every value is that
/// near a code (a gyro whose codes sit elsewhere, or logged less its bias, is left as it is):
/// the uniform + Gaussian law then sees its own codes (read as logged, 3 decimals of a deg/s,
/// a seventh of the default gyro's step, left each code off by up to 0.07 of a step, fixed
/// per code: the gyro's interval covered 0.855-0.865 at 1 and 100 deg/s). Coarser (`s > q`),
/// the log's step is the gyro's: its half-width `s / 2`, and the code's own rounding
/// (`q^2 / 12`) added to the noise's variance (2 decimals at 1e-3 deg/s: 0.40 as logged).
/// Equal to it (a gyro logged in its codes), nothing. `None` where nothing changes.
fn ug_on_log_grid(
    rec: &Recording,
    cal: &Calibration,
    sensor: UgChannel,
) -> Result<Option<(Recording, Calibration)>, String> {
    let (samples, law) = match sensor {
        UgChannel::Gyro => (&rec.gyro, &cal.gyro),
        UgChannel::Centripetal => (&rec.centripetal, &cal.centripetal),
        UgChannel::Tangential => (&rec.tangential, &cal.tangential),
    };
    let step = match sensor {
        UgChannel::Gyro => gyro_log_step(samples.values()),
        UgChannel::Centripetal | UgChannel::Tangential => {
            let gravity = rec.metadata.get(crate::wide::GRAVITY_KEY).and_then(|g| g.parse().ok());
            accel_log_step(samples.values(), gravity)
        }
    };
    let Some(step) = step else {
        return Ok(None);
    };
    let q = 2.0 * law.half_width;
    if !(q > 0.0 && q.is_finite()) || (step / q - 1.0).abs() <= 1e-6 {
        return Ok(None);
    }
    let mut out = rec.clone();
    let mut cal = cal.clone();
    if step < q {
        let code = |v: f64| (v / q).round() * q;
        let half = 0.5 * step * (1.0 + 1e-6);
        let on_codes = samples
            .values()
            .iter()
            .all(|&v| (v - code(v)).abs() <= half + 4.0 * f64::EPSILON * v.abs());
        if !on_codes {
            return Ok(None);
        }
        let values: Vec<f64> = samples.values().iter().map(|&v| code(v)).collect();
        if values == samples.values() {
            return Ok(None);
        }
        let snapped = crate::recording::Samples::from_parts(samples.times().to_vec(), values)
            .ok_or("a sensor's times and values differ in length")?;
        match sensor {
            UgChannel::Gyro => out.gyro = snapped,
            UgChannel::Centripetal => out.centripetal = snapped,
            UgChannel::Tangential => out.tangential = snapped,
        }
    } else {
        let law = match sensor {
            UgChannel::Gyro => &mut cal.gyro,
            UgChannel::Centripetal => &mut cal.centripetal,
            UgChannel::Tangential => &mut cal.tangential,
        };
        law.sigma = law.sigma.hypot(q / 12f64.sqrt());
        law.half_width = 0.5 * step;
    }
    Ok(Some((out, cal)))
}

/// The uniform + Gaussian sensors of [`on_log_grid`].
#[derive(Clone, Copy, Debug)]
enum UgChannel {
    Gyro,
    Centripetal,
    Tangential,
}

/// [`check_geometry`] against the stand of `cal`.
///
/// # Errors
/// As [`check_geometry`].
pub fn check_stand(rec: &Recording, cal: &Calibration) -> Result<(), String> {
    let what = format!("the calibration (stand {:?})", cal.stand);
    check_geometry(rec, cal.encoder.counts_per_revolution, cal.radius, &what)
}

/// The estimators of a calibrated stand, built once and run on many windows.
#[derive(Clone, Debug)]
pub struct Pipeline {
    cal: Calibration,
    gyro: Gyro<f64>,
    encoder: Encoder<f64, 5>,
    centripetal: Centripetal<f64>,
    tangential: Tangential<f64>,
    encoder_angle_var: f64,
    gyro_var: f64,
    /// The fusion policy with the calibration's budgets, and without them.
    policy: Policy<f64>,
    random_only: Policy<f64>,
    /// Extent of the encoder's calibrated error law, counts: `max |mean| + 8 max sd` of the
    /// mixture (for screening).
    encoder_mixture_extent: f64,
    consistency: Consistency<f64>,
}

impl Pipeline {
    /// Builds the estimators from a calibration.
    ///
    /// # Errors
    /// The core's error for invalid calibrated parameters.
    pub fn new(cal: &Calibration) -> Result<Self, CoreError> {
        Self::with_options(cal, FitOptions::new())
    }

    /// [`new`](Self::new) with these fit options for every estimator.
    ///
    /// # Errors
    /// The core's error for invalid calibrated parameters.
    pub fn with_options(cal: &Calibration, opts: FitOptions<f64>) -> Result<Self, CoreError> {
        let g = &cal.gyro;
        let Estimators { gyro, encoder, centripetal, tangential } = estimators(cal, opts)?;
        let mixture = cal.encoder_mixture()?;
        let k = cal.counts_per_rad();
        // the classical estimators' angle variance: under the count law the mixture is the
        // continuous error alone, and the rounding adds its 1/12
        let rounding = if cal.encoder.counting { 1.0 / 12.0 } else { 0.0 };
        let encoder_angle_var = (mixture.variance() + rounding) / (k * k);
        let gyro_var = (g.sigma * g.sigma + g.half_width * g.half_width / 3.0)
            / (g.scale_factor * g.scale_factor);
        let encoder_mixture_extent = mixture
            .means()
            .iter()
            .zip(mixture.sigmas())
            .map(|(m, s)| m.abs() + 8.0 * s)
            .fold(0.0, f64::max);
        Ok(Self {
            cal: cal.clone(),
            gyro,
            encoder,
            centripetal,
            tangential,
            encoder_angle_var,
            gyro_var,
            policy: Policy::new(cal.budgets()?),
            random_only: Policy::random_only(),
            encoder_mixture_extent,
            consistency: Consistency::new(),
        })
    }

    /// The calibration.
    pub fn calibration(&self) -> &Calibration {
        &self.cal
    }

    /// This pipeline with the encoder's harmonics `harmonics` compensated
    /// ([`Calibration::compensate`]): the encoder subtracts them, the budgets keep their
    /// standard errors. Cheaper than [`new`](Self::new) (the mixture's information is kept).
    ///
    /// # Errors
    /// The core's error for harmonics or budgets it refuses.
    pub fn compensated(
        &self,
        harmonics: &[crate::harmonic_cal::HarmonicCal],
    ) -> Result<Self, CoreError> {
        let mut p = self.clone();
        p.cal.compensate(harmonics);
        p.encoder = p.encoder.with_compensation(p.cal.compensation()?);
        p.policy = Policy::new(p.cal.budgets()?);
        Ok(p)
    }

    /// The budgets the fusion weights with.
    pub fn budgets(&self) -> &ratefuse_core::Budgets<f64> {
        &self.policy.budgets
    }

    /// A count relative to `c0`, in radians, less the encoder's compensated periodic errors:
    /// the angle the classical estimators (least squares, two-point, Kalman) take, so that they
    /// use the calibration as the ML estimator does.
    fn angle(&self, c: i64, c0: i64, k: f64) -> f64 {
        ((c - c0) as f64 - self.encoder.compensation().counts_at(c)) / k
    }

    /// The streaming fusion's configuration with this pipeline's estimators and policy: what
    /// a stand's MCU runs tick by tick ([`StreamingFusion`](ratefuse_core::StreamingFusion)),
    /// for encoder timestamps in ticks of `encoder_tick_period` seconds and tangential samples
    /// `tangential_period` seconds apart.
    pub fn stream_config(
        &self,
        encoder_tick_period: f64,
        tangential_period: f64,
    ) -> StreamConfig<f64, 5> {
        StreamConfig::new(
            self.gyro,
            self.encoder,
            encoder_tick_period,
            self.centripetal,
            self.tangential,
            tangential_period,
        )
        .with_budgets(self.policy.budgets)
    }

    /// The tangential accelerometer's estimator (its blocks' angular acceleration).
    pub fn tangential(&self) -> &Tangential<f64> {
        &self.tangential
    }

    /// The Cramér-Rao bound (random errors) of each sensor's rate for this window at `rate`:
    /// (gyro, encoder, centripetal), rad^2/s^2.
    pub fn crlb(&self, rec: &Recording, rate: f64) -> [f64; 3] {
        let g = self.gyro.crlb(self.cal.gyro.sigma, rec.gyro.len());
        let e = self.encoder.crlb(1.0, rec.encoder.times());
        let c = &self.cal.centripetal;
        let loc = self.centripetal.location().expected_variance(c.sigma, rec.centripetal.len());
        let d = 2.0 * rate * self.cal.radius * c.scale_factor;
        [g, e, loc / (d * d)]
    }

    /// The switching threshold for windows of `window_s`: the rate above which the encoder's
    /// two-point difference has the smaller classical error budget than the gyro's mean.
    pub fn switch_threshold(&self, window_s: f64, gyro_n: usize) -> f64 {
        let enc = 2.0 * self.encoder_angle_var / (window_s * window_s);
        let sys = self.policy.budgets.gyro;
        let rand = self.gyro_var / gyro_n.max(1) as f64;
        // gyro: rand + bias^2 + (scale omega)^2 = enc  =>  omega
        let rest = enc - rand - sys.bias * sys.bias;
        if rest <= 0.0 {
            0.0
        } else if sys.scale > 0.0 {
            rest.sqrt() / sys.scale
        } else {
            f64::INFINITY
        }
    }

    /// Screens the window's streams (see the module doc): `None` when nothing is dropped,
    /// else the cleaned copy.
    fn screen(&self, rec: &Recording, screen: &mut Screen) -> Option<Recording> {
        let cal = &self.cal;
        // the time order first: the other screens see the samples in order, and the indices
        // they keep are mapped back through it
        let back = |order: &[usize], keep: Vec<usize>| take(order, &keep);
        let g_order = in_time_order(rec.gyro.times(), false);
        let (g_keep, g_nf, g_out, g_stuck) =
            screen_ug(&take(rec.gyro.values(), &g_order), cal.gyro.half_width, cal.gyro.sigma);
        let g_keep = back(&g_order, g_keep);
        let c = &cal.centripetal;
        let c_order = in_time_order(rec.centripetal.times(), false);
        let (c_keep, c_nf, c_out, c_stuck) =
            screen_ug(&take(rec.centripetal.values(), &c_order), c.half_width, c.sigma);
        let c_keep = back(&c_order, c_keep);
        let extent = cal.encoder.noise_rad * cal.counts_per_rad() + self.encoder_mixture_extent;
        let e_order = in_time_order(rec.encoder.times(), true);
        let (e_keep, e_out) = screen_encoder(
            &take(rec.encoder.times(), &e_order),
            &take(rec.encoder.values(), &e_order),
            extent,
        );
        let e_keep = back(&e_order, e_keep);
        let three =
            |gyro, encoder, centripetal| PerSensor { gyro, encoder, centripetal, tangential: 0 };
        *screen = Screen {
            bad_time: three(
                rec.gyro.len() - g_order.len(),
                rec.encoder.len() - e_order.len(),
                rec.centripetal.len() - c_order.len(),
            ),
            non_finite: three(g_nf, 0, c_nf),
            outliers: three(g_out, e_out, c_out),
            stuck: three(g_stuck, 0, c_stuck),
        };
        if !screen.any() {
            return None;
        }
        let mut w = rec.clone();
        if let Some(g) = subset(&rec.gyro, &g_keep) {
            w.gyro = g;
        }
        if let Some(cs) = subset(&rec.centripetal, &c_keep) {
            w.centripetal = cs;
        }
        if let Some(e) = subset(&rec.encoder, &e_keep) {
            w.encoder = e;
        }
        Some(w)
    }

    /// Runs every estimator and method on one window (`window_s` long), after screening its
    /// streams.
    pub fn run(&self, rec: &Recording, window_s: f64) -> WindowResult {
        let mut screen = Screen::default();
        let cleaned = self.screen(rec, &mut screen);
        let mut out = self.run_screened(cleaned.as_ref().unwrap_or(rec), window_s);
        out.screen = screen;
        out
    }

    fn run_screened(&self, rec: &Recording, window_s: f64) -> WindowResult {
        let mut out = WindowResult::default();
        let cal = &self.cal;

        // gyro
        let gy = rec.gyro.values();
        let gyro_ml = self.gyro.estimate(gy, None).ok();
        out.gyro_ml = gyro_ml.and_then(|e| rv(e.value, e.variance));
        // floored at the quantisation variance d^2/3 per sample: a window of one repeated
        // output value has zero sample variance but not zero error
        let m2 = cal.gyro.scale_factor * cal.gyro.scale_factor;
        let floor = cal.gyro.half_width * cal.gyro.half_width / 3.0 / (gy.len().max(1) as f64 * m2);
        out.gyro_mean = sample_mean_rate(gy, cal.gyro.scale_factor, cal.gyro.bias)
            .ok()
            .and_then(|(r, v)| rv(r, v.max(floor)));

        // encoder (its variance floored at the count-quantisation bound by the estimator)
        let (et, ec) = (rec.encoder.times(), rec.encoder.values());
        let enc_ml = self.encoder.estimate(et, ec, None).ok();
        out.encoder_ml = enc_ml.and_then(|e| rv(e.rate.value, e.rate.variance));
        let k = cal.counts_per_rad();
        if let (Some(&c0), Some(&t0)) = (ec.first(), et.first()) {
            let th: Vec<f64> = ec.iter().map(|&c| self.angle(c, c0, k)).collect();
            let tr: Vec<f64> = et.iter().map(|&t| t - t0).collect();
            out.encoder_ls = ls_slope(&tr, &th).ok().and_then(|(w, v, _, _)| rv(w, v));
            if let (Some(&tl), Some(&thl)) = (tr.last(), th.last()) {
                out.encoder_2pt = two_point_rate(0.0, 0.0, tl, thl, self.encoder_angle_var)
                    .ok()
                    .and_then(|(r, v)| rv(r, v));
            }
        }
        // the encoder budget's window: N sample intervals, as the stream takes it
        let window = match (et.first(), et.last()) {
            (Some(&a), Some(&b)) => window_duration(b - a, et.len()),
            _ => window_s,
        };

        // the policy: pilot from gyro + encoder, the centripetal sensor at the pilot, the gate
        let mut offers = Offers {
            gyro: offer(out.gyro_ml),
            encoder: offer(out.encoder_ml),
            centripetal: None,
            tangential: None,
        };
        let pilot = self.policy.pilot(&offers, window);
        let cy = rec.centripetal.values();
        let cen = self.centripetal.estimate(cy, pilot, None).ok();
        out.centripetal_ml = cen.and_then(|e| rv(e.rate.value, e.rate.variance));
        offers.centripetal =
            cen.filter(|_| out.centripetal_ml.is_some()).map(|e| Offer::of(&e.rate));
        let c = &cal.centripetal;
        if let (Ok((mean_a, var_a)), Some(p)) =
            (sample_mean_rate(cy, c.scale_factor, c.bias), pilot)
        {
            let w = p.signum() * (mean_a.max(0.0) / cal.radius).sqrt();
            let d = 2.0 * p * cal.radius;
            let floor = c.half_width * c.half_width
                / 3.0
                / (cy.len().max(1) as f64 * c.scale_factor * c.scale_factor);
            out.centripetal_mean = rv(w, var_a.max(floor) / (d * d));
        }
        let cands = self.policy.candidates(&offers, pilot, window);
        if let Some((r, w)) = fused(self.policy.fuse(&cands)) {
            out.ml_fusion = Some(r);
            out.ml_weights = w;
        }
        if let Ok(c) = fuse_checked(&cands.into_array(), &self.consistency) {
            out.checked = rv(c.rate, c.variance);
            out.check = Some(c);
        }
        let random = self.random_only.candidates(&offers, pilot, window);
        out.ml_fusion_random = fused(self.random_only.fuse(&random)).map(|(r, _)| r);
        // a finite rate with a finite, positive variance, as every other method (a
        // centripetal rate of exactly 0 makes its `inv_rate / omega` budget infinite)
        out.mean = mean(&cands.into_array()).and_then(|(rate, variance)| rv(rate, variance));

        // classical: the same budgets; the centripetal rate where the ML one passed the gate
        let classical: Candidates<f64> = PerSensor {
            gyro: self.policy.gyro(offer(out.gyro_mean)),
            encoder: self.policy.encoder(offer(out.encoder_ls), window),
            centripetal: cands
                .centripetal
                .and_then(|_| self.policy.centripetal(offer(out.centripetal_mean))),
            tangential: None,
        };
        out.ivw_classical = fused(self.policy.fuse(&classical)).map(|(r, _)| r);
        let stated = |c: Option<Candidate<f64>>| {
            c.and_then(|c| c.stated_variance().and_then(|v| rv(c.rate, v)))
        };
        out.ml_stated = PerSensor {
            gyro: stated(cands.gyro),
            encoder: stated(cands.encoder),
            centripetal: stated(self.policy.centripetal(offers.centripetal)),
            tangential: None,
        };
        out.classical_stated = PerSensor {
            gyro: stated(classical.gyro),
            encoder: stated(classical.encoder),
            centripetal: stated(self.policy.centripetal(offer(out.centripetal_mean))),
            tangential: None,
        };
        if let Some(g) = out.gyro_mean {
            let threshold = self.switch_threshold(window_s, gy.len());
            out.switching =
                if g.rate.abs() < threshold { Some(g) } else { out.encoder_2pt.or(Some(g)) };
        }
        out.kalman = self.kalman(rec);
        out
    }

    /// Runs [`Pipeline::run`] over consecutive windows of `window` seconds of a recording,
    /// from its first sample (gyro, encoder or centripetal) to the last full window: the
    /// `(start, end, result)` of each. A window is full when its last sample, one sample
    /// period before its end, is in the recording. Used by `ratefuse estimate` and Python's
    /// `ratefuse.estimate`. The windows are those of [`window_ranges`].
    pub fn run_windows(&self, rec: &Recording, window: f64) -> Vec<(f64, f64, WindowResult)> {
        let mut w = rec.clone();
        window_ranges(rec, window)
            .map(|(t0, t1, [e, g, c, a])| {
                w.clear_samples();
                let (et, ev) = (rec.encoder.times(), rec.encoder.values());
                for k in e {
                    w.encoder.push(et[k], ev[k]);
                }
                for (src, dst, range) in [
                    (&rec.gyro, &mut w.gyro, g),
                    (&rec.centripetal, &mut w.centripetal, c),
                    (&rec.tangential, &mut w.tangential, a),
                ] {
                    let (t, v) = (src.times(), src.values());
                    for k in range {
                        dst.push(t[k], v[k]);
                    }
                }
                (t0, t1, self.run(&w, window))
            })
            .collect()
    }

    /// The Kalman baseline alone (for cost measurements).
    pub fn kalman_only(&self, rec: &Recording) -> Option<RateVar> {
        self.kalman(rec)
    }

    /// The Kalman baseline over the window: encoder angles (relative to the first count) and
    /// gyro rates merged in time order; its rate and rate variance at the end.
    fn kalman(&self, rec: &Recording) -> Option<RateVar> {
        let (et, ec) = (rec.encoder.times(), rec.encoder.values());
        let (gt, gy) = (rec.gyro.times(), rec.gyro.values());
        let (&c0, &t_e0) = (ec.first()?, et.first()?);
        let (&g0, &t_g0) = (gy.first()?, gt.first()?);
        let g = &self.cal.gyro;
        let k = self.cal.counts_per_rad();
        let t0 = t_e0.min(t_g0);
        let p0 = Matrix2::new(self.encoder_angle_var * 4.0, 0.0, 0.0, self.gyro_var * 4.0);
        let omega0 = (g0 - g.bias) / g.scale_factor;
        let mut kf = KalmanCv::new(0.0, omega0, p0, KALMAN_Q).ok()?;
        let (mut i, mut j, mut t) = (0, 0, t0);
        let r_angle = self.encoder_angle_var;
        let r_rate = self.gyro_var;
        while i < et.len() || j < gt.len() {
            let take_enc = j >= gt.len() || (i < et.len() && et[i] <= gt[j]);
            if take_enc {
                kf.predict(et[i] - t).ok()?;
                t = et[i];
                kf.update_angle(self.angle(ec[i], c0, k), r_angle).ok()?;
                i += 1;
            } else {
                kf.predict(gt[j] - t).ok()?;
                t = gt[j];
                kf.update_rate((gy[j] - g.bias) / g.scale_factor, r_rate).ok()?;
                j += 1;
            }
        }
        rv(kf.rate(), kf.rate_variance())
    }

    /// Counts per radian of the encoder.
    pub fn counts_per_rad(&self) -> f64 {
        self.cal.encoder.counts_per_revolution as f64 / TAU
    }
}
