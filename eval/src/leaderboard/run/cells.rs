//! The cells and costs of a run: one learner's episodes of a (scenario, preset)
//! summarised into a [`Cell`], its figures' curves, and its cost over the run into a
//! [`LearnerCost`].

use super::*;

/// The results of learner `li` on scenario `si` (job order: learner, scenario, seed).
pub(super) fn chunk_of<T>(results: &[T], li: usize, si: usize, ns: usize, seeds: usize) -> &[T] {
    let start = (li * ns + si) * seeds;
    &results[start..start + seeds]
}

/// (goal, ‖e‖ mm) of the first throw at each goal of the `unseen` segment (measured ones).
pub(super) fn unseen_first_throws(
    scenario: &Scenario,
    log: &EpisodeLog,
) -> crate::figures::FirstThrows {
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

/// The cell of `name` (of class `class`) on `scenario` from its episodes; `seconds` is
/// their wall time; `intervals`: with the bootstrap intervals.
pub(super) fn cell_of(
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
        coverage: String::new(),
        episode_millis: seconds / logs.len().max(1) as f64 * 1e3,
        per_seed: seed_throws(logs, &per_seed),
    }
}

/// ‖e‖ per throw per episode.
pub(super) fn error_curves(logs: &[&EpisodeLog]) -> SeedCurves {
    logs.iter()
        .map(|l| l.throws.iter().map(|r| r.error_norm).collect())
        .collect()
}

/// The cost row of `name` over its episodes; `seconds` is their total wall time.
pub(super) fn cost_of(name: &str, episodes: &[&EpisodeLog], seconds: f64) -> LearnerCost {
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
