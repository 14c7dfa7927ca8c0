//! The uniform + Gaussian kernel's cost per sample on the target (issue #17): one
//! `UniformGauss::<f32>::derivs` call per sample over a window of 128 distinct residuals (what a
//! solver pass evaluates where nothing groups), at the step-to-noise ratios of the firmware's
//! sensors (`h = d / sigma` = 3 for the gyro, 0.25 for the accelerometers, and 1 between; 0.05,
//! noise ten times the step, the narrow branch: a ramp's window at its fitted sigma), and
//! `erfcx` alone; the same kernel on a window with a gross trend (a ramp of 20 LSB a sample
//! against a constant location: every sample in the far tail, the `alpha > 8` branch); and
//! whole gyro solves (`Gyro::estimate` as the stream configures it: calibrated sigma, the
//! solver's options for `f32`) on steady windows of 128 continuous (never grouping) samples at
//! `h` = 3, 0.25 and 0.05, cold. Prints `key=value` lines: guest instructions per call under
//! `-icount shift=3` (SysTick x 5, see README.md), the loop's own cost (the same loop around an
//! opaque value) subtracted from the per-sample figures.
//! Run: `cd crates/firmware && cargo run --release --bin ug_kernel`.

#![no_std]
#![no_main]

use core::hint::black_box;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use panic_semihosting as _;
use ratefuse_core::solver::Options;
use ratefuse_core::special::erfcx;
use ratefuse_core::uniform_gauss::UniformGauss;
use ratefuse_core::{FitOptions, Gyro, NoiseScale};

/// Samples a window.
const N: usize = 128;

/// Guest instructions between two SysTick reads (the counter counts down, 24 bits).
fn instructions(from: u32, to: u32) -> u32 {
    (from.wrapping_sub(to) & 0x00FF_FFFF) * 5
}

/// `N` residuals `e = sigma z + u`, `z` approximately standard normal (the sum of four uniforms
/// from a fixed-seed LCG, scaled to unit variance), `u` uniform on `(-d, d)`: distinct values
/// spread as a stand's ungrouped window.
fn window(d: f32, sigma: f32) -> [f32; N] {
    let mut state: u32 = 0x2545_f491;
    let mut uniform = move || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 8) as f32 / (1u32 << 24) as f32
    };
    let mut out = [0.0_f32; N];
    for e in &mut out {
        let z = (uniform() + uniform() + uniform() + uniform() - 2.0) * 1.732_050_8;
        *e = sigma * z + d * (2.0 * uniform() - 1.0);
    }
    out
}

#[entry]
fn main() -> ! {
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();
    let d = 0.5_f32;
    let Ok(law) = UniformGauss::new(black_box(d)) else {
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    };
    // the loop alone: the same iteration around an opaque value
    let es = window(d, 1.0);
    let t0 = SYST::get_current();
    for &e in &es {
        black_box(black_box(e));
    }
    let t1 = SYST::get_current();
    let overhead = instructions(t0, t1);
    hprintln!("loop_overhead_instructions_per_sample={}", overhead / N as u32);
    for (name, h) in
        [("gyro_h3", 3.0_f32), ("h1", 1.0), ("accel_h0.25", 0.25), ("narrow_h0.05", 0.05)]
    {
        let sigma = d / h;
        let es = window(d, sigma);
        let sigma = black_box(sigma);
        let mut acc = 0.0_f32;
        let t0 = SYST::get_current();
        for &e in &es {
            let r = law.derivs(black_box(e), sigma);
            acc += black_box(r).d_ss;
        }
        let t1 = SYST::get_current();
        black_box(acc);
        let per = instructions(t0, t1).saturating_sub(overhead) / N as u32;
        hprintln!("ug_derivs_{}_instructions_per_sample={}", name, per);
    }
    // a ramp against a constant location: 20.8 LSB a sample (the gyro's 2.5 rad/s^2 at 1 kHz)
    let sigma = black_box(d / 3.0);
    let ramp: [f32; N] = core::array::from_fn(|i| 20.8 * (i as f32 - 63.5));
    let mut acc = 0.0_f32;
    let t0 = SYST::get_current();
    for &e in &ramp {
        acc += black_box(law.derivs(black_box(e), sigma)).d_ss;
    }
    let t1 = SYST::get_current();
    black_box(acc);
    hprintln!(
        "ug_derivs_far_tail_instructions_per_sample={}",
        instructions(t0, t1).saturating_sub(overhead) / N as u32
    );
    for (name, h) in [("gyro_h3", 3.0_f32), ("accel_h0.25", 0.25), ("narrow_h0.05", 0.05)] {
        let sigma = d / h;
        let y = window(d, sigma).map(|e| 100.25 + e);
        let opts = FitOptions::<f32>::new().with_solver(Options::for_precision());
        let Ok(g) = Gyro::new(d, 1.0, 0.0)
            .and_then(|g| g.with_noise(NoiseScale::Calibrated(sigma)))
            .map(|g| g.with_options(opts))
        else {
            debug::exit(debug::EXIT_FAILURE);
            loop {
                cortex_m::asm::wfi();
            }
        };
        let t0 = SYST::get_current();
        let r = g.estimate(black_box(&y), None);
        let t1 = SYST::get_current();
        let passes = r.as_ref().map_or(0, |e| e.report.evaluations);
        hprintln!(
            "gyro_solve_steady_ungrouped_{}_instructions={} passes={} ok={}",
            name,
            instructions(t0, t1),
            passes,
            r.is_ok()
        );
    }
    let xs: [f32; N] = core::array::from_fn(|i| i as f32 * (8.9 / N as f32));
    let t0 = SYST::get_current();
    for &x in &xs {
        black_box(erfcx(black_box(x)));
    }
    let t1 = SYST::get_current();
    hprintln!(
        "erfcx_f32_instructions_per_call={}",
        instructions(t0, t1).saturating_sub(overhead) / N as u32
    );
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}
