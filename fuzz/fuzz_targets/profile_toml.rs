//! The stand-profile and calibration TOML parsers (`StandProfile::from_toml_str`,
//! `Calibration::from_toml_str`) on arbitrary UTF-8 text.
//!
//! Asserted: neither parser panics (errors name source, line and field, which runs the line
//! look-ups of `config.rs` on arbitrary text); an accepted profile or calibration passes its
//! own `validate` again, and its derived quantities (serialisation, the encoder mixture, the
//! systematic budgets) can be computed without a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ratefuse_sim::StandProfile;
use ratefuse_sim::calibration::Calibration;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(p) = StandProfile::from_toml_str(text, "fuzz.toml") {
        // from_toml_str validates: the same check cannot fail now
        assert!(p.validate().is_ok(), "accepted profile fails validate: {p:?}");
        let again = p.to_toml_string();
        let _ = StandProfile::from_toml_str(&again, "rewritten.toml");
    }
    if let Ok(c) = Calibration::from_toml_str(text, "fuzz.toml") {
        assert!(c.validate().is_ok(), "accepted calibration fails validate: {c:?}");
        let _ = c.encoder_mixture();
        let _ = c.counts_per_rad();
        let _ = c.encoder_count_information();
        if let Ok(b) = c.budgets() {
            let _ = b.gyro.variance_at(0.5);
            let _ = b.centripetal.variance_at(0.5);
            let _ = b.tangential.systematic(1.0);
            let _ = b.encoder.systematic(0.5, 0.1);
        }
        if let Ok(again) = c.to_toml_string() {
            let _ = Calibration::from_toml_str(&again, "rewritten.toml");
        }
    }
});
