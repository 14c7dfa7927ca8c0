//! Every per-sensor estimator (Gyro, Encoder, Centripetal, Tangential, UniformGaussLocation)
//! on arbitrary windows and parameters (NaN, infinities, zero, negative, subnormal, huge), in
//! f32 and f64, cold, from arbitrary warm starts, and chained (the next window warm from the
//! last `Ok`), with arbitrary fit and solver options.
//!
//! Asserted, as the core documents it (core README, `Estimate::checked`): no call panics, and
//! every `Ok` estimate has a finite value and a finite, positive variance; the tangential
//! `RateIntegrator` keeps a finite rate and variance whatever it is fed (`advance` refuses an
//! overflow and leaves the integrator unchanged).
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use ratefuse_core::estimate::VarianceSource;
use ratefuse_core::{
    Centripetal, Encoder, EncoderEstimate, EncoderSample, Error, Estimate, FitOptions, Flags,
    GaussMixture, Gyro, Method, NoiseScale, Options, RateIntegrator, Report, Start, Tangential,
    UniformGaussLocation,
};
use ratefuse_fuzz::{FuzzReal, Num, assert_ok_estimate};

/// Longest window tried (the estimators are O(N) per iteration; longer only slows the fuzzer).
const MAX_LEN: usize = 256;

#[derive(Arbitrary, Debug)]
enum Noise {
    Estimated,
    Calibrated(Num),
    Known(Num),
}

impl Noise {
    fn get<T: FuzzReal>(&self) -> NoiseScale<T> {
        match *self {
            Noise::Estimated => NoiseScale::Estimated,
            Noise::Calibrated(s) => NoiseScale::Calibrated(s.get()),
            Noise::Known(s) => NoiseScale::Known(s.get()),
        }
    }
}

/// Fit and solver options; the builders replace out-of-range values by defaults, so any
/// value may be passed.
#[derive(Arbitrary, Debug)]
struct Opts {
    bfgs: bool,
    small_window: u8,
    floor_ratio: Option<Num>,
    max_correlation: Option<Num>,
    grouping: bool,
    max_iterations: Option<u8>,
    max_line_search: Option<u8>,
    tol_decrement: Option<Num>,
    max_step: Option<Num>,
    final_step: bool,
}

impl Opts {
    fn get<T: FuzzReal>(&self) -> FitOptions<T> {
        let mut s = Options::new().with_final_step(self.final_step);
        if let Some(n) = self.max_iterations {
            s = s.with_max_iterations(usize::from(n)).unwrap_or(s);
        }
        if let Some(n) = self.max_line_search {
            s = s.with_max_line_search(usize::from(n)).unwrap_or(s);
        }
        if let Some(t) = self.tol_decrement {
            s = s.with_tol_decrement(t.get()).unwrap_or(s);
        }
        if let Some(t) = self.max_step {
            s = s.with_max_step(t.get()).unwrap_or(s);
        }
        let mut o = FitOptions::new()
            .with_solver(s)
            .with_method(if self.bfgs { Method::Bfgs } else { Method::Newton })
            .with_small_window(usize::from(self.small_window))
            .with_grouping(self.grouping);
        if let Some(r) = self.floor_ratio {
            o = o.with_scale_floor_ratio(r.get()).unwrap_or(o);
        }
        if let Some(r) = self.max_correlation {
            o = o.with_max_correlation(r.get()).unwrap_or(o);
        }
        o
    }
}

/// A window of sensor output.
#[derive(Arbitrary, Debug)]
enum Window {
    /// Any numbers.
    Raw(Vec<Num>),
    /// On the output grid `base + k 2d` of a digital sensor (what grouping looks for).
    Grid { base: Num, ks: Vec<i8> },
    /// `c + s u / 128`: continuous data of any location and spread.
    Affine { c: Num, s: Num, u: Vec<i8> },
    /// One value repeated (a collapsed noise scale).
    Constant(Num, u8),
}

impl Window {
    fn get<T: FuzzReal>(&self, d: T) -> Vec<T> {
        let mut y: Vec<T> = match self {
            Window::Raw(v) => v.iter().map(|x| x.get()).collect(),
            Window::Grid { base, ks } => {
                let b: T = base.get();
                ks.iter().map(|&k| b + T::cst(f64::from(k)) * (d + d)).collect()
            }
            Window::Affine { c, s, u } => {
                let (c, s): (T, T) = (c.get(), s.get());
                u.iter().map(|&k| c + s * T::cst(f64::from(k) / 128.0)).collect()
            }
            Window::Constant(v, n) => vec![v.get(); usize::from(*n)],
        };
        y.truncate(MAX_LEN);
        y
    }
}

/// Encoder data.
#[derive(Arbitrary, Debug)]
enum EncData {
    /// Arbitrary times (optionally sorted) and counts.
    Raw { times: Vec<Num>, counts: Vec<i64>, sorted: bool },
    /// A line: tick `t0 + i dt`, count `c0 + round(i slope) + jitter_i`, in wrapping i64.
    Line { t0: i64, dt: i32, c0: i64, slope: Num, jitter: Vec<i8> },
}

#[derive(Arbitrary, Debug)]
enum Sensor {
    Location {
        d: Num,
    },
    Gyro {
        d: Num,
        m: Num,
        b: Num,
    },
    Centripetal {
        d: Num,
        m: Num,
        b: Num,
        r: Num,
        pilot: Option<Num>,
    },
    Tangential {
        d: Num,
        m: Num,
        b: Num,
        r: Num,
        start: (Num, Num),
        duration: Num,
    },
    Encoder {
        mixture: Option<Vec<(Num, Num, Num)>>,
        counts_per_rad: Num,
        period: Num,
        data: EncData,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    f32: bool,
    sensor: Sensor,
    noise: Noise,
    opts: Opts,
    window: Window,
    /// An arbitrary warm start `(value, noise_scale)`.
    warm: Option<(Num, Num)>,
    /// Chain: the window without its oldest sample, warm from the `Ok` of the first.
    chain: bool,
}

fuzz_target!(|input: Input| {
    if input.f32 {
        run::<f32>(&input);
    } else {
        run::<f64>(&input);
    }
});

/// An estimate with an arbitrary value and noise scale, the rest plausible: what a caller's
/// stale or corrupted previous estimate could look like.
fn warm_estimate<T: FuzzReal>(warm: Option<(Num, Num)>) -> Option<Estimate<T>> {
    let (v, s) = warm?;
    Some(Estimate {
        value: v.get(),
        variance: T::one(),
        variance_source: VarianceSource::Observed,
        noise_scale: s.get(),
        log_likelihood: T::zero(),
        samples: 10,
        report: Report::not_run(),
        flags: Flags::default(),
    })
}

fn run<T: FuzzReal>(input: &Input) {
    let noise = input.noise.get::<T>();
    let opts = input.opts.get::<T>();
    let warm = warm_estimate::<T>(input.warm);
    match &input.sensor {
        Sensor::Location { d } => {
            let Ok(l) = UniformGaussLocation::new(d.get::<T>()) else { return };
            let Ok(l) = l.with_noise(noise) else { return };
            let l = l.with_options(opts);
            let y = input.window.get(l.half_width());
            let start = warm.map(|w| Start { location: w.value, sigma: Some(w.noise_scale) });
            let _ = l.expected_variance(l.half_width(), y.len());
            if let Ok(e) = l.fit(&y, start) {
                assert_ok_estimate("location", &e);
                if input.chain && !y.is_empty() {
                    let s = Start { location: e.value, sigma: Some(e.noise_scale) };
                    if let Ok(e2) = l.fit(&y[1..], Some(s)) {
                        assert_ok_estimate("location chained", &e2);
                    }
                }
            }
        }
        Sensor::Gyro { d, m, b } => {
            let Ok(g) = Gyro::new(d.get::<T>(), m.get(), b.get()) else { return };
            let Ok(g) = g.with_noise(noise) else { return };
            let g = g.with_options(opts);
            let y = input.window.get(g.location().half_width());
            let _ = g.crlb(T::one(), y.len());
            if let Ok(e) = g.estimate(&y, warm.as_ref()) {
                assert_ok_estimate("gyro", &e);
                if input.chain && !y.is_empty() {
                    if let Ok(e2) = g.estimate(&y[1..], Some(&e)) {
                        assert_ok_estimate("gyro chained", &e2);
                    }
                }
            }
        }
        Sensor::Centripetal { d, m, b, r, pilot } => {
            let c = Centripetal::new(d.get::<T>(), m.get(), b.get(), r.get());
            let Ok(c) = c else { return };
            let Ok(c) = c.with_noise(noise) else { return };
            let c = c.with_options(opts);
            let y = input.window.get(c.location().half_width());
            let pilot = pilot.map(|p| p.get::<T>());
            if let Ok(e) = c.estimate(&y, pilot, None) {
                assert_ok_estimate("centripetal rate", &e.rate);
                assert_ok_estimate("centripetal acceleration", &e.acceleration);
                // warm from an arbitrary start: the same estimate with its acceleration replaced
                let mut w = e;
                if let Some(a) = warm {
                    w.acceleration.value = a.value;
                    w.acceleration.noise_scale = a.noise_scale;
                }
                let y2 = if input.chain && !y.is_empty() { &y[1..] } else { &y[..] };
                if let Ok(e2) = c.estimate(y2, pilot, Some(&w)) {
                    assert_ok_estimate("centripetal rate (warm)", &e2.rate);
                    assert_ok_estimate("centripetal acceleration (warm)", &e2.acceleration);
                }
            }
        }
        Sensor::Tangential { d, m, b, r, start, duration } => {
            let t = Tangential::new(d.get::<T>(), m.get(), b.get(), r.get());
            let Ok(t) = t else { return };
            let Ok(t) = t.with_noise(noise) else { return };
            let t = t.with_options(opts);
            let y = input.window.get(t.location().half_width());
            let mut integ = RateIntegrator::new(start.0.get::<T>(), start.1.get()).ok();
            let mut feed = |e: &Estimate<T>| {
                if let Some(i) = integ.as_mut() {
                    let _ = i.advance(e, duration.get());
                    // `advance` refuses what would overflow and leaves the integrator unchanged
                    assert!(
                        i.rate().finite() && i.variance().finite() && i.elapsed().finite(),
                        "integrator not finite: {i:?}"
                    );
                }
            };
            if let Some(w) = warm.as_ref() {
                feed(w);
            }
            if let Ok(e) = t.estimate(&y, warm.as_ref()) {
                assert_ok_estimate("tangential", &e);
                feed(&e);
                if input.chain && !y.is_empty() {
                    if let Ok(e2) = t.estimate(&y[1..], Some(&e)) {
                        assert_ok_estimate("tangential chained", &e2);
                        feed(&e2);
                    }
                }
            }
        }
        Sensor::Encoder { mixture, counts_per_rad, period, data } => {
            encoder::<T>(input, mixture.as_deref(), *counts_per_rad, *period, data, noise, opts);
        }
    }
}

/// The encoder's three entry points on the same data, cold and chained.
fn encoder<T: FuzzReal>(
    input: &Input,
    mixture: Option<&[(Num, Num, Num)]>,
    counts_per_rad: Num,
    period: Num,
    data: &EncData,
    noise: NoiseScale<T>,
    opts: FitOptions<T>,
) {
    // the calibrated mixture of crates/core/tests/robustness.rs, or an arbitrary normalised one
    let mix = match mixture {
        None => GaussMixture::<T, 5>::new(
            &[T::cst(0.25), T::cst(0.45), T::cst(0.30)],
            &[T::cst(-10.0), T::zero(), T::cst(14.0)],
            &[T::cst(4.0), T::cst(3.5), T::cst(5.0)],
        ),
        Some(c) => {
            let w: Vec<T> = c.iter().map(|x| x.0.get::<T>().abs()).collect();
            let total = w.iter().fold(T::zero(), |s, v| s + *v);
            let w: Vec<T> = w.iter().map(|v| *v / total).collect();
            let mu: Vec<T> = c.iter().map(|x| x.1.get()).collect();
            let s: Vec<T> = c.iter().map(|x| x.2.get()).collect();
            GaussMixture::new(&w, &mu, &s)
        }
    };
    let Ok(mix) = mix else { return };
    let Ok(enc) = Encoder::new(mix, counts_per_rad.get::<T>()) else { return };
    let Ok(enc) = enc.with_noise(noise) else { return };
    let enc = enc.with_options(opts);
    let _ = enc.information();

    let (ticks, counts): (Vec<i64>, Vec<i64>) = match data {
        EncData::Raw { times, counts, .. } => {
            // ticks from the times' bits keep the arbitrary order and spacing
            let t = times.iter().map(|x| x.get::<f64>() as i64).collect();
            (t, counts.clone())
        }
        EncData::Line { t0, dt, c0, slope, jitter } => {
            let s = slope.get::<f64>();
            jitter
                .iter()
                .enumerate()
                .map(|(i, &j)| {
                    let i = i as i64;
                    let c = (i as f64 * s).round() as i64; // saturating cast
                    (
                        t0.wrapping_add(i.wrapping_mul(i64::from(*dt))),
                        c0.wrapping_add(c).wrapping_add(i64::from(j)),
                    )
                })
                .unzip()
        }
    };
    let mut times: Vec<T> = match data {
        EncData::Raw { times, .. } => times.iter().map(|x| x.get()).collect(),
        EncData::Line { .. } => ticks.iter().map(|&k| T::cst(k as f64 * 1e-6)).collect(),
    };
    if let EncData::Raw { sorted: true, .. } = data {
        // total_cmp: a total order with NaN in it (partial_cmp is not, and sort may panic)
        times.sort_by(|a, b| a.to_f64().total_cmp(&b.to_f64()));
    }
    let n = MAX_LEN.min(times.len()).min(counts.len());
    let (times, ticks, counts) = (&times[..n], &ticks[..n], &counts[..n]);
    let _ = enc.crlb(T::one(), times);

    let chain = input.chain;
    check_encoder("encoder", chain, |k, w| enc.estimate(&times[k..], &counts[k..], w));
    check_encoder("encoder (ticks)", chain, |k, w| {
        enc.estimate_ticks(&ticks[k..], period.get(), &counts[k..], w)
    });
    let samples: Vec<EncoderSample<T>> =
        times.iter().zip(counts).map(|(&time, &count)| EncoderSample { time, count }).collect();
    check_encoder("encoder (samples)", chain, |k, w| enc.estimate_samples(&samples[k..], w));

    // the sliding solve: the window less its newest sample, then advanced by one with the
    // oldest as the departure (consistent), or the newest (inconsistent: refused, not a panic)
    if chain && n >= 2 {
        let p = period.get::<T>();
        if let Ok(s) = enc.slide_ticks(&ticks[..n - 1], p, &counts[..n - 1], None) {
            assert_ok_estimate("encoder (slide)", &s.estimate.rate);
            for (lt, lc) in [(&ticks[..1], &counts[..1]), (&ticks[n - 1..], &counts[n - 1..])] {
                if let Ok(s2) = enc.slide_ticks(&ticks[1..], p, &counts[1..], Some((&s, lt, lc))) {
                    assert_ok_estimate("encoder (slide)", &s2.estimate.rate);
                }
            }
        }
    }
}

/// `fit(k, warm)` fits the window without its `k` oldest samples: cold on all of it, then
/// (with `chain`) warm from that `Ok` on all but the oldest.
fn check_encoder<T: FuzzReal>(
    what: &str,
    chain: bool,
    fit: impl Fn(usize, Option<&EncoderEstimate<T>>) -> Result<EncoderEstimate<T>, Error>,
) {
    if let Ok(e) = fit(0, None) {
        assert_ok_estimate(what, &e.rate);
        // an Ok needs at least two samples, so skipping one is in range
        if chain && let Ok(e2) = fit(1, Some(&e)) {
            assert_ok_estimate(what, &e2.rate);
        }
    }
}
