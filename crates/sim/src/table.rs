//! The per-window table of `ratefuse estimate` and Python's `ratefuse.estimate`: its columns
//! and each window's cells, defined once for both.
//!
//! Rates and standard errors are in deg/s, times in s. A cell is typed: the CLI writes it with
//! its `Display` (the CSV's formatting; empty where a method gave no estimate), Python takes
//! [`Cell::value`] (NaN there).

use std::fmt;

use crate::experiment::DEG;
use crate::pipeline::{RateVar, WindowResult};

/// The columns of the estimate table, in order.
pub const ESTIMATE_COLUMNS: &[&str] = &[
    "t_start_s",
    "t_end_s",
    "gyro_ml_deg_s",
    "gyro_ml_se",
    "encoder_ml_deg_s",
    "encoder_ml_se",
    "centripetal_ml_deg_s",
    "centripetal_ml_se",
    "ml_fusion_deg_s",
    "ml_fusion_se",
    "w_gyro",
    "w_encoder",
    "w_centripetal",
    "switching_deg_s",
    "mean_deg_s",
    "ivw_classical_deg_s",
    "kalman_deg_s",
    "checked_deg_s",
    "checked_se",
    "p_fail_gyro",
    "p_fail_encoder",
    "p_fail_centripetal",
    "conflict",
    "dropped_samples",
];

/// One cell of the estimate table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    /// A time, s; written with 6 decimals.
    Time(f64),
    /// A rate, deg/s; written with 10 significant digits.
    Rate(Option<f64>),
    /// A standard error, deg/s; written with 4 significant digits.
    StdErr(Option<f64>),
    /// A fusion weight; written with 4 decimals.
    Weight(f64),
    /// A probability; written with 4 significant digits.
    Probability(Option<f64>),
    /// A flag; written as 0 or 1.
    Flag(Option<bool>),
    /// A count.
    Count(usize),
}

impl Cell {
    /// The cell as a number: NaN where it is empty, 0 or 1 for a flag.
    pub fn value(self) -> f64 {
        match self {
            Self::Time(x) | Self::Weight(x) => x,
            Self::Rate(x) | Self::StdErr(x) | Self::Probability(x) => x.unwrap_or(f64::NAN),
            Self::Flag(x) => x.map_or(f64::NAN, |b| f64::from(u8::from(b))),
            Self::Count(n) => n as f64,
        }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Time(x) => write!(f, "{x:.6}"),
            Self::Rate(Some(x)) => write!(f, "{x:.9e}"),
            Self::StdErr(Some(x)) | Self::Probability(Some(x)) => write!(f, "{x:.3e}"),
            Self::Weight(x) => write!(f, "{x:.4}"),
            Self::Flag(Some(b)) => write!(f, "{}", u8::from(b)),
            Self::Count(n) => write!(f, "{n}"),
            Self::Rate(None) | Self::StdErr(None) | Self::Probability(None) | Self::Flag(None) => {
                Ok(())
            }
        }
    }
}

/// The cells of the window from `t_start` to `t_end` (s), one per [`ESTIMATE_COLUMNS`] entry.
///
/// This is the one place that reads a [`WindowResult`] for the table.
pub fn estimate_row(t_start: f64, t_end: f64, r: &WindowResult) -> [Cell; ESTIMATE_COLUMNS.len()] {
    let rate = |x: Option<RateVar>| Cell::Rate(x.map(|x| x.rate * DEG));
    let se = |x: Option<RateVar>| Cell::StdErr(x.map(|x| x.variance.sqrt() * DEG));
    let p_fail = |k: usize| Cell::Probability(r.check.map(|c| c.failed[k]));
    [
        Cell::Time(t_start),
        Cell::Time(t_end),
        rate(r.gyro_ml),
        se(r.gyro_ml),
        rate(r.encoder_ml),
        se(r.encoder_ml),
        rate(r.centripetal_ml),
        se(r.centripetal_ml),
        rate(r.ml_fusion),
        se(r.ml_fusion),
        Cell::Weight(r.ml_weights.gyro),
        Cell::Weight(r.ml_weights.encoder),
        Cell::Weight(r.ml_weights.centripetal),
        rate(r.switching),
        rate(r.mean),
        rate(r.ivw_classical),
        rate(r.kalman),
        rate(r.checked),
        se(r.checked),
        p_fail(0),
        p_fail(1),
        p_fail(2),
        Cell::Flag(r.check.map(|c| c.conflict)),
        Cell::Count(r.screen.dropped()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_write_as_the_csv_did() {
        let r = WindowResult {
            gyro_ml: Some(RateVar { rate: 0.1 / DEG, variance: (0.002 / DEG).powi(2) }),
            ml_weights: ratefuse_core::PerSensor::from_array([0.25, 0.75, 0.0, 0.0]),
            ..WindowResult::default()
        };
        let row = estimate_row(0.1, 0.2, &r);
        let text: Vec<String> = row.iter().map(ToString::to_string).collect();
        assert_eq!(text[..4], ["0.100000", "0.200000", "1.000000000e-1", "2.000e-3"]);
        assert_eq!(text[10..13], ["0.2500", "0.7500", "0.0000"]);
        // no check: empty probabilities and flag, NaN for Python
        assert_eq!(text[19..], ["", "", "", "", "0"]);
        assert!(row[19].value().is_nan() && row[22].value().is_nan());
        assert_eq!(row[23].value(), 0.0);
        assert_eq!(Cell::Flag(Some(true)).to_string(), "1");
        assert_eq!(Cell::Flag(Some(true)).value(), 1.0);
        assert_eq!(Cell::Probability(Some(0.5)).to_string(), "5.000e-1");
    }
}
