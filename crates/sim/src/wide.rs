//! Wide logs: a row per tick, a column per sensor, in the logger's own units, read into a
//! [`Recording`] through a column map (`crates/sim/RECORDING.md`, "Wide logs").
//!
//! ```text
//! # log.csv                                  # columns.toml
//! t_ms,enc_deg,gyro_code,acc_c_g,acc_t_g     counts_per_revolution = 8388608
//! 0,92280.04,0,0.0001,-0.00003               radius_m = 0.25
//! 1,92280.05,1,,                             [columns]
//! 2,92280.06,1,0.0001,0.00001                time = "t_ms"
//!                                            encoder = "enc_deg"
//!                                            gyro = "gyro_code"
//!                                            centripetal = "acc_c_g"
//!                                            tangential = "acc_t_g"
//!                                            [units]
//!                                            time = "ms"
//!                                            encoder = "deg"
//!                                            gyro = "code"
//!                                            centripetal = "g"
//!                                            tangential = "g"
//!                                            [steps]
//!                                            gyro = 1.2e-4      # rad/s per code
//! ```
//!
//! Every reading is converted to the recording's units, SI (s, rad/s, m/s^2) and encoder counts:
//!
//! | quantity | units | to the recording |
//! |---|---|---|
//! | time | `s`, `ms`, `us`, `tick`, `datetime` | `x`, `x / 1000`, `x / 10^6`, `x * step`, seconds since the first row's date and time (kept as the metadata's `time_origin`) |
//! | encoder | `counts`, `deg`, `rad`, `rev` | `x` (an integer), `round(x * N / 360)`, `round(x * N / 2 pi)`, `round(x * N)` (N counts per revolution) |
//! | gyro | `rad/s`, `deg/s`, `deg/h`, `code` | `x`, `x pi / 180`, `x pi / 648000`, `x * step` |
//! | accelerometers | `m/s^2`, `g`, `mg`, `code` | `x`, `x g0`, `x g0 / 1000`, `x * step` (g0 = `gravity_m_s2`, by default 9.80665) |
//!
//! An empty cell is no sample of that sensor in that row (loggers sample sensors at different
//! rates); a row whose cells are all empty is skipped. Columns the map does not name are
//! ignored. The map is checked when it is built ([`ColumnMap::from_spec`]): unknown keys and
//! units, a step missing or given where none is meant, a column named twice; its errors name
//! the map's file, line and key. The log's errors name the log's file, line and column.
//!
//! The map also says the logger's dialect: `delimiter`, `decimal` (`,` for `0,5`),
//! `header_line` (a preamble before the header, not read) and `skip_after_header` (a row of
//! units), and `missing` (what it writes for no sample). A log read in the wrong dialect fails
//! with a hint naming the key to set.
//! An encoder logged as it rolls over (an angle in [0, 360), a 32-bit counter) is unwrapped
//! with `encoder_wrap`.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use chrono::{DateTime, NaiveDateTime};
use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError, FieldError};
use crate::recording::{
    Recording, RecordingError, Sensor, csv_reader, csv_rows, newlines, parse_finite,
};

/// The metadata key of the map's `gravity_m_s2`, where it is not [`STANDARD_GRAVITY`].
pub const GRAVITY_KEY: &str = "gravity_m_s2";

/// Standard gravity, m/s^2: the `g` of the accelerometer units unless the map's
/// `gravity_m_s2` says otherwise.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The largest integer below which every integer is an `f64`: encoder counts written as
/// decimals (`2150405346.0`) are taken up to it.
const EXACT_INTEGERS: f64 = 9_007_199_254_740_992.0;

/// The column map as written: the TOML file's keys, or the same keys as Python dicts.
///
/// Checked and resolved by [`ColumnMap::from_spec`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Which column holds what (`[columns]`).
    pub columns: ColumnNames,
    /// Their units (`[units]`); SI and counts where absent.
    #[serde(default)]
    pub units: UnitNames,
    /// The size of one step of a `tick` or `code` unit (`[steps]`).
    #[serde(default)]
    pub steps: Steps,
    /// Encoder counts per revolution (the recording's resolution for an angle column).
    pub counts_per_revolution: u64,
    /// Radius of the accelerometers from the axis, m.
    pub radius_m: f64,
    /// Name of the stand profile.
    #[serde(default)]
    pub profile: String,
    /// The `g` of the `g` and `mg` units, m/s^2 (default [`STANDARD_GRAVITY`]).
    #[serde(default)]
    pub gravity_m_s2: Option<f64>,
    /// The field separator, one character (default `,`; `"\t"` for tab-separated logs).
    #[serde(default)]
    pub delimiter: Option<String>,
    /// The decimal mark of the numbers, `.` (default) or `,` (the logs of a locale that writes
    /// `0,5`, with another delimiter, usually `;`).
    #[serde(default)]
    pub decimal: Option<String>,
    /// The 1-based line of the header; the lines before it, whatever they hold (a logger's
    /// preamble), are not read. By default the first line that is not blank or a `#` comment.
    #[serde(default)]
    pub header_line: Option<u64>,
    /// Rows right after the header that are not data (a row of units), skipped (default 0).
    #[serde(default)]
    pub skip_after_header: Option<u64>,
    /// Where the logged encoder rolls over, in its column's unit: `360` for an angle in deg
    /// logged in [0, 360), `1` in rev, `4294967296` for a 32-bit counter in counts. The reader
    /// unwraps it (the table turns less than half of it between two encoder samples). By
    /// default the encoder is cumulative.
    #[serde(default)]
    pub encoder_wrap: Option<f64>,
    /// Cell texts that mean no sample, besides an empty cell (`["NaN", "NA"]`: a logger that
    /// writes them for a sensor without a sample in that row).
    #[serde(default)]
    pub missing: Vec<String>,
    /// Free metadata of the recording (`[metadata]`: the date, the operator...).
    #[serde(default)]
    pub metadata: BTreeMap<String, String>,
}

/// The `[columns]` table: column names of the log's header. Only `time` is required.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnNames {
    /// The timestamp column.
    pub time: String,
    /// The encoder column.
    pub encoder: Option<String>,
    /// The gyro column.
    pub gyro: Option<String>,
    /// The centripetal accelerometer column.
    #[serde(alias = "acc_centripetal")]
    pub centripetal: Option<String>,
    /// The tangential accelerometer column.
    #[serde(alias = "acc_tangential")]
    pub tangential: Option<String>,
}

/// The `[units]` table: unit names (see the module doc), SI and counts where absent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitNames {
    /// `s`, `ms`, `us` or `tick`.
    pub time: Option<String>,
    /// `counts`, `deg`, `rad` or `rev`.
    pub encoder: Option<String>,
    /// `rad/s`, `deg/s`, `deg/h` or `code`.
    pub gyro: Option<String>,
    /// `m/s^2`, `g`, `mg` or `code`.
    #[serde(alias = "acc_centripetal")]
    pub centripetal: Option<String>,
    /// `m/s^2`, `g`, `mg` or `code`.
    #[serde(alias = "acc_tangential")]
    pub tangential: Option<String>,
}

/// The `[steps]` table: what one tick or one output code is worth.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Steps {
    /// One tick, for `units.time = "tick"`.
    pub time: Option<Step>,
    /// One code, for `units.gyro = "code"`.
    pub gyro: Option<Step>,
    /// One code, for `units.centripetal = "code"`.
    #[serde(alias = "acc_centripetal")]
    pub centripetal: Option<Step>,
    /// One code, for `units.tangential = "code"`.
    #[serde(alias = "acc_tangential")]
    pub tangential: Option<Step>,
}

/// A step: a number in the quantity's SI unit (s, rad/s, m/s^2), or a number with one of its
/// units, `"0.0069 deg/s"`, `"1 ms"`, `"0.01 mg"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Step {
    /// In the SI unit.
    Si(f64),
    /// `"<number> <unit>"`.
    WithUnit(String),
}

impl<'de> Deserialize<'de> for Step {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct StepVisitor;
        impl Visitor<'_> for StepVisitor {
            type Value = Step;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number (in s, rad/s or m/s^2) or a number with a unit (\"1 ms\")")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Step, E> {
                Ok(Step::Si(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Step, E> {
                Ok(Step::Si(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Step, E> {
                Ok(Step::Si(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Step, E> {
                Ok(Step::WithUnit(v.to_owned()))
            }
        }
        deserializer.deserialize_any(StepVisitor)
    }
}

/// A linear conversion to the recording's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scale {
    /// `x` (already in the recording's unit).
    One,
    /// `x * factor`.
    Times(f64),
    /// `x / divisor` (exact for integers: `ms / 1000` gives the bits of `k / 1000.0`).
    Over(f64),
    /// A date and time of day (text, [`parse_datetime`]), to seconds since the log's first.
    DateTime,
}

impl Scale {
    fn apply(self, x: f64) -> f64 {
        match self {
            // a datetime is not a number: the reader converts its text (`since_origin`)
            Self::One | Self::DateTime => x,
            Self::Times(f) => x * f,
            Self::Over(d) => x / d,
        }
    }
}

/// What kind of quantity a column holds (for its units).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Time,
    Angle,
    Rate,
    Acceleration,
}

impl Quantity {
    /// The units of the quantity, as `(names, scale)`; `None` for the stepped unit (`tick`,
    /// `code`), whose scale is its step.
    fn units(self, gravity: f64) -> Vec<(&'static [&'static str], Option<Scale>)> {
        use core::f64::consts::PI;
        match self {
            Self::Time => vec![
                (&["s"], Some(Scale::One)),
                (&["ms"], Some(Scale::Over(1e3))),
                (&["us", "µs"], Some(Scale::Over(1e6))),
                (&["tick", "ticks"], None),
                (&["datetime"], Some(Scale::DateTime)),
            ],
            // the encoder's scale is in revolutions (counts = round(scale(x) * N))
            Self::Angle => vec![
                (&["counts", "count"], Some(Scale::One)),
                (&["deg"], Some(Scale::Over(360.0))),
                (&["rad"], Some(Scale::Over(core::f64::consts::TAU))),
                (&["rev"], Some(Scale::One)),
            ],
            Self::Rate => vec![
                (&["rad/s"], Some(Scale::One)),
                (&["deg/s"], Some(Scale::Times(PI / 180.0))),
                (&["deg/h"], Some(Scale::Times(PI / 648_000.0))),
                (&["code", "codes", "lsb"], None),
            ],
            Self::Acceleration => vec![
                (&["m/s^2", "m/s2"], Some(Scale::One)),
                (&["g"], Some(Scale::Times(gravity))),
                (&["mg"], Some(Scale::Times(gravity / 1e3))),
                (&["code", "codes", "lsb"], None),
            ],
        }
    }

    /// The unit's scale (`Ok(None)`: the stepped unit), or the list of the known units.
    fn parse(self, name: &str, gravity: f64) -> Result<Option<Scale>, String> {
        let units = self.units(gravity);
        for (names, scale) in &units {
            if names.contains(&name) {
                return Ok(*scale);
            }
        }
        let known: Vec<&str> = units.iter().map(|(n, _)| n[0]).collect();
        Err(format!("unknown unit `{name}` (expected {})", known.join(", ")))
    }
}

/// One mapped column and how to convert it.
#[derive(Debug, Clone, PartialEq)]
struct Channel {
    /// The column's name in the log's header.
    column: String,
    /// To the recording's unit (for the encoder: to revolutions, unless `counts`).
    scale: Scale,
    /// The encoder column holds integer counts.
    counts: bool,
    /// The map's line of `columns.<key>`, where the map came from a file.
    map_line: Option<usize>,
}

/// Where the logged encoder rolls over, in its column's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Wrap {
    /// Integer counts: every `m`.
    Counts(i64),
    /// An angle: every `m` of its unit.
    Angle(f64),
}

/// The unwrapping state of the encoder: the last logged value and the whole turns of the
/// roll-over added to it.
#[derive(Debug, Clone, Copy, Default)]
struct Unwrap {
    last: Option<f64>,
    last_count: Option<i64>,
    turns: i64,
}

impl Unwrap {
    /// The cumulative count of logged count `c` of a counter that rolls over every `m`: the
    /// whole turns of `m` that bring its step from the last count into [-m/2, m/2) added.
    fn counts(&mut self, c: i64, m: i64) -> Result<i64, String> {
        let (m, wide) = (i128::from(m), i128::from(c));
        if let Some(last) = self.last_count {
            let step = wide - i128::from(last);
            let k = (step + m / 2).div_euclid(m);
            self.turns = i64::try_from(i128::from(self.turns) - k)
                .map_err(|_| format!("the count {c} unwrapped is beyond the range of i64"))?;
        }
        self.last_count = Some(c);
        i64::try_from(wide + i128::from(self.turns) * m)
            .map_err(|_| format!("the count {c} unwrapped is beyond the range of i64"))
    }

    /// The cumulative angle of logged angle `x` (in its unit) that rolls over every `m`.
    fn angle(&mut self, x: f64, m: f64) -> f64 {
        if let Some(last) = self.last {
            let k = ((x - last) / m + 0.5).floor();
            // k is a whole number of turns well inside i64 for any finite step of a log
            self.turns -= k as i64;
        }
        self.last = Some(x);
        x + self.turns as f64 * m
    }
}

/// A checked column map: which column holds what, in which unit, and the recording's
/// metadata. Reads wide CSV logs ([`ColumnMap::read_csv`]) and tables of arrays
/// ([`ColumnMap::from_columns`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnMap {
    /// Where the map came from (its file, or `column map`).
    source_name: String,
    time: Channel,
    /// Encoder, gyro, centripetal, tangential (the order of [`Sensor::ALL`]).
    sensors: [Option<Channel>; 4],
    delimiter: u8,
    /// The decimal mark is `,` (not `.`).
    decimal_comma: bool,
    /// The header's 1-based line, if the map fixes it.
    header_line: Option<u64>,
    /// Rows after the header that are not data.
    skip_after_header: u64,
    /// The encoder's roll-over, in its column's unit.
    encoder_wrap: Option<Wrap>,
    /// Cell texts that mean no sample.
    missing: Vec<String>,
    /// An empty recording with the map's metadata.
    template: Recording,
}

/// One cell of a wide table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    /// No sample (an empty CSV cell, a NaN of a float array).
    Empty,
    /// A CSV cell, trimmed.
    Text(&'a str),
    /// An integer.
    Int(i64),
    /// A float (NaN: empty).
    Float(f64),
    /// A date and time, ns since 1970-01-01 00:00 UTC.
    DateTime(i64),
}

/// A column of a table of arrays ([`ColumnMap::from_columns`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Column<'a> {
    /// Floats; NaN marks a row without a sample.
    Floats(&'a [f64]),
    /// Integers (every row has a sample).
    Ints(&'a [i64]),
    /// Dates and times as nanoseconds since 1970-01-01 00:00 UTC (numpy's `datetime64[ns]`);
    /// `i64::MIN` (`NaT`) marks a row without a sample. For `units.time = "datetime"`.
    DateTimes(&'a [i64]),
}

impl Column<'_> {
    fn len(&self) -> usize {
        match self {
            Self::Floats(v) => v.len(),
            Self::Ints(v) | Self::DateTimes(v) => v.len(),
        }
    }

    fn cell(&self, i: usize) -> Cell<'static> {
        match self {
            Self::Floats(v) => Cell::Float(v[i]),
            Self::Ints(v) => Cell::Int(v[i]),
            Self::DateTimes(v) if v[i] == i64::MIN => Cell::Empty,
            Self::DateTimes(v) => Cell::DateTime(v[i]),
        }
    }
}

impl Cell<'_> {
    fn is_empty(&self) -> bool {
        match self {
            Self::Empty => true,
            Self::Text(s) => s.is_empty(),
            Self::Float(x) => x.is_nan(),
            Self::Int(_) | Self::DateTime(_) => false,
        }
    }

    /// The cell as a finite number.
    fn number(&self) -> Result<f64, String> {
        match *self {
            Self::Text(s) => parse_finite(s),
            Self::Int(i) => Ok(i as f64),
            Self::Float(x) if x.is_finite() => Ok(x),
            Self::Float(x) => Err(format!("must be finite, got {x}")),
            Self::DateTime(_) => Err("a date and time, not a number (for the time column, \
                                      set `units.time = \"datetime\"`)"
                .to_owned()),
            Self::Empty => Err("empty".to_owned()),
        }
    }

    /// The cell as an integer count (decimals with no fraction, `12.0`, up to 2^53).
    fn count(&self) -> Result<i64, String> {
        match *self {
            Self::Int(i) => return Ok(i),
            Self::Text(s) => {
                if let Ok(c) = s.parse::<i64>() {
                    return Ok(c);
                }
                if s.parse::<f64>().is_err() {
                    return Err(format!("not an integer count: `{s}`"));
                }
            }
            Self::Float(_) | Self::Empty | Self::DateTime(_) => {}
        }
        let x = self.number()?;
        if x.fract() == 0.0 && x.abs() <= EXACT_INTEGERS {
            Ok(x as i64)
        } else {
            let shown = if let Self::Text(s) = *self { s.to_owned() } else { x.to_string() };
            Err(format!("encoder count must be an integer, got `{shown}`"))
        }
    }
}

/// The map key of a sensor (`[columns]`, `[units]`, `[steps]`).
const fn key(sensor: Sensor) -> &'static str {
    match sensor {
        Sensor::Encoder => "encoder",
        Sensor::Gyro => "gyro",
        Sensor::Centripetal => "centripetal",
        Sensor::Tangential => "tangential",
    }
}

/// A step in its quantity's SI unit (revolutions for none: the encoder has no step).
fn step_value(
    step: &Step,
    quantity: Quantity,
    gravity: f64,
    field: &str,
) -> Result<f64, FieldError> {
    let value = match step {
        Step::Si(x) => *x,
        Step::WithUnit(text) => {
            let (number, unit) = text.trim().split_once(char::is_whitespace).ok_or_else(|| {
                FieldError::new(
                    field,
                    format!("expected a number and a unit, e.g. \"0.0069 deg/s\", got {text:?}"),
                )
            })?;
            let x = parse_finite(number).map_err(|m| FieldError::new(field, m))?;
            match quantity.parse(unit.trim(), gravity) {
                Ok(Some(scale)) => scale.apply(x),
                Ok(None) => {
                    return Err(FieldError::new(
                        field,
                        format!("a step is given in a physical unit, not in `{}`", unit.trim()),
                    ));
                }
                Err(m) => return Err(FieldError::new(field, m)),
            }
        }
    };
    config::check::positive(field, value)?;
    Ok(value)
}

impl ColumnMap {
    /// Loads a column map from a TOML file.
    ///
    /// # Errors
    ///
    /// The file cannot be read, is not valid TOML, has an unknown key or a value of the wrong
    /// type, or fails the checks of [`ColumnMap::from_spec`]: the error names the file, the
    /// line and the key.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::io_error(&name, e))?;
        Self::from_toml_str(&text, &name)
    }

    /// A column map from TOML text; `source_name` names it in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let spec: Spec = config::from_toml_str(text, source_name, |_| Ok(()))?;
        let mut map = Self::from_spec(&spec, source_name)
            .map_err(|e| ConfigError::invalid(text, source_name, e))?;
        map.time.map_line = config::line_of_field(text, "columns.time");
        for sensor in Sensor::ALL {
            if let Some(channel) = &mut map.sensors[sensor.index()] {
                channel.map_line = config::line_of_field(text, &format!("columns.{}", key(sensor)));
            }
        }
        Ok(map)
    }

    /// Checks a map and resolves its units; `source_name` is where it came from (named when a
    /// log lacks one of its columns).
    ///
    /// # Errors
    ///
    /// A unit unknown for its quantity, a unit or step for a column the map does not name, a
    /// `tick` or `code` unit without its step or a step for another unit, a step or gravity
    /// that is not positive, an empty column name or one named twice, a delimiter that is not
    /// one character, a count per revolution of 0 or a radius that is not positive, or
    /// metadata that is reserved or not on one line. The error's field is the map's key
    /// (`units.gyro`, `steps.time`, `metadata.operator`).
    pub fn from_spec(spec: &Spec, source_name: &str) -> Result<Self, FieldError> {
        let gravity = spec.gravity_m_s2.unwrap_or(STANDARD_GRAVITY);
        config::check::positive("gravity_m_s2", gravity)?;
        if spec.counts_per_revolution == 0 {
            return Err(FieldError::new("counts_per_revolution", "must be positive, got 0"));
        }
        config::check::positive("radius_m", spec.radius_m)?;
        let delimiter = match spec.delimiter.as_deref() {
            None => b',',
            Some(d) => match d.as_bytes() {
                [b] if b.is_ascii() && !matches!(b, b'"' | b'#' | b'\n' | b'\r') => *b,
                _ => {
                    return Err(FieldError::new(
                        "delimiter",
                        format!(
                            "must be one ASCII character other than `\"`, `#` or a line end, got {d:?}"
                        ),
                    ));
                }
            },
        };

        let decimal_comma = match spec.decimal.as_deref() {
            None | Some(".") => false,
            Some(",") if delimiter == b',' => {
                return Err(FieldError::new(
                    "decimal",
                    "`,` is also the delimiter: a log with decimal commas separates its fields \
                     with another character (set `delimiter`, usually `;`)",
                ));
            }
            Some(",") => true,
            Some(d) => {
                return Err(FieldError::new("decimal", format!("must be `.` or `,`, got {d:?}")));
            }
        };
        if spec.header_line == Some(0) {
            return Err(FieldError::new("header_line", "lines count from 1, got 0"));
        }
        let skip_after_header = spec.skip_after_header.unwrap_or(0);
        let mut missing = Vec::with_capacity(spec.missing.len());
        for m in &spec.missing {
            let m = m.trim();
            if m.is_empty() {
                return Err(FieldError::new("missing", "an empty cell is already no sample"));
            }
            missing.push(m.to_owned());
        }

        let c = &spec.columns;
        let u = &spec.units;
        let s = &spec.steps;
        let columns = [&c.encoder, &c.gyro, &c.centripetal, &c.tangential];
        let units = [&u.encoder, &u.gyro, &u.centripetal, &u.tangential];
        let steps = [&None, &s.gyro, &s.centripetal, &s.tangential];
        let quantities =
            [Quantity::Angle, Quantity::Rate, Quantity::Acceleration, Quantity::Acceleration];

        let channel = |key: &str,
                       column: &str,
                       unit: Option<&str>,
                       step: Option<&Step>,
                       quantity: Quantity|
         -> Result<Channel, FieldError> {
            if column.is_empty() {
                return Err(FieldError::new(format!("columns.{key}"), "must not be empty"));
            }
            let default = match quantity {
                Quantity::Time => "s",
                Quantity::Angle => "counts",
                Quantity::Rate => "rad/s",
                Quantity::Acceleration => "m/s^2",
            };
            let unit = unit.unwrap_or(default);
            let unit_field = format!("units.{key}");
            let step_field = format!("steps.{key}");
            let scale = match (
                quantity.parse(unit, gravity).map_err(|m| FieldError::new(&unit_field, m))?,
                step,
            ) {
                (Some(scale), None) => scale,
                (None, Some(step)) => {
                    Scale::Times(step_value(step, quantity, gravity, &step_field)?)
                }
                (None, None) => {
                    return Err(FieldError::new(
                        &unit_field,
                        format!(
                            "`{unit}` needs its step: `{step_field}` (what one {unit} is worth)"
                        ),
                    ));
                }
                (Some(_), Some(_)) => {
                    return Err(FieldError::new(
                        &step_field,
                        format!(
                            "a step is for a `tick` or `code` unit, but {unit_field} is `{unit}`"
                        ),
                    ));
                }
            };
            let counts = quantity == Quantity::Angle && matches!(unit, "counts" | "count");
            Ok(Channel { column: column.to_owned(), scale, counts, map_line: None })
        };

        let time = channel("time", &c.time, u.time.as_deref(), s.time.as_ref(), Quantity::Time)?;
        let mut sensors: [Option<Channel>; 4] = [None, None, None, None];
        let mut seen: Vec<(&str, String)> = vec![("time", c.time.clone())];
        for sensor in Sensor::ALL {
            let i = sensor.index();
            let key = key(sensor);
            let Some(column) = columns[i] else {
                let orphan = if units[i].is_some() {
                    Some("units")
                } else if steps[i].is_some() {
                    Some("steps")
                } else {
                    None
                };
                if let Some(table) = orphan {
                    return Err(FieldError::new(
                        format!("{table}.{key}"),
                        format!("given, but the map names no {key} column (columns.{key})"),
                    ));
                }
                continue;
            };
            if let Some((other, _)) = seen.iter().find(|(_, name)| name == column) {
                return Err(FieldError::new(
                    format!("columns.{key}"),
                    format!("column `{column}` is also columns.{other}"),
                ));
            }
            seen.push((key, column.clone()));
            sensors[i] =
                Some(channel(key, column, units[i].as_deref(), steps[i].as_ref(), quantities[i])?);
        }

        // the roll-over in the encoder column's unit: whole counts for a counts column
        let encoder_wrap = match (spec.encoder_wrap, &sensors[Sensor::Encoder.index()]) {
            (None, _) => None,
            (Some(m), _) if !(m.is_finite() && m > 0.0) => {
                return Err(FieldError::new(
                    "encoder_wrap",
                    format!("must be positive and finite, got {m}"),
                ));
            }
            (Some(_), None) => {
                return Err(FieldError::new(
                    "encoder_wrap",
                    "given, but the map names no encoder column (columns.encoder)",
                ));
            }
            (Some(m), Some(enc)) if enc.counts => {
                if m.fract() != 0.0 || m > EXACT_INTEGERS {
                    return Err(FieldError::new(
                        "encoder_wrap",
                        format!(
                            "the encoder is in counts: a whole number of counts up to 2^53, got {m}"
                        ),
                    ));
                }
                Some(Wrap::Counts(m as i64))
            }
            (Some(m), Some(_)) => Some(Wrap::Angle(m)),
        };

        let mut template =
            Recording::new(spec.profile.clone(), spec.counts_per_revolution, spec.radius_m);
        template.metadata.clone_from(&spec.metadata);
        // a gravity of the map's own, for the accelerometers' log step (`pipeline::on_log_grid`)
        if let Some(g) = spec.gravity_m_s2.filter(|&g| g != STANDARD_GRAVITY) {
            template.metadata.insert(GRAVITY_KEY.to_owned(), format!("{g:?}"));
        }
        template.check(source_name).map_err(|e| {
            let field = e.field.unwrap_or_default();
            let field = if spec.metadata.contains_key(&field) {
                format!("metadata.{field}")
            } else {
                field
            };
            FieldError::new(field, e.message)
        })?;
        Ok(Self {
            source_name: source_name.to_owned(),
            time,
            sensors,
            delimiter,
            decimal_comma,
            header_line: spec.header_line,
            skip_after_header,
            encoder_wrap,
            missing,
            template,
        })
    }

    /// Reads a wide CSV log (format in `crates/sim/RECORDING.md`, "Wide logs").
    ///
    /// # Errors
    ///
    /// The file cannot be read, its header lacks a column of the map, or a row is malformed:
    /// the error names the file, the line and the column.
    pub fn read_csv(&self, path: impl AsRef<Path>) -> Result<Recording, RecordingError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| RecordingError::io(&name, e))?;
        self.from_csv_reader(BufReader::new(file), &name)
    }

    /// Reads a wide CSV log from any reader; `source_name` is used in errors.
    pub fn from_csv_reader<R: Read>(
        &self,
        mut reader: R,
        source_name: &str,
    ) -> Result<Recording, RecordingError> {
        let mut whole = Vec::new();
        reader.read_to_end(&mut whole).map_err(|e| RecordingError::io(source_name, e))?;
        let err = |line: u64, field: Option<&str>, message: String| {
            RecordingError::at(source_name, Some(line), field, message)
        };
        // the header's line, if the map fixes it: the lines before it are not read
        let (body, first_line) = match self.header_line {
            None => (whole.as_slice(), 1),
            Some(n) => (body_from_line(&whole, n, source_name)?, n),
        };
        let mut header: Option<(u64, Vec<String>)> = None;
        let mut skip = self.skip_after_header;
        let mut data_seen = false;
        // column indices of time and the sensors
        let mut index = [0usize; 5];
        let mut builder = Builder::new(self, "line");
        let column_name = |i: usize| header_names(body, self.delimiter, i);
        csv_rows(body, first_line, self.delimiter, source_name, column_name, |line, record| {
            let Some((header_line, names)) = &header else {
                let names: Vec<String> = record.iter().map(str::to_owned).collect();
                for (k, channel) in self.channels() {
                    let Some(channel) = channel else { continue };
                    let found: Vec<usize> = names
                        .iter()
                        .enumerate()
                        .filter(|(_, n)| **n == channel.column)
                        .map(|(i, _)| i)
                        .collect();
                    match found.as_slice() {
                        [i] => index[k] = *i,
                        [] => {
                            return Err(err(
                                line,
                                Some(&channel.column),
                                format!(
                                    "no such column in the header (named by columns.{} of {}); \
                                     the header has {}{}",
                                    channel_key(k),
                                    self.map_place(channel),
                                    names.join(", "),
                                    self.header_hint(&names, body, first_line, &channel.column),
                                ),
                            ));
                        }
                        _ => {
                            return Err(err(
                                line,
                                Some(&channel.column),
                                format!("the header has {} columns of this name", found.len()),
                            ));
                        }
                    }
                }
                header = Some((line, names));
                return Ok(());
            };
            if skip > 0 {
                skip -= 1;
                return Ok(());
            }
            let first_data = !data_seen;
            data_seen = true;
            if record.len() != names.len() {
                return Err(err(
                    line,
                    None,
                    format!(
                        "expected {} columns (as the header on line {header_line}), got {}",
                        names.len(),
                        record.len()
                    ),
                ));
            }
            // the mapped cells' text: empty where the log says no sample (`missing`, as
            // written), a decimal comma made a point
            let mut text: [Cow<'_, str>; 5] = Default::default();
            for (k, channel) in self.channels() {
                if let Some(channel) = channel {
                    let cell = &record[index[k]];
                    text[k] = if self.missing.iter().any(|m| m == cell) {
                        Cow::Borrowed("")
                    } else if channel.scale == Scale::DateTime {
                        // a date's dots and a time's decimal comma are the datetime parser's
                        Cow::Borrowed(cell)
                    } else {
                        self.decimal_point(cell)
                            .map_err(|message| err(line, Some(&channel.column), message))?
                    };
                }
            }
            let cell = |k: usize| {
                if self.channel(k).is_some() { Cell::Text(&text[k]) } else { Cell::Empty }
            };
            builder.row(line, cell(0), [cell(1), cell(2), cell(3), cell(4)]).map_err(
                |(k, message)| {
                    let column = self.channel(k).map(|c| c.column.as_str());
                    let mut hint = if self.decimal_comma {
                        String::new()
                    } else {
                        decimal_comma_hint(&text[k], &message).to_owned()
                    };
                    if k == 0 && message.starts_with("not a") && parse_datetime(&text[k]).is_ok() {
                        " (a date and time? set `units.time = \"datetime\"` in the column map)"
                            .clone_into(&mut hint);
                    }
                    if hint.is_empty() && text[k].eq_ignore_ascii_case("nan") {
                        hint = format!(
                            " (no sample in this row? set `missing = [\"{}\"]` in the column map)",
                            &text[k]
                        );
                    }
                    if hint.is_empty() && first_data && message.starts_with("not a") {
                        // the first row after the header, and not numbers: a row of units?
                        hint = format!(
                            " (is this row the header's units, not data? set \
                             `skip_after_header = {}` in the column map)",
                            self.skip_after_header + 1
                        );
                    }
                    err(line, column, format!("{message}{hint}"))
                },
            )
        })?;
        if header.is_none() {
            return Err(RecordingError::at(
                source_name,
                None,
                None,
                format!("no header line (expected one naming the column `{}`)", self.time.column),
            ));
        }
        Ok(builder.finish())
    }

    /// A recording from a table of arrays (a pandas DataFrame's columns, a dict of numpy
    /// arrays): `columns` by name, each with one entry per row. Columns the map does not name
    /// are not read (they may be given empty, to be listed when one the map names is missing). `source_name` is used in errors,
    /// which name the column and the row (`DataFrame: gyro_code[17]: must be finite`).
    ///
    /// # Errors
    ///
    /// A column of the map is missing, the columns differ in length, or a value is malformed.
    pub fn from_columns(
        &self,
        columns: &[(&str, Column<'_>)],
        source_name: &str,
    ) -> Result<Recording, RecordingError> {
        let bad = |field: Option<&str>, message: String| {
            RecordingError::at(source_name, None, field, message)
        };
        let names: Vec<&str> = columns.iter().map(|(n, _)| *n).collect();
        let mut found: [Option<Column<'_>>; 5] = [None; 5];
        let mut rows: Option<(usize, &str)> = None;
        for (k, channel) in self.channels() {
            let Some(channel) = channel else { continue };
            let Some((_, column)) = columns.iter().find(|(n, _)| *n == channel.column) else {
                return Err(bad(
                    Some(&channel.column),
                    format!(
                        "no such column (named by columns.{} of {}); the columns are {}",
                        channel_key(k),
                        self.map_place(channel),
                        names.join(", ")
                    ),
                ));
            };
            match rows {
                Some((n, first)) if n != column.len() => {
                    return Err(bad(
                        Some(&channel.column),
                        format!("has {} rows but {first} has {n}", column.len()),
                    ));
                }
                Some(_) => {}
                None => rows = Some((column.len(), &channel.column)),
            }
            found[k] = Some(*column);
        }
        let n = rows.map_or(0, |(n, _)| n);
        let mut builder = Builder::new(self, "row");
        let get = |k: usize, i: usize| found[k].map_or(Cell::Empty, |c| c.cell(i));
        for i in 0..n {
            builder
                .row(i as u64, get(0, i), [get(1, i), get(2, i), get(3, i), get(4, i)])
                .map_err(|(k, message)| {
                    let column = self.channel(k).map_or("", |c| c.column.as_str());
                    bad(Some(&format!("{column}[{i}]")), message)
                })?;
        }
        Ok(builder.finish())
    }

    /// The log's columns the map names (time first, then the sensors present).
    pub fn column_names(&self) -> Vec<&str> {
        self.channels().filter_map(|(_, c)| c.map(|c| c.column.as_str())).collect()
    }

    /// The time channel (0) and the sensors' (1-4, the order of [`Sensor::ALL`]).
    fn channels(&self) -> impl Iterator<Item = (usize, Option<&Channel>)> {
        core::iter::once((0, Some(&self.time)))
            .chain(self.sensors.iter().enumerate().map(|(i, c)| (i + 1, c.as_ref())))
    }

    fn channel(&self, k: usize) -> Option<&Channel> {
        if k == 0 { Some(&self.time) } else { self.sensors[k - 1].as_ref() }
    }

    /// `map.toml:4` or `the column map`.
    /// A hint for a header that lacks `column`: another delimiter, or a later line that has
    /// it (a preamble before the header: `header_line`).
    fn header_hint(&self, names: &[String], body: &[u8], first_line: u64, column: &str) -> String {
        let candidates = std::iter::once(self.delimiter).chain(OTHER_DELIMITERS);
        let later =
            body.split(|&b| b == b'\n').enumerate().skip(1).take(1000).find_map(|(i, line)| {
                let line = String::from_utf8_lossy(line);
                let d = candidates.clone().find(|&d| {
                    line.split(char::from(d)).any(|f| f.trim().trim_matches('"') == column)
                })?;
                Some((first_line + i as u64, d))
            });
        match later {
            Some((n, d)) => {
                let delimiter = if d == self.delimiter {
                    String::new()
                } else {
                    format!(" and `delimiter = \"{}\"`", shown(d))
                };
                format!(
                    " (line {n} has a `{column}` field: is it the header? set `header_line = \
                     {n}`{delimiter} in the column map)"
                )
            }
            None => self.delimiter_hint(names),
        }
    }

    /// A hint for a header read as one field that another delimiter would split.
    fn delimiter_hint(&self, names: &[String]) -> String {
        let [only] = names else { return String::new() };
        OTHER_DELIMITERS
            .into_iter()
            .filter(|&d| d != self.delimiter && only.as_bytes().contains(&d))
            .map(|d| {
                let shown = shown(d);
                format!(" (one field: is it separated by `{shown}`? set `delimiter = \"{shown}\"` in the column map)")
            })
            .next()
            .unwrap_or_default()
    }

    /// A mapped cell's text with the map's decimal mark made `.`; a cell with a `.` under a
    /// decimal comma is an error (a `.` there is no decimal point, and no thousands separator
    /// is read).
    fn decimal_point<'c>(&self, text: &'c str) -> Result<Cow<'c, str>, String> {
        if !self.decimal_comma {
            return Ok(Cow::Borrowed(text));
        }
        if text.contains('.') {
            return Err(format!(
                "`{text}` has a `.`, but the map's decimal mark is `,` (decimal = \",\")"
            ));
        }
        Ok(if text.contains(',') {
            Cow::Owned(text.replace(',', "."))
        } else {
            Cow::Borrowed(text)
        })
    }

    fn map_place(&self, channel: &Channel) -> String {
        match channel.map_line {
            Some(line) => format!("{}:{line}", self.source_name),
            None => self.source_name.clone(),
        }
    }
}

/// The body from line `n` on (the header's line), checked to be a line that is not blank
/// or a `#` comment.
fn body_from_line<'b>(
    whole: &'b [u8],
    n: u64,
    source_name: &str,
) -> Result<&'b [u8], RecordingError> {
    let lines = || {
        let newlines = newlines(whole);
        newlines + u64::from(!whole.ends_with(b"\n") && !whole.is_empty())
    };
    let too_short = |total: u64| {
        RecordingError::at(
            source_name,
            None,
            None,
            format!(
                "header_line is {n}, but the log has {total} line{}",
                if total == 1 { "" } else { "s" }
            ),
        )
    };
    let mut start = 0;
    for _ in 1..n {
        match whole[start..].iter().position(|&b| b == b'\n') {
            Some(end) => start += end + 1,
            None => return Err(too_short(lines())),
        }
    }
    if start == whole.len() {
        return Err(too_short(lines()));
    }
    let body = &whole[start..];
    let line = body.split(|&b| b == b'\n').next().unwrap_or_default();
    let line = line.strip_suffix(b"\r").unwrap_or(line);
    if line.iter().all(u8::is_ascii_whitespace) || line.first() == Some(&b'#') {
        let what = if line.first() == Some(&b'#') { "a `#` comment" } else { "blank" };
        return Err(RecordingError::at(
            source_name,
            Some(n),
            None,
            format!("header_line is {n}, but the line is {what}, not the header"),
        ));
    }
    Ok(body)
}

/// A date and time of day as loggers write it: `2026-12-24 09:26:02.123` (or with a `T`, or
/// `2026/12/24`, or day first with dots, `24.12.2026`), seconds with any fraction (`.` or `,`)
/// or none, and an optional zone (`Z`, `+03:00`), taken to UTC. Without a zone the time is as
/// written (the differences between rows are what the recording keeps).
fn parse_datetime(text: &str) -> Result<NaiveDateTime, String> {
    // the dates, each with a `T` or a space before the time of day
    const NAIVE: [&str; 6] = [
        "%Y-%m-%dT%H:%M:%S%.f",
        "%Y-%m-%d %H:%M:%S%.f",
        "%Y/%m/%dT%H:%M:%S%.f",
        "%Y/%m/%d %H:%M:%S%.f",
        "%d.%m.%YT%H:%M:%S%.f",
        "%d.%m.%Y %H:%M:%S%.f",
    ];
    const ZONED: [&str; 6] = [
        "%Y-%m-%dT%H:%M:%S%.f%:z",
        "%Y-%m-%d %H:%M:%S%.f%:z",
        "%Y/%m/%dT%H:%M:%S%.f%:z",
        "%Y/%m/%d %H:%M:%S%.f%:z",
        "%d.%m.%YT%H:%M:%S%.f%:z",
        "%d.%m.%Y %H:%M:%S%.f%:z",
    ];
    let trimmed = text.trim();
    let s =
        if trimmed.contains(',') { Cow::Owned(trimmed.replace(',', ".")) } else { trimmed.into() };
    let (naive, zoned) = match s.strip_suffix(['Z', 'z']) {
        Some(rest) => (rest, false),
        None => (&*s, true),
    };
    for (plain, with_zone) in NAIVE.iter().zip(ZONED) {
        if let Ok(t) = NaiveDateTime::parse_from_str(naive, plain) {
            return Ok(t);
        }
        if zoned && let Ok(t) = DateTime::parse_from_str(naive, with_zone) {
            return Ok(t.naive_utc());
        }
    }
    Err(format!(
        "not a date and time: `{text}` (expected e.g. 2026-12-24 09:26:02.123, \
         2026-12-24T09:26:02Z or 24.12.2026 09:26:02,5)"
    ))
}

/// The delimiters a hint may suggest, besides the map's own.
const OTHER_DELIMITERS: [u8; 4] = [b';', b'\t', b'|', b','];

/// A delimiter as the map's TOML writes it.
fn shown(d: u8) -> String {
    if d == b'\t' { "\\t".to_owned() } else { char::from(d).to_string() }
}

/// The hint for a number that a decimal comma would make one (`0,5` under `decimal = "."`).
fn decimal_comma_hint(text: &str, message: &str) -> &'static str {
    let comma = text.contains(',') && !text.contains('.');
    if comma && message.starts_with("not a") && parse_finite(&text.replace(',', ".")).is_ok() {
        " (a decimal comma? set `decimal = \",\"` in the column map)"
    } else {
        ""
    }
}

/// The map key of channel `k` (0: time).
fn channel_key(k: usize) -> &'static str {
    if k == 0 { "time" } else { key(Sensor::ALL[k - 1]) }
}

/// The name of the `i`-th column of the header (the first row of `body`), for errors.
fn header_names(body: &[u8], delimiter: u8, i: usize) -> Option<String> {
    let mut rows = csv_reader(body, delimiter);
    let mut record = csv::StringRecord::new();
    match rows.read_record(&mut record) {
        Ok(true) => record.get(i).map(str::to_owned),
        _ => None,
    }
}

/// Converts rows into a recording, checking times per sensor.
struct Builder<'m> {
    map: &'m ColumnMap,
    recording: Recording,
    /// Per sensor, the last time and its row.
    last: [Option<(f64, u64)>; 4],
    /// `line` or `row`, for the messages.
    row_word: &'static str,
    /// The encoder's unwrapping (with `encoder_wrap`).
    unwrap: Unwrap,
    /// The first row's date and time (with `units.time = "datetime"`).
    origin: Option<NaiveDateTime>,
    /// The most decimals of an encoder angle written as a plain decimal (`12.345`), and
    /// whether every angle so far was one (not `1.2e3`; a number from an array counts as the
    /// decimals it was written with, [`float_decimals`]).
    angle_decimals: (u32, bool),
    /// The encoder angles read as single-precision numbers, while every cell so far is one.
    angle_single: Option<Single>,
}

/// An encoder angle column read as single-precision (`f32`) numbers: a logger's `float` or
/// numpy's `float32`, whose grid is one unit in the last of its 24 bits, 2^-23 of the number's
/// binade (0.0039 deg at 36 000 deg).
#[derive(Clone, Debug, Default)]
struct Single {
    /// The counts of each cell's float32, with their own unwrapping: a float32's shortest text
    /// is off its number by up to half its last bit, and the log holds the number.
    counts: Vec<i64>,
    unwrap: Unwrap,
    /// The largest magnitude.
    largest: f32,
}

impl Single {
    /// The grid of the largest number, one unit in its last place (in the column's unit).
    fn grid(&self) -> Option<f64> {
        let m = self.largest;
        m.is_normal().then(|| {
            let binade = f64::from(f32::from_bits(m.to_bits() & 0x7f80_0000));
            binade * f64::from(f32::EPSILON)
        })
    }
}

/// A cell's number as the `f32` it writes: an `f32` exactly (an array's `float32`), or in its
/// shortest form (what a `float`'s printing gives: `36000.004`), or to the decimals it is
/// written with (`%.6f` of a `float`); an array's number as its text would be. `None` for any
/// other.
fn single_precision(cell: &Cell<'_>) -> Option<f32> {
    let single = |x: f64, decimals: Option<u32>| {
        let y = x as f32;
        let shortest = || y.to_string().parse::<f64>().is_ok_and(|z| z == x);
        let to_decimals = || {
            decimals.is_some_and(|d| {
                let half = 0.5 * 10f64.powi(-(d as i32));
                // (a tie, `5313.5078125` to `5313.507812`, is half off, to the text's rounding
                // to f64)
                (x - f64::from(y)).abs() <= half * (1.0 + 1e-9) + 4.0 * f64::EPSILON * x.abs()
            })
        };
        (y.is_finite() && (f64::from(y) == x || shortest() || to_decimals())).then_some(y)
    };
    match *cell {
        Cell::Float(x) => single(x, float_decimals(x)),
        Cell::Int(i) => single(i as f64, Some(0)).filter(|&y| y as i64 == i),
        Cell::Text(text) => parse_finite(text).ok().and_then(|x| single(x, plain_decimals(text))),
        Cell::Empty | Cell::DateTime(_) => None,
    }
}

/// `(most, plain)` after one more cell of a column: its decimals where it is a plain decimal's
/// text, and `plain` false for any other cell.
fn more_decimals((most, plain): (u32, bool), cell: &Cell<'_>) -> (u32, bool) {
    let decimals = match cell {
        Cell::Text(text) => plain_decimals(text),
        Cell::Float(x) => float_decimals(*x),
        Cell::Int(_) => Some(0),
        Cell::Empty | Cell::DateTime(_) => None,
    };
    match decimals {
        Some(d) => (most.max(d), plain),
        None => (most, false),
    }
}

/// The decimals a number from an array was written with: the fewest `d <= 9` for which
/// `x 10^d` is whole (to 1e-6 of a unit and the product's rounding), so that an array of the
/// numbers of a text log says what the text does; `None` beyond (a float computed, not
/// written), or where `x 10^d` is too large for its rounding to tell.
pub(crate) fn float_decimals(x: f64) -> Option<u32> {
    (0..=9).find_map(|d| {
        let k = x * 10f64.powi(d as i32);
        // the product's own rounding, a few ulps of k; past 1e-4 of a unit it cannot tell
        let slack = 4.0 * f64::EPSILON * k.abs();
        if !(k.is_finite() && slack < 1e-4) {
            return Some(None);
        }
        ((k - k.round()).abs() <= 1e-6 + slack).then_some(Some(d))
    })?
}

/// The fractional digits of a plain decimal's text (`12.345`: 3, `12`: 0), or `None` for any
/// other form (an exponent, `inf`).
fn plain_decimals(text: &str) -> Option<u32> {
    let t = text.trim().trim_start_matches(['+', '-']);
    let (whole, frac) = t.split_once('.').unwrap_or((t, ""));
    let digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if (whole.is_empty() && frac.is_empty()) || !digits(whole) || !digits(frac) {
        return None;
    }
    u32::try_from(frac.len()).ok()
}

/// The metadata key of an encoder angle's log grid, in counts, where it is coarser than a
/// count (see [`crate::pipeline::log_grid_warning`]).
pub const LOG_GRID_KEY: &str = "encoder_log_grid_counts";

/// The metadata key of the decimals the encoder angle was logged with, beside
/// [`LOG_GRID_KEY`].
pub const LOG_DECIMALS_KEY: &str = "encoder_log_decimals";

/// The metadata key of an encoder angle logged in single precision (`f32`) on a grid coarser
/// than a count, beside [`LOG_GRID_KEY`]: one unit in the last place of its largest number, in
/// the column's unit (`3.90625e-3`, deg, at 36 000 deg).
pub const LOG_SINGLE_KEY: &str = "encoder_log_single_precision_grid";

/// The angle cells below which a column is not judged single precision. A float64's number
/// with more decimals than a float32's grid (`10^-d` finer than `2^k`) reads as one by chance,
/// a cell with a probability of about `10^-d / 2^k`, under 0.52: for 16 cells, under 3e-5.
const SINGLE_CELLS: usize = 16;

/// The metadata key of the log's own steps a revolution (its decimals' grid), beside
/// [`LOG_GRID_KEY`], where that is a whole number: an angle in deg or rev (see
/// [`crate::pipeline::on_log_grid`]).
pub const LOG_STEPS_KEY: &str = "encoder_log_steps_per_revolution";

impl<'m> Builder<'m> {
    fn new(map: &'m ColumnMap, row_word: &'static str) -> Self {
        let unwrap = Unwrap::default();
        Self {
            map,
            recording: map.template.clone(),
            last: [None; 4],
            row_word,
            unwrap,
            origin: None,
            angle_decimals: (0, true),
            angle_single: Some(Single::default()),
        }
    }

    /// Adds one row; an error is the channel at fault (0: time, 1-4: the sensors) and why.
    fn row(
        &mut self,
        at: u64,
        time: Cell<'_>,
        cells: [Cell<'_>; 4],
    ) -> Result<(), (usize, String)> {
        if time.is_empty() {
            return match cells.iter().position(|c| !c.is_empty()) {
                None => Ok(()),
                Some(k) => {
                    Err((0, format!("empty, but the row has a {} sample", key(Sensor::ALL[k]))))
                }
            };
        }
        let t = if self.map.time.scale == Scale::DateTime {
            self.since_origin(time).map_err(|m| (0, m))?
        } else {
            self.map.time.scale.apply(time.number().map_err(|m| (0, m))?)
        };
        if !t.is_finite() {
            return Err((0, format!("{t} s is not a finite time")));
        }
        let cpr = self.map.template.counts_per_revolution as f64;
        for sensor in Sensor::ALL {
            let i = sensor.index();
            let (cell, Some(channel)) = (cells[i], &self.map.sensors[i]) else { continue };
            if cell.is_empty() {
                continue;
            }
            if let Some((previous, previous_at)) = self.last[i]
                && t < previous
            {
                return Err((
                    0,
                    format!(
                        "time goes back for {}: {t} s after {previous} s ({} {previous_at})",
                        key(sensor),
                        self.row_word
                    ),
                ));
            }
            self.last[i] = Some((t, at));
            let r = &mut self.recording;
            if sensor == Sensor::Encoder {
                let wrap = self.map.encoder_wrap;
                let u = &mut self.unwrap;
                let count = if channel.counts {
                    cell.count().and_then(|c| match wrap {
                        Some(Wrap::Counts(m)) => u.counts(c, m),
                        _ => Ok(c),
                    })
                } else {
                    self.angle_decimals = more_decimals(self.angle_decimals, &cell);
                    let to_count = |u: &mut Unwrap, x: f64| {
                        let x = match wrap {
                            Some(Wrap::Angle(m)) => u.angle(x, m),
                            _ => x,
                        };
                        let c = (channel.scale.apply(x) * cpr).round();
                        if c.abs() < 9.2e18 {
                            Ok(c as i64)
                        } else {
                            Err(format!("the angle {x} is {c:e} counts, beyond the range of i64"))
                        }
                    };
                    // the counts of the float32 each cell writes, while every cell is one
                    // (once one is not, the column is not, and nothing more is tested)
                    self.angle_single = self.angle_single.take().and_then(|mut s| {
                        let y = single_precision(&cell)?;
                        s.counts.push(to_count(&mut s.unwrap, f64::from(y)).ok()?);
                        s.largest = s.largest.max(y.abs());
                        Some(s)
                    });
                    cell.number().and_then(|x| to_count(u, x))
                };
                r.encoder.push(t, count.map_err(|m| (i + 1, m))?);
            } else {
                let v = channel.scale.apply(cell.number().map_err(|m| (i + 1, m))?);
                if !v.is_finite() {
                    return Err((i + 1, format!("{v} after the unit conversion")));
                }
                match sensor {
                    Sensor::Gyro => r.gyro.push(t, v),
                    Sensor::Centripetal => r.centripetal.push(t, v),
                    Sensor::Tangential | Sensor::Encoder => r.tangential.push(t, v),
                }
            }
        }
        Ok(())
    }

    /// Seconds from the first row's date and time to this one's (exact to the nanosecond
    /// before the one rounding to `f64`); the first is kept in the metadata as `time_origin`.
    fn since_origin(&mut self, time: Cell<'_>) -> Result<f64, String> {
        let at = match time {
            Cell::Text(text) => parse_datetime(text)?,
            Cell::DateTime(ns) => DateTime::from_timestamp_nanos(ns).naive_utc(),
            _ => {
                return Err("units.time = \"datetime\" reads dates and times: text, or numpy's \
                            datetime64 (from numbers, give seconds)"
                    .to_owned());
            }
        };
        let origin = *self.origin.get_or_insert_with(|| {
            let shown = at.format("%Y-%m-%dT%H:%M:%S%.f").to_string();
            self.recording.metadata.insert("time_origin".to_owned(), shown);
            at
        });
        let ns = (at - origin)
            .num_nanoseconds()
            .ok_or_else(|| format!("{at} is too far from the first row's time, {origin}"))?;
        Ok(ns as f64 / 1e9)
    }

    fn finish(mut self) -> Recording {
        // an angle logged to fewer decimals than a count, or in single precision coarser than
        // a count: its grid, for the warning and the estimate on the log's own steps
        let angle = self.map.sensors[Sensor::Encoder.index()].as_ref().filter(|c| !c.counts);
        let Some(channel) = angle.filter(|_| !self.recording.encoder.is_empty()) else {
            return self.recording;
        };
        let cpr = self.recording.counts_per_revolution as f64;
        // each grid in the column's unit, with its size in counts
        let in_counts = |step: f64| (step, channel.scale.apply(step) * cpr);
        let (decimals, plain) = self.angle_decimals;
        let decimal = plain.then(|| in_counts(10f64.powi(-(decimals as i32))));
        let single = self
            .angle_single
            .as_ref()
            .filter(|s| s.counts.len() >= SINGLE_CELLS)
            .and_then(Single::grid)
            .map(in_counts);
        // the coarser grid is the one the numbers are on (a float written to fewer decimals
        // than it has is on the decimals' grid; written in its shortest form, on its own)
        let (step, grid, is_single) = match (decimal, single) {
            (Some(d), Some(s)) if s.1 > d.1 => (s.0, s.1, true),
            (Some(d), _) => (d.0, d.1, false),
            (None, Some(s)) => (s.0, s.1, true),
            (None, None) => return self.recording,
        };
        // (a grid of exactly one count, to rounding, is the counts themselves)
        if grid > 1.0 + 1e-9 {
            // a float32 log: the counts of its numbers (its shortest text's, off by up to half
            // a last bit, are not the log's; an array's are the same)
            if let Some(single) = self.angle_single.take().filter(|_| is_single) {
                // (one count a pushed angle: a cell that is not a float32 ends the column's)
                let enc = &self.recording.encoder;
                debug_assert_eq!(single.counts.len(), enc.len());
                let mut snapped = crate::recording::Samples::with_capacity(enc.len());
                for ((t, _), c) in enc.iter().zip(single.counts) {
                    snapped.push(t, c);
                }
                self.recording.encoder = snapped;
            }
            let m = &mut self.recording.metadata;
            m.insert(LOG_GRID_KEY.to_owned(), format!("{grid:.6}"));
            if is_single {
                m.insert(LOG_SINGLE_KEY.to_owned(), format!("{step:e}"));
            } else {
                m.insert(LOG_DECIMALS_KEY.to_owned(), decimals.to_string());
            }
            // the log's own steps a revolution, where whole (deg: 360 x 10^d or 360 / 2^-k,
            // rev: 10^d or 2^k; not rad): the encoder can then be estimated on them
            let steps = channel.scale.apply(step).recip();
            let whole = steps.round();
            // (to the rounding of `steps`, 1e-16 of it: a relative 1e-9 took 2 pi 10^8 rad for
            // whole)
            if (steps - whole).abs() <= 1e-9 + 1e-12 * whole && whole >= 1.0 && whole < cpr {
                m.insert(LOG_STEPS_KEY.to_owned(), format!("{}", whole as u64));
            }
        }
        self.recording
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: &str = "counts_per_revolution = 3600\nradius_m = 0.25\n[columns]\ntime = \"t\"\n";

    /// A map of `MAP` plus `extra` (TOML lines), or its error as text.
    fn map(extra: &str) -> Result<ColumnMap, String> {
        ColumnMap::from_toml_str(&format!("{MAP}{extra}"), "map.toml").map_err(|e| e.to_string())
    }

    fn read(map: &ColumnMap, csv: &str) -> Result<Recording, String> {
        map.from_csv_reader(csv.as_bytes(), "log.csv").map_err(|e| e.to_string())
    }

    /// A single-precision angle (arrays of `f32`s, and their shortest text) is marked with one
    /// unit in the last place of its largest number, in counts, wherever that is coarser than a
    /// count: over units (deg, rev, rad), resolutions (3 600 to 2^31 counts a revolution),
    /// binades from 2^-10 to 2^30 of the unit, signs and the position in the binade; with its
    /// steps a revolution where they are whole (deg, rev), and a float64's values are not
    /// marked. (Where the last bit is one unit, the numbers are whole, and the decimals' grid
    /// is the same one.)
    #[test]
    fn a_single_precision_angle_is_marked_with_its_last_bit() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(20261224);
        let units = [("deg", 1.0 / 360.0), ("rev", 1.0), ("rad", 1.0 / core::f64::consts::TAU)];
        for &(unit, rev_per_unit) in &units {
            for cpr in [3_600_u64, 1 << 20, 5_000_000, 1 << 31] {
                let text = format!(
                    "counts_per_revolution = {cpr}\nradius_m = 0.25\n[columns]\ntime = \"t\"\n\
                     encoder = \"e\"\n[units]\nencoder = \"{unit}\"\n"
                );
                let m = ColumnMap::from_toml_str(&text, "map.toml").unwrap();
                for e in -10..=30 {
                    let binade = 2f64.powi(e);
                    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                    // 1 000 consecutive f32s from somewhere in the binade: a dense log, whose text
                    // needs all the digits its last bit does (where a decimal is just coarser
                    // than the last bit, 10^-3 against 2^-10, a float's shortest text needs the
                    // next decimal once in 42: 1 000 of them all without it, 3e-11)
                    let ulp = binade * f64::from(f32::EPSILON);
                    let first = binade * (1.0 + rng.random::<f64>() * 0.9);
                    let x: Vec<f32> =
                        (0..1000).map(|k| (sign * (first + f64::from(k) * ulp)) as f32).collect();
                    let top = x.iter().map(|v| v.abs()).fold(0.0, f32::max);
                    let ulp = 2f64.powi(f64::from(top).log2().floor() as i32 - 23);
                    let counts = ulp * rev_per_unit * cpr as f64;
                    // past i64's counts the reader refuses the angle: not this test's case
                    if f64::from(top) * rev_per_unit * cpr as f64 > 9e18 {
                        continue;
                    }
                    let t: Vec<f64> = (0..1000).map(f64::from).collect();
                    let exact: Vec<f64> = x.iter().map(|&v| f64::from(v)).collect();
                    let csv: String = std::iter::once("t,e\n".to_owned())
                        .chain(x.iter().enumerate().map(|(k, v)| format!("{k},{v}\n")))
                        .collect();
                    let from_text = read(&m, &csv).unwrap();
                    let from_array = m.from_columns(
                        &[("t", Column::Floats(&t)), ("e", Column::Floats(&exact))],
                        "d",
                    );
                    let from_array = from_array.unwrap();
                    let what = format!("{unit}, {cpr}, 2^{e}: {counts} counts");
                    for rec in [&from_text, &from_array] {
                        let md = &rec.metadata;
                        if ulp == 1.0 {
                            // whole numbers of the unit, the decimals' grid: theirs to mark
                            assert!(counts <= 1.0 + 1e-9 || md[LOG_DECIMALS_KEY] == "0", "{what}");
                            continue;
                        }
                        if counts > 1.0 + 1e-9 {
                            assert_eq!(md[LOG_SINGLE_KEY].parse::<f64>().unwrap(), ulp, "{what}");
                            // whole steps a revolution in deg (ulp <= 8) and rev (ulp <= 1);
                            // never in rad
                            let steps = 1.0 / (ulp * rev_per_unit);
                            let whole = unit != "rad"
                                && steps.fract() == 0.0
                                && steps >= 1.0
                                && steps < cpr as f64;
                            let want = whole.then(|| format!("{}", steps as u64));
                            assert_eq!(md.get(LOG_STEPS_KEY), want.as_ref(), "{what}");
                            let g: f64 = md[LOG_GRID_KEY].parse().unwrap();
                            assert!((g - counts).abs() <= 5e-7 + 1e-9 * counts, "{what}: {g}");
                        } else {
                            assert!(!md.contains_key(LOG_SINGLE_KEY), "{what}: {md:?}");
                        }
                    }
                    // the same angles in float64, off the f32 grid: not single precision
                    let off: Vec<f64> = exact.iter().map(|v| v + 0.37 * ulp).collect();
                    let rec = m.from_columns(
                        &[("t", Column::Floats(&t)), ("e", Column::Floats(&off))],
                        "d",
                    );
                    assert!(!rec.unwrap().metadata.contains_key(LOG_SINGLE_KEY), "{what}");
                }
            }
        }
        // a radian's decimals are no whole steps, however many (2 pi 10^8 at 8 decimals, which
        // a relative tolerance of 1e-9 once took for whole)
        let text = "counts_per_revolution = 2147483648\nradius_m = 0.25\n[columns]\ntime = \"t\"\n\
                    encoder = \"e\"\n[units]\nencoder = \"rad\"\n";
        let m = ColumnMap::from_toml_str(text, "map.toml").unwrap();
        let rec = read(&m, "t,e\n0,1.23456789\n1,1.23456792\n2,1.23456801\n").unwrap();
        assert_eq!(rec.metadata[LOG_DECIMALS_KEY], "8");
        assert!(!rec.metadata.contains_key(LOG_STEPS_KEY), "{:?}", rec.metadata);
    }

    /// An encoder angle logged to fewer decimals than a count (3600 counts per revolution:
    /// 0.1 deg a count) is marked with its grid and decimals, whatever the decimal mark or
    /// the unit; one to a count or finer, counts, and angles not all plain decimals are not.
    #[test]
    fn an_angle_coarser_than_a_count_is_marked_with_its_grid() {
        let grid = |unit: &str, cells: &[&str], extra: &str| {
            let text = format!("{extra}{MAP}encoder = \"e\"\n[units]\nencoder = \"{unit}\"\n");
            let m = ColumnMap::from_toml_str(&text, "map.toml").unwrap();
            let sep = if extra.contains("decimal") { ";" } else { "," };
            let mut rows = String::new();
            for (i, c) in cells.iter().enumerate() {
                rows.extend([i.to_string().as_str(), sep, c, "\n"]);
            }
            let rec = read(&m, &format!("t{sep}e\n{rows}")).unwrap();
            let g = rec.metadata.get(LOG_GRID_KEY).map(|g| g.parse::<f64>().unwrap());
            let d = rec.metadata.get(LOG_DECIMALS_KEY).map(|d| d.parse::<u32>().unwrap());
            assert_eq!(g.is_some(), d.is_some());
            g.zip(d)
        };
        let near = |got: Option<(f64, u32)>, want: (f64, u32)| {
            let (g, d) = got.unwrap();
            assert!((g / want.0 - 1.0).abs() < 1e-6 && d == want.1, "{g} {d} vs {want:?}");
        };
        // whole degrees: 10 counts; trailing zeros dropped by the logger do not hide digits
        near(grid("deg", &["36", "37", "38"], ""), (10.0, 0));
        assert_eq!(grid("deg", &["36", "36.1", "36.2"], ""), None);
        assert_eq!(grid("deg", &["36.15", "36.2", "36"], ""), None);
        near(grid("rad", &["0.6", "0.7"], ""), (0.1 / std::f64::consts::TAU * 3600.0, 1));
        assert_eq!(grid("rad", &["0.6283", "0.6284"], ""), None);
        near(grid("rev", &["0.10", "0.11"], ""), (36.0, 2));
        // the log's steps a revolution where whole: deg and rev, not rad
        let steps = |unit: &str, cells: &[&str]| {
            let text = format!("{MAP}encoder = \"e\"\n[units]\nencoder = \"{unit}\"\n");
            let m = ColumnMap::from_toml_str(&text, "map.toml").unwrap();
            let rows: Vec<String> =
                cells.iter().enumerate().map(|(i, c)| format!("{i},{c}")).collect();
            let rec = read(&m, &format!("t,e\n{}\n", rows.join("\n"))).unwrap();
            rec.metadata.get(LOG_STEPS_KEY).cloned()
        };
        assert_eq!(steps("deg", &["36", "37"]).as_deref(), Some("360"));
        assert_eq!(steps("rev", &["0.10", "0.11"]).as_deref(), Some("100"));
        assert_eq!(steps("rad", &["0.6", "0.7"]), None);
        near(grid("deg", &["+36", "-37"], ""), (10.0, 0));
        near(grid("deg", &["36", "37"], "decimal = \",\"\ndelimiter = \";\"\n"), (10.0, 0));
        assert_eq!(grid("deg", &["36,15", "37"], "decimal = \",\"\ndelimiter = \";\"\n"), None);
        // an exponent anywhere: the digits say nothing
        assert_eq!(grid("deg", &["36", "3.7e1"], ""), None);
        // the numbers of an array say what their text does: written to 0 decimals, or computed
        let m = map("encoder = \"e\"\n[units]\nencoder = \"deg\"\n").unwrap();
        let from = |e: Vec<f64>| {
            let t: Vec<f64> = (0..e.len()).map(|i| i as f64).collect();
            let table = [("t", Column::Floats(&t)), ("e", Column::Floats(&e))];
            m.from_columns(&table, "data").unwrap().metadata.get(LOG_GRID_KEY).cloned()
        };
        assert_eq!(from(vec![36.0, 37.0, 38.0]).as_deref(), Some("10.000000"));
        assert_eq!(from(vec![36.0, 36.1, 36.2]), None);
        assert_eq!(from(vec![36.0, 37.0, 36.0 + 1.0 / 3.0]), None);
        // counts are counts
        let m = map("encoder = \"e\"\n").unwrap();
        assert!(!read(&m, "t,e\n0,36\n1,37\n").unwrap().metadata.contains_key(LOG_GRID_KEY));
    }

    /// The one value a column-map-and-log pair gives for `sensor` (and its time).
    fn one(extra: &str, csv: &str, sensor: Sensor) -> (f64, f64) {
        let rec = read(&map(extra).unwrap(), csv).unwrap();
        let (times, value) = match sensor {
            Sensor::Encoder => (rec.encoder.times().to_vec(), rec.encoder.values()[0] as f64),
            Sensor::Gyro => (rec.gyro.times().to_vec(), rec.gyro.values()[0]),
            Sensor::Centripetal => (rec.centripetal.times().to_vec(), rec.centripetal.values()[0]),
            Sensor::Tangential => (rec.tangential.times().to_vec(), rec.tangential.values()[0]),
        };
        assert_eq!(times.len(), 1);
        (times[0], value)
    }

    #[test]
    fn time_units_convert_to_seconds() {
        for (unit, step, cell, want) in [
            ("s", "", "1.5", 1.5),
            ("ms", "", "1500", 1.5),
            ("ms", "", "3", 0.003),
            ("us", "", "1500000", 1.5),
            ("tick", "time = 0.002", "750", 1.5),
            ("tick", "time = \"2 ms\"", "750", 1.5),
            ("tick", "time = \"500 us\"", "3000", 1.5),
        ] {
            let extra = format!("gyro = \"g\"\n[units]\ntime = \"{unit}\"\n[steps]\n{step}\n");
            let (t, _) = one(&extra, &format!("t,g\n{cell},1.0\n"), Sensor::Gyro);
            assert_eq!(t, want, "{unit} {step}");
        }
        // milliseconds divide: the bits of k / 1000, as the simulator's times are
        let (t, _) = one("gyro = \"g\"\n[units]\ntime = \"ms\"\n", "t,g\n7,1\n", Sensor::Gyro);
        assert_eq!(t.to_bits(), (7.0f64 / 1000.0).to_bits());
    }

    #[test]
    fn sensor_units_convert_to_si_and_counts() {
        use core::f64::consts::PI;
        let g0 = STANDARD_GRAVITY;
        let cases: [(&str, &str, &str, &str, Sensor, f64); 17] = [
            ("encoder", "counts", "", "-12", Sensor::Encoder, -12.0),
            ("encoder", "counts", "", "2150405346.0", Sensor::Encoder, 2150405346.0),
            ("encoder", "deg", "", "36.0", Sensor::Encoder, 360.0),
            ("encoder", "deg", "", "0.14", Sensor::Encoder, 1.0), // rounded to the count
            ("encoder", "rad", "", "6.283185307179586", Sensor::Encoder, 3600.0),
            ("encoder", "rev", "", "-2.5", Sensor::Encoder, -9000.0),
            ("gyro", "rad/s", "", "0.5", Sensor::Gyro, 0.5),
            ("gyro", "deg/s", "", "180", Sensor::Gyro, PI),
            ("gyro", "deg/h", "", "648000", Sensor::Gyro, PI),
            ("gyro", "code", "gyro = 1.2e-4", "-3", Sensor::Gyro, -3.0 * 1.2e-4),
            (
                "gyro",
                "code",
                "gyro = \"0.01 deg/s\"",
                "100",
                Sensor::Gyro,
                100.0 * (0.01 * PI / 180.0),
            ),
            ("centripetal", "m/s^2", "", "2.5", Sensor::Centripetal, 2.5),
            ("centripetal", "g", "", "2", Sensor::Centripetal, 2.0 * g0),
            ("tangential", "mg", "", "500", Sensor::Tangential, 500.0 * (g0 / 1e3)),
            ("tangential", "code", "tangential = 1e-4", "7", Sensor::Tangential, 7e-4),
            (
                "tangential",
                "code",
                "tangential = \"0.01 mg\"",
                "3",
                Sensor::Tangential,
                3.0 * (0.01 * (g0 / 1e3)),
            ),
            ("acc_tangential", "m/s2", "", "1", Sensor::Tangential, 1.0),
        ];
        for (key, unit, step, cell, sensor, want) in cases {
            let extra = format!("{key} = \"x\"\n[units]\n{key} = \"{unit}\"\n[steps]\n{step}\n");
            let (t, v) = one(&extra, &format!("t,x\n0.25,{cell}\n"), sensor);
            assert_eq!((t, v), (0.25, want), "{key} {unit} {step} {cell}");
        }
        // a local g
        let text = "counts_per_revolution = 10\nradius_m = 1\ngravity_m_s2 = 9.81\n[columns]\n\
                    time = \"t\"\ncentripetal = \"a\"\n[units]\ncentripetal = \"g\"\n";
        let m = ColumnMap::from_toml_str(text, "m.toml").unwrap();
        assert_eq!(read(&m, "t,a\n0,2\n").unwrap().centripetal.values(), [2.0 * 9.81]);
    }

    #[test]
    fn empty_cells_are_missing_samples_and_other_columns_are_ignored() {
        let m = map("encoder = \"e\"\ngyro = \"g\"\ncentripetal = \"c\"\n").unwrap();
        let csv = "# a logger's preamble\n\nt, e ,g,c,temp\n0.0,10,0.1,1.0,20\n0.001,11,0.2,,20\n\n\
                   # a comment between rows\n0.002,,0.3,1.1,21\n,,,,22\n0.003,12,,,\n";
        let rec = read(&m, csv).unwrap();
        assert_eq!(rec.encoder.times(), [0.0, 0.001, 0.003]);
        assert_eq!(rec.encoder.values(), [10, 11, 12]);
        assert_eq!(rec.gyro.times(), [0.0, 0.001, 0.002]);
        assert_eq!(rec.centripetal.values(), [1.0, 1.1]);
        assert!(rec.tangential.is_empty());
        assert_eq!((rec.counts_per_revolution, rec.radius), (3600, 0.25));
        // a byte-order mark (spreadsheet exports) and CRLF line ends
        let rec = read(&m, "\u{feff}t,e,g,c\r\n0,1,2,3\r\n").unwrap();
        assert_eq!((rec.encoder.values(), rec.centripetal.values()), (&[1][..], &[3.0][..]));
        // tab-separated, metadata and profile from the map
        let text = "counts_per_revolution = 10\nradius_m = 1\nprofile = \"bench 2\"\n\
                    delimiter = \"\\t\"\n[columns]\ntime = \"t\"\ngyro = \"g\"\n\
                    [metadata]\noperator = \"A. N. Other\"\n";
        let m = ColumnMap::from_toml_str(text, "m.toml").unwrap();
        let rec = read(&m, "t\tg\n1\t2\n").unwrap();
        assert_eq!((rec.gyro.times(), rec.gyro.values()), (&[1.0][..], &[2.0][..]));
        assert_eq!(rec.profile, "bench 2");
        assert_eq!(rec.metadata["operator"], "A. N. Other");
    }

    /// A log gives the same recording, bit for bit, whatever its dialect: every delimiter with
    /// each decimal mark it allows, a preamble of 0-3 free lines before a fixed header line
    /// (blank, `#`, a line with the delimiter, a line that is not UTF-8), a row of units after
    /// the header, LF or CRLF line ends, with or without a byte-order mark.
    #[test]
    fn every_dialect_of_a_log_reads_as_the_plain_one() {
        let cols = "encoder = \"e\"\ngyro = \"g\"\ncentripetal = \"c\"\n[units]\ntime = \"ms\"\n\
                    encoder = \"deg\"\ngyro = \"deg/h\"\ncentripetal = \"mg\"\n";
        // rows: time ms, encoder deg, gyro deg/h, centripetal mg (empty: no sample)
        let rows: Vec<[String; 4]> = (0..40)
            .map(|i| {
                let x = f64::from(i);
                let c = if i % 3 == 0 { String::new() } else { format!("{:e}", -1.5e-3 * x) };
                [
                    format!("{}", 0.5 * x),
                    format!("{}", 12.345_678 + 1e-4 * x),
                    format!("{}", 3.25 * x - 7.0),
                    c,
                ]
            })
            .collect();
        let write =
            |d: char, decimal: char, preamble: &[&[u8]], units: bool, crlf: bool, bom: bool| {
                let end: &[u8] = if crlf { b"\r\n" } else { b"\n" };
                let mut out: Vec<u8> = Vec::new();
                if bom {
                    out.extend_from_slice("\u{feff}".as_bytes());
                }
                for line in preamble {
                    out.extend_from_slice(line);
                    out.extend_from_slice(end);
                }
                let line = |cells: &[&str]| cells.join(&d.to_string());
                out.extend_from_slice(line(&["t", "e", "g", "c", "temp"]).as_bytes());
                out.extend_from_slice(end);
                if units {
                    out.extend_from_slice(line(&["ms", "deg", "deg/h", "mg", "C"]).as_bytes());
                    out.extend_from_slice(end);
                }
                for r in &rows {
                    let cells: Vec<String> =
                        r.iter().map(|c| c.replace('.', &decimal.to_string())).collect();
                    let mut cells: Vec<&str> = cells.iter().map(String::as_str).collect();
                    cells.push("21.5");
                    let text = line(&cells);
                    let text = if decimal == ',' { text.replace("21.5", "21,5") } else { text };
                    out.extend_from_slice(text.as_bytes());
                    out.extend_from_slice(end);
                }
                out
            };
        let plain = read(
            &map(cols).unwrap(),
            &String::from_utf8(write(',', '.', &[], false, false, false)).unwrap(),
        )
        .unwrap();
        assert_eq!((plain.encoder.len(), plain.gyro.len(), plain.centripetal.len()), (40, 40, 26));
        let preambles: [&[&[u8]]; 4] = [
            &[],
            &[b"DAQ export 2.1"],
            &[b"stand T-45; operator: A, B", b""],
            &[b"# comment", b"\xff\xfe not UTF-8", b"gain|3"],
        ];
        let mut cases = 0;
        for d in [',', ';', '\t', '|'] {
            for decimal in ['.', ','] {
                if d == ',' && decimal == ',' {
                    continue;
                }
                for (p, preamble) in preambles.iter().enumerate() {
                    for units in [false, true] {
                        for crlf in [false, true] {
                            for bom in [false, true] {
                                let mut keys = format!("delimiter = {:?}\n", d.to_string());
                                if decimal == ',' {
                                    keys += "decimal = \",\"\n";
                                }
                                if p > 0 {
                                    keys.extend([
                                        "header_line = ",
                                        &(preamble.len() + 1).to_string(),
                                        "\n",
                                    ]);
                                }
                                if units {
                                    keys += "skip_after_header = 1\n";
                                }
                                let m = ColumnMap::from_toml_str(
                                    &format!("{keys}{MAP}{cols}"),
                                    "m.toml",
                                )
                                .unwrap();
                                let log = write(d, decimal, preamble, units, crlf, bom);
                                let rec = m.from_csv_reader(log.as_slice(), "log.csv").unwrap_or_else(|e| {
                                    panic!("{d:?} {decimal:?} preamble {p} units {units} crlf {crlf} bom {bom}: {e}")
                                });
                                assert!(
                                    rec.same_bits(&plain),
                                    "{d:?} {decimal:?} {p} {units} {crlf} {bom}"
                                );
                                cases += 1;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(cases, 7 * 4 * 8);
    }

    /// An encoder logged as it rolls over (`encoder_wrap`) reads as the same path logged
    /// cumulatively: counters of 2^12, a single turn's counts and 2^32 counts, angles in deg,
    /// rad and rev over one turn, each over many turns both ways (a seeded walk whose steps
    /// reach 0.49 of the roll-over, or 3 turns), from starts at a roll-over and 50 counts below
    /// one, after 1, 2 and 1001 turns.
    #[test]
    fn a_wrapped_encoder_reads_as_the_cumulative_one() {
        use rand::{RngExt, SeedableRng};
        let n_rev: i64 = 3600;
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let mut cases = 0;
        for (unit, m_logged, per_count) in [
            ("counts", 4096.0, 1.0),
            ("counts", 3600.0, 1.0),
            ("counts", 4_294_967_296.0, 1.0),
            ("deg", 360.0, 360.0 / 3600.0),
            ("rad", std::f64::consts::TAU, std::f64::consts::TAU / 3600.0),
            ("rev", 1.0, 1.0 / 3600.0),
        ] {
            // the roll-over in counts (the walk's steps are whole counts)
            let m_counts = (m_logged / per_count).round() as i64;
            for start_turns in [0_i64, 1, 1000] {
                for below in [0, 50] {
                    let c0 = (start_turns + 1) * m_counts - below;
                    let mut c = c0;
                    let mut cumulative = vec![c];
                    for _ in 0..400 {
                        let reach = (0.49 * m_counts as f64).min(3.0 * n_rev as f64) as i64;
                        c += rng.random_range(-reach..=reach);
                        cumulative.push(c);
                    }
                    let cell = |x: i64| {
                        if unit == "counts" {
                            x.to_string()
                        } else {
                            format!("{:?}", x as f64 * per_count)
                        }
                    };
                    let log = |values: &[i64]| {
                        let mut out = String::from("t,e\n");
                        for (i, &v) in values.iter().enumerate() {
                            out.extend([i.to_string(), ",".into(), cell(v), "\n".into()]);
                        }
                        out
                    };
                    let wrapped: Vec<i64> =
                        cumulative.iter().map(|&x| x.rem_euclid(m_counts)).collect();
                    // what unwrapping gives: the first logged value, then the path's steps
                    let shift = c0 - c0.rem_euclid(m_counts);
                    let want: Vec<i64> = cumulative.iter().map(|&x| x - shift).collect();
                    let units = format!("[units]\nencoder = \"{unit}\"\n");
                    let plain = map(&format!("encoder = \"e\"\n{units}")).unwrap();
                    let want = read(&plain, &log(&want)).unwrap();
                    let text =
                        format!("encoder_wrap = {m_logged:?}\n{MAP}encoder = \"e\"\n{units}");
                    let m = ColumnMap::from_toml_str(&text, "m.toml").unwrap();
                    let got = read(&m, &log(&wrapped)).unwrap();
                    assert!(got.same_bits(&want), "{unit} {m_logged} {start_turns} {below}");
                    // the log does roll over, both ways
                    let jumps: Vec<i64> = wrapped.windows(2).map(|w| w[1] - w[0]).collect();
                    assert!(jumps.iter().any(|&j| j > m_counts / 2), "{unit} {m_logged}");
                    assert!(jumps.iter().any(|&j| j < -m_counts / 2), "{unit} {m_logged}");
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 36);
        // the walk crosses the roll-over: without the key the counts jump by it
        let m = map("encoder = \"e\"\n").unwrap();
        let rec = read(&m, "t,e\n0,4094\n1,4095\n2,0\n3,1\n").unwrap();
        assert_eq!(rec.encoder.values(), [4094, 4095, 0, 1]);
        let text = format!("encoder_wrap = 4096\n{MAP}encoder = \"e\"\n");
        let m = ColumnMap::from_toml_str(&text, "m.toml").unwrap();
        let rec = read(&m, "t,e\n0,4094\n1,4095\n2,0\n3,1\n4,4095\n").unwrap();
        assert_eq!(rec.encoder.values(), [4094, 4095, 4096, 4097, 4095]);
        for (text, want) in [
            ("encoder_wrap = 0\n", "m.toml:1: encoder_wrap: must be positive and finite, got 0"),
            (
                "encoder_wrap = -360\n",
                "m.toml:1: encoder_wrap: must be positive and finite, got -360",
            ),
            (
                "encoder_wrap = 4096.5\n",
                "m.toml:1: encoder_wrap: the encoder is in counts: a whole number",
            ),
            ("encoder_wrap = \"360\"\n", "m.toml:1: encoder_wrap: invalid type: string"),
        ] {
            let e = ColumnMap::from_toml_str(&format!("{text}{MAP}encoder = \"e\"\n"), "m.toml")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(want), "{text:?}: {e}");
        }
        let e =
            ColumnMap::from_toml_str(&format!("encoder_wrap = 360\n{MAP}"), "m.toml").unwrap_err();
        assert!(e.to_string().contains("given, but the map names no encoder column"), "{e}");
    }

    /// `missing`: the texts a logger writes for no sample read as empty cells, and only those
    /// (compared as text: a sentinel `-999` is not `-999.0`).
    #[test]
    fn missing_texts_are_no_sample() {
        let text =
            format!("missing = [\"NaN\", \"-\", \"-999\"]\n{MAP}encoder = \"e\"\ngyro = \"g\"\n");
        let m = ColumnMap::from_toml_str(&text, "m.toml").unwrap();
        let rec =
            read(&m, "t,e,g\n0,1,0.5\n1,NaN,0.25\n2,3, - \n3,-,NaN\n4,-999,-999.0\n").unwrap();
        assert_eq!((rec.encoder.times(), rec.encoder.values()), (&[0.0, 2.0][..], &[1, 3][..]));
        assert_eq!(rec.gyro.times(), [0.0, 1.0, 4.0]);
        assert_eq!(rec.gyro.values(), [0.5, 0.25, -999.0]);
        // compared as written, before a decimal comma is read: `n.a.` under `decimal = ","`
        let text = format!(
            "delimiter = \";\"\ndecimal = \",\"\nmissing = [\"n.a.\"]\n{MAP}gyro = \"g\"\n"
        );
        let dm = ColumnMap::from_toml_str(&text, "m.toml").unwrap();
        let rec = read(&dm, "t;g\n0;0,5\n1;n.a.\n2;1,5\n").unwrap();
        assert_eq!(rec.gyro.values(), [0.5, 1.5]);
        // another spelling is not missing; a time that is missing with samples is an error
        let e = read(&m, "t,e,g\n0,1,nan\n").unwrap_err();
        assert!(e.starts_with("log.csv:2: g: must be finite, got NaN"), "{e}");
        let e = read(&m, "t,e,g\nNaN,1,2\n").unwrap_err();
        assert!(e.starts_with("log.csv:2: t: empty, but the row has a encoder sample"), "{e}");
        // without the key: the error says what to set
        let m = map("gyro = \"g\"\n").unwrap();
        let e = read(&m, "t,g\n0,1\n1,NaN\n").unwrap_err();
        assert_eq!(
            e,
            "log.csv:3: g: must be finite, got NaN (no sample in this row? set `missing = \
             [\"NaN\"]` in the column map)"
        );
        let e = read(&m, "t,g\n0,1\n1,inf\n").unwrap_err();
        assert_eq!(e, "log.csv:3: g: must be finite, got inf");
        for (keys, want) in [
            ("missing = [\"\"]\n", "m.toml:1: missing: an empty cell is already no sample"),
            (
                "missing = \"NaN\"\n",
                "m.toml:1: missing: invalid type: string \"NaN\", expected a sequence",
            ),
        ] {
            let e = ColumnMap::from_toml_str(&format!("{keys}{MAP}"), "m.toml").unwrap_err();
            assert!(e.to_string().starts_with(want), "{keys:?}: {e}");
        }
    }

    /// `units.time = "datetime"`: a log's dates and times of day read as the seconds since its
    /// first row, bit for bit those of the same log in ms, whatever the written form (a `T` or
    /// a space, `-` or `/` dates, day first with dots, a decimal comma, a zone, none), across
    /// a midnight, a month's end and a leap day, and with sub-millisecond steps.
    #[test]
    fn datetimes_read_as_seconds_since_the_first_row() {
        use chrono::{NaiveDate, TimeDelta};
        type Form = fn(NaiveDateTime) -> String;
        let ms_map = map("gyro = \"g\"\n[units]\ntime = \"ms\"\n").unwrap();
        let dt_map = map("gyro = \"g\"\n[units]\ntime = \"datetime\"\n").unwrap();
        let forms: [(&str, Form); 7] = [
            ("iso", |t| t.format("%Y-%m-%dT%H:%M:%S%.3f").to_string()),
            ("space", |t| t.format("%Y-%m-%d %H:%M:%S%.3f").to_string()),
            ("slash", |t| t.format("%Y/%m/%d %H:%M:%S%.3f").to_string()),
            // quoted: the decimal comma in a comma-separated log
            ("dotted, decimal comma", |t| {
                let text = t.format("%d.%m.%Y %H:%M:%S,%3f").to_string();
                format!("\"{text}\"")
            }),
            ("utc", |t| t.format("%Y-%m-%dT%H:%M:%S%.3fZ").to_string()),
            ("+03:00", |t| {
                (t + TimeDelta::hours(3)).format("%Y-%m-%dT%H:%M:%S%.3f+03:00").to_string()
            }),
            ("-05:30", |t| {
                (t - TimeDelta::minutes(330)).format("%Y-%m-%d %H:%M:%S%.3f-05:30").to_string()
            }),
        ];
        let starts = [
            NaiveDate::from_ymd_opt(2026, 12, 24)
                .unwrap()
                .and_hms_milli_opt(9, 26, 2, 123)
                .unwrap(),
            NaiveDate::from_ymd_opt(2026, 12, 31)
                .unwrap()
                .and_hms_milli_opt(23, 59, 59, 900)
                .unwrap(),
            NaiveDate::from_ymd_opt(2028, 2, 28)
                .unwrap()
                .and_hms_milli_opt(23, 59, 59, 999)
                .unwrap(),
        ];
        for start in starts {
            for (name, form) in forms {
                let (mut ms, mut dt) = (String::from("t,g\n"), String::from("t,g\n"));
                for k in 0..400_i64 {
                    let t = start + TimeDelta::milliseconds(k * 3);
                    ms.extend([(k * 3).to_string(), ",1\n".into()]);
                    dt.extend([form(t), ",1\n".into()]);
                }
                let want = read(&ms_map, &ms).unwrap();
                let got = read(&dt_map, &dt).unwrap_or_else(|e| panic!("{name} {start}: {e}"));
                assert_eq!(got.gyro.times(), want.gyro.times(), "{name} {start}");
                let origin = start.format("%Y-%m-%dT%H:%M:%S%.f").to_string();
                assert_eq!(got.metadata["time_origin"], origin, "{name}");
            }
        }
        // microseconds and nanoseconds, and no fraction at all (times out of order: an error)
        let e = read(
            &dt_map,
            "t,g\n2026-01-01 00:00:00,1\n2026-01-01 00:00:00.000001,2\n\
                                 2026-01-01 00:00:00.000000250,3\n2026-01-01 00:00:01,4\n",
        )
        .unwrap_err();
        assert!(e.contains("time goes back"), "{e}");
        let rec = read(
            &dt_map,
            "t,g\n2026-01-01 00:00:00,1\n2026-01-01 00:00:00.000000250,2\n\
                                 2026-01-01 00:00:00.000001,3\n2026-01-01 00:00:01,4\n",
        )
        .unwrap();
        assert_eq!(rec.gyro.times(), [0.0, 2.5e-7, 1e-6, 1.0]);
        for (cell, want) in [
            ("12:00:00", "log.csv:2: t: not a date and time: `12:00:00` (expected e.g."),
            ("2026-13-01 00:00:00", "log.csv:2: t: not a date and time: `2026-13-01 00:00:00`"),
            ("01/02/2026 00:00:00", "log.csv:2: t: not a date and time"),
            ("1766568362", "log.csv:2: t: not a date and time"),
        ] {
            let e = read(&dt_map, &format!("t,g\n{cell},1\n")).unwrap_err();
            assert!(e.starts_with(want), "{cell}: {e}");
        }
        let e = read(&ms_map, "t,g\n2026-12-24 09:26:02.123,1\n").unwrap_err();
        assert!(
            e.ends_with("(a date and time? set `units.time = \"datetime\"` in the column map)"),
            "{e}"
        );
        let e = dt_map
            .from_columns(&[("t", Column::Floats(&[0.0])), ("g", Column::Floats(&[1.0]))], "data")
            .unwrap_err()
            .to_string();
        assert!(e.contains("reads dates and times"), "{e}");
        // numpy's datetime64: ns since the epoch, NaT no sample; the same seconds as the text
        let ns: Vec<i64> = (0..5).map(|k| 1_766_568_362_123_000_000 + k * 3_000_000).collect();
        let mut with_nat = ns.clone();
        with_nat.push(i64::MIN);
        let g = [1.0; 6];
        let e = dt_map
            .from_columns(&[("t", Column::DateTimes(&with_nat)), ("g", Column::Floats(&g))], "data")
            .unwrap_err()
            .to_string();
        assert!(e.contains("empty, but the row has a gyro sample"), "{e}");
        let rec = dt_map
            .from_columns(&[("t", Column::DateTimes(&ns)), ("g", Column::Floats(&g[..5]))], "data")
            .unwrap();
        assert_eq!(rec.gyro.times(), [0.0, 0.003, 0.006, 0.009, 0.012]);
        assert_eq!(rec.metadata["time_origin"], "2025-12-24T09:26:02.123");
        let e = ms_map
            .from_columns(&[("t", Column::DateTimes(&ns)), ("g", Column::Floats(&g[..5]))], "data")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a date and time, not a number (for the time column"), "{e}");
    }

    /// The dialect keys' errors, and the hints for a log read in the wrong dialect.
    #[test]
    fn dialect_errors_and_hints() {
        for (extra, want) in [
            ("decimal = \",\"\n", "map.toml:1: decimal: `,` is also the delimiter"),
            (
                "delimiter = \";\"\ndecimal = \"'\"\n",
                "map.toml:2: decimal: must be `.` or `,`, got \"'\"",
            ),
            ("header_line = 0\n", "map.toml:1: header_line: lines count from 1, got 0"),
            (
                "skip_after_header = -1\n",
                "map.toml:1: skip_after_header: invalid value: integer `-1`",
            ),
        ] {
            let e = ColumnMap::from_toml_str(&format!("{extra}{MAP}"), "map.toml")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(want), "{extra:?}: {e}");
        }
        let m = map("gyro = \"g\"\n").unwrap();
        for (log, want) in [
            (
                "t;g\n0;1\n",
                "log.csv:1: t: no such column in the header (named by columns.time of map.toml:4); the header has t;g (one field: is it separated by `;`? set `delimiter = \";\"` in the column map)",
            ),
            (
                "t\tg\n0\t1\n",
                "(one field: is it separated by `\\t`? set `delimiter = \"\\t\"` in the column map)",
            ),
            (
                "t,g\n0,\"0,5\"\n",
                "log.csv:2: g: not a number: `0,5` (a decimal comma? set `decimal = \",\"` in the column map)",
            ),
            ("t,g\n0,\"a,5\"\n", "log.csv:2: g: not a number: `a,5`"),
            (
                "export 2\nstand; T-45\nt;g;x\n0;1;2\n",
                "log.csv:1: t: no such column in the header (named by columns.time of map.toml:4); \
                 the header has export 2 (line 3 has a `t` field: is it the header? set \
                 `header_line = 3` and `delimiter = \";\"` in the column map)",
            ),
            (
                "export 2\n\nt,g\n0,1\n",
                "the header has export 2 (line 3 has a `t` field: is it the header? set \
                 `header_line = 3` in the column map)",
            ),
            (
                "t,g\ns,deg/s\n0,1\n",
                "log.csv:2: t: not a number: `s` (is this row the header's units, not data? set \
                 `skip_after_header = 1` in the column map)",
            ),
        ] {
            let e = read(&m, log).unwrap_err();
            assert!(e.starts_with(want) || e.ends_with(want), "{log:?}: {e}");
        }
        // no hint where a decimal comma would not make a number, nor a units row past the first
        assert!(!read(&m, "t,g\n0,\"a,5\"\n").unwrap_err().contains("decimal"));
        assert!(!read(&m, "t,g\n0,1\n1,x\n").unwrap_err().contains("skip_after_header"));
        let text =
            format!("delimiter = \";\"\ndecimal = \",\"\nheader_line = 3\n{MAP}gyro = \"g\"\n");
        let m = ColumnMap::from_toml_str(&text, "m.toml").unwrap();
        for (log, want) in [
            (
                "a\nb\nt;g\n0;1.5\n",
                "log.csv:4: g: `1.5` has a `.`, but the map's decimal mark is `,`",
            ),
            ("a\n\nt;g\n", ""),
            ("a\nb\n", "log.csv: header_line is 3, but the log has 2 lines"),
            ("a\nb", "log.csv: header_line is 3, but the log has 2 lines"),
            ("a\nb\n\nt;g\n", "log.csv:3: header_line is 3, but the line is blank, not the header"),
            (
                "a\nb\n# t;g\n",
                "log.csv:3: header_line is 3, but the line is a `#` comment, not the header",
            ),
            ("a\nb\nx;y\n", "log.csv:3: t: no such column in the header"),
        ] {
            match read(&m, log) {
                Ok(rec) => assert!(want.is_empty() && rec.gyro.is_empty(), "{log:?}"),
                Err(e) => assert!(!want.is_empty() && e.starts_with(want), "{log:?}: {e}"),
            }
        }
    }

    #[test]
    fn map_errors_name_the_file_the_line_and_the_key() {
        // (the map's extra lines, the error's start after `map.toml:`)
        for (extra, want) in [
            ("gyroo = \"g\"\n", "5: columns.gyroo: unknown field `gyroo`"),
            (
                "gyro = \"g\"\n[units]\ngyro = \"dps\"\n",
                "7: units.gyro: unknown unit `dps` (expected rad/s, deg/s, deg/h, code)",
            ),
            (
                "[units]\ntime = \"min\"\n",
                "6: units.time: unknown unit `min` (expected s, ms, us, tick, datetime)",
            ),
            (
                "encoder = \"e\"\n[units]\nencoder = \"grad\"\n",
                "7: units.encoder: unknown unit `grad` (expected counts, deg, rad, rev)",
            ),
            (
                "gyro = \"g\"\n[units]\ngyro = \"code\"\n",
                "7: units.gyro: `code` needs its step: `steps.gyro`",
            ),
            ("[units]\ntime = \"tick\"\n", "6: units.time: `tick` needs its step: `steps.time`"),
            (
                "gyro = \"g\"\n[steps]\ngyro = 1e-4\n",
                "7: steps.gyro: a step is for a `tick` or `code` unit, but units.gyro is `rad/s`",
            ),
            (
                "gyro = \"g\"\n[units]\ngyro = \"code\"\n[steps]\ngyro = -1e-4\n",
                "9: steps.gyro: must be positive, got -0.0001",
            ),
            (
                "gyro = \"g\"\n[units]\ngyro = \"code\"\n[steps]\ngyro = \"1e-4\"\n",
                "9: steps.gyro: expected a number and a unit",
            ),
            (
                "gyro = \"g\"\n[units]\ngyro = \"code\"\n[steps]\ngyro = \"1 furlong/s\"\n",
                "9: steps.gyro: unknown unit `furlong/s`",
            ),
            (
                "gyro = \"g\"\n[units]\ngyro = \"code\"\n[steps]\ngyro = \"1 code\"\n",
                "9: steps.gyro: a step is given in a physical unit",
            ),
            (
                "gyro = \"g\"\n[units]\ngyro = \"code\"\n[steps]\ngyro = true\n",
                "9: steps.gyro: invalid type: boolean `true`, expected a number",
            ),
            (
                "[units]\ngyro = \"deg/s\"\n",
                "6: units.gyro: given, but the map names no gyro column (columns.gyro)",
            ),
            ("[steps]\ngyro = 1\n", "6: steps.gyro: given, but the map names no gyro column"),
            ("gyro = \"t\"\n", "5: columns.gyro: column `t` is also columns.time"),
            (
                "gyro = \"a\"\ntangential = \"a\"\n",
                "6: columns.tangential: column `a` is also columns.gyro",
            ),
            ("gyro = \"\"\n", "5: columns.gyro: must not be empty"),
            ("[metadata]\nradius_m = \"1\"\n", "6: metadata.radius_m: is reserved"),
            (
                "[metadata]\nnote = \"a\\nb\"\n",
                "6: metadata.note: metadata value must be one trimmed line",
            ),
            ("[colums]\n", "5: colums: unknown field `colums`"),
        ] {
            let e = map(extra).unwrap_err();
            assert!(e.starts_with(&format!("map.toml:{want}")), "{extra:?}: {e}");
        }
        for (text, want) in [
            (
                "counts_per_revolution = 0\nradius_m = 0.25\n[columns]\ntime = \"t\"\n",
                "map.toml:1: counts_per_revolution: must be positive, got 0",
            ),
            (
                "counts_per_revolution = 10\nradius_m = -1\n[columns]\ntime = \"t\"\n",
                "map.toml:2: radius_m: must be positive, got -1",
            ),
            (
                "counts_per_revolution = 10\nradius_m = 1\ndelimiter = \";;\"\n[columns]\ntime = \"t\"\n",
                "map.toml:3: delimiter: must be one ASCII character",
            ),
            (
                "counts_per_revolution = 10\nradius_m = 1\ngravity_m_s2 = 0\n[columns]\ntime = \"t\"\n",
                "map.toml:3: gravity_m_s2: must be positive, got 0",
            ),
            (
                "counts_per_revolution = 10\nradius_m = 1\n[columns]\ngyro = \"g\"\n",
                "map.toml:3: columns: missing field `time`",
            ),
            (
                "radius_m = 1\n[columns]\ntime = \"t\"\n",
                "map.toml: missing field `counts_per_revolution` at the top level",
            ),
            (
                "counts_per_revolution = -5\nradius_m = 1\n[columns]\ntime = \"t\"\n",
                "map.toml:1: counts_per_revolution: invalid value: integer `-5`",
            ),
        ] {
            let e = ColumnMap::from_toml_str(text, "map.toml").unwrap_err().to_string();
            assert!(e.starts_with(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn log_errors_name_the_file_the_line_and_the_column() {
        let m = map("encoder = \"enc\"\ngyro = \"rate\"\n").unwrap();
        let head = "# preamble\nt,enc,rate,temp\n0.0,1,0.5,20\n";
        for (rows, want) in [
            ("0.1,2,abc,20\n", "log.csv:4: rate: not a number: `abc`"),
            ("0.1,2,NaN,20\n", "log.csv:4: rate: must be finite, got NaN"),
            ("0.1,2.5,0.5,20\n", "log.csv:4: enc: encoder count must be an integer, got `2.5`"),
            ("0.1,two,0.5,20\n", "log.csv:4: enc: not an integer count: `two`"),
            ("0.1,1e300,0.5,20\n", "log.csv:4: enc: encoder count must be an integer, got `1e300`"),
            ("0.1,2,0.5\n", "log.csv:4: expected 4 columns (as the header on line 2), got 3"),
            (
                "\n# c\n-0.1,,0.5,20\n",
                "log.csv:6: t: time goes back for gyro: -0.1 s after 0 s (line 3)",
            ),
            ("x,2,0.5,20\n", "log.csv:4: t: not a number: `x`"),
            (",2,,20\n", "log.csv:4: t: empty, but the row has a encoder sample"),
            ("0.1,\"2,0.5,20\n", "log.csv:4: "),
        ] {
            let e = read(&m, &format!("{head}{rows}")).unwrap_err();
            assert!(e.starts_with(want), "{rows:?}: {e}");
        }
        // the header: a mapped column missing (naming the map's line), or twice
        let e = read(&m, "t,encoder,rate\n").unwrap_err();
        assert_eq!(
            e,
            "log.csv:1: enc: no such column in the header (named by columns.encoder of \
             map.toml:5); the header has t, encoder, rate"
        );
        let e = read(&m, "\n# x\nt,enc,rate,enc\n").unwrap_err();
        assert_eq!(e, "log.csv:3: enc: the header has 2 columns of this name");
        let e = read(&m, "# only comments\n").unwrap_err();
        assert_eq!(e, "log.csv: no header line (expected one naming the column `t`)");
        // a cell that is not UTF-8 names its column
        let mut bytes = b"t,enc,rate,temp\n0,1,0.5,".to_vec();
        bytes.extend_from_slice(&[0xff, b'\n']);
        let e = m.from_csv_reader(bytes.as_slice(), "log.csv").unwrap_err().to_string();
        assert!(e.starts_with("log.csv:2: temp: not valid UTF-8"), "{e}");
        // an angle beyond i64 counts
        let m = map("encoder = \"a\"\n[units]\nencoder = \"rev\"\n").unwrap();
        let e = read(&m, "t,a\n0,1e16\n").unwrap_err();
        assert!(e.starts_with("log.csv:2: a: the angle 10000000000000000 is 3.6e19 counts"), "{e}");
    }

    #[test]
    fn tables_of_arrays_read_like_csv() {
        let m = map("encoder = \"e\"\ngyro = \"g\"\n[units]\ntime = \"ms\"\ngyro = \"deg/s\"\n")
            .unwrap();
        let t = [0i64, 1, 2];
        let e = [5.0, f64::NAN, 7.0];
        let g = [1.0, 2.0, f64::NAN];
        let cols = [("t", Column::Ints(&t)), ("e", Column::Floats(&e)), ("g", Column::Floats(&g))];
        let rec = m.from_columns(&cols, "DataFrame").unwrap();
        let csv = read(&m, "t,e,g\n0,5,1\n1,,2\n2,7,\n").unwrap();
        assert!(rec.same_bits(&csv));
        assert_eq!(rec.encoder.times(), [0.0, 0.002]);
        let g_bad = [1.0, f64::INFINITY, 3.0];
        let cols =
            [("t", Column::Ints(&t)), ("e", Column::Floats(&e)), ("g", Column::Floats(&g_bad))];
        let err = m.from_columns(&cols, "DataFrame").unwrap_err().to_string();
        assert_eq!(err, "DataFrame: g[1]: must be finite, got inf");
        let e_bad = [5.0, 6.5, 7.0];
        let cols =
            [("t", Column::Ints(&t)), ("e", Column::Floats(&e_bad)), ("g", Column::Floats(&g))];
        let err = m.from_columns(&cols, "DataFrame").unwrap_err().to_string();
        assert_eq!(err, "DataFrame: e[1]: encoder count must be an integer, got `6.5`");
        let t_back = [0i64, 2, 1];
        let e_full = [5.0, 6.0, 7.0];
        let cols = [("t", Column::Ints(&t_back)), ("e", Column::Floats(&e_full))];
        let err = m.from_columns(&cols, "DataFrame").unwrap_err().to_string();
        assert!(err.starts_with("DataFrame: g: no such column"), "{err}");
        let cols = [
            ("t", Column::Ints(&t_back)),
            ("e", Column::Floats(&e_full)),
            ("g", Column::Floats(&g)),
        ];
        let err = m.from_columns(&cols, "DataFrame").unwrap_err().to_string();
        assert_eq!(
            err,
            "DataFrame: t[2]: time goes back for encoder: 0.001 s after 0.002 s (row 1)"
        );
        let cols = [("t", Column::Ints(&t)), ("e", Column::Floats(&e))];
        let err = m.from_columns(&cols, "DataFrame").unwrap_err().to_string();
        assert!(err.starts_with("DataFrame: g: no such column (named by columns.gyro of map.toml:6); the columns are t, e"), "{err}");
        let cols =
            [("t", Column::Ints(&t)), ("e", Column::Floats(&e)), ("g", Column::Floats(&g[..2]))];
        let err = m.from_columns(&cols, "DataFrame").unwrap_err().to_string();
        assert_eq!(err, "DataFrame: g: has 2 rows but t has 3");
    }
}
