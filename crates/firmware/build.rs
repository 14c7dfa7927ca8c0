//! The firmware's build script: the link script argument, and the embedded test data.
//!
//! It simulates a fixed-seed recording of the default stand on the host (ratefuse-sim), lays
//! it out per 1 kHz control tick, rounds the samples to `f32` (what the MCU receives), runs the
//! same streaming fusion in `f64` over those very samples (src/setup.rs is shared), checks the
//! stream against the host pipeline's per-window estimates (`Pipeline::run`), runs it in `f32`
//! too (the MCU must give those bits), and writes `$OUT_DIR/data.rs` with the samples and the
//! results.
//!
//! The stand's encoder harmonics are calibrated as a user would: a constant-rate run of the
//! same simulated stand (`harmonic_cal::RUN_RATE`, `RUN_S`), fitted by
//! `Calibration::calibrate_harmonics`, compensated by the stream's encoder.
//!
//! It also exports what replays the MCU's run from Python (`ratefuse.Stream`), to the committed
//! files in `data/`: the calibration in the MCU's units (`calibration.toml`), the stream's
//! options (`stream.toml`), every push in order (`inputs.csv`) and every tick's `f32` results
//! (`outputs_f32.csv`). The build fails when a committed file is not what it computes
//! (regenerate with `RATEFUSE_WRITE_FIRMWARE_DATA=1`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ratefuse_sim::calibration::{Calibration, UgSensor};
use ratefuse_sim::experiment::study_calibration;
use ratefuse_sim::harmonic_cal;
use ratefuse_sim::pipeline::Pipeline;
use ratefuse_sim::replay::stream_config;
use ratefuse_sim::rng::splitmix64;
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

/// How a segment of the motion is reported: a steady regime (every window inside it), or a
/// transient (every window that overlaps it).
#[derive(Clone, Copy, PartialEq)]
enum Regime {
    Steady,
    Transient,
}

/// The motion, segment by segment: (phase name, regime, motion).
fn segments() -> Vec<(&'static str, Regime, Motion)> {
    vec![
        ("rest", Regime::Steady, Motion::Rest { duration: 0.4 }),
        // 2.5 rad/s^2
        ("ramp", Regime::Transient, Motion::Ramp { from: 0.0, to: 0.5, duration: 0.2 }),
        ("constant", Regime::Steady, Motion::Constant { rate: 0.5, duration: 0.5 }),
        // 5 rad/s^2, twice the first ramp's acceleration
        ("fast_ramp", Regime::Transient, Motion::Ramp { from: 0.5, to: 1.5, duration: 0.2 }),
        // 1.5 +- 0.5 rad/s at 2 Hz (up to 6.3 rad/s^2), one period
        (
            "sine",
            Regime::Steady,
            Motion::Sine { mean: 1.5, amplitude: 0.5, frequency: 2.0, phase: 0.0, duration: 0.5 },
        ),
    ]
}

fn duration_of(m: &Motion) -> f64 {
    match m {
        Motion::Rest { duration }
        | Motion::Constant { duration, .. }
        | Motion::Ramp { duration, .. }
        | Motion::Sine { duration, .. } => *duration,
        _ => unreachable!("not used here"),
    }
}

/// The calibration in the units the MCU is given: the digital sensors in LSB (their integer
/// output codes, as a digital interface delivers them), so `d = 1/2` and every output-unit
/// field divided by the output step; relative fields and the encoder unchanged.
fn in_lsb(cal: &Calibration) -> Calibration {
    let lsb = |s: &UgSensor| {
        let q = s.half_width + s.half_width;
        UgSensor {
            half_width: s.half_width / q,
            sigma: s.sigma / q,
            scale_factor: s.scale_factor / q,
            scale_factor_se: s.scale_factor_se / q,
            bias: s.bias / q,
            bias_se: s.bias_se / q,
            bias_budget: s.bias_budget / q,
            ..s.clone()
        }
    };
    let mut out = cal.clone();
    out.gyro = lsb(&cal.gyro);
    out.centripetal = lsb(&cal.centripetal);
    out.tangential = lsb(&cal.tangential);
    out
}

/// Checks `text` against the committed `data/{name}`; writes it instead with
/// `RATEFUSE_WRITE_FIRMWARE_DATA=1`.
fn committed(dir: &Path, name: &str, text: &str) {
    let path = dir.join(name);
    println!("cargo:rerun-if-changed={}", path.display());
    if std::fs::read_to_string(&path).ok().as_deref() == Some(text) {
        return;
    }
    if std::env::var("RATEFUSE_WRITE_FIRMWARE_DATA").as_deref() == Ok("1") {
        std::fs::create_dir_all(dir).expect("data/");
        std::fs::write(&path, text).expect("write data file");
        println!("cargo:warning=wrote {}", path.display());
    } else {
        panic!(
            "{} is stale: it is not what this build computes. Regenerate the firmware's data \
             with `RATEFUSE_WRITE_FIRMWARE_DATA=1 cargo build --release --target \
             thumbv7em-none-eabihf` in crates/firmware and commit data/.",
            path.display()
        );
    }
}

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
    let data_dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"))
        .join("data");
    std::fs::copy("memory.x", out_dir.join("memory.x")).expect("memory.x");
    println!("cargo:rustc-link-search={}", out_dir.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/setup.rs");
    println!("cargo:rerun-if-env-changed=RATEFUSE_WRITE_FIRMWARE_DATA");

    let profile = StandProfile::default();
    let scenario = Scenario::WithSystematic;
    let mut cal = study_calibration(&profile, scenario, SEED).expect("calibration");
    let segs = segments();
    let motion = Motion::Sequence { segments: segs.iter().map(|s| s.2.clone()).collect() };
    let duration: f64 = segs.iter().map(|s| duration_of(&s.2)).sum();
    let sim = Simulator::new(&profile, &motion, scenario, SEED).expect("simulator");
    let rec = sim.record(duration).expect("recording");
    let ticks = (duration * CONTROL_HZ).round() as usize;

    // the encoder's harmonics, calibrated as a user would: a constant-rate run of this very
    // stand (its instance: the same disc and read head), one revolution at one revolution a
    // second from a time of a run twice as long (so that it starts at an angle unrelated to the
    // recording's), with noise of its own
    let run =
        Motion::Constant { rate: harmonic_cal::RUN_RATE, duration: 2.0 * harmonic_cal::RUN_S };
    let sim_cal = Simulator::new(&profile, &run, scenario, SEED).expect("calibration run");
    let mut rec_cal = sim_cal.new_recording();
    sim.instance(0).sample_encoder(
        sim_cal.trajectory(),
        splitmix64(SEED ^ 0xCA11),
        0,
        0.37 * harmonic_cal::RUN_S,
        harmonic_cal::RUN_S,
        &mut rec_cal,
    );
    let fit = cal.calibrate_harmonics(&rec_cal).expect("harmonic calibration");
    let mut harmonics_doc = String::new();
    for h in &fit.harmonics {
        let _ = writeln!(
            harmonics_doc,
            "///   order {}: sin {:.4e} +- {:.1e} rad, cos {:.4e} +- {:.1e} rad",
            h.order, h.sin_rad, h.sin_se_rad, h.cos_rad, h.cos_se_rad
        );
    }

    // the constants the MCU is given
    // The digital sensors are given to the MCU in LSB (their integer output codes, as a
    // digital interface delivers them): exact in f32 up to 2^24 codes whatever the rate, on a
    // grid of step 1, so the quantised (grouped) likelihood applies bit for bit. The
    // calibration is converted to the same units (d = 1/2 LSB).
    let cal_lsb = in_lsb(&cal);
    let ug = |s: &UgSensor| Ug {
        half_width: s.half_width,
        sigma: s.sigma,
        scale_factor: s.scale_factor,
        bias: s.bias,
    };
    let lsb = |ys: &[f64], s: &UgSensor| -> Vec<f32> {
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
    let mix = cal_lsb.encoder_mixture().expect("mixture");
    let mut weights = [0.0; setup::R];
    let mut means = [0.0; setup::R];
    let mut sigmas = [1.0; setup::R];
    for (i, ((w, m), s)) in mix.weights().iter().zip(mix.means()).zip(mix.sigmas()).enumerate() {
        weights[i] = *w;
        means[i] = *m;
        sigmas[i] = *s;
    }
    let mut harmonics = [(0, 0.0, 0.0); ratefuse_core::harmonics::MAX_HARMONICS];
    assert!(cal_lsb.encoder.harmonics.len() <= harmonics.len(), "too many harmonics");
    for (slot, h) in harmonics.iter_mut().zip(&cal_lsb.encoder.harmonics) {
        *slot = (h.order, h.sin_rad, h.cos_rad);
    }
    let tan_period = {
        let t = rec.tangential.times();
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    };
    let constants = Constants {
        gyro: ug(&cal_lsb.gyro),
        centripetal: ug(&cal_lsb.centripetal),
        tangential: ug(&cal_lsb.tangential),
        radius: cal_lsb.radius,
        counts_per_rad: cal_lsb.counts_per_rad(),
        mixture_len: mix.len(),
        weights,
        means,
        sigmas,
        encoder_tick_period: TIMER_PERIOD,
        tangential_period: tan_period,
        encoder_count_information: cal_lsb.encoder_count_information(),
        encoder_counting: cal_lsb.encoder.counting,
        budgets: cal_lsb.budgets().expect("budgets"),
        harmonics,
        harmonics_len: cal_lsb.encoder.harmonics.len(),
        counts_per_revolution: cal_lsb.encoder.counts_per_revolution,
        count_offset: cal_lsb.encoder.count_offset,
    };

    // the exported calibration is the MCU's: read back, its stream configuration (the one
    // `ratefuse.Stream` builds from it) is the firmware's, in both precisions
    let cal_toml = cal_lsb.to_toml_string().expect("calibration TOML");
    let cal_back = Calibration::from_toml_str(&cal_toml, "calibration.toml").expect("read back");
    assert!(cal_back == cal_lsb, "the calibration TOML does not read back to itself");
    // compared by their Debug text (every float printed to round trip: equal text, equal
    // bits; PartialEq would fail on a NaN field)
    let same = |a: String, b: String, what: &str| {
        if a != b {
            let at = a.bytes().zip(b.bytes()).position(|(x, y)| x != y).unwrap_or(0);
            panic!(
                "the firmware's {what} configuration is not ratefuse_sim::replay::stream_config's: \
                 firmware ...{}... vs replay ...{}...",
                &a[at.saturating_sub(200)..(at + 200).min(a.len())],
                &b[at.saturating_sub(200)..(at + 200).min(b.len())]
            );
        }
    };
    same(
        format!("{:?}", setup::config::<f32>(&constants).expect("f32")),
        format!("{:?}", stream_config::<f32>(&cal_back, TIMER_PERIOD, tan_period).expect("f32")),
        "f32",
    );
    same(
        format!("{:?}", setup::config::<f64>(&constants).expect("f64")),
        format!("{:?}", stream_config::<f64>(&cal_back, TIMER_PERIOD, tan_period).expect("f64")),
        "f64",
    );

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
    let mut outputs = String::from(
        "tick,rate,variance,gyro_rate,gyro_variance,encoder_rate,encoder_variance,\
         centripetal_rate,centripetal_variance,tangential_rate,tangential_variance,used\n",
    );
    for k in 0..ticks {
        setup::push_tick(&mut stream32, &data, &mut cur, k).expect("push");
        let rec = setup::record(&stream32.update());
        host_f32 = setup::digest(host_f32, &rec);
        tick_digests.push(setup::digest(setup::DIGEST_SEED, &rec) as u32);
        // every value is an f32 (widened exactly): its f32 bits, NaN where absent
        let _ = write!(outputs, "{k}");
        for &x in rec.get(..setup::field::USED).unwrap_or(&[]) {
            let b = x as f32;
            assert!(f64::from(b).to_bits() == x.to_bits() || x.is_nan(), "not an f32: {x}");
            let _ = write!(outputs, ",{:08x}", b.to_bits());
        }
        let used = rec[setup::field::USED];
        let _ =
            writeln!(outputs, ",{}", if used.is_nan() { String::new() } else { used.to_string() });
    }
    assert!(cur.done(&data), "samples left unpushed");

    // every push of the run, in order (as setup::push_tick makes them)
    let mut inputs = String::from("tick,sensor,f32_bits,timer_tick,count\n");
    let (mut g, mut e, mut c, mut t) = (0, 0, 0, 0);
    for k in 0..ticks {
        let k16 = k as u16;
        while gyro_at.get(g) == Some(&k16) {
            let _ = writeln!(inputs, "{k},gyro,{:08x},,", gyro[g].to_bits());
            g += 1;
        }
        while enc_at.get(e) == Some(&k16) {
            let _ = writeln!(inputs, "{k},encoder,,{},{}", enc_time[e], enc_count[e]);
            e += 1;
        }
        while cen_at.get(c) == Some(&k16) {
            let _ = writeln!(inputs, "{k},centripetal,{:08x},,", cen[c].to_bits());
            c += 1;
        }
        while tan_at.get(t) == Some(&k16) {
            let _ = writeln!(inputs, "{k},tangential,{:08x},,", tan[t].to_bits());
            t += 1;
        }
    }
    assert_eq!(
        (g, e, c, t),
        (gyro.len(), enc_time.len(), cen.len(), tan.len()),
        "samples left out of inputs.csv"
    );
    let stream_toml = format!(
        "# The stream the firmware runs (crates/firmware/src/setup.rs), for ratefuse.Stream:\n\
         # Stream(\"calibration.toml\", window, dtype, encoder_tick_period, tangential_period),\n\
         # then start_integration(integration_start_rate, integration_start_variance); each tick\n\
         # the pushes of inputs.csv in order, then update(). Generated by build.rs; do not edit.\n\
         window = {N}\n\
         dtype = \"float32\"\n\
         control_hz = {CONTROL_HZ:?}\n\
         encoder_tick_period = {TIMER_PERIOD:?}\n\
         tangential_period = {tan_period:?}\n\
         integration_start_rate = {:?}\n\
         integration_start_variance = {:?}\n\
         ticks = {ticks}\n\
         seed = {SEED}\n\
         # f32 digest of every tick's results (the firmware's f32_digest_host)\n\
         digest = \"{host_f32:#018x}\"\n",
        setup::INTEGRATION_START.0,
        setup::INTEGRATION_START.1,
    );
    committed(&data_dir, "calibration.toml", &cal_toml);
    committed(&data_dir, "stream.toml", &stream_toml);
    committed(&data_dir, "inputs.csv", &inputs);
    committed(&data_dir, "outputs_f32.csv", &outputs);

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
         encoder_count_information: {},\n    encoder_counting: {},\n    budgets: {budgets},\n    \
         harmonics: [{}],\n    harmonics_len: {},\n    counts_per_revolution: {},\n    \
         count_offset: {},\n}};",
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
        c.harmonics
            .iter()
            .map(|&(n, a, b)| format!("({n}, {}, {})", f64_lit(a), f64_lit(b)))
            .collect::<Vec<_>>()
            .join(", "),
        c.harmonics_len,
        c.counts_per_revolution,
        c.count_offset,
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
    // regimes, by segment of the motion: a steady one (rest, constant rate, the sinusoid) by
    // the ticks whose every window lies inside it, a transient (a ramp) by the ticks whose
    // windows overlap it; the accelerometer windows (2N samples at 500 Hz) are the longest
    let span = (2 * N) as f64 / CONTROL_HZ;
    let t = |s: f64| (s * CONTROL_HZ).round() as usize;
    let mut phases = Vec::new();
    let mut start = 0.0;
    for (name, regime, m) in &segs {
        let end = start + duration_of(m);
        let (a, b) = match regime {
            Regime::Steady => (t(start + span) - 1, t(end)),
            Regime::Transient => (t(start), (t(end + span) - 1).min(ticks)),
        };
        assert!(a < b, "phase {name} has no tick");
        phases.push(format!("(\"{name}\", {a}, {b})"));
        start = end;
    }
    let _ = writeln!(
        out,
        "/// Regimes of the recording: (name, first tick, end tick); a steady one (rest, constant\n\
         /// rate, sinusoid) with every window inside its motion segment, a ramp with every\n\
         /// window that overlaps it.\n\
         pub const PHASE_COUNT: usize = {};\n\
         pub static PHASES: [(&str, usize, usize); PHASE_COUNT] = [{}];",
        phases.len(),
        phases.join(", ")
    );
    let _ = writeln!(
        out,
        "/// The encoder's harmonics as calibrated by a constant-rate run (order, coefficients and\n\
         /// standard errors):\n{harmonics_doc}pub const HARMONICS_CALIBRATED: usize = {};",
        fit.harmonics.len()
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
