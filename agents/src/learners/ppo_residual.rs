//! The model half of `ppo-residual` (issue 14, cargo feature `torch`): the command a
//! residual policy's correction is added to, and the bound of that correction. The
//! policy, its training and the learner are `ppo`'s ([`super::ppo`],
//! [`super::ppo::PpoConfig::residual`]).

use throwlab_env::{ActionBox, ArmCommand};

use super::common::Prior;
use crate::model::ModelParams;

/// The bound of `ppo-residual`'s correction, in half-widths of the action box per
/// component \[ours, measured\]. The corrections `newton-ilc` converges to on the `paper`
/// simulator reach 0.22 of the half-box in α and β and 0.58 in θs over G
/// (`residual_corrections_needed_are_large`); other commands on the same goal's hitting
/// family need less θs. Seed 0, 512 random goals / the paper's first goal (G's corner),
/// 200k training throws unless noted: bound 0.1 42.1 mm (also at 50k: it cuts off the
/// commands that hit), 0.3 21.9 mm at 50k, 0.5 8.5 / 48.8 mm, 1.0 8.6 / 272.7 mm (a
/// full half-box lets the policy's extrapolation at the corner throw anywhere).
pub const RESIDUAL_BOUND: f64 = 0.5;

/// The command a fresh `ppo-residual` policy (mean action 0) throws: the `model-inverse`
/// command of eq. 19 on the nominal model, projected onto F (the prior of `newton-ilc`).
/// One cold inverse solve per new goal; the last goal's command is kept, so a goal thrown
/// at several times in a row is solved once.
#[derive(Debug)]
pub struct ResidualBase {
    prior: Prior,
    last: Option<([f64; 2], [f64; 3])>,
}

impl Default for ResidualBase {
    fn default() -> Self {
        ResidualBase::new(ModelParams::default())
    }
}

impl ResidualBase {
    /// The base on the nominal model `params`.
    pub fn new(params: ModelParams) -> Self {
        ResidualBase {
            prior: Prior::new(params),
            last: None,
        }
    }

    /// The scaled base command z₀(goal) (see [`Prior::solve_z`]).
    fn z(&mut self, goal: [f64; 2]) -> [f64; 3] {
        match self.last {
            Some((g, z)) if g == goal => z,
            _ => {
                let z = self.prior.solve_z(goal);
                self.last = Some((goal, z));
                z
            }
        }
    }

    /// The base command of `goal`.
    pub fn command(&mut self, goal: [f64; 2]) -> ArmCommand {
        let z = self.z(goal);
        self.prior.feasible().to_command(&z)
    }

    /// The command for the policy's raw action `raw` at `goal`: the base command plus
    /// `bound` · clip(raw, −1, 1) half-widths of `action_box` per component (a non-finite
    /// entry counts as 0), projected onto F.
    pub fn corrected(
        &mut self,
        goal: [f64; 2],
        raw: &[f64],
        bound: f64,
        action_box: &ActionBox,
    ) -> ArmCommand {
        let z0 = self.z(goal);
        let f = *self.prior.feasible();
        let base = f.to_command(&z0);
        let u = [base.alpha, base.beta, base.theta_s];
        let mut out = [0.0; 3];
        let ranges = [action_box.alpha, action_box.beta, action_box.theta_s];
        for (i, r) in ranges.iter().enumerate() {
            let x = raw.get(i).copied().filter(|x| x.is_finite()).unwrap_or(0.0);
            out[i] = u[i] + bound * x.clamp(-1.0, 1.0) * 0.5 * (r[1] - r[0]);
        }
        let c = ArmCommand::new(out[0], out[1], out[2]);
        f.safe_command(&f.to_z(&c), &z0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learner::{Learner, ThrowContext, ThrowOutcome};
    use throwlab_env::{EnvConfig, GoalSchedule, NoisePreset};

    /// A zero (or non-finite) correction throws the model's command; any correction, even
    /// one past the bound's clip, lands in F (inside h_M), no farther from the model's
    /// command than the clipped correction asked for (the projection is non-expansive).
    #[test]
    fn residual_commands_start_at_the_model_and_stay_in_f() {
        let p = ModelParams::default();
        let f = crate::learners::common::Feasible::new(&p);
        let action_box = ActionBox::rl();
        let mut base = ResidualBase::new(p);
        for goal in [[0.10, 0.30], [0.175, 0.33], [0.25, 0.36]] {
            let model = base.command(goal);
            let zero = base.corrected(goal, &[0.0; 3], RESIDUAL_BOUND, &action_box);
            assert_eq!(zero, model);
            let nan = base.corrected(goal, &[f64::NAN; 3], RESIDUAL_BOUND, &action_box);
            assert_eq!(nan, model);
            for raw in [[5.0, -5.0, 5.0], [-1.0, 1.0, -1.0], [0.3, 0.2, -0.1]] {
                let c = base.corrected(goal, &raw, 0.2, &action_box);
                assert!(f.contains(&f.to_z(&c), 1e-9), "{c:?} outside F");
                // The projection onto F moves it no farther from the model's command
                // than the clipped correction itself.
                let half = [action_box.alpha, action_box.beta, action_box.theta_s]
                    .map(|r| 0.5 * (r[1] - r[0]));
                let step = |d: usize| 0.2 * raw[d].clamp(-1.0, 1.0) * half[d];
                let wanted = ArmCommand::new(
                    model.alpha + step(0),
                    model.beta + step(1),
                    model.theta_s + step(2),
                );
                let dist = |a: &ArmCommand| {
                    let (za, zm) = (f.to_z(a), f.to_z(&model));
                    (0..3).map(|d| (za[d] - zm[d]).powi(2)).sum::<f64>().sqrt()
                };
                assert!(
                    dist(&c) <= dist(&wanted) + 1e-12,
                    "{raw:?}: {c:?} vs {wanted:?}"
                );
            }
        }
    }

    /// The corrections `ppo-residual` must be able to make: `newton-ilc` on the `paper`
    /// simulator over a 3 × 3 grid of G converges (12 throws) to commands whose α and β
    /// are within the residual bound of the model's command (normalised units of the `rl`
    /// box), and the corrections are large: a bound of 0.1 cuts them off.
    #[test]
    fn residual_corrections_needed_are_large() {
        use throwlab_env::ThrowEnv;
        let p = ModelParams::default();
        let action_box = ActionBox::rl();
        let mut base = ResidualBase::new(p);
        let mut worst = [0.0f64; 3];
        for (k, (x, y)) in [0.11, 0.225, 0.34]
            .into_iter()
            .flat_map(|x| [0.305, 0.36, 0.415].map(|y| (x, y)))
            .enumerate()
        {
            let goal = [x, y];
            let mut cfg = EnvConfig::preset(NoisePreset::Paper);
            cfg.goals = GoalSchedule::Fixed { goal };
            cfg.max_throws = 12;
            let mut env = ThrowEnv::new(cfg).expect("valid env");
            let mut observation = env.reset(Some(k as u64));
            let mut learner = crate::learners::newton_ilc::newton_ilc(p);
            learner.reset(k as u64);
            let mut last = None;
            for i in 0..12 {
                let ctx = ThrowContext {
                    throw_index: i,
                    goal,
                    observation,
                };
                let c = learner.propose(&ctx);
                let step = env.step(c).expect("a valid command");
                observation = step.observation;
                learner.learn(&ThrowOutcome {
                    throw_index: i,
                    goal,
                    command: c,
                    measured_apex: step.report.measured_apex,
                    error: step.report.error,
                });
                last = Some(c);
            }
            let converged = action_box.to_normalized(&last.expect("12 throws"));
            let model = action_box.to_normalized(&base.command(goal));
            for d in 0..3 {
                worst[d] = worst[d].max((converged[d] - model[d]).abs());
            }
        }
        eprintln!("largest correction per component (normalised): {worst:?}");
        assert!(
            worst[..2].iter().all(|&w| w <= RESIDUAL_BOUND),
            "α, β corrections {worst:?} need more than the bound {RESIDUAL_BOUND}"
        );
        assert!(
            worst.iter().all(|&w| w > 0.1),
            "corrections {worst:?}: a bound of 0.1 would do"
        );
    }
}
