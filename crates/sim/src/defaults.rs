//! The defaults of `reproduce` and `estimate`, one definition for the command line
//! (`ratefuse reproduce`, `ratefuse estimate`) and Python (`ratefuse.reproduce`,
//! `ratefuse.estimate`, `ratefuse.Stream.replay`).
//!
//! With no calibration, `estimate` uses the study calibration
//! ([`study_calibration`]`(stand, scenario, `[`CALIBRATION_SEED`]`)`) of the scenario the
//! recording's metadata names ([`default_scenario`]): a recording of `ratefuse simulate`
//! records its scenario, and the calibration of the other scenario misstates its intervals
//! (issue #16: the encoder mixture identified with the periodic errors present is too narrow
//! on a `random_only` recording at low rates).

use crate::calibration::Calibration;
use crate::experiment::{StudyConfig, study_calibration};
use crate::profile::StandProfile;
use crate::recording::Recording;
use crate::stand::Scenario;

/// Windows per point of the full study.
pub const TRIALS: usize = 1000;
/// Windows per point of the quick look.
pub const QUICK_TRIALS: usize = 200;
/// The run seed.
pub const SEED: u64 = 20190301;
/// The command line's output directory.
pub const OUT_DIR: &str = "results";

/// The study to run: the quick look or the full study, with `trials` windows per point or the
/// default for that choice ([`QUICK_TRIALS`] or [`TRIALS`]).
pub fn study_config(trials: Option<usize>, seed: u64, quick: bool) -> StudyConfig {
    if quick {
        StudyConfig::quick(trials.unwrap_or(QUICK_TRIALS), seed)
    } else {
        StudyConfig::full(trials.unwrap_or(TRIALS), seed)
    }
}

/// The metadata key of a recording's scenario (written by [`crate::Simulator`]).
pub const SCENARIO_KEY: &str = "scenario";

/// The scenario of the default calibration when the recording names none (a real stand has
/// systematic errors).
pub const SCENARIO: Scenario = Scenario::WithSystematic;

/// The seed of the default calibration's simulated rotation.
pub const CALIBRATION_SEED: u64 = 1;

/// The scenario of the calibration `estimate` uses when given none, and why: the one the
/// recording's `scenario` metadata names (`random_only` or `with_systematic`), else
/// [`SCENARIO`].
///
/// # Examples
///
/// ```
/// use ratefuse_sim::defaults::default_scenario;
/// use ratefuse_sim::{Recording, Scenario};
///
/// let mut rec = Recording::new("default", 1 << 20, 0.25);
/// assert_eq!(default_scenario(&rec).0, Scenario::WithSystematic);
/// rec.metadata.insert("scenario".into(), "random_only".into());
/// assert_eq!(default_scenario(&rec), (Scenario::RandomOnly, "from the recording's metadata"));
/// ```
pub fn default_scenario(rec: &Recording) -> (Scenario, &'static str) {
    match rec.metadata.get(SCENARIO_KEY).map(|s| s.parse::<Scenario>()) {
        Some(Ok(scenario)) => (scenario, "from the recording's metadata"),
        Some(Err(_)) => {
            (SCENARIO, "the default: the recording's metadata names an unknown scenario")
        }
        None => (SCENARIO, "the default: the recording's metadata names no scenario"),
    }
}

/// The calibration `estimate` uses when given none, with what it is.
#[derive(Debug, Clone)]
pub struct DefaultCalibration {
    /// The study calibration of the stand in [`DefaultCalibration::scenario`].
    pub calibration: Calibration,
    /// Its scenario.
    pub scenario: Scenario,
    /// Why that scenario (see [`default_scenario`]).
    pub why: &'static str,
}

impl DefaultCalibration {
    /// What was used, in words: `the study calibration of stand "default", scenario
    /// random_only (from the recording's metadata)`.
    pub fn describe(&self) -> String {
        format!(
            "the study calibration of stand {:?}, scenario {} ({})",
            self.calibration.stand,
            self.scenario.name(),
            self.why
        )
    }
}

/// The study calibration of `profile` in the scenario [`default_scenario`] reads from `rec`
/// ([`SCENARIO`] with no recording, as for a live stream).
///
/// # Errors
/// The message of [`study_calibration`].
pub fn default_calibration(
    profile: &StandProfile,
    rec: Option<&Recording>,
) -> Result<DefaultCalibration, String> {
    let (scenario, why) = rec
        .map_or((SCENARIO, "the default: no recording to read a scenario from"), default_scenario);
    let calibration = study_calibration(profile, scenario, CALIBRATION_SEED)?;
    Ok(DefaultCalibration { calibration, scenario, why })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Motion, simulate};

    fn named(scenario: Option<&str>) -> Recording {
        let mut rec = Recording::new("default", 1 << 20, 0.25);
        if let Some(s) = scenario {
            rec.metadata.insert(SCENARIO_KEY.to_owned(), s.to_owned());
        }
        rec
    }

    #[test]
    fn the_recordings_scenario_else_with_systematic() {
        let from = "from the recording's metadata";
        assert_eq!(default_scenario(&named(Some("random_only"))), (Scenario::RandomOnly, from));
        assert_eq!(
            default_scenario(&named(Some("with_systematic"))),
            (Scenario::WithSystematic, from)
        );
        let (s, why) = default_scenario(&named(None));
        assert_eq!(s, Scenario::WithSystematic);
        assert!(why.contains("names no scenario"), "{why}");
        // a name the parser does not know (case matters, as in `--scenario`)
        for unknown in ["both", "Random_Only", ""] {
            let (s, why) = default_scenario(&named(Some(unknown)));
            assert_eq!(s, Scenario::WithSystematic, "{unknown:?}");
            assert!(why.contains("unknown scenario"), "{why}");
        }
    }

    #[test]
    fn a_simulated_recording_names_its_scenario_through_its_csv() {
        let dir = tempfile::tempdir().unwrap();
        let profile = StandProfile::default();
        let motion = Motion::Constant { rate: 0.01, duration: 0.05 };
        for scenario in [Scenario::RandomOnly, Scenario::WithSystematic] {
            let rec = simulate(&profile, &motion, scenario, 0.05, 3).unwrap();
            let path = dir.path().join(format!("{scenario}.csv"));
            rec.write_csv(&path).unwrap();
            let back = Recording::read_csv(&path).unwrap();
            assert_eq!(default_scenario(&back), (scenario, "from the recording's metadata"));
        }
    }

    #[test]
    fn the_default_calibration_is_the_study_calibration_of_that_scenario() {
        let profile = StandProfile::default();
        let d = default_calibration(&profile, Some(&named(Some("random_only")))).unwrap();
        assert_eq!(d.scenario, Scenario::RandomOnly);
        assert_eq!(
            d.calibration,
            study_calibration(&profile, Scenario::RandomOnly, CALIBRATION_SEED).unwrap()
        );
        assert_eq!(
            d.describe(),
            "the study calibration of stand \"default\", scenario random_only (from the \
             recording's metadata)"
        );
        let live = default_calibration(&profile, None).unwrap();
        assert_eq!(live.scenario, SCENARIO);
        assert!(live.describe().contains("scenario with_systematic (the default: no recording"));
    }
}
