//! The leaderboard run (SPEC §11): one job per (learner, scenario, preset, seed), run in
//! parallel (rayon) and collected in job order; external episodes checked against the
//! run; each learner's episodes of a (scenario, preset) summarised into a [`Cell`], and
//! its cost over the run into a [`LearnerCost`].
//!
//! | concern | module |
//! |---|---|
//! | the plan, its jobs, the settings of every job group, the assembly | this module |
//! | external episodes: parsing and checking them against the run | `external` |
//! | cells, curves and costs | `cells` |

use std::collections::HashMap;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use throwlab_agents::learners::{LearnerClass, LearnerSettings};

use super::classes::{class_of_run_learner, external_classes};
use super::model_worth::{model_worth_rows, seed_throws};
use super::rank::{cell_scores, overall_rows, rank_cells};
use super::statistics::{IMPROVEMENT_LEARNERS, improvement_table, statistics_rows};
use super::{
    Cell, CurveSet, FIRST_THROW_LEARNERS, FirstThrowSet, Leaderboard, LeaderboardConfig,
    LeaderboardError, LearnerCost, MAX_SEEDS,
};
use crate::figures::SeedCurves;
use crate::metrics::{EPSILON, episode_metrics, median, summarize_with};
use crate::record::EpisodeLog;
use crate::runner::Runner;
use crate::scenario::{Scenario, ScenarioKind};
use crate::tuned::{TunedFile, tuned_settings};
use throwlab_agents::learners::BuildError;

mod cells;
mod external;
#[cfg(test)]
mod tests;

use cells::*;
pub use external::{
    ExternalEpisode, MAX_EXTERNAL_FILE_BYTES, MAX_EXTERNAL_LINE_BYTES, MAX_EXTERNAL_NAME_CHARS,
    check_episode, check_learner_name, parse_external_episodes, read_external_episodes,
};
use external::{check_external, seed_coverage};

/// Runs the leaderboard: [`LeaderboardPlan::new`], every job in parallel (rayon), then
/// [`LeaderboardPlan::assemble`].
pub fn run(config: &LeaderboardConfig) -> Result<Leaderboard, LeaderboardError> {
    let t0 = Instant::now();
    let plan = LeaderboardPlan::new(config)?;
    let jobs = plan.jobs();
    let bar = ProgressBar::with_draw_target(
        Some(jobs as u64),
        if config.progress {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        ProgressStyle::with_template(
            "leaderboard [{bar:40}] {pos}/{len} episodes ({elapsed} / eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results: Vec<Result<EpisodeResult, LeaderboardError>> = (0..jobs)
        .into_par_iter()
        .map(|j| {
            let result = plan.run_job(j);
            bar.inc(1);
            result
        })
        .collect();
    bar.finish_and_clear();
    let results: Vec<EpisodeResult> = results.into_iter().collect::<Result<_, _>>()?;
    plan.assemble(
        results,
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
    )
}

/// One episode's result, as [`LeaderboardPlan::run_job`] returns it and
/// [`LeaderboardPlan::assemble`] takes it: the log and the episode's wall time (learner +
/// simulator, s; timing). It serialises to JSON without loss (floats round-trip), so a
/// job can run in another process or on another machine (`python -m throwlab.sweep
/// --ray`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// The episode.
    pub log: EpisodeLog,
    /// Its wall time, s (timing).
    pub seconds: f64,
}

/// What job `j` of a plan runs (see [`LeaderboardPlan::job`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct JobId {
    /// Learner (registry name).
    pub learner: String,
    /// Scenario name.
    pub scenario: String,
    /// Preset name.
    pub preset: String,
    /// Seed.
    pub seed: u64,
}

/// A checked leaderboard run, split into jobs that can run anywhere: every (learner,
/// scenario, preset, seed) episode is job `j` of 0..[`jobs`](Self::jobs), learner-major,
/// then scenario, then preset, then seed; [`run_job`](Self::run_job) runs one (a pure
/// function of the plan and `j`), [`assemble`](Self::assemble) turns all their results
/// into the [`Leaderboard`]. [`run`] is the three in one process; `throwlab.sweep`
/// (bindings) runs the jobs on Ray tasks and gets the same leaderboard, timing aside.
#[derive(Debug, Clone)]
pub struct LeaderboardPlan {
    config: LeaderboardConfig,
    /// The settings of every (learner, scenario, preset) group, learner-major.
    settings: Vec<(Option<LearnerSettings>, String)>,
    scenarios: Vec<Scenario>,
    external_learners: Vec<String>,
    /// The class of every learner: the run's, then the external ones ([`super::classes`]).
    classes: Vec<LearnerClass>,
}

impl LeaderboardPlan {
    /// Checks `config` (something to run, no name given twice, the seed limit, settings,
    /// tuned files against the seeds, every learner buildable, external episodes replayed)
    /// and plans its jobs.
    pub fn new(config: &LeaderboardConfig) -> Result<Self, LeaderboardError> {
        if config.learners.is_empty()
            || config.scenarios.is_empty()
            || config.presets.is_empty()
            || config.seeds == 0
        {
            return Err(LeaderboardError::NothingToRun);
        }
        check_unique("--learners", config.learners.iter().map(String::as_str))?;
        check_unique("--scenarios", config.scenarios.iter().map(|k| k.name()))?;
        check_unique("--presets", config.presets.iter().map(|p| p.name()))?;
        if config.seeds > MAX_SEEDS {
            return Err(LeaderboardError::TooManySeeds {
                seeds: config.seeds,
                max: MAX_SEEDS,
            });
        }
        let settings = settings_table(config)?;
        let scenarios: Vec<Scenario> = config
            .scenarios
            .iter()
            .flat_map(|&k| config.presets.iter().map(move |&p| Scenario::new(k, p)))
            .collect();
        let external_learners = check_external(config, &scenarios)?;
        let classes = config
            .learners
            .iter()
            .map(|l| class_of_run_learner(&config.registry, l))
            .chain(
                external_classes(config, &external_learners)?
                    .into_iter()
                    .map(Ok),
            )
            .collect::<Result<_, _>>()?;
        Ok(LeaderboardPlan {
            config: config.clone(),
            settings,
            scenarios,
            external_learners,
            classes,
        })
    }

    /// The configuration planned.
    pub fn config(&self) -> &LeaderboardConfig {
        &self.config
    }

    /// Number of jobs: learners × scenarios × presets × seeds.
    pub fn jobs(&self) -> usize {
        self.config.learners.len() * self.scenarios.len() * self.config.seeds as usize
    }

    /// (learner index, scenario index, seed) of job `j` (< [`jobs`](Self::jobs)).
    fn indices(&self, j: usize) -> (usize, usize, u64) {
        let (ns, seeds) = (self.scenarios.len(), self.config.seeds as usize);
        (j / (ns * seeds), (j / seeds) % ns, (j % seeds) as u64)
    }

    /// What job `j` runs; `None` past the last job.
    pub fn job(&self, j: usize) -> Option<JobId> {
        (j < self.jobs()).then(|| {
            let (li, si, seed) = self.indices(j);
            JobId {
                learner: self.config.learners[li].clone(),
                scenario: self.scenarios[si].kind.name().to_owned(),
                preset: self.scenarios[si].preset.name().to_owned(),
                seed,
            }
        })
    }

    /// Runs job `j`: builds its learner with its settings and runs the episode.
    pub fn run_job(&self, j: usize) -> Result<EpisodeResult, LeaderboardError> {
        if j >= self.jobs() {
            return Err(LeaderboardError::NoSuchJob {
                job: j,
                jobs: self.jobs(),
            });
        }
        let (li, si, seed) = self.indices(j);
        let name = &self.config.learners[li];
        let scenario = &self.scenarios[si];
        let (given, _) = &self.settings[li * self.scenarios.len() + si];
        let params = self.config.params;
        let mut learner = self.config.registry.build(name, params, given.as_ref())?;
        let t = Instant::now();
        let log = Runner::new(params)
            .run_episode(scenario, learner.as_mut(), seed, &mut [])
            .map_err(|source| LeaderboardError::Episode {
                learner: name.clone(),
                scenario: scenario.kind.name().into(),
                preset: scenario.preset.name().into(),
                seed,
                source: Box::new(source),
            })?;
        Ok(EpisodeResult {
            log,
            seconds: t.elapsed().as_secs_f64(),
        })
    }

    /// The leaderboard from the results of every job, in job order. `seconds_before` is
    /// the wall time already spent (planning and running the jobs, s), to which the
    /// assembly's own time is added; `threads` is the number of workers that ran the jobs
    /// (both timing context). A missing result, or one of another job, is a
    /// [`LeaderboardError::Results`] naming the job.
    pub fn assemble(
        &self,
        results: Vec<EpisodeResult>,
        seconds_before: f64,
        threads: usize,
    ) -> Result<Leaderboard, LeaderboardError> {
        let t0 = Instant::now();
        if results.len() != self.jobs() {
            return Err(LeaderboardError::Results {
                job: results.len().min(self.jobs()),
                reason: format!(
                    "{} results for {} jobs; give one result per job, in job order",
                    results.len(),
                    self.jobs()
                ),
            });
        }
        for (j, r) in results.iter().enumerate() {
            let (_, si, _) = self.indices(j);
            let s = &self.scenarios[si];
            let log = &r.log;
            let id = self.job(j).expect("j < jobs");
            if log.learner != id.learner
                || log.scenario != id.scenario
                || log.preset != id.preset
                || log.seed != id.seed
            {
                return Err(LeaderboardError::Results {
                    job: j,
                    reason: format!(
                        "it is {} / {} / {} / seed {}, but job {j} is {} / {} / {} / seed {}",
                        log.learner,
                        log.scenario,
                        log.preset,
                        log.seed,
                        id.learner,
                        id.scenario,
                        id.preset,
                        id.seed
                    ),
                });
            }
            if log.throws.len() != s.env.max_throws as usize {
                return Err(LeaderboardError::Results {
                    job: j,
                    reason: format!(
                        "it has {} throws; its scenario has {}",
                        log.throws.len(),
                        s.env.max_throws
                    ),
                });
            }
        }
        let mut board = self.assemble_checked(results);
        board.wall_seconds = seconds_before + t0.elapsed().as_secs_f64();
        board.threads = threads;
        Ok(board)
    }

    /// [`assemble`](Self::assemble) once the results are known to match the jobs.
    fn assemble_checked(&self, results: Vec<EpisodeResult>) -> Leaderboard {
        let config = &self.config;
        let scenarios = &self.scenarios;
        let settings = &self.settings;
        let external_learners = self.external_learners.clone();
        let unverified_learners = if config.unverified_external {
            external_learners.clone()
        } else {
            Vec::new()
        };
        let results: Vec<(EpisodeLog, f64)> =
            results.into_iter().map(|r| (r.log, r.seconds)).collect();
        let seeds = config.seeds as usize;
        let ns = scenarios.len();
        let mut cells = Vec::new();
        let mut curves: Vec<CurveSet> = scenarios
            .iter()
            .map(|s| {
                (
                    (s.kind.name().to_owned(), s.preset.name().to_owned()),
                    Vec::new(),
                )
            })
            .collect();
        let mut first_throws: Vec<FirstThrowSet> = Vec::new();
        for (si, s) in scenarios.iter().enumerate() {
            if s.kind != ScenarioKind::Generalize {
                continue;
            }
            let per_learner: Vec<(String, crate::figures::FirstThrows)> = FIRST_THROW_LEARNERS
                .iter()
                .filter_map(|name| {
                    let li = config.learners.iter().position(|l| l == name)?;
                    let points = chunk_of(&results, li, si, ns, seeds)
                        .iter()
                        .flat_map(|(l, _)| unseen_first_throws(s, l))
                        .collect();
                    Some(((*name).to_owned(), points))
                })
                .collect();
            if !per_learner.is_empty() {
                first_throws.push((
                    (s.kind.name().to_owned(), s.preset.name().to_owned()),
                    per_learner,
                ));
            }
        }
        let mut costs = Vec::new();
        // The cells of the run's learners, in parallel (the bootstrap is their main cost) and
        // in job order.
        let chunk = |li: usize, si: usize| {
            let start = (li * ns + si) * seeds;
            &results[start..start + seeds]
        };
        let mut own_cells: Vec<Option<Cell>> = (0..config.learners.len() * ns)
            .into_par_iter()
            .map(|i| {
                let (li, si) = (i / ns, i % ns);
                let logs: Vec<&EpisodeLog> = chunk(li, si).iter().map(|(l, _)| l).collect();
                let secs: f64 = chunk(li, si).iter().map(|(_, s)| s).sum();
                let mut cell = cell_of(
                    &config.learners[li],
                    self.classes[li],
                    &scenarios[si],
                    &logs,
                    secs,
                    config.statistics,
                );
                cell.settings.clone_from(&settings[li * ns + si].1);
                Some(cell)
            })
            .collect();
        for (li, name) in config.learners.iter().enumerate() {
            let mut episodes: Vec<&EpisodeLog> = Vec::new();
            let mut total = 0.0;
            for (si, _) in scenarios.iter().enumerate() {
                let chunk = chunk(li, si);
                let logs: Vec<&EpisodeLog> = chunk.iter().map(|(l, _)| l).collect();
                let secs: f64 = chunk.iter().map(|(_, s)| s).sum();
                total += secs;
                cells.extend(own_cells[li * ns + si].take());
                curves[si].1.push((name.clone(), error_curves(&logs)));
                episodes.extend(logs);
            }
            costs.push(cost_of(name, &episodes, total));
        }
        for (ei, name) in external_learners.iter().enumerate() {
            let class = self.classes[config.learners.len() + ei];
            let mut episodes: Vec<&EpisodeLog> = Vec::new();
            for (si, scenario) in scenarios.iter().enumerate() {
                let logs: Vec<&EpisodeLog> = config
                    .external
                    .iter()
                    .map(|e| &e.log)
                    .filter(|l| {
                        &l.learner == name
                            && l.scenario == scenario.kind.name()
                            && l.preset == scenario.preset.name()
                    })
                    .collect();
                if logs.is_empty() {
                    continue;
                }
                let mut cell = cell_of(name, class, scenario, &logs, 0.0, config.statistics);
                cell.settings = "external".into();
                cell.coverage = seed_coverage(&logs, config.seeds);
                cells.push(cell);
                curves[si].1.push((name.clone(), error_curves(&logs)));
                episodes.extend(logs);
            }
            costs.push(cost_of(name, &episodes, 0.0));
        }
        let grouped = rank_cells(scenarios, &cells);
        let everyone: Vec<String> = config
            .learners
            .iter()
            .chain(&external_learners)
            .cloned()
            .collect();
        let overall = overall_rows(&everyone, &self.classes, &grouped);
        let ranked: Vec<String> = overall.iter().map(|r| r.learner.clone()).collect();
        let overall_statistics = statistics_rows(&ranked, &grouped, config.statistics);
        let top = &ranked[..ranked.len().min(IMPROVEMENT_LEARNERS)];
        let probability_of_improvement = improvement_table(top, &grouped);
        let groups: Vec<(String, String)> = scenarios
            .iter()
            .map(|s| (s.kind.name().to_owned(), s.preset.name().to_owned()))
            .collect();
        let run_seeds: Vec<u64> = (0..config.seeds).collect();
        let model_worth = model_worth_rows(&groups, &grouped, &run_seeds, config.statistics);
        Leaderboard {
            seeds: config.seeds,
            learners: config.learners.clone(),
            scenarios: config
                .scenarios
                .iter()
                .map(|k| k.name().to_owned())
                .collect(),
            presets: config.presets.iter().map(|p| p.name().to_owned()).collect(),
            epsilon: EPSILON,
            cells: grouped,
            overall,
            overall_statistics,
            probability_of_improvement,
            model_worth,
            costs,
            external_learners,
            unverified_learners,
            wall_seconds: 0.0,
            threads: 0,
            curves,
            first_throws,
        }
    }
}

/// A [`LeaderboardError::Duplicate`] for the first value of `values` given twice.
fn check_unique<'a>(
    argument: &'static str,
    values: impl Iterator<Item = &'a str>,
) -> Result<(), LeaderboardError> {
    let mut seen = std::collections::HashSet::new();
    for v in values {
        if !seen.insert(v) {
            return Err(LeaderboardError::Duplicate {
                argument,
                value: throwlab_env::clip(v),
            });
        }
    }
    Ok(())
}

/// The settings of every (learner, scenario) job group, learner-major: given settings,
/// else a tuned file (one of `config.tuned_files`, else a committed one) if
/// `config.tuned`, else the reference; with the label the cell reports. Given settings and
/// tuned files are checked against the learner's registry entry and completed.
fn settings_table(
    config: &LeaderboardConfig,
) -> Result<Vec<(Option<LearnerSettings>, String)>, LeaderboardError> {
    let registry = &config.registry;
    for (i, s) in config.settings.iter().enumerate() {
        if config.settings[..i]
            .iter()
            .any(|o| o.learner() == s.learner())
        {
            return Err(LeaderboardError::DuplicateSettings(s.learner().to_owned()));
        }
        if !config.learners.iter().any(|l| l == s.learner()) {
            return Err(LeaderboardError::SettingsOutsideRun(s.learner().to_owned()));
        }
    }
    let mut table = Vec::new();
    for name in &config.learners {
        let given = config.settings.iter().find(|s| s.learner() == name);
        for kind in &config.scenarios {
            let tuned = || {
                config
                    .tuned_files
                    .iter()
                    .find(|t| t.scenario == kind.name() && t.file.settings.learner() == name)
                    .cloned()
                    .or_else(|| {
                        tuned_settings(name, kind.name()).map(|t| TunedFile {
                            scenario: kind.name().to_owned(),
                            path: t.path.to_owned(),
                            file: t.file,
                        })
                    })
            };
            let entry = if let Some(s) = given {
                (
                    Some(registry.resolve(s).map_err(BuildError::from)?),
                    "given".to_owned(),
                )
            } else if let Some(t) = config.tuned.then(tuned).flatten() {
                if let Some(r) = &t.file.tuning
                    && r.seeds[0] < config.seeds
                {
                    return Err(LeaderboardError::SeedsOverlapTuning {
                        seeds: config.seeds,
                        path: t.path,
                        first: r.seeds[0],
                        last: r.seeds[1],
                    });
                }
                let settings = registry
                    .resolve(&t.file.settings)
                    .map_err(BuildError::from)?;
                (Some(settings), format!("tuned: {}", t.path))
            } else {
                (None, "reference".to_owned())
            };
            registry.build(name, config.params, entry.0.as_ref())?;
            for _ in &config.presets {
                table.push(entry.clone());
            }
        }
    }
    Ok(table)
}
