//! The class of every learner on the leaderboard (SPEC §10–11, issue #23): the tables
//! group by it and "what the model is worth" ([`super::model_worth`]) compares the best
//! learner of one class with the best of another.
//!
//! * **The run's learners** are learners of the run's registry
//!   ([`LeaderboardConfig::registry`]): their class is their entry's. A name without an
//!   entry is a [`LeaderboardError::Unclassed`] (the plan refuses it before, as unknown).
//! * **External learners** (episodes run elsewhere, `--external`) are classed by the first
//!   rule that applies:
//!   1. the `learner_class` field of their episodes
//!      ([`EpisodeLog::learner_class`](crate::record::EpisodeLog::learner_class)); all
//!      episodes of one learner that carry it must agree
//!      ([`LeaderboardError::ExternalClassConflict`]);
//!   2. the name, or the name without one of [`RENAMING_PREFIXES`] (`ext-`, `py-`: how the
//!      leaderboard's own error message and `bindings/examples/sb3_compare.py` rename a
//!      registry learner's episodes run elsewhere), is a registry name: its class;
//!   3. the name starts with one of [`RL_LIBRARY_PREFIXES`] (`sb3-`, `rllib-`: how the
//!      repository's exporters name stable-baselines3 and RLlib agents): `rl`;
//!   4. otherwise a [`LeaderboardError::ExternalUnclassed`] asking for `learner_class`.
//!
//!   Rules 2 and 3 only read names this repository writes, so the committed episodes
//!   (`docs/sb3/episodes.jsonl`: `sb3-ppo`, `sb3-sac`, `sb3-td3`, `py-virtual-goal`,
//!   `py-model-inverse`) keep their classes without the field; an unknown name is never
//!   guessed.

use throwlab_agents::learners::{LearnerClass, Registry, class_of};

use super::{LeaderboardConfig, LeaderboardError};

/// Prefixes that rename a registry learner's episodes run elsewhere (`ext-newton-ilc`,
/// `py-virtual-goal`): the rest of the name gives the class.
pub const RENAMING_PREFIXES: [&str; 2] = ["ext-", "py-"];

/// Name prefixes of the reinforcement-learning libraries' agents as this repository's
/// exporters write them (`sb3-ppo`, `rllib-ppo`): class `rl`.
pub const RL_LIBRARY_PREFIXES: [&str; 2] = ["sb3-", "rllib-"];

/// The class of the run's learner `name`, from its entry in the run's `registry`.
pub fn class_of_run_learner(
    registry: &Registry,
    name: &str,
) -> Result<LearnerClass, LeaderboardError> {
    registry
        .class_of(name)
        .ok_or_else(|| LeaderboardError::Unclassed {
            learner: name.to_owned(),
        })
}

/// The class an external learner's name alone gives (rules 2 and 3 of the module docs,
/// the built-in learners' names), `None` when it gives none.
pub fn class_of_external_name(name: &str) -> Option<LearnerClass> {
    class_of_external_name_in(&Registry::builtin(), name)
}

/// [`class_of_external_name`] with the names of `registry` (and the built-in ones).
pub fn class_of_external_name_in(registry: &Registry, name: &str) -> Option<LearnerClass> {
    let known = |n: &str| registry.class_of(n).or_else(|| class_of(n));
    known(name)
        .or_else(|| {
            RENAMING_PREFIXES
                .iter()
                .find_map(|p| name.strip_prefix(p).and_then(known))
        })
        .or_else(|| {
            RL_LIBRARY_PREFIXES
                .iter()
                .any(|p| name.starts_with(p))
                .then_some(LearnerClass::Rl)
        })
}

/// The class of each external learner of `names` (in that order) from its episodes in
/// `config.external` (the rules of the module docs).
pub fn external_classes(
    config: &LeaderboardConfig,
    names: &[String],
) -> Result<Vec<LearnerClass>, LeaderboardError> {
    names
        .iter()
        .map(|name| {
            let mut given: Option<LearnerClass> = None;
            for log in config
                .external
                .iter()
                .map(|e| &e.log)
                .filter(|l| &l.learner == name)
            {
                match (given, log.learner_class) {
                    (Some(first), Some(second)) if first != second => {
                        return Err(LeaderboardError::ExternalClassConflict {
                            learner: name.clone(),
                            first,
                            second,
                        });
                    }
                    (None, Some(c)) => given = Some(c),
                    _ => {}
                }
            }
            given
                .or_else(|| class_of_external_name_in(&config.registry, name))
                .ok_or_else(|| LeaderboardError::ExternalUnclassed {
                    learner: name.clone(),
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn external_names_are_classed_only_by_the_repositorys_conventions() {
        let c = class_of_external_name;
        assert_eq!(c("ext-model-inverse"), Some(LearnerClass::ModelBased));
        assert_eq!(c("py-virtual-goal"), Some(LearnerClass::ModelBased));
        assert_eq!(c("py-cmaes"), Some(LearnerClass::BlackBox));
        assert_eq!(c("ext-secant-ilc"), Some(LearnerClass::ModelFree));
        assert_eq!(c("ppo"), Some(LearnerClass::Rl));
        for rl in ["sb3-ppo", "sb3-sac", "sb3-td3", "rllib-ppo"] {
            assert_eq!(c(rl), Some(LearnerClass::Rl), "{rl}");
        }
        for unknown in ["my-agent", "ext-", "py-ppo2", "nevergrad-ngopt", "SB3-ppo"] {
            assert_eq!(c(unknown), None, "{unknown}");
        }
        let r = Registry::builtin();
        assert!(class_of_run_learner(&r, "newton-ilc").is_ok());
        let e = class_of_run_learner(&r, "nope").unwrap_err().to_string();
        assert!(e.contains("`nope`") && e.contains("registry"), "{e}");
    }
}
