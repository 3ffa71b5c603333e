//! `throwlab tune`: choose a learner's settings on tuning seeds, disjoint from the
//! evaluation seeds, by random search with successive halving.
//!
//! The method (Jamieson & Talwalkar, *Non-stochastic best arm identification and
//! hyperparameter optimization*, AISTATS 2016; the "successive halving" of Hyperband):
//!
//! 1. Trial 0 is the learner's reference settings; trials 1…N−1 draw each knob of the
//!    learner's [`search_space`] independently (log-uniform, uniform or integer-uniform in
//!    its range, 3 significant digits) from a Xoshiro256++ generator seeded with
//!    `sampler_seed`; the other fields keep their reference values.
//! 2. Rungs: every trial runs on the first quarter of the tuning seeds, the best third
//!    goes on to the first half, the best third of those to all seeds. The seeds are taken
//!    in order, so a prefix of 8 covers the 8 goals of the `budget` scenario.
//! 3. Score of a trial on its seeds (lower is better), averaged over the scenario's
//!    segments: IQM of throws to ε / (len + 1) + max(IQM final error / ε, 1). The first
//!    term (in [0, 1]) rewards reaching ε early; the second keeps a learner that scatters
//!    its throws, and so hits ε once by luck, from winning over one that converges, and
//!    stops counting once the final error is within ε (then only speed matters) \[ours\].
//!    Ties go to the lower trial number. The chosen settings are the best of the last rung; the reference
//!    settings are also run on all seeds and reported beside them (and chosen if they are
//!    better).
//!
//! We wrote it by hand: the search is 100 lines, and the crates we looked at (e.g.
//! `argmin`'s solvers, optuna bindings) either optimise one continuous objective without
//! budgets or need a Python runtime. [`tune_with`] takes the executor of each rung's
//! trials as a closure: `python -m throwlab.tune --ray` (bindings) runs every rung as a Ray
//! Tune experiment, one trial per candidate calling [`evaluate_trial`], so a cluster gets
//! the same trials, scores and file. Every throw of every trial counts in
//! [`TuneResult::tuning_throws`].
//!
//! Deterministic: every episode is a pure function of (settings, seed) and the sampler is
//! seeded, so the same config gives the same file on any thread count.

use rand::{Rng as _, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use throwlab_agents::learners::{BuildError, LearnerSettings, Registry};
use throwlab_agents::model::ModelParams;
use throwlab_env::NoisePreset;

use crate::metrics::{EPSILON, episode_metrics, summarize_with};
use crate::runner::{RunError, Runner};
use crate::scenario::{Scenario, ScenarioKind};
use crate::tuned::{SettingsFile, TuningRecord};

/// The most trials one tune run accepts.
pub const MAX_TRIALS: usize = 4096;

/// The most tuning seeds one tune run accepts.
pub const MAX_TUNING_SEEDS: u64 = 10_000;

/// Evaluation seeds the tuner refuses to tune on: 0..32, the leaderboard's default seeds
/// ([`DEFAULT_SEEDS`](crate::leaderboard::DEFAULT_SEEDS)).
pub const EVALUATION_SEEDS: std::ops::Range<u64> = 0..crate::leaderboard::DEFAULT_SEEDS;

/// The seeds the project tunes on (both included): 1000…1031.
pub const TUNING_SEEDS: [u64; 2] = [1000, 1031];

/// Trials of a tuning when none are given ([`TuneConfig::new`], `throwlab tune --trials`,
/// Python's `throwlab.tune`).
pub const DEFAULT_TRIALS: usize = 64;

/// The scenario tuned on when none is given (`throwlab tune --scenario`, Python's
/// `throwlab.tune`).
pub const DEFAULT_SCENARIO: ScenarioKind = ScenarioKind::Budget;

/// The noise preset of a tuning when none is given ([`TuneConfig::new`], `throwlab tune
/// --preset`, Python's `throwlab.tune`).
pub const DEFAULT_PRESET: NoisePreset = NoisePreset::Paper;

/// The seed of the sampler when none is given ([`TuneConfig::new`], `throwlab tune
/// --sampler-seed`, Python's `throwlab.tune`).
pub const DEFAULT_SAMPLER_SEED: u64 = 0;

use throwlab_agents::learners::registry::KnobScale::{Flag, Integer, Linear, Log};
pub use throwlab_agents::learners::registry::{Knob, KnobScale};

/// The search space of the built-in learner `learner`, from its registry entry (`None`:
/// it has none, e.g. the paper's learners); [`Registry::tune_space`] for any registry.
pub fn search_space(learner: &str) -> Option<&'static [Knob]> {
    Registry::builtin().tune_space(learner)
}

/// What to tune.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneConfig {
    /// Registry learner name.
    pub learner: String,
    /// Scenario.
    pub scenario: ScenarioKind,
    /// Noise preset. Default paper.
    pub preset: NoisePreset,
    /// Trials, 1..=[`MAX_TRIALS`] (trial 0 is the reference settings).
    pub trials: usize,
    /// First and last tuning seed, both included; disjoint from [`EVALUATION_SEEDS`].
    pub seeds: [u64; 2],
    /// Seed of the sampler.
    pub sampler_seed: u64,
    /// Nominal model.
    pub params: ModelParams,
    /// The learners: the learner is looked up, sampled and built here. Default
    /// [`Registry::builtin`].
    pub registry: Arc<Registry>,
}

impl TuneConfig {
    /// Tuning `learner` on `scenario`, preset [`DEFAULT_PRESET`], [`DEFAULT_TRIALS`] trials,
    /// seeds [`TUNING_SEEDS`], sampler seed [`DEFAULT_SAMPLER_SEED`].
    pub fn new(learner: &str, scenario: ScenarioKind) -> Self {
        TuneConfig {
            learner: learner.to_owned(),
            scenario,
            preset: DEFAULT_PRESET,
            trials: DEFAULT_TRIALS,
            seeds: TUNING_SEEDS,
            sampler_seed: DEFAULT_SAMPLER_SEED,
            params: ModelParams::default(),
            registry: Registry::builtin(),
        }
    }
}

/// One trial's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialResult {
    /// Trial number (0: the reference settings).
    pub trial: usize,
    /// Its settings.
    pub settings: LearnerSettings,
    /// Seeds it ran on in its last rung.
    pub seeds: usize,
    /// Highest rung reached (0-based).
    pub rung: usize,
    /// Mean over segments of the IQM of throws to ε on those seeds.
    pub throws_to_epsilon_iqm: f64,
    /// Mean over segments of the IQM final error, mm.
    pub final_error_mm_iqm: f64,
    /// The score (lower is better; see the module doc).
    pub score: f64,
}

/// A finished tuning.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneResult {
    /// The chosen settings and their record.
    pub chosen: SettingsFile,
    /// The reference settings on all tuning seeds.
    pub reference: TrialResult,
    /// The chosen trial on all tuning seeds.
    pub best: TrialResult,
    /// Every trial at its last rung, in trial order.
    pub trials: Vec<TrialResult>,
    /// Throws simulated by the whole tuning.
    pub tuning_throws: u64,
}

/// Error of a tuning.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TuneError {
    /// A learner without a search space.
    #[error(
        "learner `{0}` has no search space; tune one of {tunable} (the paper's learners keep \
         the paper's settings), or a learner whose registry entry has a tune space",
        tunable = Registry::builtin().tunable_names().join(", ")
    )]
    NoSearchSpace(String),
    /// Trials out of range.
    #[error("--trials = {0} is outside 1..={MAX_TRIALS}")]
    Trials(usize),
    /// Seed range empty, too long or overlapping the evaluation seeds.
    #[error(
        "tuning seeds {first}..{last}: {reason}; tune on seeds disjoint from the evaluation \
         seeds {e0}..{e1}, e.g. {t0}..{t1}",
        e0 = EVALUATION_SEEDS.start,
        e1 = EVALUATION_SEEDS.end - 1,
        t0 = TUNING_SEEDS[0],
        t1 = TUNING_SEEDS[1]
    )]
    Seeds {
        /// First seed.
        first: u64,
        /// Last seed.
        last: u64,
        /// What is wrong.
        reason: &'static str,
    },
    /// A learner could not be built.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// An episode failed.
    #[error("tuning episode failed: {0}")]
    Episode(#[from] RunError),
    /// The executor given to [`tune_with`] failed or returned the wrong number of scores.
    #[error("tuning trials failed: {0}")]
    Evaluator(String),
}

/// `v` to 3 significant digits, as the nearest double to that decimal (so the file reads
/// `0.0101`, not `0.010100000000000001`).
fn round3(v: f64) -> f64 {
    format!("{v:.2e}").parse().unwrap_or(v)
}

fn sample(
    registry: &Registry,
    learner: &str,
    space: &[Knob],
    rng: &mut Xoshiro256PlusPlus,
) -> Result<LearnerSettings, BuildError> {
    let mut settings = registry
        .reference(learner)
        .ok_or_else(|| BuildError::Unknown(registry.unknown(learner)))?;
    for k in space {
        let u: f64 = rng.random();
        let v = match k.scale {
            Log => round3((k.low.ln() + u * (k.high.ln() - k.low.ln())).exp()),
            Linear => round3(k.low + u * (k.high - k.low)),
            Integer => (k.low + (u * (k.high - k.low + 1.0)).floor()).min(k.high),
            Flag => {
                settings.set(k.field, serde_json::Value::from(u < 0.5));
                continue;
            }
        };
        let v = v.clamp(k.low, k.high);
        settings.set(
            k.field,
            if k.scale == Integer {
                serde_json::Value::from(v as u64)
            } else {
                serde_json::Value::from(v)
            },
        );
    }
    Ok(registry.resolve(&settings)?)
}

/// A draw of [`sample`] that passes validation: draws that break a rule between fields
/// (e.g. CMA-ES's σ₀ ≤ σ_max) are redrawn, up to 1000 times.
fn sample_valid(
    registry: &Registry,
    learner: &str,
    space: &[Knob],
    rng: &mut Xoshiro256PlusPlus,
) -> Result<LearnerSettings, BuildError> {
    let mut last = None;
    for _ in 0..1000 {
        match sample(registry, learner, space, rng) {
            Ok(s) => return Ok(s),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| BuildError::Unknown(registry.unknown(learner))))
}

/// A trial's scores on some seeds (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrialScore {
    /// Mean over segments of the IQM of throws to ε.
    pub throws_to_epsilon_iqm: f64,
    /// Mean over segments of the IQM final error, mm (1000 for a segment without one).
    pub final_error_mm_iqm: f64,
    /// The score (lower is better).
    pub score: f64,
}

/// `settings` of `config.learner` on `config.scenario` / `config.preset` and `seeds`: the
/// trial's [`TrialScore`]. The seeds run in parallel on the current rayon pool. This is
/// the evaluation [`tune`] runs for every trial of every rung, public so that another
/// executor (`python -m throwlab.tune --ray`, one Ray Tune trial per call) can run it.
pub fn evaluate_trial(
    config: &TuneConfig,
    settings: &LearnerSettings,
    seeds: &[u64],
) -> Result<TrialScore, TuneError> {
    let scenario = Scenario::new(config.scenario, config.preset);
    let runner = Runner::new(config.params);
    let per_seed: Vec<_> = seeds
        .par_iter()
        .map(|&seed| -> Result<_, TuneError> {
            let mut learner =
                config
                    .registry
                    .build(&config.learner, config.params, Some(settings))?;
            let log = runner.run_episode(&scenario, learner.as_mut(), seed, &mut [])?;
            Ok(episode_metrics(&scenario, &log, EPSILON))
        })
        .collect::<Result<_, _>>()?;
    let summary = summarize_with(&per_seed, false);
    let n = summary.len().max(1) as f64;
    let fin_of = |s: &crate::metrics::SegmentSummary| {
        if s.final_error_mm_iqm.is_finite() {
            s.final_error_mm_iqm
        } else {
            1e3
        }
    };
    let tte = summary.iter().map(|s| s.throws_to_epsilon_iqm).sum::<f64>() / n;
    let fin = summary.iter().map(fin_of).sum::<f64>() / n;
    let score = summary
        .iter()
        .zip(&scenario.segments)
        .map(|(s, seg)| {
            s.throws_to_epsilon_iqm / (seg.len + 1) as f64 + (fin_of(s) / (EPSILON * 1e3)).max(1.0)
        })
        .sum::<f64>()
        / n;
    Ok(TrialScore {
        throws_to_epsilon_iqm: tte,
        final_error_mm_iqm: fin,
        score,
    })
}

fn better(a: &TrialResult, b: &TrialResult) -> std::cmp::Ordering {
    a.score.total_cmp(&b.score).then(a.trial.cmp(&b.trial))
}

/// Runs the tuning, each trial's evaluation with [`evaluate_trial`] on this process's
/// rayon pool.
pub fn tune(config: &TuneConfig) -> Result<TuneResult, TuneError> {
    tune_with(config, |batch, seeds| {
        batch
            .iter()
            .map(|(_, settings)| evaluate_trial(config, settings, seeds))
            .collect()
    })
}

/// Runs the tuning with another executor of the trials: `evaluate(batch, seeds)` scores
/// every (trial number, settings) of `batch` on `seeds` and returns their
/// [`TrialScore`]s in batch order. It is called once per rung with the trials alive
/// there; given [`evaluate_trial`] (on any executor), the result equals [`tune`]'s.
/// `python -m throwlab.tune --ray` runs each rung as a Ray Tune experiment.
pub fn tune_with<E>(config: &TuneConfig, mut evaluate: E) -> Result<TuneResult, TuneError>
where
    E: FnMut(&[(usize, LearnerSettings)], &[u64]) -> Result<Vec<TrialScore>, TuneError>,
{
    let registry = &config.registry;
    let space = registry
        .tune_space(&config.learner)
        .ok_or_else(|| TuneError::NoSearchSpace(config.learner.clone()))?;
    if !(1..=MAX_TRIALS).contains(&config.trials) {
        return Err(TuneError::Trials(config.trials));
    }
    let [first, last] = config.seeds;
    let bad = |reason| TuneError::Seeds {
        first,
        last,
        reason,
    };
    if last < first {
        return Err(bad("the last seed is below the first"));
    }
    if last - first >= MAX_TUNING_SEEDS {
        return Err(bad("more than 10000 seeds"));
    }
    if first < EVALUATION_SEEDS.end {
        return Err(bad("they overlap the evaluation seeds"));
    }
    let seeds: Vec<u64> = (first..=last).collect();
    let scenario = Scenario::new(config.scenario, config.preset);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(config.sampler_seed);
    let mut candidates = Vec::with_capacity(config.trials);
    candidates.push(
        registry
            .reference(&config.learner)
            .ok_or_else(|| TuneError::NoSearchSpace(config.learner.clone()))?,
    );
    for _ in 1..config.trials {
        candidates.push(sample_valid(registry, &config.learner, space, &mut rng)?);
    }
    let n = seeds.len();
    let rung_seeds: Vec<usize> = {
        let mut r = vec![n.div_ceil(4), n.div_ceil(2), n];
        r.dedup();
        r
    };
    let mut results: Vec<Option<TrialResult>> = vec![None; candidates.len()];
    let mut alive: Vec<usize> = (0..candidates.len()).collect();
    let mut tuning_throws = 0u64;
    for (rung, &m) in rung_seeds.iter().enumerate() {
        let batch: Vec<(usize, LearnerSettings)> =
            alive.iter().map(|&t| (t, candidates[t].clone())).collect();
        let scores = evaluate(&batch, &seeds[..m])?;
        if scores.len() != batch.len() {
            return Err(TuneError::Evaluator(format!(
                "{} scores for {} trials in rung {rung}; return one per trial, in order",
                scores.len(),
                batch.len()
            )));
        }
        let scored: Vec<TrialResult> = batch
            .into_iter()
            .zip(scores)
            .map(|((t, settings), s)| TrialResult {
                trial: t,
                settings,
                seeds: m,
                rung,
                throws_to_epsilon_iqm: s.throws_to_epsilon_iqm,
                final_error_mm_iqm: s.final_error_mm_iqm,
                score: s.score,
            })
            .collect();
        tuning_throws += (alive.len() * m * scenario.throws()) as u64;
        let mut order = scored.clone();
        order.sort_by(better);
        for r in scored {
            let t = r.trial;
            results[t] = Some(r);
        }
        let keep = if rung + 1 == rung_seeds.len() {
            order.len()
        } else {
            order.len().div_ceil(3)
        };
        alive = order.iter().take(keep).map(|r| r.trial).collect();
    }
    let trials: Vec<TrialResult> = results.into_iter().flatten().collect();
    let full: Vec<&TrialResult> = trials.iter().filter(|r| r.seeds == n).collect();
    let reference = match trials.iter().find(|r| r.trial == 0 && r.seeds == n) {
        Some(r) => r.clone(),
        None => {
            let batch = [(0, candidates[0].clone())];
            let s = evaluate(&batch, &seeds)?
                .first()
                .copied()
                .ok_or_else(|| TuneError::Evaluator("no score for the reference trial".into()))?;
            tuning_throws += (n * scenario.throws()) as u64;
            TrialResult {
                trial: 0,
                settings: candidates[0].clone(),
                seeds: n,
                rung: rung_seeds.len() - 1,
                throws_to_epsilon_iqm: s.throws_to_epsilon_iqm,
                final_error_mm_iqm: s.final_error_mm_iqm,
                score: s.score,
            }
        }
    };
    let best = full
        .into_iter()
        .chain(std::iter::once(&reference))
        .min_by(|a, b| better(a, b))
        .cloned()
        .unwrap_or_else(|| reference.clone());
    let record = TuningRecord {
        scenario: config.scenario.name().to_owned(),
        preset: config.preset.name().to_owned(),
        seeds: config.seeds,
        trials: config.trials,
        method: "successive-halving".into(),
        sampler_seed: config.sampler_seed,
        score: best.score,
        reference_score: reference.score,
        score_throws_to_epsilon_iqm: best.throws_to_epsilon_iqm,
        score_final_error_mm_iqm: best.final_error_mm_iqm,
        reference_throws_to_epsilon_iqm: reference.throws_to_epsilon_iqm,
        reference_final_error_mm_iqm: reference.final_error_mm_iqm,
        tuning_throws,
        command: format!(
            "throwlab tune --learner {} --scenario {} --preset {} --trials {} --seeds {}..{} --sampler-seed {}",
            config.learner,
            config.scenario.name(),
            config.preset.name(),
            config.trials,
            first,
            last,
            config.sampler_seed
        ),
    };
    Ok(TuneResult {
        chosen: SettingsFile {
            settings: best.settings.clone(),
            tuning: Some(record),
        },
        reference,
        best,
        trials,
        tuning_throws,
    })
}

/// The comment at the top of a tuned settings file: what was tuned, on which seeds,
/// written by which command (`writer`, e.g. `` `throwlab tune` ``), and the name of the
/// trials CSV beside it.
pub fn settings_file_header(config: &TuneConfig, writer: &str, trials_csv_name: &str) -> String {
    format!(
        "Settings of `{}` tuned for the `{}` scenario on seeds {}..{} (both included),\n\
         disjoint from the evaluation seeds 0..31. Written by {writer}; see\n\
         eval/src/tune.rs for the method and `{trials_csv_name}` for every trial.",
        config.learner,
        config.scenario.name(),
        config.seeds[0],
        config.seeds[1],
    )
}

/// The trials as CSV (one row per trial at its last rung), the tuning evidence written
/// beside the settings file.
pub fn trials_csv(result: &TuneResult) -> String {
    let mut out =
        String::from("trial,rung,seeds,score,throws_to_epsilon_iqm,final_error_mm_iqm,settings\n");
    for t in &result.trials {
        let settings = serde_json::to_string(&t.settings).unwrap_or_default();
        out.push_str(&format!(
            "{},{},{},{:.4},{:.3},{:.3},\"{}\"\n",
            t.trial,
            t.rung,
            t.seeds,
            t.score,
            t.throws_to_epsilon_iqm,
            t.final_error_mm_iqm,
            settings.replace('"', "\"\"")
        ));
    }
    out
}

#[cfg(test)]
#[path = "tune_tests.rs"]
mod tests;
