//! The firmware's build script: the link script argument, and the embedded test data.
//!
//! It simulates a fixed-seed recording of the default stand on the host (ratefuse-sim), lays
//! it out per 1 kHz control tick, rounds the samples to `f32` (what the MCU receives), runs the
//! same streaming fusion in `f64` over those very samples (src/setup.rs is shared), checks the
//! stream against the host pipeline's per-window estimates (`Pipeline::run`), and writes
//! `$OUT_DIR/data.rs` with the samples and the `f64` reference results.

use std::fmt::Write as _;
use std::path::PathBuf;

use ratefuse_sim::experiment::study_calibration;
use ratefuse_sim::pipeline::Pipeline;
use ratefuse_sim::{Motion, Recording, Scenario, Simulator, StandProfile};

#[allow(dead_code)]
#[path = "src/setup.rs"]
mod setup;

use setup::{Constants, Cursor, Data, N, REF_FIELDS, Ug};

/// Run seed of the recording and the calibration.
const SEED: u64 = 20240607;
/// Control rate, Hz.
const CONTROL_HZ: f64 = 1000.0;
/// Encoder capture timer period, s (100 MHz).
const TIMER_PERIOD: f64 = 1e-8;
/// The motion: at rest, a ramp, then a constant rate.
const REST_S: f64 = 0.4;
const RAMP_S: f64 = 0.2;
const HOLD_S: f64 = 0.5;
const RATE: f64 = 0.5;

fn f64_lit(x: f64) -> String {
    if x.is_nan() { "f64::NAN".to_owned() } else { format!("{x:?}") }
}

fn list<X>(out: &mut String, name: &str, ty: &str, xs: &[X], f: impl Fn(&X) -> String) {
    let _ = write!(out, "pub static {name}: [{ty}; {}] = [", xs.len());
    for (i, x) in xs.iter().enumerate() {
        if i % 8 == 0 {
            out.push_str("\n    ");
        }
        let _ = write!(out, "{}, ", f(x));
    }
    out.push_str("\n];\n");
}

fn tick_of(t: f64) -> u16 {
    let k = (t * CONTROL_HZ + 1e-6).floor();
    assert!((0.0..65535.0).contains(&k), "tick {k}");
    k as u16
}

fn main() {
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    std::fs::copy("memory.x", out_dir.join("memory.x")).expect("memory.x");
    println!("cargo:rustc-link-search={}", out_dir.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/setup.rs");

    let profile = StandProfile::default();
    let scenario = Scenario::WithSystematic;
    let cal = study_calibration(&profile, scenario, SEED).expect("calibration");
    let motion = Motion::Sequence {
        segments: vec![
            Motion::Rest { duration: REST_S },
            Motion::Ramp { from: 0.0, to: RATE, duration: RAMP_S },
            Motion::Constant { rate: RATE, duration: HOLD_S },
        ],
    };
    let duration = REST_S + RAMP_S + HOLD_S;
    let sim = Simulator::new(&profile, &motion, scenario, SEED).expect("simulator");
    let rec = sim.record(duration).expect("recording");
    let ticks = (duration * CONTROL_HZ).round() as usize;

    // the constants the MCU is given
    // The digital sensors are given to the MCU in LSB (their integer output codes, as a
    // digital interface delivers them): exact in f32 up to 2^24 codes whatever the rate, on a
    // grid of step 1, so the quantised (grouped) likelihood applies bit for bit. The
    // calibration is converted to the same units (d = 1/2 LSB).
    let ug = |s: &ratefuse_sim::calibration::UgSensor| {
        let q = s.half_width + s.half_width;
        Ug {
            half_width: s.half_width / q,
            sigma: s.sigma / q,
            scale_factor: s.scale_factor / q,
            bias: s.bias / q,
        }
    };
    let lsb = |ys: &[f64], s: &ratefuse_sim::calibration::UgSensor| -> Vec<f32> {
        let q = s.half_width + s.half_width;
        ys.iter()
            .map(|&y| {
                let c = (y / q).round();
                assert!((y / q - c).abs() < 1e-6, "sample {y} is off the output grid {q}");
                assert!(c.abs() < 16_777_216.0, "code {c} is not exact in f32");
                c as f32
            })
            .collect()
    };
    let mix = cal.encoder_mixture().expect("mixture");
    let mut weights = [0.0; setup::R];
    let mut means = [0.0; setup::R];
    let mut sigmas = [1.0; setup::R];
    for (i, ((w, m), s)) in mix.weights().iter().zip(mix.means()).zip(mix.sigmas()).enumerate() {
        weights[i] = *w;
        means[i] = *m;
        sigmas[i] = *s;
    }
    let tan_period = {
        let t = rec.tangential.times();
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    };
    let constants = Constants {
        gyro: ug(&cal.gyro),
        centripetal: ug(&cal.centripetal),
        tangential: ug(&cal.tangential),
        radius: cal.radius,
        counts_per_rad: cal.counts_per_rad(),
        mixture_len: mix.len(),
        weights,
        means,
        sigmas,
        encoder_tick_period: TIMER_PERIOD,
        tangential_period: tan_period,
        encoder_count_information: cal.encoder_count_information(),
        encoder_counting: cal.encoder.counting,
        budgets: cal.budgets().expect("budgets"),
    };

    // the samples as the MCU receives them
    let gyro = lsb(rec.gyro.values(), &cal.gyro);
    let gyro_at: Vec<u16> = rec.gyro.times().iter().map(|&t| tick_of(t)).collect();
    let enc_time: Vec<i64> =
        rec.encoder.times().iter().map(|&t| (t / TIMER_PERIOD).round() as i64).collect();
    let enc_count: Vec<i64> = rec.encoder.values().to_vec();
    let enc_at: Vec<u16> = rec.encoder.times().iter().map(|&t| tick_of(t)).collect();
    let cen = lsb(rec.centripetal.values(), &cal.centripetal);
    let cen_at: Vec<u16> = rec.centripetal.times().iter().map(|&t| tick_of(t)).collect();
    let tan = lsb(rec.tangential.values(), &cal.tangential);
    let tan_at: Vec<u16> = rec.tangential.times().iter().map(|&t| tick_of(t)).collect();
    let data = Data {
        ticks,
        gyro: &gyro,
        gyro_at: &gyro_at,
        enc_time: &enc_time,
        enc_count: &enc_count,
        enc_at: &enc_at,
        cen: &cen,
        cen_at: &cen_at,
        tan: &tan,
        tan_at: &tan_at,
    };

    // the host reference: the same stream in f64 over the same samples
    let cfg = setup::config::<f64>(&constants).expect("config");
    let mut stream = Box::new(setup::Stream::<f64>::new(cfg));
    setup::begin(&mut stream).expect("begin");
    let pipeline = Pipeline::new(&cal).expect("pipeline");
    let window_s = N as f64 / CONTROL_HZ;
    let mut cur = Cursor::default();
    let mut diag = String::from(
        "tick,solved,gyro_evals,gyro_iters,gyro_termination,gyro_flags,gyro_var_source,enc_evals,enc_iters,enc_termination\n",
    );
    let mut refs = Vec::with_capacity(ticks);
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for k in 0..ticks {
        setup::push_tick(&mut stream, &data, &mut cur, k).expect("push");
        let r = stream.update();
        refs.push(setup::record(&r));
        if let Ok(e) = &r {
            let g = e.gyro.map(|g| {
                format!(
                    "{},{},{:?},{:?},{:?}",
                    g.report.evaluations,
                    g.report.iterations,
                    g.report.termination,
                    g.flags,
                    g.variance_source
                )
            });
            let en = e.encoder.map(|g| {
                format!(
                    "{},{},{:?}",
                    g.rate.report.evaluations, g.rate.report.iterations, g.rate.report.termination
                )
            });
            let _ = writeln!(
                diag,
                "{k},{:?},{},{}",
                e.solved,
                g.unwrap_or_default(),
                en.unwrap_or_default()
            );
        }
        // the stream against the host pipeline on the same windows, every 50 ticks once all
        // windows are full
        let Ok(e) = r else { continue };
        if k % 50 != 0 || !(e.solved.gyro && e.solved.encoder && e.solved.centripetal) {
            continue;
        }
        fn window<'a>(
            times: &'a [f64],
            at: &[u16],
            k: usize,
        ) -> (std::ops::Range<usize>, &'a [f64]) {
            let end = at.iter().position(|&a| usize::from(a) > k).unwrap_or(at.len());
            (end.saturating_sub(N)..end, times)
        }
        let mut w = Recording::new("window", rec.counts_per_revolution, rec.radius);
        let (rg, tg) = window(rec.gyro.times(), &gyro_at, k);
        for i in rg {
            w.gyro.push(tg[i], rec.gyro.values()[i]);
        }
        let (re, _) = window(rec.encoder.times(), &enc_at, k);
        for i in re {
            w.encoder.push(enc_time[i] as f64 * TIMER_PERIOD, enc_count[i]);
        }
        let (rc, tc) = window(rec.centripetal.times(), &cen_at, k);
        for i in rc {
            w.centripetal.push(tc[i], rec.centripetal.values()[i]);
        }
        let host = pipeline.run(&w, window_s);
        let pairs = [
            ("gyro", e.gyro.map(|g| g.value), host.gyro_ml),
            ("encoder", e.encoder.map(|g| g.rate.value), host.encoder_ml),
            ("centripetal", e.centripetal.map(|g| g.rate.value), host.centripetal_ml),
        ];
        for (name, s, h) in pairs {
            let (Some(s), Some(h)) = (s, h) else {
                panic!("tick {k}: {name}: stream {s:?}, host pipeline {h:?}");
            };
            let z = (s - h.rate).abs() / h.variance.sqrt();
            assert!(z < 0.01, "tick {k}: {name}: stream {s} vs pipeline {} ({z} se)", h.rate);
            worst = worst.max(z);
        }
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} ticks checked against the pipeline");

    // the same stream in f32 on the host, over the same samples: the MCU must give its bits
    let cfg32 = setup::config::<f32>(&constants).expect("config f32");
    let mut stream32 = Box::new(setup::Stream::<f32>::new(cfg32));
    setup::begin(&mut stream32).expect("begin");
    let mut cur = Cursor::default();
    let mut host_f32 = setup::DIGEST_SEED;
    let mut tick_digests = Vec::with_capacity(ticks);
    let mut host_csv = String::new();
    for k in 0..ticks {
        setup::push_tick(&mut stream32, &data, &mut cur, k).expect("push");
        let rec = setup::record(&stream32.update());
        host_f32 = setup::digest(host_f32, &rec);
        tick_digests.push(setup::digest(setup::DIGEST_SEED, &rec) as u32);
        let bits: Vec<String> = rec.iter().map(|x| format!("{:016x}", x.to_bits())).collect();
        let _ = writeln!(host_csv, "{k},{}", bits.join(","));
    }
    std::fs::write(out_dir.join("host_f32.csv"), host_csv).expect("host_f32.csv");

    let mut out = String::new();
    let _ = writeln!(out, "// generated by build.rs: seed {SEED}, {ticks} ticks; do not edit");
    let _ = writeln!(
        out,
        "/// Ticks of the recording.\npub const TICKS: usize = {ticks};\n\
         /// Seed of the recording.\npub const SEED: u64 = {SEED};\n\
         /// Ticks at which the stream was checked against the host pipeline, and the largest\n\
         /// difference there in millionths of a standard error.\n\
         pub const PIPELINE_CHECKS: usize = {checked};\n\
         pub const PIPELINE_WORST_USE: u32 = {};\n\
         /// Digest of every tick's f32 results of the same stream run on the host.\n\
         pub const HOST_F32_DIGEST: u64 = {host_f32:#018x};",
        (worst * 1e6).ceil() as u32
    );
    let c = &constants;
    let ugs = |u: &Ug| {
        format!(
            "Ug {{ half_width: {}, sigma: {}, scale_factor: {}, bias: {} }}",
            f64_lit(u.half_width),
            f64_lit(u.sigma),
            f64_lit(u.scale_factor),
            f64_lit(u.bias)
        )
    };
    let arr = |a: &[f64]| a.iter().map(|&x| f64_lit(x)).collect::<Vec<_>>().join(", ");
    let pairs = |a: &[(f64, f64)]| {
        a.iter()
            .map(|&(x, y)| format!("({}, {})", f64_lit(x), f64_lit(y)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let sys = |s: &ratefuse_core::Systematic<f64>| {
        format!(
            "Systematic {{ bias: {}, scale: {}, inv_rate: {} }}",
            f64_lit(s.bias),
            f64_lit(s.scale),
            f64_lit(s.inv_rate)
        )
    };
    let b = &c.budgets;
    let budgets = format!(
        "Budgets {{\n        gyro: {},\n        encoder: EncoderBudget {{ periodic: [{}] }},\n        \
         centripetal: {},\n        tangential: TangentialBudget {{ alpha_bias: {}, scale: {} }},\n    }}",
        sys(&b.gyro),
        pairs(&b.encoder.periodic),
        sys(&b.centripetal),
        f64_lit(b.tangential.alpha_bias),
        f64_lit(b.tangential.scale),
    );
    let _ = writeln!(
        out,
        "/// The stand's calibrated constants.\npub static CONSTANTS: Constants = Constants {{\n    \
         gyro: {},\n    centripetal: {},\n    tangential: {},\n    radius: {},\n    \
         counts_per_rad: {},\n    mixture_len: {},\n    weights: [{}],\n    means: [{}],\n    \
         sigmas: [{}],\n    encoder_tick_period: {},\n    tangential_period: {},\n    \
         encoder_count_information: {},\n    encoder_counting: {},\n    budgets: {budgets},\n}};",
        ugs(&c.gyro),
        ugs(&c.centripetal),
        ugs(&c.tangential),
        f64_lit(c.radius),
        f64_lit(c.counts_per_rad),
        c.mixture_len,
        arr(&c.weights),
        arr(&c.means),
        arr(&c.sigmas),
        f64_lit(c.encoder_tick_period),
        f64_lit(c.tangential_period),
        f64_lit(c.encoder_count_information),
        c.encoder_counting,
    );
    list(&mut out, "GYRO", "f32", &gyro, |x| format!("{x:?}"));
    list(&mut out, "GYRO_AT", "u16", &gyro_at, |x| x.to_string());
    list(&mut out, "ENC_TIME", "i64", &enc_time, |x| x.to_string());
    list(&mut out, "ENC_COUNT", "i64", &enc_count, |x| x.to_string());
    list(&mut out, "ENC_AT", "u16", &enc_at, |x| x.to_string());
    list(&mut out, "CEN", "f32", &cen, |x| format!("{x:?}"));
    list(&mut out, "CEN_AT", "u16", &cen_at, |x| x.to_string());
    list(&mut out, "TAN", "f32", &tan, |x| format!("{x:?}"));
    list(&mut out, "TAN_AT", "u16", &tan_at, |x| x.to_string());
    list(&mut out, "HOST_F32_TICK", "u32", &tick_digests, |x| x.to_string());
    list(&mut out, "REF", &format!("[f64; {REF_FIELDS}]"), &refs, |r| {
        format!("[{}]", r.iter().map(|&x| f64_lit(x)).collect::<Vec<_>>().join(", "))
    });
    // regimes, by the ticks whose every window lies in one segment of the motion (the
    // accelerometer windows, 2N samples at 500 Hz, are the longest)
    let span = (2 * N) as f64 / CONTROL_HZ;
    let t = |s: f64| (s * CONTROL_HZ).round() as usize;
    let _ = writeln!(
        out,
        "/// Regimes of the recording: (name, first tick, end tick), every window inside one motion segment.\n\
         pub static PHASES: [(&str, usize, usize); 3] = [(\"rest\", {}, {}), (\"ramp\", {}, {}), (\"constant\", {}, {})];",
        t(span) - 1,
        t(REST_S),
        t(REST_S),
        t(REST_S + RAMP_S + span),
        t(REST_S + RAMP_S + span),
        ticks
    );
    let bytes = 4 * (gyro.len() + cen.len() + tan.len())
        + 8 * (enc_time.len() + enc_count.len())
        + 2 * (gyro_at.len() + enc_at.len() + cen_at.len() + tan_at.len())
        + 8 * REF_FIELDS * refs.len();
    let _ = writeln!(
        out,
        "/// Bytes of embedded samples and references.\npub const DATA_BYTES: usize = {bytes};"
    );
    std::fs::write(out_dir.join("data.rs"), out).expect("data.rs");
    // per-tick solver reports of the host run, for diagnosis
    std::fs::write(out_dir.join("host_solves.csv"), diag).expect("host_solves.csv");
}
