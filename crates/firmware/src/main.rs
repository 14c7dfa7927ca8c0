//! The ratefuse firmware for a Cortex-M4F (QEMU mps2-an386): streams an embedded simulator
//! recording through the core's `StreamingFusion<f32, 128, 5>` tick by tick, compares every
//! tick with the host's `f64` results, and prints key=value lines through semihosting:
//! instruction counts (SysTick under `-icount shift=3`: a proxy for cycles, see README.md),
//! the stack high-water mark, flash and RAM, and `check=pass` / `check=fail`. The exit status
//! is 0 on pass, non-zero otherwise.

#![no_std]
#![no_main]

use core::mem::MaybeUninit;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use panic_semihosting as _;
use ratefuse_firmware::setup::{self, Stream};
use ratefuse_firmware::{Report, STAGES, TOL_SE, TOL_VAR, data, memory, sqrt, stack};

static mut STREAM: MaybeUninit<Stream<f32>> = MaybeUninit::uninit();
static mut REPORT: MaybeUninit<Report> = MaybeUninit::uninit();

fn micro(x: f64) -> u64 {
    (x * 1e6 + 0.5) as u64
}

/// Prints `x` (non-negative) with six decimals, without float formatting.
fn fixed(key: &str, x: f64) {
    let m = micro(x);
    hprintln!("{}={}.{:06}", key, m / 1_000_000, m % 1_000_000);
}

#[inline(never)]
fn print(rep: &Report, stack_bytes: usize, update_stack: usize) {
    hprintln!("target=thumbv7em-none-eabihf machine=mps2-an386 cpu=cortex-m4");
    hprintln!("scalar=f32 window={} mixture_capacity={}", setup::N, setup::R);
    hprintln!("encoder_harmonics_compensated={}", data::CONSTANTS.harmonics_len);
    hprintln!("recording_seed={} ticks={} fused_ticks={}", data::SEED, rep.ticks, rep.fused_ticks);
    hprintln!(
        "instruction_unit=guest_instructions (SysTick x 5 under -icount shift=3; a proxy for cycles)"
    );
    hprintln!("fused_update_instructions_mean={}", rep.fused.mean());
    hprintln!("fused_update_instructions_max={}", rep.fused.max);
    hprintln!("fused_update_ticks={}", rep.fused.count);
    hprintln!("all_ticks_update_instructions_mean={}", rep.fused_all.mean());
    hprintln!("push_instructions_mean={}", rep.push.mean());
    let names = [
        "gyro_solve",
        "encoder_solve",
        "pilot_fusion",
        "centripetal_solve",
        "tangential_solve",
        "fusion",
    ];
    for (name, (s, _)) in names.iter().zip(rep.stage.iter().zip(STAGES)) {
        hprintln!("{}_instructions_mean={}", name, s.mean());
        hprintln!("{}_instructions_max={}", name, s.max);
        hprintln!("{}_count={}", name, s.count);
    }
    for ((name, a, b), p) in data::PHASES.iter().zip(&rep.phase) {
        hprintln!("phase_{}_ticks={}..{}", name, a, b);
        hprintln!("phase_{}_fused_update_instructions_mean={} max={}", name, p[0].mean(), p[0].max);
        for (stage, s) in names.iter().zip(p.iter().skip(1)) {
            hprintln!("phase_{}_{}_instructions_mean={} count={}", name, stage, s.mean(), s.count);
        }
    }
    let sensors = ["gyro", "encoder", "centripetal", "tangential"];
    for (name, s) in sensors.iter().zip(&rep.evaluations) {
        let tenths = if s.count == 0 { 0 } else { s.sum * 10 / u64::from(s.count) };
        hprintln!("{}_passes_per_solve_mean={}.{}", name, tenths / 10, tenths % 10);
    }
    for (name, w) in ["gyro", "encoder", "centripetal"].iter().zip(&rep.costliest) {
        if let Some((tick, cost, e)) = w {
            hprintln!(
                "{}_costliest_solve tick={} instructions={} evaluations={} iterations={} termination={:?} flags={:?}",
                name,
                tick,
                cost,
                e.report.evaluations,
                e.report.iterations,
                e.report.termination,
                e.flags
            );
        }
    }
    for (tick, cost, st) in rep.top.iter().filter(|t| t.1 > 0) {
        hprintln!(
            "costliest_update tick={} instructions={} gyro={} encoder={} pilot={} centripetal={} tangential={} fusion={}",
            tick, cost, st[0], st[1], st[2], st[3], st[4], st[5]
        );
    }
    hprintln!(
        "f32_digest_mcu={:#018x} f32_digest_host={:#018x} f32_differing_ticks={} bitwise_host_f32={}",
        rep.digest,
        data::HOST_F32_DIGEST,
        rep.differing_ticks,
        if rep.bitwise_equal() { "equal" } else { "differs" }
    );
    if let Some((k, r)) = rep.first_differing {
        hprintln!("f32_first_differing_tick={}", k);
        for (i, x) in r.iter().enumerate() {
            hprintln!("f32_first_differing_field{}={:016x}", i, x.to_bits());
        }
    }
    hprintln!("stack_high_water_bytes={}", stack_bytes);
    hprintln!("update_stack_bytes={}", update_stack);
    hprintln!(
        "stream_estimate_bytes={}",
        core::mem::size_of::<ratefuse_core::StreamEstimate<f32>>()
    );
    hprintln!("flash_bytes={}", memory::flash_bytes());
    hprintln!("embedded_data_bytes={}", data::DATA_BYTES);
    hprintln!("static_ram_bytes={}", memory::static_ram_bytes());
    hprintln!("stream_state_bytes={}", core::mem::size_of::<Stream<f32>>());
    hprintln!(
        "stream_config_bytes={}",
        core::mem::size_of::<ratefuse_core::StreamConfig<f32, 5>>()
    );
    hprintln!("window_bytes={}", ratefuse_firmware::WINDOW_BYTES);
    // RAM beyond the sample windows: the core's (the stream's state other than its windows,
    // and the stack of an update below its caller), and the whole program's (every static,
    // this test harness's report included, and the whole stack from the top of RAM)
    let state = core::mem::size_of::<Stream<f32>>();
    let core_beyond = state - ratefuse_firmware::WINDOW_BYTES + update_stack;
    let program_beyond = memory::static_ram_bytes() + stack_bytes - ratefuse_firmware::WINDOW_BYTES;
    hprintln!("core_ram_beyond_windows_bytes={}", core_beyond);
    hprintln!("program_ram_beyond_windows_bytes={}", program_beyond);
    let worst = |i: usize| sqrt(rep.worst_z2.get(i).copied().unwrap_or(f64::NAN));
    let keys = ["fused", "gyro", "encoder", "centripetal", "tangential"];
    for (i, k) in keys.iter().enumerate() {
        let mut key = heapless_key(k, "_max_abs_diff_se_beyond_2ulp");
        fixed(key.as_str(), worst(i));
        key = heapless_key(k, "_max_rel_var_diff");
        fixed(key.as_str(), rep.worst_var.get(i).copied().unwrap_or(f64::NAN));
    }
    fixed("tolerance_se", TOL_SE);
    fixed("tolerance_rel_var", TOL_VAR);
    hprintln!("compared_values={} mismatches={}", rep.compared, rep.mismatches);
    hprintln!(
        "host_pipeline_checks={} host_pipeline_max_diff_micro_se={}",
        data::PIPELINE_CHECKS,
        data::PIPELINE_WORST_USE
    );
    if let Some(e) = rep.error {
        hprintln!("error={}", e);
    }
    let budgets = [
        ("budget_fused_update_mean_100k", rep.fused.mean() <= 100_000),
        ("budget_fused_update_max_150k", rep.fused.max <= 150_000),
        ("budget_stack_4k", stack_bytes <= 4096),
        ("budget_ram_beyond_windows_4k", core_beyond <= 4096),
        ("budget_ram_beyond_windows_8k", core_beyond <= 8192),
    ];
    for (k, ok) in budgets {
        hprintln!("{}={}", k, if ok { "met" } else { "missed" });
    }
}

/// A small fixed buffer for "prefix" + "suffix" keys.
struct Key {
    buf: [u8; 48],
    len: usize,
}

impl Key {
    fn as_str(&self) -> &str {
        core::str::from_utf8(self.buf.get(..self.len).unwrap_or(&[])).unwrap_or("key")
    }
}

fn heapless_key(a: &str, b: &str) -> Key {
    let mut k = Key { buf: [0; 48], len: 0 };
    for (dst, src) in k.buf.iter_mut().zip(a.bytes().chain(b.bytes())) {
        *dst = src;
        k.len += 1;
    }
    k
}

/// Builds the stream and the report in their statics (in a frame of its own, gone before
/// the stack is painted, so that the measured stack is the run's).
#[inline(never)]
fn init() -> Option<(&'static mut Stream<f32>, &'static mut Report)> {
    match setup::config::<f32>(&data::CONSTANTS) {
        // SAFETY: called once, before anything else takes a reference to the statics
        Ok(cfg) => Some(unsafe {
            (
                {
                    let p: *mut MaybeUninit<Stream<f32>> = &raw mut STREAM;
                    (*p).write(Stream::new(cfg))
                },
                {
                    let p: *mut MaybeUninit<Report> = &raw mut REPORT;
                    (*p).write(Report::default())
                },
            )
        }),
        Err(e) => {
            hprintln!("error={}", e);
            None
        }
    }
}

/// Leaves QEMU with status 0 (pass) or 1.
fn exit(pass: bool) -> ! {
    debug::exit(if pass { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {
        cortex_m::asm::wfi();
    }
}

#[entry]
fn main() -> ! {
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        hprintln!("check=fail reason=peripherals");
        exit(false)
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();
    let Some((stream, rep)) = init() else {
        hprintln!("check=fail reason=config");
        exit(false)
    };
    let now = || SYST::get_current();
    stack::paint();
    ratefuse_firmware::run(stream, &now, rep);
    let lowest = stack::lowest();
    let stack_bytes = stack::high_water();
    print(rep, stack_bytes, rep.update_sp.saturating_sub(lowest));
    let pass = rep.pass();
    hprintln!("check={}", if pass { "pass" } else { "fail" });
    exit(pass)
}
