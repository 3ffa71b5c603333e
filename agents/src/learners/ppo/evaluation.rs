//! The evaluation of a trained `ppo` policy ([`super`]), the protocol of issue 13 that
//! `bindings/examples/sb3_compare.py` applies to SB3's agents: one deterministic throw per
//! goal, each in its own episode, scored by the median and p90 of ‖e‖.

use throwlab_env::{ACTION_DIM, ArmCommand, EnvConfig, GoalSchedule, OBS_DIM, VecThrowEnv};

use super::{ActionMap, TrainedPolicy, obs_tensor, policy_observation, to_vec};

/// The evaluation of issue 13, as `bindings/examples/sb3_zoo.py` makes it for SB3: one
/// deterministic throw (the policy's mean action) at each of `throws` goals drawn
/// uniformly in G by environments seeded `seed + i`, on the training preset.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyEvaluation {
    /// Median ‖e‖, mm (an unmeasured throw counts as an infinite error).
    pub median_error_mm: f64,
    /// 90th percentile of ‖e‖, mm (linear interpolation, as numpy's default).
    pub p90_error_mm: f64,
    /// Share of throws without a measured apex.
    pub miss_share: f64,
    /// Share of commands outside the actuator region h_M [paper, eq. 12–14].
    pub outside_actuator_share: f64,
    /// Evaluation throws.
    pub throws: usize,
}

/// The q-quantile (0..=1) of sorted values, linear interpolation between order statistics.
fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let (a, b) = (sorted[lo], sorted[hi]);
    if lo == hi || a == b {
        a
    } else {
        a + (b - a) * (pos - lo as f64)
    }
}

impl TrainedPolicy {
    /// Evaluates the policy (see [`PolicyEvaluation`]); `throws` ≥ 1.
    pub fn evaluate_random_goals(&self, throws: usize, seed: u64) -> PolicyEvaluation {
        self.evaluate_schedule(GoalSchedule::random_standard(), throws, seed)
    }

    /// The same evaluation at one goal (m): `throws` first throws at `goal`, each in its
    /// own episode (seeded `seed + i`: its own friction and placement). The zero-shot
    /// first-throw error at, e.g., the paper's goals (issue 13).
    pub fn evaluate_at_goal(&self, goal: [f64; 2], throws: usize, seed: u64) -> PolicyEvaluation {
        self.evaluate_schedule(GoalSchedule::Fixed { goal }, throws, seed)
    }

    fn evaluate_schedule(&self, goals: GoalSchedule, throws: usize, seed: u64) -> PolicyEvaluation {
        let throws = throws.max(1);
        let mut env_config = EnvConfig::preset(self.config.preset);
        env_config.goals = goals;
        env_config.max_throws = 1;
        let mut venv = VecThrowEnv::new(env_config, throws, false).expect("valid evaluation env");
        venv.reset(Some(seed));
        let obs: Vec<f64> = venv
            .observations()
            .chunks(OBS_DIM)
            .flat_map(|o| policy_observation(o, &self.config))
            .collect();
        let mean = to_vec(&tch::no_grad(|| self.net.mean(&obs_tensor(&obs))));
        let mut map = ActionMap::new(&self.config, self.action_box);
        let commands: Vec<ArmCommand> = (0..throws)
            .map(|i| {
                let goal = venv.env(i).map(|e| e.goal()).unwrap_or([0.2, 0.35]);
                map.command(goal, &mean[i * ACTION_DIM..(i + 1) * ACTION_DIM])
            })
            .collect();
        venv.step(&commands)
            .expect("commands in the box (or in F) are valid");
        let mut errors = Vec::with_capacity(throws);
        let mut outside = 0usize;
        let mut misses = 0usize;
        for report in venv.reports().iter() {
            match report {
                Some(r) => {
                    if r.outside_actuator_region {
                        outside += 1;
                    }
                    match r.error.map(|e| 1000.0 * e[0].hypot(e[1])) {
                        Some(e) if e.is_finite() => errors.push(e),
                        _ => {
                            misses += 1;
                            errors.push(f64::INFINITY);
                        }
                    }
                }
                None => {
                    misses += 1;
                    errors.push(f64::INFINITY);
                }
            }
        }
        errors.sort_by(f64::total_cmp);
        PolicyEvaluation {
            median_error_mm: quantile_sorted(&errors, 0.5),
            p90_error_mm: quantile_sorted(&errors, 0.9),
            miss_share: misses as f64 / throws as f64,
            outside_actuator_share: outside as f64 / throws as f64,
            throws,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy_and_keep_infinite_misses() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile_sorted(&v, 0.5), 2.5);
        assert!((quantile_sorted(&v, 0.9) - 3.7).abs() < 1e-12);
        let with_miss = [1.0, 2.0, f64::INFINITY];
        assert_eq!(quantile_sorted(&with_miss, 0.5), 2.0);
        assert_eq!(quantile_sorted(&with_miss, 1.0), f64::INFINITY);
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }
}
