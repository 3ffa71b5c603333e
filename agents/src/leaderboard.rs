//! The leaderboard (SPEC §11): every learner × scenario × preset × seed, run in parallel
//! (rayon) and deterministically, summarised per goal segment, ranked, written as
//! Markdown, JSON and CSV with one error-per-throw figure per scenario and preset, and
//! checked against thresholds kept in the repository (`leaderboard-thresholds.toml`).
//!
//! Determinism: every episode is a pure function of (learner, scenario, preset, seed);
//! results are collected in job order, so the tables are identical for any thread count
//! and run, except the timing columns (update µs, cost per episode, wall time).
//!
//! Ranking within a (scenario, preset) cell: by the mean over segments of the median
//! throws to ε (a segment never reaching ε counts as len + 1), then by the mean over
//! segments of the median final error. The overall table ranks by the mean over cells of
//! the same score.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use throwlab_env::NoisePreset;

use crate::figures;
use crate::learners::{LEARNER_NAMES, build_learner};
use crate::metrics::{EPSILON, SegmentSummary, episode_metrics, median, summarize};
use crate::model::ModelParams;
use crate::runner::{EpisodeLog, Runner};
use crate::scenario::{Scenario, ScenarioKind};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderboardConfig {
    /// Learner names (registry names).
    pub learners: Vec<String>,
    /// Scenarios.
    pub scenarios: Vec<ScenarioKind>,
    /// Noise presets.
    pub presets: Vec<NoisePreset>,
    /// Seeds 0..seeds per (learner, scenario, preset).
    pub seeds: u64,
    /// Nominal model of the learners.
    pub params: ModelParams,
    /// Show an indicatif progress bar.
    pub progress: bool,
    /// Episodes run outside this process, in the runner's [`EpisodeLog`] form (for
    /// example stable-baselines3 agents from `bindings/examples/sb3_compare.py
    /// --episodes`): each (learner, scenario, preset) that has episodes becomes a cell
    /// beside the Rust learners, with the same metrics. Their learner names must differ
    /// from `learners`, and their scenario and preset must be part of the run. Default
    /// none.
    pub external: Vec<EpisodeLog>,
}

impl Default for LeaderboardConfig {
    /// The full run: every registered learner, every scenario, presets paper, windy and
    /// noisy-camera, 32 seeds.
    fn default() -> Self {
        LeaderboardConfig {
            learners: LEARNER_NAMES.iter().map(|s| (*s).to_owned()).collect(),
            scenarios: ScenarioKind::ALL.to_vec(),
            presets: vec![
                NoisePreset::Paper,
                NoisePreset::Windy,
                NoisePreset::NoisyCamera,
            ],
            seeds: 32,
            params: ModelParams::default(),
            progress: false,
            external: Vec::new(),
        }
    }
}

/// Reads external episodes, one [`EpisodeLog`] as JSON per line (blank lines skipped);
/// `source` names the input in errors.
pub fn parse_external_episodes(
    text: &str,
    source: &str,
) -> Result<Vec<EpisodeLog>, LeaderboardError> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            serde_json::from_str(line).map_err(|e| {
                LeaderboardError::Config(format!(
                    "{source}, line {}: not an episode log ({e}); write one EpisodeLog as \
                     JSON per line (see `bindings/examples/sb3_compare.py --episodes`)",
                    i + 1
                ))
            })
        })
        .collect()
}

/// Error of a leaderboard run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LeaderboardError {
    /// Bad configuration (unknown learner, nothing to run).
    #[error("{0}")]
    Config(String),
    /// The environment refused a configuration or action.
    #[error("episode {learner} / {scenario} / {preset} / seed {seed} failed: {message}")]
    Episode {
        /// Learner.
        learner: String,
        /// Scenario.
        scenario: String,
        /// Preset.
        preset: String,
        /// Seed.
        seed: u64,
        /// The env's message.
        message: String,
    },
    /// Writing the outputs failed.
    #[error("cannot write {path}: {message}")]
    Io {
        /// File.
        path: String,
        /// Message.
        message: String,
    },
}

/// One learner on one scenario and preset, over all seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Learner.
    pub learner: String,
    /// Scenario.
    pub scenario: String,
    /// Preset.
    pub preset: String,
    /// Rank within the (scenario, preset) cell, 1 = best.
    pub rank: usize,
    /// Mean over segments of the median throws to ε (the ranking score).
    pub score_throws_to_epsilon: f64,
    /// Mean over segments of the median final error, mm (the tie-break).
    pub score_final_error_mm: f64,
    /// Per-segment summaries over seeds.
    pub segments: Vec<SegmentSummary>,
    /// Training throws the learner spent before each episode.
    pub training_throws: u64,
    /// Mean wall time of one episode (learner + simulator), ms (timing).
    pub episode_millis: f64,
}

/// Cost of one learner over the whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnerCost {
    /// Learner.
    pub learner: String,
    /// Episodes run.
    pub episodes: usize,
    /// Throws run.
    pub throws: usize,
    /// Sum of episode wall times (thread time), s.
    pub total_seconds: f64,
    /// Median learner update time (propose + learn) over all throws, µs.
    pub update_micros_median: f64,
    /// Mean learner update time over all throws, µs.
    pub update_micros_mean: f64,
}

/// One row of the overall table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OverallRow {
    /// Rank, 1 = best.
    pub rank: usize,
    /// Learner.
    pub learner: String,
    /// Mean over cells of the cell score (mean median throws to ε).
    pub throws_to_epsilon: f64,
    /// Mean over cells and segments of the success rate.
    pub success_rate: f64,
    /// Mean over cells of the mean median final error, mm.
    pub final_error_mm: f64,
    /// Violations over everything.
    pub violations: usize,
    /// Failed throws over everything.
    pub failed_throws: usize,
}

/// A finished leaderboard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Leaderboard {
    /// Seeds per cell.
    pub seeds: u64,
    /// Learners, in the order given.
    pub learners: Vec<String>,
    /// Scenarios run.
    pub scenarios: Vec<String>,
    /// Presets run.
    pub presets: Vec<String>,
    /// Goal tolerance ε, m.
    pub epsilon: f64,
    /// Every cell, grouped by (scenario, preset) and ranked.
    pub cells: Vec<Cell>,
    /// The overall ranking.
    pub overall: Vec<OverallRow>,
    /// Per-learner cost.
    pub costs: Vec<LearnerCost>,
    /// Learners whose episodes came from outside the run ([`LeaderboardConfig::external`]),
    /// in order of first appearance.
    #[serde(default)]
    pub external_learners: Vec<String>,
    /// Wall time of the whole run, s (timing).
    pub wall_seconds: f64,
    /// Worker threads used (timing context).
    pub threads: usize,
    /// ‖e‖ per throw (m, `None` without measurement) per seed, per (scenario, preset) and
    /// learner; for the figures, not serialised.
    #[serde(skip)]
    pub curves: Vec<CurveSet>,
}

/// Error curves of one (scenario, preset): per learner, ‖e‖ per throw per seed.
pub type CurveSet = ((String, String), Vec<(String, crate::figures::SeedCurves)>);

/// Runs the leaderboard.
pub fn run(config: &LeaderboardConfig) -> Result<Leaderboard, LeaderboardError> {
    if config.learners.is_empty()
        || config.scenarios.is_empty()
        || config.presets.is_empty()
        || config.seeds == 0
    {
        return Err(LeaderboardError::Config(
            "nothing to run: give at least one learner, scenario, preset and seed".into(),
        ));
    }
    for name in &config.learners {
        build_learner(name, config.params).map_err(|e| LeaderboardError::Config(e.to_string()))?;
    }
    let t0 = Instant::now();
    let params = config.params;
    let runner = Runner::new(params);
    let scenarios: Vec<Scenario> = config
        .scenarios
        .iter()
        .flat_map(|&k| config.presets.iter().map(move |&p| Scenario::new(k, p)))
        .collect();
    let external_learners = check_external(config, &scenarios)?;
    // Jobs: (learner index, scenario index, seed).
    let mut jobs = Vec::new();
    for (li, _) in config.learners.iter().enumerate() {
        for (si, _) in scenarios.iter().enumerate() {
            for seed in 0..config.seeds {
                jobs.push((li, si, seed));
            }
        }
    }
    let bar = ProgressBar::with_draw_target(
        Some(jobs.len() as u64),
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
    let results: Vec<Result<(EpisodeLog, f64), LeaderboardError>> = jobs
        .par_iter()
        .map(|&(li, si, seed)| {
            let name = &config.learners[li];
            let scenario = &scenarios[si];
            let mut learner =
                build_learner(name, params).map_err(|e| LeaderboardError::Config(e.to_string()))?;
            let t = Instant::now();
            let log = runner
                .run_episode(scenario, learner.as_mut(), seed, &mut [])
                .map_err(|e| LeaderboardError::Episode {
                    learner: name.clone(),
                    scenario: scenario.kind.name().into(),
                    preset: scenario.preset.name().into(),
                    seed,
                    message: e.to_string(),
                })?;
            bar.inc(1);
            Ok((log, t.elapsed().as_secs_f64()))
        })
        .collect();
    bar.finish_and_clear();
    let results: Vec<(EpisodeLog, f64)> = results.into_iter().collect::<Result<_, _>>()?;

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
    let mut costs = Vec::new();
    for (li, name) in config.learners.iter().enumerate() {
        let mut episodes: Vec<&EpisodeLog> = Vec::new();
        let mut total = 0.0;
        for (si, scenario) in scenarios.iter().enumerate() {
            let start = (li * ns + si) * seeds;
            let chunk = &results[start..start + seeds];
            let logs: Vec<&EpisodeLog> = chunk.iter().map(|(l, _)| l).collect();
            let secs: f64 = chunk.iter().map(|(_, s)| s).sum();
            total += secs;
            cells.push(cell_of(name, scenario, &logs, secs));
            curves[si].1.push((name.clone(), error_curves(&logs)));
            episodes.extend(logs);
        }
        costs.push(cost_of(name, &episodes, total));
    }
    for name in &external_learners {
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
            cells.push(cell_of(name, scenario, &logs, 0.0));
            curves[si].1.push((name.clone(), error_curves(&logs)));
            episodes.extend(logs);
        }
        costs.push(cost_of(name, &episodes, 0.0));
    }
    // Group by (scenario, preset) in run order, rank within.
    let mut grouped = Vec::with_capacity(cells.len());
    for scenario in &scenarios {
        let mut group: Vec<Cell> = cells
            .iter()
            .filter(|c| c.scenario == scenario.kind.name() && c.preset == scenario.preset.name())
            .cloned()
            .collect();
        group.sort_by(|a, b| {
            a.score_throws_to_epsilon
                .total_cmp(&b.score_throws_to_epsilon)
                .then(a.score_final_error_mm.total_cmp(&b.score_final_error_mm))
        });
        for (i, c) in group.iter_mut().enumerate() {
            c.rank = i + 1;
        }
        grouped.extend(group);
    }
    let everyone: Vec<String> = config
        .learners
        .iter()
        .chain(&external_learners)
        .cloned()
        .collect();
    let overall = overall_rows(&everyone, &grouped);
    Ok(Leaderboard {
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
        costs,
        external_learners,
        wall_seconds: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        curves,
    })
}

/// Checks the external episodes against the run; returns their learners in order of
/// first appearance.
fn check_external(
    config: &LeaderboardConfig,
    scenarios: &[Scenario],
) -> Result<Vec<String>, LeaderboardError> {
    let mut names: Vec<String> = Vec::new();
    for log in &config.external {
        if config.learners.contains(&log.learner) {
            return Err(LeaderboardError::Config(format!(
                "external episodes are named `{}`, like a learner of this run; give them \
                 another name (e.g. `ext-{}`)",
                log.learner, log.learner
            )));
        }
        let Some(scenario) = scenarios
            .iter()
            .find(|s| s.kind.name() == log.scenario && s.preset.name() == log.preset)
        else {
            return Err(LeaderboardError::Config(format!(
                "external episode of `{}` (seed {}) is on {} / {}, which this run does not \
                 include; add them with --scenarios and --presets",
                log.learner, log.seed, log.scenario, log.preset
            )));
        };
        let len = scenario.env.max_throws as usize;
        if log.throws.len() != len {
            return Err(LeaderboardError::Config(format!(
                "external episode of `{}` (seed {}) on {} / {} has {} throws; the scenario has {}",
                log.learner,
                log.seed,
                log.scenario,
                log.preset,
                log.throws.len(),
                len
            )));
        }
        if !names.contains(&log.learner) {
            names.push(log.learner.clone());
        }
    }
    Ok(names)
}

/// The cell of `name` on `scenario` from its episodes; `seconds` is their wall time.
fn cell_of(name: &str, scenario: &Scenario, logs: &[&EpisodeLog], seconds: f64) -> Cell {
    let per_seed: Vec<_> = logs
        .iter()
        .map(|l| episode_metrics(scenario, l, EPSILON))
        .collect();
    let segments = summarize(&per_seed);
    let k = segments.len().max(1) as f64;
    Cell {
        learner: name.to_owned(),
        scenario: scenario.kind.name().into(),
        preset: scenario.preset.name().into(),
        rank: 0,
        score_throws_to_epsilon: segments
            .iter()
            .map(|s| s.throws_to_epsilon_median)
            .sum::<f64>()
            / k,
        score_final_error_mm: segments
            .iter()
            .map(|s| {
                if s.final_error_mm_median.is_finite() {
                    s.final_error_mm_median
                } else {
                    1e3
                }
            })
            .sum::<f64>()
            / k,
        segments,
        training_throws: logs.first().map_or(0, |l| l.training_throws),
        episode_millis: seconds / logs.len().max(1) as f64 * 1e3,
    }
}

/// ‖e‖ per throw per episode.
fn error_curves(logs: &[&EpisodeLog]) -> crate::figures::SeedCurves {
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
        total_seconds: seconds,
        update_micros_median: median(&updates),
        update_micros_mean: updates.iter().sum::<f64>() / updates.len().max(1) as f64,
    }
}

fn overall_rows(learners: &[String], cells: &[Cell]) -> Vec<OverallRow> {
    let mut rows: Vec<OverallRow> = learners
        .iter()
        .map(|name| {
            let mine: Vec<&Cell> = cells.iter().filter(|c| &c.learner == name).collect();
            let n = mine.len().max(1) as f64;
            let segs: Vec<&SegmentSummary> = mine.iter().flat_map(|c| c.segments.iter()).collect();
            OverallRow {
                rank: 0,
                learner: name.clone(),
                throws_to_epsilon: mine.iter().map(|c| c.score_throws_to_epsilon).sum::<f64>() / n,
                success_rate: segs.iter().map(|s| s.success_rate).sum::<f64>()
                    / segs.len().max(1) as f64,
                final_error_mm: mine.iter().map(|c| c.score_final_error_mm).sum::<f64>() / n,
                violations: segs.iter().map(|s| s.violations).sum(),
                failed_throws: segs.iter().map(|s| s.failed_throws).sum(),
            }
        })
        .collect();
    rows.sort_by(|a, b| {
        a.throws_to_epsilon
            .total_cmp(&b.throws_to_epsilon)
            .then(a.final_error_mm.total_cmp(&b.final_error_mm))
    });
    for (i, r) in rows.iter_mut().enumerate() {
        r.rank = i + 1;
    }
    rows
}

fn join<T>(segs: &[SegmentSummary], f: impl Fn(&SegmentSummary) -> T) -> String
where
    T: std::fmt::Display,
{
    segs.iter()
        .map(|s| f(s).to_string())
        .collect::<Vec<_>>()
        .join(" / ")
}

fn f1(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1}")
    } else {
        "–".into()
    }
}

impl Leaderboard {
    /// The cells of one (scenario, preset), ranked.
    pub fn cell_group(&self, scenario: &str, preset: &str) -> Vec<&Cell> {
        self.cells
            .iter()
            .filter(|c| c.scenario == scenario && c.preset == preset)
            .collect()
    }

    /// One cell.
    pub fn cell(&self, learner: &str, scenario: &str, preset: &str) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.learner == learner && c.scenario == scenario && c.preset == preset)
    }

    /// The ranked Markdown table of one (scenario, preset); values per segment joined
    /// by " / " in segment order.
    pub fn markdown_cell_table(&self, scenario: &str, preset: &str) -> String {
        let group = self.cell_group(scenario, preset);
        let mut s = String::new();
        let segs = group
            .first()
            .map(|c| {
                c.segments
                    .iter()
                    .map(|s| s.segment.as_str())
                    .collect::<Vec<_>>()
                    .join(" / ")
            })
            .unwrap_or_default();
        let _ = writeln!(s, "Segments: {segs}.\n");
        let _ = writeln!(
            s,
            "| rank | learner | throws to ε, median | p90 | success rate | held fraction | final error mm, median | violations | failed throws | update µs |"
        );
        let _ = writeln!(s, "|---:|---|---|---|---|---|---|---:|---:|---|");
        for c in group {
            let g = &c.segments;
            let _ = writeln!(
                s,
                "| {} | `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
                c.rank,
                c.learner,
                join(g, |x| f1(x.throws_to_epsilon_median)),
                join(g, |x| f1(x.throws_to_epsilon_p90)),
                join(g, |x| format!("{:.2}", x.success_rate)),
                join(g, |x| format!("{:.2}", x.held_fraction_median)),
                join(g, |x| f1(x.final_error_mm_median)),
                g.iter().map(|x| x.violations).sum::<usize>(),
                g.iter().map(|x| x.failed_throws).sum::<usize>(),
                join(g, |x| format!("{:.0}", x.update_micros_median)),
            );
        }
        s
    }

    /// Episodes behind the tables (the run's and the external ones).
    pub fn episodes(&self) -> usize {
        self.cells
            .iter()
            .map(|c| c.segments.first().map_or(0, |s| s.seeds))
            .sum()
    }

    /// The whole leaderboard as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# throwlab leaderboard\n");
        let _ = writeln!(
            s,
            "Generated by `throwlab leaderboard --seeds {} --scenarios {} --presets {} --learners {}` \
             (SPEC §11). ε = {} mm; seeds 0..{}; {} episodes; wall time {:.1} s on {} threads \
             (timing columns vary from run to run, everything else is deterministic).\n",
            self.seeds,
            self.scenarios.join(","),
            self.presets.join(","),
            self.learners.join(","),
            self.epsilon * 1e3,
            self.seeds,
            self.episodes(),
            self.wall_seconds,
            self.threads
        );
        if !self.external_learners.is_empty() {
            let _ = writeln!(
                s,
                "External learners (episodes run elsewhere, read with `--external`, scored by \
                 the same metrics; their own seeds and training budgets, see the cost table): \
                 {}.\n",
                self.external_learners
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let _ = writeln!(
            s,
            "Metrics per goal segment, over seeds: throws to ε (1-based index of the first throw \
             with ‖e‖ ≤ ε; a segment that never gets there counts as its length + 1), its p90, \
             success rate (share of seeds reaching ε), held fraction (share of later throws \
             within ε), final error (median ‖e‖ of the segment's last 10 throws), violations \
             (commands outside h_M, all seeds), failed throws (no measurement, all seeds), \
             median learner update time. Rank: mean over segments of the median throws to ε, \
             then of the final error. Every throw counts, including the exploratory throws of \
             the model-free learners.\n"
        );
        let _ = writeln!(
            s,
            "## Overall (mean over {} scenario × preset cells)\n",
            self.scenarios.len() * self.presets.len()
        );
        let _ = writeln!(
            s,
            "| rank | learner | throws to ε (mean of medians) | success rate | final error mm | violations | failed throws |"
        );
        let _ = writeln!(s, "|---:|---|---:|---:|---:|---:|---:|");
        for r in &self.overall {
            let _ = writeln!(
                s,
                "| {} | `{}` | {:.1} | {:.2} | {:.1} | {} | {} |",
                r.rank,
                r.learner,
                r.throws_to_epsilon,
                r.success_rate,
                r.final_error_mm,
                r.violations,
                r.failed_throws
            );
        }
        let _ = writeln!(s);
        for sc in &self.scenarios {
            for p in &self.presets {
                let _ = writeln!(s, "## {sc} / {p}\n");
                s.push_str(&self.markdown_cell_table(sc, p));
                let _ = writeln!(s, "\n![{sc} / {p}](figures/{}.svg)\n", figure_stem(sc, p));
            }
        }
        let _ = writeln!(s, "## Cost per learner (timing)\n");
        let _ = writeln!(
            s,
            "| learner | episodes | throws | episode time total s | ms per episode | update µs median | update µs mean |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
        for c in &self.costs {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {:.2} | {:.2} | {:.0} | {:.0} |",
                c.learner,
                c.episodes,
                c.throws,
                c.total_seconds,
                c.total_seconds / c.episodes.max(1) as f64 * 1e3,
                c.update_micros_median,
                c.update_micros_mean
            );
        }
        s
    }

    /// One CSV row per (learner, scenario, preset, segment).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "learner,scenario,preset,rank,segment,seeds,throws_to_epsilon_median,throws_to_epsilon_p90,success_rate,held_fraction_median,final_error_mm_median,final_error_mm_p90,violations,saturated_ticks_per_throw,failed_throws,update_micros_median\n",
        );
        for c in &self.cells {
            for g in &c.segments {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.1}",
                    c.learner,
                    c.scenario,
                    c.preset,
                    c.rank,
                    g.segment,
                    g.seeds,
                    g.throws_to_epsilon_median,
                    g.throws_to_epsilon_p90,
                    g.success_rate,
                    g.held_fraction_median,
                    g.final_error_mm_median,
                    g.final_error_mm_p90,
                    g.violations,
                    g.saturated_ticks_per_throw,
                    g.failed_throws,
                    g.update_micros_median
                );
            }
        }
        s
    }

    /// The figures: (file stem, SVG) per (scenario, preset).
    pub fn figures(&self) -> Result<Vec<(String, String)>, figures::FigureError> {
        self.curves
            .iter()
            .map(|((sc, p), curves)| {
                let title = format!(
                    "Error per throw, {sc} / {p}, {} seeds (median, p10-p90)",
                    self.seeds
                );
                Ok((figure_stem(sc, p), figures::learner_curves(curves, &title)?))
            })
            .collect()
    }

    /// Writes leaderboard.md, leaderboard.json, leaderboard.csv and figures/*.svg into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), LeaderboardError> {
        let io = |p: &Path, e: std::io::Error| LeaderboardError::Io {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        let fig_dir = dir.join("figures");
        std::fs::create_dir_all(&fig_dir).map_err(|e| io(&fig_dir, e))?;
        let put = |name: &Path, text: &str| std::fs::write(name, text).map_err(|e| io(name, e));
        put(&dir.join("leaderboard.md"), &self.to_markdown())?;
        let json = serde_json::to_string_pretty(self).map_err(|e| LeaderboardError::Io {
            path: "leaderboard.json".into(),
            message: e.to_string(),
        })?;
        put(&dir.join("leaderboard.json"), &json)?;
        put(&dir.join("leaderboard.csv"), &self.to_csv())?;
        let figs = self.figures().map_err(|e| LeaderboardError::Io {
            path: fig_dir.display().to_string(),
            message: e.to_string(),
        })?;
        for (stem, svg) in figs {
            put(&fig_dir.join(format!("{stem}.svg")), &svg)?;
        }
        Ok(())
    }
}

/// File stem of the figure of a (scenario, preset).
pub fn figure_stem(scenario: &str, preset: &str) -> String {
    format!("errors_{scenario}_{preset}")
}

/// Which run the thresholds apply to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckScope {
    /// Scenario name. Default `paper`.
    #[serde(default = "default_scenario")]
    pub scenario: String,
    /// Preset name. Default `paper`.
    #[serde(default = "default_preset")]
    pub preset: String,
    /// Seeds of the short run the thresholds were set on (the CI run and the test).
    #[serde(default = "default_seeds")]
    pub seeds: u64,
}

fn default_scenario() -> String {
    "paper".into()
}
fn default_preset() -> String {
    "paper".into()
}
fn default_seeds() -> u64 {
    8
}

/// Per-segment limits (an absent limit is not checked).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentLimits {
    /// Largest median throws to ε (unreached counts as len + 1).
    pub max_throws_to_epsilon_median: Option<f64>,
    /// Largest p90 of throws to ε.
    pub max_throws_to_epsilon_p90: Option<f64>,
    /// Smallest success rate.
    pub min_success_rate: Option<f64>,
    /// Smallest median held fraction.
    pub min_held_fraction_median: Option<f64>,
    /// Largest median final error, mm.
    pub max_final_error_mm_median: Option<f64>,
}

impl SegmentLimits {
    fn or(&self, d: &SegmentLimits) -> SegmentLimits {
        SegmentLimits {
            max_throws_to_epsilon_median: self
                .max_throws_to_epsilon_median
                .or(d.max_throws_to_epsilon_median),
            max_throws_to_epsilon_p90: self
                .max_throws_to_epsilon_p90
                .or(d.max_throws_to_epsilon_p90),
            min_success_rate: self.min_success_rate.or(d.min_success_rate),
            min_held_fraction_median: self.min_held_fraction_median.or(d.min_held_fraction_median),
            max_final_error_mm_median: self
                .max_final_error_mm_median
                .or(d.max_final_error_mm_median),
        }
    }
}

/// Limits of one learner. The per-segment keys apply to every goal segment of the
/// checked cell unless `[learners.NAME.segment.SEGMENT]` overrides them; the counts are
/// summed over segments and seeds. An absent limit is not checked.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerThresholds {
    /// Largest median throws to ε per segment (unreached counts as len + 1).
    pub max_throws_to_epsilon_median: Option<f64>,
    /// Largest p90 of throws to ε per segment.
    pub max_throws_to_epsilon_p90: Option<f64>,
    /// Smallest success rate per segment.
    pub min_success_rate: Option<f64>,
    /// Smallest median held fraction per segment.
    pub min_held_fraction_median: Option<f64>,
    /// Largest median final error per segment, mm.
    pub max_final_error_mm_median: Option<f64>,
    /// Largest number of commands outside h_M.
    pub max_violations: Option<usize>,
    /// Largest number of throws without measurement.
    pub max_failed_throws: Option<usize>,
    /// Per-segment overrides.
    #[serde(default)]
    pub segment: BTreeMap<String, SegmentLimits>,
}

impl LearnerThresholds {
    fn defaults(&self) -> SegmentLimits {
        SegmentLimits {
            max_throws_to_epsilon_median: self.max_throws_to_epsilon_median,
            max_throws_to_epsilon_p90: self.max_throws_to_epsilon_p90,
            min_success_rate: self.min_success_rate,
            min_held_fraction_median: self.min_held_fraction_median,
            max_final_error_mm_median: self.max_final_error_mm_median,
        }
    }

    /// The limits that apply to `segment`.
    pub fn for_segment(&self, segment: &str) -> SegmentLimits {
        let d = self.defaults();
        self.segment.get(segment).map_or(d.clone(), |o| o.or(&d))
    }
}

/// The thresholds file (`leaderboard-thresholds.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thresholds {
    /// Which cell is checked.
    pub check: CheckScope,
    /// One table per learner.
    #[serde(default)]
    pub learners: BTreeMap<String, LearnerThresholds>,
}

impl Thresholds {
    /// Parses the TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| format!("invalid thresholds file: {e}"))
    }

    /// Reads and parses a thresholds file.
    pub fn load(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Self::from_toml_str(&text)
    }
}

/// One limit that a learner's metric fell past.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdFailure {
    /// Learner.
    pub learner: String,
    /// Metric (the threshold's key).
    pub metric: String,
    /// Segment, where the limit is per segment.
    pub segment: Option<String>,
    /// Measured value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// Explanation.
    pub message: String,
}

impl std::fmt::Display for ThresholdFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Checks every learner of the run in the thresholds' (scenario, preset) cell. A learner
/// of the run without a thresholds table fails (every learner must have a row); tables
/// of learners that were not run are ignored. Returns every failure, empty when all pass.
pub fn check(board: &Leaderboard, thresholds: &Thresholds) -> Vec<ThresholdFailure> {
    let (sc, pr) = (&thresholds.check.scenario, &thresholds.check.preset);
    let mut out = Vec::new();
    let fail = |learner: &str,
                metric: &str,
                segment: Option<&str>,
                value: f64,
                limit: f64,
                rel: &str| {
        let at = segment
            .map(|s| format!(" in segment {s}"))
            .unwrap_or_default();
        ThresholdFailure {
            learner: learner.into(),
            metric: metric.into(),
            segment: segment.map(Into::into),
            value,
            limit,
            message: format!(
                "learner `{learner}` fails `{metric}` on {sc} / {pr}{at}: measured {value:.3}, limit {rel} {limit}"
            ),
        }
    };
    for learner in &board.learners {
        let Some(limits) = thresholds.learners.get(learner) else {
            out.push(ThresholdFailure {
                learner: learner.clone(),
                metric: "(missing)".into(),
                segment: None,
                value: f64::NAN,
                limit: f64::NAN,
                message: format!(
                    "learner `{learner}` has no table [learners.{learner}] in the thresholds file"
                ),
            });
            continue;
        };
        let Some(cell) = board.cell(learner, sc, pr) else {
            out.push(ThresholdFailure {
                learner: learner.clone(),
                metric: "(scope)".into(),
                segment: None,
                value: f64::NAN,
                limit: f64::NAN,
                message: format!(
                    "the thresholds are for {sc} / {pr}, which this run did not include"
                ),
            });
            continue;
        };
        for g in &cell.segments {
            let seg = Some(g.segment.as_str());
            let limits = limits.for_segment(&g.segment);
            let nan_big = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
            if let Some(l) = limits.max_throws_to_epsilon_median
                && g.throws_to_epsilon_median > l
            {
                out.push(fail(
                    learner,
                    "max_throws_to_epsilon_median",
                    seg,
                    g.throws_to_epsilon_median,
                    l,
                    "≤",
                ));
            }
            if let Some(l) = limits.max_throws_to_epsilon_p90
                && g.throws_to_epsilon_p90 > l
            {
                out.push(fail(
                    learner,
                    "max_throws_to_epsilon_p90",
                    seg,
                    g.throws_to_epsilon_p90,
                    l,
                    "≤",
                ));
            }
            if let Some(l) = limits.min_success_rate
                && g.success_rate < l
            {
                out.push(fail(
                    learner,
                    "min_success_rate",
                    seg,
                    g.success_rate,
                    l,
                    "≥",
                ));
            }
            if let Some(l) = limits.min_held_fraction_median
                && g.held_fraction_median < l
            {
                out.push(fail(
                    learner,
                    "min_held_fraction_median",
                    seg,
                    g.held_fraction_median,
                    l,
                    "≥",
                ));
            }
            if let Some(l) = limits.max_final_error_mm_median {
                let v = nan_big(g.final_error_mm_median);
                if v > l {
                    out.push(fail(learner, "max_final_error_mm_median", seg, v, l, "≤"));
                }
            }
        }
        let limits = &thresholds.learners[learner];
        let violations: usize = cell.segments.iter().map(|g| g.violations).sum();
        let failed: usize = cell.segments.iter().map(|g| g.failed_throws).sum();
        if let Some(l) = limits.max_violations
            && violations > l
        {
            out.push(fail(
                learner,
                "max_violations",
                None,
                violations as f64,
                l as f64,
                "≤",
            ));
        }
        if let Some(l) = limits.max_failed_throws
            && failed > l
        {
            out.push(fail(
                learner,
                "max_failed_throws",
                None,
                failed as f64,
                l as f64,
                "≤",
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let strip = |l: &Leaderboard| {
            l.cells
                .iter()
                .map(|c| {
                    let mut c = c.clone();
                    c.episode_millis = 0.0;
                    for s in &mut c.segments {
                        s.update_micros_median = 0.0;
                    }
                    c
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(&a), strip(&b));
        assert_eq!(a.cells[0].learner, "newton-ilc");
        assert_eq!(a.cells[0].rank, 1);
        assert!(a.to_markdown().contains("| 1 | `newton-ilc` |"));
        assert_eq!(a.to_csv().lines().count(), 1 + 2 * 2);
        assert_eq!(a.figures().expect("figures").len(), 1);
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
