//! PPO training ([`train`], see [`super`]): the policy trained on random goals in G with
//! the vector env, one rollout and one update at a time, and the policies trained once per
//! process for the registry's learners ([`default_policy`], [`residual_policy`]).

use std::sync::{Arc, Mutex};

use tch::nn::{self, OptimizerConfig};
use throwlab_env::{ActionBox, EnvConfig, GoalSchedule, VecThrowEnv};

use super::config::PpoConfig;
use super::error::PpoError;
use super::net::PolicyNet;
use super::rollout::Rollouts;
use super::update::update;

/// A policy trained by [`train`], shared by the learners built from it. Only [`train`]
/// makes one, so its configuration is valid.
#[derive(Debug)]
pub struct TrainedPolicy {
    pub(super) net: PolicyNet,
    pub(super) config: PpoConfig,
    pub(super) action_box: ActionBox,
    /// Throws spent in training.
    pub training_throws: u64,
    /// Mean reward (unscaled) of each update's rollout.
    pub mean_rewards: Vec<f64>,
}

impl TrainedPolicy {
    /// The (valid) configuration it was trained with.
    pub fn config(&self) -> &PpoConfig {
        &self.config
    }
}

/// Trains the policy on random goals in G with the vector env. Deterministic for a
/// config (libtorch on one CPU thread), provided nothing else in the process draws from
/// libtorch's global RNG meanwhile.
///
/// # Errors
/// [`PpoError::Config`] when [`PpoConfig::validate`] refuses `config` (checked before
/// anything runs); [`PpoError::Env`] or [`PpoError::Torch`] when the environment or
/// libtorch fails.
pub fn train(config: PpoConfig) -> Result<TrainedPolicy, PpoError> {
    config.validate()?;
    tch::set_num_threads(1);
    tch::manual_seed(config.seed as i64);
    let net = PolicyNet::new(config.hidden, config.log_std_init);
    let mut opt = nn::Adam::default().build(&net.vs, config.learning_rate)?;
    let mut env_config = EnvConfig::preset(config.preset);
    // The action box and the observation are the env defaults, as the runner's env at
    // inference and SB3's `ThrowVecEnv`.
    env_config.reward = config.reward;
    env_config.goals = GoalSchedule::random_standard();
    env_config.max_throws = config.episode_throws;
    let action_box = env_config.action_box;
    let env_error = |e| PpoError::Env {
        purpose: "training",
        source: e,
    };
    let venv =
        VecThrowEnv::new(env_config, config.num_envs, true).map_err(|e| env_error(e.into()))?;
    let mut rollouts = Rollouts::new(venv, &config, action_box, config.seed);
    let mut mean_rewards = Vec::with_capacity(config.updates);
    let mut throws = 0u64;
    for u in 0..config.updates {
        let rollout = rollouts.collect(&net, &config).map_err(env_error)?;
        throws += rollout.throws;
        if config.linear_lr_decay {
            let progress_remaining = 1.0 - u as f64 / config.updates.max(1) as f64;
            opt.set_lr(config.learning_rate * progress_remaining);
        }
        update(
            &net,
            &mut opt,
            &rollout.batch,
            &config,
            config.seed.wrapping_add(u as u64),
        );
        mean_rewards.push(rollout.mean_reward);
    }
    Ok(TrainedPolicy {
        net,
        config,
        action_box,
        training_throws: throws,
        mean_rewards,
    })
}

/// A trained policy shared between learners (libtorch tensors are `Send` but not `Sync`,
/// hence the mutex; each learner copies the weights once per episode).
pub type SharedPolicy = Arc<Mutex<TrainedPolicy>>;

/// The policy trained once per process from `recipe`, kept in `slot`: trained on the first
/// call that needs it; a training that fails is returned as its error and not kept (the
/// next call trains again).
fn trained_once(
    slot: &'static Mutex<Option<SharedPolicy>>,
    recipe: fn() -> PpoConfig,
) -> Result<SharedPolicy, PpoError> {
    let mut slot = slot.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(policy) = slot.as_ref() {
        return Ok(policy.clone());
    }
    let policy = Arc::new(Mutex::new(train(recipe())?));
    *slot = Some(policy.clone());
    Ok(policy)
}

/// The policy trained once per process with [`PpoConfig::default`] (200,192 training
/// throws), shared by every `ppo` / `ppo-finetune` learner the registry builds.
///
/// # Errors
/// What [`train`] returns (the recipe is valid: a test trains it; libtorch or the
/// environment may still fail); nothing is kept then.
pub fn default_policy() -> Result<SharedPolicy, PpoError> {
    static POLICY: Mutex<Option<SharedPolicy>> = Mutex::new(None);
    trained_once(&POLICY, PpoConfig::default)
}

/// The residual policy trained once per process with [`PpoConfig::residual`] (the same
/// 200,192 training throws as [`default_policy`]), shared by every `ppo-residual` learner.
///
/// # Errors
/// As [`default_policy`].
pub fn residual_policy() -> Result<SharedPolicy, PpoError> {
    static POLICY: Mutex<Option<SharedPolicy>> = Mutex::new(None);
    trained_once(&POLICY, PpoConfig::residual)
}

#[cfg(test)]
mod tests {
    use super::super::TORCH_RNG;
    use super::super::error::PpoConfigError;
    use super::*;

    #[test]
    fn short_training_improves_the_reward_and_is_deterministic() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let c = PpoConfig {
            num_envs: 16,
            horizon: 8,
            updates: 12,
            minibatch: 64,
            ..PpoConfig::default()
        };
        let a = train(c.clone()).unwrap();
        let b = train(c).unwrap();
        assert_eq!(a.mean_rewards, b.mean_rewards);
        assert_eq!(a.training_throws, b.training_throws);
        assert!(a.mean_rewards.iter().all(|r| r.is_finite()));
        let first = a.mean_rewards[..3].iter().sum::<f64>();
        let last = a.mean_rewards[a.mean_rewards.len() - 3..]
            .iter()
            .sum::<f64>();
        assert!(last > first, "reward did not improve: {:?}", a.mean_rewards);
    }

    /// Both recipes train (what `default_policy` and `residual_policy` rely on), here for
    /// one short update each.
    #[test]
    fn the_recipes_train() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        for recipe in [PpoConfig::default(), PpoConfig::residual()] {
            let short = PpoConfig {
                updates: 1,
                horizon: 2,
                ..recipe.clone()
            };
            let p = train(short).unwrap();
            assert_eq!(p.training_throws, 16);
            assert_eq!(p.config().residual_bound, recipe.residual_bound);
        }
    }

    #[test]
    fn train_refuses_an_invalid_config_before_it_runs() {
        let bad = PpoConfig {
            num_envs: throwlab_env::vector::MAX_NUM_ENVS + 1,
            ..PpoConfig::default()
        };
        match train(bad) {
            Err(PpoError::Config(PpoConfigError::OutOfRange { field, .. })) => {
                assert_eq!(field, "num_envs")
            }
            other => panic!("{other:?}"),
        }
        let nan = PpoConfig {
            learning_rate: f64::NAN,
            ..PpoConfig::default()
        };
        let e = train(nan).unwrap_err();
        assert!(e.to_string().contains("learning_rate"), "{e}");
    }
}
