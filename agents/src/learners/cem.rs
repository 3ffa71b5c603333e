//! `cem`: the cross-entropy method with a diagonal Gaussian over the scaled command
//! (SPEC §10).
//!
//! Reference: P.-T. de Boer, D. P. Kroese, S. Mannor and R. Y. Rubinstein, *A tutorial on
//! the cross-entropy method*, Ann. Oper. Res. 134 (2005): sample N points from
//! N(m, diag σ²), keep the elite ρ = 20 % with the lowest loss, and move the parameters
//! with smoothing 0.7: m ← 0.7 m_elite + 0.3 m, σ ← 0.7 σ_elite + 0.3 σ.
//!
//! Each sample is one real throw (loss ‖e‖², m²; (0.5 m)² without measurement), projected
//! onto F. Defaults \[ours\]: N = 10 per generation (2 elites), m₀ = the `model-inverse`
//! command, σ₀ = 0.01 (scaled units), σ kept ≥ 1e-4 (the noise floor injection of the
//! tutorial, so the search does not freeze on one noisy elite). One state per goal. RNG:
//! Xoshiro256++ from reset(seed).

use rand_distr::{Distribution, StandardNormal};

use super::common::{BlackBox, Feasible, ModelFreeLearner, Rng};
use crate::model::ModelParams;

/// CEM settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CemConfig {
    /// Samples per generation. Default 10.
    pub population: usize,
    /// Elite fraction. Default 0.2.
    pub elite_fraction: f64,
    /// Smoothing of the update. Default 0.7.
    pub smoothing: f64,
    /// Initial σ (scaled units). Default 0.01.
    pub sigma0: f64,
    /// Floor of σ. Default 1e-4.
    pub sigma_min: f64,
}

impl Default for CemConfig {
    fn default() -> Self {
        CemConfig {
            population: 10,
            elite_fraction: 0.2,
            smoothing: 0.7,
            sigma0: 0.01,
            sigma_min: 1e-4,
        }
    }
}

/// CEM as an ask/tell optimiser.
#[derive(Debug, Clone)]
pub struct Cem {
    config: CemConfig,
    mean: [f64; 3],
    sigma: [f64; 3],
    batch: Vec<([f64; 3], f64)>,
}

impl Cem {
    /// CEM from `z0`.
    pub fn new(config: CemConfig, z0: [f64; 3], _feasible: &Feasible) -> Self {
        Cem {
            config,
            mean: z0,
            sigma: [config.sigma0; 3],
            batch: Vec::new(),
        }
    }

    /// Current mean.
    pub fn mean(&self) -> [f64; 3] {
        self.mean
    }
}

impl BlackBox for Cem {
    fn ask(&mut self, rng: &mut Rng) -> [f64; 3] {
        std::array::from_fn(|i| {
            let n: f64 = StandardNormal.sample(rng);
            self.mean[i] + self.sigma[i] * n
        })
    }

    fn tell(&mut self, thrown: [f64; 3], loss: f64) {
        self.batch.push((
            thrown,
            if loss.is_finite() {
                loss
            } else {
                f64::INFINITY
            },
        ));
        if self.batch.len() < self.config.population {
            return;
        }
        self.batch.sort_by(|a, b| a.1.total_cmp(&b.1));
        let ne =
            ((self.config.population as f64 * self.config.elite_fraction).round() as usize).max(1);
        let elite = &self.batch[..ne];
        let s = self.config.smoothing;
        for i in 0..3 {
            let m = elite.iter().map(|e| e.0[i]).sum::<f64>() / ne as f64;
            let var = elite.iter().map(|e| (e.0[i] - m).powi(2)).sum::<f64>() / ne as f64;
            self.mean[i] = s * m + (1.0 - s) * self.mean[i];
            self.sigma[i] = (s * var.sqrt() + (1.0 - s) * self.sigma[i]).max(self.config.sigma_min);
        }
        self.batch.clear();
    }
}

/// The `cem` learner with its defaults.
pub fn cem(params: ModelParams) -> ModelFreeLearner<Cem> {
    cem_with(params, CemConfig::default())
}

/// The `cem` learner with `config`.
pub fn cem_with(params: ModelParams, config: CemConfig) -> ModelFreeLearner<Cem> {
    ModelFreeLearner::new("cem", params, 0xce, move |z0, f| Cem::new(config, *z0, f))
}
