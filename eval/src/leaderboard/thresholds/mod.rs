//! Thresholds (SPEC §11): the limits CI holds every learner to, kept in the repository as
//! [`THRESHOLDS_FILE`] and checked by [`CHECK_COMMAND`] and by `cargo test`.
//!
//! A threshold is a row (metric, bound, limit): [`Metric`] names what is measured and its
//! TOML key once (`max_throws_to_epsilon_median`, `min_success_rate`, ...), and the key's
//! `max_` or `min_` is its [`Bound`]. The file has one table per learner; its per-segment
//! rows apply to every goal segment of the checked cell unless
//! `[learners.NAME.segment.SEGMENT]` overrides them, and its totals (violations, failed
//! throws) are summed over segments and seeds. An absent row is not checked.

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

mod check;
pub use check::{ThresholdFailure, check};

use serde::{Deserialize, Serialize};

use crate::metrics::SegmentSummary;

/// The thresholds file at the repository root.
pub const THRESHOLDS_FILE: &str = "leaderboard-thresholds.toml";

/// The CI check: the short leaderboard of [`CheckScope::default`] checked against
/// [`THRESHOLDS_FILE`] (equal to `CheckScope::default().command(THRESHOLDS_FILE)`).
pub const CHECK_COMMAND: &str = "throwlab leaderboard --seeds 8 --scenarios paper,budget,generalize --presets paper --check leaderboard-thresholds.toml";

/// Which side of its limit a metric must stay on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Bound {
    /// The measured value must be at most the limit.
    Max,
    /// The measured value must be at least the limit.
    Min,
}

impl Bound {
    /// Whether `value` is on the allowed side of `limit` (NaN never is).
    pub fn admits(self, value: f64, limit: f64) -> bool {
        match self {
            Bound::Max => value <= limit,
            Bound::Min => value >= limit,
        }
    }

    /// The allowed relation, `≤` or `≥`.
    pub fn relation(self) -> &'static str {
        match self {
            Bound::Max => "≤",
            Bound::Min => "≥",
        }
    }
}

/// A metric a threshold limits, of a segment's [`SegmentSummary`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Metric {
    /// Median throws to ε per segment (unreached counts as len + 1).
    ThrowsToEpsilonMedian,
    /// p90 of throws to ε per segment.
    ThrowsToEpsilonP90,
    /// Share of seeds reaching ε per segment.
    SuccessRate,
    /// Median held fraction per segment.
    HeldFractionMedian,
    /// Median final error per segment, mm (a segment without one counts as infinite).
    FinalErrorMmMedian,
    /// Median first-throw error at the segment's new goals, mm (a segment without a new
    /// goal counts as infinite: give this key only for segments that start new goals).
    FirstThrowErrorMmMedian,
    /// Commands outside h_M, total over segments and seeds.
    Violations,
    /// Throws without measurement, total over segments and seeds.
    FailedThrows,
}

impl Metric {
    /// Every metric, in the order the check reports them.
    pub const ALL: [Metric; 8] = [
        Metric::ThrowsToEpsilonMedian,
        Metric::ThrowsToEpsilonP90,
        Metric::SuccessRate,
        Metric::HeldFractionMedian,
        Metric::FinalErrorMmMedian,
        Metric::FirstThrowErrorMmMedian,
        Metric::Violations,
        Metric::FailedThrows,
    ];

    /// Its key in the thresholds file.
    pub fn toml_key(self) -> &'static str {
        match self {
            Metric::ThrowsToEpsilonMedian => "max_throws_to_epsilon_median",
            Metric::ThrowsToEpsilonP90 => "max_throws_to_epsilon_p90",
            Metric::SuccessRate => "min_success_rate",
            Metric::HeldFractionMedian => "min_held_fraction_median",
            Metric::FinalErrorMmMedian => "max_final_error_mm_median",
            Metric::FirstThrowErrorMmMedian => "max_first_throw_error_mm_median",
            Metric::Violations => "max_violations",
            Metric::FailedThrows => "max_failed_throws",
        }
    }

    /// The metric of a TOML key.
    pub fn from_toml_key(key: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.toml_key() == key)
    }

    /// Its bound.
    pub fn bound(self) -> Bound {
        match self {
            Metric::SuccessRate | Metric::HeldFractionMedian => Bound::Min,
            _ => Bound::Max,
        }
    }

    /// Whether it is checked per segment (else it is a total over segments).
    pub fn per_segment(self) -> bool {
        !matches!(self, Metric::Violations | Metric::FailedThrows)
    }

    /// Its value in one segment (a count for the totals).
    pub fn of_segment(self, s: &SegmentSummary) -> f64 {
        match self {
            Metric::ThrowsToEpsilonMedian => s.throws_to_epsilon_median,
            Metric::ThrowsToEpsilonP90 => s.throws_to_epsilon_p90,
            Metric::SuccessRate => s.success_rate,
            Metric::HeldFractionMedian => s.held_fraction_median,
            Metric::FinalErrorMmMedian if s.final_error_mm_median.is_nan() => f64::INFINITY,
            Metric::FinalErrorMmMedian => s.final_error_mm_median,
            Metric::FirstThrowErrorMmMedian if s.first_throw_error_mm_median.is_nan() => {
                f64::INFINITY
            }
            Metric::FirstThrowErrorMmMedian => s.first_throw_error_mm_median,
            Metric::Violations => s.violations as f64,
            Metric::FailedThrows => s.failed_throws as f64,
        }
    }
}

impl fmt::Display for Metric {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.toml_key())
    }
}

/// One threshold: `metric` must stay on its bound's side of `limit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdRow {
    /// What is limited.
    pub metric: Metric,
    /// The limit, in the metric's unit.
    pub limit: f64,
}

impl ThresholdRow {
    /// The row's bound (its metric's).
    pub fn bound(&self) -> Bound {
        self.metric.bound()
    }

    /// Whether `value` passes the row.
    pub fn admits(&self, value: f64) -> bool {
        self.bound().admits(value, self.limit)
    }
}

/// The rows of one learner, sorted by metric.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LearnerThresholds {
    /// Its rows (per segment and totals).
    pub rows: Vec<ThresholdRow>,
    /// Per-segment overrides by segment name (per-segment metrics only).
    pub segment: BTreeMap<String, Vec<ThresholdRow>>,
    /// Rows checked on another scenario of the run (`[learners.NAME.scenario.S]`), by
    /// scenario name.
    pub scenario: BTreeMap<String, LearnerThresholds>,
}

impl LearnerThresholds {
    /// The per-segment rows that apply to `segment`: its overrides, else the learner's.
    pub fn for_segment(&self, segment: &str) -> Vec<ThresholdRow> {
        let overrides = self.segment.get(segment).map_or(&[][..], Vec::as_slice);
        Metric::ALL
            .into_iter()
            .filter(|m| m.per_segment())
            .filter_map(|m| {
                let find = |rows: &[ThresholdRow]| rows.iter().find(|r| r.metric == m).copied();
                find(overrides).or_else(|| find(&self.rows))
            })
            .collect()
    }

    /// The rows of the totals over segments.
    pub fn totals(&self) -> impl Iterator<Item = &ThresholdRow> {
        self.rows.iter().filter(|r| !r.metric.per_segment())
    }
}

/// Which run the thresholds apply to; `Default` is the run of [`CHECK_COMMAND`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CheckScope {
    /// Scenario name: the learners' own tables apply to it. Default `paper`.
    pub scenario: String,
    /// Further scenarios of the run, for the `[learners.NAME.scenario.SCENARIO]` tables
    /// (a learner guarded where it converges, e.g. the model-free ones on `budget`).
    /// Default `budget`, `generalize` (the scopes of [`CHECK_COMMAND`]).
    pub scenarios: Vec<String>,
    /// Preset name. Default `paper`.
    pub preset: String,
    /// Seeds of the short run the thresholds were set on (the CI run and the test).
    /// Default 8.
    pub seeds: u64,
}

impl Default for CheckScope {
    fn default() -> Self {
        CheckScope {
            scenario: "paper".into(),
            scenarios: vec!["budget".into(), "generalize".into()],
            preset: "paper".into(),
            seeds: 8,
        }
    }
}

impl CheckScope {
    /// The command line that runs this scope and checks it against the thresholds file
    /// `file`.
    pub fn command(&self, file: &str) -> String {
        format!(
            "throwlab leaderboard --seeds {} --scenarios {} --presets {} --check {file}",
            self.seeds,
            self.all_scenarios().join(","),
            self.preset
        )
    }

    /// [`CheckScope::scenario`], then [`CheckScope::scenarios`].
    pub fn all_scenarios(&self) -> Vec<String> {
        std::iter::once(self.scenario.clone())
            .chain(
                self.scenarios
                    .iter()
                    .filter(|s| **s != self.scenario)
                    .cloned(),
            )
            .collect()
    }
}

/// Error of reading a thresholds file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ThresholdsError {
    /// The file could not be read.
    #[error(
        "cannot read the thresholds file {path}: {source}; pass an existing file, e.g. {THRESHOLDS_FILE}"
    )]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not TOML of the expected shape.
    #[error("invalid thresholds file: {0}")]
    Toml(#[from] toml::de::Error),
    /// A key that names no metric.
    #[error(
        "unknown key `{key}` in [{table}] of the thresholds file; use one of {}",
        known_keys()
    )]
    UnknownKey {
        /// The table, e.g. `learners.spsa`.
        table: String,
        /// The key.
        key: String,
    },
    /// A total given per segment.
    #[error("`{key}` in [{table}] is a total over segments; set it in the learner's table")]
    TotalInSegment {
        /// The segment table.
        table: String,
        /// The key.
        key: String,
    },
    /// A per-scenario table for a scenario that `[check]` does not run.
    #[error(
        "[{table}] is for scenario `{scenario}`, which [check] does not run; add it to \
         `scenarios` in [check]"
    )]
    ScenarioOutsideCheck {
        /// The table.
        table: String,
        /// Its scenario.
        scenario: String,
    },
    /// A per-scenario table inside a per-scenario table.
    #[error("[{table}] nests a `scenario` table; per-scenario tables hold rows and segments only")]
    NestedScenario {
        /// The table.
        table: String,
    },
    /// A limit that is not a number, or a value that is not a table.
    #[error("`{key}` in [{table}] must be {expected}, not a {found}")]
    WrongType {
        /// The table.
        table: String,
        /// The key.
        key: String,
        /// What it must be.
        expected: &'static str,
        /// What it is.
        found: &'static str,
    },
}

fn known_keys() -> String {
    Metric::ALL.map(Metric::toml_key).join(", ")
}

/// The thresholds file as TOML reads it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawThresholds {
    check: CheckScope,
    #[serde(default)]
    learners: BTreeMap<String, toml::Table>,
}

/// The thresholds file ([`THRESHOLDS_FILE`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Thresholds {
    /// Which cell is checked.
    pub check: CheckScope,
    /// One table per learner.
    pub learners: BTreeMap<String, LearnerThresholds>,
}

impl Thresholds {
    /// Parses the TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, ThresholdsError> {
        let raw: RawThresholds = toml::from_str(text)?;
        let learners: BTreeMap<String, LearnerThresholds> = raw
            .learners
            .iter()
            .map(|(name, table)| Ok((name.clone(), learner_rows(name, table)?)))
            .collect::<Result<_, ThresholdsError>>()?;
        let run = raw.check.all_scenarios();
        for (name, l) in &learners {
            if let Some(s) = l.scenario.keys().find(|s| !run.contains(s)) {
                return Err(ThresholdsError::ScenarioOutsideCheck {
                    table: format!("learners.{name}.scenario.{s}"),
                    scenario: s.clone(),
                });
            }
        }
        Ok(Thresholds {
            check: raw.check,
            learners,
        })
    }

    /// Reads and parses a thresholds file.
    pub fn load(path: &Path) -> Result<Self, ThresholdsError> {
        let text = std::fs::read_to_string(path).map_err(|source| ThresholdsError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text)
    }
}

/// The rows of `[learners.NAME]`.
fn learner_rows(name: &str, table: &toml::Table) -> Result<LearnerThresholds, ThresholdsError> {
    let here = format!("learners.{name}");
    let mut out = table_rows(&here, table)?;
    if let Some(scenarios) = table.get("scenario") {
        for (scenario, value) in as_table(&here, "scenario", scenarios)? {
            let at = format!("{here}.scenario.{scenario}");
            let sub = as_table(&here, scenario, value)?;
            if sub.contains_key("scenario") {
                return Err(ThresholdsError::NestedScenario { table: at });
            }
            out.scenario.insert(scenario.clone(), table_rows(&at, sub)?);
        }
    }
    Ok(out)
}

/// The rows and segment overrides of the table `here` (its `scenario` key aside).
fn table_rows(here: &str, table: &toml::Table) -> Result<LearnerThresholds, ThresholdsError> {
    let here = here.to_owned();
    let mut out = LearnerThresholds {
        rows: rows(
            &here,
            table
                .iter()
                .filter(|(k, _)| *k != "segment" && *k != "scenario"),
        )?,
        segment: BTreeMap::new(),
        scenario: BTreeMap::new(),
    };
    if let Some(segments) = table.get("segment") {
        for (segment, value) in as_table(&here, "segment", segments)? {
            let at = format!("{here}.segment.{segment}");
            let seg_rows = rows(&at, as_table(&here, segment, value)?.iter())?;
            if let Some(r) = seg_rows.iter().find(|r| !r.metric.per_segment()) {
                return Err(ThresholdsError::TotalInSegment {
                    table: at,
                    key: r.metric.toml_key().into(),
                });
            }
            out.segment.insert(segment.clone(), seg_rows);
        }
    }
    Ok(out)
}

/// `value` as a table, else the error naming `key` in `table`.
fn as_table<'a>(
    table: &str,
    key: &str,
    value: &'a toml::Value,
) -> Result<&'a toml::Table, ThresholdsError> {
    value.as_table().ok_or_else(|| ThresholdsError::WrongType {
        table: table.into(),
        key: key.into(),
        expected: "a table",
        found: value.type_str(),
    })
}

/// The rows of the `(key, limit)` entries of `table`, sorted by metric.
fn rows<'a>(
    table: &str,
    entries: impl Iterator<Item = (&'a String, &'a toml::Value)>,
) -> Result<Vec<ThresholdRow>, ThresholdsError> {
    let mut out = entries
        .map(|(key, value)| {
            let metric = Metric::from_toml_key(key).ok_or_else(|| ThresholdsError::UnknownKey {
                table: table.into(),
                key: key.clone(),
            })?;
            let limit = match value {
                toml::Value::Integer(i) => *i as f64,
                toml::Value::Float(f) => *f,
                other => {
                    return Err(ThresholdsError::WrongType {
                        table: table.into(),
                        key: key.clone(),
                        expected: "a number",
                        found: other.type_str(),
                    });
                }
            };
            Ok(ThresholdRow { metric, limit })
        })
        .collect::<Result<Vec<_>, _>>()?;
    out.sort_by_key(|r| r.metric);
    Ok(out)
}

#[cfg(test)]
mod tests;
