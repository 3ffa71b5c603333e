//! Learner settings files, and the tuned settings committed in `eval/tuned/`.
//!
//! A settings file is TOML: one table named after the learner with the fields of its
//! [`LearnerSettings`] (any subset; the rest keep their reference values), and, in files
//! written by `throwlab tune` ([`crate::tune`]), a `[tuning]` table that records how
//! they were chosen:
//!
//! ```toml
//! [spsa]
//! a = 0.52
//! big_a = 18.0
//!
//! [tuning]
//! scenario = "budget"
//! preset = "paper"
//! seeds = [1000, 1031]
//! trials = 64
//! ```
//!
//! The committed files `eval/tuned/<scenario>/<learner>.toml` are compiled into the crate
//! (`build.rs`), so [`tuned_settings`] does not depend on the working directory; the
//! leaderboard uses them for that learner on that scenario and says so
//! ([`crate::leaderboard::Cell::settings`]). The paper's learner keeps the paper's k = 0.7:
//! tuned files are never applied to the learners of [`PAPER_LEARNERS`].

use serde::{Deserialize, Serialize};
use throwlab_agents::learners::builtin::{MODEL_INVERSE, VIRTUAL_GOAL, VIRTUAL_GOAL_NOLIMITS};
use throwlab_agents::learners::{LearnerSettings, Registry, SettingsError};

/// Learners that always run with the paper's settings (their tuned variant would be
/// another row).
pub const PAPER_LEARNERS: &[&str] = &[
    VIRTUAL_GOAL.name,
    VIRTUAL_GOAL_NOLIMITS.name,
    MODEL_INVERSE.name,
];

/// How a settings file's values were chosen (written by `throwlab tune`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningRecord {
    /// Scenario tuned on.
    pub scenario: String,
    /// Noise preset tuned on.
    pub preset: String,
    /// First and last tuning seed (both included).
    pub seeds: [u64; 2],
    /// Trials sampled.
    pub trials: usize,
    /// The search method, e.g. `successive-halving`.
    pub method: String,
    /// Seed of the sampler.
    pub sampler_seed: u64,
    /// The chosen settings' score on all tuning seeds (lower is better; see
    /// [`crate::tune`]).
    pub score: f64,
    /// The reference settings' score on the same seeds.
    pub reference_score: f64,
    /// The chosen settings' mean over segments of the IQM of throws to ε (unreached:
    /// len + 1).
    pub score_throws_to_epsilon_iqm: f64,
    /// The chosen settings' mean over segments of the IQM final error, mm.
    pub score_final_error_mm_iqm: f64,
    /// The reference settings' score on the same seeds.
    pub reference_throws_to_epsilon_iqm: f64,
    /// The reference settings' final error, mm.
    pub reference_final_error_mm_iqm: f64,
    /// Throws simulated by the whole tuning (every trial, every rung).
    pub tuning_throws: u64,
    /// The command that wrote the file.
    pub command: String,
}

/// A parsed settings file.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsFile {
    /// The learner's settings.
    pub settings: LearnerSettings,
    /// How they were tuned, if they were.
    pub tuning: Option<TuningRecord>,
}

/// Error of a settings file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsFileError {
    /// Not TOML.
    #[error(
        "{origin}: not TOML ({}); write one table named after the learner, e.g. `[spsa]`",
        throwlab_env::clip_message(&source.to_string())
    )]
    NotToml {
        /// File name or other origin.
        origin: String,
        /// The parser's error.
        #[source]
        source: toml::de::Error,
    },
    /// No learner table, or more than one.
    #[error(
        "{origin}: expected exactly one learner table (e.g. `[spsa]`) besides `[tuning]`, \
         found {found}"
    )]
    LearnerTables {
        /// Origin.
        origin: String,
        /// The top-level keys found.
        found: String,
    },
    /// The learner table does not fit a learner's settings.
    #[error("{origin}: {}", throwlab_env::clip_message(message))]
    BadSettings {
        /// Origin.
        origin: String,
        /// serde's message (unknown learner or field, wrong type).
        message: String,
    },
    /// The `[tuning]` table is malformed.
    #[error(
        "{origin}: bad [tuning] table: {}",
        throwlab_env::clip_message(message)
    )]
    BadTuning {
        /// Origin.
        origin: String,
        /// serde's message.
        message: String,
    },
    /// A value out of range.
    #[error("{origin}: {source}")]
    Invalid {
        /// Origin.
        origin: String,
        /// The range error.
        #[source]
        source: SettingsError,
    },
}

/// Parses and validates a settings file of a built-in learner; `origin` names it in
/// errors ([`parse_settings_file_in`] on [`Registry::builtin`]).
pub fn parse_settings_file(text: &str, origin: &str) -> Result<SettingsFile, SettingsFileError> {
    parse_settings_file_in(&Registry::builtin(), text, origin)
}

/// Parses a settings file of a learner of `registry` and checks it against the learner's
/// entry (known fields of the right type, in range); the settings come back complete, the
/// fields the file leaves out at their reference values. `origin` names the file in
/// errors.
pub fn parse_settings_file_in(
    registry: &Registry,
    text: &str,
    origin: &str,
) -> Result<SettingsFile, SettingsFileError> {
    let mut table: toml::Table = text.parse().map_err(|source| SettingsFileError::NotToml {
        origin: origin.to_owned(),
        source,
    })?;
    let tuning = table
        .remove("tuning")
        .map(|t| {
            t.try_into::<TuningRecord>()
                .map_err(|e| SettingsFileError::BadTuning {
                    origin: origin.to_owned(),
                    message: e.message().to_owned(),
                })
        })
        .transpose()?;
    if table.len() != 1 || !table.values().all(toml::Value::is_table) {
        let keys: Vec<String> = table.keys().map(|k| format!("`{k}`")).collect();
        return Err(SettingsFileError::LearnerTables {
            origin: origin.to_owned(),
            found: if keys.is_empty() {
                "none".into()
            } else {
                keys.join(", ")
            },
        });
    }
    let settings: LearnerSettings =
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| SettingsFileError::BadSettings {
                origin: origin.to_owned(),
                message: e.message().to_owned(),
            })?;
    let settings = registry.resolve(&settings).map_err(|source| match source {
        SettingsError::Fields { message, .. } => SettingsFileError::BadSettings {
            origin: origin.to_owned(),
            message: format!("[{}]: {message}", settings.learner()),
        },
        SettingsError::UnknownLearner(e) => SettingsFileError::BadSettings {
            origin: origin.to_owned(),
            message: e.to_string(),
        },
        source => SettingsFileError::Invalid {
            origin: origin.to_owned(),
            source,
        },
    })?;
    Ok(SettingsFile { settings, tuning })
}

/// The file as TOML (settings table, then `[tuning]`), with a header comment.
pub fn settings_file_toml(file: &SettingsFile, header: &str) -> String {
    let mut out = String::new();
    for line in header.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    let body = toml::to_string(&file.settings).unwrap_or_default();
    out.push_str(&body);
    if let Some(t) = &file.tuning {
        let mut tt = toml::Table::new();
        if let Ok(v) = toml::Value::try_from(t) {
            tt.insert("tuning".into(), v);
        }
        out.push('\n');
        out.push_str(&toml::to_string(&tt).unwrap_or_default());
    }
    out
}

/// The committed tuned files: (scenario, learner, path, text).
const COMMITTED: &[(&str, &str, &str, &str)] =
    include!(concat!(env!("OUT_DIR"), "/tuned_files.rs"));

/// A committed tuned settings file with its repository path.
#[derive(Debug, Clone, PartialEq)]
pub struct TunedSettings {
    /// Path in the repository, e.g. `eval/tuned/budget/spsa.toml`.
    pub path: &'static str,
    /// The file.
    pub file: SettingsFile,
}

/// A tuned settings file from outside the repository (e.g. a user's learner tuned by
/// [`crate::tune::tune`]), which the leaderboard uses like a committed one
/// ([`crate::leaderboard::LeaderboardConfig::tuned_files`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TunedFile {
    /// The scenario it is for.
    pub scenario: String,
    /// Where it is, as the cell reports it (`tuned: <path>`).
    pub path: String,
    /// The file.
    pub file: SettingsFile,
}

impl TunedFile {
    /// `file`, written at `path`, for the scenario its `[tuning]` table records; `None`
    /// for a file without one.
    pub fn new(path: impl Into<String>, file: SettingsFile) -> Option<Self> {
        Some(TunedFile {
            scenario: file.tuning.as_ref()?.scenario.clone(),
            path: path.into(),
            file,
        })
    }
}

/// The committed tuned settings of `learner` on `scenario`, if any (never for
/// [`PAPER_LEARNERS`]). A committed file that does not parse is a build defect, caught by
/// the test `every_committed_tuned_file_parses_and_names_its_learner`; here it reads as
/// absent.
pub fn tuned_settings(learner: &str, scenario: &str) -> Option<TunedSettings> {
    if PAPER_LEARNERS.contains(&learner) {
        return None;
    }
    COMMITTED
        .iter()
        .find(|(s, l, _, _)| *s == scenario && *l == learner)
        .and_then(|(_, _, path, text)| {
            parse_settings_file(text, path)
                .ok()
                .map(|file| TunedSettings { path, file })
        })
}

/// The text of the committed tuned file at `path` (e.g. `eval/tuned/budget/spsa.toml`),
/// with its `[tuning]` record; `None` for any other path.
pub fn committed_tuned_text(path: &str) -> Option<&'static str> {
    COMMITTED
        .iter()
        .find(|(_, _, p, _)| *p == path)
        .map(|&(_, _, _, text)| text)
}

/// Every committed tuned file: (scenario, learner, path).
pub fn committed_tuned_files() -> Vec<(&'static str, &'static str, &'static str)> {
    COMMITTED.iter().map(|&(s, l, p, _)| (s, l, p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use throwlab_agents::learners::settings::SpsaConfig;

    #[test]
    fn every_committed_tuned_file_parses_and_names_its_learner() {
        for &(scenario, learner, path, text) in COMMITTED {
            let file = parse_settings_file(text, path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(file.settings.learner(), learner, "{path}");
            let tuning = file.tuning.expect("tuned files record their tuning");
            assert_eq!(tuning.scenario, scenario, "{path}");
            // Tuned on seeds disjoint from the evaluation seeds 0..32.
            assert!(
                tuning.seeds[0] >= 32,
                "{path} was tuned on evaluation seeds"
            );
        }
    }

    #[test]
    fn partial_files_keep_reference_values_and_round_trip() {
        let f = parse_settings_file("[spsa]\na = 0.5\n", "t.toml").unwrap();
        let c: SpsaConfig = f.settings.typed().unwrap();
        assert_eq!(c.a, 0.5);
        assert_eq!(c.big_a, SpsaConfig::default().big_a);
        let text = settings_file_toml(&f, "header");
        assert!(text.starts_with("# header\n"));
        assert_eq!(parse_settings_file(&text, "again").unwrap(), f);
    }

    #[test]
    fn bad_files_are_named_errors() {
        let e = |t: &str| parse_settings_file(t, "f.toml").unwrap_err().to_string();
        assert!(e("[spsa\n").contains("not TOML"));
        assert!(e("a = 1\n").contains("exactly one learner table"));
        assert!(
            e("[spsa]\n[cem]\n").contains("`cem`, `spsa`")
                || e("[spsa]\n[cem]\n").contains("`spsa`, `cem`")
        );
        assert!(e("[spsb]\n").contains("spsb"));
        assert!(e("[spsa]\nq = 1\n").contains("q"));
        assert!(e("[spsa]\nc = -1.0\n").contains("`c`"));
        assert!(e("[spsa]\n[tuning]\nscenario = 3\n").contains("[tuning]"));
    }
}
