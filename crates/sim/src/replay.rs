//! The stand MCU's streaming fusion on the host: a calibration's estimators and stream
//! configuration in either precision, a stream whose window length and precision are chosen
//! at run time ([`DynStream`]), and a recording replayed through it tick by tick ([`replay`]).
//!
//! The estimators are built from a calibration in one place ([`estimators`]), for the host's
//! per-window pipeline (`Pipeline::new`, `f64`) and for the stream (`f64`, or `f32` as an
//! MCU with a single-precision FPU runs it). A replay pushes each sample at the control tick
//! of its time (`floor(t f_control)`), the encoder's timestamp in ticks of the capture timer
//! (`round(t / period)`), and calls `update` once per tick, as a stand's control loop does.

use ratefuse_core::estimate::{FitOptions, NoiseScale};
use ratefuse_core::stream::{StreamConfig, StreamEstimate, StreamingFusion};
use ratefuse_core::{
    Centripetal, Encoder, Error as CoreError, Gyro, Options, PerSensor, Policy, Real, Tangential,
};

use crate::calibration::Calibration;
use crate::recording::Recording;

/// Capacity of the encoder's error mixture in the stream (as in the pipeline).
pub const MIXTURE: usize = 5;

/// The window lengths a [`DynStream`] can have (the stream's windows are fixed-size arrays).
pub const WINDOWS: [usize; 8] = [8, 16, 32, 64, 128, 256, 512, 1024];

/// The four estimators of a calibrated stand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimators<T> {
    /// The gyro's.
    pub gyro: Gyro<T>,
    /// The encoder's (its count-quantisation floor set from the calibration).
    pub encoder: Encoder<T, MIXTURE>,
    /// The centripetal accelerometer's.
    pub centripetal: Centripetal<T>,
    /// The tangential accelerometer's.
    pub tangential: Tangential<T>,
}

/// The estimators of `cal` in `T`, with calibrated noise scales and the fit options `opts`.
///
/// # Errors
/// The core's error for an invalid calibrated value.
pub fn estimators<T: Real>(
    cal: &Calibration,
    opts: FitOptions<T>,
) -> Result<Estimators<T>, CoreError> {
    let c = |x: f64| T::cst(x);
    let g = &cal.gyro;
    let gyro = Gyro::new(c(g.half_width), c(g.scale_factor), c(g.bias))?
        .with_noise(NoiseScale::Calibrated(c(g.sigma)))?
        .with_options(opts);
    let m = cal.encoder_mixture()?;
    let mixture = ratefuse_core::GaussMixture::<T, MIXTURE>::new(
        &m.weights().iter().map(|&x| c(x)).collect::<Vec<_>>(),
        &m.means().iter().map(|&x| c(x)).collect::<Vec<_>>(),
        &m.sigmas().iter().map(|&x| c(x)).collect::<Vec<_>>(),
    )?;
    let encoder = Encoder::new(mixture, c(cal.counts_per_rad()))?
        .with_noise(NoiseScale::Calibrated(T::one()))?
        .with_options(opts)
        .with_count_information(c(cal.encoder_count_information()))?
        .with_counting(cal.encoder.counting)
        .with_compensation(cal.compensation()?);
    let a = &cal.centripetal;
    let centripetal =
        Centripetal::new(c(a.half_width), c(a.scale_factor), c(a.bias), c(cal.radius))?
            .with_noise(NoiseScale::Calibrated(c(a.sigma)))?
            .with_options(opts);
    let t = &cal.tangential;
    let tangential = Tangential::new(c(t.half_width), c(t.scale_factor), c(t.bias), c(cal.radius))?
        .with_noise(NoiseScale::Calibrated(c(t.sigma)))?
        .with_options(opts);
    Ok(Estimators { gyro, encoder, centripetal, tangential })
}

/// The fit options a stream in `T` runs with: the core's defaults and its solver tolerance
/// for the precision ([`Options::for_precision`]).
pub fn stream_options<T: Real>() -> FitOptions<T> {
    FitOptions::new().with_solver(Options::for_precision())
}

/// The stream configuration of `cal` in `T`: its estimators ([`stream_options`]) and its
/// budgets, encoder timestamps in ticks of `encoder_tick_period` s, tangential samples
/// `tangential_period` s apart.
///
/// # Errors
/// The core's error for an invalid calibrated value.
pub fn stream_config<T: Real>(
    cal: &Calibration,
    encoder_tick_period: f64,
    tangential_period: f64,
) -> Result<StreamConfig<T, MIXTURE>, CoreError> {
    let e = estimators::<T>(cal, stream_options())?;
    let mut cfg = StreamConfig::new(
        e.gyro,
        e.encoder,
        T::cst(encoder_tick_period),
        e.centripetal,
        e.tangential,
        T::cst(tangential_period),
    );
    cfg.policy = Policy::new(cal.budgets()?.cast());
    Ok(cfg)
}

/// One tick of a stream, in `f64` whatever its precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// Fused rate, rad/s.
    pub rate: f64,
    /// Its variance, (rad/s)^2.
    pub variance: f64,
    /// Sensors used.
    pub used: usize,
    /// Consistency statistic.
    pub chi2: f64,
    /// The gyro + encoder pilot (NaN without one).
    pub pilot: f64,
    /// Normalised weights.
    pub weights: PerSensor<f64>,
    /// Each sensor's rate and variance (the tangential one integrated), when it has one.
    pub sensors: PerSensor<Option<(f64, f64)>>,
    /// Which estimators solved on this tick.
    pub solved: PerSensor<bool>,
}

impl Tick {
    fn of<T: Real>(e: &StreamEstimate<T>) -> Self {
        let f = Real::to_f64;
        Self {
            rate: f(e.rate),
            variance: f(e.variance),
            used: e.used,
            chi2: f(e.chi2),
            pilot: e.pilot.map_or(f64::NAN, f),
            weights: e.weights.map(f),
            sensors: PerSensor {
                gyro: e.gyro.map(|g| (f(g.value), f(g.variance))),
                encoder: e.encoder.map(|g| (f(g.rate.value), f(g.rate.variance))),
                centripetal: e.centripetal.map(|g| (f(g.rate.value), f(g.rate.variance))),
                tangential: e.tangential.map(|g| (f(g.rate), f(g.variance))),
            },
            solved: e.solved,
        }
    }
}

/// What a stream does, whatever its precision and window length.
trait Fusion: Send + Sync {
    fn push_gyro(&mut self, y: f64) -> Result<(), CoreError>;
    fn push_encoder(&mut self, tick: i64, count: i64) -> Result<(), CoreError>;
    fn push_centripetal(&mut self, y: f64) -> Result<(), CoreError>;
    fn push_tangential(&mut self, y: f64) -> Result<(), CoreError>;
    fn start_integration(&mut self, rate: f64, variance: f64) -> Result<(), CoreError>;
    fn stop_integration(&mut self);
    fn reset(&mut self);
    fn update(&mut self) -> Result<Tick, CoreError>;
}

impl<T: Real + Send + Sync, const N: usize> Fusion for StreamingFusion<T, N, MIXTURE> {
    fn push_gyro(&mut self, y: f64) -> Result<(), CoreError> {
        StreamingFusion::push_gyro(self, T::cst(y))
    }
    fn push_encoder(&mut self, tick: i64, count: i64) -> Result<(), CoreError> {
        StreamingFusion::push_encoder(self, tick, count)
    }
    fn push_centripetal(&mut self, y: f64) -> Result<(), CoreError> {
        StreamingFusion::push_centripetal(self, T::cst(y))
    }
    fn push_tangential(&mut self, y: f64) -> Result<(), CoreError> {
        StreamingFusion::push_tangential(self, T::cst(y))
    }
    fn start_integration(&mut self, rate: f64, variance: f64) -> Result<(), CoreError> {
        StreamingFusion::start_integration(self, T::cst(rate), T::cst(variance))
    }
    fn stop_integration(&mut self) {
        StreamingFusion::stop_integration(self);
    }
    fn reset(&mut self) {
        StreamingFusion::reset(self);
    }
    fn update(&mut self) -> Result<Tick, CoreError> {
        StreamingFusion::update(self).map(Tick::of)
    }
}

/// The precision a stream computes in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// `f32`, as an MCU with a single-precision FPU runs it.
    F32,
    /// `f64`.
    F64,
}

/// A [`StreamingFusion`] whose window length (one of [`WINDOWS`]) and precision are chosen at
/// run time, built from a calibration; every value in and out is `f64` (an `f32` stream
/// rounds each sample to `f32` first, as the MCU receives it).
pub struct DynStream {
    inner: Box<dyn Fusion>,
    window: usize,
    precision: Precision,
}

impl std::fmt::Debug for DynStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DynStream")
            .field("window", &self.window)
            .field("precision", &self.precision)
            .finish_non_exhaustive()
    }
}

macro_rules! boxed {
    ($t:ty, $cfg:expr, $n:expr, $($w:literal),*) => {
        match $n {
            $($w => Some(Box::new(StreamingFusion::<$t, $w, MIXTURE>::new($cfg)) as Box<dyn Fusion>),)*
            _ => None,
        }
    };
}

impl DynStream {
    /// A stream of `window` samples per sensor in `precision`, for the calibration `cal`.
    ///
    /// # Errors
    /// A message naming `window` when it is not one of [`WINDOWS`], or the calibration's
    /// error.
    pub fn new(
        cal: &Calibration,
        window: usize,
        precision: Precision,
        encoder_tick_period: f64,
        tangential_period: f64,
    ) -> Result<Self, String> {
        let err = |e: CoreError| format!("calibration: {e}");
        let inner = match precision {
            Precision::F32 => {
                let cfg = stream_config::<f32>(cal, encoder_tick_period, tangential_period)
                    .map_err(err)?;
                boxed!(f32, cfg, window, 8, 16, 32, 64, 128, 256, 512, 1024)
            }
            Precision::F64 => {
                let cfg = stream_config::<f64>(cal, encoder_tick_period, tangential_period)
                    .map_err(err)?;
                boxed!(f64, cfg, window, 8, 16, 32, 64, 128, 256, 512, 1024)
            }
        };
        let inner = inner
            .ok_or_else(|| format!("window must be one of {WINDOWS:?} samples, got {window}"))?;
        Ok(Self { inner, window, precision })
    }

    /// The window length, samples.
    pub fn window(&self) -> usize {
        self.window
    }

    /// The precision.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// Appends a gyro sample (output units).
    ///
    /// # Errors
    /// The stream's error (a non-finite sample).
    pub fn push_gyro(&mut self, y: f64) -> Result<(), CoreError> {
        self.inner.push_gyro(y)
    }

    /// Appends an encoder sample (timestamp in timer ticks, absolute count).
    ///
    /// # Errors
    /// The stream's error (a timestamp not after the previous one).
    pub fn push_encoder(&mut self, tick: i64, count: i64) -> Result<(), CoreError> {
        self.inner.push_encoder(tick, count)
    }

    /// Appends a centripetal accelerometer sample.
    ///
    /// # Errors
    /// The stream's error.
    pub fn push_centripetal(&mut self, y: f64) -> Result<(), CoreError> {
        self.inner.push_centripetal(y)
    }

    /// Appends a tangential accelerometer sample (kept while an integration runs).
    ///
    /// # Errors
    /// The stream's error (a full block).
    pub fn push_tangential(&mut self, y: f64) -> Result<(), CoreError> {
        self.inner.push_tangential(y)
    }

    /// Starts integrating the tangential accelerometer from a known rate.
    ///
    /// # Errors
    /// The stream's error.
    pub fn start_integration(&mut self, rate: f64, variance: f64) -> Result<(), CoreError> {
        self.inner.start_integration(rate, variance)
    }

    /// Stops the tangential integration.
    pub fn stop_integration(&mut self) {
        self.inner.stop_integration();
    }

    /// Empties every window.
    pub fn reset(&mut self) {
        self.inner.reset();
    }

    /// One control tick.
    ///
    /// # Errors
    /// The stream's error (windows not yet full, no usable sensor).
    pub fn update(&mut self) -> Result<Tick, CoreError> {
        self.inner.update()
    }
}

/// A replay's timing: the control rate and the encoder's capture timer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Control ticks per second.
    pub control_hz: f64,
    /// Seconds per encoder timestamp tick.
    pub encoder_tick_period: f64,
}

/// A replayed tick: its time (its end, s) and the stream's result.
pub type TickAt = (f64, Result<Tick, CoreError>);

/// The control tick of a sample at `t` seconds.
fn tick_of(t: f64, hz: f64) -> i64 {
    (t * hz + 1e-9).floor() as i64
}

/// Replays `rec` through `stream`, one `update` per control tick from the recording's first
/// sample to its last: the tick's time (its end, s) and result (`Err` while the windows fill
/// or when no sensor offers a rate). Samples are pushed at the tick of their time, in the
/// order gyro, encoder, centripetal, tangential within a tick.
///
/// # Errors
/// A message for an invalid timing or a sample the stream refuses (naming the sensor and
/// the sample's time).
pub fn replay(
    rec: &Recording,
    stream: &mut DynStream,
    timing: Timing,
) -> Result<Vec<TickAt>, String> {
    let Timing { control_hz: hz, encoder_tick_period: period } = timing;
    if !(hz.is_finite() && hz > 0.0) {
        return Err(format!("control_hz must be positive and finite, got {hz}"));
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(format!("encoder_tick_period must be positive and finite, got {period}"));
    }
    let streams =
        [rec.gyro.times(), rec.encoder.times(), rec.centripetal.times(), rec.tangential.times()];
    let first = streams.iter().filter_map(|t| t.first()).fold(f64::INFINITY, |a, &b| a.min(b));
    let last = streams.iter().filter_map(|t| t.last()).fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    if !first.is_finite() {
        return Ok(Vec::new());
    }
    let (k0, k1) = (tick_of(first, hz), tick_of(last, hz));
    let mut cur = [0_usize; 4];
    let mut out = Vec::with_capacity(usize::try_from(k1 - k0 + 1).unwrap_or(0));
    let refused = |what: &str, t: f64, e: CoreError| format!("{what} sample at {t} s: {e}");
    for k in k0..=k1 {
        let due = |times: &[f64], i: usize| times.get(i).is_some_and(|&t| tick_of(t, hz) <= k);
        while due(rec.gyro.times(), cur[0]) {
            let (t, y) = (rec.gyro.times()[cur[0]], rec.gyro.values()[cur[0]]);
            stream.push_gyro(y).map_err(|e| refused("gyro", t, e))?;
            cur[0] += 1;
        }
        while due(rec.encoder.times(), cur[1]) {
            let (t, c) = (rec.encoder.times()[cur[1]], rec.encoder.values()[cur[1]]);
            let tick = (t / period).round() as i64;
            stream.push_encoder(tick, c).map_err(|e| refused("encoder", t, e))?;
            cur[1] += 1;
        }
        while due(rec.centripetal.times(), cur[2]) {
            let (t, y) = (rec.centripetal.times()[cur[2]], rec.centripetal.values()[cur[2]]);
            stream.push_centripetal(y).map_err(|e| refused("centripetal", t, e))?;
            cur[2] += 1;
        }
        while due(rec.tangential.times(), cur[3]) {
            let (t, y) = (rec.tangential.times()[cur[3]], rec.tangential.values()[cur[3]]);
            stream.push_tangential(y).map_err(|e| refused("tangential", t, e))?;
            cur[3] += 1;
        }
        out.push(((k + 1) as f64 / hz, stream.update()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::study_calibration;
    use crate::{Motion, Scenario, Simulator, StandProfile};

    #[test]
    fn a_replay_in_f64_is_the_stream_pushed_by_hand() {
        let profile = StandProfile::default();
        let cal = study_calibration(&profile, Scenario::WithSystematic, 3).unwrap();
        let motion = Motion::Constant { rate: 0.3, duration: 0.2 };
        let rec = Simulator::new(&profile, &motion, Scenario::WithSystematic, 5)
            .unwrap()
            .record(0.2)
            .unwrap();
        let timing = Timing { control_hz: 1000.0, encoder_tick_period: 1e-8 };
        let mut s = DynStream::new(&cal, 64, Precision::F64, 1e-8, 2e-3).unwrap();
        let ticks = replay(&rec, &mut s, timing).unwrap();
        let ok: Vec<&Tick> = ticks.iter().filter_map(|(_, r)| r.as_ref().ok()).collect();
        assert!(ok.len() > 100, "{} ticks with a rate", ok.len());
        let last = ok.last().unwrap();
        assert!((last.rate - 0.3).abs() < 5.0 * last.variance.sqrt(), "{last:?}");
        // the same stream, built directly, pushed sample by sample
        let mut direct = StreamingFusion::<f64, 64, MIXTURE>::new(
            stream_config::<f64>(&cal, 1e-8, 2e-3).unwrap(),
        );
        let mut again = Vec::new();
        let mut cur = [0_usize; 3];
        for (i, &(t_end, _)) in ticks.iter().enumerate() {
            let k = (t_end * 1000.0).round() as i64 - 1;
            let due = |ts: &[f64], j: usize| ts.get(j).is_some_and(|&t| tick_of(t, 1000.0) <= k);
            while due(rec.gyro.times(), cur[0]) {
                direct.push_gyro(rec.gyro.values()[cur[0]]).unwrap();
                cur[0] += 1;
            }
            while due(rec.encoder.times(), cur[1]) {
                let t = rec.encoder.times()[cur[1]];
                direct
                    .push_encoder((t / 1e-8).round() as i64, rec.encoder.values()[cur[1]])
                    .unwrap();
                cur[1] += 1;
            }
            while due(rec.centripetal.times(), cur[2]) {
                direct.push_centripetal(rec.centripetal.values()[cur[2]]).unwrap();
                cur[2] += 1;
            }
            again.push((i, direct.update().map(Tick::of)));
        }
        for ((_, a), (_, b)) in ticks.iter().zip(&again) {
            assert_eq!(a, b);
        }
        assert!(DynStream::new(&cal, 100, Precision::F64, 1e-8, 2e-3).unwrap_err().contains("100"));
    }

    #[test]
    fn f32_follows_f64_within_a_few_hundredths_of_a_standard_error() {
        let profile = StandProfile::default();
        let cal = study_calibration(&profile, Scenario::RandomOnly, 4).unwrap();
        let motion = Motion::Constant { rate: 0.5, duration: 0.3 };
        let rec = Simulator::new(&profile, &motion, Scenario::RandomOnly, 6)
            .unwrap()
            .record(0.3)
            .unwrap();
        let timing = Timing { control_hz: 1000.0, encoder_tick_period: 1e-8 };
        let run = |p| {
            let mut s = DynStream::new(&cal, 128, p, 1e-8, 2e-3).unwrap();
            replay(&rec, &mut s, timing).unwrap()
        };
        let (a, b) = (run(Precision::F32), run(Precision::F64));
        let mut worst: f64 = 0.0;
        for ((_, x), (_, y)) in a.iter().zip(&b) {
            if let (Ok(x), Ok(y)) = (x, y) {
                worst = worst.max((x.rate - y.rate).abs() / y.variance.sqrt());
            }
        }
        // the firmware's check allows 0.05 standard errors between f32 and f64
        assert!(worst < 0.05, "f32 off by {worst} se");
    }
}
