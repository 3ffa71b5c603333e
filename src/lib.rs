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

/// The Rust blocks of the README and of the documentation site (`docs/`, built by MkDocs,
/// `mkdocs.yml`) as doctests: `cargo test --doc -p throwlab` compiles and runs them, so a
/// snippet that stops compiling fails CI. Every other block is marked with its language.
#[cfg(doctest)]
pub mod site_docs {
    #[doc = include_str!("../README.md")]
    pub struct Readme;
    #[doc = include_str!("../docs/index.md")]
    pub struct Index;
    #[doc = include_str!("../docs/site/leaderboard.md")]
    pub struct SiteLeaderboard;
    #[doc = include_str!("../docs/site/noise-floor.md")]
    pub struct SiteNoiseFloor;
    #[doc = include_str!("../docs/site/reproducibility.md")]
    pub struct SiteReproducibility;
    #[doc = include_str!("../docs/site/rl-recipes.md")]
    pub struct SiteRlRecipes;
    #[doc = include_str!("../docs/site/robot.md")]
    pub struct SiteRobot;
    #[doc = include_str!("../docs/site/scenarios.md")]
    pub struct SiteScenarios;
    #[doc = include_str!("../docs/site/speed.md")]
    pub struct SiteSpeed;
    #[doc = include_str!("../docs/site/step-api.md")]
    pub struct SiteStepApi;
    #[doc = include_str!("../docs/site/learners/black-box.md")]
    pub struct SiteLearnersBlackBox;
    #[doc = include_str!("../docs/site/learners/byo.md")]
    pub struct SiteLearnersByo;
    #[doc = include_str!("../docs/site/learners/index.md")]
    pub struct SiteLearnersIndex;
    #[doc = include_str!("../docs/site/learners/model-based.md")]
    pub struct SiteLearnersModelBased;
    #[doc = include_str!("../docs/site/learners/model-free.md")]
    pub struct SiteLearnersModelFree;
    #[doc = include_str!("../docs/site/learners/rl.md")]
    pub struct SiteLearnersRl;
}
