//! External episodes (SPEC §11): episodes run outside this process (stable-baselines3
//! agents, a Python learner), read as one [`EpisodeLog`] per JSON line, re-derived and
//! checked (never trusted) and checked against the run they join.

use super::*;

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

pub(super) fn episode_key(log: &EpisodeLog) -> (String, String, String, u64) {
    (
        log.learner.clone(),
        log.scenario.clone(),
        log.preset.clone(),
        log.seed,
    )
}

pub(super) fn duplicate(first: usize, unit: &str) -> (String, String) {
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

/// Checks the external episodes against the run; returns their learners in order of
/// first appearance.
pub(super) fn check_external(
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
