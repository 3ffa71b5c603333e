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
use throwlab_agents::learners::{BuildError, LearnerSettings, build_learner_with};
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

/// Evaluation seeds the tuner refuses to tune on: 0..32, the leaderboard's default seeds.
pub const EVALUATION_SEEDS: std::ops::Range<u64> = 0..32;

/// The seeds the project tunes on (both included): 1000…1031.
pub const TUNING_SEEDS: [u64; 2] = [1000, 1031];

/// How a knob is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KnobScale {
    /// Log-uniform in [low, high] (low > 0).
    Log,
    /// Uniform in [low, high].
    Linear,
    /// Uniform over the integers low…high.
    Integer,
    /// A boolean, true with probability ½ (low and high are ignored).
    Flag,
}

/// One tuned field of a learner's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Knob {
    /// The settings field.
    pub field: &'static str,
    /// Lower end of the range.
    pub low: f64,
    /// Upper end of the range.
    pub high: f64,
    /// How it is drawn.
    pub scale: KnobScale,
}

const fn knob(field: &'static str, low: f64, high: f64, scale: KnobScale) -> Knob {
    Knob {
        field,
        low,
        high,
        scale,
    }
}

use KnobScale::{Flag, Integer, Linear, Log};

/// Gains of the stochastic approximation learners \[ours\]: a around the reference 0.3 over
/// three decades, A up to a quarter of a 400-throw budget's iterations, c from below the
/// throw noise (~2 mm of apex) to 10× the reference, Spall's exponents around their
/// asymptotic values.
const SA_SPACE: &[Knob] = &[
    knob("a", 0.01, 30.0, Log),
    knob("big_a", 0.0, 50.0, Linear),
    knob("c", 0.001, 0.1, Log),
    knob("alpha", 0.3, 1.0, Linear),
    knob("gamma", 0.0, 0.3, Linear),
    knob("max_step", 0.005, 0.2, Log),
];

/// Step sizes of the evolution strategies \[ours\]: σ₀ from 0.002 (about the throw noise,
/// ~2 mm of apex) to 0.2 (far beyond the prior's 30–60 mm error, so the range cannot be
/// what stops the search), populations from the smallest useful to ~2× Hansen's 7.
const CMAES_SPACE: &[Knob] = &[
    knob("sigma0", 0.002, 0.2, Log),
    knob("population", 4.0, 16.0, Integer),
    knob("sigma_max", 0.05, 1.0, Log),
];

const CEM_SPACE: &[Knob] = &[
    knob("population", 4.0, 40.0, Integer),
    knob("elite_fraction", 0.1, 0.5, Linear),
    knob("smoothing", 0.2, 1.0, Linear),
    knob("sigma0", 0.002, 0.2, Log),
    knob("sigma_min", 1e-5, 1e-2, Log),
    knob("full_covariance", 0.0, 1.0, Flag),
];

const PGPE_SPACE: &[Knob] = &[
    knob("lr_mu", 0.02, 1.0, Log),
    knob("lr_sigma", 0.005, 0.5, Log),
    knob("sigma0", 0.002, 0.2, Log),
    knob("baseline_decay", 0.5, 0.99, Linear),
];

const NEWTON_SPACE: &[Knob] = &[
    knob("gain", 0.3, 1.2, Linear),
    knob("max_step", 0.02, 0.5, Log),
];

const BROYDEN_SPACE: &[Knob] = &[
    knob("gain", 0.3, 1.2, Linear),
    knob("max_step", 0.02, 0.5, Log),
    knob("min_step", 0.0005, 0.02, Log),
];

/// `secant-ilc` \[ours\]: the probe from below the apex noise (~2 mm) to far beyond
/// the local region, the trust radius as `newton-ilc`'s, the gain from a damped to an
/// over-relaxed step, the Broyden threshold and the acceptance margin around the noise,
/// the anchor from a slow pull to most of the way per step, and which axes to probe (a
/// draw with fewer than two is redrawn).
const SECANT_SPACE: &[Knob] = &[
    knob("probe_size", 0.001, 0.08, Log),
    knob("gain", 0.3, 1.2, Linear),
    knob("max_step", 0.02, 0.5, Log),
    knob("min_update", 0.0005, 0.02, Log),
    knob("accept_margin", 0.0005, 0.02, Log),
    knob("max_failures", 1.0, 6.0, Integer),
    knob("anchor_weight", 0.01, 3.0, Log),
    knob("probe_alpha", 0.0, 1.0, Flag),
    knob("probe_beta", 0.0, 1.0, Flag),
    knob("probe_theta", 0.0, 1.0, Flag),
];

/// `rls-ilc` \[ours\]: memories from 2 to 100 throws, the dither as `secant-ilc`'s probe,
/// the prior on J over four decades.
const RLS_SPACE: &[Knob] = &[
    knob("forgetting", 0.5, 0.99, Linear),
    knob("dither", 0.001, 0.05, Log),
    knob("dither_min", 0.00001, 0.001, Log),
    knob("prior_variance", 0.01, 100.0, Log),
    knob("gain", 0.3, 1.2, Linear),
    knob("max_step", 0.02, 0.5, Log),
    knob("anchor_weight", 0.01, 3.0, Log),
];

/// The search space of `learner` (`None`: it has none, e.g. the paper's learners).
pub fn search_space(learner: &str) -> Option<&'static [Knob]> {
    Some(match learner {
        "spsa" | "fdsa" => SA_SPACE,
        "cmaes" => CMAES_SPACE,
        "cem" => CEM_SPACE,
        "pgpe" => PGPE_SPACE,
        "newton-ilc" => NEWTON_SPACE,
        "broyden-ilc" => BROYDEN_SPACE,
        "secant-ilc" => SECANT_SPACE,
        "rls-ilc" => RLS_SPACE,
        _ => return None,
    })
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
}

impl TuneConfig {
    /// Tuning `learner` on `scenario`, paper preset, 64 trials, seeds [`TUNING_SEEDS`].
    pub fn new(learner: &str, scenario: ScenarioKind) -> Self {
        TuneConfig {
            learner: learner.to_owned(),
            scenario,
            preset: NoisePreset::Paper,
            trials: 64,
            seeds: TUNING_SEEDS,
            sampler_seed: 0,
            params: ModelParams::default(),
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
        "learner `{0}` has no search space; tune one of spsa, fdsa, cmaes, cem, pgpe, \
         newton-ilc, broyden-ilc, secant-ilc, rls-ilc (the paper's learners keep the paper's settings)"
    )]
    NoSearchSpace(String),
    /// Trials out of range.
    #[error("--trials = {0} is outside 1..={MAX_TRIALS}")]
    Trials(usize),
    /// Seed range empty, too long or overlapping the evaluation seeds.
    #[error(
        "tuning seeds {first}..{last}: {reason}; tune on seeds disjoint from the evaluation \
         seeds 0..31, e.g. 1000..1031"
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
    learner: &str,
    space: &[Knob],
    rng: &mut Xoshiro256PlusPlus,
) -> Result<LearnerSettings, BuildError> {
    let reference = LearnerSettings::reference(learner).ok_or_else(|| {
        BuildError::Unknown(throwlab_agents::learners::UnknownLearner {
            name: learner.to_owned(),
        })
    })?;
    let mut value = serde_json::to_value(&reference).unwrap_or(serde_json::Value::Null);
    if let Some(fields) = value.get_mut(learner).and_then(|v| v.as_object_mut()) {
        for k in space {
            let u: f64 = rng.random();
            let v = match k.scale {
                Log => round3((k.low.ln() + u * (k.high.ln() - k.low.ln())).exp()),
                Linear => round3(k.low + u * (k.high - k.low)),
                Integer => (k.low + (u * (k.high - k.low + 1.0)).floor()).min(k.high),
                Flag => {
                    fields.insert(k.field.to_owned(), serde_json::Value::from(u < 0.5));
                    continue;
                }
            };
            let v = v.clamp(k.low, k.high);
            fields.insert(
                k.field.to_owned(),
                if k.scale == Integer {
                    serde_json::Value::from(v as u64)
                } else {
                    serde_json::Value::from(v)
                },
            );
        }
    }
    let settings: LearnerSettings = serde_json::from_value(value).map_err(|e| {
        BuildError::Settings(throwlab_agents::learners::SettingsError::Inconsistent {
            learner: reference.learner(),
            reason: format!("sampled settings do not deserialise: {e}"),
        })
    })?;
    settings.validate()?;
    Ok(settings)
}

/// A draw of [`sample`] that passes validation: draws that break a rule between fields
/// (e.g. CMA-ES's σ₀ ≤ σ_max) are redrawn, up to 1000 times.
fn sample_valid(
    learner: &str,
    space: &[Knob],
    rng: &mut Xoshiro256PlusPlus,
) -> Result<LearnerSettings, BuildError> {
    let mut last = None;
    for _ in 0..1000 {
        match sample(learner, space, rng) {
            Ok(s) => return Ok(s),
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| {
        BuildError::Unknown(throwlab_agents::learners::UnknownLearner {
            name: learner.to_owned(),
        })
    }))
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
            let mut learner = build_learner_with(&config.learner, config.params, Some(settings))?;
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
    let space = search_space(&config.learner)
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
        LearnerSettings::reference(&config.learner)
            .ok_or_else(|| TuneError::NoSearchSpace(config.learner.clone()))?,
    );
    for _ in 1..config.trials {
        candidates.push(sample_valid(&config.learner, space, &mut rng)?);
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
mod tests {
    use super::*;

    fn small(learner: &str) -> TuneConfig {
        TuneConfig {
            trials: 4,
            seeds: [1000, 1003],
            ..TuneConfig::new(learner, ScenarioKind::Paper)
        }
    }

    #[test]
    fn every_sampled_setting_is_valid_and_inside_its_space() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        for learner in [
            "spsa",
            "fdsa",
            "cmaes",
            "cem",
            "pgpe",
            "newton-ilc",
            "broyden-ilc",
            "secant-ilc",
            "rls-ilc",
        ] {
            let space = search_space(learner).unwrap();
            for _ in 0..200 {
                let s = sample_valid(learner, space, &mut rng).unwrap();
                let v = serde_json::to_value(&s).unwrap();
                for k in space.iter().filter(|k| k.scale != KnobScale::Flag) {
                    let x = v[learner][k.field].as_f64().unwrap();
                    assert!((k.low..=k.high).contains(&x), "{learner}.{} = {x}", k.field);
                }
            }
        }
        assert!(search_space("virtual-goal").is_none());
    }

    #[test]
    fn tuning_is_deterministic_and_never_worse_than_the_reference() {
        let a = tune(&small("spsa")).unwrap();
        let b = tune(&small("spsa")).unwrap();
        assert_eq!(a.chosen, b.chosen);
        assert_eq!(a.trials, b.trials);
        assert!(better(&a.best, &a.reference).is_le());
        assert_eq!(
            a.reference.settings,
            LearnerSettings::reference("spsa").unwrap()
        );
        assert!(a.tuning_throws >= 4 * 32);
        assert!(trials_csv(&a).lines().count() == 5);
    }

    #[test]
    fn another_executor_of_the_trials_gives_the_same_tuning() {
        let config = small("cmaes");
        let direct = tune(&config).unwrap();
        // Each rung's trials evaluated last to first, each alone on one thread, as
        // separate Ray Tune trials would.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let mut rungs = Vec::new();
        let other = tune_with(&config, |batch, seeds| {
            rungs.push((batch.len(), seeds.len()));
            let mut scores: Vec<TrialScore> = batch
                .iter()
                .rev()
                .map(|(_, s)| pool.install(|| evaluate_trial(&config, s, seeds)))
                .collect::<Result<_, _>>()?;
            scores.reverse();
            Ok(scores)
        })
        .unwrap();
        assert_eq!(other.chosen, direct.chosen);
        assert_eq!(other.trials, direct.trials);
        assert_eq!(other.tuning_throws, direct.tuning_throws);
        // 4 seeds: rungs of 1, 2 and 4 seeds, keeping the best third (rounded up).
        assert_eq!(rungs[..3], [(4, 1), (2, 2), (1, 4)]);
        let short = tune_with(&config, |_, _| Ok(Vec::new())).unwrap_err();
        assert!(
            short
                .to_string()
                .contains("0 scores for 4 trials in rung 0"),
            "{short}"
        );
    }

    #[test]
    fn bad_tuning_requests_are_named() {
        let e = |c: TuneConfig| tune(&c).unwrap_err().to_string();
        assert!(
            e(TuneConfig {
                seeds: [0, 31],
                ..small("spsa")
            })
            .contains("overlap")
        );
        assert!(
            e(TuneConfig {
                seeds: [1031, 1000],
                ..small("spsa")
            })
            .contains("below")
        );
        assert!(
            e(TuneConfig {
                trials: 0,
                ..small("spsa")
            })
            .contains("--trials")
        );
        assert!(e(small("virtual-goal")).contains("no search space"));
    }
}
