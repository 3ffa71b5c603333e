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
//! initialisation as SB3's (hidden gain √2, policy output 0.01, value output 1). Sampled actions are clipped to [−1, 1] for the env; the
//! stored log-probability is that of the unclipped sample, computed once at rollout time
//! (the "old" log-probabilities of the ratio). The reward is the training env's (by
//! default in units of ε, clipped at 20).
//!
//! Truncation is handled as in Gymnasium's NEXT_STEP autoreset: the transition that ends
//! an episode by truncation bootstraps from the value of its final observation, the
//! advantage recursion stops at every episode end, and the reset step that follows is not
//! a transition (masked out).
//!
//! `ppo-residual` (issue 14, residual policy learning: Johannink et al., *Residual
//! Reinforcement Learning for Robot Control*, ICRA 2019; Silver et al., *Residual Policy
//! Learning*, 2018) is the same training with [`PpoConfig::residual`]: the policy's action,
//! clipped to [−1, 1]³ and scaled by [`RESIDUAL_BOUND`] half-widths of the box, is added
//! to the `model-inverse` command of the goal ([`ResidualBase`]: eq. 19 on the nominal
//! model, projected onto F) and the sum is projected onto F, so every command is inside
//! h_M; a fresh policy (output gain 0.01) throws the model's command.
//!
//! As a [`Learner`] it runs the trained policy's mean action (zero-shot; a policy trained
//! on one-throw episodes is shown each throw as a first throw at its goal), or, with
//! `fine_tune`, keeps sampling and makes a PPO update on its own throws every 8 throws of
//! the episode (online fine-tuning). It reports its training throws.

use std::sync::{Arc, Mutex};

use tch::nn::{self, Module, OptimizerConfig};
use tch::{Device, Kind, Tensor};
use throwlab_env::{
    ACTION_DIM, ActionBox, ArmCommand, EnvConfig, GoalSchedule, NoisePreset, OBS_DIM, REWARD_CLIP,
    RewardMode, VecThrowEnv,
};

use super::ppo_residual::{RESIDUAL_BOUND, ResidualBase};

mod evaluation;
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
pub use evaluation::PolicyEvaluation;

/// Settings of PPO training.
#[derive(Debug, Clone, PartialEq)]
pub struct PpoConfig {
    /// Clipped-ratio ε. Default 0.2 \[Schulman\].
    pub clip: f64,
    /// GAE λ. Default 1 (irrelevant at γ = 0; \[Schulman\]: 0.95).
    pub gae_lambda: f64,
    /// Discount γ. Default 0 (one throw per episode, SPEC §10).
    pub gamma: f64,
    /// Adam learning rate (the initial one with `linear_lr_decay`). Default 2.37e-3
    /// (`ppo.yml`'s `lin_0.00237`; the hand recipe: 1e-3, constant).
    pub learning_rate: f64,
    /// Decay the learning rate linearly to 0 over the updates (update u of U uses
    /// lr · (1 − u/U), the zoo's `lin_<lr>` schedule). Default true (`ppo.yml`).
    pub linear_lr_decay: bool,
    /// Epochs per update. Default 10 (the SB3 recipe).
    pub epochs: usize,
    /// Minibatch size. Default 256.
    pub minibatch: usize,
    /// Value-loss coefficient. Default 0.5.
    pub value_coef: f64,
    /// Entropy bonus coefficient. Default 0 \[ours\].
    pub entropy_coef: f64,
    /// Gradient norm clip. Default 0.5.
    pub max_grad_norm: f64,
    /// Parallel environments. Default 16 (the SB3 recipe).
    pub num_envs: usize,
    /// Steps per environment per rollout, resets included. Default 64 (32 throws: the
    /// SB3 recipe's 32-step rollouts, whose autoreset takes no step).
    pub horizon: usize,
    /// Number of updates. Default 391 (200,192 training throws).
    pub updates: usize,
    /// Throws per training episode. Default 1 (the SB3 recipe).
    pub episode_throws: u32,
    /// Hidden layer width. Default 64.
    pub hidden: i64,
    /// Reward form of the training environment. Default [`RewardMode::Epsilon`], the
    /// env's default (issue 13: the same footing as SB3's PPO).
    pub reward: RewardMode,
    /// Scale applied to that reward. Default 1.
    pub reward_scale: f64,
    /// Initial log σ of the Gaussian policy (normalised action units). Default −2.4
    /// (`ppo.yml`'s `log_std_init`, σ₀ ≈ 0.09 of the half-box; the hand recipe of issue 13:
    /// −1; SB3's own default 0 explores the whole box).
    pub log_std_init: f64,
    /// Noise preset of the training environment. Default `paper`.
    pub preset: NoisePreset,
    /// Seed of training (environments and libtorch). Default 0.
    pub seed: u64,
    /// Residual policy learning (issue 14, `ppo-residual`): `None` (default) is plain
    /// PPO, whose action is the env's normalised action. `Some(b)`, b in (0, 1]: the
    /// command is the `model-inverse` command of the goal (eq. 19 on the nominal model,
    /// [`ResidualBase`]) plus b times the policy's action clipped to [−1, 1]³, in the
    /// normalised units of the action box, projected onto F (inside h_M). Default `None`.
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
}

/// How a policy's raw (unclipped) action becomes a command: plain PPO clips it to the
/// normalised box; `ppo-residual` adds it to the model's command ([`ResidualBase`]).
#[derive(Debug)]
struct ActionMap {
    action_box: ActionBox,
    residual: Option<(f64, ResidualBase)>,
}

impl ActionMap {
    fn new(config: &PpoConfig, action_box: ActionBox) -> Self {
        ActionMap {
            action_box,
            residual: config.residual_bound.map(|b| (b, ResidualBase::default())),
        }
    }

    fn command(&mut self, goal: [f64; 2], raw: &[f64]) -> ArmCommand {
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
                    .unwrap_or(ArmCommand::new(-2400.0, 184.0, -0.1))
            }
        }
    }
}

/// Generalised advantage estimates for one environment's sequence of transitions.
///
/// `next_values[t]` is V of the observation after transition t (its final observation if
/// the episode ended there); `terminated[t]` stops the bootstrap, `ends[t]` (terminated,
/// truncated or end of the rollout) stops the recursion. Returns (advantages, returns).
pub fn gae(
    rewards: &[f64],
    values: &[f64],
    next_values: &[f64],
    terminated: &[bool],
    ends: &[bool],
    gamma: f64,
    lambda: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = rewards.len();
    let mut adv = vec![0.0; n];
    let mut next_adv = 0.0;
    for t in (0..n).rev() {
        let bootstrap = if terminated[t] {
            0.0
        } else {
            gamma * next_values[t]
        };
        let delta = rewards[t] + bootstrap - values[t];
        let carry = if ends[t] {
            0.0
        } else {
            gamma * lambda * next_adv
        };
        adv[t] = delta + carry;
        next_adv = adv[t];
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

/// The clipped surrogate objective (to be minimised, i.e. negated), mean over the batch:
/// −mean(min(r A, clip(r, 1 − ε, 1 + ε) A)) with r = exp(logp − old_logp).
pub fn clipped_surrogate_loss(
    logp: &Tensor,
    old_logp: &Tensor,
    advantages: &Tensor,
    clip: f64,
) -> Tensor {
    let ratio = (logp - old_logp).exp();
    let unclipped = &ratio * advantages;
    let clipped = ratio.clamp(1.0 - clip, 1.0 + clip) * advantages;
    -unclipped.min_other(&clipped).mean(Kind::Float)
}

/// Log-density of a diagonal Gaussian, summed over the action dimensions.
pub fn gaussian_log_prob(actions: &Tensor, mean: &Tensor, log_std: &Tensor) -> Tensor {
    let var = (log_std * 2.0).exp();
    let ln_2pi = (2.0 * std::f64::consts::PI).ln();
    ((actions - mean).square() / &var * -0.5 - log_std - 0.5 * ln_2pi).sum_dim_intlist(
        -1,
        false,
        Kind::Float,
    )
}

/// The policy and value networks.
#[derive(Debug)]
pub struct PolicyNet {
    vs: nn::VarStore,
    actor: nn::Sequential,
    critic: nn::Sequential,
    log_std: Tensor,
}

/// A layer initialised as SB3 does: orthogonal weights of `gain`, zero biases.
fn orthogonal_linear(p: nn::Path, input: i64, output: i64, gain: f64) -> nn::Linear {
    let config = nn::LinearConfig {
        ws_init: nn::Init::Orthogonal { gain },
        bs_init: Some(nn::Init::Const(0.0)),
        bias: true,
    };
    nn::linear(p, input, output, config)
}

/// Two tanh layers of `hidden` units, hidden gains √2, output gain `output_gain`
/// (SB3: 0.01 for the policy mean, 1 for the value).
fn mlp(p: &nn::Path, input: i64, hidden: i64, output: i64, output_gain: f64) -> nn::Sequential {
    let g = std::f64::consts::SQRT_2;
    nn::seq()
        .add(orthogonal_linear(p / "l1", input, hidden, g))
        .add_fn(|x| x.tanh())
        .add(orthogonal_linear(p / "l2", hidden, hidden, g))
        .add_fn(|x| x.tanh())
        .add(orthogonal_linear(p / "l3", hidden, output, output_gain))
}

impl PolicyNet {
    fn new(hidden: i64, log_std_init: f64) -> Self {
        let vs = nn::VarStore::new(Device::Cpu);
        let root = vs.root();
        let actor = mlp(
            &(&root / "actor"),
            OBS_DIM as i64,
            hidden,
            ACTION_DIM as i64,
            0.01,
        );
        let critic = mlp(&(&root / "critic"), OBS_DIM as i64, hidden, 1, 1.0);
        let log_std = root.var(
            "log_std",
            &[ACTION_DIM as i64],
            nn::Init::Const(log_std_init),
        );
        PolicyNet {
            vs,
            actor,
            critic,
            log_std,
        }
    }

    fn copy(&self, hidden: i64) -> Self {
        let mut n = PolicyNet::new(hidden, 0.0);
        // Same variable names in both stores; copying cannot fail.
        let _ = n.vs.copy(&self.vs);
        n
    }

    fn mean(&self, obs: &Tensor) -> Tensor {
        self.actor.forward(obs)
    }

    fn value(&self, obs: &Tensor) -> Tensor {
        self.critic.forward(obs).squeeze_dim(-1)
    }
}

fn obs_tensor(obs: &[f64]) -> Tensor {
    let v: Vec<f32> = obs.iter().map(|&x| x as f32).collect();
    Tensor::from_slice(&v).view([-1, OBS_DIM as i64])
}

fn to_vec(t: &Tensor) -> Vec<f64> {
    let flat = t.to_kind(Kind::Double).flatten(0, -1);
    Vec::<f64>::try_from(&flat).unwrap_or_default()
}

/// A batch of transitions for an update.
struct Batch {
    obs: Vec<f64>,
    actions: Vec<f64>,
    old_logp: Vec<f64>,
    advantages: Vec<f64>,
    returns: Vec<f64>,
}

fn update(net: &PolicyNet, opt: &mut nn::Optimizer, b: &Batch, c: &PpoConfig, rng_seed: u64) {
    let n = b.old_logp.len();
    if n == 0 {
        return;
    }
    let obs = obs_tensor(&b.obs);
    let actions = Tensor::from_slice(&b.actions.iter().map(|&x| x as f32).collect::<Vec<_>>())
        .view([-1, ACTION_DIM as i64]);
    let old_logp = Tensor::from_slice(&b.old_logp.iter().map(|&x| x as f32).collect::<Vec<_>>());
    let adv = Tensor::from_slice(&b.advantages.iter().map(|&x| x as f32).collect::<Vec<_>>());
    let adv = if n > 1 {
        (&adv - adv.mean(Kind::Float)) / (adv.std(true) + 1e-8)
    } else {
        adv
    };
    let ret = Tensor::from_slice(&b.returns.iter().map(|&x| x as f32).collect::<Vec<_>>());
    let mb = c.minibatch.min(n).max(1) as i64;
    tch::manual_seed(rng_seed as i64);
    for _ in 0..c.epochs {
        let perm = Tensor::randperm(n as i64, (Kind::Int64, Device::Cpu));
        let mut start = 0i64;
        while start < n as i64 {
            let len = mb.min(n as i64 - start);
            let idx = perm.narrow(0, start, len);
            let o = obs.index_select(0, &idx);
            let a = actions.index_select(0, &idx);
            let lp_old = old_logp.index_select(0, &idx);
            let ad = adv.index_select(0, &idx);
            let r = ret.index_select(0, &idx);
            let logp = gaussian_log_prob(&a, &net.mean(&o), &net.log_std);
            let policy_loss = clipped_surrogate_loss(&logp, &lp_old, &ad, c.clip);
            let value_loss = (net.value(&o) - r).square().mean(Kind::Float);
            let entropy =
                (&net.log_std + 0.5 * (1.0 + (2.0 * std::f64::consts::PI).ln())).sum(Kind::Float);
            let loss = policy_loss + value_loss * c.value_coef - entropy * c.entropy_coef;
            opt.backward_step_clip_norm(&loss, c.max_grad_norm);
            start += len;
        }
    }
}

/// A policy trained by [`train`], shared by the learners built from it.
#[derive(Debug)]
pub struct TrainedPolicy {
    net: PolicyNet,
    config: PpoConfig,
    action_box: ActionBox,
    /// Throws spent in training.
    pub training_throws: u64,
    /// Mean reward (unscaled) of each update's rollout.
    pub mean_rewards: Vec<f64>,
}

/// Trains the policy on random goals in G with the vector env. Deterministic for a
/// config (libtorch on one CPU thread), provided nothing else in the process draws from
/// libtorch's global RNG meanwhile.
pub fn train(config: PpoConfig) -> TrainedPolicy {
    tch::set_num_threads(1);
    tch::manual_seed(config.seed as i64);
    let net = PolicyNet::new(config.hidden, config.log_std_init);
    let mut opt = nn::Adam::default()
        .build(&net.vs, config.learning_rate)
        .expect("Adam on a CPU var store");
    let mut env_config = EnvConfig::preset(config.preset);
    // The action box and the observation are the env defaults, as the runner's env at
    // inference and SB3's `ThrowVecEnv`.
    env_config.reward = config.reward;
    env_config.goals = GoalSchedule::random_standard();
    env_config.max_throws = config.episode_throws;
    let action_box = env_config.action_box;
    let n = config.num_envs;
    let mut venv = VecThrowEnv::new(env_config, n, true).expect("valid training env");
    venv.reset(Some(config.seed));
    let mut done_prev = vec![false; n];
    let mut mean_rewards = Vec::with_capacity(config.updates);
    let mut throws = 0u64;
    // One map per environment: each keeps the base command of its own current goal.
    let mut maps: Vec<ActionMap> = (0..n)
        .map(|_| ActionMap::new(&config, action_box))
        .collect();
    let mut commands = vec![ArmCommand::new(-2400.0, 184.0, -0.1); n];
    for u in 0..config.updates {
        let h = config.horizon;
        let mut obs_hist = Vec::with_capacity((h + 1) * n * OBS_DIM);
        let mut act_hist = Vec::with_capacity(h * n * ACTION_DIM);
        let mut logp_hist = Vec::with_capacity(h * n);
        let mut rew = vec![0.0; h * n];
        let mut term = vec![false; h * n];
        let mut trunc = vec![false; h * n];
        let mut valid = vec![false; h * n];
        let mut values = Vec::with_capacity((h + 1) * n);
        let mut reward_sum = 0.0;
        let mut reward_count = 0usize;
        for t in 0..=h {
            let obs = venv.observations().to_vec();
            let o = obs_tensor(&obs);
            let (v, mean) = tch::no_grad(|| (net.value(&o), net.mean(&o)));
            values.extend(to_vec(&v));
            obs_hist.extend_from_slice(&obs);
            if t == h {
                break;
            }
            let noise = Tensor::randn([n as i64, ACTION_DIM as i64], (Kind::Float, Device::Cpu));
            let raw = tch::no_grad(|| &mean + noise * net.log_std.exp());
            let logp = tch::no_grad(|| gaussian_log_prob(&raw, &mean, &net.log_std));
            let raw_v = to_vec(&raw);
            for (i, (map, c)) in maps.iter_mut().zip(commands.iter_mut()).enumerate() {
                let goal = venv.env(i).map(|e| e.goal()).unwrap_or([0.2, 0.35]);
                *c = map.command(goal, &raw_v[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
            }
            act_hist.extend_from_slice(&raw_v);
            logp_hist.extend(to_vec(&logp));
            venv.step(&commands)
                .expect("commands in the box (or in F) are valid");
            for (i, done) in done_prev.iter_mut().enumerate() {
                let k = t * n + i;
                valid[k] = !*done;
                rew[k] = venv.rewards()[i] * config.reward_scale;
                term[k] = venv.terminated()[i];
                trunc[k] = venv.truncated()[i];
                if valid[k] {
                    throws += 1;
                    reward_sum += venv.rewards()[i];
                    reward_count += 1;
                }
                *done = term[k] || trunc[k];
            }
        }
        // GAE per environment over its valid transitions.
        let mut batch = Batch {
            obs: Vec::new(),
            actions: Vec::new(),
            old_logp: Vec::new(),
            advantages: Vec::new(),
            returns: Vec::new(),
        };
        for i in 0..n {
            let ks: Vec<usize> = (0..h).filter(|&t| valid[t * n + i]).collect();
            let r: Vec<f64> = ks.iter().map(|&t| rew[t * n + i]).collect();
            let v: Vec<f64> = ks.iter().map(|&t| values[t * n + i]).collect();
            let nv: Vec<f64> = ks.iter().map(|&t| values[(t + 1) * n + i]).collect();
            let te: Vec<bool> = ks.iter().map(|&t| term[t * n + i]).collect();
            let ends: Vec<bool> = ks
                .iter()
                .map(|&t| term[t * n + i] || trunc[t * n + i] || t + 1 == h)
                .collect();
            let (adv, ret) = gae(&r, &v, &nv, &te, &ends, config.gamma, config.gae_lambda);
            for (j, &t) in ks.iter().enumerate() {
                let k = t * n + i;
                batch
                    .obs
                    .extend_from_slice(&obs_hist[k * OBS_DIM..(k + 1) * OBS_DIM]);
                batch
                    .actions
                    .extend_from_slice(&act_hist[k * ACTION_DIM..(k + 1) * ACTION_DIM]);
                batch.old_logp.push(logp_hist[k]);
                batch.advantages.push(adv[j]);
                batch.returns.push(ret[j]);
            }
        }
        if config.linear_lr_decay {
            let progress_remaining = 1.0 - u as f64 / config.updates.max(1) as f64;
            opt.set_lr(config.learning_rate * progress_remaining);
        }
        update(
            &net,
            &mut opt,
            &batch,
            &config,
            config.seed.wrapping_add(u as u64),
        );
        mean_rewards.push(reward_sum / reward_count.max(1) as f64);
    }
    TrainedPolicy {
        net,
        config,
        action_box,
        training_throws: throws,
        mean_rewards,
    }
}

/// A trained policy shared between learners (libtorch tensors are `Send` but not `Sync`,
/// hence the mutex; each learner copies the weights once per episode).
pub type SharedPolicy = Arc<Mutex<TrainedPolicy>>;

/// The policy trained once per process with [`PpoConfig::default`] (200,192 training
/// throws), shared by every `ppo` / `ppo-finetune` learner the registry builds.
pub fn default_policy() -> SharedPolicy {
    static POLICY: std::sync::OnceLock<SharedPolicy> = std::sync::OnceLock::new();
    POLICY
        .get_or_init(|| Arc::new(Mutex::new(train(PpoConfig::default()))))
        .clone()
}

/// The residual policy trained once per process with [`PpoConfig::residual`] (the same
/// 200,192 training throws as [`default_policy`]), shared by every `ppo-residual` learner.
pub fn residual_policy() -> SharedPolicy {
    static POLICY: std::sync::OnceLock<SharedPolicy> = std::sync::OnceLock::new();
    POLICY
        .get_or_init(|| Arc::new(Mutex::new(train(PpoConfig::residual()))))
        .clone()
}

/// The observation the policy is shown. A policy trained on one-throw episodes
/// (`episode_throws` = 1) never saw an observation after a throw, so it is shown the
/// observation of a first throw at the same goal: the goal (entries 0–1 of the layout of
/// `throwlab_env::env`), the error, the last action and the episode fraction at their
/// reset values 0 (zero-shot). Otherwise the observation as it is.
fn policy_observation(observation: &[f64], config: &PpoConfig) -> Vec<f64> {
    let mut o = observation.to_vec();
    if config.episode_throws == 1 {
        for x in o.iter_mut().skip(2) {
            *x = 0.0;
        }
    }
    o
}

/// The trained policy as a learner (see the module doc).
#[derive(Debug)]
pub struct PpoLearner {
    policy: SharedPolicy,
    config: PpoConfig,
    map: ActionMap,
    training_throws: u64,
    net: PolicyNet,
    opt: Option<nn::Optimizer>,
    fine_tune: bool,
    seed: u64,
    pending: Option<Sample>,
    episode: Vec<Sample>,
}

/// One throw of online fine-tuning.
#[derive(Debug, Clone)]
struct Sample {
    observation: Vec<f64>,
    raw_action: Vec<f64>,
    log_prob: f64,
    value: f64,
    /// Scaled reward, known after the throw.
    reward: f64,
}

fn copy_net(policy: &SharedPolicy) -> (PolicyNet, PpoConfig, ActionBox, u64) {
    let p = policy.lock().unwrap_or_else(|e| e.into_inner());
    (
        p.net.copy(p.config.hidden),
        p.config.clone(),
        p.action_box,
        p.training_throws,
    )
}

impl PpoLearner {
    /// A learner running `policy`; with `fine_tune`, it keeps learning online.
    pub fn new(policy: SharedPolicy, fine_tune: bool) -> Self {
        let (net, config, action_box, training_throws) = copy_net(&policy);
        PpoLearner {
            net,
            map: ActionMap::new(&config, action_box),
            config,
            training_throws,
            opt: None,
            fine_tune,
            seed: 0,
            pending: None,
            episode: Vec::new(),
            policy,
        }
    }

    fn finetune_update(&mut self) {
        let c = self.config.clone();
        if self.opt.is_none() {
            self.opt = nn::Adam::default().build(&self.net.vs, 1e-4).ok();
        }
        let Some(opt) = self.opt.as_mut() else { return };
        let n = self.episode.len();
        let r: Vec<f64> = self.episode.iter().map(|e| e.reward).collect();
        let v: Vec<f64> = self.episode.iter().map(|e| e.value).collect();
        let mut nv: Vec<f64> = v.iter().skip(1).copied().collect();
        nv.push(*v.last().unwrap_or(&0.0));
        let te = vec![false; n];
        let mut ends = vec![false; n];
        if let Some(last) = ends.last_mut() {
            *last = true;
        }
        let (adv, ret) = gae(&r, &v, &nv, &te, &ends, c.gamma, c.gae_lambda);
        let batch = Batch {
            obs: self
                .episode
                .iter()
                .flat_map(|e| e.observation.clone())
                .collect(),
            actions: self
                .episode
                .iter()
                .flat_map(|e| e.raw_action.clone())
                .collect(),
            old_logp: self.episode.iter().map(|e| e.log_prob).collect(),
            advantages: adv,
            returns: ret,
        };
        update(&self.net, opt, &batch, &c, self.seed);
        self.episode.clear();
    }
}

impl Learner for PpoLearner {
    fn name(&self) -> &str {
        match (self.config.residual_bound.is_some(), self.fine_tune) {
            (true, _) => super::builtin::PPO_RESIDUAL.name,
            (false, true) => super::builtin::PPO_FINETUNE.name,
            (false, false) => super::builtin::PPO.name,
        }
    }

    fn reset(&mut self, seed: u64) {
        self.net = copy_net(&self.policy).0;
        self.opt = None;
        self.seed = seed;
        self.pending = None;
        self.episode.clear();
        tch::manual_seed(seed as i64);
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let observation = policy_observation(&context.observation, &self.config);
        let o = obs_tensor(&observation);
        let (mean, value) = tch::no_grad(|| (self.net.mean(&o), self.net.value(&o)));
        let mean_v = to_vec(&mean);
        let raw_v = if self.fine_tune {
            let noise = Tensor::randn([1, ACTION_DIM as i64], (Kind::Float, Device::Cpu));
            let raw = tch::no_grad(|| &mean + noise * self.net.log_std.exp());
            let lp = tch::no_grad(|| gaussian_log_prob(&raw, &mean, &self.net.log_std));
            let raw_v = to_vec(&raw);
            self.pending = Some(Sample {
                observation: observation.clone(),
                raw_action: raw_v.clone(),
                log_prob: to_vec(&lp).first().copied().unwrap_or(0.0),
                value: to_vec(&value).first().copied().unwrap_or(0.0),
                reward: 0.0,
            });
            raw_v
        } else {
            mean_v
        };
        self.map.command(context.goal, &raw_v)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        if !self.fine_tune {
            return;
        }
        // The training environment's reward form, so that fine-tuning optimises what
        // training did.
        let norm = outcome
            .error
            .map(|e| e[0].hypot(e[1]))
            .filter(|n| n.is_finite());
        let reward = self.config.reward.reward(norm, REWARD_CLIP) * self.config.reward_scale;
        if let Some(mut sample) = self.pending.take() {
            sample.reward = reward;
            self.episode.push(sample);
        }
        if self.episode.len() >= 8 {
            self.finetune_update();
        }
    }

    fn training_throws(&self) -> u64 {
        self.training_throws
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gae_matches_hand_computation_and_respects_truncation() {
        // Three transitions; the second ends an episode by truncation (bootstrap from its
        // final observation's value 0.5, but no advantage carried from t = 2).
        let r = [1.0, 2.0, 3.0];
        let v = [0.1, 0.2, 0.3];
        let nv = [0.2, 0.5, 0.4];
        let term = [false, false, false];
        let ends = [false, true, true];
        let (g, l) = (0.9, 0.95);
        let (adv, ret) = gae(&r, &v, &nv, &term, &ends, g, l);
        let d2 = 3.0 + g * 0.4 - 0.3; // 3.06
        let d1 = 2.0 + g * 0.5 - 0.2; // 2.25
        let d0 = 1.0 + g * 0.2 - 0.1; // 1.08
        assert!((adv[2] - d2).abs() < 1e-12);
        assert!(
            (adv[1] - d1).abs() < 1e-12,
            "truncation must not carry adv[2]"
        );
        assert!((adv[0] - (d0 + g * l * d1)).abs() < 1e-12);
        assert!((ret[0] - (adv[0] + 0.1)).abs() < 1e-12);
        // Termination: no bootstrap.
        let (adv, _) = gae(&[1.0], &[0.5], &[7.0], &[true], &[true], g, l);
        assert!((adv[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn clipped_surrogate_matches_hand_computation() {
        // ratios e^{0.5} ≈ 1.6487 (clipped to 1.2 for A > 0), e^{-0.5} ≈ 0.6065 (clipped
        // to 0.8 for A < 0: min(0.6065·(−1), 0.8·(−1)) = −0.8), 1 (unclipped).
        let logp = Tensor::from_slice(&[0.5f32, -0.5, 0.0]);
        let old = Tensor::from_slice(&[0.0f32, 0.0, 0.0]);
        let adv = Tensor::from_slice(&[2.0f32, -1.0, 3.0]);
        let loss = clipped_surrogate_loss(&logp, &old, &adv, 0.2).double_value(&[]);
        let expected = -((1.2 * 2.0) + (-0.8) + 3.0) / 3.0;
        assert!((loss - expected).abs() < 1e-6, "{loss} vs {expected}");
    }

    #[test]
    fn gaussian_log_prob_matches_closed_form() {
        let a = Tensor::from_slice(&[0.5f32, -0.5, 0.0]).view([1, 3]);
        let m = Tensor::from_slice(&[0.0f32, 0.0, 0.0]).view([1, 3]);
        let ls = Tensor::from_slice(&[0.0f32, 0.0, 0.0]);
        let lp = gaussian_log_prob(&a, &m, &ls).double_value(&[0]);
        let expected = -0.5 * (0.25 + 0.25) - 1.5 * (2.0 * std::f64::consts::PI).ln();
        assert!((lp - expected).abs() < 1e-5);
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
        let yml = include_str!("../../../bindings/hyperparams/ppo.yml");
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

    /// A `ppo-residual` learner whose policy has not trained throws (nearly) the model's
    /// command: the policy's output layer starts at gain 0.01, so the correction is small.
    #[test]
    fn untrained_residual_learner_throws_the_model_command() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let policy = train(PpoConfig {
            updates: 0,
            ..PpoConfig::residual()
        });
        assert_eq!(policy.training_throws, 0);
        let mut learner = PpoLearner::new(Arc::new(Mutex::new(policy)), false);
        assert_eq!(learner.name(), "ppo-residual");
        learner.reset(0);
        let mut base = ResidualBase::default();
        let action_box = ActionBox::rl();
        for goal in [[0.10, 0.30], [0.24, 0.35]] {
            let ctx = ThrowContext {
                throw_index: 0,
                goal,
                observation: [0.0; OBS_DIM],
            };
            let c = action_box.to_normalized(&learner.propose(&ctx));
            let m = action_box.to_normalized(&base.command(goal));
            for d in 0..3 {
                assert!(
                    (c[d] - m[d]).abs() < 0.05,
                    "{goal:?}: {c:?} vs the model's {m:?}"
                );
            }
        }
    }

    /// libtorch's RNG is global: tests that train must not run at the same time.
    static TORCH_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());

    #[test]
    fn evaluation_is_deterministic_and_counts_every_throw() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let c = PpoConfig {
            updates: 2,
            ..PpoConfig::default()
        };
        let policy = train(c);
        let a = policy.evaluate_random_goals(16, 30_000);
        let b = policy.evaluate_random_goals(16, 30_000);
        assert_eq!(a.throws, 16);
        assert_eq!(a.median_error_mm.to_bits(), b.median_error_mm.to_bits());
        assert_eq!(a.p90_error_mm.to_bits(), b.p90_error_mm.to_bits());
        assert!(a.median_error_mm > 0.0 && a.p90_error_mm >= a.median_error_mm);
        assert!((0.0..=1.0).contains(&a.miss_share));
        assert!((0.0..=1.0).contains(&a.outside_actuator_share));
        let other = policy.evaluate_random_goals(16, 40_000);
        assert_ne!(a.median_error_mm.to_bits(), other.median_error_mm.to_bits());
    }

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
        let a = train(c.clone());
        let b = train(c);
        assert_eq!(a.mean_rewards, b.mean_rewards);
        assert_eq!(a.training_throws, b.training_throws);
        assert!(a.mean_rewards.iter().all(|r| r.is_finite()));
        let first = a.mean_rewards[..3].iter().sum::<f64>();
        let last = a.mean_rewards[a.mean_rewards.len() - 3..]
            .iter()
            .sum::<f64>();
        assert!(last > first, "reward did not improve: {:?}", a.mean_rewards);
    }
}
