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
use ratefuse_sim::{Recording, Samples};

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
    assert_bit_exact(&r, &back);
});

fn bits(s: &Samples<f64>) -> Vec<(u64, u64)> {
    s.iter().map(|(t, v)| (t.to_bits(), v.to_bits())).collect()
}

fn assert_bit_exact(a: &Recording, b: &Recording) {
    assert_eq!(a.profile, b.profile);
    assert_eq!(a.counts_per_revolution, b.counts_per_revolution);
    assert_eq!(a.radius.to_bits(), b.radius.to_bits());
    assert_eq!(a.metadata, b.metadata);
    let enc = |s: &Samples<i64>| s.iter().map(|(t, v)| (t.to_bits(), v)).collect::<Vec<_>>();
    assert_eq!(enc(&a.encoder), enc(&b.encoder));
    assert_eq!(bits(&a.gyro), bits(&b.gyro));
    assert_eq!(bits(&a.centripetal), bits(&b.centripetal));
    assert_eq!(bits(&a.tangential), bits(&b.tangential));
}
