//! Scenarios (SPEC §11): goal sequences with named segments, under any noise preset.
//!
//! | name | throws | goals | segments |
//! |---|---|---|---|
//! | `paper` | 32 | (0.10, 0.30) m, then (0.15, 0.35) m from throw 18 [paper, Sec. IV] | `goal-1` (1–17), `goal-2` (18–32) |
//! | `random-goal` | 24 | one goal per episode, uniform in G = [0.10, 0.35] × [0.30, 0.42] m | `goal` |
//! | `juggle` | 32 | A = (0.10, 0.30), B = (0.20, 0.38): 10 learning throws each, then 12 alternating [paper, video task 3] [ours: goals] | `learn-a`, `learn-b`, `alternate` |
//! | `storage` | 42 | three boxes (0.12, 0.32), (0.20, 0.36), (0.30, 0.40): 10 learning throws each, then 12 in turn [paper, video task 2] [ours: goals] | `learn-1..3`, `in-turn` |
//! | `budget` | 400 | one goal per episode from the fixed set [`BUDGET_GOALS`] (seed s throws at goal s mod 8), held for all 400 throws [ours] | `goal` |
//!
//! `budget` is the long-horizon comparison: model-free learners need hundreds of throws
//! where the model-based ones need a few, so its metrics add the error at each of
//! [`BUDGETS`] ([`crate::metrics::SegmentMetrics::error_at_budget_mm`]). Its goal set is a
//! 4 × 2 grid over G = [0.10, 0.35] × [0.30, 0.42] m, inset from G's edges by 0.02–0.03 m,
//! and the goal is a function of the seed, so 32 seeds (or the tuning seeds 1000…1031)
//! throw 4 times at each goal: the seeds are stratified over G.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use throwlab_env::{EnvConfig, GoalSchedule, NoisePreset, PAPER_SEGMENTS};

/// The scenarios of SPEC §11.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ScenarioKind {
    /// The paper's experiment.
    Paper,
    /// A random goal in G per episode.
    RandomGoal,
    /// Two goals learned, then alternated.
    Juggle,
    /// Three goals learned in advance, then thrown to in turn.
    Storage,
    /// One goal of [`BUDGET_GOALS`] per episode (by seed), 400 throws.
    Budget,
}

/// The goals of the `budget` scenario, m \[ours\]: x ∈ {0.12, 0.19, 0.26, 0.33} ×
/// y ∈ {0.32, 0.40}, spread over G; the episode with seed s throws at `BUDGET_GOALS[s % 8]`.
pub const BUDGET_GOALS: [[f64; 2]; 8] = [
    [0.12, 0.32],
    [0.19, 0.32],
    [0.26, 0.32],
    [0.33, 0.32],
    [0.12, 0.40],
    [0.19, 0.40],
    [0.26, 0.40],
    [0.33, 0.40],
];

/// Throws per `budget` episode \[ours\].
pub const BUDGET_THROWS: usize = 400;

/// The budgets B at which the `budget` scenario reports the error (median ‖e‖ over the
/// throws B − 4 … B, 1-based) \[ours\].
pub const BUDGETS: [usize; 7] = [8, 16, 32, 64, 128, 256, 400];

impl ScenarioKind {
    /// All scenarios.
    pub const ALL: [ScenarioKind; 5] = [
        ScenarioKind::Paper,
        ScenarioKind::RandomGoal,
        ScenarioKind::Juggle,
        ScenarioKind::Storage,
        ScenarioKind::Budget,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::Paper => "paper",
            ScenarioKind::RandomGoal => "random-goal",
            ScenarioKind::Juggle => "juggle",
            ScenarioKind::Storage => "storage",
            ScenarioKind::Budget => "budget",
        }
    }
}

impl fmt::Display for ScenarioKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error for an unknown scenario name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown scenario `{0}`: use one of paper, random-goal, juggle, storage, budget")]
pub struct UnknownScenario(pub String);

impl FromStr for ScenarioKind {
    type Err = UnknownScenario;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ScenarioKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownScenario(s.to_owned()))
    }
}

/// A named run of consecutive throws, the unit of the metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Name, e.g. `goal-1`.
    pub name: String,
    /// 0-based index of its first throw.
    pub start: usize,
    /// Number of throws.
    pub len: usize,
}

/// A scenario under a noise preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Which scenario.
    pub kind: ScenarioKind,
    /// Noise preset.
    pub preset: NoisePreset,
    /// The environment it runs in.
    pub env: EnvConfig,
    /// Its segments, covering every throw.
    pub segments: Vec<Segment>,
}

fn seg(name: &str, start: usize, len: usize) -> Segment {
    Segment {
        name: name.to_owned(),
        start,
        len,
    }
}

impl Scenario {
    /// The scenario `kind` under `preset`.
    pub fn new(kind: ScenarioKind, preset: NoisePreset) -> Self {
        let mut env = EnvConfig::preset(preset);
        let (goals, segments) = match kind {
            ScenarioKind::Paper => (
                GoalSchedule::paper(),
                PAPER_SEGMENTS
                    .iter()
                    .map(|s| seg(s.name, s.start as usize, s.len as usize))
                    .collect(),
            ),
            ScenarioKind::RandomGoal => (GoalSchedule::random_standard(), vec![seg("goal", 0, 24)]),
            ScenarioKind::Juggle => {
                let (a, b) = ([0.10, 0.30], [0.20, 0.38]);
                let mut g = vec![a; 10];
                g.extend([b; 10]);
                for i in 0..12 {
                    g.push(if i % 2 == 0 { a } else { b });
                }
                (
                    GoalSchedule::Sequence { goals: g },
                    vec![
                        seg("learn-a", 0, 10),
                        seg("learn-b", 10, 10),
                        seg("alternate", 20, 12),
                    ],
                )
            }
            ScenarioKind::Storage => {
                let boxes = [[0.12, 0.32], [0.20, 0.36], [0.30, 0.40]];
                let mut g = Vec::new();
                for b in boxes {
                    g.extend([b; 10]);
                }
                for i in 0..12 {
                    g.push(boxes[i % 3]);
                }
                (
                    GoalSchedule::Sequence { goals: g },
                    vec![
                        seg("learn-1", 0, 10),
                        seg("learn-2", 10, 10),
                        seg("learn-3", 20, 10),
                        seg("in-turn", 30, 12),
                    ],
                )
            }
            ScenarioKind::Budget => (
                GoalSchedule::Fixed {
                    goal: BUDGET_GOALS[0],
                },
                vec![seg("goal", 0, BUDGET_THROWS)],
            ),
        };
        env.goals = goals;
        env.max_throws = segments.iter().map(|s| s.len).sum::<usize>() as u32;
        Scenario {
            kind,
            preset,
            env,
            segments,
        }
    }

    /// The environment of the episode with `seed`: [`Scenario::env`], except that the
    /// `budget` scenario throws at `BUDGET_GOALS[seed % 8]`.
    pub fn env_for_seed(&self, seed: u64) -> EnvConfig {
        let mut env = self.env.clone();
        if self.kind == ScenarioKind::Budget {
            env.goals = GoalSchedule::Fixed {
                goal: BUDGET_GOALS[(seed % BUDGET_GOALS.len() as u64) as usize],
            };
        }
        env
    }

    /// Throws per episode.
    pub fn throws(&self) -> usize {
        self.env.max_throws as usize
    }

    /// Name of the segment that holds the 0-based throw `index` (empty if none does).
    pub fn segment_of(&self, index: usize) -> &str {
        self.segments
            .iter()
            .find(|s| (s.start..s.start + s.len).contains(&index))
            .map_or("", |s| s.name.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use throwlab_env::GoalRegion;

    #[test]
    fn budget_goals_are_inside_g_and_stratified_by_seed() {
        let g: GoalRegion = throwlab_env::STANDARD_GOAL_REGION;
        let s = Scenario::new(ScenarioKind::Budget, NoisePreset::Paper);
        assert_eq!(s.throws(), BUDGET_THROWS);
        let mut seen = [0usize; 8];
        for seed in 1000..1032u64 {
            let GoalSchedule::Fixed { goal } = s.env_for_seed(seed).goals else {
                panic!("budget episodes hold one goal");
            };
            assert!(
                g.x[0] <= goal[0] && goal[0] <= g.x[1] && g.y[0] <= goal[1] && goal[1] <= g.y[1]
            );
            seen[BUDGET_GOALS.iter().position(|b| *b == goal).unwrap()] += 1;
        }
        assert_eq!(seen, [4; 8]);
        // Other scenarios do not depend on the seed.
        let p = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
        assert_eq!(p.env_for_seed(5), p.env);
    }

    #[test]
    fn every_scenario_name_round_trips() {
        for k in ScenarioKind::ALL {
            assert_eq!(k.name().parse::<ScenarioKind>().unwrap(), k);
        }
        assert!(
            "budgets"
                .parse::<ScenarioKind>()
                .unwrap_err()
                .to_string()
                .contains("budget")
        );
    }
}
