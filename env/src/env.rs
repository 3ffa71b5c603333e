//! The step API (SPEC §7): one step is one throw.
//!
//! The action box, the observation form and the reward are options
//! ([`EnvConfig::action_box`], [`EnvConfig::observation`], [`EnvConfig::reward`]); their
//! defaults are the reinforcement-learning ones chosen by measurement in issue 13 (the
//! [`spaces`](crate::spaces) module doc gives the ablation) \[ours\]. The tables below
//! give the defaults and, by name, the forms before issue 13.
//!
//! ## Action
//!
//! The raw command u_cmd = (α, β, θs) ([`ArmCommand`]) [paper, eq. 1–6], or a normalised
//! action a ∈ [−1, 1]³ mapped affinely onto the physical box [`ActionBox`] (for RL):
//!
//! | index | field | `"rl"` box (default) \[ours\] | `"wide"` box \[ours\] | unit |
//! |---|---|---|---|---|
//! | 0 | α, jerk | [−4200, −1200] | [−8000, −400] | rad/s³ |
//! | 1 | β, initial acceleration | [120, τmax/I ≈ 243.24] | [20, 400] | rad/s² |
//! | 2 | θs, start angle | [−1.0, −0.001] | [−1.5, −0.02] | rad |
//!
//! The `rl` box covers every command the model inverse [paper, eq. 19] gives for the
//! goals of [0.10, 0.35] × [0.30, 0.42] m (G before issue #10 shrank it to [0.10, 0.25] ×
//! [0.30, 0.36] m) grown by a 2 cm margin, and its β stays
//! within τmax/I [paper, eq. 12]; the speed row of h_M [paper, eq. 14] cuts its corner of
//! small |α| and large β ([`ActionBox::RL`] gives the derivation and why no covering box
//! avoids that corner). The `wide` box is far wider than the actuator: β reaches
//! 400 > τmax/I and the peak speed −β²/(2α) reaches far beyond θ̇max = 4π rad/s. Either way
//! an agent can command what the motor cannot do, and the physics decides (saturation,
//! lag, a bad throw). A non-finite component, or one outside α < 0, β > 0, −π/2 < θs < 0
//! (raw) or [−1, 1] (normalised), is rejected with an [`ActionError`](crate::ActionError)
//! naming the field, and the environment (state and RNG) is unchanged.
//!
//! ## Observation
//!
//! `[f64; 8]` ([`OBS_DIM`]), in one of two forms ([`ObservationMode`]):
//!
//! | index | content | `"scaled"` (default) \[ours\] | `"raw"` |
//! |---|---|---|---|
//! | 0, 1 | goal (x, y) of the next throw | mapped affinely to [−1, 1] over G (a goal outside G maps outside) | m, as the schedule |
//! | 2, 3 | last measured error e = goal − apex [paper, eq. 17] (zero before the first measured throw; a throw without measurement leaves it unchanged) | e/ε, ε = 5 mm \[paper\], clipped to [−20, 20] | m, clipped to [−1, 1] |
//! | 4, 5, 6 | last command, normalised by the action box (zero before the first throw) | clipped to [−1, 1] | clipped to [−1, 1] |
//! | 7 | fraction of the episode used, throws / max_throws | [0, 1] | [0, 1] |
//!
//! ## Reward
//!
//! In one of two forms ([`RewardMode`]):
//!
//! | `reward` | measured throw | throw without measurement |
//! |---|---|---|
//! | `"epsilon"` (default) \[ours\] | −min(‖e‖/ε, `reward_clip`), ε = 5 mm \[paper\] | −`reward_clip` |
//! | `"metres"` | −‖e‖, m | [`NO_MEASUREMENT_REWARD`] = −1 |
//!
//! `reward_clip` defaults to [`REWARD_CLIP`] = 20 (a throw 10 cm off or worse gets −20,
//! as a failed one does). The metre reward is always at hand: [`Step::reward_metres`]
//! (and the report's [`ThrowReport::error_norm`]).
//!
//! ## Starting state
//!
//! `reset(seed)` reseeds the environment's one RNG (Xoshiro256++) when a seed is given,
//! draws the goal if the schedule is random, resets the friction drift and the error and
//! command in the observation to zero. Every throw starts from the arm at rest at θs.
//!
//! ## Episode end
//!
//! Truncated after `max_throws` throws (default 32). The task is continuing, so
//! `terminated` is false, unless `terminate_on_success` is set: then a throw with
//! ‖e‖ ≤ `success_tolerance` (ε = 5 mm \[paper\]) terminates.
//!
//! ## Arguments
//!
//! [`EnvConfig`]: noise preset and physics ([`SimConfig`]), goal schedule, `max_throws`,
//! `terminate_on_success`, `success_tolerance`, `action_box`, `observation`, `reward`,
//! `reward_clip`, `record_trace`.

use rand::Rng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::config::{NoisePreset, SimConfig, bounded, out_of_bounds, positive};
use crate::error::{ConfigError, EnvError};
pub use crate::goals::MAX_THROWS;
use crate::goals::{GOAL_TOLERANCE, GoalSchedule, PAPER_THROWS};
use crate::report::{ThrowReport, ThrowStatus, ThrowTrace};
use crate::simulator::Simulator;
use crate::trajectory::ArmCommand;

pub use crate::spaces::{
    ACTION_BOX_MAX_ALPHA, ACTION_BOX_MAX_BETA, ActionBox, MAX_REWARD_CLIP, NO_MEASUREMENT_REWARD,
    ObservationMode, REWARD_CLIP, RewardMode,
};

/// Length of the observation vector.
pub const OBS_DIM: usize = 8;
/// Length of the action vector.
pub const ACTION_DIM: usize = 3;
/// The observation (layout in the module doc).
pub type Observation = [f64; OBS_DIM];
/// Everything an environment is built from. `Default` is the paper's experiment: `paper`
/// preset, the paper's goal switch, 32 throws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// The preset `sim` was built from (a TOML file's `preset` picks the base that its
    /// other fields then override). Default `paper`.
    pub preset: NoisePreset,
    /// The simulated world. Default: `SimConfig::preset(preset)`.
    pub sim: SimConfig,
    /// Goals per throw. Default: the paper's switch.
    pub goals: GoalSchedule,
    /// Throws per episode (truncation). Default [`PAPER_THROWS`] = 32 \[paper\].
    /// Bounds \[ours\]: [1, [`MAX_THROWS`] = 10⁶].
    pub max_throws: u32,
    /// End the episode on the first throw with ‖e‖ ≤ `success_tolerance`. Default false.
    pub terminate_on_success: bool,
    /// Goal tolerance ε, m. Default [`GOAL_TOLERANCE`] = 0.005 \[paper\].
    /// Bounds \[ours\]: (0, 1] m.
    pub success_tolerance: f64,
    /// Box of the normalised action: a name (`"rl"`, `"wide"`) or a table. Default
    /// [`ActionBox::RL`] \[ours, issue 13\].
    pub action_box: ActionBox,
    /// Form of the observation: `"scaled"` or `"raw"`. Default
    /// [`ObservationMode::Scaled`] \[ours, issue 13\].
    pub observation: ObservationMode,
    /// Form of the reward: `"epsilon"` or `"metres"`. Default [`RewardMode::Epsilon`]
    /// \[ours, issue 13\].
    pub reward: RewardMode,
    /// Clip of the ε reward, in units of ε (only for `reward = "epsilon"`). Default
    /// [`REWARD_CLIP`] = 20 \[ours\]. Bounds \[ours\]: (0, [`MAX_REWARD_CLIP`] = 10⁶].
    pub reward_clip: f64,
    /// Keep the full trace of the last throw (for rendering). Default false.
    pub record_trace: bool,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig::preset(NoisePreset::Paper)
    }
}

impl EnvConfig {
    /// The paper's experiment under a noise preset.
    pub fn preset(preset: NoisePreset) -> Self {
        EnvConfig {
            preset,
            sim: SimConfig::preset(preset),
            goals: GoalSchedule::paper(),
            max_throws: PAPER_THROWS,
            terminate_on_success: false,
            success_tolerance: GOAL_TOLERANCE,
            action_box: ActionBox::default(),
            observation: ObservationMode::default(),
            reward: RewardMode::default(),
            reward_clip: REWARD_CLIP,
            record_trace: false,
        }
    }

    /// Parses a TOML config. A top-level `preset = "windy"` picks the base configuration;
    /// every other key overrides a field of it (unknown keys are errors).
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let toml_err = |e: &dyn std::fmt::Display| ConfigError::Toml {
            message: e.to_string(),
        };
        let user: toml::Table = text.parse().map_err(|e| toml_err(&e))?;
        let preset = match user.get("preset") {
            None => NoisePreset::Paper,
            Some(toml::Value::String(s)) => s.parse()?,
            Some(other) => {
                return Err(ConfigError::Toml {
                    message: format!("`preset` must be a string, got {other}"),
                });
            }
        };
        let base = toml::Table::try_from(EnvConfig::preset(preset)).map_err(|e| toml_err(&e))?;
        let mut merged = base;
        merge_tables(&mut merged, user, "")?;
        check_named_options(&merged)?;
        let config: EnvConfig = merged.try_into().map_err(|e| toml_err(&e))?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.sim.validate()?;
        self.goals.validate()?;
        if !(1..=MAX_THROWS).contains(&self.max_throws) {
            return Err(out_of_bounds(
                "max_throws",
                f64::from(self.max_throws),
                1.0,
                f64::from(MAX_THROWS),
                "throws",
            ));
        }
        positive("success_tolerance", self.success_tolerance)?;
        bounded("success_tolerance", self.success_tolerance, 0.0, 1.0, "m")?;
        positive("reward_clip", self.reward_clip)?;
        bounded(
            "reward_clip",
            self.reward_clip,
            0.0,
            MAX_REWARD_CLIP,
            "epsilon",
        )?;
        self.action_box.validate()
    }
}

/// Overlays the TOML table `over` onto `base` by the rule of [`EnvConfig::from_toml_str`]:
/// tables that both have merge recursively, except a goal schedule (`goals`), which is
/// replaced whole because its `kind` decides its fields; other values of `over` replace
/// those of `base`. A key whose base value is a table must be given a table
/// ([`ConfigError::NotATable`] otherwise). The Python package layers its keyword arguments
/// with it.
pub fn overlay_toml(base: &mut toml::Table, over: toml::Table) -> Result<(), ConfigError> {
    merge_tables(base, over, "")
}

/// Overlays `over` onto `base`, recursing into tables that both have; other values of
/// `over` replace those of `base`. A key whose base value is a table (`sim`, `sim.motor`,
/// `goals`, ...) must be given a table: serde would accept an array there and fill the
/// fields by position (or take `[]` as "all defaults"), so anything else is a
/// [`ConfigError::NotATable`] naming the key (`prefix` is the dotted path of `base`).
fn merge_tables(
    base: &mut toml::Table,
    over: toml::Table,
    prefix: &str,
) -> Result<(), ConfigError> {
    for (k, v) in over {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        let v = named_action_box(&key, v)?;
        if let Some(b) = base.get_mut(&k) {
            *b = named_action_box(&key, b.clone())?;
        }
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                // A goal schedule is replaced whole: its `kind` decides its fields.
                if k == "goals" {
                    *b = o;
                } else {
                    merge_tables(b, o, &key)?;
                }
            }
            (Some(toml::Value::Table(_)), other) => {
                return Err(ConfigError::NotATable {
                    key,
                    found: value_kind(&other),
                });
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
    Ok(())
}

/// The value of key `key` with a named action box (`action_box = "wide"`) replaced by its
/// table, so that a later partial table overrides the named box's fields; an unknown name
/// is an error naming `action_box`. Other keys and values are returned unchanged.
fn named_action_box(key: &str, v: toml::Value) -> Result<toml::Value, ConfigError> {
    match v {
        toml::Value::String(name) if key == "action_box" => {
            let b = ActionBox::named(&name)?;
            toml::Value::try_from(b).map_err(|e| ConfigError::Toml {
                message: e.to_string(),
            })
        }
        other => Ok(other),
    }
}

/// The named options of a merged config table (`observation`, `reward`): an unknown name
/// is a [`ConfigError::InvalidField`] naming the field (values of another type are left to
/// the deserialiser, whose message names the key).
fn check_named_options(table: &toml::Table) -> Result<(), ConfigError> {
    if let Some(toml::Value::String(s)) = table.get("observation") {
        s.parse::<ObservationMode>()?;
    }
    if let Some(toml::Value::String(s)) = table.get("reward") {
        s.parse::<RewardMode>()?;
    }
    Ok(())
}

/// "an array", "a string", ... for [`ConfigError::NotATable`].
fn value_kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a float",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a datetime",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// The result of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Observation after the throw.
    pub observation: Observation,
    /// The reward in the configured form ([`EnvConfig::reward`]; the module doc's table).
    pub reward: f64,
    /// The episode ended by success (only with `terminate_on_success`).
    pub terminated: bool,
    /// The episode ended by reaching `max_throws`.
    pub truncated: bool,
    /// What happened.
    pub report: ThrowReport,
}

impl Step {
    /// The metre reward of this throw, whatever the configured form: −‖e‖ in m, or
    /// [`NO_MEASUREMENT_REWARD`] = −1 without measurement.
    pub fn reward_metres(&self) -> f64 {
        RewardMode::Metres.reward(self.report.error_norm(), 0.0)
    }
}

/// The throwing environment. See the module doc for its tables.
#[derive(Debug, Clone)]
pub struct ThrowEnv {
    config: EnvConfig,
    sim: Simulator,
    rng: Xoshiro256PlusPlus,
    throws: u32,
    drawn_goal: [f64; 2],
    last_error: [f64; 2],
    last_action: [f64; 3],
    mu_mean: f64,
    active: bool,
    trace: Option<Box<ThrowTrace>>,
}

impl ThrowEnv {
    /// Validates `config` and builds the environment; its RNG is seeded with 0 until the
    /// first `reset(Some(seed))`. Call `reset` before the first `step`.
    pub fn new(config: EnvConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let sim = Simulator::new(config.sim)?;
        let trace = config.record_trace.then(Box::default);
        Ok(ThrowEnv {
            mu_mean: config.sim.friction.mu_nominal,
            sim,
            rng: Xoshiro256PlusPlus::seed_from_u64(0),
            throws: 0,
            drawn_goal: [0.0; 2],
            last_error: [0.0; 2],
            last_action: [0.0; 3],
            active: false,
            trace,
            config,
        })
    }

    /// Starts an episode and returns the first observation. `Some(seed)` reseeds the one
    /// RNG; `None` continues its stream.
    pub fn reset(&mut self, seed: Option<u64>) -> Observation {
        if let Some(seed) = seed {
            self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        }
        if let Some(region) = self.config.goals.region() {
            let u: f64 = self.rng.random();
            let v: f64 = self.rng.random();
            self.drawn_goal = [
                region.x[0] + u * (region.x[1] - region.x[0]),
                region.y[0] + v * (region.y[1] - region.y[0]),
            ];
        }
        self.throws = 0;
        self.last_error = [0.0; 2];
        self.last_action = [0.0; 3];
        self.mu_mean = self.config.sim.friction.mu_nominal;
        self.active = true;
        if let Some(tr) = self.trace.as_deref_mut() {
            tr.clear();
        }
        self.observation()
    }

    /// Throws the raw command `action`.
    pub fn step(&mut self, action: ArmCommand) -> Result<Step, EnvError> {
        self.check_step(&action)?;
        Ok(self.step_unchecked(action))
    }

    /// Throws a normalised action a ∈ [−1, 1]³ (mapped by the action box).
    pub fn step_normalized(&mut self, action: [f64; 3]) -> Result<Step, EnvError> {
        let command = self.config.action_box.to_command(action)?;
        self.step(command)
    }

    /// Throws and records the full trace into `trace` (its buffers are reused).
    pub fn step_traced(
        &mut self,
        action: ArmCommand,
        trace: &mut ThrowTrace,
    ) -> Result<Step, EnvError> {
        self.check_step(&action)?;
        Ok(self.throw(action, Some(trace)))
    }

    /// The checks `step` makes, without stepping.
    pub fn check_step(&self, action: &ArmCommand) -> Result<(), EnvError> {
        if !self.active {
            return Err(EnvError::NeedsReset);
        }
        action.validate()?;
        Ok(())
    }

    /// `step` after `check_step` succeeded.
    pub(crate) fn step_unchecked(&mut self, action: ArmCommand) -> Step {
        match self.trace.take() {
            Some(mut tr) => {
                let s = self.throw(action, Some(&mut tr));
                self.trace = Some(tr);
                s
            }
            None => self.throw(action, None),
        }
    }

    fn throw(&mut self, action: ArmCommand, mut trace: Option<&mut ThrowTrace>) -> Step {
        let goal = self.goal();
        let drift = self.config.sim.friction.mu_drift_std;
        if drift > 0.0 {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let f = &self.config.sim.friction;
            self.mu_mean = (self.mu_mean + drift * n).clamp(f.mu_min, f.mu_max);
        }
        let disturbance = self.sim.draw_disturbance(&mut self.rng, self.mu_mean);
        let mut report = self
            .sim
            .throw(&action, &disturbance, &mut self.rng, trace.as_deref_mut());
        report.goal = goal;
        let mut norm = None;
        let mut success = false;
        if let (ThrowStatus::Measured, Some(apex)) = (report.status, report.measured_apex) {
            let e = [goal[0] - apex[0], goal[1] - apex[1]];
            report.error = Some(e);
            let n = e[0].hypot(e[1]);
            norm = Some(n);
            success = n <= self.config.success_tolerance;
            self.last_error = self.config.observation.error(e);
        }
        let reward = self.config.reward.reward(norm, self.config.reward_clip);
        if let Some(tr) = trace {
            tr.report = Some(report);
        }
        self.last_action = self
            .config
            .action_box
            .to_normalized(&action)
            .map(|a| a.clamp(-1.0, 1.0));
        self.throws += 1;
        let terminated = self.config.terminate_on_success && success;
        let truncated = !terminated && self.throws >= self.config.max_throws;
        if terminated || truncated {
            self.active = false;
        }
        Step {
            observation: self.observation(),
            reward,
            terminated,
            truncated,
            report,
        }
    }

    /// The current observation (layout in the module doc).
    pub fn observation(&self) -> Observation {
        let g = self.config.observation.goal(self.goal());
        [
            g[0],
            g[1],
            self.last_error[0],
            self.last_error[1],
            self.last_action[0],
            self.last_action[1],
            self.last_action[2],
            f64::from(self.throws) / f64::from(self.config.max_throws),
        ]
    }

    /// The goal of the next throw, m.
    pub fn goal(&self) -> [f64; 2] {
        self.config.goals.goal(self.throws, self.drawn_goal)
    }

    /// Throws made in this episode.
    pub fn throws(&self) -> u32 {
        self.throws
    }

    /// Whether an episode is running (reset was called and it has not ended).
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The last throw's trace, when `record_trace` is set.
    pub fn last_trace(&self) -> Option<&ThrowTrace> {
        self.trace.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_overrides_the_preset_and_names_bad_fields() {
        let c = EnvConfig::from_toml_str(
            "preset = \"windy\"\nmax_throws = 5\n[sim.object]\nmass = 0.06\n[goals]\nkind = \"fixed\"\ngoal = [0.2, 0.35]\n",
        )
        .unwrap();
        assert_eq!(c.preset, NoisePreset::Windy);
        assert_eq!(c.sim.air.wind_std, 2.0);
        assert_eq!(c.sim.object.mass, 0.06);
        assert_eq!(c.max_throws, 5);
        assert_eq!(c.goals, GoalSchedule::Fixed { goal: [0.2, 0.35] });

        let e = EnvConfig::from_toml_str("[sim.object]\nmass = -1.0\n").unwrap_err();
        assert!(e.to_string().contains("object.mass"), "{e}");
        let e = EnvConfig::from_toml_str("[sim.object]\nmas = 1.0\n").unwrap_err();
        assert!(e.to_string().contains("mas"), "{e}");
        let e = EnvConfig::from_toml_str("preset = \"stormy\"\n").unwrap_err();
        assert!(e.to_string().contains("stormy"), "{e}");
    }

    #[test]
    fn step_before_reset_is_an_error() {
        let mut env = ThrowEnv::new(EnvConfig::default()).unwrap();
        let e = env.step(ArmCommand::new(-2400.0, 184.0, -0.1)).unwrap_err();
        assert_eq!(e, EnvError::NeedsReset);
    }
}
