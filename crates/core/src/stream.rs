//! Streaming fusion: sample-by-sample input, a fused rate every control tick.
//!
//! A stand's control loop pushes each sensor's samples as they arrive and asks for a fused rate
//! once per tick. [`StreamingFusion<T, N, R>`] holds one fixed window of `N` samples per sensor
//! (no allocation: [`Window`]s inside the struct), the per-sensor estimators of a
//! [`StreamConfig`], and the previous tick's estimates, from which every solve is warm-started.
//! It is the data flow of `ratefuse_sim::pipeline::Pipeline::run` (the host's per-window
//! processing) made incremental.
//!
//! # One tick
//!
//! [`update`](StreamingFusion::update) runs, in order (each stage only for a sensor whose window
//! is full; a sensor without a new sample since the last tick keeps its previous estimate
//! without a new solve):
//!
//! 1. gyro: `omega_g` by [`Gyro::estimate`] over the last `N` samples, warm from the previous
//!    tick's estimate;
//! 2. encoder: `omega_e` by [`Encoder::slide_ticks`] over the last `N` (timestamp, count)
//!    pairs, from the previous tick's solve updated by the samples that left and entered the
//!    window (up to `LEFT` = 4 departures between ticks; with more, or after a failed solve,
//!    the next solve starts cold);
//! 3. pilot: `omega_p` = [`Policy::pilot`], the fusion of gyro and encoder alone;
//! 4. centripetal: `omega_c = sign(omega_p) sqrt(max(a_n, 0) / R)` by [`Centripetal::estimate`]
//!    at the pilot rate, `Var(omega_c) = S^2 / (4 R^2 omega_p^2 + 2.5 R S)`; it is offered to
//!    the fusion only when informative ([`Policy::informative`]);
//! 5. tangential: the accelerometer's samples fill a *block* window (consecutive blocks do not
//!    overlap, so their errors are independent); each full block gives `alpha_j` by
//!    [`Tangential::estimate`] and advances a [`RateIntegrator`] started at a known rate
//!    ([`start_integration`](StreamingFusion::start_integration), e.g. at rest):
//!    `omega_t = omega_0 + sum_j alpha_j T_j`, `Var(omega_t) = Var(omega_0) + sum_j
//!    Var(alpha_j) T_j^2`, with `T_j = N * tangential_period`. The integrated rate refers to the
//!    end of the last complete block (up to `N * tangential_period` old: at constant rate that
//!    does not matter; in a manoeuvre it lags);
//! 6. fusion: [`Policy::candidates`] and [`Policy::fuse`], the policy the host's pipeline
//!    runs too ([`crate::policy`]): inverse-variance weights with each sensor's systematic
//!    budget ([`crate::budget`]; the encoder's over the encoder window's duration, `N` sample
//!    intervals from its timestamps, [`window_duration`]).
//!
//! The weights, the consistency statistic `chi2 = sum p_k (omega_k - omega)^2`, the pilot and
//! every per-sensor estimate come back in a [`StreamEstimate`].
//!
//! # Cost and failure
//!
//! A tick costs one warm-started solve per sensor with a new sample (1-2 Newton steps on a
//! sliding window, METHOD.md section 6), `O(N)` moves to make each window contiguous, and three
//! fusion passes. A window whose trend the calibrated law cannot explain (a ramp, a
//! manoeuvre) is not solved: the steady-window gate ([`crate::steady`]) gives it the closed
//! form (the mean, or the encoder's least-squares line, with the law's variance or the
//! window's scatter about its trend, whichever is larger, flagged
//! [`Flags::not_steady`](crate::estimate::Flags::not_steady)), the same in the host's
//! pipeline. Nothing allocates and nothing panics: pushes return `Err` for a sample that
//! cannot be used (non-finite, a timestamp that does not increase, a full tangential block), a
//! failed per-sensor solve drops that sensor for the tick (its error is in
//! [`StreamEstimate::errors`], and its next solve starts cold), and [`update`] returns `Err`
//! only when no sensor can offer a rate.
//!
//! [`update`]: StreamingFusion::update
//!
//! ```
//! use ratefuse_core::stream::{StreamConfig, StreamingFusion};
//! use ratefuse_core::{Centripetal, Encoder, GaussMixture, Gyro, Tangential};
//!
//! let cfg = StreamConfig::new(
//!     Gyro::new(0.5e-4_f64, 1.0, 0.0)?,
//!     Encoder::new(GaussMixture::<f64, 1>::gaussian(0.3)?, 1.0e5)?,
//!     1.0e-6, // encoder timestamps in microseconds
//!     Centripetal::new(0.5e-4, 1.0, 0.0, 0.25)?,
//!     Tangential::new(0.5e-4, 1.0, 0.0, 0.25)?,
//!     1.0e-3, // tangential sample period, s
//! );
//! let mut fusion = StreamingFusion::<f64, 32, 1>::new(cfg);
//! let rate = 0.5;
//! for k in 0..64_i64 {
//!     let t = k as f64 * 1e-3;
//!     let wiggle = ((k * 37 % 11) as f64 - 5.0) * 1e-5; // a stand-in for noise
//!     fusion.push_gyro(rate + wiggle)?;
//!     fusion.push_encoder(k * 1000, (rate * t * 1.0e5).round() as i64)?;
//!     fusion.push_centripetal(rate * rate * 0.25 + wiggle)?;
//!     if k >= 31 {
//!         let est = fusion.update()?;
//!         assert!((est.rate - rate).abs() < 1e-3);
//!     }
//! }
//! # Ok::<(), ratefuse_core::Error>(())
//! ```

use crate::Real;
use crate::centripetal::{Centripetal, CentripetalEstimate};
use crate::encoder::{Encoder, EncoderEstimate, EncoderSlide};
use crate::error::{Error, positive};
use crate::estimate::Estimate;
use crate::gyro::Gyro;
use crate::per_sensor::PerSensor;
use crate::policy::{Fusion, Offer, Offers, Policy, window_duration};
use crate::tangential::{RateIntegrator, Tangential};
use crate::window::Window;

/// Encoder samples that may leave the window between two encoder solves and still let the
/// next solve update the previous one's derivatives.
const LEFT: usize = 4;

/// The encoder samples that left the window since its last solve (up to `LEFT`; past that,
/// `lost`, and the next solve is one of its own).
#[derive(Clone, Copy, Debug, Default)]
struct Departed<T> {
    ticks: [i64; LEFT],
    counts: [i64; LEFT],
    /// Their compensations (counts).
    corrections: [T; LEFT],
    len: usize,
    lost: bool,
}

impl<T: Real> Departed<T> {
    fn push(&mut self, tick: i64, count: i64, correction: T) {
        let i = self.len;
        match (self.ticks.get_mut(i), self.counts.get_mut(i), self.corrections.get_mut(i)) {
            (Some(k), Some(c), Some(x)) => {
                *k = tick;
                *c = count;
                *x = correction;
                self.len += 1;
            }
            _ => self.lost = true,
        }
    }

    /// The departures' ticks, counts and corrections, unless some were lost.
    #[allow(clippy::type_complexity)]
    fn slices(&self) -> Option<(&[i64], &[i64], &[T])> {
        if self.lost {
            return None;
        }
        let n = self.len;
        Some((self.ticks.get(..n)?, self.counts.get(..n)?, self.corrections.get(..n)?))
    }
}

pub use crate::budget::{Budgets, EncoderBudget, MAX_PERIODIC, TangentialBudget};

/// The estimators and constants of a stream.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamConfig<T, const R: usize> {
    /// The gyro's estimator.
    pub gyro: Gyro<T>,
    /// The encoder's estimator.
    pub encoder: Encoder<T, R>,
    /// Seconds per encoder timestamp tick (the capture timer's period).
    pub encoder_tick_period: T,
    /// The centripetal accelerometer's estimator.
    pub centripetal: Centripetal<T>,
    /// The tangential accelerometer's estimator.
    pub tangential: Tangential<T>,
    /// Seconds between tangential samples (a block of `N` samples lasts `N` periods).
    pub tangential_period: T,
    /// The fusion policy (the systematic budgets it weighs the sensors with).
    pub policy: Policy<T>,
    /// Whether the tangential integrated rate is offered to the fusion (default `true`; the
    /// pilot never includes it).
    pub fuse_tangential: bool,
}

impl<T: Real, const R: usize> StreamConfig<T, R> {
    /// A configuration with no systematic budgets ([`Policy::random_only`]); set them from the
    /// stand's calibration with [`with_budgets`](Self::with_budgets).
    pub fn new(
        gyro: Gyro<T>,
        encoder: Encoder<T, R>,
        encoder_tick_period: T,
        centripetal: Centripetal<T>,
        tangential: Tangential<T>,
        tangential_period: T,
    ) -> Self {
        Self {
            gyro,
            encoder,
            encoder_tick_period,
            centripetal,
            tangential,
            tangential_period,
            policy: Policy::random_only(),
            fuse_tangential: true,
        }
    }

    /// The same with these budgets (the policy [`Policy::new`]`(budgets)`).
    #[must_use]
    pub fn with_budgets(mut self, budgets: Budgets<T>) -> Self {
        self.policy = Policy::new(budgets);
        self
    }
}

/// The tangential sensor's integrated rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratedRate<T> {
    /// Rate at the end of the last complete block, rad/s.
    pub rate: T,
    /// Its random variance, (rad/s)^2.
    pub variance: T,
    /// Time integrated since the known start, s.
    pub elapsed: T,
    /// Blocks integrated.
    pub blocks: u32,
    /// The last block's angular acceleration estimate (rad/s^2).
    pub last_alpha: Option<Estimate<T>>,
}

/// The result of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamEstimate<T> {
    /// Fused rate, rad/s.
    pub rate: T,
    /// Its variance `1 / sum p_k`, (rad/s)^2.
    pub variance: T,
    /// Normalised weights; 0 for a sensor not used.
    pub weights: PerSensor<T>,
    /// Sensors used.
    pub used: usize,
    /// Consistency statistic `sum p_k (omega_k - omega)^2`.
    pub chi2: T,
    /// The pilot (gyro + encoder fusion) at which the centripetal rate was taken.
    pub pilot: Option<T>,
    /// The gyro's estimate (None while its window fills or when its solve failed).
    pub gyro: Option<Estimate<T>>,
    /// The encoder's estimate.
    pub encoder: Option<EncoderEstimate<T>>,
    /// The centripetal accelerometer's estimate (offered to the fusion only when informative,
    /// see [`weights`](Self::weights)).
    pub centripetal: Option<CentripetalEstimate<T>>,
    /// The tangential accelerometer's integrated rate, while integrating.
    pub tangential: Option<IntegratedRate<T>>,
    /// Which estimators ran a solve this tick (the others kept their previous estimate).
    pub solved: PerSensor<bool>,
    /// The error of a per-sensor solve that failed this tick.
    pub errors: PerSensor<Option<Error>>,
}

impl<T: Real> StreamEstimate<T> {
    /// Standard error of the fused rate.
    pub fn std_error(&self) -> T {
        self.variance.sqrt()
    }

    fn empty() -> Self {
        Self {
            rate: T::NAN,
            variance: T::NAN,
            weights: PerSensor::splat(T::zero()),
            used: 0,
            chi2: T::zero(),
            pilot: None,
            gyro: None,
            encoder: None,
            centripetal: None,
            tangential: None,
            solved: PerSensor::splat(false),
            errors: PerSensor::splat(None),
        }
    }
}

/// A stage of [`StreamingFusion::update_probed`], reported to the probe when it has finished.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The gyro's solve (or its reuse).
    Gyro,
    /// The encoder's solve.
    Encoder,
    /// The gyro + encoder pilot fusion.
    Pilot,
    /// The centripetal accelerometer's solve.
    Centripetal,
    /// The tangential block solve and integration.
    Tangential,
    /// The final fusion.
    Fusion,
}

/// Which windows received a sample since their last solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[allow(clippy::struct_excessive_bools)]
struct Fresh {
    gyro: bool,
    encoder: bool,
    centripetal: bool,
}

/// Streaming estimation and fusion over windows of `N` samples per sensor, in `T`, with an
/// encoder error mixture of at most `R` components (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct StreamingFusion<T: Real, const N: usize, const R: usize> {
    cfg: StreamConfig<T, R>,
    gyro: Window<T, N>,
    enc_ticks: Window<i64, N>,
    enc_counts: Window<i64, N>,
    /// Each count's periodic-error compensation (counts), computed when it arrived.
    enc_corr: Window<T, N>,
    /// The last encoder solve's state, and the samples that left the window since (up to
    /// `LEFT`; more, and the next solve is one of its own).
    enc_slide: Option<EncoderSlide<T>>,
    enc_left: Departed<T>,
    centripetal: Window<T, N>,
    tangential: Window<T, N>,
    fresh: Fresh,
    integrator: Option<RateIntegrator<T>>,
    blocks: u32,
    last: StreamEstimate<T>,
}

impl<T: Real, const N: usize, const R: usize> StreamingFusion<T, N, R> {
    /// An empty stream (every window empty, no integration running).
    pub fn new(cfg: StreamConfig<T, R>) -> Self {
        Self {
            cfg,
            gyro: Window::new(),
            enc_ticks: Window::new(),
            enc_counts: Window::new(),
            enc_corr: Window::new(),
            enc_slide: None,
            enc_left: Departed::default(),
            centripetal: Window::new(),
            tangential: Window::new(),
            fresh: Fresh::default(),
            integrator: None,
            blocks: 0,
            last: StreamEstimate::empty(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &StreamConfig<T, R> {
        &self.cfg
    }

    /// The window length `N`.
    pub const fn window_len(&self) -> usize {
        N
    }

    /// Bytes of sample storage (the six windows: gyro, encoder timestamps, counts and their
    /// compensations, centripetal, tangential).
    pub const fn window_bytes() -> usize {
        4 * N * core::mem::size_of::<T>() + 2 * N * core::mem::size_of::<i64>()
    }

    /// Empties every window and forgets the previous estimates (the next solves start cold);
    /// stops the tangential integration.
    pub fn reset(&mut self) {
        // field by field, as `new` leaves them (the destructuring names every field, so a new
        // one cannot be forgotten): `*self = Self::new(..)` built a whole stream on the stack
        // first (on the Cortex-M4F a 1.4 kB frame in the caller)
        let Self {
            cfg: _,
            gyro,
            enc_ticks,
            enc_counts,
            enc_corr,
            enc_slide,
            enc_left,
            centripetal,
            tangential,
            fresh,
            integrator,
            blocks,
            last,
        } = self;
        gyro.clear();
        enc_ticks.clear();
        enc_counts.clear();
        enc_corr.clear();
        *enc_slide = None;
        *enc_left = Departed::default();
        centripetal.clear();
        tangential.clear();
        *fresh = Fresh::default();
        *integrator = None;
        *blocks = 0;
        *last = StreamEstimate::empty();
    }

    /// Appends a gyro sample (output units).
    ///
    /// # Errors
    /// `NonFiniteSample` (the window is unchanged).
    pub fn push_gyro(&mut self, y: T) -> Result<(), Error> {
        if !y.finite() {
            return Err(Error::NonFiniteSample { index: self.gyro.len() });
        }
        self.gyro.push_sliding(y);
        self.fresh.gyro = true;
        Ok(())
    }

    /// Appends an encoder sample: its timestamp in ticks of
    /// [`encoder_tick_period`](StreamConfig::encoder_tick_period) and its absolute count.
    ///
    /// # Errors
    /// `NonIncreasingTime` for a timestamp not after the previous one (the window is unchanged).
    pub fn push_encoder(&mut self, tick: i64, count: i64) -> Result<(), Error> {
        if let Some(&prev) = self.enc_ticks.newest()
            && tick <= prev
        {
            return Err(Error::NonIncreasingTime { index: self.enc_ticks.len() });
        }
        let correction = self.cfg.encoder.compensation().counts_at(count);
        let left = self.enc_ticks.push_sliding(tick).zip(self.enc_counts.push_sliding(count));
        let left_corr = self.enc_corr.push_sliding(correction);
        if let Some((k, c)) = left {
            self.enc_left.push(k, c, left_corr.unwrap_or(T::zero()));
        }
        self.fresh.encoder = true;
        Ok(())
    }

    /// Appends a centripetal accelerometer sample (output units).
    ///
    /// # Errors
    /// `NonFiniteSample` (the window is unchanged).
    pub fn push_centripetal(&mut self, y: T) -> Result<(), Error> {
        if !y.finite() {
            return Err(Error::NonFiniteSample { index: self.centripetal.len() });
        }
        self.centripetal.push_sliding(y);
        self.fresh.centripetal = true;
        Ok(())
    }

    /// Appends a tangential accelerometer sample (output units) to the current block. Samples
    /// are kept only while an integration runs (see
    /// [`start_integration`](Self::start_integration)); otherwise they are dropped.
    ///
    /// # Errors
    /// `NonFiniteSample`; `CapacityExceeded` when the block is full because
    /// [`update`](Self::update) has not consumed it (the sample is dropped, and the integrated
    /// rate would miss it: call `update` at least once per `N` tangential samples).
    pub fn push_tangential(&mut self, y: T) -> Result<(), Error> {
        if !y.finite() {
            return Err(Error::NonFiniteSample { index: self.tangential.len() });
        }
        if self.integrator.is_none() {
            return Ok(());
        }
        self.tangential.push(y).map_err(|_| Error::CapacityExceeded { capacity: N })
    }

    /// Starts integrating the tangential accelerometer from a known `rate` (rad/s) with
    /// `variance` (0 for an exactly known start, such as rest). Samples pushed from now on form
    /// the blocks.
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite rate or a negative or non-finite variance.
    pub fn start_integration(&mut self, rate: T, variance: T) -> Result<(), Error> {
        self.integrator = Some(RateIntegrator::new(rate, variance)?);
        self.tangential.clear();
        self.blocks = 0;
        self.last.tangential = None;
        Ok(())
    }

    /// Stops the tangential integration (its rate is no longer offered).
    pub fn stop_integration(&mut self) {
        self.integrator = None;
        self.tangential.clear();
        self.last.tangential = None;
    }

    /// The last tick's result (NaN rate before the first successful update).
    pub fn last(&self) -> &StreamEstimate<T> {
        &self.last
    }

    /// One tick: the per-sensor solves (warm from the previous tick) and the fusion. The result
    /// is kept in the stream (see [`last`](Self::last)) and returned by reference, so a tick
    /// copies no estimate.
    ///
    /// # Errors
    /// `TooFewSamples { needed: N, .. }` while no window is full; `Degenerate` when no sensor
    /// offers a usable rate.
    pub fn update(&mut self) -> Result<&StreamEstimate<T>, Error> {
        self.update_probed(|_| {})
    }

    /// [`update`](Self::update), calling `probe` after each [`Stage`] (to time the stages).
    ///
    /// # Errors
    /// As [`update`](Self::update).
    pub fn update_probed(
        &mut self,
        mut probe: impl FnMut(Stage),
    ) -> Result<&StreamEstimate<T>, Error> {
        let out = &mut self.last;
        out.solved = PerSensor::splat(false);
        out.errors = PerSensor::splat(None);
        out.weights = PerSensor::splat(T::zero());
        out.used = 0;
        out.chi2 = T::zero();
        out.rate = T::NAN;
        out.variance = T::NAN;

        self.gyro_stage();
        probe(Stage::Gyro);
        self.encoder_stage();
        probe(Stage::Encoder);

        // the offers are read from the estimates kept in `self.last`, before the centripetal
        // solve for the pilot and after every solve for the fusion, so that nothing of the policy's is on the stack across a solve (the MCU's stack
        // high-water mark is inside one)
        let window = self.encoder_window_duration();
        let pilot = self.pilot_stage(window);
        self.last.pilot = pilot;
        probe(Stage::Pilot);

        self.centripetal_stage(pilot);
        probe(Stage::Centripetal);

        self.tangential_stage();
        probe(Stage::Tangential);

        let fused = self.fusion_stage(pilot, window);
        probe(Stage::Fusion);
        let result = match fused {
            Ok(f) => {
                self.last.rate = f.rate;
                self.last.variance = f.variance;
                self.last.weights = f.weights;
                self.last.used = f.used;
                self.last.chi2 = f.chi2;
                Ok(())
            }
            Err(e) => {
                let most = self.gyro.len().max(self.enc_ticks.len()).max(self.centripetal.len());
                if most < N { Err(Error::TooFewSamples { needed: N, got: most }) } else { Err(e) }
            }
        };
        result.map(|()| &self.last)
    }

    /// The policy's pilot from this tick's gyro and encoder estimates.
    fn pilot_stage(&self, window: T) -> Option<T> {
        self.cfg.policy.pilot(&self.offers(), window)
    }

    /// The policy's fusion of this tick's estimates.
    fn fusion_stage(&self, pilot: Option<T>, window: T) -> Result<Fusion<T>, Error> {
        let policy = &self.cfg.policy;
        policy.fuse(&policy.candidates(&self.offers(), pilot, window))
    }

    /// What each sensor offers the fusion from the estimates of this tick (`None` for the
    /// centripetal and tangential sensors before their stages have run).
    fn offers(&self) -> Offers<T> {
        let last = &self.last;
        Offers {
            gyro: last.gyro.as_ref().map(Offer::of),
            encoder: last.encoder.as_ref().map(|e| Offer::of(&e.rate)),
            centripetal: last.centripetal.as_ref().map(|e| Offer::of(&e.rate)),
            tangential: last
                .tangential
                .filter(|_| self.cfg.fuse_tangential)
                .map(|t| Offer::integrated(t.rate, t.variance, t.elapsed)),
        }
    }

    /// The encoder window's duration: `N` sample intervals (the host's nominal window length),
    /// from the span of its timestamps.
    fn encoder_window_duration(&self) -> T {
        let (Some(&first), Some(&last)) = (self.enc_ticks.get(0), self.enc_ticks.newest()) else {
            return T::zero();
        };
        let span = T::cst(last.wrapping_sub(first) as f64) * self.cfg.encoder_tick_period;
        window_duration(span, self.enc_ticks.len())
    }

    // each stage in a frame of its own: inlined into `update`, their locals shared one frame
    // under every solve (measured on the Cortex-M4F: crates/firmware/README.md, "Memory")
    #[inline(never)]
    fn gyro_stage(&mut self) {
        if !self.gyro.is_full() {
            self.last.gyro = None;
            return;
        }
        if !self.fresh.gyro {
            return;
        }
        let warm = self.last.gyro;
        let y = self.gyro.make_contiguous();
        match self.cfg.gyro.estimate(y, warm.as_ref()) {
            Ok(e) => self.last.gyro = Some(e),
            Err(e) => {
                self.last.gyro = None;
                self.last.errors.gyro = Some(e);
            }
        }
        self.last.solved.gyro = true;
        self.fresh.gyro = false;
    }

    // each stage in a frame of its own: inlined into `update`, their locals shared one frame
    // under every solve (measured on the Cortex-M4F: crates/firmware/README.md, "Memory")
    #[inline(never)]
    fn encoder_stage(&mut self) {
        if !self.enc_ticks.is_full() {
            self.last.encoder = None;
            return;
        }
        if !self.fresh.encoder {
            return;
        }
        let ticks = self.enc_ticks.make_contiguous();
        let counts = self.enc_counts.make_contiguous();
        let corr = self.enc_corr.make_contiguous();
        let period = self.cfg.encoder_tick_period;
        let prev = match (&self.enc_slide, self.enc_left.slices()) {
            (Some(p), Some((lt, lc, lk))) => Some((p, lt, lc, lk)),
            _ => None,
        };
        match self.cfg.encoder.slide_ticks_corrected(ticks, period, counts, corr, prev) {
            Ok(next) => {
                self.last.encoder = Some(next.estimate);
                self.enc_slide = Some(next);
            }
            Err(e) => {
                self.last.encoder = None;
                self.enc_slide = None;
                self.last.errors.encoder = Some(e);
            }
        }
        self.enc_left = Departed::default();
        self.last.solved.encoder = true;
        self.fresh.encoder = false;
    }

    // each stage in a frame of its own: inlined into `update`, their locals shared one frame
    // under every solve (measured on the Cortex-M4F: crates/firmware/README.md, "Memory")
    #[inline(never)]
    fn centripetal_stage(&mut self, pilot: Option<T>) {
        if !self.centripetal.is_full() {
            self.last.centripetal = None;
            return;
        }
        if !self.fresh.centripetal {
            return;
        }
        let warm = self.last.centripetal;
        let y = self.centripetal.make_contiguous();
        match self.cfg.centripetal.estimate(y, pilot, warm.as_ref()) {
            Ok(e) => self.last.centripetal = Some(e),
            Err(e) => {
                self.last.centripetal = None;
                self.last.errors.centripetal = Some(e);
            }
        }
        self.last.solved.centripetal = true;
        self.fresh.centripetal = false;
    }

    // each stage in a frame of its own: inlined into `update`, their locals shared one frame
    // under every solve (measured on the Cortex-M4F: crates/firmware/README.md, "Memory")
    #[inline(never)]
    fn tangential_stage(&mut self) {
        let Some(mut integ) = self.integrator else {
            self.last.tangential = None;
            return;
        };
        if self.tangential.is_full() {
            let warm = self.last.tangential.and_then(|t| t.last_alpha);
            let duration = T::count(N) * self.cfg.tangential_period;
            let y = self.tangential.make_contiguous();
            let step = self
                .cfg
                .tangential
                .estimate(y, warm.as_ref())
                .and_then(|a| positive("tangential_period", duration).map(|d| (a, d)))
                .and_then(|(a, d)| integ.advance(&a, d).map(|()| a));
            self.tangential.clear();
            self.last.solved.tangential = true;
            match step {
                Ok(alpha) => {
                    self.integrator = Some(integ);
                    self.blocks = self.blocks.saturating_add(1);
                    self.last.tangential = Some(IntegratedRate {
                        rate: integ.rate(),
                        variance: integ.variance(),
                        elapsed: integ.elapsed(),
                        blocks: self.blocks,
                        last_alpha: Some(alpha),
                    });
                }
                Err(e) => {
                    // an increment is lost: the integrated rate is no longer known
                    self.integrator = None;
                    self.last.tangential = None;
                    self.last.errors.tangential = Some(e);
                }
            }
        } else if self.last.tangential.is_none() {
            self.last.tangential = Some(IntegratedRate {
                rate: integ.rate(),
                variance: integ.variance(),
                elapsed: integ.elapsed(),
                blocks: self.blocks,
                last_alpha: None,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GaussMixture;
    use crate::estimate::NoiseScale;
    use rand::{RngExt, SeedableRng};
    use rand_distr::{Distribution, Normal, StandardNormal};
    use rand_xoshiro::Xoshiro256PlusPlus;

    const D: f64 = 6e-5;
    const SIGMA: f64 = 2e-5;
    const K: f64 = 166_886.0;
    const R_M: f64 = 0.25;

    fn config<T: Real>() -> StreamConfig<T, 2> {
        let t = T::cst;
        let gyro = Gyro::new(t(D), t(1.0), t(0.0))
            .unwrap()
            .with_noise(NoiseScale::Calibrated(t(SIGMA)))
            .unwrap();
        let mix =
            GaussMixture::new(&[t(0.5), t(0.5)], &[t(-0.2), t(0.2)], &[t(0.3), t(0.3)]).unwrap();
        let encoder = Encoder::new(mix, t(K)).unwrap();
        let centripetal = Centripetal::new(t(5e-5), t(1.0), t(0.0), t(R_M))
            .unwrap()
            .with_noise(NoiseScale::Calibrated(t(2e-4)))
            .unwrap();
        let tangential = Tangential::new(t(5e-5), t(1.0), t(0.0), t(R_M))
            .unwrap()
            .with_noise(NoiseScale::Calibrated(t(2e-4)))
            .unwrap();
        StreamConfig::new(gyro, encoder, t(1e-6), centripetal, tangential, t(2e-3))
    }

    /// Samples of tick `k` (1 kHz; accelerometers at 500 Hz) at rate `omega(t)`.
    struct Stand {
        rng: Xoshiro256PlusPlus,
        angle: f64,
    }

    #[derive(Clone, Copy)]
    struct Tick {
        gyro: f64,
        enc: (i64, i64),
        acc: Option<(f64, f64)>,
    }

    impl Stand {
        fn new(seed: u64) -> Self {
            Self { rng: Xoshiro256PlusPlus::seed_from_u64(seed), angle: 0.0 }
        }

        fn tick(&mut self, k: i64, omega: f64, alpha: f64) -> Tick {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let q = 2.0 * D;
            let gyro = ((omega + SIGMA * n) / q).round() * q;
            self.angle += omega * 1e-3;
            let e: f64 = Normal::new(0.0, 0.3).unwrap().sample(&mut self.rng);
            let count = (self.angle * K + e + 1e9).floor() as i64;
            let tick = k * 1000 + self.rng.random_range(-2..=2);
            let acc = (k % 2 == 0).then(|| {
                let a: f64 = StandardNormal.sample(&mut self.rng);
                let b: f64 = StandardNormal.sample(&mut self.rng);
                let q = 1e-4;
                (
                    ((omega * omega * R_M + 2e-4 * a) / q).round() * q,
                    ((alpha * R_M + 2e-4 * b) / q).round() * q,
                )
            });
            Tick { gyro, enc: (tick, count), acc }
        }
    }

    fn push<T: Real, const N: usize>(s: &mut StreamingFusion<T, N, 2>, x: Tick) {
        s.push_gyro(T::cst(x.gyro)).unwrap();
        s.push_encoder(x.enc.0, x.enc.1).unwrap();
        if let Some((c, t)) = x.acc {
            s.push_centripetal(T::cst(c)).unwrap();
            s.push_tangential(T::cst(t)).unwrap();
        }
    }

    #[test]
    fn constant_rate_is_recovered_every_tick_after_the_windows_fill() {
        let mut s = StreamingFusion::<f64, 64, 2>::new(config());
        let mut stand = Stand::new(1);
        let omega = 0.7;
        let mut z_max: f64 = 0.0;
        for k in 0..400 {
            push(&mut s, stand.tick(k, omega, 0.0));
            let r = s.update();
            if k < 63 {
                assert!(matches!(r, Err(Error::TooFewSamples { needed: 64, .. })), "{k}: {r:?}");
                continue;
            }
            let e = r.unwrap();
            assert!(e.used >= 2, "{e:?}");
            let sum: f64 = e.weights.into_array().iter().sum();
            assert!((sum - 1.0).abs() < 1e-12);
            assert!(e.solved.gyro && e.solved.encoder);
            z_max = z_max.max((e.rate - omega).abs() / e.std_error());
            if k > 130 {
                assert!(e.centripetal.is_some());
                let g = e.gyro.unwrap();
                assert!(g.flags.warm_start || g.flags.scale_fixed, "{g:?}");
                assert!(e.encoder.unwrap().rate.flags.warm_start);
            }
        }
        assert!(z_max < 5.0, "largest error {z_max} se");
    }

    #[test]
    fn warm_started_estimates_match_cold_solves_of_the_same_window() {
        let cfg = config::<f64>();
        let mut s = StreamingFusion::<f64, 64, 2>::new(cfg);
        let mut stand = Stand::new(2);
        let mut ticks = std::vec::Vec::new();
        let mut encoder_passes = std::vec::Vec::new();
        for k in 0..200 {
            let x = stand.tick(k, -0.4, 0.0);
            ticks.push(x);
            push(&mut s, x);
            let Ok(e) = s.update() else { continue };
            let w = &ticks[ticks.len() - 64..];
            let gy: std::vec::Vec<f64> = w.iter().map(|x| x.gyro).collect();
            let cold = cfg.gyro.estimate(&gy, None).unwrap();
            let g = e.gyro.unwrap();
            assert!((g.value - cold.value).abs() < 1e-2 * cold.std_error(), "{g:?} {cold:?}");
            let tk: std::vec::Vec<i64> = w.iter().map(|x| x.enc.0).collect();
            let ct: std::vec::Vec<i64> = w.iter().map(|x| x.enc.1).collect();
            let cold = cfg.encoder.estimate_ticks(&tk, 1e-6, &ct, None).unwrap();
            let en = e.encoder.unwrap();
            let se = cold.rate.std_error();
            assert!((en.rate.value - cold.rate.value).abs() < 1e-2 * se, "{en:?} {cold:?}");
            if e.solved.encoder && ticks.len() > 64 {
                encoder_passes.push(en.rate.report.evaluations as f64);
            }
        }
        // one sample in and one out a tick: the encoder's solve starts from the previous
        // one's derivatives updated by those two (Encoder::slide_ticks)
        let mean = encoder_passes.iter().sum::<f64>() / encoder_passes.len() as f64;
        assert!(encoder_passes.len() > 100 && mean <= 2.0, "{mean} passes");
    }

    #[test]
    fn stale_sensors_keep_their_estimate_without_a_solve() {
        let mut s = StreamingFusion::<f64, 32, 2>::new(config());
        let mut stand = Stand::new(3);
        for k in 0..80 {
            push(&mut s, stand.tick(k, 0.3, 0.0));
        }
        let a = *s.update().unwrap();
        assert!(a.solved.gyro && a.solved.encoder && a.solved.centripetal);
        let b = *s.update().unwrap();
        assert_eq!(b.solved, PerSensor::splat(false));
        assert_eq!(a.gyro, b.gyro);
        assert_eq!(a.rate, b.rate);
        s.push_gyro(a.gyro.unwrap().value).unwrap();
        let c = s.update().unwrap();
        assert_eq!(c.solved, PerSensor::from_array([true, false, false, false]));
    }

    #[test]
    fn pushes_reject_what_cannot_be_used() {
        let mut s = StreamingFusion::<f32, 8, 2>::new(config());
        assert!(matches!(s.push_gyro(f32::NAN), Err(Error::NonFiniteSample { .. })));
        assert!(s.push_centripetal(f32::INFINITY).is_err());
        s.push_encoder(10, 0).unwrap();
        assert!(matches!(s.push_encoder(10, 1), Err(Error::NonIncreasingTime { index: 1 })));
        // tangential samples are dropped until an integration starts, then fill a block
        for _ in 0..20 {
            s.push_tangential(0.0).unwrap();
        }
        s.start_integration(0.0, 0.0).unwrap();
        for _ in 0..8 {
            s.push_tangential(0.0).unwrap();
        }
        assert!(matches!(s.push_tangential(0.0), Err(Error::CapacityExceeded { capacity: 8 })));
        assert!(s.start_integration(f32::NAN, 0.0).is_err());
        // the full block is consumed: the integrated rate is the only sensor
        let e = s.update().unwrap();
        assert_eq!((e.used, e.weights.tangential), (1, 1.0));
        assert!(s.push_tangential(0.0).is_ok());
        s.stop_integration();
        assert!(matches!(s.update(), Err(Error::TooFewSamples { needed: 8, got: 1 })));
        assert!(EncoderBudget::new(&[(1.0_f64, -1.0)]).is_err());
        assert!(EncoderBudget::new(&[(1.0_f64, 1.0); 5]).is_err());
    }

    #[test]
    fn tangential_integration_follows_a_run_up_from_rest() {
        let mut s = StreamingFusion::<f64, 32, 2>::new(config());
        s.start_integration(0.0, 0.0).unwrap();
        let mut stand = Stand::new(4);
        let alpha = 2.0;
        let mut last = None;
        for k in 0..640 {
            // accelerate for 0.256 s (two blocks of 32 samples at 500 Hz), then hold
            let t = k as f64 * 1e-3;
            let (omega, a) = if t < 0.256 { (alpha * t, alpha) } else { (alpha * 0.256, 0.0) };
            push(&mut s, stand.tick(k, omega, a));
            if let Ok(e) = s.update() {
                last = Some(*e);
            }
        }
        let e = last.unwrap();
        let t = e.tangential.unwrap();
        assert_eq!(t.blocks, 10);
        let se = t.variance.sqrt();
        assert!((t.rate - 0.512).abs() < 5.0 * se, "{t:?}");
        assert!(e.weights.tangential > 0.0 && e.used == 4, "{e:?}");
        let mut cfg = config::<f64>();
        cfg.fuse_tangential = false;
        let mut s2 = StreamingFusion::<f64, 32, 2>::new(cfg);
        s2.start_integration(0.0, 0.0).unwrap();
        let mut stand = Stand::new(4);
        for k in 0..100 {
            push(&mut s2, stand.tick(k, 0.1, 0.0));
            let _ = s2.update();
        }
        let e2 = s2.update().unwrap();
        assert!(e2.tangential.is_some() && e2.weights.tangential == 0.0);
    }

    #[test]
    fn f32_agrees_with_f64_on_the_same_samples() {
        let mut a = StreamingFusion::<f32, 64, 2>::new(config());
        let mut b = StreamingFusion::<f64, 64, 2>::new(config());
        a.start_integration(0.0, 0.0).unwrap();
        b.start_integration(0.0, 0.0).unwrap();
        let mut stand = Stand::new(5);
        let mut worst: f64 = 0.0;
        for k in 0..300 {
            let mut x = stand.tick(k, 0.25, 0.0);
            // the f64 stream sees exactly the f32 samples
            x.gyro = f64::from(x.gyro as f32);
            x.acc = x.acc.map(|(c, t)| (f64::from(c as f32), f64::from(t as f32)));
            push(&mut a, x);
            push(&mut b, x);
            match (a.update(), b.update()) {
                (Ok(ea), Ok(eb)) => {
                    let z = (f64::from(ea.rate) - eb.rate).abs() / eb.std_error();
                    worst = worst.max(z);
                }
                (Err(_), Err(_)) => {}
                (x, y) => panic!("{k}: {x:?} vs {y:?}"),
            }
        }
        assert!(worst < 0.05, "f32 off by {worst} se");
    }
}
