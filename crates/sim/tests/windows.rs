//! The windows of `ratefuse estimate` and Python's `ratefuse.estimate`
//! (`ratefuse_sim::pipeline::window_ranges`): a regular log's windows hold the same number of
//! samples each, whatever its time origin and however its times were written.

use ratefuse_sim::Recording;
use ratefuse_sim::pipeline::window_ranges;

/// Every window of a regular log holds `m` samples of each sensor, and the log gives
/// `floor(n / m)` windows: sample periods of 1 ms, 1/1024 s, 2 ms and 1/3000 s; windows of
/// 10, 100 and 128 periods; time origins from -50 s to an epoch's 1.8e9 s; times written as
/// `origin + k p` and as whole ticks divided (`(origin / p + k) * p`, a log in ms or ticks);
/// logs of a whole number of windows and of one sample more or less.
#[test]
fn a_regular_logs_windows_hold_the_same_number_of_samples() {
    let mut cases = 0;
    for p in [1e-3_f64, 1.0 / 1024.0, 2e-3, 1.0 / 3000.0] {
        for m in [10_usize, 100, 128] {
            for origin in [0.0_f64, 0.1, 1.0, 7.3, -50.0, 1e5, 1_766_568_362.0, 1.8e9] {
                for ticks in [false, true] {
                    for extra in [-1_i64, 0, 1] {
                        let n = (5 * m) as i64 + extra;
                        let o = (origin / p).round();
                        let time = |k: i64| {
                            if ticks { (o + k as f64) / (1.0 / p) } else { origin + k as f64 * p }
                        };
                        let mut rec = Recording::new(String::new(), 3600, 0.25);
                        for k in 0..n {
                            let t = time(k);
                            rec.gyro.push(t, 0.0);
                            rec.encoder.push(t, k);
                            rec.centripetal.push(t, 1.0);
                        }
                        let windows: Vec<_> = window_ranges(&rec, m as f64 * p).collect();
                        let full = (n as usize) / m;
                        let what = format!("p {p} m {m} origin {origin} ticks {ticks} n {n}");
                        assert_eq!(windows.len(), full, "{what}");
                        for (i, (t0, _, [e, g, c, a])) in windows.iter().enumerate() {
                            assert_eq!(g, &(i * m..(i + 1) * m), "{what}: window {i} at {t0}");
                            assert_eq!((e, c), (g, g), "{what}: window {i}");
                            assert!(a.is_empty());
                        }
                        cases += 1;
                    }
                }
            }
        }
    }
    assert_eq!(cases, 4 * 3 * 8 * 2 * 3);
}

/// A sensor at another rate or another phase than the gyro takes its samples from the same
/// windows: a 500 Hz accelerometer half a gyro period late gives 50 samples a 0.1 s window.
#[test]
fn a_sensor_at_another_rate_and_phase_fills_the_same_windows() {
    for origin in [0.0, 3.3, 1.8e9] {
        let mut rec = Recording::new(String::new(), 3600, 0.25);
        for k in 0..1000_i64 {
            rec.gyro.push(origin + k as f64 * 1e-3, 0.0);
            if k % 2 == 0 {
                rec.centripetal.push(origin + (k as f64 + 0.5) * 1e-3, 1.0);
            }
        }
        let windows: Vec<_> = window_ranges(&rec, 0.1).collect();
        assert_eq!(windows.len(), 10, "origin {origin}");
        for (i, (_, _, [_, g, c, _])) in windows.iter().enumerate() {
            assert_eq!((g.len(), c.len()), (100, 50), "origin {origin}, window {i}");
            assert_eq!(c.start, i * 50);
        }
    }
}

/// Nothing to window: no samples, a window that is not positive or not finite.
#[test]
fn no_windows_without_samples_or_a_window() {
    let mut rec = Recording::new(String::new(), 3600, 0.25);
    assert_eq!(window_ranges(&rec, 0.1).count(), 0);
    for k in 0..100 {
        rec.gyro.push(f64::from(k) * 1e-3, 0.0);
    }
    for w in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(window_ranges(&rec, w).count(), 0, "{w}");
    }
    assert_eq!(window_ranges(&rec, 0.1).count(), 1);
    assert_eq!(window_ranges(&rec, 0.2).count(), 0);
}

/// `check_window`, the rule of `estimate` (CLI and Python): a note exactly where
/// `window_ranges` gives no window, an error past `MAX_WINDOWS` windows.
#[test]
fn check_window_notes_a_recording_without_a_full_window() {
    use ratefuse_sim::pipeline::{MAX_WINDOWS, check_window};
    let mut rec = Recording::new(String::new(), 3600, 0.25);
    assert!(check_window(&rec, 0.1).unwrap_err().contains("no gyro, encoder or centripetal"));
    for k in 0..300 {
        rec.gyro.push(5.0 + f64::from(k) * 1e-3, 0.0);
    }
    let mut noted = 0;
    for w in [1e-3, 0.05, 0.1, 0.299, 0.3, 0.300_000_1, 0.301, 1.0, 1e3] {
        let n = window_ranges(&rec, w).count();
        match check_window(&rec, w).unwrap() {
            None => assert!(n > 0, "{w}"),
            Some(why) => {
                assert_eq!(n, 0, "{w}");
                assert!(
                    why.starts_with("the recording spans 0.299000 s, shorter than one"),
                    "{why}"
                );
                noted += 1;
            }
        }
    }
    assert_eq!(noted, 4, "0.300 000 1, 0.301, 1 and 1000 s");
    assert_eq!(window_ranges(&rec, 0.3).count(), 1);
    let tiny = 0.299 / MAX_WINDOWS / 2.0;
    assert!(check_window(&rec, tiny).unwrap_err().contains("more than 1e7"));
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(check_window(&rec, w).is_err(), "{w}");
    }
}
