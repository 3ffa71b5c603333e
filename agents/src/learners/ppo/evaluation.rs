//! The evaluation of a trained `ppo` policy ([`super`]), the protocol of issue 13 that
//! `bindings/examples/sb3_compare.py` applies to SB3's agents: one deterministic throw per
//! goal, each in its own episode, scored by the median and p90 of ‖e‖.

use throwlab_env::vector::MAX_NUM_ENVS;
use throwlab_env::{ACTION_DIM, ArmCommand, EnvConfig, GoalSchedule, OBS_DIM, VecThrowEnv};

use super::action::{ActionMap, policy_observation};
use super::error::PpoError;
use super::net::{obs_tensor, to_vec};
use super::train::TrainedPolicy;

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
    /// Evaluates the policy (see [`PolicyEvaluation`]).
    ///
    /// # Errors
    /// [`PpoError::EvaluationThrows`] unless `throws` is in 1..=[`MAX_NUM_ENVS`] (one
    /// environment per throw).
    pub fn evaluate_random_goals(
        &self,
        throws: usize,
        seed: u64,
    ) -> Result<PolicyEvaluation, PpoError> {
        self.evaluate_schedule(GoalSchedule::random_standard(), throws, seed)
    }

    /// The same evaluation at one goal (m): `throws` first throws at `goal`, each in its
    /// own episode (seeded `seed + i`: its own friction and placement). The zero-shot
    /// first-throw error at, e.g., the paper's goals (issue 13).
    ///
    /// # Errors
    /// [`PpoError::EvaluationThrows`] as [`TrainedPolicy::evaluate_random_goals`];
    /// [`PpoError::Env`] when the env refuses `goal` (not finite, or outside its box).
    pub fn evaluate_at_goal(
        &self,
        goal: [f64; 2],
        throws: usize,
        seed: u64,
    ) -> Result<PolicyEvaluation, PpoError> {
        self.evaluate_schedule(GoalSchedule::Fixed { goal }, throws, seed)
    }

    fn evaluate_schedule(
        &self,
        goals: GoalSchedule,
        throws: usize,
        seed: u64,
    ) -> Result<PolicyEvaluation, PpoError> {
        self.config.validate()?;
        if !(1..=MAX_NUM_ENVS).contains(&throws) {
            return Err(PpoError::EvaluationThrows {
                value: throws,
                max: MAX_NUM_ENVS,
            });
        }
        let env_error = |e| PpoError::Env {
            purpose: "evaluation",
            source: e,
        };
        let mut env_config = EnvConfig::preset(self.config.preset);
        env_config.goals = goals;
        env_config.max_throws = 1;
        let mut venv =
            VecThrowEnv::new(env_config, throws, false).map_err(|e| env_error(e.into()))?;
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
        venv.step(&commands).map_err(env_error)?;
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
        Ok(PolicyEvaluation {
            median_error_mm: quantile_sorted(&errors, 0.5),
            p90_error_mm: quantile_sorted(&errors, 0.9),
            miss_share: misses as f64 / throws as f64,
            outside_actuator_share: outside as f64 / throws as f64,
            throws,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PpoConfig, TORCH_RNG, train};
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

    #[test]
    fn evaluation_is_deterministic_and_counts_every_throw() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let c = PpoConfig {
            updates: 2,
            ..PpoConfig::default()
        };
        let policy = train(c).unwrap();
        let a = policy.evaluate_random_goals(16, 30_000).unwrap();
        let b = policy.evaluate_random_goals(16, 30_000).unwrap();
        assert_eq!(a.throws, 16);
        assert_eq!(a.median_error_mm.to_bits(), b.median_error_mm.to_bits());
        assert_eq!(a.p90_error_mm.to_bits(), b.p90_error_mm.to_bits());
        assert!(a.median_error_mm > 0.0 && a.p90_error_mm >= a.median_error_mm);
        assert!((0.0..=1.0).contains(&a.miss_share));
        assert!((0.0..=1.0).contains(&a.outside_actuator_share));
        let other = policy.evaluate_random_goals(16, 40_000).unwrap();
        assert_ne!(a.median_error_mm.to_bits(), other.median_error_mm.to_bits());
    }

    /// Bad evaluation input is an error naming it, never a panic: no throws, more throws
    /// than a vector env holds (the bound `ppo_compare --eval-throws` uses), a goal the env
    /// refuses.
    #[test]
    fn bad_evaluation_input_is_an_error() {
        let _serial = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
        let policy = train(PpoConfig {
            updates: 0,
            ..PpoConfig::default()
        })
        .unwrap();
        for throws in [0, MAX_NUM_ENVS + 1, 65_536] {
            match policy.evaluate_random_goals(throws, 30_000) {
                Err(PpoError::EvaluationThrows { value, max }) => {
                    assert_eq!((value, max), (throws, MAX_NUM_ENVS))
                }
                other => panic!("{throws}: {other:?}"),
            }
        }
        let e = policy
            .evaluate_at_goal([0.2, 0.35], MAX_NUM_ENVS + 1, 30_000)
            .unwrap_err();
        assert!(e.to_string().contains("1..=4096"), "{e}");
        for goal in [[f64::NAN, 0.3], [0.2, f64::INFINITY], [1e9, 0.3]] {
            match policy.evaluate_at_goal(goal, 4, 30_000) {
                Err(PpoError::Env {
                    purpose: "evaluation",
                    ..
                }) => {}
                other => panic!("{goal:?}: {other:?}"),
            }
        }
        assert_eq!(
            policy
                .evaluate_at_goal([0.2, 0.35], 4, 30_000)
                .unwrap()
                .throws,
            4
        );
    }
}
