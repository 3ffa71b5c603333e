//! The policy and value networks of `ppo` ([`PolicyNet`], see [`super`]): two tanh MLPs
//! initialised as SB3's, a state-independent log σ, the diagonal Gaussian's log-density,
//! and the conversions between the env's `f64` buffers and libtorch's `f32` tensors.

use tch::nn::{self, Module};
use tch::{Device, Kind, Tensor};
use throwlab_env::{ACTION_DIM, OBS_DIM};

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
    pub(super) vs: nn::VarStore,
    actor: nn::Sequential,
    critic: nn::Sequential,
    pub(super) log_std: Tensor,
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
    /// Fresh networks of `hidden` units per layer (weights drawn from libtorch's global
    /// RNG), log σ = `log_std_init`.
    pub(super) fn new(hidden: i64, log_std_init: f64) -> Self {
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

    /// A copy of the weights (`hidden`: this net's width).
    pub(super) fn copy(&self, hidden: i64) -> Result<Self, tch::TchError> {
        let mut n = PolicyNet::new(hidden, 0.0);
        // Same variable names in both stores when `hidden` is the net's own; libtorch says
        // so otherwise.
        n.vs.copy(&self.vs)?;
        Ok(n)
    }

    /// The mean of the normalised action for each row of observations.
    pub(super) fn mean(&self, obs: &Tensor) -> Tensor {
        self.actor.forward(obs)
    }

    /// The value of each row of observations.
    pub(super) fn value(&self, obs: &Tensor) -> Tensor {
        self.critic.forward(obs).squeeze_dim(-1)
    }
}

/// Observations (rows of [`OBS_DIM`]) as an `f32` tensor.
pub(super) fn obs_tensor(obs: &[f64]) -> Tensor {
    let v: Vec<f32> = obs.iter().map(|&x| x as f32).collect();
    Tensor::from_slice(&v).view([-1, OBS_DIM as i64])
}

/// A tensor's entries, flattened, as `f64`.
pub(super) fn to_vec(t: &Tensor) -> Vec<f64> {
    let flat = t.to_kind(Kind::Double).flatten(0, -1);
    Vec::<f64>::try_from(&flat).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_log_prob_matches_closed_form() {
        let a = Tensor::from_slice(&[0.5f32, -0.5, 0.0]).view([1, 3]);
        let m = Tensor::from_slice(&[0.0f32, 0.0, 0.0]).view([1, 3]);
        let ls = Tensor::from_slice(&[0.0f32, 0.0, 0.0]);
        let lp = gaussian_log_prob(&a, &m, &ls).double_value(&[0]);
        let expected = -0.5 * (0.25 + 0.25) - 1.5 * (2.0 * std::f64::consts::PI).ln();
        assert!((lp - expected).abs() < 1e-5);
    }
}
