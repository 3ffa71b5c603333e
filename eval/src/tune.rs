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
//! budgets or need a Python runtime; the Ray Tune port (issue #15) uses the same space and
//! seeds. Every throw of every trial counts in [`TuneResult::tuning_throws`].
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

/// The search space of `learner` (`None`: it has none, e.g. the paper's learners).
pub fn search_space(learner: &str) -> Option<&'static [Knob]> {
    Some(match learner {
        "spsa" | "fdsa" => SA_SPACE,
        "cmaes" => CMAES_SPACE,
        "cem" => CEM_SPACE,
        "pgpe" => PGPE_SPACE,
        "newton-ilc" => NEWTON_SPACE,
        "broyden-ilc" => BROYDEN_SPACE,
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
         newton-ilc, broyden-ilc (the paper's learners keep the paper's settings)"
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

/// `settings` on `seeds`: (mean IQM throws to ε, mean IQM final error mm, score).
fn evaluate(
    config: &TuneConfig,
    scenario: &Scenario,
    settings: &LearnerSettings,
    seeds: &[u64],
) -> Result<(f64, f64, f64), TuneError> {
    let runner = Runner::new(config.params);
    let per_seed: Vec<_> = seeds
        .par_iter()
        .map(|&seed| -> Result<_, TuneError> {
            let mut learner = build_learner_with(&config.learner, config.params, Some(settings))?;
            let log = runner.run_episode(scenario, learner.as_mut(), seed, &mut [])?;
            Ok(episode_metrics(scenario, &log, EPSILON))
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
    Ok((tte, fin, score))
}

fn better(a: &TrialResult, b: &TrialResult) -> std::cmp::Ordering {
    a.score.total_cmp(&b.score).then(a.trial.cmp(&b.trial))
}

/// Runs the tuning.
pub fn tune(config: &TuneConfig) -> Result<TuneResult, TuneError> {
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
        let scored: Vec<TrialResult> = alive
            .iter()
            .map(|&t| {
                let (tte, fin, score) = evaluate(config, &scenario, &candidates[t], &seeds[..m])?;
                Ok(TrialResult {
                    trial: t,
                    settings: candidates[t].clone(),
                    seeds: m,
                    rung,
                    throws_to_epsilon_iqm: tte,
                    final_error_mm_iqm: fin,
                    score,
                })
            })
            .collect::<Result<_, TuneError>>()?;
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
            let (tte, fin, score) = evaluate(config, &scenario, &candidates[0], &seeds)?;
            tuning_throws += (n * scenario.throws()) as u64;
            TrialResult {
                trial: 0,
                settings: candidates[0].clone(),
                seeds: n,
                rung: rung_seeds.len() - 1,
                throws_to_epsilon_iqm: tte,
                final_error_mm_iqm: fin,
                score,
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
