//! The policy's interface with the env ([`super`]): what observation the policy is shown
//! ([`policy_observation`]) and how its raw action becomes an arm command ([`ActionMap`]).

use throwlab_env::{ActionBox, ArmCommand};

use super::config::PpoConfig;
use crate::learners::ppo_residual::ResidualBase;

/// How a policy's raw (unclipped) action becomes a command: plain PPO clips it to the
/// normalised box; `ppo-residual` adds it to the model's command ([`ResidualBase`]).
#[derive(Debug)]
pub(super) struct ActionMap {
    action_box: ActionBox,
    residual: Option<(f64, ResidualBase)>,
}

impl ActionMap {
    pub(super) fn new(config: &PpoConfig, action_box: ActionBox) -> Self {
        ActionMap {
            action_box,
            residual: config.residual_bound.map(|b| (b, ResidualBase::default())),
        }
    }

    pub(super) fn command(&mut self, goal: [f64; 2], raw: &[f64]) -> ArmCommand {
        match &mut self.residual {
            Some((bound, base)) => base.corrected(goal, raw, *bound, &self.action_box),
            None => {
                let mut a = [0.0; 3];
                for (k, ak) in a.iter_mut().enumerate() {
                    let x = raw.get(k).copied().unwrap_or(0.0);
                    *ak = if x.is_finite() {
                        x.clamp(-1.0, 1.0)
                    } else {
                        0.0
                    };
                }
                self.action_box
                    .to_command(a)
                    .unwrap_or(ArmCommand::SPEC_CHECK)
            }
        }
    }
}

/// The observation the policy is shown. A policy trained on one-throw episodes
/// (`episode_throws` = 1) never saw an observation after a throw, so it is shown the
/// observation of a first throw at the same goal: the goal (entries 0–1 of the layout of
/// `throwlab_env::env`), the error, the last action and the episode fraction at their
/// reset values 0 (zero-shot). Otherwise the observation as it is.
pub(super) fn policy_observation(observation: &[f64], config: &PpoConfig) -> Vec<f64> {
    let mut o = observation.to_vec();
    if config.episode_throws == 1 {
        for x in o.iter_mut().skip(2) {
            *x = 0.0;
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_throw_policies_see_every_throw_as_a_first_throw() {
        let obs = [0.5, -0.25, 3.0, -4.0, 0.1, 0.2, 0.3, 0.5];
        let one = PpoConfig::default();
        assert_eq!(
            policy_observation(&obs, &one),
            vec![0.5, -0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        );
        let many = PpoConfig {
            episode_throws: 16,
            ..one
        };
        assert_eq!(policy_observation(&obs, &many), obs.to_vec());
    }
}
