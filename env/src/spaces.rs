//! The action box, the observation forms and the reward forms of the step API (SPEC §7),
//! with the reinforcement-learning defaults chosen by measurement (issue 13).
//!
//! | option (TOML / Python keyword) | default | alternatives |
//! |---|---|---|
//! | `action_box` | `"rl"` ([`ActionBox::RL`]) | `"wide"` ([`ActionBox::WIDE`], the box before issue 13), or a table `{ alpha, beta, theta_s }` |
//! | `observation` | `"scaled"` ([`ObservationMode::Scaled`]) | `"raw"` (metres) |
//! | `reward` | `"epsilon"` ([`RewardMode::Epsilon`]) | `"metres"` (−‖e‖ in m) |
//! | `reward_clip` | [`REWARD_CLIP`] = 20 (ε units) | any value in (0, [`MAX_REWARD_CLIP`]] |
//!
//! Why these defaults \[ours, measured in issue 13 with SB3 PPO on random goals in G,
//! 512 deterministic evaluation throws, 200k training throws, γ = 0 and
//! `log_std_init = −1`\]: with the wide box, raw observations and the metre reward the
//! median error was 50 mm (p90 87 mm); with scaled observations and the ε reward it was
//! 12.5 mm (p90 23 mm); adding a box around the actuator region, α [−4000, −1500],
//! β [120, 243], θs [−1.0, −0.05], gave 7.2–7.5 mm (3 seeds; 5.9 mm at 1M throws). The
//! default box [`ActionBox::RL`] is that box re-derived from the model so that it covers
//! the model inverse's commands over G with a margin. The wide box reaches far
//! beyond the actuator (β up to 400 > τmax/I ≈ 243 rad/s² [paper, eq. 12]), so a policy's
//! mean drifts out of [−1, 1] and clips into a corner of commands outside h_M; a reward in
//! metres makes millimetre differences 0.001.

use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::str::FromStr;

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::config::{bounded, invalid, range};
use crate::error::{ActionError, ConfigError};
#[cfg(doc)]
use crate::goals::REACHABLE_GOAL_REGION;
use crate::goals::{GOAL_TOLERANCE, STANDARD_GOAL_REGION};
use crate::trajectory::ArmCommand;

/// Largest |α| of an [`ActionBox`], rad/s³ \[ours\]: 12× the wide box's −8000.
pub const ACTION_BOX_MAX_ALPHA: f64 = 1e5;
/// Largest β of an [`ActionBox`], rad/s² \[ours\]: 25× the wide box's 400.
pub const ACTION_BOX_MAX_BETA: f64 = 1e4;
/// Default clip of the ε reward, in units of ε \[ours\]: r = −min(‖e‖/ε, 20), so a
/// throw 10 cm or more off, and a throw without measurement, gets −20. 10 cm is about
/// three times the model-alone floor over G (the `model-inverse` learner on the
/// random-goal scenario: median 36 mm, p90 56 mm), so the throws a learner makes from the
/// model's command are inside the clip and still ranked, while a failed throw is never
/// better than a poor one.
pub const REWARD_CLIP: f64 = 20.0;
/// Largest `reward_clip` \[ours\]: keeps every reward finite and far from overflow.
pub const MAX_REWARD_CLIP: f64 = 1e6;
/// Reward of a throw without measurement under the metre reward ([`RewardMode::Metres`]).
pub const NO_MEASUREMENT_REWARD: f64 = -1.0;
/// Clip of the scaled observation's error, in units of ε \[ours\]: ±20 ε = ±10 cm, the
/// default reward clip (beyond it an error is "far" in either form).
pub const SCALED_ERROR_CLIP: f64 = 20.0;
/// Clip of the raw observation's error, m \[ours\].
pub const RAW_ERROR_CLIP: f64 = 1.0;

/// The physical box a normalised action maps onto, affinely per component \[ours\].
///
/// In TOML and from Python either a name (`action_box = "wide"`, see
/// [`ActionBox::NAMES`]) or a table; a partial table overrides the default (`rl`) box's
/// other fields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ActionBox {
    /// α range [min, max], rad/s³, inside α < 0. Default (`rl`) [−4200, −1200].
    /// Bounds \[ours\]: inside [−1e5, 0) ([`ACTION_BOX_MAX_ALPHA`]).
    pub alpha: [f64; 2],
    /// β range [min, max], rad/s², inside β > 0. Default (`rl`) [120, 18/0.074 ≈ 243.24].
    /// Bounds \[ours\]: inside (0, 1e4] ([`ACTION_BOX_MAX_BETA`]).
    pub beta: [f64; 2],
    /// θs range [min, max], rad, inside (−π/2, 0). Default (`rl`) [−1.0, −0.001].
    pub theta_s: [f64; 2],
}

impl Default for ActionBox {
    /// [`ActionBox::RL`].
    fn default() -> Self {
        ActionBox::RL
    }
}

impl ActionBox {
    /// The RL box, `"rl"` (the default) \[ours\]: α [−4200, −1200] rad/s³,
    /// β [120, τmax/I = 18/0.074 ≈ 243.24] rad/s², θs [−1.0, −0.001] rad.
    ///
    /// Derived from the model (tested in `tests/rl_action_box.rs` of the workspace): it is
    /// the bounding box of the commands the model inverse [paper, eq. 19] (the
    /// `model-inverse` learner's cold solve, paper weights) gives for a 9 × 9 grid over
    /// [`REACHABLE_GOAL_REGION`] = [0.10, 0.35] × [0.30, 0.42] m (G before issue #10, which
    /// shrank G inside it: the box covers today's G with room) grown by 2 cm on each side,
    /// rounded outwards to
    /// 100 rad/s³, 10 rad/s² and 0.05 rad. The 2 cm are the margin: room for the commands
    /// that correct the model's reality gap (the model alone misses by ~36 mm over G); the
    /// grown region's corner near the arm, (0.08, 0.28) m, is not reachable inside h_M, and
    /// the inverse gives its closest command there (7 mm short). Over
    /// that region itself the inverse commands span α [−4003, −2392], β [183, 243.24],
    /// θs [−0.881, −0.001]. Two sides have no margin because the inverse commands lie on a
    /// boundary there: β = τmax/I, the torque row of h_M [paper, eq. 12] (most of G is
    /// thrown at full torque, as paper Fig. 12 shows for (0.15, 0.35)), and θs = −0.001, the
    /// solver's margin of the domain θs < 0 (the low goals near the arm). So the whole box
    /// lies inside the torque row. The speed row [paper, eq. 14],
    /// α + τmax β/(2 θ̇max I) ≤ 0, is linear in (α, β) and cuts the box's corner of small |α|
    /// and large β (about 19 % of the (α, β) rectangle, e.g. α = −1200, β = 243, a peak
    /// speed −β²/(2α) ≈ 24.7 rad/s > θ̇max = 4π): no box that covers the inverse commands
    /// avoids that, since they reach both α ≈ −1220 (on the speed row, at β ≈ 126) and
    /// β = τmax/I. There the physics decides, as for every command (saturation, lag, a bad
    /// throw).
    ///
    /// Issue 13 measured a box close to this one, α [−4000, −1500], β [120, 243],
    /// θs [−1.0, −0.05], at 7.2–7.5 mm median error for SB3 PPO (3 seeds); that box misses
    /// the inverse commands of the lowest goals (θs up to −0.001) and of the goals thrown
    /// at full torque (β = 243.24 > 243), which is why the constant here is the model's.
    pub const RL: ActionBox = ActionBox {
        alpha: [-4200.0, -1200.0],
        beta: [120.0, 18.0 / 0.074],
        theta_s: [-1.0, -0.001],
    };

    /// The wide box, `"wide"` \[ours\], the default before issue 13: α [−8000, −400] rad/s³,
    /// β [20, 400] rad/s², θs [−1.5, −0.02] rad. It reaches far beyond the actuator:
    /// β up to 400 > τmax/I ≈ 243 rad/s² [paper, eq. 12] and peak speeds far beyond
    /// θ̇max = 4π rad/s [paper, eq. 14].
    pub const WIDE: ActionBox = ActionBox {
        alpha: [-8000.0, -400.0],
        beta: [20.0, 400.0],
        theta_s: [-1.5, -0.02],
    };

    /// The names of the named boxes, in documentation order.
    pub const NAMES: [&'static str; 2] = ["rl", "wide"];

    /// [`ActionBox::RL`].
    pub const fn rl() -> Self {
        ActionBox::RL
    }

    /// [`ActionBox::WIDE`].
    pub const fn wide() -> Self {
        ActionBox::WIDE
    }

    /// The box of a name in [`ActionBox::NAMES`]; another name is an error naming the
    /// field `action_box`.
    pub fn named(name: &str) -> Result<Self, ConfigError> {
        match name {
            "rl" => Ok(ActionBox::RL),
            "wide" => Ok(ActionBox::WIDE),
            _ => Err(ConfigError::InvalidField {
                field: "action_box",
                value: name.to_owned(),
                reason: "unknown action box: use \"rl\" (the default), \"wide\", or a table { alpha, beta, theta_s }",
            }),
        }
    }

    /// The name of this box if it is a named one.
    pub fn name(&self) -> Option<&'static str> {
        ActionBox::NAMES
            .into_iter()
            .find(|n| ActionBox::named(n).is_ok_and(|b| b == *self))
    }

    fn ranges(&self) -> [[f64; 2]; 3] {
        [self.alpha, self.beta, self.theta_s]
    }

    /// Checks that the box is non-empty and inside the command domain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        range("action_box.alpha", self.alpha)?;
        range("action_box.beta", self.beta)?;
        range("action_box.theta_s", self.theta_s)?;
        for v in self.alpha {
            bounded("action_box.alpha", v, -ACTION_BOX_MAX_ALPHA, 0.0, "rad/s^3")?;
        }
        for v in self.beta {
            bounded("action_box.beta", v, 0.0, ACTION_BOX_MAX_BETA, "rad/s^2")?;
        }
        for v in self.theta_s {
            bounded("action_box.theta_s", v, -FRAC_PI_2, 0.0, "rad")?;
        }
        let corners = [
            ArmCommand::new(self.alpha[0], self.beta[1], self.theta_s[0]),
            ArmCommand::new(self.alpha[1], self.beta[0], self.theta_s[1]),
            ArmCommand::new(self.alpha[1], self.beta[1], self.theta_s[1]),
        ];
        for c in corners {
            if let Err(e) = c.validate() {
                let field = match &e {
                    ActionError::OutOfRange { field, .. }
                    | ActionError::NonFinite { field, .. } => *field,
                    _ => "alpha",
                };
                let (name, value) = match field {
                    "alpha" => ("action_box.alpha", c.alpha),
                    "beta" => ("action_box.beta", c.beta),
                    _ => ("action_box.theta_s", c.theta_s),
                };
                return Err(invalid(
                    name,
                    value,
                    "must lie inside the command domain alpha < 0, beta > 0, -pi/2 < theta_s < 0 (stop time at most 10 s)",
                ));
            }
        }
        Ok(())
    }

    /// Whether the box holds `command` (boundaries included).
    pub fn contains(&self, command: &ArmCommand) -> bool {
        let u = [command.alpha, command.beta, command.theta_s];
        self.ranges()
            .iter()
            .zip(u)
            .all(|(r, v)| (r[0]..=r[1]).contains(&v))
    }

    /// The physical command of a normalised action a ∈ [−1, 1]³.
    pub fn to_command(&self, a: [f64; 3]) -> Result<ArmCommand, ActionError> {
        const NAMES: [&str; 3] = [
            "action[0] (alpha)",
            "action[1] (beta)",
            "action[2] (theta_s)",
        ];
        let mut u = [0.0; 3];
        for (i, (&ai, r)) in a.iter().zip(self.ranges()).enumerate() {
            if !ai.is_finite() {
                return Err(ActionError::NonFinite {
                    field: NAMES[i],
                    value: ai,
                });
            }
            if !(-1.0..=1.0).contains(&ai) {
                return Err(ActionError::OutOfRange {
                    field: NAMES[i],
                    value: ai,
                    requirement: "a normalised action must lie in [-1, 1]",
                });
            }
            u[i] = r[0] + 0.5 * (ai + 1.0) * (r[1] - r[0]);
        }
        Ok(ArmCommand::new(u[0], u[1], u[2]))
    }

    /// The normalised action of a physical command (may lie outside [−1, 1]).
    pub fn to_normalized(&self, c: &ArmCommand) -> [f64; 3] {
        let u = [c.alpha, c.beta, c.theta_s];
        let mut a = [0.0; 3];
        for (i, r) in self.ranges().iter().enumerate() {
            a[i] = 2.0 * (u[i] - r[0]) / (r[1] - r[0]) - 1.0;
        }
        a
    }
}

/// The fields of an action box given as a table (missing ones from [`ActionBox::RL`]).
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ActionBoxTable {
    alpha: [f64; 2],
    beta: [f64; 2],
    theta_s: [f64; 2],
}

impl Default for ActionBoxTable {
    fn default() -> Self {
        let b = ActionBox::default();
        ActionBoxTable {
            alpha: b.alpha,
            beta: b.beta,
            theta_s: b.theta_s,
        }
    }
}

impl<'de> Deserialize<'de> for ActionBox {
    /// A name of [`ActionBox::NAMES`] or a table `{ alpha, beta, theta_s }`.
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct BoxVisitor;
        impl<'de> Visitor<'de> for BoxVisitor {
            type Value = ActionBox;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "an action box name (\"rl\" or \"wide\") or a table { alpha, beta, theta_s }",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ActionBox, E> {
                ActionBox::named(v).map_err(E::custom)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<ActionBox, A::Error> {
                let t = ActionBoxTable::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(ActionBox {
                    alpha: t.alpha,
                    beta: t.beta,
                    theta_s: t.theta_s,
                })
            }
        }
        deserializer.deserialize_any(BoxVisitor)
    }
}

/// Declares a named option enum: its names, `FromStr` (an unknown name is a
/// [`ConfigError::InvalidField`] naming the config field) and `Display`.
macro_rules! named_option {
    ($ty:ident, $field:literal, $reason:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// All values, in documentation order.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            /// The name used in TOML and from Python.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = ConfigError;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                $ty::ALL
                    .iter()
                    .copied()
                    .find(|m| m.name() == s)
                    .ok_or_else(|| ConfigError::InvalidField {
                        field: $field,
                        value: s.to_owned(),
                        reason: $reason,
                    })
            }
        }
    };
}

/// The form of the observation vector (layout in the `env` module doc) \[ours\].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObservationMode {
    /// Goal in m, error e = goal − apex in m clipped to ±[`RAW_ERROR_CLIP`] = ±1 m.
    Raw,
    /// The default: goal mapped affinely to [−1, 1] over G = [0.10, 0.25] × [0.30, 0.36] m
    /// ([`STANDARD_GOAL_REGION`], for every goal schedule, so that a goal has one
    /// observation whatever the schedule), error in units of ε = 5 mm
    /// ([`GOAL_TOLERANCE`], \[paper\]) clipped to ±[`SCALED_ERROR_CLIP`] = ±20.
    #[default]
    Scaled,
}

named_option!(ObservationMode, "observation", "unknown observation form: use \"scaled\" (the default) or \"raw\"", {
    Raw => "raw",
    Scaled => "scaled",
});

impl ObservationMode {
    /// The goal as the observation holds it.
    pub fn goal(self, g: [f64; 2]) -> [f64; 2] {
        match self {
            ObservationMode::Raw => g,
            ObservationMode::Scaled => STANDARD_GOAL_REGION.to_unit_square(g),
        }
    }

    /// The error e (m) as the observation holds it (scaled and clipped).
    pub fn error(self, e: [f64; 2]) -> [f64; 2] {
        let clip = self.error_clip();
        let s = match self {
            ObservationMode::Raw => 1.0,
            ObservationMode::Scaled => GOAL_TOLERANCE,
        };
        [(e[0] / s).clamp(-clip, clip), (e[1] / s).clamp(-clip, clip)]
    }

    /// The bound of the observation's |error| components.
    pub fn error_clip(self) -> f64 {
        match self {
            ObservationMode::Raw => RAW_ERROR_CLIP,
            ObservationMode::Scaled => SCALED_ERROR_CLIP,
        }
    }
}

/// The reward of a throw \[ours\].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardMode {
    /// −‖e‖ in metres; a throw without measurement gets
    /// [`NO_MEASUREMENT_REWARD`] = −1.
    Metres,
    /// The default: −min(‖e‖/ε, `reward_clip`) with ε = 5 mm ([`GOAL_TOLERANCE`],
    /// \[paper\]); a throw without measurement gets −`reward_clip`.
    #[default]
    Epsilon,
}

named_option!(RewardMode, "reward", "unknown reward: use \"epsilon\" (the default) or \"metres\"", {
    Metres => "metres",
    Epsilon => "epsilon",
});

impl RewardMode {
    /// The reward of a throw with error norm `norm` (m; `None` without measurement).
    pub fn reward(self, norm: Option<f64>, clip: f64) -> f64 {
        match (self, norm) {
            (RewardMode::Metres, Some(n)) => -n,
            (RewardMode::Metres, None) => NO_MEASUREMENT_REWARD,
            (RewardMode::Epsilon, Some(n)) => -(n / GOAL_TOLERANCE).min(clip),
            (RewardMode::Epsilon, None) => -clip,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_boxes_are_valid_and_round_trip_by_name() {
        for name in ActionBox::NAMES {
            let b = ActionBox::named(name).unwrap();
            b.validate().unwrap();
            assert_eq!(b.name(), Some(name));
        }
        assert_eq!(ActionBox::default(), ActionBox::rl());
        assert_eq!(ActionBox::wide().name(), Some("wide"));
        let custom = ActionBox {
            alpha: [-3000.0, -1000.0],
            ..ActionBox::RL
        };
        assert_eq!(custom.name(), None);
        let e = ActionBox::named("narrow").unwrap_err();
        assert!(e.to_string().contains("`action_box`"), "{e}");
    }

    #[test]
    fn action_box_round_trips_and_rejects() {
        for b in [ActionBox::RL, ActionBox::WIDE] {
            let c = b.to_command([0.0, 0.5, -1.0]).unwrap();
            assert!(b.contains(&c));
            let a = b.to_normalized(&c);
            assert!(
                (a[0]).abs() < 1e-12 && (a[1] - 0.5).abs() < 1e-12 && (a[2] + 1.0).abs() < 1e-12
            );
            assert!(
                b.to_command([1.1, 0.0, 0.0])
                    .unwrap_err()
                    .to_string()
                    .contains("action[0]")
            );
            assert!(
                b.to_command([0.0, f64::NAN, 0.0])
                    .unwrap_err()
                    .to_string()
                    .contains("action[1]")
            );
        }
        // The wide box reaches beyond the actuator.
        let top = ActionBox::WIDE.to_command([1.0, 1.0, 0.0]).unwrap();
        assert!(top.beta > 18.0 / 0.074);
        assert!(top.peak_speed() > 4.0 * std::f64::consts::PI);
    }

    #[test]
    fn rl_box_lies_inside_the_torque_row_of_h_m() {
        // eq. 12 with the paper's τmax = 18 N m, I = 0.074 kg m² (SPEC §2).
        let limits = crate::SimConfig::default().actuator_limits();
        let b = ActionBox::RL;
        assert!(
            b.beta[1] <= limits.beta_max(),
            "{} > {}",
            b.beta[1],
            limits.beta_max()
        );
        // and is far narrower than the wide box in every component
        for (r, w) in b.ranges().iter().zip(ActionBox::WIDE.ranges()) {
            assert!(r[1] - r[0] < 0.7 * (w[1] - w[0]), "{r:?} vs {w:?}");
        }
        // The corner of largest |α| and β is inside both rows (eq. 12, 14).
        assert!(limits.admits(&ArmCommand::new(b.alpha[0], b.beta[1], b.theta_s[0])));
    }

    #[test]
    fn epsilon_reward_scales_and_clips() {
        let m = RewardMode::Epsilon;
        assert_eq!(m.reward(Some(0.0), 20.0), 0.0);
        assert_eq!(m.reward(Some(0.005), 20.0), -1.0);
        assert!((m.reward(Some(0.0125), 20.0) + 2.5).abs() < 1e-12);
        assert_eq!(m.reward(Some(0.1), 20.0), -20.0);
        assert_eq!(m.reward(Some(3.0), 20.0), -20.0);
        assert_eq!(m.reward(None, 20.0), -20.0);
        assert_eq!(m.reward(None, 7.5), -7.5);
        assert_eq!(m.reward(Some(1.0), 7.5), -7.5);
        let r = RewardMode::Metres;
        assert_eq!(r.reward(Some(0.0125), 20.0), -0.0125);
        assert_eq!(r.reward(None, 20.0), crate::env::NO_MEASUREMENT_REWARD);
    }

    #[test]
    fn scaled_observation_maps_g_onto_the_unit_square() {
        let s = ObservationMode::Scaled;
        let r = STANDARD_GOAL_REGION;
        assert_eq!(s.goal([r.x[0], r.y[0]]), [-1.0, -1.0]);
        assert_eq!(s.goal([r.x[1], r.y[1]]), [1.0, 1.0]);
        let mid = s.goal([0.175, 0.33]);
        assert!(mid[0].abs() < 1e-12 && mid[1].abs() < 1e-12, "{mid:?}");
        assert_eq!(s.error([0.005, -0.01]), [1.0, -2.0]);
        assert_eq!(
            s.error([1.0, -0.5]),
            [SCALED_ERROR_CLIP, -SCALED_ERROR_CLIP]
        );
        let raw = ObservationMode::Raw;
        assert_eq!(raw.goal([0.3, 0.4]), [0.3, 0.4]);
        assert_eq!(raw.error([0.02, -3.0]), [0.02, -1.0]);
    }

    #[test]
    fn option_names_parse_and_unknown_ones_name_the_field() {
        for m in ObservationMode::ALL {
            assert_eq!(m.name().parse::<ObservationMode>().unwrap(), *m);
        }
        for m in RewardMode::ALL {
            assert_eq!(m.name().parse::<RewardMode>().unwrap(), *m);
        }
        let e = "normalised".parse::<ObservationMode>().unwrap_err();
        assert!(e.to_string().contains("`observation`"), "{e}");
        let e = "mm".parse::<RewardMode>().unwrap_err();
        assert!(e.to_string().contains("`reward`"), "{e}");
    }
}
