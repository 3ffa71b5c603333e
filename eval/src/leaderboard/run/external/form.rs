//! The strict external form of an [`EpisodeLog`]: the runner's JSON form, every field
//! required (`learner_class` optional) and no unknown field accepted
//! (`deny_unknown_fields`), within size limits, its values rankable ([`check_episode`]).

use serde::Deserialize;
use throwlab_agents::learners::LearnerClass;
use throwlab_env::{ArmCommand, ArmScheme, ThrowStatus, clip};

use super::{EpisodeKey, HashMap, LeaderboardError, duplicate, episode_key};
use crate::record::{EpisodeLog, ThrowRecord};
use throwlab_env::Readable;

/// The largest external episodes input (a file, or the text given to
/// [`parse_external_episodes`]), bytes: 256 MiB, about 1,300 episodes of the 400-throw
/// `budget` scenario.
pub const MAX_EXTERNAL_FILE_BYTES: usize = 256 << 20;

/// The longest line (one episode) of an external episodes input, bytes: 4 MiB, some 20
/// times a 400-throw `budget` episode.
pub const MAX_EXTERNAL_LINE_BYTES: usize = 4 << 20;

/// The longest external learner name, characters (of `A–Z a–z 0–9 - _ . +`, starting with
/// a letter or digit).
pub const MAX_EXTERNAL_NAME_CHARS: usize = 64;

/// An external episode and where it was read: its input's name and 1-based line (for an
/// episode given in code, any name and its 1-based index).
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalEpisode {
    /// The episode.
    pub log: EpisodeLog,
    /// Its input, e.g. the file name.
    pub source: String,
    /// Its 1-based line in the input.
    pub line: usize,
}

impl ExternalEpisode {
    /// An episode given in code, named `external episodes, line <line>` in errors.
    pub fn new(log: EpisodeLog, line: usize) -> Self {
        ExternalEpisode {
            log,
            source: "external episodes".into(),
            line,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Command {
    alpha: f64,
    beta: f64,
    theta_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Throw {
    throw: u32,
    segment: String,
    goal: [f64; 2],
    command: Command,
    u: [f64; 4],
    delta_u: f64,
    status: ThrowStatus,
    measured_apex: Option<[f64; 2]>,
    error_norm: Option<f64>,
    reward: f64,
    saturated_ticks: u32,
    violation: bool,
    update_micros: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Episode {
    learner: String,
    scenario: String,
    preset: String,
    seed: u64,
    #[serde(default)]
    learner_class: Option<LearnerClass>,
    #[serde(default)]
    arm_scheme: ArmScheme,
    training_throws: u64,
    throws: Vec<Throw>,
}

impl From<Throw> for ThrowRecord {
    fn from(t: Throw) -> Self {
        ThrowRecord {
            throw: t.throw,
            segment: t.segment,
            goal: t.goal,
            command: ArmCommand {
                alpha: t.command.alpha,
                beta: t.command.beta,
                theta_s: t.command.theta_s,
            },
            u: t.u,
            delta_u: t.delta_u,
            status: t.status,
            measured_apex: t.measured_apex,
            error_norm: t.error_norm,
            reward: t.reward,
            saturated_ticks: t.saturated_ticks,
            violation: t.violation,
            update_micros: t.update_micros,
        }
    }
}

impl From<Episode> for EpisodeLog {
    fn from(e: Episode) -> Self {
        EpisodeLog {
            learner: e.learner,
            scenario: e.scenario,
            preset: e.preset,
            seed: e.seed,
            learner_class: e.learner_class,
            arm_scheme: e.arm_scheme,
            training_throws: e.training_throws,
            throws: e.throws.into_iter().map(ThrowRecord::from).collect(),
        }
    }
}

/// Reads external episodes, one [`EpisodeLog`] as JSON per line (blank lines skipped) in
/// the strict form (no unknown field); `source` names the input in errors. An input
/// larger than [`MAX_EXTERNAL_FILE_BYTES`] or a line longer than
/// [`MAX_EXTERNAL_LINE_BYTES`] is a [`LeaderboardError::ExternalTooLarge`]; each episode
/// must be rankable ([`check_episode`]) and appear once per (learner, scenario, preset,
/// seed), else a [`LeaderboardError::ExternalInvalid`] naming the line and the field. Its
/// content is checked against the simulator when a run takes it
/// (`super::check_external`).
pub fn parse_external_episodes(
    text: &str,
    source: &str,
) -> Result<Vec<ExternalEpisode>, LeaderboardError> {
    let too_large = |what: String, bytes: usize, limit: usize| {
        Err(LeaderboardError::ExternalTooLarge {
            input: clip(source),
            what,
            bytes,
            limit,
        })
    };
    if text.len() > MAX_EXTERNAL_FILE_BYTES {
        return too_large("the input".into(), text.len(), MAX_EXTERNAL_FILE_BYTES);
    }
    let mut logs: Vec<ExternalEpisode> = Vec::new();
    let mut seen: HashMap<EpisodeKey, usize> = HashMap::new();
    for (i, line) in text.lines().enumerate() {
        if line.len() > MAX_EXTERNAL_LINE_BYTES {
            return too_large(
                format!("line {}", i + 1),
                line.len(),
                MAX_EXTERNAL_LINE_BYTES,
            );
        }
        if line.trim().is_empty() {
            continue;
        }
        let invalid = |(field, reason): (String, String)| LeaderboardError::ExternalInvalid {
            input: clip(source),
            line: i + 1,
            field,
            reason,
        };
        let episode: Episode =
            serde_json::from_str(line).map_err(|e| LeaderboardError::ExternalNotAnEpisode {
                input: clip(source),
                line: i + 1,
                error: throwlab_env::clip_message(&e.to_string()),
            })?;
        let e = ExternalEpisode {
            log: episode.into(),
            source: source.to_owned(),
            line: i + 1,
        };
        check_episode(&e.log).map_err(invalid)?;
        let key = episode_key(&e.log);
        if let Some(&first) = seen.get(&key) {
            return Err(invalid(duplicate(&logs[first])));
        }
        seen.insert(key, logs.len());
        logs.push(e);
    }
    Ok(logs)
}

/// Whether a learner name is one an external episode may carry: 1 to
/// [`MAX_EXTERNAL_NAME_CHARS`] characters of `A–Z a–z 0–9 - _ . +`, the first a letter or
/// digit (it becomes a Markdown table cell, a CSV field and a file name).
pub fn check_learner_name(name: &str) -> Result<(), String> {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_.+".contains(c);
    if name.is_empty() {
        return Err("is empty; name the learner".into());
    }
    if name.len() > MAX_EXTERNAL_NAME_CHARS {
        return Err(format!(
            "is {} bytes long; a learner name has at most {MAX_EXTERNAL_NAME_CHARS} characters",
            name.len()
        ));
    }
    if !name.chars().all(safe) || !name.starts_with(|c: char| c.is_ascii_alphanumeric()) {
        return Err(format!(
            "`{}` holds characters outside A-Z a-z 0-9 - _ . + (or does not start with a \
             letter or digit); rename the learner with those only, e.g. `sb3-ppo`",
            name.escape_debug()
        ));
    }
    Ok(())
}

/// Whether an external episode can be ranked: returns the first bad field and what it must
/// be. The learner name passes [`check_learner_name`]; throw numbers run 1..=n in order;
/// `error_norm` is finite and >= 0 or absent (unmeasured); the measured apex, goal, u and
/// reward are finite. Whether the values are the simulator's is [`crate::verify`]'s check.
pub fn check_episode(log: &EpisodeLog) -> Result<(), (String, String)> {
    check_learner_name(&log.learner).map_err(|reason| ("learner".to_owned(), reason))?;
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
        if !r.u.iter().all(|v| v.is_finite()) {
            return bad("u", "must be finite".into());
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
