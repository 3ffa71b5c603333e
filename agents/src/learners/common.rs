//! Shared machinery of the gradient and policy learners (SPEC §10) \[ours\]:
//!
//! * **Scaled command** `z = (α/4000, β/(τmax/I), θs/(π/2))`, the first three entries of
//!   the scale s of SPEC §9. Every learner but the virtual-goal family works on z.
//! * **Feasible set** F: the command domain with the margins of
//!   [`crate::model::ActuatorMargins`] (α ≤ −1, β ≥ 1, −π/2 + 10⁻³ ≤ θs ≤ −10⁻³), a floor
//!   α ≥ −40 000 rad/s³ \[ours\], and the actuator rows of h_M: β ≤ τmax/I [eq. 12] and
//!   α + τmax β/(2 θ̇max I) ≤ 0 [eq. 14]. Every command a learner throws is the Euclidean
//!   projection (on z) of what it asked for onto F ([`Feasible::project`]), so no learner
//!   commands a non-finite or out-of-domain action, and none violates h_M: the actuator
//!   limits are the robot's data sheet, known to every learner (the same robot for all).
//! * **Prior**: the `model-inverse` command, i.e. the cold inverse solve of eq. 19 for the
//!   real goal ([`Prior`]), cached per goal. All model-free learners start from it.
//! * **Per-goal state** ([`GoalSlots`]): a learner keeps one state per goal it has seen
//!   and resumes it when the goal comes back (as `virtual-goal` does); a new goal starts
//!   from its prior.
//! * **Loss** of a throw: ‖e‖² in m² from the measured apex; a throw without measurement
//!   (or a non-finite error) counts as [`FAILED_LOSS`] = (0.5 m)².
//! * [`BlackBox`] + [`ModelFreeLearner`]: an ask/tell optimiser on z, run per goal.
//! * **Regression over goal space** ([`GoalFeatures`], [`ridge_over_goals`]): what the
//!   transfer learners carry from the goals they have thrown at to a new one.

use nalgebra::{Matrix2x3, Matrix3, SVector, Vector2, Vector3};
use num_dual::{DualSVec64, jacobian};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use throwlab_env::ArmCommand;

use crate::inverse::{InverseSettings, InverseSolver};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::{ActuatorMargins, ModelParams, apex, throwing_condition};

/// The learners' RNG (as the env's).
pub type Rng = Xoshiro256PlusPlus;

/// A learner RNG seeded from the episode seed and a per-learner salt.
pub fn rng_from_seed(seed: u64, salt: u64) -> Rng {
    Rng::seed_from_u64(seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Loss of a throw without measurement, m² \[ours\]: (0.5 m)², far above any measured
/// error in the goal region.
pub const FAILED_LOSS: f64 = 0.25;

/// Loss ‖e‖² (m²) of an outcome; [`FAILED_LOSS`] without a finite measurement.
pub fn loss_of(outcome: &ThrowOutcome) -> f64 {
    match outcome.error {
        Some(e) if e[0].is_finite() && e[1].is_finite() => {
            (e[0] * e[0] + e[1] * e[1]).min(FAILED_LOSS)
        }
        _ => FAILED_LOSS,
    }
}

/// Lowest α a learner commands, rad/s³ \[ours\].
pub const ALPHA_FLOOR: f64 = -40_000.0;

/// The scale of z: (4000 rad/s³, τmax/I, π/2 rad).
pub fn command_scale(p: &ModelParams) -> [f64; 3] {
    [4000.0, p.beta_max(), std::f64::consts::FRAC_PI_2]
}

/// The feasible set F on scaled commands z (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feasible {
    scale: [f64; 3],
    /// zα lower bound.
    a_min: f64,
    /// zβ bounds.
    b_min: f64,
    b_max: f64,
    /// zα ≤ −k zβ (eq. 14 row, scaled).
    k: f64,
    /// zα ≤ a_max (α ≤ −1 margin).
    a_max: f64,
    /// zθ bounds.
    t_min: f64,
    t_max: f64,
}

impl Feasible {
    /// F for the nominal model `p` with the default margins.
    pub fn new(p: &ModelParams) -> Self {
        let m = ActuatorMargins::default();
        let scale = command_scale(p);
        // The eq. 14 row moved inwards by a relative 1e-9 [ours]: a command projected onto
        // it must not land outside by the rounding of z → command (the env's check is
        // exact, boundary included).
        let k = p.actuator_limits().speed_row_slope() * scale[1] / scale[0] * (1.0 + 1e-9);
        Feasible {
            scale,
            a_min: ALPHA_FLOOR / scale[0],
            b_min: m.beta_min / scale[1],
            b_max: 1.0,
            k,
            a_max: m.alpha_max / scale[0],
            t_min: (-std::f64::consts::FRAC_PI_2 + m.theta_s_margin) / scale[2],
            t_max: -m.theta_s_margin / scale[2],
        }
    }

    /// The scale of z.
    pub fn scale(&self) -> [f64; 3] {
        self.scale
    }

    /// z of a command.
    pub fn to_z(&self, c: &ArmCommand) -> [f64; 3] {
        [
            c.alpha / self.scale[0],
            c.beta / self.scale[1],
            c.theta_s / self.scale[2],
        ]
    }

    /// The command of z (no projection).
    pub fn to_command(&self, z: &[f64; 3]) -> ArmCommand {
        ArmCommand::new(
            z[0] * self.scale[0],
            z[1] * self.scale[1],
            z[2] * self.scale[2],
        )
    }

    fn alpha_upper(&self, zb: f64) -> f64 {
        (-self.k * zb).min(self.a_max)
    }

    /// Whether z is in F (to `tol`).
    pub fn contains(&self, z: &[f64; 3], tol: f64) -> bool {
        z.iter().all(|v| v.is_finite())
            && z[1] >= self.b_min - tol
            && z[1] <= self.b_max + tol
            && z[0] >= self.a_min - tol
            && z[0] <= self.alpha_upper(z[1]) + tol
            && z[2] >= self.t_min - tol
            && z[2] <= self.t_max + tol
    }

    /// The Euclidean projection of z onto F; a non-finite entry is replaced by `fallback`'s.
    pub fn project_or(&self, z: &[f64; 3], fallback: &[f64; 3]) -> [f64; 3] {
        let mut z = *z;
        for i in 0..3 {
            if !z[i].is_finite() {
                z[i] = fallback[i];
            }
        }
        self.project(&z)
    }

    /// The Euclidean projection of a finite z onto F (θs separately, (α, β) onto the
    /// quadrilateral of the α-, β- and eq. 14 rows). Non-finite entries go to the middle of
    /// their range.
    pub fn project(&self, z: &[f64; 3]) -> [f64; 3] {
        let fin = |v: f64, d: f64| if v.is_finite() { v.clamp(-1e6, 1e6) } else { d };
        let za = fin(z[0], 0.5 * (self.a_min - self.k));
        let zb = fin(z[1], 0.5 * (self.b_min + self.b_max));
        let zt = fin(z[2], 0.5 * (self.t_min + self.t_max)).clamp(self.t_min, self.t_max);
        let (a, b) = if self.contains(&[za, zb, self.t_max], 0.0) {
            (za, zb)
        } else {
            // Vertices of the (α, β) polygon (convex), counter-clockwise.
            let v = [
                (self.a_min, self.b_min),
                (self.alpha_upper(self.b_min), self.b_min),
                (self.alpha_upper(self.b_max), self.b_max),
                (self.a_min, self.b_max),
            ];
            let mut best = (f64::INFINITY, v[0]);
            for i in 0..4 {
                let (p, q) = (v[i], v[(i + 1) % 4]);
                let d = (q.0 - p.0, q.1 - p.1);
                let len2 = d.0 * d.0 + d.1 * d.1;
                let t = if len2 > 0.0 {
                    (((za - p.0) * d.0 + (zb - p.1) * d.1) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let c = (p.0 + t * d.0, p.1 + t * d.1);
                let dist = (c.0 - za).powi(2) + (c.1 - zb).powi(2);
                if dist < best.0 {
                    best = (dist, c);
                }
            }
            best.1
        };
        // Guard against rounding at the corners.
        let b = b.clamp(self.b_min, self.b_max);
        let a = a.clamp(self.a_min, self.alpha_upper(b));
        [a, b, zt]
    }

    /// The linear rows `a·z ≤ b` of F (for the active-set Newton step).
    pub fn rows(&self) -> [([f64; 3], f64); 7] {
        [
            ([0.0, 1.0, 0.0], self.b_max),
            ([0.0, -1.0, 0.0], -self.b_min),
            ([1.0, self.k, 0.0], 0.0),
            ([1.0, 0.0, 0.0], self.a_max),
            ([-1.0, 0.0, 0.0], -self.a_min),
            ([0.0, 0.0, 1.0], self.t_max),
            ([0.0, 0.0, -1.0], -self.t_min),
        ]
    }

    /// A valid command for z: the projection of z onto F.
    pub fn safe_command(&self, z: &[f64; 3], fallback: &[f64; 3]) -> ArmCommand {
        let p = self.project_or(z, fallback);
        let c = self.to_command(&p);
        if c.validate().is_ok() {
            c
        } else {
            // Unreachable by construction; the paper's check command as a last resort.
            ArmCommand::new(-2400.0, 184.0, -0.1)
        }
    }
}

/// The model apex (m) of scaled command z and its Jacobian ∂f/∂z (m per unit z), with the
/// release time t_t = first root of h_T (implicit differentiation through h_T = 0:
/// dt/dz = −(∂h_T/∂z)/(∂h_T/∂t)). `None` when the model predicts no release.
pub fn model_apex_jacobian(
    p: &ModelParams,
    f: &Feasible,
    z: &[f64; 3],
) -> Option<([f64; 2], Matrix2x3<f64>)> {
    let c = f.to_command(z);
    let t = p.first_release_time(c.alpha, c.beta, c.theta_s)?;
    let u = SVector::from([c.alpha, c.beta, c.theta_s, t]);
    let (vals, jac) = jacobian(
        |v: SVector<DualSVec64<4>, 4>| {
            let uu = [v[0], v[1], v[2], v[3]];
            let a = apex(p, &uu);
            let h = throwing_condition(p, &uu);
            SVector::<DualSVec64<4>, 3>::from([a[0], a[1], h])
        },
        &u,
    );
    let dh_dt = jac[(2, 3)];
    if !(dh_dt.is_finite() && dh_dt.abs() > 1e-12) {
        return None;
    }
    let s = f.scale();
    let mut j = Matrix2x3::zeros();
    for r in 0..2 {
        for col in 0..3 {
            let dt = -jac[(2, col)] / dh_dt;
            j[(r, col)] = (jac[(r, col)] + jac[(r, 3)] * dt) * s[col];
        }
    }
    let a = [vals[0], vals[1]];
    (a[0].is_finite() && a[1].is_finite() && j.iter().all(|v| v.is_finite())).then_some((a, j))
}

/// The minimum-norm Newton step Δz with J Δz = e that keeps z + Δz in F (active set over
/// one row of F at a time; else the projection of the unconstrained step), limited to
/// ‖Δz‖ ≤ `max_step`. `z` must be in F.
pub fn constrained_newton_step(
    j: &Matrix2x3<f64>,
    e: [f64; 2],
    z: &[f64; 3],
    f: &Feasible,
    max_step: f64,
) -> [f64; 3] {
    let ev = Vector2::new(e[0], e[1]);
    let jjt = j * j.transpose();
    let zv = Vector3::from(*z);
    let mut best: Option<Vector3<f64>> = None;
    if let Some(inv) = jjt.try_inverse() {
        let d0 = j.transpose() * inv * ev;
        if f.contains(&(zv + d0).into(), 1e-12) {
            best = Some(d0);
        } else {
            for (a, b) in f.rows() {
                let mut m = Matrix3::zeros();
                for c in 0..3 {
                    m[(0, c)] = j[(0, c)];
                    m[(1, c)] = j[(1, c)];
                    m[(2, c)] = a[c];
                }
                let rhs = Vector3::new(e[0], e[1], b - (a[0] * z[0] + a[1] * z[1] + a[2] * z[2]));
                if let Some(d) = m.lu().solve(&rhs)
                    && f.contains(&(zv + d).into(), 1e-9)
                    && best.is_none_or(|bd| d.norm() < bd.norm())
                {
                    best = Some(d);
                }
            }
            if best.is_none() {
                let p = f.project(&(zv + d0).into());
                best = Some(Vector3::from(p) - zv);
            }
        }
    }
    let mut d = best.unwrap_or_else(Vector3::zeros);
    if !d.iter().all(|v| v.is_finite()) {
        d = Vector3::zeros();
    }
    let n = d.norm();
    if n > max_step {
        d *= max_step / n;
    }
    d.into()
}

/// The `model-inverse` command per goal (cold inverse solve of eq. 19), cached.
#[derive(Debug)]
pub struct Prior {
    solver: InverseSolver,
    feasible: Feasible,
    cache: Vec<([f64; 2], [f64; 3])>,
}

impl Prior {
    /// A prior on the nominal model `params`.
    pub fn new(params: ModelParams) -> Self {
        let settings = InverseSettings {
            params,
            ..InverseSettings::default()
        };
        let solver = InverseSolver::new(settings).expect("default inverse settings are valid");
        Prior {
            solver,
            feasible: Feasible::new(&params),
            cache: Vec::new(),
        }
    }

    /// The feasible set.
    pub fn feasible(&self) -> &Feasible {
        &self.feasible
    }

    /// z of the model-inverse command for `goal`, projected onto F (cached per goal: a
    /// learner meets few goals per episode).
    pub fn z_for(&mut self, goal: [f64; 2]) -> [f64; 3] {
        if let Some((_, z)) = self.cache.iter().find(|(g, _)| *g == goal) {
            return *z;
        }
        let z = self.solve_z(goal);
        self.cache.push((goal, z));
        z
    }

    /// z of the model-inverse command for `goal`, projected onto F, solved afresh (one
    /// cold solve of eq. 19; for callers that meet a new goal at every throw).
    pub fn solve_z(&mut self, goal: [f64; 2]) -> [f64; 3] {
        let s = self.solver.solve_cold(goal);
        let c = ArmCommand::new(s.u[0], s.u[1], s.u[2]);
        let fallback = self.feasible.to_z(&ArmCommand::new(-2400.0, 184.0, -0.1));
        self.feasible.project_or(&self.feasible.to_z(&c), &fallback)
    }
}

/// One state per goal seen (exact match of the goal), most recent first use order kept.
pub struct GoalSlots<T> {
    slots: Vec<([f64; 2], T)>,
}

impl<T> Default for GoalSlots<T> {
    fn default() -> Self {
        GoalSlots { slots: Vec::new() }
    }
}

impl<T> GoalSlots<T> {
    /// Forget every goal.
    pub fn clear(&mut self) {
        self.slots.clear();
    }

    /// The state of `goal`, created by `make` when the goal is new.
    pub fn get_or_insert_with(&mut self, goal: [f64; 2], make: impl FnOnce() -> T) -> &mut T {
        let i = match self.slots.iter().position(|(g, _)| *g == goal) {
            Some(i) => i,
            None => {
                self.slots.push((goal, make()));
                self.slots.len() - 1
            }
        };
        &mut self.slots[i].1
    }

    /// Whether `goal` has a state.
    pub fn contains(&self, goal: [f64; 2]) -> bool {
        self.slots.iter().any(|(g, _)| *g == goal)
    }

    /// Every (goal, state), in order of first appearance.
    pub fn iter(&self) -> impl Iterator<Item = &([f64; 2], T)> {
        self.slots.iter()
    }

    /// The state of `goal`, if seen.
    pub fn get_mut(&mut self, goal: [f64; 2]) -> Option<&mut T> {
        self.slots
            .iter_mut()
            .find(|(g, _)| *g == goal)
            .map(|(_, t)| t)
    }
}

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

/// An ask/tell black-box minimiser on z ∈ R³ (one per goal).
pub trait BlackBox: Send {
    /// The next point to evaluate (one throw). May lie outside F: it is projected.
    fn ask(&mut self, rng: &mut Rng) -> [f64; 3];
    /// The loss of the point last asked for; `thrown` is its projection onto F.
    fn tell(&mut self, thrown: [f64; 3], loss: f64);
}

/// Builds an optimiser backend from a starting point and the feasible set.
type MakeBackend<B> = Box<dyn Fn(&[f64; 3], &Feasible) -> B + Send>;

/// A model-free learner: a [`BlackBox`] per goal, started at the goal's prior.
pub struct ModelFreeLearner<B: BlackBox> {
    name: String,
    params: ModelParams,
    prior: Prior,
    make: MakeBackend<B>,
    slots: GoalSlots<(B, [f64; 3])>,
    rng: Rng,
    salt: u64,
    pending: Option<([f64; 2], [f64; 3])>,
}

impl<B: BlackBox> ModelFreeLearner<B> {
    /// A learner called `name` whose optimiser for a goal is `make(prior z, F)`.
    pub fn new(
        name: &str,
        params: ModelParams,
        salt: u64,
        make: impl Fn(&[f64; 3], &Feasible) -> B + Send + 'static,
    ) -> Self {
        ModelFreeLearner {
            name: name.to_owned(),
            params,
            prior: Prior::new(params),
            make: Box::new(make),
            slots: GoalSlots::default(),
            rng: rng_from_seed(0, salt),
            salt,
            pending: None,
        }
    }

    /// The nominal model.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }
}

impl<B: BlackBox> Learner for ModelFreeLearner<B> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.slots.clear();
        self.rng = rng_from_seed(seed, self.salt);
        self.pending = None;
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let goal = context.goal;
        let z0 = if goal[0].is_finite() && goal[1].is_finite() {
            self.prior.z_for(goal)
        } else {
            self.prior
                .feasible()
                .to_z(&ArmCommand::new(-2400.0, 184.0, -0.1))
        };
        let f = *self.prior.feasible();
        let make = &self.make;
        let (bb, _) = self.slots.get_or_insert_with(goal, || (make(&z0, &f), z0));
        let asked = bb.ask(&mut self.rng);
        let thrown = f.project_or(&asked, &z0);
        self.pending = Some((goal, thrown));
        f.safe_command(&thrown, &z0)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        let Some((goal, thrown)) = self.pending.take() else {
            return;
        };
        let loss = loss_of(outcome);
        if let Some((bb, _)) = self.slots.get_mut(goal) {
            bb.tell(thrown, loss);
        }
    }
}

/// Test support shared by the learners' unit tests: one throw of `learner` at `goal` on
/// a robot whose apex is the nominal model's moved by `bias` (only measured apexes reach
/// the learner, as the runner gives them). Returns ‖e‖, m.
#[cfg(test)]
pub(crate) fn throw_at_biased_model(
    learner: &mut dyn Learner,
    p: &ModelParams,
    throw_index: u32,
    goal: [f64; 2],
    bias: impl Fn([f64; 2]) -> [f64; 2],
) -> f64 {
    let ctx = ThrowContext {
        throw_index,
        goal,
        observation: [0.0; throwlab_env::env::OBS_DIM],
    };
    let c = learner.propose(&ctx);
    assert!(c.validate().is_ok());
    let a = p
        .model_apex_of_command(c.alpha, c.beta, c.theta_s)
        .expect("apex");
    let y = bias(a);
    let e = [goal[0] - y[0], goal[1] - y[1]];
    learner.learn(&ThrowOutcome {
        throw_index,
        goal,
        command: c,
        measured_apex: Some(y),
        error: Some(e),
    });
    e[0].hypot(e[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression (cem on `budget` threw 2 commands outside h_M): a command projected onto
    /// the eq. 14 row must be admitted by the env's exact check after z → command.
    #[test]
    fn projected_commands_are_inside_the_actuator_region_after_rounding() {
        use rand::Rng as _;
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let limits = p.actuator_limits();
        let mut rng = rng_from_seed(7, 1);
        for _ in 0..20_000 {
            let z = [
                rng.random_range(-3.0..0.5),
                rng.random_range(0.0..1.5),
                rng.random_range(-1.2..0.2),
            ];
            let c = f.to_command(&f.project(&z));
            assert!(limits.admits(&c), "{z:?} -> {c:?}");
        }
    }

    #[test]
    fn projection_lands_in_domain() {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        for z in [
            [1.0, 2.0, 0.5],
            [-100.0, -3.0, -7.0],
            [f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            [-0.6, 1.2, -0.06],
            [-0.0001, 0.5, -0.5],
        ] {
            let q = f.project(&z);
            assert!(f.contains(&q, 1e-12), "{z:?} -> {q:?}");
            let c = f.to_command(&q);
            assert!(c.validate().is_ok(), "{c:?}");
            let mut rows = [0.0; 8];
            let t = 0.01;
            crate::model::actuator_rows(
                &p,
                &ActuatorMargins::default(),
                true,
                &[c.alpha, c.beta, c.theta_s, t],
                &mut rows,
            );
            assert!(rows[..6].iter().all(|r| *r <= 1e-9), "{rows:?}");
        }
        // Inside points are fixed.
        let z = [-0.6, 0.7, -0.06];
        assert_eq!(f.project(&z), z);
    }

    #[test]
    fn jacobian_matches_differences() {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let z = f.to_z(&ArmCommand::new(-2400.0, 184.0, -0.1));
        let (a, j) = model_apex_jacobian(&p, &f, &z).expect("release");
        let apex_of = |z: &[f64; 3]| {
            let c = f.to_command(z);
            p.model_apex_of_command(c.alpha, c.beta, c.theta_s)
                .expect("apex")
        };
        assert!((a[0] - apex_of(&z)[0]).abs() < 1e-12);
        for col in 0..3 {
            let h = 1e-6;
            let (mut up, mut dn) = (z, z);
            up[col] += h;
            dn[col] -= h;
            for r in 0..2 {
                let fd = (apex_of(&up)[r] - apex_of(&dn)[r]) / (2.0 * h);
                assert!(
                    (fd - j[(r, col)]).abs() < 1e-4 * (1.0 + fd.abs()),
                    "({r},{col}) {fd} vs {}",
                    j[(r, col)]
                );
            }
        }
    }

    #[test]
    fn ridge_recovers_an_affine_offset_and_shrinks_toward_zero() {
        let truth = |g: [f64; 2]| [0.01 + 0.2 * (g[0] - 0.2), -0.03 + 0.1 * (g[1] - 0.35)];
        let goals = [[0.12, 0.31], [0.23, 0.31], [0.175, 0.35]];
        let data: Vec<_> = goals.iter().map(|g| (*g, truth(*g))).collect();
        let at = [0.30, 0.41];
        let exact = ridge_over_goals(&data, GoalFeatures::Affine, 1e-9, at);
        assert!((exact[0] - truth(at)[0]).abs() < 1e-6 && (exact[1] - truth(at)[1]).abs() < 1e-6);
        // More ridge: the prediction shrinks toward zero, never past it.
        let strong = ridge_over_goals(&data, GoalFeatures::Affine, 1e3, at);
        assert!(strong[1].abs() < exact[1].abs() && strong[1] * exact[1] >= 0.0);
        // No data, or bad input: the zero offset.
        assert_eq!(
            ridge_over_goals::<2>(&[], GoalFeatures::Affine, 0.1, at),
            [0.0; 2]
        );
        assert_eq!(
            ridge_over_goals(&data, GoalFeatures::Affine, 0.0, at),
            [0.0; 2]
        );
        let bad = vec![([f64::NAN, 0.3], [0.0, 0.0])];
        assert_eq!(
            ridge_over_goals(&bad, GoalFeatures::Quadratic, 0.1, at),
            [0.0; 2]
        );
        // One goal, constant features: the offset shrunk by n/(n + λ).
        let one = vec![([0.2, 0.35], [0.02, 0.0])];
        let c = ridge_over_goals(&one, GoalFeatures::Constant, 1.0, at);
        assert!((c[0] - 0.01).abs() < 1e-15);
        assert_eq!(clamp_norm([3.0, 4.0], 1.0), [0.6, 0.8]);
        let mut est = GoalEstimates::<1>::default();
        for v in [10.0, 1.0, 2.0, 3.0, f64::NAN] {
            est.record([0.2, 0.3], [v]);
        }
        est.record([0.1, 0.3], [5.0]);
        assert_eq!(
            est.samples(),
            vec![([0.2, 0.3], [2.5]), ([0.1, 0.3], [5.0])]
        );
        assert_eq!(clamp_norm([f64::NAN, 4.0], 1.0), [0.0, 0.0]);
    }

    #[test]
    fn newton_step_respects_rows() {
        let p = ModelParams::default();
        let f = Feasible::new(&p);
        let z = [-0.7, 1.0, -0.06];
        let (_, j) = model_apex_jacobian(&p, &f, &z).expect("release");
        let d = constrained_newton_step(&j, [0.02, 0.03], &z, &f, 0.1);
        let zn = [z[0] + d[0], z[1] + d[1], z[2] + d[2]];
        assert!(f.contains(&zn, 1e-9));
        assert!((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() <= 0.1 + 1e-12);
    }
}
