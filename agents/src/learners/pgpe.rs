//! `pgpe`: policy gradients with parameter-based exploration, symmetric sampling, over the
//! scaled command (SPEC §10).
//!
//! Reference: F. Sehnke, C. Osendorfer, T. Rückstieß, A. Graves, J. Peters and
//! J. Schmidhuber, *Parameter-exploring policy gradients*, Neural Networks 23 (2010),
//! Algorithm 2 (symmetric sampling with reward normalisation): the "policy" is a
//! Gaussian N(μ, diag σ²) over z; per iteration draw ε ~ N(0, diag σ²), throw μ + ε and
//! μ − ε (rewards r₊, r₋), and with m the best reward so far and b a moving-average
//! baseline,
//!
//! μ ← μ + α_μ ε (r₊ − r₋)/(2m − r₊ − r₋),
//! σ ← σ + α_σ ((r₊ + r₋)/2 − b)/(m − b) · (ε² − σ²)/σ,
//!
//! with Sehnke's learning rates α_μ = 0.2, α_σ = 0.1.
//!
//! Reward r = −‖e‖ (m), −0.5 without measurement. Defaults \[ours\]: μ₀ = the
//! `model-inverse` command, σ₀ = 0.01 (scaled units), σ kept in [1e-4, 0.2], μ kept in F (projected after each update), baseline
//! b ← 0.9 b + 0.1 (r₊ + r₋)/2 (starting at the first pair's mean). One state per goal.
//! RNG: Xoshiro256++ from reset(seed).

use rand_distr::{Distribution, StandardNormal};

use super::common::{BlackBox, Feasible, ModelFreeLearner, Rng};
use crate::model::ModelParams;

/// PGPE settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PgpeConfig {
    /// Learning rate of μ. Default 0.2 \[Sehnke\].
    pub lr_mu: f64,
    /// Learning rate of σ. Default 0.1 \[Sehnke\].
    pub lr_sigma: f64,
    /// Initial σ. Default 0.01.
    pub sigma0: f64,
    /// Bounds of σ. Default (1e-4, 0.2).
    pub sigma_bounds: (f64, f64),
    /// Baseline smoothing. Default 0.9.
    pub baseline_decay: f64,
}

impl Default for PgpeConfig {
    fn default() -> Self {
        PgpeConfig {
            lr_mu: 0.2,
            lr_sigma: 0.1,
            sigma0: 0.01,
            sigma_bounds: (1e-4, 0.2),
            baseline_decay: 0.9,
        }
    }
}

/// PGPE as an ask/tell optimiser.
#[derive(Debug, Clone)]
pub struct Pgpe {
    config: PgpeConfig,
    feasible: Feasible,
    mu: [f64; 3],
    sigma: [f64; 3],
    eps: [f64; 3],
    r_plus: Option<f64>,
    asked_minus: bool,
    best: f64,
    baseline: Option<f64>,
}

impl Pgpe {
    /// PGPE from `z0`.
    pub fn new(config: PgpeConfig, z0: [f64; 3], feasible: &Feasible) -> Self {
        Pgpe {
            config,
            feasible: *feasible,
            mu: z0,
            sigma: [config.sigma0; 3],
            eps: [0.0; 3],
            r_plus: None,
            asked_minus: false,
            best: f64::NEG_INFINITY,
            baseline: None,
        }
    }

    /// Current mean μ.
    pub fn mean(&self) -> [f64; 3] {
        self.mu
    }
}

impl BlackBox for Pgpe {
    fn ask(&mut self, rng: &mut Rng) -> [f64; 3] {
        if self.r_plus.is_none() {
            self.eps = std::array::from_fn(|i| {
                let n: f64 = StandardNormal.sample(rng);
                self.sigma[i] * n
            });
            self.asked_minus = false;
            std::array::from_fn(|i| self.mu[i] + self.eps[i])
        } else {
            self.asked_minus = true;
            std::array::from_fn(|i| self.mu[i] - self.eps[i])
        }
    }

    fn tell(&mut self, _thrown: [f64; 3], loss: f64) {
        let r = -loss.max(0.0).sqrt();
        let r = if r.is_finite() { r } else { -0.5 };
        match self.r_plus {
            None => self.r_plus = Some(r),
            Some(rp) if self.asked_minus => {
                let rm = r;
                self.best = self.best.max(rp).max(rm);
                let cfg = self.config;
                let m = self.best;
                let mean_r = 0.5 * (rp + rm);
                let b = *self.baseline.get_or_insert(mean_r);
                let den_mu = 2.0 * m - rp - rm;
                for i in 0..3 {
                    if den_mu > 1e-15 {
                        self.mu[i] += cfg.lr_mu * self.eps[i] * (rp - rm) / den_mu;
                    }
                    if m - b > 1e-15 {
                        let s = self.sigma[i];
                        let ds = cfg.lr_sigma * (mean_r - b) / (m - b)
                            * (self.eps[i] * self.eps[i] - s * s)
                            / s;
                        self.sigma[i] = (s + ds).clamp(cfg.sigma_bounds.0, cfg.sigma_bounds.1);
                    }
                }
                self.mu = self.feasible.project(&self.mu);
                self.baseline = Some(cfg.baseline_decay * b + (1.0 - cfg.baseline_decay) * mean_r);
                self.r_plus = None;
            }
            Some(_) => {}
        }
    }
}

/// The `pgpe` learner with its defaults.
pub fn pgpe(params: ModelParams) -> ModelFreeLearner<Pgpe> {
    pgpe_with(params, PgpeConfig::default())
}

/// The `pgpe` learner with `config`.
pub fn pgpe_with(params: ModelParams, config: PgpeConfig) -> ModelFreeLearner<Pgpe> {
    ModelFreeLearner::new(NAME, params, 0x9e9e, move |z0, f| Pgpe::new(config, *z0, f))
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "pgpe";
