//! The settings of PPO training ([`PpoConfig`]), their defaults (the SB3 recipe of
//! `bindings/hyperparams/ppo.yml`, see [`super`]) and their ranges, checked by
//! [`PpoConfig::validate`] before anything is trained or evaluated.

use throwlab_env::goals::MAX_THROWS;
use throwlab_env::vector::MAX_NUM_ENVS;
use throwlab_env::{NoisePreset, RewardMode};

use super::error::PpoConfigError;
use crate::learners::ppo_residual::RESIDUAL_BOUND;

/// Most epochs per update \[ours\].
pub const MAX_EPOCHS: usize = 1000;
/// Most steps per environment per rollout \[ours\].
pub const MAX_HORIZON: usize = 65_536;
/// Most steps of one rollout, `num_envs × horizon` \[ours\]: its observations, actions and
/// values are held at once (about 100 bytes a step, 100 MB at this bound).
pub const MAX_ROLLOUT_STEPS: usize = 1 << 20;
/// Largest minibatch \[ours\] (a minibatch larger than the rollout is the whole rollout).
pub const MAX_MINIBATCH: usize = MAX_ROLLOUT_STEPS;
/// Most updates of one training \[ours\].
pub const MAX_UPDATES: usize = 100_000_000;
/// Widest hidden layer \[ours\].
pub const MAX_HIDDEN: i64 = 4096;
/// Bounds of the initial log σ \[ours\]: σ₀ from 4.5e-5 to 7.4 half-boxes.
pub const LOG_STD_INIT_RANGE: (f64, f64) = (-10.0, 2.0);
/// Largest value-loss coefficient, entropy coefficient and gradient-norm clip \[ours\].
pub const MAX_LOSS_COEF: f64 = 100.0;
/// Largest reward scale \[ours\].
pub const MAX_REWARD_SCALE: f64 = 1e6;

/// Settings of PPO training. Every field has a range ([`PpoConfig::validate`] checks them
/// all; a float that is not finite is outside every range).
#[derive(Debug, Clone, PartialEq)]
pub struct PpoConfig {
    /// Clipped-ratio ε, in (0, 1]. Default 0.2 \[Schulman\].
    pub clip: f64,
    /// GAE λ, in [0, 1]. Default 1 (irrelevant at γ = 0; \[Schulman\]: 0.95).
    pub gae_lambda: f64,
    /// Discount γ, in [0, 1]. Default 0 (one throw per episode, SPEC §10).
    pub gamma: f64,
    /// Adam learning rate (the initial one with `linear_lr_decay`), in (0, 1]. Default
    /// 2.37e-3 (`ppo.yml`'s `lin_0.00237`; the hand recipe: 1e-3, constant).
    pub learning_rate: f64,
    /// Decay the learning rate linearly to 0 over the updates (update u of U uses
    /// lr · (1 − u/U), the zoo's `lin_<lr>` schedule). Default true (`ppo.yml`).
    pub linear_lr_decay: bool,
    /// Epochs per update, in 1..=[`MAX_EPOCHS`]. Default 10 (the SB3 recipe).
    pub epochs: usize,
    /// Minibatch size, in 1..=[`MAX_MINIBATCH`]. Default 256.
    pub minibatch: usize,
    /// Value-loss coefficient, in [0, [`MAX_LOSS_COEF`]]. Default 0.5.
    pub value_coef: f64,
    /// Entropy bonus coefficient, in [0, [`MAX_LOSS_COEF`]]. Default 0 \[ours\].
    pub entropy_coef: f64,
    /// Gradient norm clip, in (0, [`MAX_LOSS_COEF`]]. Default 0.5.
    pub max_grad_norm: f64,
    /// Parallel environments, in 1..=[`MAX_NUM_ENVS`] (the vector env's bound). Default 16
    /// (the SB3 recipe).
    pub num_envs: usize,
    /// Steps per environment per rollout, resets included, in 1..=[`MAX_HORIZON`], and
    /// `num_envs × horizon` ≤ [`MAX_ROLLOUT_STEPS`]. Default 64 (32 throws: the SB3
    /// recipe's 32-step rollouts, whose autoreset takes no step).
    pub horizon: usize,
    /// Number of updates, in 0..=[`MAX_UPDATES`] (0: the untrained policy). Default 391
    /// (200,192 training throws).
    pub updates: usize,
    /// Throws per training episode, in 1..=[`MAX_THROWS`] (the env's `max_throws`).
    /// Default 1 (the SB3 recipe).
    pub episode_throws: u32,
    /// Hidden layer width, in 1..=[`MAX_HIDDEN`]. Default 64.
    pub hidden: i64,
    /// Reward form of the training environment. Default [`RewardMode::Epsilon`], the
    /// env's default (issue 13: the same footing as SB3's PPO).
    pub reward: RewardMode,
    /// Scale applied to that reward, in (0, [`MAX_REWARD_SCALE`]]. Default 1.
    pub reward_scale: f64,
    /// Initial log σ of the Gaussian policy (normalised action units), in
    /// [`LOG_STD_INIT_RANGE`] = [−10, 2]. Default −2.4 (`ppo.yml`'s `log_std_init`,
    /// σ₀ ≈ 0.09 of the half-box; the hand recipe of issue 13: −1; SB3's own default 0
    /// explores the whole box).
    pub log_std_init: f64,
    /// Noise preset of the training environment. Default `paper`.
    pub preset: NoisePreset,
    /// Seed of training (environments and libtorch), any value. Default 0.
    pub seed: u64,
    /// Residual policy learning (issue 14, `ppo-residual`): `None` (default) is plain
    /// PPO, whose action is the env's normalised action. `Some(b)`, b in (0, 1]: the
    /// command is the `model-inverse` command of the goal (eq. 19 on the nominal model,
    /// [`ResidualBase`](crate::learners::ppo_residual::ResidualBase)) plus b times the policy's action clipped to
    /// [−1, 1]³, in the normalised units of the action box, projected onto F (inside h_M).
    /// Default `None`.
    pub residual_bound: Option<f64>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            clip: 0.2,
            gae_lambda: 1.0,
            gamma: 0.0,
            learning_rate: 2.37e-3,
            linear_lr_decay: true,
            epochs: 10,
            minibatch: 256,
            value_coef: 0.5,
            entropy_coef: 0.0,
            max_grad_norm: 0.5,
            num_envs: 16,
            horizon: 64,
            updates: 391,
            episode_throws: 1,
            hidden: 64,
            reward: RewardMode::Epsilon,
            reward_scale: 1.0,
            log_std_init: -2.4,
            preset: NoisePreset::Paper,
            seed: 0,
            residual_bound: None,
        }
    }
}

/// Whether `x` lies in the float range `lo..hi` with open (`false`) or closed ends; an
/// error naming `field` and the range otherwise.
fn float_in(
    field: &'static str,
    x: f64,
    (lo, lo_closed): (f64, bool),
    (hi, hi_closed): (f64, bool),
) -> Result<(), PpoConfigError> {
    let above = if lo_closed { x >= lo } else { x > lo };
    let below = if hi_closed { x <= hi } else { x < hi };
    if x.is_finite() && above && below {
        return Ok(());
    }
    Err(PpoConfigError::OutOfRange {
        field,
        value: format!("{x:?}"),
        range: format!(
            "{}{lo:?}, {hi:?}{}",
            if lo_closed { '[' } else { '(' },
            if hi_closed { ']' } else { ')' }
        ),
    })
}

/// Whether the integer `n` lies in `lo..=hi`; an error naming `field` and the range
/// otherwise.
fn int_in<T: PartialOrd + std::fmt::Display>(
    field: &'static str,
    n: T,
    lo: T,
    hi: T,
) -> Result<(), PpoConfigError> {
    if n >= lo && n <= hi {
        return Ok(());
    }
    Err(PpoConfigError::OutOfRange {
        field,
        value: n.to_string(),
        range: format!("{lo}..={hi}"),
    })
}

impl PpoConfig {
    /// The recipe of `ppo-residual`: [`PpoConfig::default`] with the correction bound
    /// [`RESIDUAL_BOUND`] and the hand recipe's constant learning rate 1e-3 and log σ₀ = −1,
    /// on which it was measured for issue 14. `ppo.yml`'s tuned values, tuned for plain PPO,
    /// were tried and kept out: seeds 0–2, 512 evaluation goals, 200,192 throws, median
    /// 3.5 / 3.1 / 7.2 mm, p90 20–23 mm, against 3.5 / 3.0 / 2.9 mm, p90 12–13 mm with these.
    pub fn residual() -> Self {
        PpoConfig {
            residual_bound: Some(RESIDUAL_BOUND),
            learning_rate: 1e-3,
            linear_lr_decay: false,
            log_std_init: -1.0,
            ..PpoConfig::default()
        }
    }

    /// Training throws per update: each environment throws `episode_throws` times and then
    /// spends one step on its `NEXT_STEP` reset, so a rollout of `horizon` steps holds
    /// `horizon · E / (E + 1)` throws per environment when `E + 1` divides `horizon`
    /// (rounded down otherwise; at least 1).
    pub fn throws_per_update(&self) -> u64 {
        let e = u64::from(self.episode_throws.max(1));
        ((self.num_envs as u64) * (self.horizon as u64) * e / (e + 1)).max(1)
    }

    /// Checks every field against the range its doc gives; the error names the first
    /// field outside it (in declaration order). [`train`](super::train) calls it first.
    pub fn validate(&self) -> Result<(), PpoConfigError> {
        let (open, closed) = (false, true);
        float_in("clip", self.clip, (0.0, open), (1.0, closed))?;
        float_in("gae_lambda", self.gae_lambda, (0.0, closed), (1.0, closed))?;
        float_in("gamma", self.gamma, (0.0, closed), (1.0, closed))?;
        float_in(
            "learning_rate",
            self.learning_rate,
            (0.0, open),
            (1.0, closed),
        )?;
        int_in("epochs", self.epochs, 1, MAX_EPOCHS)?;
        int_in("minibatch", self.minibatch, 1, MAX_MINIBATCH)?;
        let coef = (MAX_LOSS_COEF, closed);
        float_in("value_coef", self.value_coef, (0.0, closed), coef)?;
        float_in("entropy_coef", self.entropy_coef, (0.0, closed), coef)?;
        float_in("max_grad_norm", self.max_grad_norm, (0.0, open), coef)?;
        int_in("num_envs", self.num_envs, 1, MAX_NUM_ENVS)?;
        int_in("horizon", self.horizon, 1, MAX_HORIZON)?;
        if self.num_envs * self.horizon > MAX_ROLLOUT_STEPS {
            return Err(PpoConfigError::RolloutTooLarge {
                num_envs: self.num_envs,
                horizon: self.horizon,
                max: MAX_ROLLOUT_STEPS,
            });
        }
        int_in("updates", self.updates, 0, MAX_UPDATES)?;
        int_in("episode_throws", self.episode_throws, 1, MAX_THROWS)?;
        int_in("hidden", self.hidden, 1, MAX_HIDDEN)?;
        float_in(
            "reward_scale",
            self.reward_scale,
            (0.0, open),
            (MAX_REWARD_SCALE, closed),
        )?;
        let (lo, hi) = LOG_STD_INIT_RANGE;
        float_in(
            "log_std_init",
            self.log_std_init,
            (lo, closed),
            (hi, closed),
        )?;
        if let Some(b) = self.residual_bound {
            float_in("residual_bound", b, (0.0, open), (1.0, closed))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recipes_are_valid() {
        assert_eq!(PpoConfig::default().validate(), Ok(()));
        assert_eq!(PpoConfig::residual().validate(), Ok(()));
        let widest = PpoConfig {
            num_envs: MAX_NUM_ENVS,
            horizon: MAX_ROLLOUT_STEPS / MAX_NUM_ENVS,
            episode_throws: MAX_THROWS,
            updates: 0,
            ..PpoConfig::default()
        };
        assert_eq!(widest.validate(), Ok(()));
    }

    /// Each field outside its range, in turn: the error names that field, its value and
    /// range; the values just inside pass.
    #[test]
    fn every_bad_field_is_named() {
        type Edit = fn(&mut PpoConfig);
        let bad: [(&str, &str, Edit); 31] = [
            ("clip", "(0.0, 1.0]", |c| c.clip = 0.0),
            ("clip", "(0.0, 1.0]", |c| c.clip = 1.5),
            ("clip", "(0.0, 1.0]", |c| c.clip = f64::NAN),
            ("gae_lambda", "[0.0, 1.0]", |c| c.gae_lambda = -0.1),
            ("gae_lambda", "[0.0, 1.0]", |c| c.gae_lambda = f64::INFINITY),
            ("gamma", "[0.0, 1.0]", |c| c.gamma = 1.01),
            ("gamma", "[0.0, 1.0]", |c| c.gamma = f64::NAN),
            ("learning_rate", "(0.0, 1.0]", |c| c.learning_rate = 0.0),
            ("learning_rate", "(0.0, 1.0]", |c| {
                c.learning_rate = f64::NAN
            }),
            ("epochs", "1..=1000", |c| c.epochs = 0),
            ("epochs", "1..=1000", |c| c.epochs = 1001),
            ("minibatch", "1..=1048576", |c| c.minibatch = 0),
            ("value_coef", "[0.0, 100.0]", |c| c.value_coef = -1.0),
            ("value_coef", "[0.0, 100.0]", |c| c.value_coef = f64::NAN),
            ("entropy_coef", "[0.0, 100.0]", |c| c.entropy_coef = 101.0),
            ("entropy_coef", "[0.0, 100.0]", |c| {
                c.entropy_coef = f64::NEG_INFINITY
            }),
            ("max_grad_norm", "(0.0, 100.0]", |c| c.max_grad_norm = 0.0),
            ("max_grad_norm", "(0.0, 100.0]", |c| {
                c.max_grad_norm = f64::NAN
            }),
            ("num_envs", "1..=4096", |c| c.num_envs = 0),
            ("num_envs", "1..=4096", |c| c.num_envs = MAX_NUM_ENVS + 1),
            ("horizon", "1..=65536", |c| c.horizon = 0),
            ("horizon", "1..=65536", |c| c.horizon = MAX_HORIZON + 1),
            ("updates", "0..=100000000", |c| c.updates = MAX_UPDATES + 1),
            ("episode_throws", "1..=1000000", |c| c.episode_throws = 0),
            ("hidden", "1..=4096", |c| c.hidden = 0),
            ("hidden", "1..=4096", |c| c.hidden = -3),
            ("reward_scale", "(0.0, 1000000.0]", |c| c.reward_scale = 0.0),
            ("reward_scale", "(0.0, 1000000.0]", |c| {
                c.reward_scale = f64::NAN
            }),
            ("log_std_init", "[-10.0, 2.0]", |c| c.log_std_init = 2.5),
            ("log_std_init", "[-10.0, 2.0]", |c| {
                c.log_std_init = f64::NAN
            }),
            ("residual_bound", "(0.0, 1.0]", |c| {
                c.residual_bound = Some(0.0)
            }),
        ];
        for (field, range, edit) in bad {
            let mut c = PpoConfig::default();
            edit(&mut c);
            match c.validate() {
                Err(PpoConfigError::OutOfRange {
                    field: f,
                    range: r,
                    value,
                }) => {
                    assert_eq!((f, r.as_str()), (field, range), "{c:?}");
                    let message = c.validate().unwrap_err().to_string();
                    assert!(
                        message.contains(field) && message.contains(&value),
                        "{message}"
                    );
                }
                other => panic!("{field}: {other:?}"),
            }
        }
        let edge = PpoConfig {
            clip: 1.0,
            gae_lambda: 0.0,
            gamma: 1.0,
            learning_rate: 1.0,
            epochs: MAX_EPOCHS,
            minibatch: 1,
            value_coef: MAX_LOSS_COEF,
            entropy_coef: 0.0,
            max_grad_norm: MAX_LOSS_COEF,
            num_envs: 1,
            horizon: MAX_HORIZON,
            updates: MAX_UPDATES,
            episode_throws: 1,
            hidden: MAX_HIDDEN,
            reward_scale: MAX_REWARD_SCALE,
            log_std_init: LOG_STD_INIT_RANGE.0,
            residual_bound: Some(1.0),
            ..PpoConfig::default()
        };
        assert_eq!(edge.validate(), Ok(()));
    }

    #[test]
    fn a_rollout_too_large_is_refused() {
        let c = PpoConfig {
            num_envs: MAX_NUM_ENVS,
            horizon: MAX_HORIZON,
            ..PpoConfig::default()
        };
        let e = c.validate().unwrap_err();
        assert_eq!(
            e,
            PpoConfigError::RolloutTooLarge {
                num_envs: MAX_NUM_ENVS,
                horizon: MAX_HORIZON,
                max: MAX_ROLLOUT_STEPS
            }
        );
        assert!(e.to_string().contains("num_envs × horizon"), "{e}");
    }

    #[test]
    fn throws_per_update_counts_the_reset_steps_out() {
        let c = PpoConfig::default();
        // 16 envs × 64 steps, every second one a reset: SB3's 16 × 32 throws
        assert_eq!(c.throws_per_update(), 512);
        assert_eq!(c.updates as u64 * c.throws_per_update(), 200_192);
        let long = PpoConfig {
            episode_throws: 16,
            horizon: 17,
            num_envs: 2,
            ..c
        };
        assert_eq!(long.throws_per_update(), 32);
    }

    #[test]
    fn ppo_defaults_are_the_sb3_recipe_of_ppo_yml() {
        // Issue 13, part 3: our PPO's defaults are SB3's recipe; a re-tuned ppo.yml must
        // move them too (or this fails).
        let yml = include_str!("../../../../bindings/hyperparams/ppo.yml");
        let value = |key: &str| -> String {
            yml.lines()
                .map(str::trim)
                .find_map(|l| l.strip_prefix(&format!("{key}:")))
                .unwrap_or_else(|| panic!("ppo.yml has no `{key}`"))
                .trim()
                .to_string()
        };
        let number = |key: &str| -> f64 { value(key).parse().unwrap() };
        let c = PpoConfig::default();
        let lr = value("learning_rate");
        assert_eq!(lr.strip_prefix("lin_").is_some(), c.linear_lr_decay, "{lr}");
        let lr: f64 = lr.trim_start_matches("lin_").parse().unwrap();
        assert_eq!(lr, c.learning_rate);
        assert_eq!(number("gamma"), c.gamma);
        assert_eq!(number("gae_lambda"), c.gae_lambda);
        assert_eq!(number("clip_range"), c.clip);
        assert_eq!(number("n_epochs") as usize, c.epochs);
        assert_eq!(number("batch_size") as usize, c.minibatch);
        assert_eq!(number("n_envs") as usize, c.num_envs);
        // SB3 counts throws per env and update; our horizon counts the reset steps too.
        assert_eq!(number("n_steps") as usize * 2, c.horizon);
        assert_eq!(number("max_throws") as u32, c.episode_throws);
        // The budget in whole rollouts, as SB3 rounds it up: at least n_timesteps, less
        // than one rollout more.
        let (ours, budget) = (
            c.updates as u64 * c.throws_per_update(),
            number("n_timesteps") as u64,
        );
        assert!(
            ours >= budget && ours < budget + c.throws_per_update(),
            "{ours} vs {budget}"
        );
        let kwargs = value("policy_kwargs");
        assert!(
            kwargs.contains(&format!("log_std_init={}", c.log_std_init)),
            "{kwargs}"
        );
        assert!(
            kwargs.contains(&format!("net_arch=[{h}, {h}]", h = c.hidden)),
            "{kwargs}"
        );
    }
}
