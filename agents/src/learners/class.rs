//! Learner classes (SPEC §10): what a learner knows about the throw, which is what the
//! leaderboard groups by and what "what the model is worth" (SPEC §11) compares.
//!
//! | class | knows | learners |
//! |---|---|---|
//! | `model-based` | the nominal throwing model (SPEC §9): its inverse, its Jacobian | `virtual-goal`, `virtual-goal-nolimits`, `model-inverse` (the floor: never learns), `newton-ilc`, `broyden-ilc`, `virtual-goal-transfer`, `newton-ilc-transfer`, `ppo-residual` (a policy on top of the `model-inverse` command) |
//! | `model-free` | no model; the measured 2-D apex (the error vector e) | `secant-ilc`, `rls-ilc` |
//! | `black-box` | only the error norm ‖e‖ (a scalar cost) | `spsa`, `fdsa`, `cmaes`, `cem`, `pgpe` |
//! | `rl` | reinforcement learning: a policy trained on a reward over random goals | `ppo`, `ppo-finetune`; external stable-baselines3 / RLlib agents |
//!
//! Every learner's class is part of its registry entry ([`super::registry::LearnerEntry`]),
//! so none is without one. Every learner,
//! whatever its class, knows the actuator rows h_M (SPEC §10), so that is not what tells
//! the classes apart. The serde and [`Display`](std::fmt::Display) names are kebab-case
//! (`model-based`, `model-free`, `black-box`, `rl`), as in SPEC §10; external episodes
//! carry them in their `learner_class` field.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// What a learner knows about the throw (SPEC §10). Ordered as the leaderboard lists the
/// classes: model-based, model-free, black-box, rl.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum LearnerClass {
    /// Uses the nominal throwing model (SPEC §9).
    ModelBased,
    /// No model; learns from the measured 2-D apex.
    ModelFree,
    /// Sees only the error norm ‖e‖.
    BlackBox,
    /// Reinforcement learning (a policy trained on a reward).
    Rl,
}

impl LearnerClass {
    /// Every class, in the leaderboard's order.
    pub const ALL: [LearnerClass; 4] = [
        LearnerClass::ModelBased,
        LearnerClass::ModelFree,
        LearnerClass::BlackBox,
        LearnerClass::Rl,
    ];

    /// The kebab-case name (`model-based`, `model-free`, `black-box`, `rl`), as serde
    /// writes it.
    pub fn name(self) -> &'static str {
        match self {
            LearnerClass::ModelBased => "model-based",
            LearnerClass::ModelFree => "model-free",
            LearnerClass::BlackBox => "black-box",
            LearnerClass::Rl => "rl",
        }
    }
}

impl fmt::Display for LearnerClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error of parsing a [`LearnerClass`] from a name it does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LearnerClassError {
    /// Not one of the class names.
    #[error("unknown learner class `{0}`: use one of model-based, model-free, black-box, rl")]
    Unknown(String),
}

impl FromStr for LearnerClass {
    type Err = LearnerClassError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        LearnerClass::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| LearnerClassError::Unknown(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::{LEARNER_NAMES, TORCH_LEARNER_NAMES, class_of};

    #[test]
    fn every_registry_learner_has_a_class() {
        let unclassed: Vec<&str> = LEARNER_NAMES
            .iter()
            .chain(TORCH_LEARNER_NAMES.iter())
            .copied()
            .filter(|n| class_of(n).is_none())
            .collect();
        assert!(
            unclassed.is_empty(),
            "these learners have no class: {unclassed:?}"
        );
        assert_eq!(class_of("model-inverse"), Some(LearnerClass::ModelBased));
        assert_eq!(class_of("secant-ilc"), Some(LearnerClass::ModelFree));
        assert_eq!(class_of("rls-ilc"), Some(LearnerClass::ModelFree));
        assert_eq!(class_of("cmaes"), Some(LearnerClass::BlackBox));
        assert_eq!(class_of("ppo-residual"), Some(LearnerClass::ModelBased));
        assert_eq!(class_of("ppo-finetune"), Some(LearnerClass::Rl));
        assert_eq!(class_of("sb3-ppo"), None);
        assert_eq!(class_of(""), None);
    }

    #[test]
    fn names_are_kebab_case_in_serde_display_and_from_str() {
        let names: Vec<String> = LearnerClass::ALL.iter().map(|c| c.to_string()).collect();
        assert_eq!(names, ["model-based", "model-free", "black-box", "rl"]);
        for c in LearnerClass::ALL {
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{c}\""));
            assert_eq!(serde_json::from_str::<LearnerClass>(&json).unwrap(), c);
            assert_eq!(c.name().parse::<LearnerClass>(), Ok(c));
        }
        assert!(serde_json::from_str::<LearnerClass>("\"model_based\"").is_err());
        let e = "RL".parse::<LearnerClass>().unwrap_err();
        assert!(e.to_string().contains("model-based, model-free"), "{e}");
        // The leaderboard's order is the declaration order.
        let mut sorted = LearnerClass::ALL;
        sorted.sort();
        assert_eq!(sorted, LearnerClass::ALL);
    }
}
