//! `cmaes`: the covariance matrix adaptation evolution strategy over the scaled command
//! (SPEC §10).
//!
//! Reference: N. Hansen, *The CMA Evolution Strategy: A Tutorial* (arXiv:1604.00772,
//! 2016), Table 1 defaults: λ = 4 + ⌊3 ln n⌋ (7 for n = 3), μ = ⌊λ/2⌋, positive recombination
//! weights wᵢ ∝ ln((λ+1)/2) − ln i, c_σ = (μ_eff + 2)/(n + μ_eff + 5),
//! d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ, c_c = (4 + μ_eff/n)/(n + 4 + 2μ_eff/n),
//! c₁ = 2/((n + 1.3)² + μ_eff), c_μ = min(1 − c₁, 2(μ_eff − 2 + 1/μ_eff)/((n + 2)² + μ_eff)),
//! with the h_σ stall of the rank-one path, and active CMA (negative weights for the
//! λ − μ worst, eq. 53 of the tutorial; [`Cmaes::with_active`]), the default of pycma and
//! of the `cmaes` package under Optuna's CmaEsSampler. The optimiser core ([`Cmaes`]) is
//! written by hand (no well-kept Rust crate fitted: we need ask/tell one sample at a time,
//! our own RNG for bit-identical runs, and active CMA) and is tested on the sphere and an
//! ellipsoid (reaches 1e-10).
//!
//! In the learner every sample is one real throw (loss ‖e‖², m²; (0.5 m)² without
//! measurement). A sample is drawn inside a box around the goal's prior command (redrawn,
//! then clipped: [`CmaesConfig::box_width`]); a sample outside F is projected onto F and
//! the projection is thrown, but the update is told the loss for the sample itself (see
//! [`CmaesBlackBox`]'s `tell`). Defaults \[ours\]: mean = the `model-inverse` command,
//! σ₀ = 0.01 (scaled units: 40 rad/s³, 2.4 rad/s², 0.016 rad, about 10–30 mm of apex), σ
//! kept in [1e-6, 0.2], no box. One state per goal. RNG: Xoshiro256++ from reset(seed).
//!
//! Why active CMA, the told sample and the box (issue #23: Optuna's CmaEsSampler beat this
//! learner by 49 throws to ε on `budget`): measured on tuning seeds 1000..1255 (256 seeds,
//! budget, paper preset, σ₀ 0.08, λ 7), IQM throws to ε: plain 129.2; active 115.1; active
//! and box ±0.2 104.6; and the told sample 94.6 (final error 1.21 mm). The former tuned
//! settings (σ₀ 0.123, λ 9, σmax 0.21, none of the three) score 138.2 there.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand_distr::{Distribution, StandardNormal};

use super::common::{BlackBox, Feasible, ModelFreeLearner, Rng};
use crate::model::ModelParams;

/// The CMA-ES core (Hansen's defaults), ask/tell.
#[derive(Debug, Clone)]
pub struct Cmaes {
    n: usize,
    lambda: usize,
    mu: usize,
    /// Recombination weights of the μ best, positive, summing to 1 (mean and C).
    weights: Vec<f64>,
    /// Weights of the λ − μ worst for C only: ≤ 0 with active CMA, empty without.
    negative_weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    cov: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    generation: u64,
    sigma_bounds: (f64, f64),
}

impl Cmaes {
    /// CMA-ES from `mean` with step size `sigma` and Hansen's default parameters.
    pub fn new(mean: &[f64], sigma: f64) -> Self {
        let lambda = 4 + (3.0 * (mean.len() as f64).ln()).floor() as usize;
        Self::with_population(mean, sigma, lambda)
    }

    /// CMA-ES with population size `lambda` (≥ 2) and the other parameters Hansen's
    /// defaults for that λ.
    pub fn with_population(mean: &[f64], sigma: f64, lambda: usize) -> Self {
        let n = mean.len();
        let nf = n as f64;
        let lambda = lambda.max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Cmaes {
            n,
            lambda,
            mu,
            weights,
            negative_weights: Vec::new(),
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            mean: DVector::from_column_slice(mean),
            sigma,
            cov: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            generation: 0,
            sigma_bounds: (0.0, f64::INFINITY),
        }
    }

    /// Active CMA (Hansen 2016, eq. 53 and the C update of Table 1 with negative weights):
    /// the λ − μ worst samples get weights w'ᵢ = ln((λ+1)/2) − ln i < 0, scaled to sum to
    /// −min(α_μ⁻, α_μeff⁻, α_posdef⁻) with α_μ⁻ = 1 + c₁/c_μ, α_μeff⁻ = 1 + 2μ_eff⁻/(μ_eff + 2),
    /// α_posdef⁻ = (1 − c₁ − c_μ)/(n c_μ); they act on C only, each scaled by n/‖C^{-1/2}yᵢ‖²,
    /// so C shrinks along directions that lost. The mean and σ updates are unchanged.
    pub fn with_active(mut self, active: bool) -> Self {
        self.negative_weights.clear();
        if !active || self.lambda <= self.mu {
            return self;
        }
        let nf = self.n as f64;
        let raw: Vec<f64> = (self.mu + 1..=self.lambda)
            .map(|i| ((self.lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum_abs: f64 = raw.iter().map(|w| w.abs()).sum();
        if sum_abs <= 0.0 {
            return self;
        }
        let sum_sq: f64 = raw.iter().map(|w| w * w).sum();
        let mu_eff_minus = sum_abs * sum_abs / sum_sq;
        let alpha_mu = 1.0 + self.c_1 / self.c_mu;
        let alpha_mu_eff = 1.0 + 2.0 * mu_eff_minus / (self.mu_eff + 2.0);
        let alpha_posdef = (1.0 - self.c_1 - self.c_mu) / (nf * self.c_mu);
        let total = alpha_mu.min(alpha_mu_eff).min(alpha_posdef);
        self.negative_weights = raw.iter().map(|w| total * w / sum_abs).collect();
        self
    }

    /// Keep σ in `[lo, hi]` (safeguard for noisy objectives).
    pub fn with_sigma_bounds(mut self, lo: f64, hi: f64) -> Self {
        self.sigma_bounds = (lo, hi);
        self
    }

    /// Population size λ.
    pub fn lambda(&self) -> usize {
        self.lambda
    }

    /// Parent number μ.
    pub fn mu(&self) -> usize {
        self.mu
    }

    /// Current mean.
    pub fn mean(&self) -> &[f64] {
        self.mean.as_slice()
    }

    /// Current step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Generations completed.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// One sample m + σ B D z, z ~ N(0, I).
    pub fn sample(&self, rng: &mut Rng) -> Vec<f64> {
        let z = DVector::from_fn(self.n, |_, _| StandardNormal.sample(rng));
        let y = &self.b * self.d.component_mul(&z);
        (&self.mean + y * self.sigma).as_slice().to_vec()
    }

    /// λ samples.
    pub fn ask(&self, rng: &mut Rng) -> Vec<Vec<f64>> {
        (0..self.lambda).map(|_| self.sample(rng)).collect()
    }

    /// Updates from λ evaluated points (x, f(x)) (minimisation); a non-finite f ranks last.
    pub fn tell(&mut self, evaluated: &[(Vec<f64>, f64)]) {
        let n = self.n;
        let nf = n as f64;
        let mut order: Vec<usize> = (0..evaluated.len()).collect();
        let key = |f: f64| if f.is_finite() { f } else { f64::INFINITY };
        order.sort_by(|&a, &b| key(evaluated[a].1).total_cmp(&key(evaluated[b].1)));
        let old = self.mean.clone();
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(self.mu)
            .map(|&i| (DVector::from_column_slice(&evaluated[i].0) - &old) / self.sigma)
            .collect();
        let mut y_w = DVector::zeros(n);
        for (w, y) in self.weights.iter().zip(&ys) {
            y_w += y * *w;
        }
        self.mean = &old + &y_w * self.sigma;
        // C^{-1/2} y_w = B D^{-1} Bᵀ y_w.
        let inv_d = self.d.map(|v| 1.0 / v);
        let c_inv_sqrt_yw = &self.b * inv_d.component_mul(&(self.b.transpose() * &y_w));
        self.p_sigma = &self.p_sigma * (1.0 - self.c_sigma)
            + c_inv_sqrt_yw * (self.c_sigma * (2.0 - self.c_sigma) * self.mu_eff).sqrt();
        let g = (self.generation + 1) as f64;
        let ps_norm = self.p_sigma.norm();
        let h_sigma = ps_norm / (1.0 - (1.0 - self.c_sigma).powf(2.0 * g)).sqrt() / self.chi_n
            < 1.4 + 2.0 / (nf + 1.0);
        let hs = if h_sigma { 1.0 } else { 0.0 };
        self.p_c = &self.p_c * (1.0 - self.c_c)
            + &y_w * (hs * (self.c_c * (2.0 - self.c_c) * self.mu_eff).sqrt());
        let delta_h = (1.0 - hs) * self.c_c * (2.0 - self.c_c);
        let mut rank_mu = DMatrix::zeros(n, n);
        for (w, y) in self.weights.iter().zip(&ys) {
            rank_mu += y * y.transpose() * *w;
        }
        let mut sum_w: f64 = self.weights.iter().sum();
        // Active CMA: the worst λ − μ, each weight scaled by n/‖C^{-1/2} yᵢ‖².
        for (w, &i) in self.negative_weights.iter().zip(order.iter().skip(self.mu)) {
            let y = (DVector::from_column_slice(&evaluated[i].0) - &old) / self.sigma;
            let whitened = inv_d
                .component_mul(&(self.b.transpose() * &y))
                .norm_squared();
            let scale = if whitened > 0.0 { nf / whitened } else { 0.0 };
            rank_mu += &y * y.transpose() * (*w * scale);
            sum_w += *w;
        }
        self.cov = &self.cov * (1.0 + self.c_1 * delta_h - self.c_1 - self.c_mu * sum_w)
            + &self.p_c * self.p_c.transpose() * self.c_1
            + rank_mu * self.c_mu;
        self.sigma *= ((self.c_sigma / self.d_sigma) * (ps_norm / self.chi_n - 1.0)).exp();
        self.sigma = self.sigma.clamp(self.sigma_bounds.0, self.sigma_bounds.1);
        self.generation += 1;
        self.decompose();
    }

    fn decompose(&mut self) {
        let c = (&self.cov + self.cov.transpose()) * 0.5;
        let eig = SymmetricEigen::new(c.clone());
        if eig.eigenvalues.iter().all(|v| v.is_finite() && *v > 0.0) {
            self.cov = c;
            self.b = eig.eigenvectors;
            self.d = eig.eigenvalues.map(f64::sqrt);
        } else {
            // Numerical breakdown: restart the shape, keep mean and σ.
            self.cov = DMatrix::identity(self.n, self.n);
            self.b = DMatrix::identity(self.n, self.n);
            self.d = DVector::from_element(self.n, 1.0);
            self.p_c.fill(0.0);
            self.p_sigma.fill(0.0);
        }
    }
}

/// Initial step size of the learner (scaled units) \[ours\].
pub const SIGMA0: f64 = 0.01;

/// Settings of the `cmaes` learner.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CmaesConfig {
    /// Initial step size σ₀, scaled units, in [1e-5, 0.5]. Default 0.01 ([`SIGMA0`]).
    pub sigma0: f64,
    /// Population size λ, in [2, 256]. Default 7 (4 + ⌊3 ln 3⌋, Hansen).
    pub population: usize,
    /// Largest σ, in [1e-5, 1]. Default 0.2.
    pub sigma_max: f64,
    /// Active CMA (negative weights for the worst λ − μ, [`Cmaes::with_active`]).
    /// Default true (pycma's and the `cmaes` package's default).
    pub active: bool,
    /// Half-width of the search box around the goal's prior command, scaled units, in
    /// [1e-3, 4]: a sample outside z₀ ± `box_width` (per coordinate) is redrawn, at most
    /// [`BOX_DRAWS`] times, then clipped to the box (the `cmaes` package's repair). The
    /// default 4 is wider than F itself (no box).
    pub box_width: f64,
}

/// Draws of a sample before it is clipped to the box ([`CmaesConfig::box_width`]).
pub const BOX_DRAWS: usize = 100;

impl Default for CmaesConfig {
    fn default() -> Self {
        CmaesConfig {
            sigma0: SIGMA0,
            population: 7,
            sigma_max: 0.2,
            active: true,
            box_width: 4.0,
        }
    }
}

/// CMA-ES as a one-sample-per-throw ask/tell optimiser.
#[derive(Debug, Clone)]
pub struct CmaesBlackBox {
    core: Cmaes,
    batch: Vec<(Vec<f64>, f64)>,
    centre: [f64; 3],
    box_width: f64,
    asked: [f64; 3],
}

impl CmaesBlackBox {
    /// From `z0` with `config`.
    pub fn with_config(z0: &[f64; 3], config: CmaesConfig, _feasible: &Feasible) -> Self {
        CmaesBlackBox {
            core: Cmaes::with_population(z0, config.sigma0, config.population)
                .with_sigma_bounds(1e-6, config.sigma_max)
                .with_active(config.active),
            batch: Vec::new(),
            centre: *z0,
            box_width: config.box_width,
            asked: *z0,
        }
    }
}

impl BlackBox for CmaesBlackBox {
    fn ask(&mut self, rng: &mut Rng) -> [f64; 3] {
        let inside = |x: &[f64]| {
            x.iter()
                .zip(&self.centre)
                .all(|(v, c)| (v - c).abs() <= self.box_width)
        };
        let mut x = self.core.sample(rng);
        for _ in 1..BOX_DRAWS {
            if inside(&x) {
                break;
            }
            x = self.core.sample(rng);
        }
        let clip = |i: usize| {
            x[i].clamp(
                self.centre[i] - self.box_width,
                self.centre[i] + self.box_width,
            )
        };
        self.asked = [clip(0), clip(1), clip(2)];
        self.asked
    }

    fn tell(&mut self, _thrown: [f64; 3], loss: f64) {
        // The loss is told for the point asked, not for its projection onto F (`thrown`):
        // the update sees samples of its own N(m, σ²C), so the path length that adapts σ
        // is not shortened by the projection (pycma's BoundTransform and Optuna's
        // CmaEsSampler do the same). Measured on tuning seeds 1000..1255 (budget, σ₀ 0.08,
        // λ 7, active, box 0.2): IQM throws to ε 104.6 → 94.6, final error 1.44 → 1.21 mm;
        // a penalty on ‖asked − thrown‖² (pycma's BoundPenalty) changed neither.
        self.batch.push((self.asked.to_vec(), loss));
        if self.batch.len() == self.core.lambda() {
            self.core.tell(&self.batch);
            self.batch.clear();
        }
    }
}

/// The `cmaes` learner with its defaults.
pub fn cmaes(params: ModelParams) -> ModelFreeLearner<CmaesBlackBox> {
    cmaes_with(params, CmaesConfig::default())
}

/// The `cmaes` learner with `config`.
pub fn cmaes_with(params: ModelParams, config: CmaesConfig) -> ModelFreeLearner<CmaesBlackBox> {
    ModelFreeLearner::new(NAME, params, 0xc3a5, move |z0, f| {
        CmaesBlackBox::with_config(z0, config, f)
    })
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "cmaes";

#[cfg(test)]
mod tests {
    use super::super::common::rng_from_seed;
    use super::*;

    fn minimise(f: impl Fn(&[f64]) -> f64, x0: &[f64], sigma: f64, target: f64) -> (f64, u64) {
        minimise_with(f, Cmaes::new(x0, sigma), target)
    }

    fn minimise_with(f: impl Fn(&[f64]) -> f64, mut es: Cmaes, target: f64) -> (f64, u64) {
        let mut rng = rng_from_seed(42, 1);
        let mut best = f64::INFINITY;
        while es.generation() < 2000 {
            let xs = es.ask(&mut rng);
            let ev: Vec<(Vec<f64>, f64)> = xs
                .into_iter()
                .map(|x| {
                    let v = f(&x);
                    (x, v)
                })
                .collect();
            best = ev.iter().map(|e| e.1).fold(best, f64::min);
            es.tell(&ev);
            if best < target {
                break;
            }
        }
        (best, es.generation())
    }

    #[test]
    fn defaults_match_hansen() {
        let es = Cmaes::new(&[0.0; 3], 1.0);
        assert_eq!(es.lambda(), 7);
        assert_eq!(es.mu(), 3);
        assert!((es.weights.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((es.mu_eff - 2.25482).abs() < 1e-3, "mu_eff {}", es.mu_eff);
        let es10 = Cmaes::new(&[0.0; 10], 1.0);
        assert_eq!(es10.lambda(), 10);
    }

    #[test]
    fn sphere_reaches_1e_10() {
        let (best, gens) = minimise(
            |x| x.iter().map(|v| v * v).sum(),
            &[1.0, -2.0, 0.5],
            0.5,
            1e-10,
        );
        assert!(best < 1e-10, "best {best} after {gens} generations");
        assert!(gens < 300, "{gens} generations");
    }

    #[test]
    fn ellipsoid_reaches_1e_10() {
        let f = |x: &[f64]| {
            x.iter()
                .enumerate()
                .map(|(i, v)| 1e6f64.powf(i as f64 / 2.0) * v * v)
                .sum()
        };
        let (best, gens) = minimise(f, &[1.0, 1.0, 1.0], 0.5, 1e-10);
        assert!(best < 1e-10, "best {best} after {gens} generations");
        assert!(gens < 600, "{gens} generations");
    }

    /// Hansen 2016 eq. 53 for n = 3, λ = 7: the raw negative weights ln 4 − ln i, i = 4..7,
    /// give μ_eff⁻ = 2.677 and α_μeff⁻ = 1 + 2μ_eff⁻/(μ_eff + 2) = 2.258, the least of the three
    /// bounds (α_μ⁻ = 2.88, α_posdef⁻ = 5.55), so the negative weights sum to −2.258; the
    /// middle sample (i = 4, w' = 0) gets weight 0.
    #[test]
    fn active_weights_follow_hansen() {
        let es = Cmaes::new(&[0.0; 3], 1.0).with_active(true);
        assert_eq!(es.negative_weights.len(), 4);
        assert_eq!(es.negative_weights[0], 0.0);
        assert!(es.negative_weights[1..].iter().all(|w| *w < 0.0));
        let alpha_mu = 1.0 + es.c_1 / es.c_mu;
        let alpha_posdef = (1.0 - es.c_1 - es.c_mu) / (3.0 * es.c_mu);
        assert!((alpha_mu - 2.881).abs() < 1e-3, "α_μ⁻ {alpha_mu}");
        assert!(
            (alpha_posdef - 5.545).abs() < 1e-3,
            "α_posdef⁻ {alpha_posdef}"
        );
        let sum: f64 = es.negative_weights.iter().sum();
        assert!((sum + 2.258).abs() < 1e-3, "sum {sum}");
        // The relative shape is that of the raw weights.
        let ratio = es.negative_weights[3] / es.negative_weights[1];
        assert!((ratio - (7f64 / 4.0).ln() / (5f64 / 4.0).ln()).abs() < 1e-12);
        assert!(
            Cmaes::new(&[0.0; 3], 1.0)
                .with_active(false)
                .negative_weights
                .is_empty()
        );
    }

    /// Active CMA converges where the plain one does, in fewer generations on the
    /// ill-conditioned ellipsoid (it shrinks C along the directions that lost).
    #[test]
    fn active_cma_converges_faster_on_the_ellipsoid() {
        let f = |x: &[f64]| {
            x.iter()
                .enumerate()
                .map(|(i, v)| 1e6f64.powf(i as f64 / 2.0) * v * v)
                .sum()
        };
        let (_, plain) = minimise_with(f, Cmaes::new(&[1.0; 3], 0.5), 1e-10);
        let (best, active) = minimise_with(f, Cmaes::new(&[1.0; 3], 0.5).with_active(true), 1e-10);
        assert!(best < 1e-10, "best {best}");
        assert!(
            active < plain,
            "active {active} vs plain {plain} generations"
        );
        let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum();
        let (best, _) = minimise_with(
            sphere,
            Cmaes::new(&[1.0, -2.0, 0.5], 0.5).with_active(true),
            1e-10,
        );
        assert!(best < 1e-10, "sphere best {best}");
    }

    fn black_box(config: CmaesConfig) -> (CmaesBlackBox, Feasible, [f64; 3]) {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let z0 = super::super::common::Prior::new(p).z_for([1.6, 1.2]);
        (CmaesBlackBox::with_config(&z0, config, &f), f, z0)
    }

    /// Every sample lies in the box around the prior, even with σ far larger than the box.
    #[test]
    fn samples_stay_in_the_box() {
        let config = CmaesConfig {
            sigma0: 0.5,
            sigma_max: 1.0,
            box_width: 0.05,
            ..CmaesConfig::default()
        };
        let (mut bb, _, z0) = black_box(config);
        let mut rng = rng_from_seed(7, 0);
        for _ in 0..500 {
            let x = bb.ask(&mut rng);
            assert!(
                x.iter()
                    .zip(&z0)
                    .all(|(v, c)| (v - c).abs() <= 0.05 + 1e-12),
                "{x:?} outside {z0:?} ± 0.05"
            );
            bb.tell(x, 1.0);
        }
    }

    /// The update is told the loss for the sample asked, not for its projection onto F.
    #[test]
    fn the_update_sees_the_sample_not_its_projection() {
        let config = CmaesConfig {
            sigma0: 0.3,
            sigma_max: 1.0,
            ..CmaesConfig::default()
        };
        let (mut bb, f, z0) = black_box(config);
        let mut rng = rng_from_seed(3, 0);
        let mut outside = 0;
        for _ in 0..config.population - 1 {
            let asked = bb.ask(&mut rng);
            let thrown = f.project_or(&asked, &z0);
            outside += usize::from(thrown != asked);
            bb.tell(thrown, 1.0);
            assert_eq!(bb.batch.last().map(|(x, _)| x.as_slice()), Some(&asked[..]));
        }
        assert!(
            outside > 0,
            "no sample fell outside F: the test shows nothing"
        );
    }

    #[test]
    fn rosenbrock_3d_converges() {
        let f = |x: &[f64]| {
            (0..2)
                .map(|i| 100.0 * (x[i + 1] - x[i] * x[i]).powi(2) + (1.0 - x[i]).powi(2))
                .sum()
        };
        let (best, _) = minimise(f, &[0.0, 0.0, 0.0], 0.5, 1e-10);
        assert!(best < 1e-10, "best {best}");
    }
}
