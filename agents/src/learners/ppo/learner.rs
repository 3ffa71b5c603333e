//! The trained `ppo` policy as a [`Learner`] ([`PpoLearner`], see [`super`]): the mean
//! action zero-shot, or, with `fine_tune`, sampled actions and a PPO update on its own
//! throws every [`FINE_TUNE_THROWS`] throws of the episode.

use tch::nn::{self, OptimizerConfig};
use tch::{Device, Kind, Tensor};
use throwlab_env::{ACTION_DIM, ActionBox, ArmCommand, REWARD_CLIP};

use super::action::{ActionMap, policy_observation};
use super::config::PpoConfig;
use super::error::PpoError;
use super::net::{PolicyNet, gaussian_log_prob, obs_tensor, to_vec};
use super::rollout::gae;
use super::train::SharedPolicy;
use super::update::{Batch, update};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};

/// Throws of online fine-tuning per update.
const FINE_TUNE_THROWS: usize = 8;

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

fn copy_net(policy: &SharedPolicy) -> Result<(PolicyNet, PpoConfig, ActionBox, u64), PpoError> {
    let p = policy.lock().unwrap_or_else(|e| e.into_inner());
    p.config.validate()?;
    Ok((
        p.net.copy(p.config.hidden)?,
        p.config.clone(),
        p.action_box,
        p.training_throws,
    ))
}

impl PpoLearner {
    /// A learner running `policy`; with `fine_tune`, it keeps learning online.
    ///
    /// # Errors
    /// [`PpoError::Config`] if the policy's configuration is out of range (never for a
    /// [`TrainedPolicy`](super::TrainedPolicy) of [`train`](super::train), which validated
    /// it), [`PpoError::Torch`] if libtorch cannot copy its weights. Nothing is built then.
    pub fn new(policy: SharedPolicy, fine_tune: bool) -> Result<Self, PpoError> {
        let (net, config, action_box, training_throws) = copy_net(&policy)?;
        Ok(PpoLearner {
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
        })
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
            (true, _) => crate::learners::torch_names::PPO_RESIDUAL,
            (false, true) => crate::learners::torch_names::PPO_FINETUNE,
            (false, false) => crate::learners::torch_names::PPO,
        }
    }

    fn reset(&mut self, seed: u64) {
        // The copy succeeded in `new` with the same policy, so it does here; were it to
        // fail, the episode would start from the weights the learner has.
        if let Ok((net, ..)) = copy_net(&self.policy) {
            self.net = net;
        }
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
        if self.episode.len() >= FINE_TUNE_THROWS {
            self.finetune_update();
        }
    }

    fn training_throws(&self) -> u64 {
        self.training_throws
    }
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use throwlab_env::OBS_DIM;

    use super::super::{TORCH_RNG, train};
    use super::*;
    use crate::learners::ppo_residual::ResidualBase;

    /// A policy whose configuration is out of range, or whose weights do not fit the
    /// configured net, is refused with a typed error, not a panic.
    #[test]
    fn new_refuses_a_policy_it_cannot_run() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let trained = || {
            train(PpoConfig {
                updates: 0,
                ..PpoConfig::default()
            })
            .unwrap()
        };
        let mut bad = trained();
        bad.config.gamma = f64::NAN;
        match PpoLearner::new(Arc::new(Mutex::new(bad)), false) {
            Err(PpoError::Config(e)) => assert!(e.to_string().contains("gamma"), "{e}"),
            other => panic!("{other:?}"),
        }
        let mut other_width = trained();
        other_width.config.hidden += 1;
        match PpoLearner::new(Arc::new(Mutex::new(other_width)), true) {
            Err(PpoError::Torch(_)) => {}
            other => panic!("{other:?}"),
        }
        assert!(PpoLearner::new(Arc::new(Mutex::new(trained())), true).is_ok());
    }

    /// A `ppo-residual` learner whose policy has not trained throws (nearly) the model's
    /// command: the policy's output layer starts at gain 0.01, so the correction is small.
    #[test]
    fn untrained_residual_learner_throws_the_model_command() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let policy = train(PpoConfig {
            updates: 0,
            ..PpoConfig::residual()
        })
        .unwrap();
        assert_eq!(policy.training_throws, 0);
        let mut learner = PpoLearner::new(Arc::new(Mutex::new(policy)), false).unwrap();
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
}
