//! `secant-ilc`: model-free task-level Newton on a secant Jacobian of the measured 2-d
//! apex (SPEC §10, class `model-free`).
//!
//! References: task-level learning by Newton steps on a Jacobian estimated from the task
//! itself (Aboaf, Drucker & Atkeson, *Task-level robot learning: juggling a tennis ball
//! more accurately*, ICRA 1989); finite-difference Jacobians and Broyden's good update
//! (C. G. Broyden, Math. Comp. 19, 1965; Dennis & Schnabel, *Numerical Methods for
//! Unconstrained Optimization and Nonlinear Equations*, 1983, ch. 8); trust-region
//! Gauss–Newton steps inside linear constraints (Nocedal & Wright, *Numerical
//! Optimization*, 2006, ch. 4, 10, 16). No throwing model is used: the learner knows only
//! the actuator rows h_M (the robot's data sheet, known to every learner) and starts,
//! like every model-free learner, at the goal's `model-inverse` command.
//!
//! On the scaled command z = (α/4000, β/(τmax/I), θs/(π/2)) and the measured apex y:
//!
//! 1. **Probe** (at a goal when the learner has no Jacobian): throw the base command z₀,
//!    then z₀ + h eᵢ for the probed coordinates i (all three, or two of them: the apex is
//!    2-d, so two columns make the step's system square and save a throw; which ones is a
//!    setting), one at a time, each in the direction of the step the learner's carried
//!    Jacobian would take (+ without one); a probe that would leave F goes the other way,
//!    so every probe stays inside h_M. The columns
//!    Jᵢ = (yᵢ − y₀)/(±h) are the forward-difference Jacobian. `probe_size` h is chosen
//!    against the apex noise (~1–2 mm per throw): large enough that a probe moves the apex
//!    by many noise widths, small enough that the difference stays local.
//! 2. **Step**: from the best measured throw of the probe (or the last accepted throw),
//!    the constrained Gauss–Newton step of [`super::trust_region`] with r = k e inside F
//!    and ‖Δz‖ ≤ the trust radius (at most `max_step`), anchored at the goal's start
//!    command (of the one-parameter family of commands that hit the goal, the step heads
//!    for the one nearest the start).
//! 3. **Broyden's good update** after every measured throw, from the previous measured
//!    throw at the goal: J₊ = J + (Δy − JΔz)Δzᵀ/‖Δz‖², skipped when ‖Δz‖ < `min_update`
//!    (a secant through apex noise would wreck J).
//! 4. **A step fails** when its throw is not measured, or its error exceeds the error it
//!    started from by more than `accept_margin` (a margin of noise widths: near ε, errors
//!    are noise and a plain "worse" test would reject every step). A failed step halves
//!    the trust radius and steps again from the best measured command; after
//!    `max_failures` failed steps in a row the learner probes anew around the best
//!    command, from a fresh throw of it and with probes no longer than the trust radius
//!    (where the apex is nonlinear at the scale of the old probe). An accepted step resets
//!    the count and doubles the radius, up to `max_step`. A command thrown again replaces
//!    its own record as the best (one lucky throw is not the best for ever).
//! 5. **Goals**: the Jacobian is the learner's, not the goal's: at a new goal it steps
//!    with the carried Jacobian at once (no probes), which is what makes the paper's goal
//!    switch cheap. Its first throw there is the goal's start command moved by half the
//!    correction the last goal needed (`carry_correction`; the start commands of nearby
//!    goals miss alike, and carrying half of it was measured best). Measured on `paper`, tuning seeds
//!    1000–1031, and dropped: starting a new goal with a secant step from the previous
//!    goal's best throw (second goal: median 13–14.5 throws to ε, not 5); probing anew at
//!    every new goal (median 5, mean 5.03 against 4.97); a cross-goal Broyden update from
//!    the last throw at the previous goal (median 7). Each goal keeps its own command and
//!    resumes it when the goal comes back.
//!
//! Defaults \[ours\]: the fields of [`SecantIlcSettings`], the values `throwlab tune` chose
//! on seeds 1000–1031 of `budget` (256 trials; `eval/tuned/budget/secant-ilc.toml` and its
//! trials CSV hold the search), so every scenario runs the tuned learner; the tuning also
//! chose the design of probing two axes (α, θs) instead of three. Deterministic (no
//! randomness).

use nalgebra::{Matrix2x3, Matrix3};
use serde::{Deserialize, Serialize};
use throwlab_env::ArmCommand;

use super::common::{Feasible, GoalSlots, Prior};
use super::newton_ilc::broyden_update;
use super::settings_error::{SettingsError, check_range as check};
use super::trust_region::{StepProblem, StepStatus, trust_region_step};
use crate::learner::{Learner, ThrowContext, ThrowOutcome};
use crate::model::ModelParams;

/// Settings of `secant-ilc` (TOML table `[secant-ilc]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SecantIlcSettings {
    /// Probe size h per coordinate of z, scaled units, in [1e-4, 0.2]. Default 0.0468
    /// (about 190 rad/s³ or 0.073 rad: 30–60 mm of apex, 20–40 noise widths).
    pub probe_size: f64,
    /// Step gain k (the step asks J Δz = k e), in [0.05, 1.5]. Default 0.797.
    pub gain: f64,
    /// Largest step ‖Δz‖ (the trust radius after an accepted step), scaled units, in
    /// [1e-4, 1]. Default 0.195.
    pub max_step: f64,
    /// Smallest ‖Δz‖ that updates J by Broyden's rule, scaled units, in [0, 0.1].
    /// Default 0.00555 (a step that moves the apex by several noise widths).
    pub min_update: f64,
    /// How much worse than its start a step's error may be and still be accepted, m, in
    /// [0, 0.1]. Default 0.00418 (about two noise widths).
    pub accept_margin: f64,
    /// Failed steps in a row before probing again, in [1, 16]. Default 6.
    pub max_failures: u32,
    /// Levenberg–Marquardt damping μ of the step, relative to tr JᵀJ / 3, in [1e-6, 1].
    /// Default 1e-3.
    pub damping: f64,
    /// Probe α (the first coordinate of z). Default true.
    pub probe_alpha: bool,
    /// Probe β. Default false (the tuning probes α and θs: β starts at its bound
    /// τmax/I at most goals of G, where its probe can only go one way).
    pub probe_beta: bool,
    /// Probe θs. Default true. At least two of the three: the apex is 2-d, and two
    /// probed columns already make the step's 2 × 2 system square (an unprobed column is
    /// the carried Jacobian's, or zero, and Broyden's update fills it in from the steps).
    pub probe_theta: bool,
    /// Share of the last goal's correction (its best command less its start command)
    /// added to a new goal's start command, in [0, 1]. Default 0.5: chosen on `paper`, seeds
    /// 1000–1031 (second goal, median / mean throws to ε: 0 → 5 / 4.97, 0.25 → 4 / 4.12,
    /// 0.4 → 3 / 3.44, 0.5 → 3 / 3.28, 0.6 → 4 / 3.66, 0.75 → 5 / 5.88, 1 → 4 / 4.38).
    pub carry_correction: f64,
    /// Weight w of the anchor, the goal's start command, against the damping, in
    /// [0, 100]: each step moves w / (1 + w) of the way along the estimated null direction
    /// toward the family member nearest the start ([`super::trust_region`]). Default 0.0341.
    pub anchor_weight: f64,
}

impl Default for SecantIlcSettings {
    fn default() -> Self {
        SecantIlcSettings {
            probe_size: 0.0468,
            gain: 0.797,
            max_step: 0.195,
            min_update: 0.00555,
            accept_margin: 0.00418,
            max_failures: 6,
            damping: 1e-3,
            anchor_weight: 0.0341,
            carry_correction: 0.5,
            probe_alpha: true,
            probe_beta: false,
            probe_theta: true,
        }
    }
}

impl SecantIlcSettings {
    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let l = NAME;
        check(l, "probe_size", self.probe_size, 1e-4, 0.2)?;
        check(l, "gain", self.gain, 0.05, 1.5)?;
        check(l, "max_step", self.max_step, 1e-4, 1.0)?;
        check(l, "min_update", self.min_update, 0.0, 0.1)?;
        check(l, "accept_margin", self.accept_margin, 0.0, 0.1)?;
        check(l, "max_failures", f64::from(self.max_failures), 1.0, 16.0)?;
        check(l, "damping", self.damping, 1e-6, 1.0)?;
        check(l, "anchor_weight", self.anchor_weight, 0.0, 100.0)?;
        check(l, "carry_correction", self.carry_correction, 0.0, 1.0)?;
        if self.probe_axes().iter().filter(|p| **p).count() < 2 {
            return Err(SettingsError::Inconsistent {
                learner: l,
                reason: "probe at least two of probe_alpha, probe_beta, probe_theta: the apex \
                         is 2-d"
                    .into(),
            });
        }
        Ok(())
    }

    /// Which coordinates of z the learner probes.
    pub fn probe_axes(&self) -> [bool; 3] {
        [self.probe_alpha, self.probe_beta, self.probe_theta]
    }
}

/// What the next throw at a goal is for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Throw the base command of a probe (again, when probing anew: a fresh measurement).
    Base,
    /// Throw probe `axis` (0, 1, 2) of `base`, whose apex was `base_apex`, by `step`.
    Probe {
        axis: usize,
        base: [f64; 3],
        base_apex: [f64; 2],
        step: [f64; 3],
        columns: Matrix2x3<f64>,
    },
    /// Throw a step from `from`, whose measured error norm was `from_error` (infinite for
    /// a new goal's start command, which has no measurement yet).
    Step { from: [f64; 3], from_error: f64 },
}

/// The best measured throw at a goal.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Best {
    z: [f64; 3],
    apex: [f64; 2],
    error: f64,
}

#[derive(Debug, Clone)]
struct GoalState {
    /// The goal's start command (the anchor of the steps).
    start: [f64; 3],
    /// The command of the next throw.
    z: [f64; 3],
    phase: Phase,
    /// The last measured throw at this goal: (z, apex).
    last_measured: Option<([f64; 3], [f64; 2])>,
    best: Option<Best>,
    /// Trust radius: halved by a failed step, doubled (up to `max_step`) by an accepted one.
    radius: f64,
    /// Probe size: `probe_size`, or the trust radius when probing anew after failures.
    probe: f64,
    failures: u32,
}

/// The `secant-ilc` learner.
pub struct SecantIlc {
    settings: SecantIlcSettings,
    prior: Prior,
    jacobian: Option<Matrix2x3<f64>>,
    slots: GoalSlots<GoalState>,
    pending: Option<[f64; 2]>,
    /// The best command at the goal last learned from, less that goal's start command.
    last_correction: Option<[f64; 3]>,
}

/// Smallest trust radius and probe, scaled units (below it a probe moves the apex by
/// less than the noise of one throw).
const MIN_RADIUS: f64 = 1e-4;

impl SecantIlc {
    /// A learner on the nominal model `params` (used only for the start command and the
    /// actuator rows) with `settings` (validated).
    pub fn new(params: ModelParams, settings: SecantIlcSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        Ok(SecantIlc {
            settings,
            prior: Prior::new(params),
            jacobian: None,
            slots: GoalSlots::default(),
            pending: None,
            last_correction: None,
        })
    }

    /// The learner's current Jacobian estimate (m per scaled unit), if it has one.
    pub fn jacobian(&self) -> Option<Matrix2x3<f64>> {
        self.jacobian
    }

    /// The probe of `axis` from `base`: `h` along the axis in the direction `sign`, or the
    /// other way where that leaves F (`None` where both do).
    fn probe_step(
        f: &Feasible,
        base: &[f64; 3],
        axis: usize,
        h: f64,
        sign: f64,
    ) -> Option<[f64; 3]> {
        [sign * h, -sign * h].into_iter().find_map(|h| {
            let mut d = [0.0; 3];
            d[axis] = h;
            f.contains(&add(base, &d), 0.0).then_some(d)
        })
    }

    /// The signs of the probes of `base` (measured at `base_apex`): those of the step the
    /// carried Jacobian would take from there (a probe toward the goal's command measures
    /// the secant where the next steps go), else +.
    fn probe_signs(&self, goal: [f64; 2], base: &[f64; 3], base_apex: [f64; 2]) -> [f64; 3] {
        let Some(j) = self.jacobian else {
            return [1.0; 3];
        };
        let s = &self.settings;
        let e = [goal[0] - base_apex[0], goal[1] - base_apex[1]];
        let r = [s.gain * e[0], s.gain * e[1]];
        let f = self.prior.feasible();
        let problem = StepProblem {
            jacobian: &j,
            jacobian_covariance: &Matrix3::zeros(),
            wanted: r,
            from: base,
            anchor: base,
            anchor_weight: 0.0,
            max_step: s.max_step,
            damping: s.damping,
        };
        let (next, status) = trust_region_step(&problem, f);
        if status != StepStatus::Solved {
            return [1.0; 3];
        }
        std::array::from_fn(|i| if next[i] < base[i] { -1.0 } else { 1.0 })
    }

    /// Starts a probe of `base` (measured at `base_apex`) from `axis` on, with the columns
    /// found so far; with no axis left to probe, the Jacobian is `columns` and the learner
    /// steps.
    fn probe_from(
        &mut self,
        state: &mut GoalState,
        goal: [f64; 2],
        axis: usize,
        (base, base_apex): ([f64; 3], [f64; 2]),
        columns: Matrix2x3<f64>,
    ) {
        let f = *self.prior.feasible();
        let probed = self.settings.probe_axes();
        let signs = self.probe_signs(goal, &base, base_apex);
        let mut columns = columns;
        let mut next = None;
        for (a, probe_this) in probed.iter().enumerate().skip(axis) {
            match Self::probe_step(&f, &base, a, state.probe, signs[a]).filter(|_| *probe_this) {
                Some(d) => {
                    next = Some((a, d));
                    break;
                }
                // Not probed: what the learner knew of the column (zero at first).
                None => columns.set_column(a, &self.jacobian.unwrap_or_default().column(a)),
            }
        }
        match next {
            Some((axis, step)) => {
                state.phase = Phase::Probe {
                    axis,
                    base,
                    base_apex,
                    step,
                    columns,
                };
                state.z = add(&base, &step);
            }
            None => {
                self.jacobian = Some(columns);
                let best = state.best.unwrap_or(Best {
                    z: base,
                    apex: base_apex,
                    error: f64::INFINITY,
                });
                self.plan_step(state, goal, best.z, best.apex, &columns);
            }
        }
    }

    /// The next command of a goal: the trust-region step from `from`, measured at `apex`.
    fn plan_step(
        &self,
        state: &mut GoalState,
        goal: [f64; 2],
        from: [f64; 3],
        apex: [f64; 2],
        j: &Matrix2x3<f64>,
    ) {
        let s = &self.settings;
        let f = self.prior.feasible();
        let e = [goal[0] - apex[0], goal[1] - apex[1]];
        let r = [s.gain * e[0], s.gain * e[1]];
        let problem = StepProblem {
            jacobian: j,
            jacobian_covariance: &Matrix3::zeros(),
            wanted: r,
            from: &from,
            anchor: &state.start,
            anchor_weight: s.anchor_weight,
            max_step: state.radius,
            damping: s.damping,
        };
        let (next, status) = trust_region_step(&problem, f);
        if status == StepStatus::Solved {
            state.z = next;
            state.phase = Phase::Step {
                from,
                from_error: e[0].hypot(e[1]),
            };
        } else {
            // No step could be found: probe anew around the start of the step.
            state.z = from;
            state.phase = Phase::Base;
        }
    }
}

fn add(z: &[f64; 3], d: &[f64; 3]) -> [f64; 3] {
    [z[0] + d[0], z[1] + d[1], z[2] + d[2]]
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Learner for SecantIlc {
    fn name(&self) -> &str {
        NAME
    }

    fn reset(&mut self, _seed: u64) {
        self.slots.clear();
        self.jacobian = None;
        self.pending = None;
        self.last_correction = None;
    }

    fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
        let goal = context.goal;
        let z0 = self.prior.z_for(goal);
        if !self.slots.contains(goal) {
            let s = self.settings;
            let mut state = GoalState {
                start: z0,
                z: z0,
                phase: Phase::Base,
                last_measured: None,
                best: None,
                radius: s.max_step,
                probe: s.probe_size,
                failures: 0,
            };
            if self.jacobian.is_some() {
                // A carried Jacobian: the first throw is the start of a step (its error not
                // yet measured at this goal), at the start command moved by the carried
                // share of the last goal's correction.
                let c = self
                    .last_correction
                    .map_or([0.0; 3], |c| c.map(|v| s.carry_correction * v));
                let from = self.prior.feasible().project(&add(&z0, &c));
                state.z = from;
                state.phase = Phase::Step {
                    from,
                    from_error: f64::INFINITY,
                };
            }
            self.slots.get_or_insert_with(goal, || state);
        }
        self.pending = Some(goal);
        let z = self.slots.get_mut(goal).map_or(z0, |state| state.z);
        self.prior.feasible().safe_command(&z, &z0)
    }

    fn learn(&mut self, outcome: &ThrowOutcome) {
        let Some(goal) = self.pending.take() else {
            return;
        };
        let f = *self.prior.feasible();
        let Some(mut state) = self.slots.get_mut(goal).cloned() else {
            return;
        };
        let thrown = f.project_or(&f.to_z(&outcome.command), &state.z);
        let apex = outcome
            .measured_apex
            .filter(|y| y.iter().all(|v| v.is_finite()));
        let s = self.settings;
        if let Some(y) = apex {
            // Broyden's good update from the previous measured throw at this goal.
            if let (Some(j), Some((zp, yp))) = (self.jacobian, state.last_measured) {
                let dz = [thrown[0] - zp[0], thrown[1] - zp[1], thrown[2] - zp[2]];
                if norm(&dz) >= s.min_update.max(1e-12) {
                    self.jacobian = Some(broyden_update(&j, &dz, &[y[0] - yp[0], y[1] - yp[1]]));
                }
            }
            state.last_measured = Some((thrown, y));
            // The best throw; a command thrown again replaces its own record, so that one
            // lucky throw does not stay the best for ever.
            let error = (goal[0] - y[0]).hypot(goal[1] - y[1]);
            let here = Best {
                z: thrown,
                apex: y,
                error,
            };
            if state.best.is_none_or(|b| b.z == thrown || error < b.error) {
                state.best = Some(here);
            }
        }
        match (state.phase, apex) {
            (Phase::Base, Some(y)) => {
                self.probe_from(&mut state, goal, 0, (thrown, y), Matrix2x3::zeros());
            }
            // The base throw was not measured: throw it again (nothing better is known).
            (Phase::Base, None) => state.z = thrown,
            (
                Phase::Probe {
                    axis,
                    base,
                    base_apex,
                    step,
                    mut columns,
                },
                measured,
            ) => {
                if let Some(y) = measured {
                    let h = step[axis];
                    columns[(0, axis)] = (y[0] - base_apex[0]) / h;
                    columns[(1, axis)] = (y[1] - base_apex[1]) / h;
                } else if let Some(j) = self.jacobian {
                    // A probe without measurement: keep what the learner knew of this
                    // column (nothing better is measurable along it at this size).
                    columns.set_column(axis, &j.column(axis));
                }
                self.probe_from(&mut state, goal, axis + 1, (base, base_apex), columns);
            }
            (Phase::Step { from_error, .. }, measured) => {
                let accepted = measured.zip(state.best).is_some_and(|(y, _)| {
                    let error = (goal[0] - y[0]).hypot(goal[1] - y[1]);
                    !from_error.is_finite() || error <= from_error + s.accept_margin
                });
                match (accepted, measured, self.jacobian) {
                    (true, Some(y), Some(j)) => {
                        state.failures = 0;
                        state.radius = (2.0 * state.radius).min(s.max_step);
                        self.plan_step(&mut state, goal, thrown, y, &j);
                    }
                    (_, _, j) => {
                        state.failures += 1;
                        state.radius = (0.5 * state.radius).max(MIN_RADIUS);
                        match (state.best, j) {
                            (Some(best), Some(j)) if state.failures < s.max_failures => {
                                self.plan_step(&mut state, goal, best.z, best.apex, &j);
                            }
                            (best, _) => {
                                // Probe anew around the best command, at most as far as the
                                // trust radius now reaches, from a fresh throw of it.
                                state.failures = 0;
                                state.probe = state.radius.min(s.probe_size);
                                state.z = best.map_or(state.start, |b| b.z);
                                state.phase = Phase::Base;
                            }
                        }
                    }
                }
            }
        }
        state.z = f.project(&state.z);
        if let Some(b) = state.best {
            self.last_correction = Some(std::array::from_fn(|i| b.z[i] - state.start[i]));
        }
        if let Some(slot) = self.slots.get_mut(goal) {
            *slot = state;
        }
    }
}

/// The `secant-ilc` learner with its reference settings.
pub fn secant_ilc(params: ModelParams) -> SecantIlc {
    SecantIlc::new(params, SecantIlcSettings::default()).expect("reference settings are valid")
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "secant-ilc";

#[cfg(test)]
#[path = "secant_ilc_tests.rs"]
mod tests;
