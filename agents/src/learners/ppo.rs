//! `ppo`: a goal-conditioned Gaussian MLP policy trained with proximal policy optimisation
//! over random goals in G, on the vector env (cargo feature `torch`, libtorch via tch).
//!
//! Reference: Schulman et al., *Proximal Policy Optimization Algorithms* (2017), with
//! generalised advantage estimation (Schulman et al. 2016). Defaults: the recipe of
//! stable-baselines3's PPO in `bindings/hyperparams/ppo.yml` (issue 13, part 3: the same
//! footing), tuned there with Optuna on tuning seeds: a learning rate decayed linearly
//! from 2.37e-3 to 0 and initial log σ = −2.4; the hand recipe it replaced (constant lr
//! 1e-3, log σ₀ = −1, trial 0 of `ppo.yml.trials.csv`) ended 2.6–3.9 mm on the evaluation
//! goals against 1.6–1.9 mm (seeds 0–2, `ppo_compare`, CHANGELOG). On the same
//! environment defaults (the `rl` action box, scaled observations, the ε reward of
//! `throwlab_env::spaces`): one throw per episode and γ = 0 (a throw is a contextual
//! bandit, SPEC §10; GAE λ is then irrelevant), clipped ratio ε = 0.2, Adam, 10 epochs of
//! minibatches of 256, value-loss coefficient 0.5, no entropy bonus, gradient norm clipped
//! at 0.5, 16 environments and 512 throws per update (64 steps each: every second step is
//! a `NEXT_STEP` reset), 391 updates (200,192 training throws, SB3's count at 200k).
//! Where ours differs from SB3's: advantages are normalised per update (SB3: per
//! minibatch), Adam ε = 1e-8 (SB3: 1e-5).
//!
//! Policy: observation (8, layout of `throwlab_env::env`) → 64 → 64 (tanh) → mean of the
//! normalised action (unbounded; the env's action is clipped to [−1, 1]³), with a
//! state-independent learnable log σ; separate value MLP of the same shape; orthogonal
//! initialisation as SB3's (hidden gain √2, policy output 0.01, value output 1). Sampled
//! actions are clipped to [−1, 1] for the env; the stored log-probability is that of the unclipped sample, computed once at rollout time
//! (the "old" log-probabilities of the ratio). The reward is the training env's (by
//! default in units of ε, clipped at 20).
//!
//! Truncation is handled as in Gymnasium's `NEXT_STEP` autoreset (see `rollout`).
//!
//! `ppo-residual` (issue 14, residual policy learning: Johannink et al., *Residual
//! Reinforcement Learning for Robot Control*, ICRA 2019; Silver et al., *Residual Policy
//! Learning*, 2018) is the same training with [`PpoConfig::residual`]: the policy's action,
//! clipped to [−1, 1]³ and scaled by
//! [`RESIDUAL_BOUND`](super::ppo_residual::RESIDUAL_BOUND) half-widths of the box, is added
//! to the `model-inverse` command of the goal
//! ([`ResidualBase`](super::ppo_residual::ResidualBase): eq. 19 on the nominal
//! model, projected onto F) and the sum is projected onto F, so every command is inside
//! h_M; a fresh policy (output gain 0.01) throws the model's command.
//!
//! As a [`Learner`](crate::learner::Learner) it runs the trained policy's mean action (zero-shot; a policy trained
//! on one-throw episodes is shown each throw as a first throw at its goal), or, with
//! `fine_tune`, keeps sampling and makes a PPO update on its own throws every 8 throws of
//! the episode (online fine-tuning). It reports its training throws.
//!
//! The modules, one concept each: [`config`] (the settings, their defaults and ranges),
//! [`error`], `net` (the networks), `action` (what the policy sees, how its action
//! becomes a command), `rollout` (sampling and GAE), `update` (the clipped objective and
//! its minibatch steps), `train`, `learner` (the [`Learner`](crate::learner::Learner)) and
//! `evaluation`.

mod action;
pub mod config;
pub mod error;
mod evaluation;
mod learner;
mod net;
mod rollout;
mod train;
mod update;

pub use config::PpoConfig;
pub use error::{PpoConfigError, PpoError};
pub use evaluation::PolicyEvaluation;
pub use learner::PpoLearner;
pub use net::{PolicyNet, gaussian_log_prob};
pub use rollout::gae;
pub use train::{SharedPolicy, TrainedPolicy, default_policy, residual_policy, train};
pub use update::clipped_surrogate_loss;

#[cfg(test)]
/// libtorch's RNG is global: tests that train must not run at the same time.
static TORCH_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());
