//! Recordings: per-sensor sample streams with timestamps, and their CSV format.
//!
//! A [`Recording`] holds one [`Samples`] stream per sensor (encoder counts as `i64`, the gyro in
//! rad/s, the accelerometers in m/s^2) and the metadata needed to interpret them (counts per
//! revolution, radius, the profile's name). Simulated runs and real stand logs share one CSV
//! format, specified in `crates/sim/RECORDING.md`:
//!
//! ```text
//! # format = ratefuse-recording 1
//! # profile = default
//! # counts_per_revolution = 8388608
//! # radius_m = 0.25
//! time_s,sensor,value
//! 0.0,encoder,2147483648
//! 0.0,gyro,0.00012
//! ```
//!
//! Floats are written in Rust's shortest round-trip form, so reading back gives the same bits.
//! Writing checks everything first and then goes through a temporary file in the target's
//! directory, renamed into place: an error never leaves a partial file behind.

use std::collections::BTreeMap;
use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Write};
use std::path::Path;
use std::str::FromStr;

/// The value of the `format` metadata line this crate writes and reads.
pub const FORMAT: &str = "ratefuse-recording 1";

/// The CSV header line.
pub const HEADER: &str = "time_s,sensor,value";

/// Metadata keys with a meaning of their own (they are fields of [`Recording`]).
const RESERVED_KEYS: [&str; 4] = ["format", "profile", "counts_per_revolution", "radius_m"];

/// A sensor of the stand, as named in the CSV `sensor` column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sensor {
    /// Optical angle encoder (`encoder`, integer counts).
    Encoder,
    /// Rate gyro (`gyro`, rad/s).
    Gyro,
    /// Centripetal accelerometer (`acc_centripetal`, m/s^2).
    Centripetal,
    /// Tangential accelerometer (`acc_tangential`, m/s^2).
    Tangential,
}

impl Sensor {
    /// All sensors, in the order rows with equal times are written.
    pub const ALL: [Sensor; 4] = [Self::Encoder, Self::Gyro, Self::Centripetal, Self::Tangential];

    /// The name used in the CSV `sensor` column.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Encoder => "encoder",
            Self::Gyro => "gyro",
            Self::Centripetal => "acc_centripetal",
            Self::Tangential => "acc_tangential",
        }
    }

    pub(crate) const fn index(self) -> usize {
        match self {
            Self::Encoder => 0,
            Self::Gyro => 1,
            Self::Centripetal => 2,
            Self::Tangential => 3,
        }
    }
}

impl fmt::Display for Sensor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Sensor {
    type Err = ();

    fn from_str(s: &str) -> Result<Self, ()> {
        Self::ALL.into_iter().find(|sensor| sensor.name() == s).ok_or(())
    }
}

/// One sensor's samples: timestamps (s) and values, stored as two parallel vectors so that
/// the values can be handed to an estimator as one slice.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples<T> {
    time: Vec<f64>,
    value: Vec<T>,
}

impl<T: Copy> Samples<T> {
    /// An empty stream.
    pub fn new() -> Self {
        Self { time: Vec::new(), value: Vec::new() }
    }

    /// An empty stream with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Self { time: Vec::with_capacity(n), value: Vec::with_capacity(n) }
    }

    /// A stream from its parts; `None` if their lengths differ.
    pub fn from_parts(time: Vec<f64>, value: Vec<T>) -> Option<Self> {
        (time.len() == value.len()).then_some(Self { time, value })
    }

    /// Appends a sample (no check: the writer checks the order of times).
    #[inline]
    pub fn push(&mut self, t: f64, value: T) {
        self.time.push(t);
        self.value.push(value);
    }

    /// Removes every sample, keeping the allocation.
    pub fn clear(&mut self) {
        self.time.clear();
        self.value.clear();
    }

    /// Reserves room for `n` more samples.
    pub fn reserve(&mut self, n: usize) {
        self.time.reserve(n);
        self.value.reserve(n);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The timestamps, s.
    pub fn times(&self) -> &[f64] {
        &self.time
    }

    /// The values.
    pub fn values(&self) -> &[T] {
        &self.value
    }

    /// The samples as `(t, value)` pairs.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (f64, T)> + '_ {
        self.time.iter().copied().zip(self.value.iter().copied())
    }
}

/// Per-sensor sample streams with their metadata.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Name of the stand profile (empty if unknown).
    pub profile: String,
    /// Encoder counts per revolution.
    pub counts_per_revolution: u64,
    /// Radius of the accelerometers, m.
    pub radius: f64,
    /// Further metadata (`# key = value` lines other than the reserved ones), e.g. the seed of
    /// a simulated run or the date of a real one.
    pub metadata: BTreeMap<String, String>,
    /// Encoder samples: counts.
    pub encoder: Samples<i64>,
    /// Gyro samples: rad/s.
    pub gyro: Samples<f64>,
    /// Centripetal accelerometer samples: m/s^2.
    pub centripetal: Samples<f64>,
    /// Tangential accelerometer samples: m/s^2.
    pub tangential: Samples<f64>,
}

/// A recording that could not be read or written: where, which field, and why.
#[derive(Debug)]
pub struct RecordingError {
    /// The file (or the name given to a reader).
    pub source_name: String,
    /// 1-based line number in the file, where there is one.
    pub line: Option<u64>,
    /// The column (`time_s`, `sensor`, `value`) or metadata key at fault, where there is one.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
    io: Option<io::Error>,
}

impl RecordingError {
    pub(crate) fn at(
        source_name: &str,
        line: Option<u64>,
        field: Option<&str>,
        message: String,
    ) -> Self {
        Self {
            source_name: source_name.to_owned(),
            line,
            field: field.map(str::to_owned),
            message,
            io: None,
        }
    }

    pub(crate) fn io(source_name: &str, error: io::Error) -> Self {
        Self {
            source_name: source_name.to_owned(),
            line: None,
            field: None,
            message: error.to_string(),
            io: Some(error),
        }
    }
}

impl fmt::Display for RecordingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.source_name)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        f.write_str(": ")?;
        if let Some(field) = &self.field {
            write!(f, "{field}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for RecordingError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.io.as_ref().map(|e| e as _)
    }
}

/// Parses a finite float, or says why not.
pub(crate) fn parse_finite(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("must be finite, got {v}")),
        Err(_) => Err(format!("not a number: `{text}`")),
    }
}

/// Number of `\n` bytes in `bytes`.
pub(crate) fn newlines(bytes: &[u8]) -> u64 {
    bytes.iter().map(|&b| u64::from(b == b'\n')).sum()
}

/// Number of whole lines at the start of `bytes` that csv skips (empty lines and comment
/// lines beginning with `#`).
fn skipped_lines(bytes: &[u8]) -> u64 {
    let mut lines = 0;
    let mut rest = bytes;
    loop {
        match rest.first() {
            Some(b'\n') => rest = &rest[1..],
            Some(b'\r') if rest.get(1) == Some(&b'\n') => rest = &rest[2..],
            Some(b'#') => match rest.iter().position(|&b| b == b'\n') {
                Some(end) => rest = &rest[end + 1..],
                None => return lines,
            },
            _ => return lines,
        }
        lines += 1;
    }
}

/// The CSV reader of the recording formats: no header row (the caller reads it), rows of any
/// width, cells trimmed, `#` comment lines skipped.
pub(crate) fn csv_reader(body: &[u8], delimiter: u8) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(body)
}

/// Reads the CSV rows of `body` (whose first byte is on line `first_line` of the file) with
/// `delimiter`, skipping blank lines and lines beginning with `#`, and hands each row to `row`
/// with its exact 1-based line number in the file. `column_name(i)` names the `i`-th field in
/// errors (a cell that is not UTF-8).
///
/// The csv crate reports where each read began; the blank and comment lines it skipped before
/// the row are counted here, so the line is that of the row itself.
pub(crate) fn csv_rows(
    body: &[u8],
    first_line: u64,
    delimiter: u8,
    source_name: &str,
    column_name: impl Fn(usize) -> Option<String>,
    mut row: impl FnMut(u64, &csv::StringRecord) -> Result<(), RecordingError>,
) -> Result<(), RecordingError> {
    let mut rows = csv_reader(body, delimiter);
    let mut record = csv::StringRecord::new();
    let mut scanned = 0usize; // bytes of the body whose newlines are counted
    let mut scanned_line = first_line; // the line at byte `scanned`
    loop {
        let start = (rows.position().byte() as usize).min(body.len());
        scanned_line += newlines(&body[scanned..start]);
        scanned = start;
        let more = rows.read_record(&mut record).map_err(|e| {
            let line = e.position().map_or(scanned_line, |p| {
                let at = (p.byte() as usize).clamp(scanned, body.len());
                scanned_line + newlines(&body[scanned..at])
            });
            // the message without the csv crate's own position (its record and line numbers
            // count from the first row, not from the file's first line)
            let (field, message) = match e.kind() {
                csv::ErrorKind::Utf8 { err, .. } => (
                    column_name(err.field()),
                    format!(
                        "not valid UTF-8 (after {} valid bytes of the cell)",
                        err.valid_up_to()
                    ),
                ),
                csv::ErrorKind::Io(io) => (None, format!("read error: {io}")),
                _ => (None, e.to_string()),
            };
            RecordingError::at(source_name, Some(line), field.as_deref(), message)
        })?;
        if !more {
            return Ok(());
        }
        row(scanned_line + skipped_lines(&body[start..]), &record)?;
    }
}

impl Recording {
    /// Bit-for-bit equality: every field, the floats compared by their bits (a NaN equals the
    /// same NaN, `-0.0` differs from `0.0`). This is what a CSV round trip preserves
    /// (RECORDING.md, "Exactness").
    pub fn same_bits(&self, other: &Self) -> bool {
        fn same<T: Copy>(a: &Samples<T>, b: &Samples<T>, bits: impl Fn(T) -> u64) -> bool {
            let key = |(t, v): (f64, T)| (t.to_bits(), bits(v));
            a.iter().map(key).eq(b.iter().map(key))
        }
        self.profile == other.profile
            && self.counts_per_revolution == other.counts_per_revolution
            && self.radius.to_bits() == other.radius.to_bits()
            && self.metadata == other.metadata
            && same(&self.encoder, &other.encoder, |c| c as u64)
            && same(&self.gyro, &other.gyro, f64::to_bits)
            && same(&self.centripetal, &other.centripetal, f64::to_bits)
            && same(&self.tangential, &other.tangential, f64::to_bits)
    }

    /// An empty recording with its metadata.
    pub fn new(profile: impl Into<String>, counts_per_revolution: u64, radius: f64) -> Self {
        Self {
            profile: profile.into(),
            counts_per_revolution,
            radius,
            metadata: BTreeMap::new(),
            encoder: Samples::new(),
            gyro: Samples::new(),
            centripetal: Samples::new(),
            tangential: Samples::new(),
        }
    }

    /// Removes every sample, keeping metadata and allocations.
    pub fn clear_samples(&mut self) {
        self.encoder.clear();
        self.gyro.clear();
        self.centripetal.clear();
        self.tangential.clear();
    }

    /// The timestamps of one sensor's stream.
    pub fn times(&self, sensor: Sensor) -> &[f64] {
        match sensor {
            Sensor::Encoder => self.encoder.times(),
            Sensor::Gyro => self.gyro.times(),
            Sensor::Centripetal => self.centripetal.times(),
            Sensor::Tangential => self.tangential.times(),
        }
    }

    /// The encoder samples as angles in rad relative to the first count (no samples: empty).
    ///
    /// Subtracting in integers first keeps full precision for counts near `i64` limits.
    pub fn encoder_angles(&self) -> Vec<f64> {
        let Some(&first) = self.encoder.values().first() else { return Vec::new() };
        let rad_per_count = core::f64::consts::TAU / self.counts_per_revolution as f64;
        self.encoder
            .values()
            .iter()
            .map(|&c| c.wrapping_sub(first) as f64 * rad_per_count)
            .collect()
    }

    /// Reads a recording from a CSV file (format in `crates/sim/RECORDING.md`).
    ///
    /// # Errors
    ///
    /// The file cannot be opened or read, or a line is malformed: the error names the file,
    /// the line and the column or metadata key.
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let file = File::open(path).map_err(|e| RecordingError::io(&name, e))?;
        Self::from_csv_reader(BufReader::new(file), &name)
    }

    /// Reads a recording from any buffered reader; `source_name` is used in errors.
    pub fn from_csv_reader<R: BufRead>(
        mut reader: R,
        source_name: &str,
    ) -> Result<Self, RecordingError> {
        let err = |line: u64, field: Option<&str>, message: String| {
            RecordingError::at(source_name, Some(line), field, message)
        };

        // metadata and the header, line by line
        let mut metadata: BTreeMap<String, (String, u64)> = BTreeMap::new();
        let mut line_no: u64 = 0;
        let mut text = String::new();
        loop {
            text.clear();
            let n = reader.read_line(&mut text).map_err(|e| RecordingError::io(source_name, e))?;
            if n == 0 {
                return Err(RecordingError::at(
                    source_name,
                    None,
                    None,
                    format!("no header line `{HEADER}`"),
                ));
            }
            line_no += 1;
            let line = text.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                if let Some((key, value)) = comment.split_once('=') {
                    let (key, value) = (key.trim(), value.trim());
                    if key.is_empty() {
                        return Err(err(line_no, None, "metadata line with no key".to_owned()));
                    }
                    if let Some((_, first)) = metadata.get(key) {
                        return Err(err(
                            line_no,
                            Some(key),
                            format!("duplicate metadata key (first on line {first})"),
                        ));
                    }
                    metadata.insert(key.to_owned(), (value.to_owned(), line_no));
                }
                continue;
            }
            let columns: Vec<&str> = line.split(',').map(str::trim).collect();
            if columns != HEADER.split(',').collect::<Vec<_>>() {
                // a header without a `sensor` column is another format's: most likely a
                // logger's wide table
                let hint = if columns.contains(&"sensor") {
                    ""
                } else {
                    " (a wide log, a column per sensor? it is read through a column map: \
                     `--columns MAP.toml` on the command line, `columns=` in Python; \
                     crates/sim/RECORDING.md, \"Wide logs\")"
                };
                return Err(err(
                    line_no,
                    None,
                    format!("expected the header `{HEADER}`, got `{line}`{hint}"),
                ));
            }
            break;
        }
        let header_line = line_no;

        let mut recording = Self::new(String::new(), 0, 0.0);
        let mut cpr = None;
        let mut radius = None;
        for (key, (value, line)) in metadata {
            match key.as_str() {
                "format" => {
                    if value != FORMAT {
                        return Err(err(
                            line,
                            Some("format"),
                            format!("unsupported format `{value}` (this reader knows `{FORMAT}`)"),
                        ));
                    }
                }
                "profile" => recording.profile = value,
                "counts_per_revolution" => match value.parse::<u64>() {
                    Ok(c) if c > 0 => cpr = Some(c),
                    _ => {
                        return Err(err(
                            line,
                            Some("counts_per_revolution"),
                            format!("must be a positive integer, got `{value}`"),
                        ));
                    }
                },
                "radius_m" => match parse_finite(&value) {
                    Ok(r) if r > 0.0 => radius = Some(r),
                    Ok(r) => {
                        return Err(err(
                            line,
                            Some("radius_m"),
                            format!("must be positive, got {r}"),
                        ));
                    }
                    Err(message) => return Err(err(line, Some("radius_m"), message)),
                },
                _ => {
                    recording.metadata.insert(key, value);
                }
            }
        }
        let missing = |key: &str, example: &str| {
            RecordingError::at(
                source_name,
                Some(header_line),
                Some(key),
                format!("missing metadata line `# {key} = {example}` before the header"),
            )
        };
        recording.counts_per_revolution =
            cpr.ok_or_else(|| missing("counts_per_revolution", "N"))?;
        recording.radius = radius.ok_or_else(|| missing("radius_m", "R"))?;

        // the rows, through the csv crate. The body is read into memory so that every row's
        // line number is exact: csv reports where each read began, and blank and comment lines
        // it skipped before the row are counted here.
        let mut body = Vec::new();
        reader.read_to_end(&mut body).map_err(|e| RecordingError::io(source_name, e))?;
        let mut last: [Option<(f64, u64)>; 4] = [None; 4];
        let column_name = |i: usize| ["time_s", "sensor", "value"].get(i).map(|s| (*s).to_owned());
        csv_rows(&body, header_line + 1, b',', source_name, column_name, |line, record| {
            if record.len() != 3 {
                return Err(err(
                    line,
                    None,
                    format!("expected 3 columns ({HEADER}), got {}", record.len()),
                ));
            }
            let t = parse_finite(&record[0]).map_err(|m| err(line, Some("time_s"), m))?;
            let sensor: Sensor = record[1].parse().map_err(|()| {
                err(
                    line,
                    Some("sensor"),
                    format!(
                        "unknown sensor `{}` (expected encoder, gyro, acc_centripetal or \
                         acc_tangential)",
                        &record[1]
                    ),
                )
            })?;
            if let Some((previous, previous_line)) = last[sensor.index()]
                && t < previous
            {
                return Err(err(
                    line,
                    Some("time_s"),
                    format!(
                        "time goes back for {sensor}: {t} after {previous} (line {previous_line})"
                    ),
                ));
            }
            last[sensor.index()] = Some((t, line));
            let value = &record[2];
            if sensor == Sensor::Encoder {
                let count = value.parse::<i64>().map_err(|_| {
                    let message = if value.parse::<f64>().is_ok() {
                        format!("encoder count must be an integer, got `{value}`")
                    } else {
                        format!("not an integer count: `{value}`")
                    };
                    err(line, Some("value"), message)
                })?;
                recording.encoder.push(t, count);
            } else {
                let v = parse_finite(value).map_err(|m| err(line, Some("value"), m))?;
                match sensor {
                    Sensor::Gyro => recording.gyro.push(t, v),
                    Sensor::Centripetal => recording.centripetal.push(t, v),
                    Sensor::Tangential | Sensor::Encoder => recording.tangential.push(t, v),
                }
            }
            Ok(())
        })?;
        Ok(recording)
    }

    /// Checks that the recording can be written and read back: valid metadata, finite times
    /// and values, times non-decreasing per sensor.
    pub fn check(&self, source_name: &str) -> Result<(), RecordingError> {
        let bad = |field: &str, message: String| {
            RecordingError::at(source_name, None, Some(field), message)
        };
        if self.counts_per_revolution == 0 {
            return Err(bad("counts_per_revolution", "must be positive, got 0".to_owned()));
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(bad("radius_m", format!("must be positive, got {}", self.radius)));
        }
        if self.profile.contains(['\n', '\r']) {
            return Err(bad("profile", "must be one line".to_owned()));
        }
        for (key, value) in &self.metadata {
            if RESERVED_KEYS.contains(&key.as_str()) {
                return Err(bad(key, "is reserved (a field of the recording)".to_owned()));
            }
            if key.is_empty() || key.contains(['=', '\n', '\r']) || key.trim() != key {
                return Err(bad(key, "metadata key must be one trimmed line without `=`".into()));
            }
            if value.contains(['\n', '\r']) || value.trim() != value {
                return Err(bad(key, "metadata value must be one trimmed line".to_owned()));
            }
        }
        for sensor in Sensor::ALL {
            let times = self.times(sensor);
            for (i, &t) in times.iter().enumerate() {
                if !t.is_finite() {
                    return Err(bad(
                        "time_s",
                        format!("{sensor} sample {i}: time must be finite, got {t}"),
                    ));
                }
                if i > 0 && t < times[i - 1] {
                    return Err(bad(
                        "time_s",
                        format!("{sensor} sample {i}: time goes back: {t} after {}", times[i - 1]),
                    ));
                }
            }
        }
        for (sensor, samples) in [
            (Sensor::Gyro, &self.gyro),
            (Sensor::Centripetal, &self.centripetal),
            (Sensor::Tangential, &self.tangential),
        ] {
            if let Some(i) = samples.values().iter().position(|v| !v.is_finite()) {
                return Err(bad(
                    "value",
                    format!(
                        "{sensor} sample {i}: value must be finite, got {}",
                        samples.values()[i]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Writes the recording as CSV to `writer` (after [`Recording::check`]).
    ///
    /// Rows are merged across sensors in time order (equal times in the order of
    /// [`Sensor::ALL`]); floats use the shortest representation that reads back to the same
    /// bits.
    pub fn to_csv_writer<W: Write>(
        &self,
        writer: W,
        source_name: &str,
    ) -> Result<(), RecordingError> {
        self.check(source_name)?;
        self.write_rows(writer).map_err(|e| RecordingError::io(source_name, e))
    }

    fn write_rows<W: Write>(&self, writer: W) -> io::Result<()> {
        let mut w = BufWriter::new(writer);
        writeln!(w, "# format = {FORMAT}")?;
        writeln!(w, "# profile = {}", self.profile)?;
        writeln!(w, "# counts_per_revolution = {}", self.counts_per_revolution)?;
        writeln!(w, "# radius_m = {:?}", self.radius)?;
        for (key, value) in &self.metadata {
            writeln!(w, "# {key} = {value}")?;
        }
        writeln!(w, "{HEADER}")?;
        let mut next = [0usize; 4];
        loop {
            let mut best: Option<(Sensor, f64)> = None;
            for sensor in Sensor::ALL {
                if let Some(&t) = self.times(sensor).get(next[sensor.index()])
                    && best.is_none_or(|(_, tb)| t < tb)
                {
                    best = Some((sensor, t));
                }
            }
            let Some((sensor, t)) = best else { break };
            let i = next[sensor.index()];
            next[sensor.index()] += 1;
            match sensor {
                Sensor::Encoder => writeln!(w, "{t:?},encoder,{}", self.encoder.values()[i])?,
                Sensor::Gyro => writeln!(w, "{t:?},gyro,{:?}", self.gyro.values()[i])?,
                Sensor::Centripetal => {
                    writeln!(w, "{t:?},acc_centripetal,{:?}", self.centripetal.values()[i])?;
                }
                Sensor::Tangential => {
                    writeln!(w, "{t:?},acc_tangential,{:?}", self.tangential.values()[i])?;
                }
            }
        }
        w.flush()
    }

    /// Writes the recording to a CSV file, atomically: a temporary file in the same directory,
    /// renamed into place once complete. On any error the target is left as it was (absent or
    /// with its old content) and no temporary file remains.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), RecordingError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        self.check(&name)?;
        let dir = match path.parent() {
            Some(dir) if !dir.as_os_str().is_empty() => dir,
            _ => Path::new("."),
        };
        let file_name = path
            .file_name()
            .map_or_else(|| "recording".to_owned(), |n| n.to_string_lossy().into_owned());
        let io_err = |e: io::Error| RecordingError::io(&name, e);
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{file_name}."))
            .suffix(".tmp")
            .tempfile_in(dir)
            .map_err(io_err)?;
        self.write_rows(temp.as_file()).map_err(io_err)?;
        temp.as_file().sync_all().map_err(io_err)?;
        temp.persist(path).map_err(|e| io_err(e.error))?;
        Ok(())
    }
}
