//! `broyden-ilc`: as `newton-ilc`, with the Jacobian refined by Broyden's good update from
//! each measured throw (SPEC §10).
//!
//! Reference: C. G. Broyden, *A class of methods for solving nonlinear simultaneous
//! equations*, Math. Comp. 19 (1965): J₊ = J + (Δf − JΔx)Δxᵀ/(ΔxᵀΔx), with Δx the change
//! of the scaled command between two measured throws to the same goal and Δf the change
//! of the measured apex.
//!
//! J starts as the nominal model's Jacobian at the goal's prior (the `model-inverse`
//! command) and is then learned from the robot; the Newton step, its projection onto h_M,
//! the step limit and the handling of failed throws and goals are those of `newton-ilc`
//! ([`super::newton_ilc`]).
//!
//! Defaults \[ours\]: gain 1, `max_step` 0.1, and an update only when ‖Δx‖ ≥ 0.002 (scaled
//! units): shorter steps move the apex by about the camera and μ noise (~2 mm), and a
//! secant through noise would wreck J. Deterministic.

use super::newton_ilc::{IlcConfig, IlcLearner, JacobianMode};
use crate::model::ModelParams;

/// Smallest step that updates the Jacobian (scaled units) \[ours\].
pub const BROYDEN_MIN_STEP: f64 = 0.002;

/// The settings of `broyden-ilc`.
pub fn broyden_config(params: ModelParams) -> IlcConfig {
    IlcConfig {
        name: NAME.into(),
        jacobian: JacobianMode::Broyden {
            min_step: BROYDEN_MIN_STEP,
        },
        ..IlcConfig::newton(params)
    }
}

/// The `broyden-ilc` learner with its defaults.
pub fn broyden_ilc(params: ModelParams) -> IlcLearner {
    IlcLearner::new(broyden_config(params))
}

/// The registry name of this learner (its entry in [`super::builtin`]: written once).
pub const NAME: &str = "broyden-ilc";
