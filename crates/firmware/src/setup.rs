//! What the firmware and its build script share: the stand's constants, the stream built from
//! them (in `f32` on the MCU, in `f64` on the host), and the per-tick push schedule. The build
//! script includes this file too (`#[path]`), so the host reference runs exactly this code.

use ratefuse_core::estimate::{FitOptions, NoiseScale};
use ratefuse_core::harmonics::MAX_HARMONICS;
use ratefuse_core::stream::{StreamConfig, StreamingFusion};
use ratefuse_core::{
    Budgets, Centripetal, Compensation, Encoder, Error, GaussMixture, Gyro, Harmonic, Options,
    Real, Reason, Tangential,
};

/// Samples per window (every sensor).
pub const N: usize = 128;
/// Capacity of the encoder's error mixture.
pub const R: usize = 5;

/// The stream the firmware runs.
pub type Stream<T> = StreamingFusion<T, N, R>;

/// A uniform + Gaussian sensor as calibrated (output units).
#[derive(Clone, Copy, Debug)]
pub struct Ug {
    /// Half the output step `d`.
    pub half_width: f64,
    /// Noise `sigma`.
    pub sigma: f64,
    /// Scale factor `M`.
    pub scale_factor: f64,
    /// Bias `b`.
    pub bias: f64,
}

/// Everything the estimators are told about the stand (from its calibration).
#[derive(Clone, Copy, Debug)]
pub struct Constants {
    /// The gyro.
    pub gyro: Ug,
    /// The centripetal accelerometer.
    pub centripetal: Ug,
    /// The tangential accelerometer.
    pub tangential: Ug,
    /// Radius of the accelerometers, m.
    pub radius: f64,
    /// Encoder counts per radian.
    pub counts_per_rad: f64,
    /// Components of the encoder's mixture in use (at most `R`).
    pub mixture_len: usize,
    /// Mixture weights.
    pub weights: [f64; R],
    /// Mixture means, counts.
    pub means: [f64; R],
    /// Mixture standard deviations, counts.
    pub sigmas: [f64; R],
    /// Seconds per encoder timestamp tick.
    pub encoder_tick_period: f64,
    /// Seconds between tangential samples.
    pub tangential_period: f64,
    /// The encoder counts' information about the line per sample (counts^-2): its
    /// count-quantisation variance floor.
    pub encoder_count_information: f64,
    /// Whether the encoder's counts are fitted under the exact count law (the calibration's
    /// `encoder.counting`: the mixture is the reading's continuous error).
    pub encoder_counting: bool,
    /// The systematic budgets, in rate units (the calibration's `budgets()`).
    pub budgets: Budgets<f64>,
    /// The encoder's calibrated periodic angle errors (the calibration's `encoder.harmonics`,
    /// measured by a constant-rate run of the stand): `(order, sin, cos)`, rad, the first
    /// `harmonics_len` in use. The encoder subtracts them from its counts.
    pub harmonics: [(u64, f64, f64); MAX_HARMONICS],
    /// Harmonics in use (at most `MAX_HARMONICS`).
    pub harmonics_len: usize,
    /// Encoder counts per revolution (the harmonics' phase is formed from the count modulo it).
    pub counts_per_revolution: u64,
    /// The encoder's count at zero scale angle.
    pub count_offset: i64,
}

fn cst<T: Real>(x: f64) -> T {
    T::cst(x)
}

/// The stream's configuration in `T`, built the way the host's `Pipeline::new` builds its
/// estimators (calibrated noise scales, the core's default fit options, the encoder's count
/// floor and harmonic compensation, the policy with the calibration's budgets). build.rs
/// checks that it equals `ratefuse_sim::replay::stream_config` of the calibration it exports
/// (data/calibration.toml), the configuration `ratefuse.Stream` builds in Python.
///
/// # Errors
/// The core's error for an invalid constant.
pub fn config<T: Real>(c: &Constants) -> Result<StreamConfig<T, R>, Error> {
    let opts = FitOptions::<T>::new().with_solver(Options::for_precision());
    let ug = |u: &Ug| (cst::<T>(u.half_width), cst::<T>(u.scale_factor), cst::<T>(u.bias));
    let (d, m, b) = ug(&c.gyro);
    let gyro = Gyro::new(d, m, b)?
        .with_noise(NoiseScale::Calibrated(cst(c.gyro.sigma)))?
        .with_options(opts);
    let mut w = [T::zero(); R];
    let mut mu = [T::zero(); R];
    let mut s = [T::one(); R];
    for (i, x) in w.iter_mut().enumerate() {
        *x = cst(c.weights.get(i).copied().unwrap_or(0.0));
    }
    for (i, x) in mu.iter_mut().enumerate() {
        *x = cst(c.means.get(i).copied().unwrap_or(0.0));
    }
    for (i, x) in s.iter_mut().enumerate() {
        *x = cst(c.sigmas.get(i).copied().unwrap_or(1.0));
    }
    let len = c.mixture_len;
    let too_many = Error::invalid("weights", Reason::TooMany);
    let mixture = GaussMixture::<T, R>::new(
        w.get(..len).ok_or(too_many)?,
        mu.get(..len).ok_or(too_many)?,
        s.get(..len).ok_or(too_many)?,
    )?;
    let mut terms = [Harmonic { order: 0, sin: T::zero(), cos: T::zero() }; MAX_HARMONICS];
    for (t, &(order, sin, cos)) in terms.iter_mut().zip(&c.harmonics) {
        *t = Harmonic { order, sin: cst(sin), cos: cst(cos) };
    }
    let terms = terms.get(..c.harmonics_len).ok_or(Error::invalid("harmonics", Reason::TooMany))?;
    let compensation = Compensation::new(terms, c.counts_per_revolution, c.count_offset)?;
    let encoder = Encoder::new(mixture, cst(c.counts_per_rad))?
        .with_noise(NoiseScale::Calibrated(T::one()))?
        .with_options(opts)
        .with_count_information(cst(c.encoder_count_information))?
        .with_counting(c.encoder_counting)
        .with_compensation(compensation);
    let r = cst::<T>(c.radius);
    let (d, m, b) = ug(&c.centripetal);
    let centripetal = Centripetal::new(d, m, b, r)?
        .with_noise(NoiseScale::Calibrated(cst(c.centripetal.sigma)))?
        .with_options(opts);
    let (d, m, b) = ug(&c.tangential);
    let tangential = Tangential::new(d, m, b, r)?
        .with_noise(NoiseScale::Calibrated(cst(c.tangential.sigma)))?
        .with_options(opts);
    Ok(StreamConfig::new(
        gyro,
        encoder,
        cst(c.encoder_tick_period),
        centripetal,
        tangential,
        cst(c.tangential_period),
    )
    .with_budgets(c.budgets.cast()))
}

/// A recording laid out for streaming: each sensor's samples with the control tick at which
/// each arrives.
#[derive(Clone, Copy, Debug)]
pub struct Data<'a> {
    /// Control ticks.
    pub ticks: usize,
    /// Gyro samples and their ticks.
    pub gyro: &'a [f32],
    /// Tick of each gyro sample.
    pub gyro_at: &'a [u16],
    /// Encoder timestamps (timer ticks).
    pub enc_time: &'a [i64],
    /// Encoder absolute counts.
    pub enc_count: &'a [i64],
    /// Tick of each encoder sample.
    pub enc_at: &'a [u16],
    /// Centripetal samples.
    pub cen: &'a [f32],
    /// Tick of each centripetal sample.
    pub cen_at: &'a [u16],
    /// Tangential samples.
    pub tan: &'a [f32],
    /// Tick of each tangential sample.
    pub tan_at: &'a [u16],
}

/// Where the streaming has got to in each sensor's samples.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cursor {
    g: usize,
    e: usize,
    c: usize,
    t: usize,
}

impl Cursor {
    /// Whether every sample of `d` has been pushed.
    pub fn done(&self, d: &Data<'_>) -> bool {
        self.g == d.gyro.len()
            && self.e == d.enc_time.len()
            && self.c == d.cen.len()
            && self.t == d.tan.len()
    }
}

fn due(at: &[u16], i: usize, tick: usize) -> bool {
    at.get(i).is_some_and(|&a| usize::from(a) == tick)
}

/// Pushes every sample that arrives at control tick `tick`.
///
/// # Errors
/// The stream's push error.
// a frame of its own: the pushes' locals are not live below the update (inlined into the
// harness's loop they made its frame 504 B, all of it under every update's stack)
#[inline(never)]
pub fn push_tick<T: Real>(
    s: &mut Stream<T>,
    d: &Data<'_>,
    cur: &mut Cursor,
    tick: usize,
) -> Result<(), Error> {
    while due(d.gyro_at, cur.g, tick) {
        let y = d.gyro.get(cur.g).copied().unwrap_or(f32::NAN);
        s.push_gyro(cst(f64::from(y)))?;
        cur.g += 1;
    }
    while due(d.enc_at, cur.e, tick) {
        let (Some(&t), Some(&c)) = (d.enc_time.get(cur.e), d.enc_count.get(cur.e)) else { break };
        s.push_encoder(t, c)?;
        cur.e += 1;
    }
    while due(d.cen_at, cur.c, tick) {
        let y = d.cen.get(cur.c).copied().unwrap_or(f32::NAN);
        s.push_centripetal(cst(f64::from(y)))?;
        cur.c += 1;
    }
    while due(d.tan_at, cur.t, tick) {
        let y = d.tan.get(cur.t).copied().unwrap_or(f32::NAN);
        s.push_tangential(cst(f64::from(y)))?;
        cur.t += 1;
    }
    Ok(())
}

/// Fields of one tick's reference record.
pub const REF_FIELDS: usize = 11;
/// Index of each field in a reference record: fused rate, variance, then (rate, variance) of
/// gyro, encoder, centripetal, tangential (NaN when absent), then the number of sensors used.
pub mod field {
    /// Fused rate.
    pub const RATE: usize = 0;
    /// Fused variance.
    pub const VAR: usize = 1;
    /// Gyro rate (its variance at +1).
    pub const GYRO: usize = 2;
    /// Encoder rate.
    pub const ENCODER: usize = 4;
    /// Centripetal rate.
    pub const CENTRIPETAL: usize = 6;
    /// Tangential integrated rate.
    pub const TANGENTIAL: usize = 8;
    /// Sensors used.
    pub const USED: usize = 10;
}

/// One tick's result as a reference record (all NaN for a tick whose update failed).
pub fn record<T: Real>(r: &Result<&ratefuse_core::StreamEstimate<T>, Error>) -> [f64; REF_FIELDS] {
    let mut out = [f64::NAN; REF_FIELDS];
    let Ok(e) = r else { return out };
    let pairs = [
        (Some(e.rate), Some(e.variance)),
        (e.gyro.map(|g| g.value), e.gyro.map(|g| g.variance)),
        (e.encoder.map(|g| g.rate.value), e.encoder.map(|g| g.rate.variance)),
        (e.centripetal.map(|g| g.rate.value), e.centripetal.map(|g| g.rate.variance)),
        (e.tangential.map(|g| g.rate), e.tangential.map(|g| g.variance)),
    ];
    for (slot, (v, var)) in out.chunks_exact_mut(2).zip(pairs) {
        if let [a, b] = slot {
            *a = v.map_or(f64::NAN, Real::to_f64);
            *b = var.map_or(f64::NAN, Real::to_f64);
        }
    }
    if let Some(u) = out.get_mut(field::USED) {
        *u = e.used as f64;
    }
    out
}

/// The seed of [`digest`] (FNV-1a's offset basis).
pub const DIGEST_SEED: u64 = 0xcbf2_9ce4_8422_2325;

/// Folds one tick's record into a running digest: FNV-1a over the bits of every field. Two
/// runs with equal digests gave the same bits on every tick (up to a 64-bit collision).
pub fn digest(h: u64, rec: &[f64; REF_FIELDS]) -> u64 {
    let mut h = h;
    for x in rec {
        for b in x.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The known start of the tangential integration: the table is at rest when the recording
/// begins (rate 0, exactly).
pub const INTEGRATION_START: (f64, f64) = (0.0, 0.0);

/// Empties `s` and starts the tangential integration at [`INTEGRATION_START`].
///
/// # Errors
/// The core's error (not expected for the constants above).
pub fn begin<T: Real>(s: &mut Stream<T>) -> Result<(), Error> {
    s.reset();
    s.start_integration(cst(INTEGRATION_START.0), cst(INTEGRATION_START.1))
}
