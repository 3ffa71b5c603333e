//! The noise-floor map (issue #10): how repeatable the throw is over the goal region.
//!
//! For each goal of a grid over a [`GoalRegion`] a learner is converged on that goal
//! ([`FloorConfig::learning_throws`] throws), then the command it proposes next is thrown
//! [`FloorConfig::throws`] times on the same environment. The spread of those throws'
//! measured apexes is the floor no learner can beat at that goal: the share of throws
//! within ε ([`EPSILON`]) of *their own mean*, and the sample sd in x and y.
//! [`NoiseSource`] keeps one noise source of the preset at a time (the split of
//! `env/examples/repeatability.rs`), so the map shows which source sets the floor.
//!
//! ```
//! use throwlab_eval::floor::{FloorConfig, NoiseSource, noise_floor};
//!
//! let config = FloorConfig {
//!     grid: [1, 1],
//!     learning_throws: 8,
//!     throws: 10,
//!     source: NoiseSource::Camera,
//!     ..FloorConfig::default()
//! };
//! let map = noise_floor(&config)?;
//! assert_eq!(map.points.len(), 1);
//! assert!(map.points[0].sd_x_mm < 1.0);
//! # Ok::<(), throwlab_eval::floor::FloorError>(())
//! ```

use std::fmt::{self, Write as _};
use std::str::FromStr;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use throwlab_agents::learner::{ThrowContext, ThrowOutcome};
use throwlab_agents::learners::{UnknownLearner, build_learner};
use throwlab_agents::model::ModelParams;
use throwlab_env::{
    ArmCommand, EnvConfig, EnvError, GoalRegion, GoalSchedule, NoisePreset, STANDARD_GOAL_REGION,
    SimConfig, ThrowEnv, derive_seed,
};

use crate::metrics::EPSILON;

/// Largest number of grid points along one axis.
pub const MAX_GRID: usize = 50;
/// Largest number of repeated throws per grid point.
pub const MAX_THROWS: u32 = 100_000;
/// Largest number of learning throws per grid point.
pub const MAX_LEARNING_THROWS: u32 = 10_000;

/// Which noise sources of the preset a floor map keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseSource {
    /// Every source of the preset (the default).
    #[default]
    All,
    /// The friction coefficient's spread only (μ per throw, and its drift where the
    /// preset has one): no r_c jitter, no camera noise, no wind.
    Friction,
    /// The object's placement jitter on the arm (r_c) only.
    Placement,
    /// The camera's noise only (σ per frame, and drop-outs and outliers where the preset
    /// has them).
    Camera,
}

impl NoiseSource {
    /// All sources, in documentation order.
    pub const ALL: [NoiseSource; 4] = [
        NoiseSource::All,
        NoiseSource::Friction,
        NoiseSource::Placement,
        NoiseSource::Camera,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            NoiseSource::All => "all",
            NoiseSource::Friction => "friction",
            NoiseSource::Placement => "placement",
            NoiseSource::Camera => "camera",
        }
    }

    /// `sim` with every noise source but this one switched off.
    pub fn apply(self, mut sim: SimConfig) -> SimConfig {
        if self == NoiseSource::All {
            return sim;
        }
        sim.air.wind_std = 0.0;
        if self != NoiseSource::Friction {
            sim.friction.mu_std = 0.0;
            sim.friction.mu_drift_std = 0.0;
        }
        if self != NoiseSource::Placement {
            sim.object.placement_std = 0.0;
        }
        if self != NoiseSource::Camera {
            sim.camera.noise_std = 0.0;
            sim.camera.dropout_probability = 0.0;
            sim.camera.outlier_probability = 0.0;
        }
        sim
    }
}

impl fmt::Display for NoiseSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for NoiseSource {
    type Err = FloorError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        NoiseSource::ALL
            .into_iter()
            .find(|n| n.name() == s)
            .ok_or_else(|| FloorError::UnknownSource { name: s.to_owned() })
    }
}

/// What a floor map is computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FloorConfig {
    /// Noise preset of the simulator. Default `paper`.
    pub preset: NoisePreset,
    /// Grid points (nx, ny) along x and y, each in 1..=[`MAX_GRID`]. Default (6, 3).
    pub grid: [usize; 2],
    /// The goals' box, m; the grid spans its corners inclusive (x_i = x0 + (x1 − x0)·i/(nx
    /// − 1), the same for y; one point on an axis sits at its midpoint). Default
    /// [`STANDARD_GOAL_REGION`] = [0.10, 0.25] × [0.30, 0.36] m.
    pub region: GoalRegion,
    /// Learner converged on each goal (a name of the registry). Default `newton-ilc`.
    pub learner: String,
    /// Throws the learner learns from at each goal before its command is frozen, in
    /// 0..=[`MAX_LEARNING_THROWS`]. Default 20.
    pub learning_throws: u32,
    /// Repeats of the frozen command per goal, in 2..=[`MAX_THROWS`]. Default 300.
    pub throws: u32,
    /// Seed; grid point i runs on `derive_seed(seed, i)`. Default 0.
    pub seed: u64,
    /// Noise sources kept. Default [`NoiseSource::All`].
    pub source: NoiseSource,
    /// The simulator to map instead of the preset's (for example the `paper` preset with
    /// a finer encoder, to see what a physical change would do to the floor); `None`
    /// (the default) maps `SimConfig::preset(preset)`. [`FloorConfig::source`] applies to
    /// it all the same.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sim: Option<SimConfig>,
}

impl Default for FloorConfig {
    fn default() -> Self {
        FloorConfig {
            preset: NoisePreset::Paper,
            grid: [6, 3],
            region: STANDARD_GOAL_REGION,
            learner: throwlab_agents::learners::builtin::NEWTON_ILC
                .name
                .to_owned(),
            learning_throws: 20,
            throws: 300,
            seed: 0,
            source: NoiseSource::All,
            sim: None,
        }
    }
}

impl FloorConfig {
    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), FloorError> {
        let invalid = |field: &'static str, value: String, reason: &'static str| {
            Err(FloorError::InvalidField {
                field,
                value,
                reason,
            })
        };
        for (field, n) in [("grid.nx", self.grid[0]), ("grid.ny", self.grid[1])] {
            if !(1..=MAX_GRID).contains(&n) {
                return invalid(field, n.to_string(), "must be in 1..=50");
            }
        }
        let bound = throwlab_env::goals::MAX_GOAL_COORDINATE;
        for (field, r) in [("region.x", self.region.x), ("region.y", self.region.y)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] && (r[1] - r[0]).is_finite())
            {
                return invalid(
                    field,
                    format!("{r:?}"),
                    "must be finite [min, max] with min <= max (and a finite span)",
                );
            }
            // The region's goals must be goals the env accepts: named here, not as the
            // env's `goals.goal` of one grid point.
            if r.iter().any(|v| v.abs() > bound) {
                return invalid(
                    field,
                    format!("{r:?}"),
                    "must lie within ±MAX_GOAL_COORDINATE (throwlab_env::goals) of the joint, as every goal",
                );
            }
        }
        if !(2..=MAX_THROWS).contains(&self.throws) {
            return invalid(
                "throws",
                self.throws.to_string(),
                "must be in 2..=100000 (a spread needs two throws)",
            );
        }
        if self.learning_throws > MAX_LEARNING_THROWS {
            return invalid(
                "learning_throws",
                self.learning_throws.to_string(),
                "must be in 0..=10000",
            );
        }
        if let Some(sim) = &self.sim {
            sim.validate().map_err(EnvError::from)?;
        }
        build_learner(&self.learner, ModelParams::default())?;
        Ok(())
    }

    /// The grid's goals (x, y) in m, in grid order: x fastest, then y (point i is at
    /// column i mod nx, row i / nx).
    pub fn goals(&self) -> Vec<[f64; 2]> {
        let axis = |r: [f64; 2], n: usize, i: usize| {
            if n == 1 {
                0.5 * (r[0] + r[1])
            } else {
                r[0] + (r[1] - r[0]) * i as f64 / (n - 1) as f64
            }
        };
        let [nx, ny] = self.grid;
        (0..ny)
            .flat_map(|j| {
                (0..nx).map(move |i| [axis(self.region.x, nx, i), axis(self.region.y, ny, j)])
            })
            .collect()
    }

    /// The simulator: [`FloorConfig::sim`] (else the preset's) with only
    /// [`FloorConfig::source`] kept.
    pub fn sim(&self) -> SimConfig {
        self.source
            .apply(self.sim.unwrap_or_else(|| SimConfig::preset(self.preset)))
    }
}

/// Error of a floor map.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FloorError {
    /// A field of [`FloorConfig`] outside its domain.
    #[error("invalid floor config field `{field}` = {value}: {reason}")]
    InvalidField {
        /// The field, e.g. `grid.nx`.
        field: &'static str,
        /// The rejected value, as text.
        value: String,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// The field `learner` names no learner of the registry.
    #[error("invalid floor config field `learner`: {0}")]
    UnknownLearner(#[from] UnknownLearner),
    /// A noise source name that does not exist.
    #[error("unknown noise source `{name}`: use one of all, friction, placement, camera")]
    UnknownSource {
        /// The name given.
        name: String,
    },
    /// The environment refused the configuration or a command.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// Too few of the repeated throws at a goal were measured for a spread.
    #[error(
        "only {measured} of {throws} throws at goal ({:.0}, {:.0}) mm were measured; keep the \
         region inside the camera's view or give the learner more learning_throws",
        goal[0] * 1e3, goal[1] * 1e3
    )]
    TooFewMeasured {
        /// The goal, m.
        goal: [f64; 2],
        /// Measured throws.
        measured: u32,
        /// Throws.
        throws: u32,
    },
}

/// The floor at one grid goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorPoint {
    /// Grid index (x fastest, see [`FloorConfig::goals`]).
    pub index: usize,
    /// The goal (x, y), m.
    pub goal: [f64; 2],
    /// The command the learner proposed after its learning throws, thrown `throws` times.
    pub command: ArmCommand,
    /// Throws of the command.
    pub throws: u32,
    /// Throws with a measured apex.
    pub measured: u32,
    /// Mean measured apex (x, y), m.
    pub mean: [f64; 2],
    /// Sample sd of the measured apex in x, mm.
    pub sd_x_mm: f64,
    /// Sample sd of the measured apex in y, mm.
    pub sd_y_mm: f64,
    /// Share of the `throws` (unmeasured ones count as outside) within ε of `mean`.
    pub share_within: f64,
    /// Distance of `mean` from the goal, mm (how well the learner converged).
    pub offset_mm: f64,
    /// Sample sd of the release time over the throws that released, ms (diagnostic).
    pub release_sd_ms: f64,
}

/// A floor map: the config and one point per grid goal, in grid order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorMap {
    /// What it was computed from.
    pub config: FloorConfig,
    /// ε the shares are counted with, m.
    pub epsilon: f64,
    /// The points, in grid order.
    pub points: Vec<FloorPoint>,
}

impl FloorMap {
    /// The smallest share within ε of the mean over the grid.
    pub fn worst_share(&self) -> f64 {
        self.points
            .iter()
            .map(|p| p.share_within)
            .fold(f64::INFINITY, f64::min)
    }

    /// How many points have a share within ε of at least `share`.
    pub fn share_at_least(&self, share: f64) -> usize {
        self.points
            .iter()
            .filter(|p| p.share_within >= share)
            .count()
    }

    /// One line per point: goal (mm), command, counts, share, sds, offset, release sd.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "index,goal_x_mm,goal_y_mm,alpha,beta,theta_s,throws,measured,share_within,\
             sd_x_mm,sd_y_mm,mean_x_mm,mean_y_mm,offset_mm,release_sd_ms\n",
        );
        for p in &self.points {
            let _ = writeln!(
                s,
                "{},{:.1},{:.1},{},{},{},{},{},{:.4},{:.4},{:.4},{:.3},{:.3},{:.3},{:.4}",
                p.index,
                p.goal[0] * 1e3,
                p.goal[1] * 1e3,
                p.command.alpha,
                p.command.beta,
                p.command.theta_s,
                p.throws,
                p.measured,
                p.share_within,
                p.sd_x_mm,
                p.sd_y_mm,
                p.mean[0] * 1e3,
                p.mean[1] * 1e3,
                p.offset_mm,
                p.release_sd_ms
            );
        }
        s
    }
}

/// Sample mean and sd of `v` (sd 0 for fewer than two values).
fn mean_sd(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count() as f64;
    let mean = v.clone().sum::<f64>() / n;
    let sd = if n < 2.0 {
        0.0
    } else {
        (v.map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    (mean, sd)
}

/// The floor map of `config`: the grid's points in parallel, each on its own seed, so the
/// result is the same for any number of threads.
pub fn noise_floor(config: &FloorConfig) -> Result<FloorMap, FloorError> {
    config.validate()?;
    let sim = config.sim();
    let points = config
        .goals()
        .into_par_iter()
        .enumerate()
        .map(|(index, goal)| floor_point(config, sim, index, goal))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(FloorMap {
        config: config.clone(),
        epsilon: EPSILON,
        points,
    })
}

/// Converges the learner on `goal`, then repeats its next command.
fn floor_point(
    config: &FloorConfig,
    sim: SimConfig,
    index: usize,
    goal: [f64; 2],
) -> Result<FloorPoint, FloorError> {
    let seed = derive_seed(config.seed, index);
    let mut env = ThrowEnv::new(EnvConfig {
        preset: config.preset,
        sim,
        goals: GoalSchedule::Fixed { goal },
        max_throws: config.learning_throws + config.throws,
        ..EnvConfig::default()
    })
    .map_err(EnvError::from)?;
    let mut observation = env.reset(Some(seed));
    let mut learner = build_learner(&config.learner, ModelParams::default())?;
    learner.reset(seed);
    for throw_index in 0..config.learning_throws {
        let command = learner.propose(&ThrowContext {
            throw_index,
            goal,
            observation,
        });
        let step = env.step(command)?;
        learner.learn(&ThrowOutcome {
            throw_index,
            goal,
            command,
            measured_apex: step.report.measured_apex,
            error: step.report.error,
        });
        observation = step.observation;
    }
    let command = learner.propose(&ThrowContext {
        throw_index: config.learning_throws,
        goal,
        observation,
    });
    let mut apexes = Vec::with_capacity(config.throws as usize);
    let mut release_times = Vec::with_capacity(config.throws as usize);
    for _ in 0..config.throws {
        let report = env.step(command)?.report;
        apexes.extend(report.measured_apex);
        release_times.extend(report.release.map(|r| r.time));
    }
    let measured = apexes.len() as u32;
    if measured < 2 {
        return Err(FloorError::TooFewMeasured {
            goal,
            measured,
            throws: config.throws,
        });
    }
    let (mx, sx) = mean_sd(apexes.iter().map(|a| a[0]));
    let (my, sy) = mean_sd(apexes.iter().map(|a| a[1]));
    let within = apexes
        .iter()
        .filter(|a| (a[0] - mx).hypot(a[1] - my) <= EPSILON)
        .count();
    Ok(FloorPoint {
        index,
        goal,
        command,
        throws: config.throws,
        measured,
        mean: [mx, my],
        sd_x_mm: sx * 1e3,
        sd_y_mm: sy * 1e3,
        share_within: within as f64 / f64::from(config.throws),
        offset_mm: (mx - goal[0]).hypot(my - goal[1]) * 1e3,
        release_sd_ms: mean_sd(release_times.iter().copied()).1 * 1e3,
    })
}

#[cfg(test)]
#[path = "floor_tests.rs"]
mod tests;
