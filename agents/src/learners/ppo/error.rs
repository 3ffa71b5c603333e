//! The errors of the `ppo` learners ([`super`]): a [`PpoConfig`](super::PpoConfig) field
//! outside its documented range ([`PpoConfigError`], from
//! [`PpoConfig::validate`](super::PpoConfig::validate)), and what training and evaluation
//! can meet besides ([`PpoError`]).

use throwlab_env::EnvError;

/// A [`PpoConfig`](super::PpoConfig) field outside its documented range; the message names
/// the field, its value and the range (each field's doc gives its range and why).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PpoConfigError {
    /// A field outside its range (a number that is not finite is outside every range).
    #[error("PpoConfig field `{field}` = {value} is outside its range {range}")]
    OutOfRange {
        /// The field's name, e.g. `learning_rate`.
        field: &'static str,
        /// The rejected value, as text.
        value: String,
        /// The accepted range, e.g. `(0, 1]` or `1..=4096`.
        range: String,
    },
    /// Each field in range, but the rollout's `num_envs × horizon` steps exceed
    /// [`MAX_ROLLOUT_STEPS`](super::config::MAX_ROLLOUT_STEPS) (its buffers are held at once).
    #[error(
        "PpoConfig num_envs × horizon = {num_envs} × {horizon} steps per rollout exceeds \
         {max}; use fewer environments or a shorter horizon"
    )]
    RolloutTooLarge {
        /// `num_envs`.
        num_envs: usize,
        /// `horizon`.
        horizon: usize,
        /// The largest product accepted.
        max: usize,
    },
}

/// Why training ([`train`](super::train)) or an evaluation
/// ([`TrainedPolicy::evaluate_random_goals`](super::TrainedPolicy::evaluate_random_goals))
/// did not run. Nothing was trained or thrown when it is returned.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PpoError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] PpoConfigError),
    /// An evaluation asked for a number of throws outside `1..=max`: it throws once in each
    /// of that many environments of one vector env
    /// ([`MAX_NUM_ENVS`](throwlab_env::vector::MAX_NUM_ENVS)).
    #[error(
        "evaluation throws = {value} is outside its range 1..={max} (one environment per throw)"
    )]
    EvaluationThrows {
        /// The rejected number of throws.
        value: usize,
        /// The largest accepted.
        max: usize,
    },
    /// The environment of training or evaluation refused its configuration (e.g. an
    /// evaluation goal outside the env's goal box) or a step.
    #[error("the {purpose} environment failed: {source}")]
    Env {
        /// `training` or `evaluation`.
        purpose: &'static str,
        /// The environment's error.
        #[source]
        source: EnvError,
    },
    /// libtorch failed (e.g. building the optimiser).
    #[error("libtorch: {0}")]
    Torch(#[from] tch::TchError),
}
