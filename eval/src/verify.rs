//! Replaying an episode (SPEC §11, issue #24): the simulator is deterministic, so an
//! episode's commands, scenario, preset and seed determine every measurement. [`replay`]
//! re-throws the commands of an [`EpisodeLog`] in the scenario's env with the episode's
//! seed ([`Scenario::env_for_seed`], as the runner does) and compares what the episode
//! says with what the simulator measured, throw by throw; [`rederive`] is the weaker check
//! for episodes of another simulator version (`--unverified-external`): the goals and
//! segments are the scenario's, the error follows from the goal and the apex, the
//! violation from the command and h_M, and the status agrees with the measurement.
//!
//! Floating point is compared **bit for bit** (no tolerance): the JSON form round-trips
//! every f64 (serde_json's `float_roundtrip`, Python's `repr`), so an episode recorded from
//! this simulator replays exactly; a single ULP of difference is a [`Mismatch`]. The
//! learner's own fields (`u`, `delta_u`, `update_micros`) are not measurements and are not
//! compared.

use std::fmt;

use throwlab_env::{EnvConfig, ThrowEnv, ThrowStatus};

use crate::record::{EpisodeLog, ThrowRecord};
use crate::scenario::Scenario;

/// The first place an episode differs from its replay.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Mismatch {
    /// It has another number of throws than its scenario.
    Length {
        /// Its throws.
        throws: usize,
        /// The scenario's.
        expected: usize,
    },
    /// A field of throw `throw` (1-based) differs from what the simulator gives.
    Field {
        /// 1-based throw number.
        throw: usize,
        /// The field, e.g. `measured_apex`.
        field: &'static str,
        /// The recorded value, as JSON-like text.
        recorded: String,
        /// What it must be, e.g. `the simulator measures [0.1, 0.3] for its command and
        /// seed`.
        expected: String,
    },
    /// The simulator refused the command of throw `throw` (1-based).
    Refused {
        /// 1-based throw number.
        throw: usize,
        /// Why.
        reason: String,
    },
}

impl Mismatch {
    /// The 1-based throw the mismatch is at (0 for a length mismatch).
    pub fn throw(&self) -> usize {
        match self {
            Mismatch::Length { .. } => 0,
            Mismatch::Field { throw, .. } | Mismatch::Refused { throw, .. } => *throw,
        }
    }

    /// The field named by the mismatch, e.g. `throws[3].measured_apex` (`throws` for a
    /// length mismatch, `throws[i].command` for a refused command).
    pub fn field(&self) -> String {
        match self {
            Mismatch::Length { .. } => "throws".into(),
            Mismatch::Field { throw, field, .. } => format!("throws[{}].{field}", throw - 1),
            Mismatch::Refused { throw, .. } => format!("throws[{}].command", throw - 1),
        }
    }
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Mismatch::Length { throws, expected } => {
                write!(f, "has {throws} throws; the scenario has {expected}")
            }
            Mismatch::Field {
                recorded, expected, ..
            } => write!(f, "is {recorded}; {expected}"),
            Mismatch::Refused { reason, .. } => {
                write!(f, "is refused by the simulator: {reason}")
            }
        }
    }
}

/// Text of a value in a mismatch: its JSON (floats in their shortest round-trip form),
/// clipped.
fn show<T: serde::Serialize>(v: &T) -> String {
    throwlab_env::clip(&serde_json::to_string(v).unwrap_or_else(|e| e.to_string()))
}

/// Compares one field with the simulator's value; `same` decides equality.
fn field<T: serde::Serialize>(
    throw: usize,
    name: &'static str,
    recorded: &T,
    replayed: &T,
    same: impl Fn(&T, &T) -> bool,
) -> Result<(), Mismatch> {
    if same(recorded, replayed) {
        Ok(())
    } else {
        Err(Mismatch::Field {
            throw,
            field: name,
            recorded: show(recorded),
            expected: format!(
                "the simulator gives {} for this scenario, seed and command",
                show(replayed)
            ),
        })
    }
}

fn bits(a: &f64, b: &f64) -> bool {
    a.to_bits() == b.to_bits()
}

fn bits2(a: &[f64; 2], b: &[f64; 2]) -> bool {
    bits(&a[0], &b[0]) && bits(&a[1], &b[1])
}

fn opt_bits2(a: &Option<[f64; 2]>, b: &Option<[f64; 2]>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => bits2(a, b),
        (None, None) => true,
        _ => false,
    }
}

fn opt_bits(a: &Option<f64>, b: &Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => bits(a, b),
        (None, None) => true,
        _ => false,
    }
}

/// The env of `log`'s seed on `scenario`, reset; or why it cannot be built.
fn env_of(scenario: &Scenario, log: &EpisodeLog) -> Result<(ThrowEnv, EnvConfig), Mismatch> {
    let expected = scenario.throws();
    if log.throws.len() != expected {
        return Err(Mismatch::Length {
            throws: log.throws.len(),
            expected,
        });
    }
    let mut config = scenario.env_for_seed(log.seed);
    config.sim.integrator.arm_scheme = log.arm_scheme;
    let mut env = ThrowEnv::new(config.clone()).map_err(|e| Mismatch::Refused {
        throw: 1,
        reason: e.to_string(),
    })?;
    env.reset(Some(log.seed));
    Ok((env, config))
}

/// The scenario's parts of throw `i` (0-based): its number, goal and segment.
fn scenario_fields(
    scenario: &Scenario,
    i: usize,
    goal: [f64; 2],
    r: &ThrowRecord,
) -> Result<(), Mismatch> {
    let n = i + 1;
    field(n, "throw", &(r.throw as usize), &n, |a, b| a == b)?;
    field(n, "goal", &r.goal, &goal, bits2)?;
    field(
        n,
        "segment",
        &r.segment.as_str(),
        &scenario.segment_of(i),
        |a, b| a == b,
    )
}

/// Replays `log` on `scenario` (whose name and preset it must carry; the caller checks):
/// `Ok` when every throw's number, goal, segment, status, measured apex, error, reward,
/// saturated ticks and violation are the simulator's, bit for bit; else the first
/// [`Mismatch`]. Stops at the first mismatch.
pub fn replay(scenario: &Scenario, log: &EpisodeLog) -> Result<(), Mismatch> {
    let (mut env, _) = env_of(scenario, log)?;
    for (i, r) in log.throws.iter().enumerate() {
        let n = i + 1;
        scenario_fields(scenario, i, env.goal(), r)?;
        let step = env.step(r.command).map_err(|e| Mismatch::Refused {
            throw: n,
            reason: e.to_string(),
        })?;
        let m = &step.report;
        field(n, "status", &r.status, &m.status, |a, b| a == b)?;
        field(
            n,
            "measured_apex",
            &r.measured_apex,
            &m.measured_apex,
            opt_bits2,
        )?;
        field(n, "error_norm", &r.error_norm, &m.error_norm(), opt_bits)?;
        field(n, "reward", &r.reward, &step.reward, bits)?;
        field(
            n,
            "saturated_ticks",
            &r.saturated_ticks,
            &m.saturated_ticks,
            |a, b| a == b,
        )?;
        field(
            n,
            "violation",
            &r.violation,
            &m.outside_actuator_region,
            |a, b| a == b,
        )?;
    }
    Ok(())
}

/// The check of an episode that cannot be replayed (another simulator version): its
/// throw count, numbers, goals and segments are the scenario's; every command is valid;
/// `violation` is whether the command lies outside h_M; a `measured` throw has an apex and
/// `error_norm` = ‖goal − apex‖ (to 1e-12 m: the norm may be computed another way), any
/// other status neither. The measurements themselves are taken as given.
pub fn rederive(scenario: &Scenario, log: &EpisodeLog) -> Result<(), Mismatch> {
    let (env, config) = env_of(scenario, log)?;
    let drawn = env.goal();
    let limits = config.sim.actuator_limits();
    for (i, r) in log.throws.iter().enumerate() {
        let n = i + 1;
        scenario_fields(scenario, i, config.goals.goal(i as u32, drawn), r)?;
        r.command.validate().map_err(|e| Mismatch::Refused {
            throw: n,
            reason: e.to_string(),
        })?;
        field(
            n,
            "violation",
            &r.violation,
            &!limits.admits(&r.command),
            |a, b| a == b,
        )?;
        let measured = r.status == ThrowStatus::Measured;
        if measured != r.measured_apex.is_some() {
            return Err(Mismatch::Field {
                throw: n,
                field: "measured_apex",
                recorded: show(&r.measured_apex),
                expected: format!(
                    "a `{}` throw must have {}",
                    r.status.name(),
                    if measured { "an apex" } else { "none (null)" }
                ),
            });
        }
        let error = r
            .measured_apex
            .map(|a| (r.goal[0] - a[0]).hypot(r.goal[1] - a[1]));
        field(n, "error_norm", &r.error_norm, &error, |a, b| {
            match (a, b) {
                (Some(a), Some(b)) => (a - b).abs() <= 1e-12,
                (None, None) => true,
                _ => false,
            }
        })?;
    }
    Ok(())
}
