//! The registry names of the learners that need the cargo feature `torch`: compiled with
//! or without it, so that the built-in table names them (and external episodes named
//! after them keep their class) whichever features are on, and the `ppo` module reads its
//! names from here rather than from the table that builds it (no import cycle).

/// The registry name of `ppo-residual` (its entry in [`super::builtin`]).
pub const PPO_RESIDUAL: &str = "ppo-residual";

/// The registry name of `ppo-finetune` (its entry in [`super::builtin`]).
pub const PPO_FINETUNE: &str = "ppo-finetune";

/// The registry name of `ppo` (its entry in [`super::builtin`]).
pub const PPO: &str = "ppo";
