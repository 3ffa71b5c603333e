//! # throwlab
//!
//! Learning to throw with a one-joint robot arm: the facade of the workspace.
//!
//! * [`env`](mod@env) (crate `throwlab-env`): the stochastic simulator and its step API.
//! * [`agents`] (crate `throwlab-agents`): the paper's throwing model and learner, and
//!   the baselines.
//! * [`eval`] (crate `throwlab-eval`): the runner, observers, scenarios, metrics, figures
//!   and the leaderboard.
//!
//! The `throwlab` binary reproduces the paper's experiment (`throwlab reproduce`), throws
//! single commands (`throwlab throw`), runs the leaderboard and maps the noise floor over
//! the goal region (`throwlab floor`).

pub use throwlab_agents as agents;
pub use throwlab_env as env;
pub use throwlab_eval as eval;
