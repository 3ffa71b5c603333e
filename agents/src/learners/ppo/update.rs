//! The PPO update ([`super`]): the clipped surrogate objective and the epochs of
//! minibatch Adam steps on one rollout's [`Batch`] (advantages normalised per update).

use tch::nn;
use tch::{Device, Kind, Tensor};
use throwlab_env::ACTION_DIM;

use super::config::PpoConfig;
use super::net::{PolicyNet, gaussian_log_prob, obs_tensor};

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

/// A batch of transitions for an update.
#[derive(Debug, Default)]
pub(super) struct Batch {
    pub(super) obs: Vec<f64>,
    pub(super) actions: Vec<f64>,
    pub(super) old_logp: Vec<f64>,
    pub(super) advantages: Vec<f64>,
    pub(super) returns: Vec<f64>,
}

/// `c.epochs` epochs over `b` in minibatches of `c.minibatch`, shuffled by libtorch's
/// global RNG seeded `rng_seed`.
pub(super) fn update(
    net: &PolicyNet,
    opt: &mut nn::Optimizer,
    b: &Batch,
    c: &PpoConfig,
    rng_seed: u64,
) {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
