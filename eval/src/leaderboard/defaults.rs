//! The defaults of a leaderboard run ([`LeaderboardConfig::default`](super::LeaderboardConfig),
//! `throwlab leaderboard`, Python's `throwlab.sweep` through `_native`): written here once.

use throwlab_env::NoisePreset;

/// Seeds per (learner, scenario, preset) when none are given: seeds 0..32; the tuner keeps
/// off them ([`EVALUATION_SEEDS`](crate::tune::EVALUATION_SEEDS)).
pub const DEFAULT_SEEDS: u64 = 32;

/// The noise presets of a run when none are given.
pub const DEFAULT_PRESETS: [NoisePreset; 3] = [
    NoisePreset::Paper,
    NoisePreset::Windy,
    NoisePreset::NoisyCamera,
];
