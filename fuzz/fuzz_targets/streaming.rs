//! The fixed-capacity `Window` (`window.rs`) against a `VecDeque` model, and
//! `StreamingFusion` (`stream.rs`) under arbitrary sequences of pushes (samples, timestamps,
//! counts, NaN, infinities), integration starts and stops, resets and updates, in f32 and f64,
//! with arbitrary estimators and systematic budgets, for windows of 4 and 16 samples.
//!
//! Asserted: nothing panics (the module doc: "Nothing allocates and nothing panics"); the
//! window behaves exactly like a bounded deque (its documented semantics); every `Ok` of
//! `update` carries a finite fused rate, a finite positive variance and finite weights, and
//! every per-sensor estimate in it keeps the estimators' contract (finite value, finite
//! positive variance).
#![no_main]

use std::collections::VecDeque;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use ratefuse_core::fusion::Systematic;
use ratefuse_core::stream::{Budgets, EncoderBudget, TangentialBudget};
use ratefuse_core::{
    Centripetal, Encoder, GaussMixture, Gyro, NoiseScale, StreamConfig, StreamingFusion,
    Tangential, Window,
};
use ratefuse_fuzz::{FuzzReal, Num, assert_ok_estimate, skip_known};

/// One uniform + Gaussian sensor's parameters: half-width, scale factor, bias, and a known
/// noise scale when given.
#[derive(Arbitrary, Debug)]
struct Ug {
    d: Num,
    m: Num,
    b: Num,
    sigma: Option<Num>,
}

#[derive(Arbitrary, Debug)]
struct Config {
    gyro: Ug,
    centripetal: Ug,
    tangential: Ug,
    radius: Num,
    encoder_sigma: Num,
    counts_per_rad: Num,
    tick_period: Num,
    tangential_period: Num,
    /// `(bias, scale, inv_rate)` of the gyro and centripetal budgets (validated; none if not).
    gyro_budget: Option<(Num, Num, Num)>,
    centripetal_budget: Option<(Num, Num, Num)>,
    encoder_budget: Vec<(Num, Num)>,
    tangential_budget: Option<(Num, Num)>,
    fuse_tangential: bool,
}

#[derive(Arbitrary, Debug)]
enum Op {
    Gyro(Num),
    /// An absolute timestamp and count.
    Encoder(i64, i64),
    /// The next encoder sample `dt` ticks and `dc` counts after the last one pushed.
    EncoderStep(u16, i16),
    Centripetal(Num),
    Tangential(Num),
    StartIntegration(Num, Num),
    StopIntegration,
    Reset,
    Update,
    /// One sample of every sensor at once, then an update: how a control loop drives it.
    Tick(Num, u16, i16, Num, Num),
}

#[derive(Arbitrary, Debug)]
enum WinOp {
    Push(i16),
    PushSliding(i16),
    PopOldest,
    Discard(u8),
    Clear,
    Contiguous,
}

#[derive(Arbitrary, Debug)]
struct Input {
    f32: bool,
    long: bool,
    config: Config,
    ops: Vec<Op>,
    window_ops: Vec<WinOp>,
}

fuzz_target!(|input: Input| {
    window_model::<5>(&input.window_ops);
    window_model::<0>(&input.window_ops);
    match (input.f32, input.long) {
        (false, false) => stream::<f64, 4>(&input),
        (false, true) => stream::<f64, 16>(&input),
        (true, false) => stream::<f32, 4>(&input),
        (true, true) => stream::<f32, 16>(&input),
    }
});

/// `Window<_, N>` step by step against a `VecDeque` bounded to `N`.
fn window_model<const N: usize>(ops: &[WinOp]) {
    let mut w = Window::<i16, N>::new();
    let mut model = VecDeque::new();
    for op in ops {
        match *op {
            WinOp::Push(v) => {
                let r = w.push(v);
                if model.len() < N {
                    assert_eq!(r, Ok(()));
                    model.push_back(v);
                } else {
                    assert_eq!(r, Err(v), "push on a full window returns the sample");
                }
            }
            WinOp::PushSliding(v) => {
                let evicted = w.push_sliding(v);
                // N = 0: "the sample itself is returned"
                let expect = if N == 0 {
                    Some(v)
                } else {
                    model.push_back(v);
                    if model.len() > N { model.pop_front() } else { None }
                };
                assert_eq!(evicted, expect);
            }
            WinOp::PopOldest => assert_eq!(w.pop_oldest(), model.pop_front()),
            WinOp::Discard(k) => {
                let k = usize::from(k % 8);
                w.discard_oldest(k);
                model.drain(..k.min(model.len()));
            }
            WinOp::Clear => {
                w.clear();
                model.clear();
            }
            WinOp::Contiguous => {
                let want: Vec<i16> = model.iter().copied().collect();
                assert_eq!(w.make_contiguous(), &want[..]);
            }
        }
        assert_eq!(w.len(), model.len());
        assert_eq!(w.is_empty(), model.is_empty());
        assert_eq!(w.is_full(), model.len() == N);
        assert!(w.iter().copied().eq(model.iter().copied()));
        assert_eq!(w.newest(), model.back());
        for i in 0..=N {
            assert_eq!(w.get(i), model.get(i));
        }
        let (a, b) = w.as_slices();
        assert!(a.iter().chain(b).copied().eq(model.iter().copied()));
    }
}

fn systematic<T: FuzzReal>(b: Option<(Num, Num, Num)>) -> Systematic<T> {
    b.and_then(|(b, s, i)| Systematic::with_inv_rate(b.get(), s.get(), i.get()).ok())
        .unwrap_or_else(Systematic::none)
}

/// The configuration, or `None` when an estimator rejects its parameters.
fn config<T: FuzzReal>(c: &Config) -> Option<StreamConfig<T, 1>> {
    let noise = |s: Option<Num>| s.map_or(NoiseScale::Estimated, |s| NoiseScale::Known(s.get()));
    let g = &c.gyro;
    let gyro = Gyro::new(g.d.get(), g.m.get(), g.b.get()).ok()?.with_noise(noise(g.sigma)).ok()?;
    let r = c.radius.get::<T>();
    let a = &c.centripetal;
    let centripetal = Centripetal::new(a.d.get(), a.m.get(), a.b.get(), r)
        .ok()?
        .with_noise(noise(a.sigma))
        .ok()?;
    let a = &c.tangential;
    let tangential = Tangential::new(a.d.get(), a.m.get(), a.b.get(), r)
        .ok()?
        .with_noise(noise(a.sigma))
        .ok()?;
    let mix = GaussMixture::<T, 1>::gaussian(c.encoder_sigma.get()).ok()?;
    let encoder = Encoder::new(mix, c.counts_per_rad.get()).ok()?;
    let terms: Vec<(T, T)> = c.encoder_budget.iter().map(|(p, a)| (p.get(), a.get())).collect();
    let budgets = Budgets {
        gyro: systematic(c.gyro_budget),
        encoder: EncoderBudget::new(&terms).unwrap_or_else(|_| EncoderBudget::none()),
        centripetal: systematic(c.centripetal_budget),
        // plain fields, no validation: any value is the caller's to give
        tangential: c
            .tangential_budget
            .map_or(TangentialBudget { alpha_bias: T::zero(), scale: T::zero() }, |(b, s)| {
                TangentialBudget { alpha_bias: b.get(), scale: s.get() }
            }),
    };
    let mut cfg = StreamConfig::new(
        gyro,
        encoder,
        c.tick_period.get(),
        centripetal,
        tangential,
        c.tangential_period.get(),
    )
    .with_budgets(budgets);
    cfg.fuse_tangential = c.fuse_tangential;
    Some(cfg)
}

fn stream<T: FuzzReal, const N: usize>(input: &Input) {
    let Some(cfg) = config::<T>(&input.config) else { return };
    let mut f = StreamingFusion::<T, N, 1>::new(cfg);
    let mut last = (0_i64, 0_i64);
    // every push may be refused (Err); none may panic
    let encoder_step =
        |f: &mut StreamingFusion<T, N, 1>, last: &mut (i64, i64), dt: u16, dc: i16| {
            let next = (last.0.wrapping_add(i64::from(dt)), last.1.wrapping_add(i64::from(dc)));
            if f.push_encoder(next.0, next.1).is_ok() {
                *last = next;
            }
        };
    for op in input.ops.iter().take(512) {
        match *op {
            Op::Gyro(y) => {
                let _ = f.push_gyro(y.get());
            }
            Op::Encoder(t, c) => {
                if f.push_encoder(t, c).is_ok() {
                    last = (t, c);
                }
            }
            Op::EncoderStep(dt, dc) => encoder_step(&mut f, &mut last, dt, dc),
            Op::Centripetal(y) => {
                let _ = f.push_centripetal(y.get());
            }
            Op::Tangential(y) => {
                let _ = f.push_tangential(y.get());
            }
            Op::StartIntegration(r, v) => {
                let _ = f.start_integration(r.get(), v.get());
            }
            Op::StopIntegration => f.stop_integration(),
            Op::Reset => f.reset(),
            Op::Update => update(&mut f),
            Op::Tick(g, dt, dc, c, t) => {
                let _ = f.push_gyro(g.get());
                encoder_step(&mut f, &mut last, dt, dc);
                let _ = f.push_centripetal(c.get());
                let _ = f.push_tangential(t.get());
                update(&mut f);
            }
        }
    }
}

/// One tick, and the contract of its `Ok`.
fn update<T: FuzzReal, const N: usize>(f: &mut StreamingFusion<T, N, 1>) {
    let Ok(est) = f.update() else { return };
    // F3 (open finding): `fuse` returns Ok with a rate of +-inf when p_k omega_k overflows (a
    // large rate with a small variance), and with an infinite variance when sum p_k is
    // subnormal (1 / sum p_k overflows)
    if !skip_known("F3") {
        assert!(est.rate.finite(), "fused rate not finite: {est:?}");
        assert!(est.variance.finite(), "fused variance not finite: {est:?}");
    }
    assert!(est.variance > T::zero(), "fused variance not positive: {est:?}");
    assert!(est.weights.into_array().iter().all(|w| w.finite()), "weights: {est:?}");
    assert!(est.used >= 1, "Ok with no sensor used: {est:?}");
    if let Some(e) = &est.gyro {
        assert_ok_estimate("stream gyro", e);
    }
    if let Some(e) = &est.encoder {
        assert_ok_estimate("stream encoder", &e.rate);
    }
    if let Some(e) = &est.centripetal {
        assert_ok_estimate("stream centripetal rate", &e.rate);
        assert_ok_estimate("stream centripetal acceleration", &e.acceleration);
    }
    if let Some(t) = &est.tangential {
        assert!(t.rate.finite() && t.variance.finite(), "integrated rate: {t:?}");
    }
}
