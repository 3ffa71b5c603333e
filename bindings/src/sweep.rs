//! The leaderboard and the tuner split into jobs that Python can ship elsewhere
//! (`throwlab.sweep`, `throwlab.tune`: Ray tasks and Ray Tune trials).
//!
//! - `LeaderboardPlan`: [`throwlab_eval::leaderboard::LeaderboardPlan`] built from plain
//!   arguments (and picklable: it pickles as those arguments, so a Ray worker rebuilds it);
//!   `run_jobs(start, stop)` runs a shard of jobs one after another, the GIL released, and
//!   returns their results as JSON lines (floats round-trip bit for bit); `assemble` turns
//!   every shard back into the leaderboard, which `Leaderboard` writes like `throwlab
//!   leaderboard` does. `run_local` is the Rust run itself (`throwlab leaderboard`), the
//!   reference the sweep is checked against.
//! - `tune`: [`throwlab_eval::tune::tune_with`] with a Python callable as the executor of
//!   each rung's trials (or the Rust one), `tune_evaluate`: one trial's evaluation
//!   ([`throwlab_eval::tune::evaluate_trial`]) on a pool of `threads` threads.

use std::path::Path;

use pyo3::exceptions::{PyIndexError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use serde::{Deserialize, Serialize};

use throwlab_agents::learners::LearnerSettings;
use throwlab_agents::model::ModelParams;
use throwlab_env::NoisePreset;
use throwlab_eval::leaderboard::{
    self, EpisodeResult, LeaderboardConfig, LeaderboardError, Thresholds,
};
use throwlab_eval::scenario::ScenarioKind;
use throwlab_eval::tune::{self, TrialScore, TuneConfig, TuneError};

use crate::{INVALID_CONFIG, THROWLAB_ERROR, raise};

/// The arguments a plan is built from (and pickled as).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct PlanSpec {
    learners: Vec<String>,
    scenarios: Vec<String>,
    presets: Vec<String>,
    seeds: u64,
    /// (TOML text, its origin) of each `--learner-config` file.
    learner_configs: Vec<(String, String)>,
    reference_settings: bool,
    statistics: bool,
    /// (JSON-lines text, its origin) of each `--external` file.
    external: Vec<(String, String)>,
}

fn config_error(py: Python<'_>, message: String) -> PyErr {
    raise(py, &INVALID_CONFIG, message)
}

/// A leaderboard error as the Python exception a user expects: a bad request is an
/// `InvalidConfigError`, a job past the last an `IndexError`, anything else (a failed
/// episode, an unwritable folder) a `ThrowlabError`.
pub(crate) fn leaderboard_error(py: Python<'_>, e: &LeaderboardError) -> PyErr {
    match e {
        LeaderboardError::NoSuchJob { .. } => PyIndexError::new_err(e.to_string()),
        LeaderboardError::NothingToRun
        | LeaderboardError::TooManySeeds { .. }
        | LeaderboardError::UnknownLearner(_)
        | LeaderboardError::Build(_)
        | LeaderboardError::DuplicateSettings(_)
        | LeaderboardError::SettingsOutsideRun(_)
        | LeaderboardError::SeedsOverlapTuning { .. }
        | LeaderboardError::ExternalNotAnEpisode { .. }
        | LeaderboardError::ExternalInvalid { .. }
        | LeaderboardError::ExternalNameTaken { .. }
        | LeaderboardError::ExternalOutsideRun { .. }
        | LeaderboardError::ExternalLength { .. }
        | LeaderboardError::ExternalTooLarge { .. }
        | LeaderboardError::ExternalMismatch(_)
        | LeaderboardError::ExternalSeedOutsideRun { .. }
        | LeaderboardError::ExternalTrainingThrows { .. }
        | LeaderboardError::Duplicate { .. }
        | LeaderboardError::Unclassed { .. }
        | LeaderboardError::ExternalUnclassed { .. }
        | LeaderboardError::ExternalClassConflict { .. } => config_error(py, e.to_string()),
        other => raise(py, &THROWLAB_ERROR, other.to_string()),
    }
}

impl PlanSpec {
    fn config(&self, py: Python<'_>) -> PyResult<LeaderboardConfig> {
        let scenarios = self
            .scenarios
            .iter()
            .map(|s| {
                s.parse::<ScenarioKind>().map_err(|_| {
                    let names: Vec<&str> = ScenarioKind::ALL.iter().map(|k| k.name()).collect();
                    config_error(
                        py,
                        format!("unknown scenario `{s}`: use one of {}", names.join(", ")),
                    )
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let presets = self
            .presets
            .iter()
            .map(|p| {
                p.parse::<NoisePreset>()
                    .map_err(|e| config_error(py, e.to_string()))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let settings = self
            .learner_configs
            .iter()
            .map(|(text, origin)| {
                throwlab_eval::tuned::parse_settings_file(text, origin)
                    .map(|f| f.settings)
                    .map_err(|e| config_error(py, e.to_string()))
            })
            .collect::<PyResult<Vec<LearnerSettings>>>()?;
        let mut external = Vec::new();
        for (text, origin) in &self.external {
            external.extend(
                leaderboard::parse_external_episodes(text, origin)
                    .map_err(|e| leaderboard_error(py, &e))?,
            );
        }
        Ok(LeaderboardConfig {
            learners: self.learners.clone(),
            scenarios,
            presets,
            seeds: self.seeds,
            params: ModelParams::default(),
            progress: false,
            external,
            statistics: self.statistics,
            settings,
            tuned: !self.reference_settings,
            ..LeaderboardConfig::default()
        })
    }
}

/// A checked leaderboard run, in jobs. Use `throwlab.sweep` instead.
#[pyclass(module = "throwlab._native", name = "LeaderboardPlan", frozen)]
pub struct PyLeaderboardPlan {
    spec: PlanSpec,
    plan: leaderboard::LeaderboardPlan,
}

impl PyLeaderboardPlan {
    /// The checked plan of `spec`.
    fn planned(py: Python<'_>, spec: PlanSpec) -> PyResult<Self> {
        let config = spec.config(py)?;
        let plan = py
            .detach(|| leaderboard::LeaderboardPlan::new(&config))
            .map_err(|e| leaderboard_error(py, &e))?;
        Ok(PyLeaderboardPlan { spec, plan })
    }
}

#[pymethods]
impl PyLeaderboardPlan {
    #[new]
    #[pyo3(signature = (learners, scenarios, presets, seeds, *, learner_configs=Vec::new(), reference_settings=false, statistics=true, external=Vec::new()))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        learners: Vec<String>,
        scenarios: Vec<String>,
        presets: Vec<String>,
        seeds: u64,
        learner_configs: Vec<(String, String)>,
        reference_settings: bool,
        statistics: bool,
        external: Vec<(String, String)>,
    ) -> PyResult<Self> {
        let spec = PlanSpec {
            learners,
            scenarios,
            presets,
            seeds,
            learner_configs,
            reference_settings,
            statistics,
            external,
        };
        Self::planned(py, spec)
    }

    /// The plan rebuilt from `spec_json` (what `__reduce__` pickles).
    #[staticmethod]
    fn _from_spec(py: Python<'_>, spec_json: &str) -> PyResult<Self> {
        let spec: PlanSpec = serde_json::from_str(spec_json)
            .map_err(|e| config_error(py, format!("not a leaderboard plan: {e}")))?;
        Self::planned(py, spec)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let spec = serde_json::to_string(&slf.get().spec)
            .map_err(|e| raise(py, &THROWLAB_ERROR, e.to_string()))?;
        let from_spec = slf.get_type().getattr("_from_spec")?;
        PyTuple::new(
            py,
            [from_spec.into_any(), PyTuple::new(py, [spec])?.into_any()],
        )
    }

    /// Number of jobs (learners × scenarios × presets × seeds).
    #[getter]
    fn jobs(&self) -> usize {
        self.plan.jobs()
    }

    /// Seeds per (learner, scenario, preset).
    #[getter]
    fn seeds(&self) -> u64 {
        self.spec.seeds
    }

    /// (learner, scenario, preset, seed) of job `j`.
    fn job(&self, j: usize) -> PyResult<(String, String, String, u64)> {
        let id = self.plan.job(j).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "job {j} does not exist: the plan has jobs 0..{}",
                self.plan.jobs()
            ))
        })?;
        Ok((id.learner, id.scenario, id.preset, id.seed))
    }

    /// Runs jobs `start..stop` one after another (the GIL released) and returns their
    /// results as JSON lines, one `EpisodeResult` per line, for `assemble`.
    fn run_jobs<'py>(
        &self,
        py: Python<'py>,
        start: usize,
        stop: usize,
    ) -> PyResult<Bound<'py, PyBytes>> {
        if start > stop || stop > self.plan.jobs() {
            return Err(PyIndexError::new_err(format!(
                "jobs {start}..{stop} are not a range of the plan's jobs 0..{}",
                self.plan.jobs()
            )));
        }
        let text = py
            .detach(|| -> Result<String, LeaderboardError> {
                let mut out = String::new();
                for j in start..stop {
                    out.push_str(&serde_json::to_string(&self.plan.run_job(j)?)?);
                    out.push('\n');
                }
                Ok(out)
            })
            .map_err(|e| leaderboard_error(py, &e))?;
        Ok(PyBytes::new(py, text.as_bytes()))
    }

    /// The leaderboard from the shards' results (`run_jobs` outputs, in job order, which
    /// together cover every job once); `seconds_before` is the wall time spent so far, s,
    /// and `workers` the number of workers that ran them (timing context).
    fn assemble(
        &self,
        py: Python<'_>,
        shards: Vec<Vec<u8>>,
        seconds_before: f64,
        workers: usize,
    ) -> PyResult<PyLeaderboard> {
        let board = py
            .detach(|| -> Result<_, String> {
                let mut results: Vec<EpisodeResult> = Vec::with_capacity(self.plan.jobs());
                for (k, shard) in shards.iter().enumerate() {
                    let text = std::str::from_utf8(shard)
                        .map_err(|e| format!("shard {k} is not UTF-8: {e}"))?;
                    for (i, line) in text.lines().enumerate() {
                        results.push(serde_json::from_str(line).map_err(|e| {
                            format!(
                                "shard {k}, line {}: not an episode result ({e}); pass what \
                                 run_jobs returned",
                                i + 1
                            )
                        })?);
                    }
                }
                self.plan
                    .assemble(results, seconds_before, workers)
                    .map_err(|e| e.to_string())
            })
            .map_err(|m| raise(py, &THROWLAB_ERROR, m))?;
        Ok(PyLeaderboard { board })
    }

    /// The whole run in this process, on rayon (what `throwlab leaderboard` runs).
    #[pyo3(signature = (progress=false))]
    fn run_local(&self, py: Python<'_>, progress: bool) -> PyResult<PyLeaderboard> {
        let config = LeaderboardConfig {
            progress,
            ..self.plan.config().clone()
        };
        let board = py
            .detach(|| leaderboard::run(&config))
            .map_err(|e| leaderboard_error(py, &e))?;
        Ok(PyLeaderboard { board })
    }
}

/// A finished leaderboard. Use `throwlab.sweep` instead.
#[pyclass(module = "throwlab._native", name = "Leaderboard", frozen)]
pub struct PyLeaderboard {
    board: leaderboard::Leaderboard,
}

#[pymethods]
impl PyLeaderboard {
    /// leaderboard.json's text.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        serde_json::to_string_pretty(&self.board)
            .map_err(|e| raise(py, &THROWLAB_ERROR, e.to_string()))
    }

    /// Writes leaderboard.md, .json, .csv, figures/*.svg and index.html into `out` (created).
    fn write(&self, py: Python<'_>, out: std::path::PathBuf) -> PyResult<()> {
        py.detach(|| {
            std::fs::create_dir_all(&out)
                .map_err(|source| LeaderboardError::Io {
                    path: out.display().to_string(),
                    source,
                })
                .and_then(|()| self.board.write(&out))
        })
        .map_err(|e| leaderboard_error(py, &e))
    }

    /// The Markdown ranking table of one (scenario, preset).
    fn markdown_cell_table(&self, scenario: &str, preset: &str) -> String {
        self.board.markdown_cell_table(scenario, preset)
    }

    /// Episodes in the leaderboard (external ones included).
    #[getter]
    fn episodes(&self) -> usize {
        self.board.episodes()
    }

    /// Wall time of the run, s.
    #[getter]
    fn wall_seconds(&self) -> f64 {
        self.board.wall_seconds
    }

    /// Workers (threads or Ray CPUs) that ran the jobs.
    #[getter]
    fn threads(&self) -> usize {
        self.board.threads
    }

    /// (scenario, preset) pairs, in run order.
    #[getter]
    fn cells(&self) -> Vec<(String, String)> {
        self.board
            .scenarios
            .iter()
            .flat_map(|s| {
                self.board
                    .presets
                    .iter()
                    .map(move |p| (s.clone(), p.clone()))
            })
            .collect()
    }

    /// Checks the leaderboard against a thresholds file: (failure messages, the command
    /// that reproduces the check). No failure: an empty list.
    fn check(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<(Vec<String>, String)> {
        let t = Thresholds::load(Path::new(&path)).map_err(|e| config_error(py, e.to_string()))?;
        let failures = leaderboard::check(&self.board, &t)
            .iter()
            .map(|f| f.to_string())
            .collect();
        Ok((failures, t.check.command(&path.display().to_string())))
    }
}

/// Loads the thresholds file `path` (what `Leaderboard.check` reads), so that a missing
/// or malformed one is refused before a sweep: `InvalidConfigError` naming it.
#[pyfunction]
pub fn load_thresholds(py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
    Thresholds::load(&path)
        .map(drop)
        .map_err(|e| config_error(py, e.to_string()))
}

// ---------------------------------------------------------------------------------------
// Tuning

fn tune_error(py: Python<'_>, e: &TuneError) -> PyErr {
    match e {
        TuneError::NoSearchSpace(_)
        | TuneError::Trials(_)
        | TuneError::Seeds { .. }
        | TuneError::Build(_) => config_error(py, e.to_string()),
        other => raise(py, &THROWLAB_ERROR, other.to_string()),
    }
}

fn tune_config(
    py: Python<'_>,
    learner: &str,
    scenario: &str,
    preset: &str,
    trials: usize,
    seeds: (u64, u64),
    sampler_seed: u64,
) -> PyResult<TuneConfig> {
    let kind: ScenarioKind = scenario.parse().map_err(|_| {
        let names: Vec<&str> = ScenarioKind::ALL.iter().map(|k| k.name()).collect();
        config_error(
            py,
            format!(
                "unknown scenario `{scenario}`: use one of {}",
                names.join(", ")
            ),
        )
    })?;
    let preset: NoisePreset = preset
        .parse()
        .map_err(|e: throwlab_env::ConfigError| config_error(py, e.to_string()))?;
    Ok(TuneConfig {
        preset,
        trials,
        seeds: [seeds.0, seeds.1],
        sampler_seed,
        ..TuneConfig::new(learner, kind)
    })
}

fn trial_dict<'py>(py: Python<'py>, t: &tune::TrialResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("trial", t.trial)?;
    d.set_item("rung", t.rung)?;
    d.set_item("seeds", t.seeds)?;
    d.set_item("score", t.score)?;
    d.set_item("throws_to_epsilon_iqm", t.throws_to_epsilon_iqm)?;
    d.set_item("final_error_mm_iqm", t.final_error_mm_iqm)?;
    d.set_item(
        "settings_json",
        serde_json::to_string(&t.settings).unwrap_or_default(),
    )?;
    Ok(d)
}

/// Tunes `learner` on `scenario` / `preset` (`throwlab tune`'s method and checks). With
/// `evaluate=None` the trials run here on rayon; else `evaluate(batch, seeds)` runs each
/// rung: `batch` is a list of (trial number, settings JSON), and it returns one
/// (throws_to_epsilon_iqm, final_error_mm_iqm, score) per trial, in order (e.g. from
/// `tune_evaluate` on Ray Tune). Returns a dict: `settings_file` (the tuned settings file,
/// with the header naming `writer` and `trials_csv_name`, and `command` as its record's
/// command when given), `trials_csv`, `best`, `reference`, `trials` (every trial at its
/// last rung), `tuning_throws`.
#[pyfunction]
#[pyo3(signature = (learner, scenario, preset, trials, seeds, sampler_seed, evaluate=None, *, writer="`throwlab tune`", trials_csv_name="trials.csv", command=None))]
#[allow(clippy::too_many_arguments)]
pub fn tune_run<'py>(
    py: Python<'py>,
    learner: &str,
    scenario: &str,
    preset: &str,
    trials: usize,
    seeds: (u64, u64),
    sampler_seed: u64,
    evaluate: Option<Bound<'py, PyAny>>,
    writer: &str,
    trials_csv_name: &str,
    command: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = tune_config(py, learner, scenario, preset, trials, seeds, sampler_seed)?;
    let result = match evaluate {
        None => py.detach(|| tune::tune(&config)),
        Some(f) => {
            if !f.is_callable() {
                return Err(PyTypeError::new_err(
                    "evaluate must be a callable (batch, seeds) -> scores, or None",
                ));
            }
            // The callable's own exception, re-raised as it was.
            let mut raised: Option<PyErr> = None;
            let result = tune::tune_with(&config, |batch, seeds| {
                let call = || -> PyResult<Vec<TrialScore>> {
                    let items = batch
                        .iter()
                        .map(|(t, s)| {
                            let json = serde_json::to_string(s).unwrap_or_default();
                            PyTuple::new(
                                py,
                                [
                                    t.into_pyobject(py)?.into_any(),
                                    json.into_pyobject(py)?.into_any(),
                                ],
                            )
                        })
                        .collect::<PyResult<Vec<_>>>()?;
                    let out = f.call1((PyList::new(py, items)?, seeds.to_vec()))?;
                    out.extract::<Vec<(f64, f64, f64)>>()
                        .map_err(|_| {
                            PyTypeError::new_err(
                                "evaluate must return a list of (throws_to_epsilon_iqm, \
                                 final_error_mm_iqm, score) tuples",
                            )
                        })
                        .map(|v| {
                            v.into_iter()
                                .map(|(a, b, c)| TrialScore {
                                    throws_to_epsilon_iqm: a,
                                    final_error_mm_iqm: b,
                                    score: c,
                                })
                                .collect()
                        })
                };
                call().map_err(|e| {
                    let message = e.to_string();
                    raised = Some(e);
                    TuneError::Evaluator(message)
                })
            });
            if let Some(e) = raised {
                return Err(e);
            }
            result
        }
    }
    .map_err(|e| tune_error(py, &e))?;
    let mut chosen = result.chosen.clone();
    if let (Some(c), Some(record)) = (command, chosen.tuning.as_mut()) {
        record.command = c.to_owned();
    }
    let header = tune::settings_file_header(&config, writer, trials_csv_name);
    let d = PyDict::new(py);
    d.set_item(
        "settings_file",
        throwlab_eval::tuned::settings_file_toml(&chosen, &header),
    )?;
    d.set_item("trials_csv", tune::trials_csv(&result))?;
    d.set_item("best", trial_dict(py, &result.best)?)?;
    d.set_item("reference", trial_dict(py, &result.reference)?)?;
    let all = result
        .trials
        .iter()
        .map(|t| trial_dict(py, t))
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("trials", PyList::new(py, all)?)?;
    d.set_item("tuning_throws", result.tuning_throws)?;
    Ok(d)
}

/// One trial's evaluation: `settings_json` (as `tune_run` passes it) of `learner` on
/// `scenario` / `preset` and `seeds`, on a pool of `threads` threads, the GIL released.
/// Returns (throws_to_epsilon_iqm, final_error_mm_iqm, score).
#[pyfunction]
#[pyo3(signature = (learner, scenario, preset, settings_json, seeds, threads=1))]
pub fn tune_evaluate(
    py: Python<'_>,
    learner: &str,
    scenario: &str,
    preset: &str,
    settings_json: &str,
    seeds: Vec<u64>,
    threads: usize,
) -> PyResult<(f64, f64, f64)> {
    let config = tune_config(py, learner, scenario, preset, 1, (0, 0), 0)?;
    let settings: LearnerSettings = serde_json::from_str(settings_json)
        .map_err(|e| config_error(py, format!("settings_json: {e}")))?;
    if settings.learner() != learner {
        return Err(config_error(
            py,
            format!(
                "settings_json holds settings of `{}`, not of `{learner}`",
                settings.learner()
            ),
        ));
    }
    settings
        .validate()
        .map_err(|e| config_error(py, e.to_string()))?;
    if threads == 0 {
        return Err(config_error(py, "threads must be at least 1".into()));
    }
    let score = py
        .detach(|| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| TuneError::Evaluator(e.to_string()))?;
            pool.install(|| tune::evaluate_trial(&config, &settings, &seeds))
        })
        .map_err(|e| tune_error(py, &e))?;
    Ok((
        score.throws_to_epsilon_iqm,
        score.final_error_mm_iqm,
        score.score,
    ))
}
