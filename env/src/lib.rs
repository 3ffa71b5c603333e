//! # throwlab-env: a stochastic simulator of a one-joint throwing robot
//!
//! A one-joint arm flicks a beanbag off its tip and a 1 kHz camera measures the apex of
//! the flight, as in *Control for Throwing Manipulation by One Joint Robot* (the seed
//! paper). One [`ThrowEnv::step`] is one throw: the arm follows the paper's cubic
//! trajectory [paper, eq. 1–3] under a PD servo at 1 kHz with torque and speed limits, the
//! object leaves at the first instant the friction-governed throwing condition holds
//! [paper, eq. 10], flies with drag, and the camera's noisy frames are fitted by least
//! squares to estimate the apex [paper, Sec. III step 6].
//!
//! The modules follow the physics, one file per phase of a throw:
//!
//! | phase | module |
//! |---|---|
//! | desired trajectory u_cmd = (α, β, θs) | [`trajectory`] |
//! | PD servo, encoder, delay, torque–speed envelope | [`servo`] |
//! | arm equation of motion, RK4 | [`arm_dynamics`] |
//! | contact forces and the release condition | [`release`] |
//! | flight with drag and wind, true apex | [`flight`] |
//! | camera frames and the apex fit | [`camera`] |
//! | one throw end to end | [`simulator`] |
//! | step API, episodes, goals | [`env`](mod@env), [`goals`] |
//! | action box, observation and reward forms | [`spaces`] |
//! | parallel vector env | [`vector`] |
//! | SVG and RGB drawings | [`render`] |
//!
//! Configuration: [`SimConfig`] (physics) and [`EnvConfig`] (episodes); `Default` is the
//! paper's setup, and [`NoisePreset`] names the presets `ideal`, `paper`, `windy`, `drift`
//! and `noisy-camera`.
//!
//! ```
//! use throwlab_env::{ArmCommand, EnvConfig, ThrowEnv};
//!
//! let mut env = ThrowEnv::new(EnvConfig::default())?;
//! let obs = env.reset(Some(42));
//! assert_eq!(env.goal(), [0.10, 0.30]); // the paper's first goal, m
//! assert_eq!(obs[0..2], [-1.0, -1.0]); // scaled over G (the default observation)
//! let step = env.step(ArmCommand::new(-2400.0, 184.0, -0.1))?;
//! if let Some(apex) = step.report.measured_apex {
//!     // reward in units of ε = 5 mm (the default); the metre reward is at hand too
//!     println!("apex at ({:.3}, {:.3}) m, reward {:.2} ε, {:.4} m", apex[0], apex[1], step.reward, step.reward_metres());
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Determinism: the same config, seed and actions give bit-identical results on every run
//! and any thread count. Physics failures (a slipped object, no release, a NaN) are
//! reported in the throw's [`ThrowStatus`], never panics; errors are for bad input only,
//! and leave the environment unchanged.

pub mod arm_dynamics;
pub mod camera;
pub mod config;
pub mod env;
pub mod error;
pub mod flight;
#[doc(hidden)]
pub mod fuzz;
pub mod goals;
pub mod release;
pub mod render;
pub mod report;
pub mod servo;
pub mod simulator;
pub mod spaces;
pub mod trajectory;
pub mod vector;

pub use config::{
    AirConfig, ArmConfig, ArmScheme, CameraConfig, FlightConfig, FrictionConfig, IntegratorConfig,
    MotorConfig, NoisePreset, ObjectConfig, ServoConfig, SimConfig,
};
pub use env::{
    ACTION_DIM, ActionBox, EnvConfig, MAX_THROWS, NO_MEASUREMENT_REWARD, OBS_DIM, Observation,
    Step, ThrowEnv, overlay_toml,
};
pub use error::{ActionError, Clipped, ConfigError, EnvError, Readable, clip, clip_message};
pub use goals::{
    GOAL_TOLERANCE, GoalRegion, GoalSchedule, GoalSegment, PAPER_SEGMENTS, PAPER_SWITCH_THROW,
    PAPER_THROWS, REACHABLE_GOAL_REGION, STANDARD_GOAL_REGION,
};
pub use release::ReleaseState;
pub use render::{RenderError, render_rgb, render_svg};
pub use report::{DEFAULT_ARM_AFTER_RELEASE, ThrowReport, ThrowStatus, ThrowTrace};
pub use simulator::{Simulator, ThrowDisturbance};
pub use spaces::{
    MAX_REWARD_CLIP, ObservationMode, RAW_ERROR_CLIP, REWARD_CLIP, RewardMode, SCALED_ERROR_CLIP,
};
pub use trajectory::{ActuatorLimits, ArmCommand};
pub use vector::{VecThrowEnv, derive_seed};
