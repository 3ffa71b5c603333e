//! Goal schedules (SPEC §7): which apex each throw of an episode aims at.

use serde::{Deserialize, Serialize};

use crate::config::{bounded, out_of_bounds, range};
use crate::error::ConfigError;

/// The paper's first goal (x, y), m [paper, Sec. IV-A].
pub const PAPER_FIRST_GOAL: [f64; 2] = [0.10, 0.30];
/// The paper's second goal (x, y), m [paper, Sec. IV-A].
pub const PAPER_SECOND_GOAL: [f64; 2] = [0.15, 0.35];
/// The paper's switch: throw 18 (1-based) is the first aimed at the second goal.
pub const PAPER_SWITCH_THROW: u32 = 18;
/// Throws of the paper's experiment [paper, Sec. IV-A, Fig. 9].
pub const PAPER_THROWS: u32 = 32;
/// The goal tolerance ε: a throw within it hits the goal, m [paper, Sec. IV-A].
pub const GOAL_TOLERANCE: f64 = 0.005;

/// Largest |x| and |y| of a goal (and of a random goal region), m \[ours\]: thirty times the
/// arm's reach, far beyond any throw of the robot, small enough that every error and
/// reward stays finite.
pub const MAX_GOAL_COORDINATE: f64 = 10.0;
/// Most goals in a `cycle` or `sequence` schedule \[ours\].
pub const MAX_GOALS: usize = 100_000;
/// Most throws of an episode, [`EnvConfig::max_throws`](crate::EnvConfig::max_throws)
/// \[ours\] (here, beside the schedules it bounds, so that the environment and its goals
/// read it from one place).
pub const MAX_THROWS: u32 = 1_000_000;
/// Largest `switch_at` and `throws_per_goal` \[ours\]: the most throws of an episode
/// ([`MAX_THROWS`]).
pub const MAX_GOAL_THROWS: u32 = MAX_THROWS;

/// Both coordinates of `g` finite and within ±[`MAX_GOAL_COORDINATE`].
fn in_box(field: &'static str, g: &[f64; 2]) -> Result<(), ConfigError> {
    g.iter()
        .try_for_each(|&v| bounded(field, v, -MAX_GOAL_COORDINATE, MAX_GOAL_COORDINATE, "m"))
}

/// A named run of consecutive throws of an episode that aim at one goal (or one phase of a
/// scenario), the unit the metrics of SPEC §11 are counted over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GoalSegment {
    /// Segment name, e.g. `goal-1`.
    pub name: &'static str,
    /// Index of its first throw, 0-based.
    pub start: u32,
    /// Number of throws.
    pub len: u32,
}

/// The paper's experiment as segments: `goal-1` (throws 1–17) and `goal-2` (18–32), from
/// [`PAPER_SWITCH_THROW`] and [`PAPER_THROWS`].
pub const PAPER_SEGMENTS: [GoalSegment; 2] = [
    GoalSegment {
        name: "goal-1",
        start: 0,
        len: PAPER_SWITCH_THROW - 1,
    },
    GoalSegment {
        name: "goal-2",
        start: PAPER_SWITCH_THROW - 1,
        len: PAPER_THROWS - (PAPER_SWITCH_THROW - 1),
    },
];

/// The standard goal region G = [0.10, 0.25] × [0.30, 0.36] m \[ours, issue #10\]: where a
/// converged command holds ε on at least 95 % of identical throws at every point of a
/// 6 × 3 grid (`throwlab floor`, 0.99 at worst on ten seeds; docs/site/noise-floor.md). The
/// paper's two goals lie in it. SPEC §7's region, [`REACHABLE_GOAL_REGION`], was shrunk to
/// it: in that region's fast corner the friction-governed release moves the apex by more
/// than ε for every command of the goal's family.
pub const STANDARD_GOAL_REGION: GoalRegion = GoalRegion {
    x: [0.10, 0.25],
    y: [0.30, 0.36],
};

/// SPEC §7's goal region [0.10, 0.35] × [0.30, 0.42] m, G before issue #10. Every goal in
/// it is reachable by the nominal model inside the actuator region (checked on a grid in
/// `throwlab-agents`' inverse-problem tests), and the `"rl"` action box covers its
/// commands; a perfect learner cannot hold ε in its corner x ≥ 0.30, y ≥ 0.36.
pub const REACHABLE_GOAL_REGION: GoalRegion = GoalRegion {
    x: [0.10, 0.35],
    y: [0.30, 0.42],
};

/// An axis-aligned box of goals, m; bounds \[ours\]: inside |x|, |y| ≤ [`MAX_GOAL_COORDINATE`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalRegion {
    /// x range [min, max], m.
    pub x: [f64; 2],
    /// y range [min, max], m.
    pub y: [f64; 2],
}

impl GoalRegion {
    /// `goal` mapped affinely onto [−1, 1]² (the region's corners to the square's): the
    /// scaled goal of the observation ([`crate::ObservationMode::Scaled`]) and the
    /// transfer learners' goal features. Goals outside the region map outside the square.
    pub fn to_unit_square(&self, goal: [f64; 2]) -> [f64; 2] {
        let unit = |v: f64, [lo, hi]: [f64; 2]| 2.0 * (v - lo) / (hi - lo) - 1.0;
        [unit(goal[0], self.x), unit(goal[1], self.y)]
    }
}

/// Which goal each throw aims at. Bounds \[ours\]: every goal inside |x|, |y| ≤
/// [`MAX_GOAL_COORDINATE`] = 10 m, lists of at most [`MAX_GOALS`] goals, throw counts in
/// [1, [`MAX_GOAL_THROWS`]] ([`GoalSchedule::validate`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
#[non_exhaustive]
pub enum GoalSchedule {
    /// One goal for the whole episode.
    Fixed {
        /// (x, y), m.
        goal: [f64; 2],
    },
    /// `first` until throw `switch_at` − 1, then `second` (1-based throw numbers). The
    /// paper's experiment is `GoalSchedule::paper()`.
    Switch {
        /// Goal of the first throws, m.
        first: [f64; 2],
        /// Goal from throw `switch_at` on, m.
        second: [f64; 2],
        /// 1-based number of the first throw aimed at `second`.
        switch_at: u32,
    },
    /// Cycles through `goals`, `throws_per_goal` throws each (juggling is two goals, one
    /// throw each).
    Cycle {
        /// The goals, m; at least one.
        goals: Vec<[f64; 2]>,
        /// Consecutive throws at each goal, ≥ 1.
        throws_per_goal: u32,
    },
    /// An explicit goal per throw; throws past the end aim at the last goal (the
    /// scenarios `juggle` and `storage` are sequences).
    Sequence {
        /// Goal of throw i (0-based), m; at least one.
        goals: Vec<[f64; 2]>,
    },
    /// A goal drawn uniformly from `region` at every reset.
    Random {
        /// Where goals are drawn from.
        region: GoalRegion,
    },
}

impl Default for GoalSchedule {
    fn default() -> Self {
        GoalSchedule::paper()
    }
}

impl GoalSchedule {
    /// The paper's schedule: (0.10, 0.30) m, then (0.15, 0.35) m from throw 18.
    pub fn paper() -> Self {
        GoalSchedule::Switch {
            first: PAPER_FIRST_GOAL,
            second: PAPER_SECOND_GOAL,
            switch_at: PAPER_SWITCH_THROW,
        }
    }

    /// A random goal per episode from the standard region G.
    pub fn random_standard() -> Self {
        GoalSchedule::Random {
            region: STANDARD_GOAL_REGION,
        }
    }

    /// Checks the schedule: every goal (and a random region) inside the box
    /// |x|, |y| ≤ [`MAX_GOAL_COORDINATE`], at most [`MAX_GOALS`] goals in a list, and the
    /// throw counts in [1, [`MAX_GOAL_THROWS`]]; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |reason: &str| {
            Err(ConfigError::GoalSchedule {
                reason: reason.to_owned(),
            })
        };
        let list = |goals: &[[f64; 2]]| {
            if goals.is_empty() {
                return bad("goals.goals must hold at least one goal");
            }
            if goals.len() > MAX_GOALS {
                return Err(out_of_bounds(
                    "goals.goals",
                    goals.len() as f64,
                    1.0,
                    MAX_GOALS as f64,
                    "goals",
                ));
            }
            goals.iter().try_for_each(|g| in_box("goals.goals", g))
        };
        let count = |field: &'static str, n: u32| {
            if (1..=MAX_GOAL_THROWS).contains(&n) {
                Ok(())
            } else {
                Err(out_of_bounds(
                    field,
                    f64::from(n),
                    1.0,
                    f64::from(MAX_GOAL_THROWS),
                    "throws",
                ))
            }
        };
        match self {
            GoalSchedule::Fixed { goal } => in_box("goals.goal", goal)?,
            GoalSchedule::Switch {
                first,
                second,
                switch_at,
            } => {
                in_box("goals.first", first)?;
                in_box("goals.second", second)?;
                count("goals.switch_at", *switch_at)?;
            }
            GoalSchedule::Cycle {
                goals,
                throws_per_goal,
            } => {
                list(goals)?;
                count("goals.throws_per_goal", *throws_per_goal)?;
            }
            GoalSchedule::Sequence { goals } => list(goals)?,
            GoalSchedule::Random { region } => {
                range("goals.region.x", region.x)?;
                range("goals.region.y", region.y)?;
                in_box("goals.region.x", &region.x)?;
                in_box("goals.region.y", &region.y)?;
            }
        }
        Ok(())
    }

    /// The goal of throw `index` (0-based) of an episode whose reset drew `drawn`.
    pub fn goal(&self, index: u32, drawn: [f64; 2]) -> [f64; 2] {
        match self {
            GoalSchedule::Fixed { goal } => *goal,
            GoalSchedule::Switch {
                first,
                second,
                switch_at,
            } => {
                if index + 1 >= *switch_at {
                    *second
                } else {
                    *first
                }
            }
            GoalSchedule::Cycle {
                goals,
                throws_per_goal,
            } => {
                let k = (index / throws_per_goal) as usize % goals.len();
                goals[k]
            }
            GoalSchedule::Sequence { goals } => goals[(index as usize).min(goals.len() - 1)],
            GoalSchedule::Random { .. } => drawn,
        }
    }

    /// The region a random schedule draws from, if random.
    pub fn region(&self) -> Option<GoalRegion> {
        match self {
            GoalSchedule::Random { region } => Some(*region),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_square_maps_corners_and_centre_of_both_regions() {
        for r in [STANDARD_GOAL_REGION, REACHABLE_GOAL_REGION] {
            assert_eq!(r.to_unit_square([r.x[0], r.y[0]]), [-1.0, -1.0]);
            assert_eq!(r.to_unit_square([r.x[1], r.y[1]]), [1.0, 1.0]);
            let c = r.to_unit_square([0.5 * (r.x[0] + r.x[1]), 0.5 * (r.y[0] + r.y[1])]);
            assert!(c[0].abs() < 1e-12 && c[1].abs() < 1e-12, "{c:?}");
        }
        // Outside the region, outside the square.
        let [xi, eta] = STANDARD_GOAL_REGION.to_unit_square([0.30, 0.42]);
        assert!(xi > 1.0 && eta > 1.0);
    }

    #[test]
    fn paper_schedule_switches_at_throw_18() {
        let s = GoalSchedule::paper();
        assert_eq!(s.goal(16, [0.0; 2]), PAPER_FIRST_GOAL); // throw 17
        assert_eq!(s.goal(17, [0.0; 2]), PAPER_SECOND_GOAL); // throw 18
    }

    #[test]
    fn cycle_alternates() {
        let s = GoalSchedule::Cycle {
            goals: vec![[0.1, 0.3], [0.2, 0.4]],
            throws_per_goal: 2,
        };
        let g: Vec<_> = (0..6).map(|i| s.goal(i, [0.0; 2])[0]).collect();
        assert_eq!(g, vec![0.1, 0.1, 0.2, 0.2, 0.1, 0.1]);
    }

    #[test]
    fn bad_schedules_are_rejected() {
        assert!(
            GoalSchedule::Cycle {
                goals: vec![],
                throws_per_goal: 1
            }
            .validate()
            .is_err()
        );
        assert!(
            GoalSchedule::Fixed {
                goal: [f64::NAN, 0.3]
            }
            .validate()
            .is_err()
        );
        assert!(
            GoalSchedule::Random {
                region: GoalRegion {
                    x: [0.3, 0.1],
                    y: [0.3, 0.4]
                }
            }
            .validate()
            .is_err()
        );
    }
}
