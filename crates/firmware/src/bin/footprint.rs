//! The core alone: the stream built from the calibrated constants, fed opaque samples and
//! updated, with nothing else (no printing, no embedded data). Its size minus the `empty`
//! binary's is the core's share of flash. Built with `--features panic-check`, its panic
//! handler calls a symbol that is defined nowhere, so it links only if no panic path is
//! reachable from the core's streaming API (see README.md).

#![no_std]
#![no_main]

use core::hint::black_box;
use core::mem::MaybeUninit;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use ratefuse_firmware::setup::{self, Stream};

static mut STREAM: MaybeUninit<Stream<f32>> = MaybeUninit::uninit();

#[entry]
fn main() -> ! {
    let constants = black_box(ratefuse_firmware::data::CONSTANTS);
    let status = match setup::config::<f32>(&constants) {
        Ok(cfg) => {
            // SAFETY: main runs once and takes the only reference to the static
            let s: &'static mut Stream<f32> = unsafe {
                let p: *mut MaybeUninit<Stream<f32>> = &raw mut STREAM;
                (*p).write(Stream::new(cfg))
            };
            let mut ok = setup::begin(s).is_ok();
            for k in 0..black_box(400_i64) {
                let y = black_box(0.5_f32);
                ok &= s.push_gyro(y).is_ok();
                ok &= s.push_encoder(black_box(k * 100_000), black_box(k * 83)).is_ok();
                if k % 2 == 0 {
                    ok &= s.push_centripetal(black_box(0.0625_f32)).is_ok();
                    ok &= s.push_tangential(black_box(0.0_f32)).is_ok();
                }
                if let Ok(e) = s.update() {
                    black_box(e);
                }
            }
            black_box(s.last());
            if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE }
        }
        Err(_) => debug::EXIT_FAILURE,
    };
    debug::exit(status);
    loop {
        cortex_m::asm::wfi();
    }
}

#[cfg(feature = "panic-check")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe extern "C" {
        // Defined nowhere: referenced only if some panic is reachable.
        fn ratefuse_core_has_a_reachable_panic_path() -> !;
    }
    // SAFETY: never called in a program that links
    unsafe { ratefuse_core_has_a_reachable_panic_path() }
}

#[cfg(not(feature = "panic-check"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
