//! The leaderboard run (SPEC §11): one job per (learner, scenario, preset, seed), run in
//! parallel (rayon) and collected in job order; external episodes checked against the
//! run; each learner's episodes of a (scenario, preset) summarised into a [`Cell`], and
//! its cost over the run into a [`LearnerCost`].

use std::collections::HashMap;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use throwlab_agents::learners::{LearnerClass, LearnerSettings, build_learner_with};
use throwlab_env::Readable;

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
use crate::tuned::tuned_settings;

/// Reads external episodes, one [`EpisodeLog`] as JSON per line (blank lines skipped);
/// `source` names the input in errors. Each episode must be rankable (see
/// [`check_episode`]) and appear once per (learner, scenario, preset, seed); a line that
/// is not is a [`LeaderboardError::ExternalInvalid`] naming the line and the field.
pub fn parse_external_episodes(
    text: &str,
    source: &str,
) -> Result<Vec<EpisodeLog>, LeaderboardError> {
    let mut logs: Vec<EpisodeLog> = Vec::new();
    let mut seen: HashMap<(String, String, String, u64), usize> = HashMap::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let invalid = |(field, reason): (String, String)| LeaderboardError::ExternalInvalid {
            input: source.to_owned(),
            line: i + 1,
            field,
            reason,
        };
        let log: EpisodeLog =
            serde_json::from_str(line).map_err(|error| LeaderboardError::ExternalNotAnEpisode {
                input: source.to_owned(),
                line: i + 1,
                error,
            })?;
        check_episode(&log).map_err(invalid)?;
        let key = episode_key(&log);
        if let Some(first) = seen.get(&key) {
            return Err(invalid(duplicate(*first, "line")));
        }
        seen.insert(key, i + 1);
        logs.push(log);
    }
    Ok(logs)
}

fn episode_key(log: &EpisodeLog) -> (String, String, String, u64) {
    (
        log.learner.clone(),
        log.scenario.clone(),
        log.preset.clone(),
        log.seed,
    )
}

fn duplicate(first: usize, unit: &str) -> (String, String) {
    (
        "seed".into(),
        format!(
            "repeats the episode (learner, scenario, preset, seed) of {unit} {first}; give \
             each seed once"
        ),
    )
}

/// Whether an external episode can be ranked: returns the first bad field and what it must
/// be. The learner name is non-empty, printable and free of `|` and backticks (it becomes
/// a Markdown table cell); throw numbers run 1..=n in order; `error_norm` is finite and
/// >= 0 or absent (unmeasured); the measured apex, goal and reward are finite.
pub fn check_episode(log: &EpisodeLog) -> Result<(), (String, String)> {
    let bad = |field: &str, reason: &str| Err((field.to_owned(), reason.to_owned()));
    if log.learner.trim().is_empty() {
        return bad("learner", "is empty; name the learner");
    }
    if log
        .learner
        .chars()
        .any(|c| c.is_control() || c == '|' || c == '`')
    {
        return bad(
            "learner",
            "holds a control character (e.g. a newline), `|` or a backtick; use printable \
             characters without them",
        );
    }
    for (i, r) in log.throws.iter().enumerate() {
        let field = |name: &str| format!("throws[{i}].{name}");
        let bad = |name: &str, reason: String| Err((field(name), reason));
        if r.throw as usize != i + 1 {
            return bad(
                "throw",
                format!("is {}; throws must be numbered 1..=n in order", r.throw),
            );
        }
        if let Some(e) = r.error_norm
            && !(e.is_finite() && e >= 0.0)
        {
            return bad(
                "error_norm",
                format!(
                    "is {}; it must be finite and >= 0 (or absent when unmeasured)",
                    Readable(e)
                ),
            );
        }
        if let Some(a) = r.measured_apex
            && !a.iter().all(|v| v.is_finite())
        {
            return bad("measured_apex", "must be finite".into());
        }
        if !r.goal.iter().all(|v| v.is_finite()) {
            return bad("goal", "must be finite".into());
        }
        if !r.reward.is_finite() {
            return bad(
                "reward",
                format!("is {}; it must be finite", Readable(r.reward)),
            );
        }
        if !(r.delta_u.is_finite() && r.delta_u >= 0.0) {
            return bad("delta_u", "must be finite and >= 0".into());
        }
        if !(r.update_micros.is_finite() && r.update_micros >= 0.0) {
            return bad("update_micros", "must be finite and >= 0".into());
        }
    }
    Ok(())
}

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
    /// Checks `config` (something to run, the seed limit, settings, tuned files against
    /// the seeds, every learner buildable, external episodes) and plans its jobs.
    pub fn new(config: &LeaderboardConfig) -> Result<Self, LeaderboardError> {
        if config.learners.is_empty()
            || config.scenarios.is_empty()
            || config.presets.is_empty()
            || config.seeds == 0
        {
            return Err(LeaderboardError::NothingToRun);
        }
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
            .map(|l| class_of_run_learner(l))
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
        let mut learner = build_learner_with(name, params, given.as_ref())?;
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
            wall_seconds: 0.0,
            threads: 0,
            curves,
            first_throws,
        }
    }
}

/// The results of learner `li` on scenario `si` (job order: learner, scenario, seed).
fn chunk_of<T>(results: &[T], li: usize, si: usize, ns: usize, seeds: usize) -> &[T] {
    let start = (li * ns + si) * seeds;
    &results[start..start + seeds]
}

/// (goal, ‖e‖ mm) of the first throw at each goal of the `unseen` segment (measured ones).
fn unseen_first_throws(scenario: &Scenario, log: &EpisodeLog) -> crate::figures::FirstThrows {
    let mut seen: Vec<[f64; 2]> = Vec::new();
    let mut out = Vec::new();
    for (i, r) in log.throws.iter().enumerate() {
        if seen.contains(&r.goal) {
            continue;
        }
        seen.push(r.goal);
        if scenario.segment_of(i) == "unseen"
            && let Some(e) = r.error_norm
        {
            out.push((r.goal, e * 1e3));
        }
    }
    out
}

/// The settings of every (learner, scenario) job group, learner-major: given settings,
/// else the committed tuned file (if `config.tuned`), else the reference; with the label
/// the cell reports.
fn settings_table(
    config: &LeaderboardConfig,
) -> Result<Vec<(Option<LearnerSettings>, String)>, LeaderboardError> {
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
            let entry = if let Some(s) = given {
                (Some(s.clone()), "given".to_owned())
            } else if let Some(t) = config
                .tuned
                .then(|| tuned_settings(name, kind.name()))
                .flatten()
            {
                if let Some(r) = &t.file.tuning
                    && r.seeds[0] < config.seeds
                {
                    return Err(LeaderboardError::SeedsOverlapTuning {
                        seeds: config.seeds,
                        path: t.path.to_owned(),
                        first: r.seeds[0],
                        last: r.seeds[1],
                    });
                }
                (Some(t.file.settings), format!("tuned: {}", t.path))
            } else {
                (None, "reference".to_owned())
            };
            build_learner_with(name, config.params, entry.0.as_ref())?;
            for _ in &config.presets {
                table.push(entry.clone());
            }
        }
    }
    Ok(table)
}

/// Checks the external episodes against the run; returns their learners in order of
/// first appearance.
fn check_external(
    config: &LeaderboardConfig,
    scenarios: &[Scenario],
) -> Result<Vec<String>, LeaderboardError> {
    let mut names: Vec<String> = Vec::new();
    let mut seen: HashMap<(String, String, String, u64), usize> = HashMap::new();
    for (i, log) in config.external.iter().enumerate() {
        let invalid = |(field, reason): (String, String)| LeaderboardError::ExternalInvalid {
            input: "external episodes".into(),
            line: i + 1,
            field,
            reason,
        };
        check_episode(log).map_err(invalid)?;
        if let Some(first) = seen.insert(episode_key(log), i + 1) {
            return Err(invalid(duplicate(first, "episode")));
        }
        if config.learners.contains(&log.learner) {
            return Err(LeaderboardError::ExternalNameTaken {
                learner: log.learner.clone(),
            });
        }
        let Some(scenario) = scenarios
            .iter()
            .find(|s| s.kind.name() == log.scenario && s.preset.name() == log.preset)
        else {
            return Err(LeaderboardError::ExternalOutsideRun {
                learner: log.learner.clone(),
                seed: log.seed,
                scenario: log.scenario.clone(),
                preset: log.preset.clone(),
            });
        };
        let len = scenario.env.max_throws as usize;
        if log.throws.len() != len {
            return Err(LeaderboardError::ExternalLength {
                learner: log.learner.clone(),
                seed: log.seed,
                scenario: log.scenario.clone(),
                preset: log.preset.clone(),
                throws: log.throws.len(),
                expected: len,
            });
        }
        if !names.contains(&log.learner) {
            names.push(log.learner.clone());
        }
    }
    Ok(names)
}

/// The cell of `name` (of class `class`) on `scenario` from its episodes; `seconds` is
/// their wall time; `intervals`: with the bootstrap intervals.
fn cell_of(
    name: &str,
    class: LearnerClass,
    scenario: &Scenario,
    logs: &[&EpisodeLog],
    seconds: f64,
    intervals: bool,
) -> Cell {
    let per_seed: Vec<_> = logs
        .iter()
        .map(|l| episode_metrics(scenario, l, EPSILON))
        .collect();
    let segments = summarize_with(&per_seed, intervals);
    let (score_throws_to_epsilon, score_final_error_mm) = cell_scores(&segments);
    Cell {
        learner: name.to_owned(),
        learner_class: class,
        scenario: scenario.kind.name().into(),
        preset: scenario.preset.name().into(),
        rank: 0,
        score_throws_to_epsilon,
        score_final_error_mm,
        segments,
        training_throws: logs.first().map_or(0, |l| l.training_throws),
        settings: String::new(),
        episode_millis: seconds / logs.len().max(1) as f64 * 1e3,
        per_seed: seed_throws(logs, &per_seed),
    }
}

/// ‖e‖ per throw per episode.
fn error_curves(logs: &[&EpisodeLog]) -> SeedCurves {
    logs.iter()
        .map(|l| l.throws.iter().map(|r| r.error_norm).collect())
        .collect()
}

/// The cost row of `name` over its episodes; `seconds` is their total wall time.
fn cost_of(name: &str, episodes: &[&EpisodeLog], seconds: f64) -> LearnerCost {
    let updates: Vec<f64> = episodes
        .iter()
        .flat_map(|l| l.throws.iter().map(|r| r.update_micros))
        .collect();
    LearnerCost {
        learner: name.to_owned(),
        episodes: episodes.len(),
        throws: episodes.iter().map(|l| l.throws.len()).sum(),
        training_throws: episodes
            .iter()
            .map(|l| l.training_throws)
            .max()
            .unwrap_or(0),
        total_seconds: seconds,
        update_micros_median: median(&updates),
        update_micros_mean: updates.iter().sum::<f64>() / updates.len().max(1) as f64,
    }
}

#[cfg(test)]
mod tests {
    use throwlab_agents::learners::build_learner;
    use throwlab_agents::model::ModelParams;
    use throwlab_env::NoisePreset;

    use super::*;
    use crate::leaderboard::{Thresholds, check};
    use crate::scenario::ScenarioKind;

    fn small() -> LeaderboardConfig {
        LeaderboardConfig {
            learners: vec!["model-inverse".into(), "newton-ilc".into()],
            scenarios: vec![ScenarioKind::Paper],
            presets: vec![NoisePreset::Paper],
            seeds: 2,
            ..LeaderboardConfig::default()
        }
    }

    #[test]
    fn deterministic_and_ranked() {
        let a = run(&small()).expect("run");
        let b = run(&small()).expect("run");
        assert_eq!(untimed(&a), untimed(&b));
        assert_eq!(a.cells[0].learner, "newton-ilc");
        assert_eq!(a.cells[0].rank, 1);
        assert!(a.to_markdown().contains("| 1 | `newton-ilc` |"));
        assert_eq!(a.to_csv().lines().count(), 1 + 2 * 2);
        assert_eq!(a.figures().expect("figures").len(), 2); // errors, profile
    }

    /// The cells and costs without their timing fields.
    fn untimed(board: &Leaderboard) -> (Vec<Cell>, Vec<LearnerCost>) {
        let cells = board
            .cells
            .iter()
            .map(|c| {
                let mut c = c.clone();
                c.episode_millis = 0.0;
                for s in &mut c.segments {
                    s.update_micros_median = 0.0;
                }
                c
            })
            .collect();
        let costs = board
            .costs
            .iter()
            .map(|c| LearnerCost {
                total_seconds: 0.0,
                update_micros_median: 0.0,
                update_micros_mean: 0.0,
                ..c.clone()
            })
            .collect();
        (cells, costs)
    }

    #[test]
    fn jobs_run_elsewhere_through_json_assemble_into_the_same_leaderboard() {
        let config = LeaderboardConfig {
            scenarios: vec![ScenarioKind::Paper, ScenarioKind::Generalize],
            presets: vec![NoisePreset::Paper, NoisePreset::Windy],
            ..small()
        };
        let direct = run(&config).expect("run");
        let plan = LeaderboardPlan::new(&config).expect("plan");
        assert_eq!(plan.jobs(), 2 * 2 * 2 * 2);
        let last = plan.job(plan.jobs() - 1).expect("last job");
        assert_eq!(
            (
                last.learner.as_str(),
                last.scenario.as_str(),
                last.preset.as_str(),
                last.seed
            ),
            ("newton-ilc", "generalize", "windy", 1)
        );
        assert!(plan.job(plan.jobs()).is_none());
        // Jobs run in reverse order, one at a time, and sent through JSON text.
        let mut results: Vec<EpisodeResult> = (0..plan.jobs())
            .rev()
            .map(|j| {
                let text = serde_json::to_string(&plan.run_job(j).expect("job")).unwrap();
                serde_json::from_str(&text).expect("parse")
            })
            .collect();
        results.reverse();
        let board = plan.assemble(results.clone(), 1.5, 7).expect("assemble");
        assert_eq!(untimed(&board), untimed(&direct));
        assert_eq!(board.overall, direct.overall);
        assert_eq!(board.threads, 7);
        assert!(board.wall_seconds >= 1.5);
        assert_eq!(board.curves.len(), direct.curves.len());
        // Raw bits of every logged float survive the round trip.
        let bits = |b: &[EpisodeResult]| -> Vec<u64> {
            b.iter()
                .flat_map(|r| r.log.throws.iter())
                .flat_map(|t| {
                    [
                        t.reward.to_bits(),
                        t.error_norm.unwrap_or(f64::NAN).to_bits(),
                    ]
                })
                .collect()
        };
        let fresh: Vec<EpisodeResult> =
            (0..plan.jobs()).map(|j| plan.run_job(j).unwrap()).collect();
        assert_eq!(bits(&results), bits(&fresh));
    }

    #[test]
    fn results_that_are_not_the_plans_jobs_are_named_errors() {
        let plan = LeaderboardPlan::new(&small()).expect("plan");
        let results: Vec<EpisodeResult> =
            (0..plan.jobs()).map(|j| plan.run_job(j).unwrap()).collect();
        let short = plan.assemble(results[..3].to_vec(), 0.0, 1).unwrap_err();
        assert!(
            short.to_string().contains("3 results for 4 jobs"),
            "{short}"
        );
        let mut swapped = results.clone();
        swapped.swap(0, 1);
        let e = plan.assemble(swapped, 0.0, 1).unwrap_err().to_string();
        assert!(
            e.starts_with("result of job 0:") && e.contains("seed 1"),
            "{e}"
        );
        let mut cut = results;
        cut[2].log.throws.pop();
        let e = plan.assemble(cut, 0.0, 1).unwrap_err().to_string();
        assert!(e.contains("job 2") && e.contains("31 throws"), "{e}");
        let e = plan.run_job(4).unwrap_err().to_string();
        assert!(e.contains("jobs 0..4"), "{e}");
    }

    #[test]
    fn external_episodes_are_scored_like_the_runs_own() {
        // Write a run's episodes as JSON lines under another name, read them back as
        // external episodes: their cell must equal the original learner's cell.
        let plain = run(&small()).expect("run");
        let runner = Runner::new(ModelParams::default());
        let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
        let text: String = (0..2)
            .map(|seed| {
                let mut learner = build_learner("model-inverse", ModelParams::default()).unwrap();
                let mut log = runner
                    .run_episode(&scenario, learner.as_mut(), seed, &mut [])
                    .unwrap();
                log.learner = "ext-model-inverse".into();
                serde_json::to_string(&log).unwrap() + "\n"
            })
            .collect();
        let external = parse_external_episodes(&text, "test").expect("parse");
        let board = run(&LeaderboardConfig {
            external,
            ..small()
        })
        .expect("run");
        assert_eq!(
            board.external_learners,
            vec!["ext-model-inverse".to_owned()]
        );
        let ours = plain.cell("model-inverse", "paper", "paper").unwrap();
        let theirs = board.cell("ext-model-inverse", "paper", "paper").unwrap();
        let strip = |c: &Cell| {
            c.segments
                .iter()
                .map(|s| {
                    let mut s = s.clone();
                    s.update_micros_median = 0.0;
                    s
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(ours), strip(theirs));
        assert_eq!(board.episodes(), 2 * 2 + 2);
        assert!(board.to_markdown().contains("`ext-model-inverse`"));
        // The thresholds check covers the run's own learners only.
        assert!(!board.learners.contains(&"ext-model-inverse".to_owned()));
    }

    #[test]
    fn bad_external_episodes_are_named_errors() {
        let runner = Runner::new(ModelParams::default());
        let scenario = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
        let mut learner = build_learner("model-inverse", ModelParams::default()).unwrap();
        let log = runner
            .run_episode(&scenario, learner.as_mut(), 0, &mut [])
            .unwrap();
        let with = |f: &dyn Fn(&mut EpisodeLog)| {
            let mut l = log.clone();
            l.learner = "ext".into();
            f(&mut l);
            run(&LeaderboardConfig {
                external: vec![l],
                ..small()
            })
            .map(|_| ())
            .unwrap_err()
            .to_string()
        };
        assert!(with(&|l| l.learner = "newton-ilc".into()).contains("like a learner of this run"));
        assert!(with(&|l| l.scenario = "juggle".into()).contains("does not include"));
        assert!(with(&|l| l.preset = "windy".into()).contains("--presets"));
        assert!(
            with(&|l| {
                l.throws.pop();
            })
            .contains("has 31 throws; the scenario has 32")
        );
        let e = parse_external_episodes("\n{\"learner\": 1}\n", "f.jsonl").unwrap_err();
        assert!(e.to_string().contains("f.jsonl, line 2"), "{e}");
    }

    #[test]
    fn thresholds_parse_and_fail_with_names() {
        let board = run(&small()).expect("run");
        let t = Thresholds::from_toml_str(
            r#"
            [check]
            scenario = "paper"
            preset = "paper"
            [learners.newton-ilc]
            max_throws_to_epsilon_median = 30
            [learners.model-inverse]
            max_final_error_mm_median = 100.0
            [learners.model-inverse.segment.goal-2]
            max_final_error_mm_median = 1.0
            "#,
        )
        .expect("parse");
        let f = check(&board, &t);
        assert!(!f.is_empty());
        assert!(f.iter().all(|x| x.learner == "model-inverse"), "{f:?}");
        assert_eq!(f.len(), 1, "{f:?}");
        assert!(
            f[0].message.contains("model-inverse")
                && f[0].message.contains("max_final_error_mm_median")
        );
        assert!(f[0].message.contains("goal-2"));
        assert!(Thresholds::from_toml_str("[check]\n[learners.x]\nmax_typo = 1\n").is_err());
        let missing = Thresholds::from_toml_str("[check]\n").expect("parse");
        assert_eq!(check(&board, &missing).len(), 2);
    }
}
