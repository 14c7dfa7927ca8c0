//! Loading TOML configuration with errors that name the file, the line and the field.
//!
//! Two kinds of error can come out of a TOML file: the parser's or serde's (bad syntax, an
//! unknown field, a wrong type), which carry a byte span, and a validation error found
//! afterwards, which carries a field path such as `encoder.harmonics[1].amplitude_arcsec`.
//! Both are turned into a [`ConfigError`] whose `Display` reads
//!
//! ```text
//! stands/x.toml:12: gyro.sigma: must be positive, got -1
//! ```
//!
//! A span becomes a line by counting newlines before it, and a field by finding the deepest key
//! whose key or value span contains it; a field path becomes a line by walking the spanned
//! document ([`toml::de::DeTable`]) to that key. A field missing from a table is reported at
//! the table's line and name; one missing from the top level, for which serde gives an empty
//! span, has neither (``cal.toml: missing field `radius` at the top level``).

use std::fmt;
use std::io;
use std::path::Path;

use serde::de::DeserializeOwned;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// A field that failed validation: its path and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path with array indices, e.g. `gyro.sigma` or `encoder.harmonics[0].order`.
    pub field: String,
    /// What is wrong, e.g. `must be positive, got -1`.
    pub message: String,
}

impl FieldError {
    /// A new field error.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into() }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for FieldError {}

/// What kind of failure a [`ConfigError`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ConfigErrorKind {
    /// The file could not be read.
    Io,
    /// TOML syntax, an unknown or missing field, or a value of the wrong type.
    Parse,
    /// A value out of its allowed range.
    Invalid,
}

/// A configuration file that could not be loaded: where, which field, and why.
#[derive(Debug)]
pub struct ConfigError {
    /// The file name (or the name given with the text).
    pub source_name: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// The field path, where known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
    /// The kind of failure.
    pub kind: ConfigErrorKind,
    io: Option<io::Error>,
}

impl fmt::Display for ConfigError {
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

impl std::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.io.as_ref().map(|e| e as _)
    }
}

impl ConfigError {
    /// A file that could not be read.
    pub fn io_error(source_name: &str, error: io::Error) -> Self {
        Self {
            source_name: source_name.to_owned(),
            line: None,
            field: None,
            message: error.to_string(),
            kind: ConfigErrorKind::Io,
            io: Some(error),
        }
    }

    /// A field of the TOML `text` that failed a check made after parsing: the error names its
    /// line (where the field is in the text).
    pub fn invalid(text: &str, source_name: &str, error: FieldError) -> Self {
        Self {
            source_name: source_name.to_owned(),
            line: line_of_field(text, &error.field),
            field: Some(error.field),
            message: error.message,
            kind: ConfigErrorKind::Invalid,
            io: None,
        }
    }
}

/// The 1-based line of byte offset `offset` in `text`.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end].split(|&b| b == b'\n').count()
}

/// One step of a field path.
enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// Splits `a.b[2].c` into `Key(a), Key(b), Index(2), Key(c)`.
fn parse_path(path: &str) -> Vec<Segment<'_>> {
    let mut segments = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if !name.is_empty() {
            segments.push(Segment::Key(name));
        }
        while let Some((index, after)) = rest.split_once(']') {
            if let Ok(i) = index.parse() {
                segments.push(Segment::Index(i));
            }
            rest = after.strip_prefix('[').unwrap_or(after);
        }
    }
    segments
}

/// The byte offset of the key (or array element) that `path` names, or of the deepest part of
/// it that exists.
fn offset_of_path(root: &Spanned<DeTable<'_>>, path: &str) -> Option<usize> {
    let mut offset = None;
    let mut value: Option<&DeValue<'_>> = None;
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    for segment in parse_path(path) {
        match segment {
            Segment::Key(key) => {
                let Some(t) = table.or_else(|| value.and_then(DeValue::as_table)) else { break };
                let Some((k, v)) = t.get_key_value(key) else { break };
                offset = Some(k.span().start);
                value = Some(v.get_ref());
                table = None;
            }
            Segment::Index(i) => {
                let Some(element) = value.and_then(DeValue::as_array).and_then(|a| a.get(i)) else {
                    break;
                };
                offset = Some(element.span().start);
                value = Some(element.get_ref());
                table = None;
            }
        }
    }
    offset
}

/// The 1-based line of the field `path` in `text`, if the text parses and the field is there.
pub fn line_of_field(text: &str, path: &str) -> Option<usize> {
    let root = DeTable::parse(text).ok()?;
    offset_of_path(&root, path).map(|offset| line_of_offset(text, offset))
}

/// The deepest field path whose key or value span contains `offset`.
fn field_at_offset(text: &str, offset: usize) -> Option<String> {
    fn search(table: &DeTable<'_>, offset: usize, prefix: &str, best: &mut Option<String>) {
        for (key, value) in table {
            let path = if prefix.is_empty() {
                key.get_ref().to_string()
            } else {
                format!("{prefix}.{}", key.get_ref())
            };
            if key.span().contains(&offset) || value.span().contains(&offset) {
                *best = Some(path.clone());
            }
            search_value(value, offset, &path, best);
        }
    }
    fn search_value(
        value: &Spanned<DeValue<'_>>,
        offset: usize,
        path: &str,
        best: &mut Option<String>,
    ) {
        match value.get_ref() {
            DeValue::Table(table) => search(table, offset, path, best),
            DeValue::Array(array) => {
                for (i, element) in array.iter().enumerate() {
                    let element_path = format!("{path}[{i}]");
                    if element.span().contains(&offset) {
                        *best = Some(element_path.clone());
                    }
                    search_value(element, offset, &element_path, best);
                }
            }
            _ => {}
        }
    }
    let root = DeTable::parse(text).ok()?;
    let mut best = None;
    search(root.get_ref(), offset, "", &mut best);
    best
}

/// Parses `text` as `T` and validates it, with errors naming `source_name`, line and field.
pub fn from_toml_str<T, V>(text: &str, source_name: &str, validate: V) -> Result<T, ConfigError>
where
    T: DeserializeOwned,
    V: FnOnce(&T) -> Result<(), FieldError>,
{
    let value: T = toml::from_str(text).map_err(|e| {
        // serde reports a field missing from the document's top level with an empty span at
        // its start, which points at no line or key (inside a table the span is the table's);
        // such an error names neither, and says where the field is missing
        let offset = e.span().filter(|s| !s.is_empty()).map(|s| s.start);
        let mut message = e.message().trim().to_owned();
        if offset.is_none() && message.starts_with("missing field") {
            message.push_str(" at the top level");
        }
        ConfigError {
            source_name: source_name.to_owned(),
            line: offset.map(|o| line_of_offset(text, o)),
            field: offset.and_then(|o| field_at_offset(text, o)),
            message,
            kind: ConfigErrorKind::Parse,
            io: None,
        }
    })?;
    validate(&value).map_err(|e| ConfigError::invalid(text, source_name, e))?;
    Ok(value)
}

/// Reads the file at `path` and hands it to [`from_toml_str`] under its displayed name.
pub fn load_toml<T, V>(path: &Path, validate: V) -> Result<T, ConfigError>
where
    T: DeserializeOwned,
    V: FnOnce(&T) -> Result<(), FieldError>,
{
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ConfigError::io_error(&name, e))?;
    from_toml_str(&text, &name, validate)
}

/// Checks for validation: each returns a [`FieldError`] with a message in the house style.
pub mod check {
    use super::FieldError;

    /// `value` is finite and `> 0`.
    pub fn positive(field: &str, value: f64) -> Result<(), FieldError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(FieldError::new(field, format!("must be positive, got {value}")))
        }
    }

    /// `value` is finite and `>= 0`.
    pub fn non_negative(field: &str, value: f64) -> Result<(), FieldError> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(FieldError::new(field, format!("must be non-negative, got {value}")))
        }
    }

    /// `value` is finite.
    pub fn finite(field: &str, value: f64) -> Result<(), FieldError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(FieldError::new(field, format!("must be finite, got {value}")))
        }
    }

    /// An integer `value >= min`.
    pub fn at_least(field: &str, value: u64, min: u64) -> Result<(), FieldError> {
        if value >= min {
            Ok(())
        } else {
            Err(FieldError::new(field, format!("must be at least {min}, got {value}")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_find_their_lines() {
        let text = "a = 1\n[b]\nc = 2\nlist = [\n  { x = 1 },\n  { x = 2 },\n]\n";
        assert_eq!(line_of_field(text, "a"), Some(1));
        assert_eq!(line_of_field(text, "b"), Some(2));
        assert_eq!(line_of_field(text, "b.c"), Some(3));
        assert_eq!(line_of_field(text, "b.list[1].x"), Some(6));
        assert_eq!(line_of_field(text, "b.list[0]"), Some(5));
        // a missing tail falls back to the deepest part that exists
        assert_eq!(line_of_field(text, "b.nothing"), Some(2));
        assert_eq!(line_of_field(text, "zzz"), None);
        assert_eq!(field_at_offset(text, text.find("c =").unwrap()).as_deref(), Some("b.c"));
        let x2 = text.rfind("x = 2").unwrap() + 4;
        assert_eq!(field_at_offset(text, x2).as_deref(), Some("b.list[1].x"));
    }

    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct Inner {
        x: f64,
        y: f64,
    }

    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct Outer {
        a: f64,
        b: f64,
        inner: Inner,
    }

    #[test]
    fn missing_fields_name_the_table_or_the_top_level() {
        let load = |text: &str| from_toml_str::<Outer, _>(text, "c.toml", |_| Ok(())).unwrap_err();
        // top level: no line, no field (whatever key or comment comes first)
        for text in [
            "a = 1\n[inner]\nx = 1\ny = 2\n",
            "# c\nb = 1\n[inner]\nx = 1\ny = 2\n",
            "[inner]\nx = 1\ny = 2\n",
        ] {
            let e = load(text);
            assert_eq!((e.line, e.field.as_deref()), (None, None), "{text:?}: {e}");
            assert!(e.to_string().starts_with("c.toml: missing field `"), "{e}");
            assert!(e.to_string().ends_with("` at the top level"), "{e}");
        }
        // in a table (a header or an inline table): its line and name
        let e = load("a = 1\nb = 2\n[inner]\nx = 1\n");
        assert_eq!(e.to_string(), "c.toml:3: inner: missing field `y`");
        let e = load("a = 1\nb = 2\ninner = { x = 1 }\n");
        assert_eq!(e.to_string(), "c.toml:3: inner: missing field `y`");
    }

    #[test]
    fn line_of_offset_counts_newlines() {
        assert_eq!(line_of_offset("abc", 0), 1);
        assert_eq!(line_of_offset("a\nb\nc", 4), 3);
        assert_eq!(line_of_offset("a\n", 100), 2);
    }
}
