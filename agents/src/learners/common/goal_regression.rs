//! Regression over goal space: the features of a goal ([`GoalFeatures`]), the ridge
//! regression the transfer learners carry their per-goal estimates with
//! ([`ridge_over_goals`], [`GoalEstimates`]) and the norm clamp of what they carry
//! ([`clamp_norm`]).

/// Features φ(g) of a goal g = (x, y) for the transfer learners' regressions over goal
/// space \[ours\], on ξ = (x − 0.225 m)/0.125 m and η = (y − 0.36 m)/0.06 m (SPEC §7's goal
/// region [0.10, 0.35] × [0.30, 0.42] m, [`throwlab_env::REACHABLE_GOAL_REGION`], which
/// holds today's G, mapped onto [−1, 1]², so every
/// coefficient is in the unit of the target and the ridge penalty treats them alike).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalFeatures {
    /// φ = (1): one value for every goal.
    Constant,
    /// φ = (1, ξ, η): an affine function of the goal.
    Affine,
    /// φ = (1, ξ, η, ξ², ξη, η²).
    Quadratic,
}

impl GoalFeatures {
    /// Number of features.
    pub fn count(self) -> usize {
        match self {
            GoalFeatures::Constant => 1,
            GoalFeatures::Affine => 3,
            GoalFeatures::Quadratic => 6,
        }
    }

    /// φ(goal); the first [`GoalFeatures::count`] entries are used.
    pub fn of(self, goal: [f64; 2]) -> [f64; 6] {
        let [xi, eta] = throwlab_env::REACHABLE_GOAL_REGION.to_unit_square(goal);
        [1.0, xi, eta, xi * xi, xi * eta, eta * eta]
    }
}

/// Ridge regression of a vector over goal space, evaluated at `goal`: the W minimising
/// Σᵢ ‖yᵢ − Wᵀφ(gᵢ)‖² + λ ‖W‖²_F over the `data` (gᵢ, yᵢ), i.e.
/// W = (ΦᵀΦ + λ I)⁻¹ ΦᵀY, and the prediction Wᵀφ(goal). Every coefficient, the constant
/// included, is pulled toward zero, so with few (or no) data the prediction shrinks toward
/// the zero vector: what the base learner assumes at a new goal. `lambda` must be > 0
/// (the settings check it); the zero vector for no data, a non-positive `lambda`,
/// non-finite data or a failed factorisation.
pub fn ridge_over_goals<const D: usize>(
    data: &[([f64; 2], [f64; D])],
    features: GoalFeatures,
    lambda: f64,
    goal: [f64; 2],
) -> [f64; D] {
    let p = features.count();
    let finite = data
        .iter()
        .all(|(g, y)| g.iter().chain(y.iter()).all(|v| v.is_finite()));
    if data.is_empty() || !(lambda > 0.0 && lambda.is_finite()) || !finite {
        return [0.0; D];
    }
    let phi = nalgebra::DMatrix::from_fn(data.len(), p, |i, j| features.of(data[i].0)[j]);
    let y = nalgebra::DMatrix::from_fn(data.len(), D, |i, j| data[i].1[j]);
    let a = phi.transpose() * &phi + nalgebra::DMatrix::identity(p, p) * lambda;
    let b = phi.transpose() * y;
    let Some(chol) = a.cholesky() else {
        return [0.0; D];
    };
    let w = chol.solve(&b);
    let f = features.of(goal);
    let mut out = [0.0; D];
    for (d, o) in out.iter_mut().enumerate() {
        *o = (0..p).map(|j| f[j] * w[(j, d)]).sum();
    }
    if out.iter().all(|v| v.is_finite()) {
        out
    } else {
        [0.0; D]
    }
}

/// The per-goal samples of a transfer regression \[ours\]: after every measured throw at a
/// goal its learner's new estimate (an offset or a command correction) is recorded, and
/// the goal's sample is the mean of the later half of its estimates (the last ⌈n/2⌉ of
/// n): the estimates of a converged goal scatter with the noise of the throw before each,
/// and averaging them keeps one bad throw from moving what is carried to the next goal.
#[derive(Debug, Clone, Default)]
pub struct GoalEstimates<const D: usize> {
    goals: Vec<([f64; 2], Vec<[f64; D]>)>,
}

impl<const D: usize> GoalEstimates<D> {
    /// Forget every goal.
    pub fn clear(&mut self) {
        self.goals.clear();
    }

    /// Records `estimate` for `goal` (non-finite estimates are skipped).
    pub fn record(&mut self, goal: [f64; 2], estimate: [f64; D]) {
        if !estimate.iter().all(|v| v.is_finite()) {
            return;
        }
        match self.goals.iter_mut().find(|(g, _)| *g == goal) {
            Some((_, v)) => v.push(estimate),
            None => self.goals.push((goal, vec![estimate])),
        }
    }

    /// One sample (goal, mean of the later half of its estimates) per goal, in order of
    /// first appearance.
    pub fn samples(&self) -> Vec<([f64; 2], [f64; D])> {
        self.goals
            .iter()
            .filter(|(_, v)| !v.is_empty())
            .map(|(g, v)| {
                let tail = &v[v.len() / 2..];
                let mut m = [0.0; D];
                for e in tail {
                    for (mi, ei) in m.iter_mut().zip(e) {
                        *mi += ei / tail.len() as f64;
                    }
                }
                (*g, m)
            })
            .collect()
    }
}

/// `v` scaled down to Euclidean norm ≤ `max` (unchanged when shorter; zero for a
/// non-finite entry).
pub fn clamp_norm<const D: usize>(v: [f64; D], max: f64) -> [f64; D] {
    if !v.iter().all(|x| x.is_finite()) {
        return [0.0; D];
    }
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > max && n > 0.0 {
        v.map(|x| x * max / n)
    } else {
        v
    }
}
