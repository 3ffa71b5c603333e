//! External episodes (SPEC §11, issues #11 and #24): episodes run outside this process
//! (stable-baselines3 agents, a Python learner), read as one [`EpisodeLog`] per JSON line
//! in the strict external form ([`form`]: every field, no unknown one, sizes within
//! [`MAX_EXTERNAL_FILE_BYTES`], [`MAX_EXTERNAL_LINE_BYTES`] and
//! [`MAX_EXTERNAL_NAME_CHARS`]), then checked against the run and **replayed**
//! ([`crate::verify`]): what is ranked is what the simulator measures for the episode's
//! commands and seed, never what the file says.

use std::path::Path;

use throwlab_env::clip;

use super::*;
use crate::verify::{Mismatch, rederive, replay};

mod form;

pub use form::{
    ExternalEpisode, MAX_EXTERNAL_FILE_BYTES, MAX_EXTERNAL_LINE_BYTES, MAX_EXTERNAL_NAME_CHARS,
    check_episode, check_learner_name, parse_external_episodes,
};

/// Reads an external episodes file ([`parse_external_episodes`]), refusing one larger than
/// [`MAX_EXTERNAL_FILE_BYTES`] before reading it.
pub fn read_external_episodes(path: &Path) -> Result<Vec<ExternalEpisode>, LeaderboardError> {
    let name = path.display().to_string();
    let io = |source| LeaderboardError::Io {
        path: name.clone(),
        source,
    };
    let bytes = std::fs::metadata(path).map_err(io)?.len();
    if bytes > MAX_EXTERNAL_FILE_BYTES as u64 {
        return Err(LeaderboardError::ExternalTooLarge {
            input: clip(&name),
            what: "the file".into(),
            bytes: bytes as usize,
            limit: MAX_EXTERNAL_FILE_BYTES,
        });
    }
    let text = std::fs::read_to_string(path).map_err(io)?;
    parse_external_episodes(&text, &name)
}

pub(super) type EpisodeKey = (String, String, String, u64);

pub(super) fn episode_key(log: &EpisodeLog) -> EpisodeKey {
    (
        log.learner.clone(),
        log.scenario.clone(),
        log.preset.clone(),
        log.seed,
    )
}

pub(super) fn duplicate(first: &ExternalEpisode) -> (String, String) {
    (
        "seed".into(),
        format!(
            "repeats the episode (learner, scenario, preset, seed) of {}, line {}; give \
             each seed once",
            first.source, first.line
        ),
    )
}

/// Checks the external episodes against the run and replays them (or, with
/// [`LeaderboardConfig::unverified_external`], re-derives them); returns their learners in
/// order of first appearance. Cheap checks first, in order; then the replays, in parallel,
/// the first failing episode (in order) reported.
pub(super) fn check_external(
    config: &LeaderboardConfig,
    scenarios: &[Scenario],
) -> Result<Vec<String>, LeaderboardError> {
    let mut names: Vec<String> = Vec::new();
    let mut seen: HashMap<EpisodeKey, &ExternalEpisode> = HashMap::new();
    let mut budgets: HashMap<&str, &ExternalEpisode> = HashMap::new();
    let mut plan: Vec<(&ExternalEpisode, &Scenario)> = Vec::new();
    for e in &config.external {
        let log = &e.log;
        let invalid = |(field, reason): (String, String)| LeaderboardError::ExternalInvalid {
            input: clip(&e.source),
            line: e.line,
            field,
            reason,
        };
        check_episode(log).map_err(invalid)?;
        if let Some(first) = seen.insert(episode_key(log), e) {
            return Err(invalid(duplicate(first)));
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
                scenario: clip(&log.scenario),
                preset: clip(&log.preset),
            });
        };
        if log.seed >= config.seeds && !config.external_any_seed {
            return Err(LeaderboardError::ExternalSeedOutsideRun {
                input: clip(&e.source),
                line: e.line,
                learner: log.learner.clone(),
                seed: log.seed,
                seeds: config.seeds,
            });
        }
        let first = *budgets.entry(&log.learner).or_insert(e);
        if first.log.training_throws != log.training_throws {
            return Err(LeaderboardError::ExternalTrainingThrows {
                learner: log.learner.clone(),
                first: first.log.training_throws,
                first_at: format!("{}, line {}", clip(&first.source), first.line),
                other: log.training_throws,
                other_at: format!("{}, line {}", clip(&e.source), e.line),
            });
        }
        let len = scenario.throws();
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
        plan.push((e, scenario));
    }
    let verify = if config.unverified_external {
        rederive
    } else {
        replay
    };
    let failures: Vec<Option<Mismatch>> = plan
        .par_iter()
        .map(|(e, s)| verify(s, &e.log).err())
        .collect();
    if let Some((e, m)) = plan
        .iter()
        .zip(failures)
        .find_map(|((e, _), m)| m.map(|m| (e, m)))
    {
        return Err(LeaderboardError::ExternalMismatch(Box::new(
            super::super::ExternalMismatch {
                input: clip(&e.source),
                line: e.line,
                learner: e.log.learner.clone(),
                seed: e.log.seed,
                throw: m.throw(),
                field: m.field(),
                reason: m.to_string(),
                replayed: !config.unverified_external,
            },
        )));
    }
    Ok(names)
}

/// What a table says of an external cell's seeds beside the run's `seeds` (0..seeds):
/// empty when it has exactly the run's seeds, else e.g. `4 of 32 seeds` or `3 seeds
/// (10000–10002), none of the run's 0..32`.
pub(super) fn seed_coverage(logs: &[&EpisodeLog], seeds: u64) -> String {
    let inside = logs.iter().filter(|l| l.seed < seeds).count();
    let outside: Vec<u64> = logs
        .iter()
        .map(|l| l.seed)
        .filter(|&s| s >= seeds)
        .collect();
    match (inside as u64 == seeds, outside.is_empty()) {
        (true, true) => String::new(),
        (_, true) => format!("{inside} of {seeds} seeds"),
        (_, false) => {
            let (lo, hi) = (
                outside.iter().min().copied().unwrap_or(0),
                outside.iter().max().copied().unwrap_or(0),
            );
            let n = outside.len();
            if inside == 0 {
                format!("{n} seeds ({lo}–{hi}), none of the run's 0..{seeds}")
            } else {
                format!("{inside} of {seeds} seeds, {n} more outside them ({lo}–{hi})")
            }
        }
    }
}
