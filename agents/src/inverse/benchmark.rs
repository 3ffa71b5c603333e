//! Benchmark instances of eq. 19 for comparing our SQP with other solvers
//! (`benches/peers/`): realistic warm-started learner updates and our solutions.

use super::{InverseProblem, InverseSettings, InverseSolver, Weights};
use crate::model::{ActuatorMargins, ModelParams, actuator_row_count};
use crate::nlp::SolveStatus;
use rand::{RngCore, SeedableRng};
use rand_xoshiro::SplitMix64;
use serde::{Deserialize, Serialize};

/// One instance of eq. 19 for comparing solvers (see `benches/peers/`): the inputs of a
/// warm-started learner update and our solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InverseInstance {
    /// The virtual goal `(x̂, ŷ)` (m) of this update.
    pub goal: [f64; 2],
    /// The previous command `u_prev = (α, β, θs, t_t)`, the start and the Δu reference.
    pub u_prev: [f64; 4],
    /// Weights of eq. 19.
    pub weights: Weights,
    /// Nominal model.
    pub params: ModelParams,
    /// Margins of the strict inequalities of h_M.
    pub margins: ActuatorMargins,
    /// Whether the τmax and θ̇max rows of h_M are included.
    pub with_actuator_limits: bool,
    /// The variable scale `s` of Δũ = (u − u_prev)/s ([`u_scale`](super::u_scale)).
    pub scale: [f64; 4],
    /// The scale of each h_M row in the order of [`actuator_rows`](crate::model::actuator_rows) (the SQP sees
    /// `row · row_scale`).
    pub row_scale: Vec<f64>,
    /// Our solution `u`.
    pub u: [f64; 4],
    /// Our objective (eq. 19, with the Δu term) at `u`.
    pub objective: f64,
    /// Our SQP status.
    pub status: SolveStatus,
    /// Our SQP iterations.
    pub iterations: u32,
    /// h_T at `u` (m/s²).
    pub h_t: f64,
    /// Largest h_M row at `u` (natural units).
    pub h_m_max: f64,
    /// Median wall time of our warm solve (µs), over 7 repetitions from the same state.
    pub solve_time_us: f64,
}

/// A uniform draw in [lo, hi) from the 53 high bits of a SplitMix64 output.
fn uniform(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

/// `count` realistic warm-started instances of eq. 19 with our solutions, deterministic
/// in `seed`: a goal uniform in [0.10, 0.35] × [0.30, 0.42] m (SPEC §7's G, larger than
/// today's) is solved cold (the
/// learner's first solve), and the virtual goal then moves by up to ±8 mm per axis (a
/// learner update, eq. 18); the instance is the warm solve from the cold command. Every
/// fifth instance drops the actuator-limit rows (the paper's ablation), still warm from
/// the cold command with limits. The paper's weights and the default model are used.
pub fn benchmark_instances(count: usize, seed: u64) -> Vec<InverseInstance> {
    let mut rng = SplitMix64::seed_from_u64(seed ^ 0x5EED_0019);
    let with = InverseSettings::default();
    let without = InverseSettings {
        with_actuator_limits: false,
        ..InverseSettings::default()
    };
    let mut cold_solver = InverseSolver::new(with.clone()).expect("default settings are valid");
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let base = [uniform(&mut rng, 0.10, 0.35), uniform(&mut rng, 0.30, 0.42)];
        let goal = [
            base[0] + uniform(&mut rng, -0.008, 0.008),
            base[1] + uniform(&mut rng, -0.008, 0.008),
        ];
        let settings = if k % 5 == 4 { &without } else { &with };
        let mut solver = InverseSolver::new(settings.clone()).expect("default settings");
        let cold = cold_solver.solve_cold(base);
        let u_prev = cold.u;
        let warm_mult = cold_solver
            .last_multipliers
            .clone()
            .filter(|m| m.ineq.len() == actuator_row_count(settings.with_actuator_limits));
        let mut times = Vec::with_capacity(7);
        let mut sol = None;
        for _ in 0..7 {
            solver.last_multipliers = warm_mult.clone();
            let t0 = std::time::Instant::now();
            let s = solver.solve_warm(goal, u_prev);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            sol = Some(s);
        }
        times.sort_by(f64::total_cmp);
        let sol = sol.expect("seven solves");
        let prob = InverseProblem::new(settings, goal, Some(u_prev));
        out.push(InverseInstance {
            goal,
            u_prev,
            weights: settings.weights,
            params: settings.params,
            margins: settings.margins,
            with_actuator_limits: settings.with_actuator_limits,
            scale: prob.scale,
            row_scale: prob.row_scale[..actuator_row_count(settings.with_actuator_limits)].to_vec(),
            u: sol.u,
            objective: sol.objective,
            status: sol.status,
            iterations: sol.iterations,
            h_t: sol.h_t,
            h_m_max: sol.h_m_max,
            solve_time_us: times[times.len() / 2],
        });
    }
    out
}
