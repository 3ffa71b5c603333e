//! The vectorised environment (SPEC §7): N environments stepped in parallel with rayon into
//! buffers allocated once.
//!
//! Results equal stepping each environment alone, bit for bit, on any thread count: each
//! environment owns its RNG, and `reset(Some(seed))` seeds environment i with
//! [`derive_seed`]`(seed, i)`.
//!
//! Autoreset follows Gymnasium's `NEXT_STEP` mode when enabled: the step after an
//! environment's episode ended resets that environment instead of throwing (its action is
//! ignored, reward 0, both flags false, no report).

use rand::{RngCore, SeedableRng};
use rand_xoshiro::SplitMix64;
use rayon::prelude::*;

use crate::env::{ACTION_DIM, EnvConfig, OBS_DIM, ThrowEnv};
use crate::error::{ActionError, ConfigError, EnvError};
use crate::report::ThrowReport;
use crate::trajectory::ArmCommand;

/// The seed of environment `index` of a vector environment reset with `seed`: the first
/// output of SplitMix64 (`rand_xoshiro`) started at `seed ^ index·φ` with
/// φ = 0x9E37_79B9_7F4A_7C15, so neighbouring indices get unrelated streams.
pub fn derive_seed(seed: u64, index: usize) -> u64 {
    let start = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    SplitMix64::seed_from_u64(start).next_u64()
}

/// N throwing environments with shared configuration.
#[derive(Debug, Clone)]
pub struct VecThrowEnv {
    envs: Vec<ThrowEnv>,
    observations: Vec<f64>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    reports: Vec<Option<ThrowReport>>,
    needs_reset: Vec<bool>,
    commands: Vec<ArmCommand>,
    autoreset: bool,
}

/// Most environments of a [`VecThrowEnv`] \[ours\]; each holds its own frame buffer
/// (48 bytes per frame of [`crate::CameraConfig::max_frames`], 14 kB with the default
/// camera), and all of them together may hold at most [`MAX_TOTAL_FRAMES`] frames.
pub const MAX_NUM_ENVS: usize = 4096;
/// Most camera frames of all buffers of a [`VecThrowEnv`] together (about 800 MB) \[ours\].
pub const MAX_TOTAL_FRAMES: usize = 1 << 24;

impl VecThrowEnv {
    /// `num_envs` environments built from `config`, with `NEXT_STEP` autoreset on or off.
    pub fn new(config: EnvConfig, num_envs: usize, autoreset: bool) -> Result<Self, ConfigError> {
        if !(1..=MAX_NUM_ENVS).contains(&num_envs) {
            return Err(ConfigError::OutOfBounds {
                field: "num_envs",
                value: num_envs.to_string(),
                min: 1.0,
                max: MAX_NUM_ENVS as f64,
                unit: "environments",
            });
        }
        if num_envs.saturating_mul(config.sim.camera.max_frames()) > MAX_TOTAL_FRAMES {
            return Err(ConfigError::InvalidField {
                field: "num_envs",
                value: num_envs.to_string(),
                reason: "num_envs × camera.max_frames() exceeds 2^24 frames; use fewer environments or a shorter camera.window",
            });
        }
        let env = ThrowEnv::new(config)?;
        Ok(VecThrowEnv {
            envs: vec![env; num_envs],
            observations: vec![0.0; num_envs * OBS_DIM],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            reports: vec![None; num_envs],
            needs_reset: vec![false; num_envs],
            commands: vec![ArmCommand::new(-1.0, 1.0, -0.1); num_envs],
            autoreset,
        })
    }

    /// Number of environments.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Resets every environment (environment i with `derive_seed(seed, i)` when seeded).
    pub fn reset(&mut self, seed: Option<u64>) {
        for (i, env) in self.envs.iter_mut().enumerate() {
            let obs = env.reset(seed.map(|s| derive_seed(s, i)));
            self.observations[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&obs);
        }
        self.rewards.fill(0.0);
        self.terminated.fill(false);
        self.truncated.fill(false);
        self.reports.fill(None);
        self.needs_reset.fill(false);
    }

    /// Resets environment `index` alone (with `seed` as given, not derived) and writes its
    /// observation; its flags, reward and report are cleared. For callers that manage
    /// resets themselves (e.g. stable-baselines3's auto-reset on done, or Gymnasium's
    /// per-environment seeds).
    pub fn reset_one(&mut self, index: usize, seed: Option<u64>) -> Result<(), EnvError> {
        let len = self.envs.len();
        let env = self
            .envs
            .get_mut(index)
            .ok_or(EnvError::IndexOutOfRange { index, len })?;
        let obs = env.reset(seed);
        self.observations[index * OBS_DIM..(index + 1) * OBS_DIM].copy_from_slice(&obs);
        self.rewards[index] = 0.0;
        self.terminated[index] = false;
        self.truncated[index] = false;
        self.reports[index] = None;
        self.needs_reset[index] = false;
        Ok(())
    }

    /// Steps every environment with its raw command. All actions are checked first: on an
    /// error nothing is stepped.
    pub fn step(&mut self, actions: &[ArmCommand]) -> Result<(), EnvError> {
        if actions.len() != self.envs.len() {
            return Err(ActionError::BatchSize {
                expected: self.envs.len(),
                got: actions.len(),
            }
            .into());
        }
        for (i, (env, a)) in self.envs.iter().zip(actions).enumerate() {
            if self.autoreset && self.needs_reset[i] {
                a.validate()?;
            } else {
                env.check_step(a)?;
            }
        }
        self.commands.copy_from_slice(actions);
        self.step_checked();
        Ok(())
    }

    /// Steps every environment with a normalised action; `actions` holds N × 3 values,
    /// row-major.
    pub fn step_normalized(&mut self, actions: &[f64]) -> Result<(), EnvError> {
        if actions.len() != self.envs.len() * ACTION_DIM {
            return Err(ActionError::BatchSize {
                expected: self.envs.len(),
                got: actions.len() / ACTION_DIM,
            }
            .into());
        }
        for (i, env) in self.envs.iter().enumerate() {
            let a = &actions[i * ACTION_DIM..(i + 1) * ACTION_DIM];
            let c = env.config().action_box.to_command([a[0], a[1], a[2]])?;
            if !(self.autoreset && self.needs_reset[i]) {
                env.check_step(&c)?;
            }
            self.commands[i] = c;
        }
        self.step_checked();
        Ok(())
    }

    fn step_checked(&mut self) {
        let autoreset = self.autoreset;
        (
            self.envs.par_iter_mut(),
            self.observations.par_chunks_mut(OBS_DIM),
            self.rewards.par_iter_mut(),
            self.terminated.par_iter_mut(),
            self.truncated.par_iter_mut(),
            self.reports.par_iter_mut(),
            self.needs_reset.par_iter_mut(),
            self.commands.par_iter(),
        )
            .into_par_iter()
            // One throw is ~6 µs; chunks of 16 keep rayon's splitting and the cache lines
            // shared between threads' output slices negligible (256 envs on 2 threads,
            // criterion `vector_env`: 1.80x the 1-thread throughput with chunks of 8,
            // 1.85x with 16, 1.95x with 32, which would leave too few chunks for 16 cores).
            .with_min_len(16)
            .for_each(
                |(env, obs, reward, term, trunc, report, needs_reset, cmd)| {
                    if autoreset && *needs_reset {
                        obs.copy_from_slice(&env.reset(None));
                        *reward = 0.0;
                        *term = false;
                        *trunc = false;
                        *report = None;
                        *needs_reset = false;
                    } else {
                        let s = env.step_unchecked(*cmd);
                        obs.copy_from_slice(&s.observation);
                        *reward = s.reward;
                        *term = s.terminated;
                        *trunc = s.truncated;
                        *report = Some(s.report);
                        *needs_reset = s.terminated || s.truncated;
                    }
                },
            );
    }

    /// Observations, N × 8 row-major.
    pub fn observations(&self) -> &[f64] {
        &self.observations
    }

    /// Rewards of the last step.
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// `terminated` flags of the last step.
    pub fn terminated(&self) -> &[bool] {
        &self.terminated
    }

    /// `truncated` flags of the last step.
    pub fn truncated(&self) -> &[bool] {
        &self.truncated
    }

    /// Reports of the last step (`None` for environments that were autoreset).
    pub fn reports(&self) -> &[Option<ThrowReport>] {
        &self.reports
    }

    /// Environment `index`.
    pub fn env(&self, index: usize) -> Result<&ThrowEnv, EnvError> {
        self.envs.get(index).ok_or(EnvError::IndexOutOfRange {
            index,
            len: self.envs.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_are_unchanged_by_the_switch_to_rand_xoshiro() {
        // Values of the former hand-written SplitMix64 of (seed, index): the vector env's
        // streams, and every committed number built on them, depend on them.
        assert_eq!(derive_seed(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(derive_seed(42, 3), 0x6545_D3B4_8B05_C974);
    }
}
