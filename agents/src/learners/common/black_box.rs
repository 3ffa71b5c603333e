//! The ask/tell black-box minimiser on z ([`BlackBox`]) and the learner that runs one per
//! goal from its prior ([`ModelFreeLearner`]).

use throwlab_env::ArmCommand;

use super::feasible::Feasible;
use super::goal_slots::GoalSlots;
use super::prior::Prior;
use super::{Rng, loss_of, rng_from_seed};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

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
            self.prior.feasible().to_z(&ArmCommand::SPEC_CHECK)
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
