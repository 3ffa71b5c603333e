//! `fdsa`: finite-difference stochastic approximation (Kiefer–Wolfowitz) with central
//! differences on the scaled command (SPEC §10).
//!
//! Reference: J. Kiefer and J. Wolfowitz, *Stochastic estimation of the maximum of a
//! regression function*, Ann. Math. Statist. 23 (1952); gains as in J. C. Spall,
//! *Introduction to Stochastic Search and Optimization* (2003), §6.3–6.5:
//! a_k = a/(k + 1 + A), c_k = c/(k + 1)^(1/6) (the asymptotically optimal exponents
//! α = 1, γ = 1/6 of central differences). One gradient costs 2p = 6 real throws, at
//! z ± c_k e_i, all thrown at the goal and measured like any other:
//! ĝ_i = (L(z + c_k e_i) − L(z − c_k e_i))/(2 c_k), z ← Π_F(z − a_k ĝ).
//!
//! Loss L = ‖e‖² (m²); a throw without measurement counts as (0.5 m)².
//!
//! Defaults \[ours\]: c = 0.003 and a first step a₀ = 0.15 (a = 0.3 with A = 1, about 10 % of
//! the ~5 gradients of a 32-throw episode), steps clipped to ‖·‖ ≤ 0.05, as for `spsa`.
//! Start: the `model-inverse` command; one state per goal. Deterministic (no randomness).

use super::common::{BlackBox, Feasible, ModelFreeLearner, Rng};
use crate::model::ModelParams;

/// FDSA settings (scaled command units).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FdsaConfig {
    /// Gain numerator a. Default 0.3.
    pub a: f64,
    /// Stability constant A. Default 1.
    pub big_a: f64,
    /// Difference step c. Default 0.003.
    pub c: f64,
    /// Exponent of a_k. Default 1 [Kiefer–Wolfowitz].
    pub alpha: f64,
    /// Exponent of c_k. Default 1/6.
    pub gamma: f64,
    /// Largest step. Default 0.05.
    pub max_step: f64,
}

impl Default for FdsaConfig {
    fn default() -> Self {
        FdsaConfig {
            a: 0.3,
            big_a: 1.0,
            c: 0.003,
            alpha: 1.0,
            gamma: 1.0 / 6.0,
            max_step: 0.05,
        }
    }
}

/// FDSA as an ask/tell optimiser.
#[derive(Debug, Clone)]
pub struct Fdsa {
    config: FdsaConfig,
    feasible: Feasible,
    z: [f64; 3],
    k: u32,
    losses: Vec<f64>,
}

impl Fdsa {
    /// FDSA from `z0`, iterates kept in F.
    pub fn new(config: FdsaConfig, z0: [f64; 3], feasible: Feasible) -> Self {
        Fdsa {
            config,
            feasible,
            z: z0,
            k: 0,
            losses: Vec::with_capacity(6),
        }
    }

    fn c_k(&self) -> f64 {
        self.config.c / f64::from(self.k + 1).powf(self.config.gamma)
    }
}

impl BlackBox for Fdsa {
    fn ask(&mut self, _rng: &mut Rng) -> [f64; 3] {
        let j = self.losses.len();
        let (i, sign) = (j / 2, if j.is_multiple_of(2) { 1.0 } else { -1.0 });
        let mut z = self.z;
        z[i] += sign * self.c_k();
        z
    }

    fn tell(&mut self, _thrown: [f64; 3], loss: f64) {
        self.losses.push(loss);
        if self.losses.len() < 6 {
            return;
        }
        let cfg = self.config;
        let c = self.c_k();
        let a = cfg.a / (f64::from(self.k) + 1.0 + cfg.big_a).powf(cfg.alpha);
        let mut step: [f64; 3] =
            std::array::from_fn(|i| a * (self.losses[2 * i] - self.losses[2 * i + 1]) / (2.0 * c));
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
        self.losses.clear();
    }
}

/// The `fdsa` learner with its defaults.
pub fn fdsa(params: ModelParams) -> ModelFreeLearner<Fdsa> {
    fdsa_with(params, FdsaConfig::default())
}

/// The `fdsa` learner with `config`.
pub fn fdsa_with(params: ModelParams, config: FdsaConfig) -> ModelFreeLearner<Fdsa> {
    ModelFreeLearner::new(NAME, params, 0xfd5a, move |z0, f| {
        Fdsa::new(config, *z0, *f)
    })
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "fdsa";
