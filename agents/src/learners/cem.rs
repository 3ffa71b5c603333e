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
//!
//! `full_covariance = true` (off by default; the tuned `budget` settings turn it on)
//! samples from N(m, C) with a full covariance, the tutorial's general form:
//! C ← ρ C_elite + (1 − ρ) C with C_elite the elites' covariance around their mean, and
//! its eigenvalues floored at σ_min². The apex is far more sensitive to some directions
//! of the scaled command than to others (the Jacobian is badly conditioned), and a
//! diagonal Gaussian must shrink every σ to the strong direction's scale, after which the
//! mean crawls along the weak one; a full C lines up with the valley, as CMA-ES's does.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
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
    /// Sample from a full covariance instead of a diagonal one. Default false.
    pub full_covariance: bool,
}

impl Default for CemConfig {
    fn default() -> Self {
        CemConfig {
            population: 10,
            elite_fraction: 0.2,
            smoothing: 0.7,
            sigma0: 0.01,
            sigma_min: 1e-4,
            full_covariance: false,
        }
    }
}

/// CEM as an ask/tell optimiser.
#[derive(Debug, Clone)]
pub struct Cem {
    config: CemConfig,
    mean: [f64; 3],
    sigma: [f64; 3],
    /// Full covariance and its Cholesky factor (`full_covariance` only).
    cov: Matrix3<f64>,
    chol: Matrix3<f64>,
    batch: Vec<([f64; 3], f64)>,
}

impl Cem {
    /// CEM from `z0`.
    pub fn new(config: CemConfig, z0: [f64; 3], _feasible: &Feasible) -> Self {
        Cem {
            config,
            mean: z0,
            sigma: [config.sigma0; 3],
            cov: Matrix3::identity() * config.sigma0 * config.sigma0,
            chol: Matrix3::identity() * config.sigma0,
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
        if self.config.full_covariance {
            let n = Vector3::from_fn(|_, _| StandardNormal.sample(rng));
            let x = Vector3::from(self.mean) + self.chol * n;
            return [x[0], x[1], x[2]];
        }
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
        if self.config.full_covariance {
            let m = elite
                .iter()
                .fold(Vector3::zeros(), |acc, e| acc + Vector3::from(e.0))
                / ne as f64;
            let c = elite.iter().fold(Matrix3::zeros(), |acc, e| {
                let d = Vector3::from(e.0) - m;
                acc + d * d.transpose()
            }) / ne as f64;
            let mean = Vector3::from(self.mean) * (1.0 - s) + m * s;
            self.mean = [mean[0], mean[1], mean[2]];
            let cov = c * s + self.cov * (1.0 - s);
            let eig = SymmetricEigen::new(cov);
            let floor = self.config.sigma_min * self.config.sigma_min;
            let values = eig
                .eigenvalues
                .map(|v| if v.is_finite() { v.max(floor) } else { floor });
            self.cov =
                eig.eigenvectors * Matrix3::from_diagonal(&values) * eig.eigenvectors.transpose();
            self.chol = eig.eigenvectors * Matrix3::from_diagonal(&values.map(f64::sqrt));
            self.batch.clear();
            return;
        }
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
    ModelFreeLearner::new(NAME, params, 0xce, move |z0, f| Cem::new(config, *z0, f))
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "cem";
