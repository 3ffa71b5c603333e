//! Scenarios (SPEC §11): goal sequences with named segments, under any noise preset.
//!
//! | name | throws | goals | segments |
//! |---|---|---|---|
//! | `paper` | 32 | (0.10, 0.30) m, then (0.15, 0.35) m from throw 18 [paper, Sec. IV] | `goal-1` (1–17), `goal-2` (18–32) |
//! | `random-goal` | 24 | one goal per episode, uniform in G = [0.10, 0.25] × [0.30, 0.36] m | `goal` |
//! | `juggle` | 32 | A = (0.10, 0.30), B = (0.22, 0.35): 10 learning throws each, then 12 alternating [paper, video task 3] [ours: goals] | `learn-a`, `learn-b`, `alternate` |
//! | `storage` | 42 | three boxes (0.12, 0.32), (0.18, 0.35), (0.24, 0.31): 10 learning throws each, then 12 in turn [paper, video task 2] [ours: goals] | `learn-1..3`, `in-turn` |
//! | `budget` | 400 | one goal per episode from the fixed set [`BUDGET_GOALS`] (seed s throws at goal s mod 8), held for all 400 throws \[ours\] | `goal` |
//! | `generalize` | 102 | the three [`GENERALIZE_LEARNED_GOALS`], 10 throws each, then 12 unseen goals ([`unseen_goals`], a function of the seed), 6 throws each [ours, issue #14] | `learn` (1–30), `unseen` (31–102) |
//!
//! `budget` is the long-horizon comparison: model-free learners need hundreds of throws
//! where the model-based ones need a few, so its metrics add the error at each of
//! [`BUDGETS`] ([`crate::metrics::SegmentMetrics::error_at_budget_mm`]). Its goal set is a
//! 4 × 2 grid over G = [0.10, 0.25] × [0.30, 0.36] m, inset from G's edges by 0.01–0.02 m,
//! and the goal is a function of the seed, so 32 seeds (or the tuning seeds 1000…1031)
//! throw 4 times at each goal: the seeds are stratified over G.
//!
//! `generalize` asks whether what a learner learned at a few goals carries to goals it has
//! never thrown at (issue #14). Its segments hold several goals each, so throws to ε and
//! the held fraction are counted per goal (1-based within that goal's throws) and the
//! first-throw error is taken at each new goal ([`crate::metrics`]).
//!
//! The learned goals are the corners of a triangle that spans G \[ours\]: two low goals near
//! G's bottom corners and one high goal in the middle of the top edge, each inset from G's
//! edges by 0.01–0.02 m. Three non-collinear goals determine an affine function of the
//! goal exactly, so a regression on the features (1, x, y) is well posed; the triangle
//! covers about a third of G, so about half of the unseen goals are interpolated and the
//! farthest (G's top corners) lie about 0.06 m outside it.
//!
//! The unseen goals are stratified uniformly over G \[ours\]: G is cut into a 4 × 3 grid of
//! cells, one goal is drawn uniformly in each cell, redrawn while it lies within
//! [`UNSEEN_MIN_DISTANCE`] of a learned goal, and the 12 goals are thrown at in an order
//! shuffled by the seed. Everything is drawn from a generator seeded by the episode seed
//! alone, so the goals are a deterministic function of the seed (and the same for every
//! learner).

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
    /// Three goals learned, then 12 unseen goals (by seed).
    Generalize,
}

/// The goals of the `budget` scenario, m \[ours\]: x ∈ {0.12, 0.16, 0.20, 0.24} ×
/// y ∈ {0.31, 0.35}, spread over G; the episode with seed s throws at `BUDGET_GOALS[s % 8]`.
pub const BUDGET_GOALS: [[f64; 2]; 8] = [
    [0.12, 0.31],
    [0.16, 0.31],
    [0.20, 0.31],
    [0.24, 0.31],
    [0.12, 0.35],
    [0.16, 0.35],
    [0.20, 0.35],
    [0.24, 0.35],
];

/// The goals learned first in the `generalize` scenario, m \[ours\] (see the module doc).
pub const GENERALIZE_LEARNED_GOALS: [[f64; 2]; 3] = [[0.12, 0.31], [0.23, 0.31], [0.175, 0.35]];

/// Throws at each learned goal of `generalize` \[ours, issue #14\].
pub const LEARNED_THROWS: usize = 10;

/// Unseen goals per `generalize` episode \[ours, issue #14\].
pub const UNSEEN_GOALS: usize = 12;

/// Throws at each unseen goal of `generalize` \[ours, issue #14\].
pub const UNSEEN_THROWS: usize = 6;

/// Smallest distance of an unseen goal from every learned goal, m \[ours\]: 3 ε, so an
/// unseen goal is never one the learner has effectively thrown at (6 ε before issue #10
/// shrank G; its cells are now 0.0375 × 0.02 m).
pub const UNSEEN_MIN_DISTANCE: f64 = 0.015;

/// Salt of the generator of the unseen goals \[ours\].
const UNSEEN_SALT: u64 = 0x6765_6E65_7261_6C69;

/// The 12 unseen goals of the `generalize` episode with `seed`, in throwing order (see
/// the module doc): one uniform draw per cell of a 4 × 3 grid over
/// G = [0.10, 0.25] × [0.30, 0.36] m, at least [`UNSEEN_MIN_DISTANCE`] from every goal of
/// [`GENERALIZE_LEARNED_GOALS`], order shuffled. Deterministic in `seed`.
pub fn unseen_goals(seed: u64) -> Vec<[f64; 2]> {
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};
    let g = throwlab_env::STANDARD_GOAL_REGION;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed ^ UNSEEN_SALT);
    let (nx, ny) = (4, 3);
    let (wx, wy) = ((g.x[1] - g.x[0]) / nx as f64, (g.y[1] - g.y[0]) / ny as f64);
    let far = |p: &[f64; 2]| {
        GENERALIZE_LEARNED_GOALS
            .iter()
            .all(|l| (p[0] - l[0]).hypot(p[1] - l[1]) >= UNSEEN_MIN_DISTANCE)
    };
    let mut goals = Vec::with_capacity(UNSEEN_GOALS);
    for j in 0..ny {
        for i in 0..nx {
            let (x0, y0) = (g.x[0] + i as f64 * wx, g.y[0] + j as f64 * wy);
            // Every cell keeps a part farther than the minimum distance (its half-diagonal,
            // 0.021 m, exceeds 0.015 m), so the redraws end; the cap is a guard.
            let mut p = [x0 + 0.5 * wx, y0 + 0.5 * wy];
            for _ in 0..100_000 {
                p = [x0 + wx * rng.random::<f64>(), y0 + wy * rng.random::<f64>()];
                if far(&p) {
                    break;
                }
            }
            goals.push(p);
        }
    }
    goals.shuffle(&mut rng);
    goals
}

/// The goal of every throw of the `generalize` episode with `seed`.
fn generalize_goals(seed: u64) -> Vec<[f64; 2]> {
    let mut g = Vec::with_capacity(3 * LEARNED_THROWS + UNSEEN_GOALS * UNSEEN_THROWS);
    for l in GENERALIZE_LEARNED_GOALS {
        g.extend([l; LEARNED_THROWS]);
    }
    for u in unseen_goals(seed) {
        g.extend([u; UNSEEN_THROWS]);
    }
    g
}

/// Throws per `budget` episode \[ours\].
pub const BUDGET_THROWS: usize = 400;

/// The budgets B at which the `budget` scenario reports the error (median ‖e‖ over the
/// throws B − 4 … B, 1-based) \[ours\].
pub const BUDGETS: [usize; 7] = [8, 16, 32, 64, 128, 256, 400];

impl ScenarioKind {
    /// All scenarios.
    pub const ALL: [ScenarioKind; 6] = [
        ScenarioKind::Paper,
        ScenarioKind::RandomGoal,
        ScenarioKind::Juggle,
        ScenarioKind::Storage,
        ScenarioKind::Budget,
        ScenarioKind::Generalize,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::Paper => "paper",
            ScenarioKind::RandomGoal => "random-goal",
            ScenarioKind::Juggle => "juggle",
            ScenarioKind::Storage => "storage",
            ScenarioKind::Budget => "budget",
            ScenarioKind::Generalize => "generalize",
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
#[error(
    "unknown scenario `{0}`: use one of paper, random-goal, juggle, storage, budget, generalize"
)]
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
                let (a, b) = ([0.10, 0.30], [0.22, 0.35]);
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
                let boxes = [[0.12, 0.32], [0.18, 0.35], [0.24, 0.31]];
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
            ScenarioKind::Generalize => (
                GoalSchedule::Sequence {
                    goals: generalize_goals(0),
                },
                vec![
                    seg("learn", 0, 3 * LEARNED_THROWS),
                    seg("unseen", 3 * LEARNED_THROWS, UNSEEN_GOALS * UNSEEN_THROWS),
                ],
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
    /// `budget` scenario throws at `BUDGET_GOALS[seed % 8]` and the `generalize` scenario
    /// at the unseen goals of `seed` ([`unseen_goals`]; [`Scenario::env`] holds seed 0's).
    pub fn env_for_seed(&self, seed: u64) -> EnvConfig {
        let mut env = self.env.clone();
        match self.kind {
            ScenarioKind::Budget => {
                env.goals = GoalSchedule::Fixed {
                    goal: BUDGET_GOALS[(seed % BUDGET_GOALS.len() as u64) as usize],
                };
            }
            ScenarioKind::Generalize => {
                env.goals = GoalSchedule::Sequence {
                    goals: generalize_goals(seed),
                };
            }
            _ => {}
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
    fn unseen_goals_are_stratified_in_g_far_from_the_learned_and_fixed_by_the_seed() {
        let g: GoalRegion = throwlab_env::STANDARD_GOAL_REGION;
        let s = Scenario::new(ScenarioKind::Generalize, NoisePreset::Paper);
        assert_eq!(s.throws(), 102);
        for seed in 0..64u64 {
            let u = unseen_goals(seed);
            assert_eq!(u.len(), UNSEEN_GOALS);
            let mut cells = [0usize; 12];
            for p in &u {
                assert!(g.x[0] <= p[0] && p[0] <= g.x[1] && g.y[0] <= p[1] && p[1] <= g.y[1]);
                for l in GENERALIZE_LEARNED_GOALS {
                    assert!(
                        (p[0] - l[0]).hypot(p[1] - l[1]) >= UNSEEN_MIN_DISTANCE,
                        "{p:?}"
                    );
                }
                let i = ((4.0 * (p[0] - g.x[0]) / (g.x[1] - g.x[0])) as usize).min(3);
                let j = ((3.0 * (p[1] - g.y[0]) / (g.y[1] - g.y[0])) as usize).min(2);
                cells[j * 4 + i] += 1;
            }
            assert_eq!(cells, [1; 12], "one goal per cell");
            // Same seed, same bits.
            let again = unseen_goals(seed);
            assert!(
                u.iter()
                    .zip(&again)
                    .all(|(a, b)| a[0].to_bits() == b[0].to_bits()
                        && a[1].to_bits() == b[1].to_bits())
            );
            let GoalSchedule::Sequence { goals } = s.env_for_seed(seed).goals else {
                panic!("generalize throws a sequence");
            };
            assert_eq!(goals.len(), 102);
            assert_eq!(goals[29], GENERALIZE_LEARNED_GOALS[2]);
            assert_eq!(goals[30], u[0]);
            assert_eq!(goals[101], u[11]);
        }
        assert_ne!(unseen_goals(1), unseen_goals(2));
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
