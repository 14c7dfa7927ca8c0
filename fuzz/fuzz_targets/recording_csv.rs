//! `Recording::from_csv_reader` on arbitrary bytes (format: `crates/sim/RECORDING.md`).
//!
//! Asserted: the reader never panics (a malformed input is an `Err` naming file, line and
//! field); what it accepts can be used (`check`, `times`, `encoder_angles` do not panic); and
//! a recording that passes `check` writes out and reads back bit for bit, as RECORDING.md
//! ("Exactness") promises.
#![no_main]

use std::io::Cursor;

use libfuzzer_sys::fuzz_target;
use ratefuse_sim::recording::Sensor;
use ratefuse_sim::Recording;

fuzz_target!(|data: &[u8]| {
    let Ok(r) = Recording::from_csv_reader(Cursor::new(data), "fuzz.csv") else { return };
    for s in [Sensor::Encoder, Sensor::Gyro, Sensor::Centripetal, Sensor::Tangential] {
        let _ = r.times(s);
    }
    let _ = r.encoder_angles();
    if r.check("fuzz.csv").is_err() {
        return;
    }
    let mut out = Vec::new();
    r.to_csv_writer(&mut out, "fuzz.csv").expect("a checked recording writes");
    let back = Recording::from_csv_reader(Cursor::new(&out), "rewritten.csv").unwrap_or_else(|e| {
        panic!("a written recording reads back: {e}\n{}", String::from_utf8_lossy(&out))
    });
    assert!(r.same_bits(&back), "round trip not bit-exact:\n{r:?}\nvs\n{back:?}");
});
