//! `spsa`: simultaneous-perturbation stochastic approximation on the scaled command
//! (SPEC §10).
//!
//! Reference: J. C. Spall, *Implementation of the simultaneous perturbation algorithm for
//! stochastic optimization*, IEEE Trans. Aerospace and Electronic Systems 34 (1998):
//! gains a_k = a/(k + 1 + A)^0.602, c_k = c/(k + 1)^0.101, Bernoulli ±1 perturbations Δ,
//! A ≈ 10 % of the iteration budget. Each gradient estimate costs two real throws, at
//! z + c_k Δ and z − c_k Δ, both thrown at the goal and measured like any other (they
//! count in every metric): ĝ_k = (L₊ − L₋)/(2 c_k) Δ⁻¹, z ← Π_F(z − a_k ĝ_k).
//!
//! Loss L = ‖e‖² (m²) from the measured apex; a throw without measurement counts as
//! (0.5 m)² ([`super::common::FAILED_LOSS`]).
//!
//! Defaults [ours where Spall leaves them to the user], on scaled z:
//! budget 16 iterations (32 throws) so A = 2; c = 0.003 (the perturbed throws move the apex
//! by ~2–7 mm, a few times the ~2 mm throw noise); a = 0.3, so that the first step
//! a₀‖ĝ₀‖ ≈ 0.02 for the prior's ~35 mm error (Spall's rule: a first step of the size of
//! the wanted early change); steps clipped to ‖a_k ĝ_k‖ ≤ 0.05 (Spall's "blocking" of
//! wild steps, needed for the failed-throw loss). Start: the `model-inverse` command; one
//! state per goal, resumed when the goal comes back. RNG: Xoshiro256++ from reset(seed).

use rand::Rng as _;

use super::common::{BlackBox, Feasible, ModelFreeLearner, Rng};
use crate::model::ModelParams;

/// SPSA settings (scaled command units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpsaConfig {
    /// Gain numerator a. Default 0.3.
    pub a: f64,
    /// Stability constant A. Default 2 (≈ 10 % of 16 iterations).
    pub big_a: f64,
    /// Perturbation size c. Default 0.003.
    pub c: f64,
    /// Exponent of a_k. Default 0.602 \[Spall\].
    pub alpha: f64,
    /// Exponent of c_k. Default 0.101 \[Spall\].
    pub gamma: f64,
    /// Largest step. Default 0.05.
    pub max_step: f64,
}

impl Default for SpsaConfig {
    fn default() -> Self {
        SpsaConfig {
            a: 0.3,
            big_a: 2.0,
            c: 0.003,
            alpha: 0.602,
            gamma: 0.101,
            max_step: 0.05,
        }
    }
}

/// SPSA as an ask/tell optimiser.
#[derive(Debug, Clone)]
pub struct Spsa {
    config: SpsaConfig,
    feasible: Feasible,
    z: [f64; 3],
    k: u32,
    delta: [f64; 3],
    loss_plus: Option<f64>,
    asked_minus: bool,
}

impl Spsa {
    /// SPSA from `z0`, iterates kept in F.
    pub fn new(config: SpsaConfig, z0: [f64; 3], feasible: Feasible) -> Self {
        Spsa {
            config,
            feasible,
            z: z0,
            k: 0,
            delta: [1.0; 3],
            loss_plus: None,
            asked_minus: false,
        }
    }

    /// The current iterate.
    pub fn iterate(&self) -> [f64; 3] {
        self.z
    }

    fn c_k(&self) -> f64 {
        self.config.c / f64::from(self.k + 1).powf(self.config.gamma)
    }
}

impl BlackBox for Spsa {
    fn ask(&mut self, rng: &mut Rng) -> [f64; 3] {
        let c = self.c_k();
        if self.loss_plus.is_none() {
            self.delta = std::array::from_fn(|_| if rng.random::<bool>() { 1.0 } else { -1.0 });
            self.asked_minus = false;
            std::array::from_fn(|i| self.z[i] + c * self.delta[i])
        } else {
            self.asked_minus = true;
            std::array::from_fn(|i| self.z[i] - c * self.delta[i])
        }
    }

    fn tell(&mut self, _thrown: [f64; 3], loss: f64) {
        match self.loss_plus {
            None => self.loss_plus = Some(loss),
            Some(lp) if self.asked_minus => {
                let cfg = self.config;
                let c = self.c_k();
                let a = cfg.a / (f64::from(self.k) + 1.0 + cfg.big_a).powf(cfg.alpha);
                let mut step: [f64; 3] =
                    std::array::from_fn(|i| a * (lp - loss) / (2.0 * c) * self.delta[i]);
                let n = step.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !n.is_finite() {
                    step = [0.0; 3];
                } else if n > cfg.max_step {
                    step.iter_mut().for_each(|v| *v *= cfg.max_step / n);
                }
                self.z = self
                    .feasible
                    .project(&std::array::from_fn(|i| self.z[i] - step[i]));
                self.k += 1;
                self.loss_plus = None;
            }
            Some(_) => {}
        }
    }
}

/// The `spsa` learner with its defaults.
pub fn spsa(params: ModelParams) -> ModelFreeLearner<Spsa> {
    spsa_with(params, SpsaConfig::default())
}

/// The `spsa` learner with `config`.
pub fn spsa_with(params: ModelParams, config: SpsaConfig) -> ModelFreeLearner<Spsa> {
    ModelFreeLearner::new(NAME, params, 0x5b5a, move |z0, f| {
        Spsa::new(config, *z0, *f)
    })
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "spsa";
