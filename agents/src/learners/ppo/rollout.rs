//! A PPO rollout on the vector env ([`super`]): [`Rollouts`] samples `horizon` steps of
//! every environment from the current policy, and [`gae`] turns each environment's valid
//! transitions into advantages and returns, gathered into the update's [`Batch`].
//!
//! Truncation is handled as in Gymnasium's `NEXT_STEP` autoreset: the transition that ends
//! an episode by truncation bootstraps from the value of its final observation, the
//! advantage recursion stops at every episode end, and the reset step that follows is not
//! a transition (masked out).

use tch::{Device, Kind, Tensor};
use throwlab_env::{ACTION_DIM, ActionBox, ArmCommand, EnvError, OBS_DIM, VecThrowEnv};

use super::action::ActionMap;
use super::config::PpoConfig;
use super::net::{PolicyNet, gaussian_log_prob, obs_tensor, to_vec};
use super::update::Batch;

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

/// The training environments and what carries over from one rollout to the next.
pub(super) struct Rollouts {
    venv: VecThrowEnv,
    /// Whether each environment's episode ended at the last step (its next step resets).
    done_prev: Vec<bool>,
    /// One map per environment: each keeps the base command of its own current goal.
    maps: Vec<ActionMap>,
    commands: Vec<ArmCommand>,
}

/// What one rollout gives the update.
pub(super) struct Rollout {
    /// Its valid transitions, with advantages and returns.
    pub(super) batch: Batch,
    /// Throws made (valid transitions).
    pub(super) throws: u64,
    /// Mean reward (unscaled) of those throws (0 without any).
    pub(super) mean_reward: f64,
}

impl Rollouts {
    /// Starts the environments of `venv` (reset with `seed`).
    pub(super) fn new(
        mut venv: VecThrowEnv,
        config: &PpoConfig,
        action_box: ActionBox,
        seed: u64,
    ) -> Self {
        let n = venv.num_envs();
        venv.reset(Some(seed));
        Rollouts {
            venv,
            done_prev: vec![false; n],
            maps: (0..n).map(|_| ActionMap::new(config, action_box)).collect(),
            commands: vec![ArmCommand::SPEC_CHECK; n],
        }
    }

    /// `config.horizon` steps of every environment, actions sampled from `net` (libtorch's
    /// global RNG), and the batch of their valid transitions.
    pub(super) fn collect(
        &mut self,
        net: &PolicyNet,
        config: &PpoConfig,
    ) -> Result<Rollout, EnvError> {
        let (n, h) = (self.maps.len(), config.horizon);
        let venv = &mut self.venv;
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
            let pairs = self.maps.iter_mut().zip(self.commands.iter_mut());
            for (i, (map, c)) in pairs.enumerate() {
                let goal = venv.env(i).map(|e| e.goal()).unwrap_or([0.2, 0.35]);
                *c = map.command(goal, &raw_v[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
            }
            act_hist.extend_from_slice(&raw_v);
            logp_hist.extend(to_vec(&logp));
            venv.step(&self.commands)?;
            for (i, done) in self.done_prev.iter_mut().enumerate() {
                let k = t * n + i;
                valid[k] = !*done;
                rew[k] = venv.rewards()[i] * config.reward_scale;
                term[k] = venv.terminated()[i];
                trunc[k] = venv.truncated()[i];
                if valid[k] {
                    reward_sum += venv.rewards()[i];
                    reward_count += 1;
                }
                *done = term[k] || trunc[k];
            }
        }
        // GAE per environment over its valid transitions.
        let mut batch = Batch::default();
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
        Ok(Rollout {
            batch,
            throws: reward_count as u64,
            mean_reward: reward_sum / reward_count.max(1) as f64,
        })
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
}
