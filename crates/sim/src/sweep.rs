//! Stand design sweeps: which candidate stands meet a rate-accuracy specification.
//!
//! A grid maps stand-profile field paths (`gyro.sigma`, `encoder.interpolation`,
//! `encoder.harmonics[0].amplitude_arcsec`, ...) to lists of values; the product of the lists is
//! the set of candidate stands. Each candidate is the base profile with those fields set: the
//! profile is serialized to a [`toml::Value`], each path is set (a path the profile does not
//! have is refused), and the value is deserialized and validated
//! ([`StandProfile::validate`]), so a value the profile refuses is refused before anything
//! runs, naming the field.
//!
//! A sweep runs, for each candidate, scenario, window and rate, one point of the study of
//! [`crate::experiment`] (`trials` windows through the pipeline) and keeps the fused estimate's
//! RMS error and 95 % coverage, the bound (the study's `crlb` row) and each sensor's ML RMS
//! error. With a specification (an allowed fused RMS error per window and rate) each row says
//! whether it holds, and a candidate meets the specification when every one of its rows does.
//!
//! Determinism: a point is a task of its own. Its seed is derived from the run seed and its
//! coordinates (the candidate's whole profile as TOML, the scenario's name, the window's and
//! the rate's bits: [`point_seed`]), never from its position in a queue, and the point is run
//! by [`run_study_calibrated`] restricted to it with that seed and the candidate's calibration
//! in that scenario, identified once from a seed of its own ([`calibration_seed`]: the
//! candidate and the scenario), whichever task needs it. The table is
//! assembled in coordinate order ([`SweepResult::from_points`]), so a seed gives the same
//! table bit for bit whatever executes the points (rayon here, or a Dask cluster through the
//! Python package) and in whatever order they finish. The same candidate in a larger grid,
//! or a rate in a longer sweep, keeps its numbers.
//!
//! The grid file (`ratefuse sweep GRID.toml`):
//!
//! ```toml
//! stand = "default.toml"   # a profile file (relative to this file), or an inline table;
//!                          # the built-in default if absent
//! trials = 200             # windows per point (default 1000)
//! seed = 20190301          # run seed (default 20190301)
//! scenarios = ["with_systematic"]      # default both
//! windows_s = [0.1, 0.01]              # default 1, 0.1, 0.01
//! rates_deg_s = [0.001, 0.1, 10, 1000] # default the study's 13 rates
//!
//! [grid]
//! gyro.sigma = [1.0e-5, 2.0e-5, 4.0e-5]
//! encoder.interpolation = [8, 32]
//!
//! [[spec]]                 # allowed fused RMS error: absolute_deg_s + relative * rate
//! absolute_deg_s = 1.0e-3
//! relative = 1.0e-4
//! [[spec]]                 # or, for one window, one limit per rate (nan: none)
//! window_s = 0.01
//! max_rms_deg_s = [0.01, 0.01, 0.01, 0.5]
//! ```
//!
//! Axes are taken in the order of their paths (sorted: a TOML table has no order) and the
//! candidates number the product with the last axis varying fastest.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::calibration::Calibration;
use crate::config::{self, ConfigError, FieldError, check};
use crate::experiment::{StudyConfig, run_study_calibrated, scenario_name, study_calibration};
use crate::plot::{Figure, Panel, Series};
use crate::profile::StandProfile;
use crate::rng::splitmix64;
use crate::stand::Scenario;

/// Most candidates a grid may have.
pub const MAX_CANDIDATES: usize = 1_000_000;

/// One axis of a grid: a field path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The field path, e.g. `gyro.sigma` or `encoder.harmonics[0].amplitude_arcsec`.
    pub path: String,
    /// Its values, as the profile holds them (after a round trip through the profile, so an
    /// integer given for a float field is a float here).
    pub values: Vec<toml::Value>,
}

/// What a sweep runs besides the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// Scenarios.
    pub scenarios: Vec<Scenario>,
    /// Window lengths, s.
    pub windows_s: Vec<f64>,
    /// Rates, deg/s.
    pub rates_deg_s: Vec<f64>,
    /// Windows per point.
    pub trials: usize,
    /// Run seed.
    pub seed: u64,
    /// Duration of the tangential run-up, s.
    pub runup_s: f64,
}

impl Default for SweepSettings {
    /// The study's: both scenarios, windows 1, 0.1, 0.01 s, 13 rates from 1e-3 to 1e3 deg/s,
    /// 1000 windows per point, seed 20190301.
    fn default() -> Self {
        let full = StudyConfig::full(crate::defaults::TRIALS, crate::defaults::SEED);
        Self {
            scenarios: full.scenarios,
            windows_s: full.windows_s,
            rates_deg_s: full.rates_deg_s,
            trials: full.trials,
            seed: full.seed,
            runup_s: full.runup_s,
        }
    }
}

/// A validated sweep: the base profile, the axes, every candidate profile, the settings, and
/// the specification as a `[window][rate]` table of allowed fused RMS errors (deg/s; NaN where
/// there is no limit). Two plans are equal when every field is, the specification's floats
/// bit for bit (NaN equal to NaN).
#[derive(Clone, Debug)]
pub struct SweepPlan {
    /// The profile the grid modifies.
    pub base: StandProfile,
    /// The axes, sorted by path.
    pub axes: Vec<Axis>,
    /// The candidates' profiles, in candidate order.
    pub candidates: Vec<StandProfile>,
    /// Scenarios, windows, rates, trials, seed.
    pub settings: SweepSettings,
    /// Allowed fused RMS error, deg/s, `[window][rate]`; NaN: no limit.
    pub spec: Option<Vec<Vec<f64>>>,
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

impl PartialEq for SweepPlan {
    fn eq(&self, other: &Self) -> bool {
        let spec = match (&self.spec, &other.spec) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same_bits(x, y))
            }
            _ => false,
        };
        spec && self.base == other.base
            && self.axes == other.axes
            && self.candidates == other.candidates
            && self.settings == other.settings
    }
}

/// One step of a field path.
#[derive(Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `a.b[2].c` as `Key(a), Key(b), Index(2), Key(c)`; `None` for a malformed path.
fn steps(path: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if name.is_empty() {
            return None;
        }
        out.push(Step::Key(name));
        if part.contains('[') {
            loop {
                let (index, after) = rest.split_once(']')?;
                out.push(Step::Index(index.parse().ok()?));
                if after.is_empty() {
                    break;
                }
                rest = after.strip_prefix('[')?;
            }
        }
    }
    Some(out)
}

/// The value at `path` in `root`, for writing.
fn slot<'a>(root: &'a mut toml::Value, path: &str) -> Result<&'a mut toml::Value, String> {
    let steps = steps(path).ok_or_else(|| "is not a field path (a.b or a.b[0].c)".to_owned())?;
    let mut at = root;
    let mut walked = String::new();
    for step in steps {
        at = match step {
            Step::Key(k) => {
                if !walked.is_empty() {
                    walked.push('.');
                }
                walked.push_str(k);
                match at {
                    toml::Value::Table(t) => t
                        .get_mut(k)
                        .ok_or_else(|| format!("unknown field `{walked}` of the stand profile"))?,
                    _ => return Err(format!("`{walked}`: the stand profile has no such field")),
                }
            }
            Step::Index(i) => {
                let _ = write!(walked, "[{i}]");
                match at {
                    toml::Value::Array(a) => {
                        let n = a.len();
                        a.get_mut(i).ok_or_else(|| {
                            format!("`{walked}`: the stand profile's list has {n} entries")
                        })?
                    }
                    _ => return Err(format!("`{walked}`: not a list in the stand profile")),
                }
            }
        };
    }
    Ok(at)
}

/// The value at `path` in `root`.
fn value_at(root: &toml::Value, path: &str) -> Option<toml::Value> {
    let mut at = root;
    for step in steps(path)? {
        at = match step {
            Step::Key(k) => at.as_table()?.get(k)?,
            Step::Index(i) => at.as_array()?.get(i)?,
        };
    }
    Some(at.clone())
}

/// A value in messages: TOML's own text.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("{s:?}"),
        toml::Value::Float(x) => x.to_string(),
        other => other.to_string(),
    }
}

/// The profile `base` with `assignments` (path, value) set, deserialized and validated.
///
/// # Errors
/// A [`FieldError`] whose field is `grid.PATH`: an unknown path, a value of the wrong type, or
/// one [`StandProfile::validate`] refuses (the message then names the field it refused).
pub fn apply(
    base: &StandProfile,
    assignments: &[(&str, &toml::Value)],
) -> Result<StandProfile, FieldError> {
    let mut root = toml::Value::try_from(base)
        .map_err(|e| FieldError::new("stand", format!("cannot be written as TOML: {e}")))?;
    for &(path, value) in assignments {
        let at = slot(&mut root, path).map_err(|m| FieldError::new(format!("grid.{path}"), m))?;
        *at = value.clone();
    }
    let what = || {
        assignments
            .iter()
            .map(|(p, v)| format!("{p} = {}", value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let first = assignments.first().map_or("grid", |a| a.0);
    let profile: StandProfile = root.try_into().map_err(|e: toml::de::Error| {
        FieldError::new(format!("grid.{first}"), format!("{}: {}", what(), e.message().trim()))
    })?;
    profile.validate().map_err(|e| {
        let field = if assignments.iter().any(|(p, _)| *p == e.field) {
            format!("grid.{}", e.field)
        } else {
            format!("grid.{first}")
        };
        FieldError::new(field, format!("{}: the profile refuses it: {e}", what()))
    })?;
    Ok(profile)
}

impl SweepPlan {
    /// Validates the grid against `base` and builds every candidate: each path must be a field
    /// of the profile, each value one it accepts on its own, and each combination one it
    /// accepts (checked in that order, so the first error names the field and value at
    /// fault). `spec` is `[window][rate]` (NaN: no limit). Nothing runs here.
    ///
    /// # Errors
    /// A [`FieldError`] naming `grid.PATH`, `spec`, or the setting at fault.
    pub fn new(
        base: StandProfile,
        mut axes: Vec<Axis>,
        settings: SweepSettings,
        spec: Option<Vec<Vec<f64>>>,
    ) -> Result<Self, FieldError> {
        base.validate().map_err(|e| FieldError::new(format!("stand.{}", e.field), e.message))?;
        check_settings(&settings)?;
        axes.sort_by(|a, b| a.path.cmp(&b.path));
        let mut seen = BTreeSet::new();
        let mut count: usize = 1;
        for axis in &mut axes {
            let field = format!("grid.{}", axis.path);
            if !seen.insert(axis.path.clone()) {
                return Err(FieldError::new(field, "is given twice"));
            }
            if axis.values.is_empty() {
                return Err(FieldError::new(field, "must list at least one value"));
            }
            // each value on its own, written back as the profile holds it
            for v in &mut axis.values {
                let p = apply(&base, &[(&axis.path, v)])?;
                let back = toml::Value::try_from(&p).ok().and_then(|t| value_at(&t, &axis.path));
                if let Some(back) = back {
                    *v = back;
                }
            }
            count =
                count.checked_mul(axis.values.len()).filter(|&n| n <= MAX_CANDIDATES).ok_or_else(
                    || FieldError::new("grid", format!("more than {MAX_CANDIDATES} candidates")),
                )?;
        }
        let mut candidates = Vec::with_capacity(count);
        for c in 0..count {
            let values = candidate_values(&axes, c);
            let assignments: Vec<(&str, &toml::Value)> =
                axes.iter().map(|a| a.path.as_str()).zip(values).collect();
            candidates.push(apply(&base, &assignments)?);
        }
        if let Some(s) = &spec {
            check_spec(s, &settings)?;
        }
        Ok(Self { base, axes, candidates, settings, spec })
    }

    /// The values of candidate `c`, one per axis.
    pub fn values(&self, c: usize) -> Vec<&toml::Value> {
        candidate_values(&self.axes, c)
    }

    /// `path = value, ...` of candidate `c` (`base` for a grid without axes).
    pub fn label(&self, c: usize) -> String {
        if self.axes.is_empty() {
            return "base".to_owned();
        }
        self.axes
            .iter()
            .zip(self.values(c))
            .map(|(a, v)| format!("{} = {}", a.path, value_text(v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Every point's coordinates `(candidate, scenario, window, rate)`, in table order.
    pub fn points(&self) -> Vec<[usize; 4]> {
        let s = &self.settings;
        let mut out = Vec::with_capacity(
            self.candidates.len() * s.scenarios.len() * s.windows_s.len() * s.rates_deg_s.len(),
        );
        for c in 0..self.candidates.len() {
            for si in 0..s.scenarios.len() {
                for wi in 0..s.windows_s.len() {
                    for ri in 0..s.rates_deg_s.len() {
                        out.push([c, si, wi, ri]);
                    }
                }
            }
        }
        out
    }

    /// The allowed fused RMS error at window `wi`, rate `ri` (NaN: none).
    pub fn limit(&self, wi: usize, ri: usize) -> f64 {
        self.spec.as_ref().map_or(f64::NAN, |s| s[wi][ri])
    }

    /// Parses a grid file (the format in the module doc); `source_name` names it in errors
    /// and `dir` is where a `stand` path is looked up.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the file, the line where known, and the field (`grid.PATH`,
    /// `spec[i].FIELD`, a setting, or the stand file's own).
    pub fn from_toml_str(text: &str, source_name: &str, dir: &Path) -> Result<Self, ConfigError> {
        let file: GridFile = config::from_toml_str(text, source_name, |_| Ok(()))?;
        let invalid = |e: FieldError| ConfigError::invalid(text, source_name, e);
        let base = match file.stand {
            None => StandProfile::default(),
            Some(StandSource::Path(p)) => StandProfile::load(dir.join(p))?,
            Some(StandSource::Inline(p)) => *p,
        };
        let mut settings = SweepSettings::default();
        if let Some(t) = file.trials {
            settings.trials = t;
        }
        if let Some(s) = file.seed {
            settings.seed = s;
        }
        if let Some(r) = file.runup_s {
            settings.runup_s = r;
        }
        if let Some(w) = file.windows_s {
            settings.windows_s = w;
        }
        if let Some(r) = file.rates_deg_s {
            settings.rates_deg_s = r;
        }
        if let Some(names) = file.scenarios {
            settings.scenarios = names
                .iter()
                .enumerate()
                .map(|(i, n)| n.parse().map_err(|m| FieldError::new(format!("scenarios[{i}]"), m)))
                .collect::<Result<_, _>>()
                .map_err(invalid)?;
        }
        check_settings(&settings).map_err(invalid)?;
        let mut axes = Vec::new();
        flatten(&file.grid, "", &mut axes).map_err(invalid)?;
        let spec = match &file.spec {
            None => None,
            Some(rules) => Some(spec_table(rules, &settings).map_err(invalid)?),
        };
        Self::new(base, axes, settings, spec).map_err(invalid)
    }

    /// Loads a grid file.
    ///
    /// # Errors
    /// As [`SweepPlan::from_toml_str`], or the file cannot be read.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::io_error(&name, e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, &name, dir)
    }

    /// The plan as a grid file that [`SweepPlan::from_toml_str`] reads back to an equal plan
    /// (the stand inline, the specification one `max_rms_deg_s` list per window; floats
    /// exactly).
    ///
    /// # Errors
    /// A value TOML cannot hold.
    pub fn to_toml_string(&self) -> Result<String, String> {
        let s = &self.settings;
        let mut grid = toml::Table::new();
        for a in &self.axes {
            grid.insert(a.path.clone(), toml::Value::Array(a.values.clone()));
        }
        let spec = self.spec.as_ref().map(|t| {
            s.windows_s
                .iter()
                .zip(t)
                .map(|(&w, row)| SpecRule {
                    window_s: Some(w),
                    max_rms_deg_s: Some(row.clone()),
                    absolute_deg_s: None,
                    relative: None,
                })
                .collect()
        });
        let file = GridFile {
            stand: Some(StandSource::Inline(Box::new(self.base.clone()))),
            trials: Some(s.trials),
            seed: Some(s.seed),
            runup_s: Some(s.runup_s),
            scenarios: Some(s.scenarios.iter().map(|&x| scenario_name(x).to_owned()).collect()),
            windows_s: Some(s.windows_s.clone()),
            rates_deg_s: Some(s.rates_deg_s.clone()),
            // flat keys, written quoted (`"gyro.sigma" = [...]`): a path may hold `[i]`
            grid,
            spec,
        };
        toml::to_string(&file).map_err(|e| e.to_string())
    }
}

fn candidate_values(axes: &[Axis], mut c: usize) -> Vec<&toml::Value> {
    let mut out = vec![None; axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        let n = a.values.len();
        out[k] = Some(&a.values[c % n]);
        c /= n;
    }
    out.into_iter().flatten().collect()
}

fn check_settings(s: &SweepSettings) -> Result<(), FieldError> {
    if s.trials == 0 {
        return Err(FieldError::new("trials", "must be at least 1, got 0"));
    }
    for (name, list) in [("windows_s", &s.windows_s), ("rates_deg_s", &s.rates_deg_s)] {
        if list.is_empty() {
            return Err(FieldError::new(name, "must list at least one value"));
        }
        for (i, &x) in list.iter().enumerate() {
            check::positive(&format!("{name}[{i}]"), x)?;
            if list[..i].contains(&x) {
                return Err(FieldError::new(format!("{name}[{i}]"), format!("{x} is given twice")));
            }
        }
    }
    if s.scenarios.is_empty() {
        return Err(FieldError::new("scenarios", "must list at least one scenario"));
    }
    for (i, sc) in s.scenarios.iter().enumerate() {
        if s.scenarios[..i].contains(sc) {
            return Err(FieldError::new(
                format!("scenarios[{i}]"),
                format!("{} is given twice", scenario_name(*sc)),
            ));
        }
    }
    check::positive("runup_s", s.runup_s)
}

fn check_spec(spec: &[Vec<f64>], s: &SweepSettings) -> Result<(), FieldError> {
    if spec.len() != s.windows_s.len() {
        return Err(FieldError::new(
            "spec",
            format!("needs one row per window ({}), got {}", s.windows_s.len(), spec.len()),
        ));
    }
    for (wi, row) in spec.iter().enumerate() {
        if row.len() != s.rates_deg_s.len() {
            return Err(FieldError::new(
                format!("spec[{wi}]"),
                format!("needs one limit per rate ({}), got {}", s.rates_deg_s.len(), row.len()),
            ));
        }
        for (ri, &x) in row.iter().enumerate() {
            if !x.is_nan() {
                check::positive(&format!("spec[{wi}][{ri}]"), x)?;
            }
        }
    }
    Ok(())
}

/// Where the base profile comes from in a grid file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
enum StandSource {
    Path(PathBuf),
    Inline(Box<StandProfile>),
}

/// One rule of a grid file's specification.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecRule {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    window_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    absolute_deg_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    relative: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_rms_deg_s: Option<Vec<f64>>,
}

/// The grid file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    trials: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    runup_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scenarios: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    windows_s: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rates_deg_s: Option<Vec<f64>>,
    grid: toml::Table,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    spec: Option<Vec<SpecRule>>,
    // last: an inline table must follow the plain values in TOML
    #[serde(default, skip_serializing_if = "Option::is_none")]
    stand: Option<StandSource>,
}

/// The grid's axes: a list ends a path, a table goes one level down (`gyro.sigma = [...]` is
/// the table `gyro` holding `sigma`).
fn flatten(t: &toml::Table, prefix: &str, out: &mut Vec<Axis>) -> Result<(), FieldError> {
    for (k, v) in t {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Array(values) => out.push(Axis { path, values: values.clone() }),
            toml::Value::Table(inner) => flatten(inner, &path, out)?,
            other => {
                return Err(FieldError::new(
                    format!("grid.{path}"),
                    format!("must be a list of values, got {}", value_text(other)),
                ));
            }
        }
    }
    Ok(())
}

/// The specification rules as a `[window][rate]` table: a rule with `window_s` applies to that
/// window, one without to every window that has no rule of its own.
fn spec_table(rules: &[SpecRule], s: &SweepSettings) -> Result<Vec<Vec<f64>>, FieldError> {
    let mut general: Option<usize> = None;
    let mut by_window: Vec<Option<usize>> = vec![None; s.windows_s.len()];
    for (i, r) in rules.iter().enumerate() {
        let at = |f: &str| format!("spec[{i}].{f}");
        match (r.max_rms_deg_s.is_some(), r.absolute_deg_s.is_some() || r.relative.is_some()) {
            (true, true) => {
                return Err(FieldError::new(
                    format!("spec[{i}]"),
                    "give either max_rms_deg_s or absolute_deg_s and relative, not both",
                ));
            }
            (false, false) => {
                return Err(FieldError::new(
                    format!("spec[{i}]"),
                    "needs max_rms_deg_s, or absolute_deg_s and/or relative",
                ));
            }
            _ => {}
        }
        if let Some(list) = &r.max_rms_deg_s {
            if list.len() != s.rates_deg_s.len() {
                return Err(FieldError::new(
                    at("max_rms_deg_s"),
                    format!(
                        "needs one limit per rate ({}), got {}",
                        s.rates_deg_s.len(),
                        list.len()
                    ),
                ));
            }
            for (k, &x) in list.iter().enumerate() {
                if !x.is_nan() {
                    check::positive(&format!("spec[{i}].max_rms_deg_s[{k}]"), x)?;
                }
            }
        }
        if let Some(a) = r.absolute_deg_s {
            check::non_negative(&at("absolute_deg_s"), a)?;
        }
        if let Some(x) = r.relative {
            check::non_negative(&at("relative"), x)?;
        }
        if r.absolute_deg_s.unwrap_or(0.0) + r.relative.unwrap_or(0.0) == 0.0
            && r.max_rms_deg_s.is_none()
        {
            return Err(FieldError::new(format!("spec[{i}]"), "allows no error at all"));
        }
        match r.window_s {
            None => {
                if general.replace(i).is_some() {
                    return Err(FieldError::new(
                        format!("spec[{i}]"),
                        "a second rule without window_s",
                    ));
                }
            }
            Some(w) => {
                let wi = s.windows_s.iter().position(|&x| x == w).ok_or_else(|| {
                    FieldError::new(at("window_s"), format!("{w} is not one of windows_s"))
                })?;
                if by_window[wi].replace(i).is_some() {
                    return Err(FieldError::new(
                        at("window_s"),
                        format!("a second rule for window {w}"),
                    ));
                }
            }
        }
    }
    Ok(by_window
        .iter()
        .map(|own| {
            let rule = own.or(general).map(|i| &rules[i]);
            s.rates_deg_s
                .iter()
                .enumerate()
                .map(|(ri, &rate)| match rule {
                    None => f64::NAN,
                    Some(r) => match &r.max_rms_deg_s {
                        Some(list) => list[ri],
                        None => r.absolute_deg_s.unwrap_or(0.0) + r.relative.unwrap_or(0.0) * rate,
                    },
                })
                .collect()
        })
        .collect())
}

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
}

/// The seed of a point, from the run seed and the point's coordinates: the candidate's whole
/// profile (its TOML text), the scenario's name, and the window's and the rate's bits.
pub fn point_seed(
    seed: u64,
    candidate: &StandProfile,
    scenario: Scenario,
    window_s: f64,
    rate_deg_s: f64,
) -> u64 {
    let mut h = splitmix64(seed ^ 0x5EE9_0019);
    h = splitmix64(h ^ fnv1a(candidate.to_toml_string().as_bytes()));
    h = splitmix64(h ^ fnv1a(scenario_name(scenario).as_bytes()));
    h = splitmix64(h ^ window_s.to_bits());
    splitmix64(h ^ rate_deg_s.to_bits())
}

/// One point of a sweep: its coordinates, its seed and what it measured (deg/s). Two points
/// are equal when every field is, the floats bit for bit (NaN equal to NaN).
#[derive(Clone, Copy, Debug)]
pub struct PointResult {
    /// Candidate index.
    pub candidate: usize,
    /// Scenario index (into the settings' scenarios).
    pub scenario: usize,
    /// Window index.
    pub window: usize,
    /// Rate index.
    pub rate: usize,
    /// The point's seed ([`point_seed`]).
    pub seed: u64,
    /// ML fusion's RMS error.
    pub fused_rms_deg_s: f64,
    /// ML fusion's 95 % coverage.
    pub fused_coverage95: f64,
    /// The bound (the study's `crlb` row).
    pub crlb_deg_s: f64,
    /// The gyro's ML RMS error.
    pub gyro_rms_deg_s: f64,
    /// The encoder's ML RMS error.
    pub encoder_rms_deg_s: f64,
    /// The centripetal accelerometer's ML RMS error.
    pub centripetal_rms_deg_s: f64,
    /// The tangential accelerometer's RMS error after its run-up (ML).
    pub tangential_rms_deg_s: f64,
    /// Trials that gave a fused estimate.
    pub n: usize,
}

/// The seed of a candidate's calibration in a scenario (shared by all its points), from the
/// run seed, the candidate's profile and the scenario's name.
pub fn calibration_seed(seed: u64, candidate: &StandProfile, scenario: Scenario) -> u64 {
    let mut h = splitmix64(seed ^ 0xCA1_0019);
    h = splitmix64(h ^ fnv1a(candidate.to_toml_string().as_bytes()));
    splitmix64(h ^ fnv1a(scenario_name(scenario).as_bytes()))
}

/// Candidate `c`'s calibration in scenario `si`: [`study_calibration`] with
/// [`calibration_seed`] (one encoder-mixture identification, the costly part of a point).
///
/// # Errors
/// A coordinate out of range, or the calibration's message.
pub fn candidate_calibration(plan: &SweepPlan, c: usize, si: usize) -> Result<Calibration, String> {
    let (Some(profile), Some(&scenario)) =
        (plan.candidates.get(c), plan.settings.scenarios.get(si))
    else {
        return Err(format!("candidate {c}, scenario {si} is outside the sweep"));
    };
    study_calibration(profile, scenario, calibration_seed(plan.settings.seed, profile, scenario))
        .map_err(|e| format!("candidate {c} ({}): calibration: {e}", plan.label(c)))
}

impl PointResult {
    fn floats(&self) -> [f64; 7] {
        [
            self.fused_rms_deg_s,
            self.fused_coverage95,
            self.crlb_deg_s,
            self.gyro_rms_deg_s,
            self.encoder_rms_deg_s,
            self.centripetal_rms_deg_s,
            self.tangential_rms_deg_s,
        ]
    }
}

impl PartialEq for PointResult {
    fn eq(&self, o: &Self) -> bool {
        [self.candidate, self.scenario, self.window, self.rate, self.n]
            == [o.candidate, o.scenario, o.window, o.rate, o.n]
            && self.seed == o.seed
            && same_bits(&self.floats(), &o.floats())
    }
}

/// Runs one point with the candidate's calibration in that scenario
/// ([`candidate_calibration`]): [`run_study_calibrated`] on the candidate's profile, restricted
/// to this scenario, window and rate, with the point's own seed.
///
/// # Errors
/// A coordinate out of range, or the study's message.
pub fn run_point(
    plan: &SweepPlan,
    at: [usize; 4],
    calibration: &Calibration,
) -> Result<PointResult, String> {
    let [c, si, wi, ri] = at;
    let s = &plan.settings;
    let (Some(profile), Some(&scenario), Some(&window), Some(&rate)) =
        (plan.candidates.get(c), s.scenarios.get(si), s.windows_s.get(wi), s.rates_deg_s.get(ri))
    else {
        return Err(format!("point {at:?} is outside the sweep"));
    };
    let seed = point_seed(s.seed, profile, scenario, window, rate);
    let cfg = StudyConfig {
        trials: s.trials,
        seed,
        rates_deg_s: vec![rate],
        windows_s: vec![window],
        runup_s: s.runup_s,
        scenarios: vec![scenario],
    };
    let study = run_study_calibrated(profile, &cfg, std::slice::from_ref(calibration), &|| {})
        .map_err(|e| format!("candidate {c} ({}): {e}", plan.label(c)))?;
    let method = |m: &str| study.methods.iter().find(|r| r.method == m);
    let sensor = |k: &str, e: &str| {
        study
            .sensors
            .iter()
            .find(|r| r.sensor == k && r.estimator == e)
            .map_or(f64::NAN, |r| r.rms_error_deg_s)
    };
    let fused = method("ml_fusion");
    Ok(PointResult {
        candidate: c,
        scenario: si,
        window: wi,
        rate: ri,
        seed,
        fused_rms_deg_s: fused.map_or(f64::NAN, |r| r.rms_error_deg_s),
        fused_coverage95: fused.map_or(f64::NAN, |r| r.coverage95),
        crlb_deg_s: method("crlb").map_or(f64::NAN, |r| r.rms_error_deg_s),
        gyro_rms_deg_s: sensor("gyro", "ml"),
        encoder_rms_deg_s: sensor("encoder", "ml"),
        centripetal_rms_deg_s: sensor("centripetal", "ml"),
        tangential_rms_deg_s: sensor("tangential", "ml_runup"),
        n: fused.map_or(0, |r| r.n),
    })
}

/// Runs points `(window, rate)` of candidate `c` in scenario `si`, in parallel, with the given
/// calibration or (`None`) its own ([`candidate_calibration`]): one task of an executor.
/// `progress` is called once per finished point.
///
/// # Errors
/// The first point's error, in the order given.
pub fn run_points(
    plan: &SweepPlan,
    c: usize,
    si: usize,
    points: &[(usize, usize)],
    calibration: Option<&Calibration>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<PointResult>, String> {
    let own;
    let cal = if let Some(cal) = calibration {
        cal
    } else {
        own = candidate_calibration(plan, c, si)?;
        &own
    };
    points
        .par_iter()
        .map(|&(wi, ri)| {
            let r = run_point(plan, [c, si, wi, ri], cal);
            progress();
            r
        })
        .collect()
}

/// Runs every point with rayon: one task per (candidate, scenario), each calibrating once and
/// running its points in parallel; `progress` is called once per finished point.
///
/// # Errors
/// The first task's error, in table order.
pub fn run_local(plan: &SweepPlan, progress: &(dyn Fn() + Sync)) -> Result<SweepResult, String> {
    let s = &plan.settings;
    let all: Vec<(usize, usize)> = (0..s.windows_s.len())
        .flat_map(|wi| (0..s.rates_deg_s.len()).map(move |ri| (wi, ri)))
        .collect();
    let groups: Vec<(usize, usize)> = (0..plan.candidates.len())
        .flat_map(|c| (0..s.scenarios.len()).map(move |si| (c, si)))
        .collect();
    let points: Vec<Vec<PointResult>> = groups
        .into_par_iter()
        .map(|(c, si)| run_points(plan, c, si, &all, None, progress))
        .collect::<Result<_, _>>()?;
    SweepResult::from_points(plan.clone(), points.into_iter().flatten().collect())
}

/// A finished sweep: the plan and one result per point, in table order.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepResult {
    /// What was run.
    pub plan: SweepPlan,
    /// One per point, in [`SweepPlan::points`] order.
    pub points: Vec<PointResult>,
}

/// The columns of the sweep table after the candidate's axes (one column per axis path).
pub const SWEEP_COLUMNS: &[&str] = &[
    "scenario",
    "window_s",
    "rate_deg_s",
    "fused_rms_deg_s",
    "fused_coverage95",
    "crlb_deg_s",
    "gyro_rms_deg_s",
    "encoder_rms_deg_s",
    "centripetal_rms_deg_s",
    "tangential_rms_deg_s",
    "n",
    "spec_deg_s",
    "meets_spec",
    "seed",
];

impl SweepResult {
    /// Puts points that finished in any order into table order, and checks that every point
    /// is there exactly once.
    ///
    /// # Errors
    /// A point outside the sweep, twice, or missing.
    pub fn from_points(plan: SweepPlan, mut points: Vec<PointResult>) -> Result<Self, String> {
        let s = &plan.settings;
        let dims =
            [plan.candidates.len(), s.scenarios.len(), s.windows_s.len(), s.rates_deg_s.len()];
        let index = |p: &PointResult| {
            let at = [p.candidate, p.scenario, p.window, p.rate];
            if at.iter().zip(&dims).any(|(a, d)| a >= d) {
                return Err(format!("point {at:?} is outside the sweep {dims:?}"));
            }
            Ok(((at[0] * dims[1] + at[1]) * dims[2] + at[2]) * dims[3] + at[3])
        };
        let total = dims.iter().product::<usize>();
        let mut keyed = Vec::with_capacity(points.len());
        for p in points.drain(..) {
            keyed.push((index(&p)?, p));
        }
        keyed.sort_by_key(|k| k.0);
        for (i, (k, _)) in keyed.iter().enumerate() {
            if *k != i {
                let what = if *k < i { "given twice" } else { "missing" };
                let at = if *k < i { *k } else { i };
                return Err(format!("point {at} of {total} is {what}"));
            }
        }
        if keyed.len() != total {
            return Err(format!("{} of {total} points are missing", total - keyed.len()));
        }
        Ok(Self { plan, points: keyed.into_iter().map(|k| k.1).collect() })
    }

    /// Whether point `p` meets the specification (true where there is no limit).
    pub fn meets(&self, p: &PointResult) -> bool {
        let limit = self.plan.limit(p.window, p.rate);
        limit.is_nan() || p.fused_rms_deg_s <= limit
    }

    /// The candidates that meet the specification at every point (all of them without one).
    pub fn passing(&self) -> Vec<usize> {
        let mut ok = vec![true; self.plan.candidates.len()];
        for p in &self.points {
            ok[p.candidate] &= self.meets(p);
        }
        ok.iter().enumerate().filter(|(_, b)| **b).map(|(i, _)| i).collect()
    }

    /// The largest ratio of fused RMS error to its limit over a candidate's points (below 1:
    /// it meets the specification; NaN without one).
    pub fn worst_margin(&self, c: usize) -> f64 {
        self.points
            .iter()
            .filter(|p| p.candidate == c)
            .map(|p| p.fused_rms_deg_s / self.plan.limit(p.window, p.rate))
            .filter(|x| !x.is_nan())
            .fold(f64::NAN, f64::max)
    }

    /// The table as CSV: `candidate`, one column per axis path, then [`SWEEP_COLUMNS`].
    pub fn csv(&self) -> String {
        let mut s = String::from("candidate");
        for a in &self.plan.axes {
            let _ = write!(s, ",{}", a.path);
        }
        for c in SWEEP_COLUMNS {
            let _ = write!(s, ",{c}");
        }
        s.push('\n');
        let st = &self.plan.settings;
        for p in &self.points {
            let _ = write!(s, "{}", p.candidate);
            for v in self.plan.values(p.candidate) {
                let text = value_text(v);
                if text.contains([',', '"']) {
                    let _ = write!(s, ",\"{}\"", text.replace('"', "\"\""));
                } else {
                    let _ = write!(s, ",{text}");
                }
            }
            let _ = writeln!(
                s,
                ",{},{},{:.6e},{:.6e},{:.4},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{:.6e},{},{}",
                scenario_name(st.scenarios[p.scenario]),
                st.windows_s[p.window],
                st.rates_deg_s[p.rate],
                p.fused_rms_deg_s,
                p.fused_coverage95,
                p.crlb_deg_s,
                p.gyro_rms_deg_s,
                p.encoder_rms_deg_s,
                p.centripetal_rms_deg_s,
                p.tangential_rms_deg_s,
                p.n,
                self.plan.limit(p.window, p.rate),
                u8::from(self.meets(p)),
                p.seed,
            );
        }
        s
    }

    /// Achieved fused RMS error against rate, one panel per (scenario, window), one line per
    /// candidate (solid with markers: meets the specification everywhere; dashed: not), the
    /// specification black and dashed. Beyond 12 candidates only those that pass are drawn
    /// (at most 12).
    pub fn figure(&self) -> Figure {
        let plan = &self.plan;
        let st = &plan.settings;
        let passing = self.passing();
        let n = plan.candidates.len();
        let drawn: Vec<usize> =
            if n <= 12 { (0..n).collect() } else { passing.iter().copied().take(12).collect() };
        let mut panels = Vec::new();
        for (si, &sc) in st.scenarios.iter().enumerate() {
            for (wi, &w) in st.windows_s.iter().enumerate() {
                let mut series = Vec::new();
                for (k, &c) in drawn.iter().enumerate() {
                    let ok = passing.contains(&c);
                    series.push(Series {
                        label: format!(
                            "c{c} {}{}",
                            plan.label(c),
                            if ok { " (meets spec)" } else { "" }
                        ),
                        points: self
                            .points
                            .iter()
                            .filter(|p| p.candidate == c && p.scenario == si && p.window == wi)
                            .map(|p| (st.rates_deg_s[p.rate], p.fused_rms_deg_s))
                            .collect(),
                        color: if k >= 8 { k + 1 } else { k },
                        dashed: !ok,
                    });
                }
                if plan.spec.is_some() {
                    series.push(Series {
                        label: "spec".into(),
                        points: (0..st.rates_deg_s.len())
                            .map(|ri| (st.rates_deg_s[ri], plan.limit(wi, ri)))
                            .collect(),
                        color: 8,
                        dashed: true,
                    });
                }
                panels.push(Panel { title: format!("{}, T = {w} s", scenario_name(sc)), series });
            }
        }
        Figure {
            title: "Sweep: fused RMS rate error per candidate".into(),
            x_label: "rate, deg/s".into(),
            y_label: "fused RMS error, deg/s".into(),
            rows: st.scenarios.len(),
            cols: st.windows_s.len(),
            panels,
        }
    }

    /// The short summary (Markdown): what ran, each candidate's values and worst margin, and
    /// which candidates meet the specification.
    pub fn summary_md(&self, command: &str, elapsed_s: f64) -> String {
        let plan = &self.plan;
        let st = &plan.settings;
        let mut s = String::from("# Stand design sweep\n\n");
        let _ = writeln!(s, "Command: `{command}`\n");
        let _ = writeln!(
            s,
            "{} candidates x {} scenarios x {} windows x {} rates = {} points, {} windows each, \
             seed {}, in {elapsed_s:.1} s.\n",
            plan.candidates.len(),
            st.scenarios.len(),
            st.windows_s.len(),
            st.rates_deg_s.len(),
            self.points.len(),
            st.trials,
            st.seed,
        );
        let passing = self.passing();
        if plan.spec.is_none() {
            s.push_str(
                "No specification was given: every candidate is listed, none is judged.\n\n",
            );
        }
        s.push_str("| candidate | values | worst fused RMS / spec | meets spec |\n");
        s.push_str("| --- | --- | --- | --- |\n");
        for c in 0..plan.candidates.len() {
            let m = self.worst_margin(c);
            let margin = if m.is_nan() { "-".to_owned() } else { format!("{m:.3}") };
            let ok = if plan.spec.is_none() {
                "-"
            } else if passing.contains(&c) {
                "yes"
            } else {
                "no"
            };
            let _ = writeln!(s, "| c{c} | {} | {margin} | {ok} |", plan.label(c));
        }
        if plan.spec.is_some() {
            s.push('\n');
            if passing.is_empty() {
                s.push_str("No candidate meets the specification everywhere.\n");
            } else {
                let names: Vec<String> = passing.iter().map(|c| format!("c{c}")).collect();
                let _ = writeln!(
                    s,
                    "Meet the specification at every scenario, window and rate: {}.",
                    names.join(", ")
                );
            }
        }
        s
    }

    /// Writes `sweep.csv`, `sweep.png` and `summary.md` into `dir` (created if missing);
    /// nothing is left there if one of them fails.
    ///
    /// # Errors
    /// A message naming the file that could not be written.
    pub fn write_all(&self, summary: &str, dir: &Path) -> Result<(), String> {
        use crate::report::{Output, write_outputs};
        let st = &self.plan.settings;
        let (w, h) = (620 * st.windows_s.len() as u32, 480 * st.scenarios.len() as u32 + 40);
        write_outputs(
            dir,
            &[
                ("sweep.csv", Output::Text(&self.csv())),
                ("sweep.png", Output::Png(&self.figure(), w, h)),
                ("summary.md", Output::Text(summary)),
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_split_into_steps() {
        assert_eq!(steps("gyro.sigma"), Some(vec![Step::Key("gyro"), Step::Key("sigma")]));
        assert_eq!(
            steps("encoder.harmonics[1].order"),
            Some(vec![
                Step::Key("encoder"),
                Step::Key("harmonics"),
                Step::Index(1),
                Step::Key("order")
            ])
        );
        for bad in ["", "a..b", "a[x]", "a[1", "a[1]b", ".a"] {
            assert_eq!(steps(bad), None, "{bad}");
        }
    }

    #[test]
    fn candidates_count_with_the_last_axis_fastest() {
        let axes = vec![
            Axis { path: "a".into(), values: vec![1.into(), 2.into()] },
            Axis { path: "b".into(), values: vec![10.into(), 20.into(), 30.into()] },
        ];
        let v: Vec<(i64, i64)> = (0..6)
            .map(|c| {
                let x = candidate_values(&axes, c);
                (x[0].as_integer().unwrap(), x[1].as_integer().unwrap())
            })
            .collect();
        assert_eq!(v, [(1, 10), (1, 20), (1, 30), (2, 10), (2, 20), (2, 30)]);
    }

    #[test]
    fn apply_sets_fields_and_names_the_bad_ones() {
        let base = StandProfile::default();
        let p = apply(&base, &[("gyro.sigma", &toml::Value::Float(1e-5))]).unwrap();
        assert_eq!(p.gyro.sigma, 1e-5);
        assert_eq!(p.encoder, base.encoder);
        // an integer for a float field is the float
        let p = apply(&base, &[("radius", &toml::Value::Integer(1))]).unwrap();
        assert_eq!(p.radius, 1.0);
        let p = apply(&base, &[("encoder.harmonics[1].amplitude_arcsec", &0.4.into())]).unwrap();
        assert_eq!(p.encoder.harmonics[1].amplitude_arcsec, 0.4);

        let e = apply(&base, &[("gyro.sigmaa", &1.0.into())]).unwrap_err();
        assert_eq!(e.field, "grid.gyro.sigmaa");
        assert!(e.message.contains("unknown field `gyro.sigmaa`"), "{e}");
        let e = apply(&base, &[("encoder.harmonics[5].order", &1.into())]).unwrap_err();
        assert!(e.message.contains("has 2 entries"), "{e}");
        let e = apply(&base, &[("gyro.sigma", &(-1.0).into())]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "grid.gyro.sigma: gyro.sigma = -1: the profile refuses it: gyro.sigma: must be positive, got -1"
        );
        let e = apply(&base, &[("gyro.quantum", &"fine".into())]).unwrap_err();
        assert_eq!(e.field, "grid.gyro.quantum");
        assert!(e.message.contains("invalid type"), "{e}");
        // a combination refused for another field names the axis and the field refused
        let e = apply(&base, &[("gyro.quantum", &30.0.into())]).unwrap_err();
        assert_eq!(e.field, "grid.gyro.quantum");
        assert!(e.message.contains("gyro.range: must be at least the quantum 30"), "{e}");
    }

    #[test]
    fn seeds_depend_on_coordinates_only() {
        let p = StandProfile::default();
        let s = |p: &StandProfile, sc, w, r| point_seed(7, p, sc, w, r);
        let a = s(&p, Scenario::RandomOnly, 0.1, 1.0);
        assert_eq!(a, s(&p.clone(), Scenario::RandomOnly, 0.1, 1.0));
        let mut q = p.clone();
        q.gyro.sigma *= 2.0;
        let others = [
            s(&q, Scenario::RandomOnly, 0.1, 1.0),
            s(&p, Scenario::WithSystematic, 0.1, 1.0),
            s(&p, Scenario::RandomOnly, 0.01, 1.0),
            s(&p, Scenario::RandomOnly, 0.1, 10.0),
            point_seed(8, &p, Scenario::RandomOnly, 0.1, 1.0),
        ];
        assert!(others.iter().all(|&o| o != a), "{others:?}");
    }

    #[test]
    fn spec_rules_make_a_table() {
        let settings = SweepSettings {
            windows_s: vec![1.0, 0.1],
            rates_deg_s: vec![1.0, 100.0],
            ..SweepSettings::default()
        };
        let rule = |w, a, r, m: Option<Vec<f64>>| SpecRule {
            window_s: w,
            absolute_deg_s: a,
            relative: r,
            max_rms_deg_s: m,
        };
        let t = spec_table(
            &[
                rule(None, Some(0.01), Some(1e-3), None),
                rule(Some(0.1), None, None, Some(vec![0.5, f64::NAN])),
            ],
            &settings,
        )
        .unwrap();
        assert_eq!(t[0], [0.011, 0.11]);
        assert_eq!(t[1][0], 0.5);
        assert!(t[1][1].is_nan());
        let e = spec_table(&[rule(Some(0.5), Some(1.0), None, None)], &settings).unwrap_err();
        assert_eq!(e.field, "spec[0].window_s");
        let e = spec_table(&[rule(None, None, None, Some(vec![1.0]))], &settings).unwrap_err();
        assert_eq!(e.field, "spec[0].max_rms_deg_s");
        let e = spec_table(&[rule(None, Some(-1.0), None, None)], &settings).unwrap_err();
        assert_eq!(e.field, "spec[0].absolute_deg_s");
    }
}
