//! Scenarios (SPEC §11): goal sequences with named segments, under any noise preset.
//!
//! | name | throws | goals | segments |
//! |---|---|---|---|
//! | `paper` | 32 | (0.10, 0.30) m, then (0.15, 0.35) m from throw 18 [paper, Sec. IV] | `goal-1` (1–17), `goal-2` (18–32) |
//! | `random-goal` | 24 | one goal per episode, uniform in G = [0.10, 0.35] × [0.30, 0.42] m | `goal` |
//! | `juggle` | 32 | A = (0.10, 0.30), B = (0.20, 0.38): 10 learning throws each, then 12 alternating [paper, video task 3] [ours: goals] | `learn-a`, `learn-b`, `alternate` |
//! | `storage` | 42 | three boxes (0.12, 0.32), (0.20, 0.36), (0.30, 0.40): 10 learning throws each, then 12 in turn [paper, video task 2] [ours: goals] | `learn-1..3`, `in-turn` |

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
}

impl ScenarioKind {
    /// All scenarios.
    pub const ALL: [ScenarioKind; 4] = [
        ScenarioKind::Paper,
        ScenarioKind::RandomGoal,
        ScenarioKind::Juggle,
        ScenarioKind::Storage,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::Paper => "paper",
            ScenarioKind::RandomGoal => "random-goal",
            ScenarioKind::Juggle => "juggle",
            ScenarioKind::Storage => "storage",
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
#[error("unknown scenario `{0}`: use one of paper, random-goal, juggle, storage")]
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
