//! `throwlab._native`: the private native module behind the Python package `throwlab`.
//!
//! It wraps [`throwlab_env::ThrowEnv`] and [`throwlab_env::VecThrowEnv`] with the smallest
//! surface the Python layer needs; the Gymnasium and stable-baselines3 classes live in
//! Python (`bindings/python/throwlab`). Configuration crosses the boundary as TOML text (the
//! format of [`EnvConfig::from_toml_str`]), so every config field is reachable from Python;
//! Python reads the resolved configuration back as JSON ([`config_json`]) and the
//! observation bounds from Rust ([`observation_bounds_of`]): it parses no TOML.
//! Batch steps release the GIL and run on rayon; their outputs are written into numpy
//! arrays that the caller allocated once. One env's step (a few microseconds) holds it
//! (`ThrowEnv.step` says why).

mod action;
mod byo;
mod config;
mod errors;
mod goal;
mod guard;
mod info;
mod learners;
mod page;
mod space;
mod stats;
mod sweep;
mod vector;
use action::read_action;
pub use config::observation_bounds_of;
use config::{config_json, observation_bounds, parse_config, preset_config, resolve_config};
pub(crate) use errors::{
    INVALID_ACTION, INVALID_CONFIG, LEARNER_ERROR, THROWLAB_ERROR, action_error, config_error,
    env_error, invalid_action, raise,
};
use guard::{exclusive, exclusive_unlocked, shared};
use info::{InfoKeys, report_dict};
use vector::PyVecThrowEnv;

use numpy::ndarray::Array3;
use numpy::{
    IntoPyArray, PyArray1, PyArray3, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, Ordering};

use throwlab_env::{
    ACTION_DIM, ActionBox, ArmCommand, ConfigError, EnvConfig, EnvError, GOAL_TOLERANCE,
    GoalSchedule, MAX_REWARD_CLIP, NO_MEASUREMENT_REWARD, OBS_DIM, ObservationMode, RAW_ERROR_CLIP,
    REWARD_CLIP, RewardMode, SCALED_ERROR_CLIP, STANDARD_GOAL_REGION, ThrowEnv, VecThrowEnv,
    overlay_toml, render_rgb, render_svg,
};

/// The most environments one vector env holds (the vector env's own bound, exported to
/// Python as `MAX_NUM_ENVS`): larger `num_envs` are refused before anything is allocated.
pub use throwlab_env::vector::MAX_NUM_ENVS;

/// The error of pickling a native environment.
fn not_picklable(what: &str) -> PyErr {
    pyo3::exceptions::PyTypeError::new_err(format!(
        "{what} cannot be pickled (its state is native); copy.copy or copy.deepcopy it in \
         this process, or rebuild it from its configuration and seed"
    ))
}

// ---------------------------------------------------------------------------------------
// Reports as plain Python values

fn pair(v: [f64; 2]) -> (f64, f64) {
    (v[0], v[1])
}

fn obs_array<'py>(py: Python<'py>, obs: &[f64; OBS_DIM]) -> Bound<'py, PyArray1<f32>> {
    let v: [f32; OBS_DIM] = obs.map(|x| x as f32);
    PyArray1::from_slice(py, &v)
}

fn frame<'py>(
    py: Python<'py>,
    env: &ThrowEnv,
    width: u32,
    height: u32,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let trace = env.last_trace().ok_or_else(|| {
        raise(
            py,
            &INVALID_CONFIG,
            "rendering needs the throw trace: build the environment with record_trace = true \
             (render_mode=\"rgb_array\" does this)"
                .into(),
        )
    })?;
    let buf = py
        .detach(|| render_rgb(trace, width, height))
        .map_err(|e| raise(py, &INVALID_CONFIG, e.to_string()))?;
    let arr = Array3::from_shape_vec((height as usize, width as usize, 3), buf)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

// ---------------------------------------------------------------------------------------
// One environment

/// One throwing environment (the Rust `ThrowEnv`). Use `throwlab.ThrowEnv` instead.
#[pyclass(module = "throwlab._native", name = "ThrowEnv")]
struct PyThrowEnv {
    env: ThrowEnv,
    config_toml: String,
    /// The keys of each step's info ([`info`]).
    info: InfoKeys,
    /// The use lock of the Python class's methods (`throwlab.ThrowEnv.reset` etc. hold it
    /// through `_try_lock`/`_unlock`): `step` and `step_command`, which the Python class
    /// calls without a Python lock, refuse to run while it is held.
    busy: AtomicBool,
}

type StepTuple<'py> = (
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

impl PyThrowEnv {
    fn finish<'py>(
        &self,
        py: Python<'py>,
        step: Result<throwlab_env::Step, EnvError>,
    ) -> PyResult<StepTuple<'py>> {
        let s = step.map_err(|e| env_error(py, &e))?;
        Ok((
            obs_array(py, &s.observation),
            s.reward,
            s.terminated,
            s.truncated,
            self.info.dict(py, &s.report)?,
        ))
    }
}

#[pymethods]
impl PyThrowEnv {
    /// `info` selects the keys of each step's info: `"full"` (the default), `"minimal"` or
    /// a list of keys of `INFO_KEYS` ([`info`]).
    #[new]
    #[pyo3(signature = (config_toml, info=None))]
    fn new(py: Python<'_>, config_toml: &str, info: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let info = match info {
            Some(spec) => InfoKeys::parse(py, spec)?,
            None => InfoKeys::full(py)?,
        };
        let config = parse_config(config_toml).map_err(|e| config_error(py, &e))?;
        let env = ThrowEnv::new(config).map_err(|e| config_error(py, &e))?;
        Ok(PyThrowEnv {
            env,
            config_toml: config_toml.to_owned(),
            info,
            busy: AtomicBool::new(false),
        })
    }

    /// The keys of each step's info, in the order the dict holds them.
    #[getter]
    fn info_keys(slf: &Bound<'_, Self>) -> PyResult<Vec<&'static str>> {
        Ok(shared(slf, "info_keys")?.info.keys())
    }

    /// Takes the use lock of the Python class's methods: false while another thread holds
    /// it or is inside a native call of this object.
    fn _try_lock(slf: &Bound<'_, Self>) -> bool {
        shared(slf, "_try_lock").is_ok_and(|this| {
            this.busy
                .compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire)
                .is_ok()
        })
    }

    /// Gives the use lock back (see `_try_lock`).
    fn _unlock(slf: &Bound<'_, Self>) -> PyResult<()> {
        shared(slf, "_unlock")?.busy.store(false, Ordering::Release);
        Ok(())
    }

    /// Whether the use lock is held (see `_try_lock`).
    #[getter]
    fn _locked(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf, "_locked")?.busy.load(Ordering::Acquire))
    }

    /// The configuration this environment was built from, as TOML text.
    #[getter]
    fn config_toml(slf: &Bound<'_, Self>) -> PyResult<String> {
        Ok(shared(slf, "config_toml")?.config_toml.clone())
    }

    /// Starts an episode; `seed` reseeds the environment's RNG, `None` continues its stream.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        slf: &Bound<'py, Self>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let obs = exclusive(slf, "reset")?.env.reset(seed);
        Ok(obs_array(slf.py(), &obs))
    }

    /// Throws a normalised action in [-1, 1]^3: a float32/float64 array of length 3, or
    /// anything `as_action` accepts (converted and checked in Rust, [`action`]).
    ///
    /// The throw (a few microseconds) runs with the GIL held: releasing and retaking it
    /// cost 444 instructions a step (callgrind), and a thread that gives it up for so
    /// short a call can wait to take it back behind a busy Python thread for up to the
    /// interpreter's switch interval (the convoy effect). `ThrowVectorEnv` releases it.
    fn step<'py>(slf: &Bound<'py, Self>, action: &Bound<'py, PyAny>) -> PyResult<StepTuple<'py>> {
        let py = slf.py();
        let a = read_action(py, action)?;
        let mut this = exclusive_unlocked(slf, "step", |t: &Self| t.busy.load(Ordering::Acquire))?;
        let step = this.env.step_normalized(a);
        this.finish(py, step)
    }

    /// Benchmark helper: `n` steps of the normalised `action` in Rust alone (no Python
    /// per step; a finished episode is reset, continuing the RNG stream). Returns the
    /// median over 16 batches of the seconds per step. The environment is left after
    /// those steps.
    fn bench_steps(slf: &Bound<'_, Self>, action: [f64; ACTION_DIM], n: u32) -> PyResult<f64> {
        let py = slf.py();
        let mut this = exclusive(slf, "bench_steps")?;
        let env = &mut this.env;
        let mut samples = py
            .detach(|| -> Result<Vec<f64>, EnvError> {
                let batch = n.div_ceil(16).max(1);
                let mut samples = Vec::with_capacity(16);
                for _ in 0..16 {
                    let t0 = std::time::Instant::now();
                    for _ in 0..batch {
                        if !env.is_active() {
                            env.reset(None);
                        }
                        std::hint::black_box(env.step_normalized(action)?);
                    }
                    samples.push(t0.elapsed().as_secs_f64() / f64::from(batch));
                }
                Ok(samples)
            })
            .map_err(|e| env_error(py, &e))?;
        samples.sort_by(f64::total_cmp);
        Ok(samples[samples.len() / 2])
    }

    /// Throws the raw command (alpha, beta, theta_s).
    fn step_command<'py>(
        slf: &Bound<'py, Self>,
        alpha: f64,
        beta: f64,
        theta_s: f64,
    ) -> PyResult<StepTuple<'py>> {
        let py = slf.py();
        let mut this = exclusive_unlocked(slf, "step_command", |t: &Self| {
            t.busy.load(Ordering::Acquire)
        })?;
        // With the GIL held, as `step` says why.
        let step = this.env.step(ArmCommand::new(alpha, beta, theta_s));
        this.finish(py, step)
    }

    /// The physical command (alpha, beta, theta_s) of a normalised action.
    fn command_of(slf: &Bound<'_, Self>, action: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
        let py = slf.py();
        let a = read_action(py, action)?;
        let c = shared(slf, "command_of")?
            .env
            .config()
            .action_box
            .to_command(a)
            .map_err(|e| action_error(py, &e))?;
        Ok((c.alpha, c.beta, c.theta_s))
    }

    /// The normalised action of a physical command (may lie outside [-1, 1]).
    fn normalize_command(
        slf: &Bound<'_, Self>,
        alpha: f64,
        beta: f64,
        theta_s: f64,
    ) -> PyResult<(f64, f64, f64)> {
        let a = shared(slf, "normalize_command")?
            .env
            .config()
            .action_box
            .to_normalized(&ArmCommand::new(alpha, beta, theta_s));
        Ok((a[0], a[1], a[2]))
    }

    /// The current observation.
    fn observation<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let obs = shared(slf, "observation")?.env.observation();
        Ok(obs_array(slf.py(), &obs))
    }

    /// The goal of the next throw (x, y), m.
    #[getter]
    fn goal(slf: &Bound<'_, Self>) -> PyResult<(f64, f64)> {
        Ok(pair(shared(slf, "goal")?.env.goal()))
    }

    /// Throws made in this episode.
    #[getter]
    fn throws(slf: &Bound<'_, Self>) -> PyResult<u32> {
        Ok(shared(slf, "throws")?.env.throws())
    }

    /// Whether an episode is running.
    #[getter]
    fn is_active(slf: &Bound<'_, Self>) -> PyResult<bool> {
        Ok(shared(slf, "is_active")?.env.is_active())
    }

    /// The last throw drawn as an RGB frame, uint8 of shape (height, width, 3).
    #[pyo3(signature = (width=600, height=400))]
    fn render_rgb<'py>(
        slf: &Bound<'py, Self>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        frame(slf.py(), &shared(slf, "render_rgb")?.env, width, height)
    }

    /// The last throw drawn as an SVG document.
    #[pyo3(signature = (width=800, height=600))]
    fn render_svg(slf: &Bound<'_, Self>, width: u32, height: u32) -> PyResult<String> {
        let py = slf.py();
        let this = shared(slf, "render_svg")?;
        let trace = this.env.last_trace().ok_or_else(|| {
            raise(
                py,
                &INVALID_CONFIG,
                "rendering needs the throw trace: build the environment with record_trace = true"
                    .into(),
            )
        })?;
        render_svg(trace, width, height).map_err(|e| raise(py, &INVALID_CONFIG, e.to_string()))
    }

    /// An independent copy: same configuration, RNG state and episode.
    fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Self> {
        let this = shared(slf, "__copy__")?;
        Ok(PyThrowEnv {
            env: this.env.clone(),
            config_toml: this.config_toml.clone(),
            info: this.info.clone_ref(slf.py()),
            busy: AtomicBool::new(false),
        })
    }

    /// An independent copy (as `__copy__`: the native state holds no Python objects).
    fn __deepcopy__(slf: &Bound<'_, Self>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::__copy__(slf)
    }

    /// Pickling is refused with a TypeError.
    fn __reduce__(_slf: &Bound<'_, Self>) -> PyResult<()> {
        Err(not_picklable("throwlab._native.ThrowEnv"))
    }
}

// ---------------------------------------------------------------------------------------

/// The private native module of `throwlab`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;

    m.add("OBS_DIM", OBS_DIM)?;
    m.add("INFO_KEYS", info::INFO_KEYS.to_vec())?;
    m.add("INFO_MINIMAL", info::INFO_MINIMAL.to_vec())?;
    m.add("INFO_LEVELS", info::INFO_LEVELS.to_vec())?;
    m.add("ACTION_DIM", ACTION_DIM)?;
    m.add("MAX_NUM_ENVS", MAX_NUM_ENVS)?;
    m.add("NO_MEASUREMENT_REWARD", NO_MEASUREMENT_REWARD)?;
    m.add("GOAL_TOLERANCE", GOAL_TOLERANCE)?;
    m.add("REWARD_CLIP", REWARD_CLIP)?;
    m.add("MAX_REWARD_CLIP", MAX_REWARD_CLIP)?;
    m.add("SCALED_ERROR_CLIP", SCALED_ERROR_CLIP)?;
    m.add("RAW_ERROR_CLIP", RAW_ERROR_CLIP)?;
    m.add("ACTION_BOX_NAMES", ActionBox::NAMES.to_vec())?;
    m.add(
        "OBSERVATION_MODES",
        ObservationMode::ALL
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>(),
    )?;
    m.add(
        "REWARD_MODES",
        RewardMode::ALL.iter().map(|m| m.name()).collect::<Vec<_>>(),
    )?;
    m.add(
        "STANDARD_GOAL_REGION",
        (pair(STANDARD_GOAL_REGION.x), pair(STANDARD_GOAL_REGION.y)),
    )?;
    m.add_function(wrap_pyfunction!(action::as_action, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_config, m)?)?;
    m.add_function(wrap_pyfunction!(preset_config, m)?)?;
    m.add_function(wrap_pyfunction!(config_json, m)?)?;
    m.add_function(wrap_pyfunction!(observation_bounds, m)?)?;
    m.add_class::<PyThrowEnv>()?;
    m.add_class::<PyVecThrowEnv>()?;
    m.add_function(wrap_pyfunction!(goal::vec_goals_into, m)?)?;
    m.add("EPSILON", throwlab_eval::metrics::EPSILON)?;
    m.add_class::<learners::PyLearner>()?;
    m.add_function(wrap_pyfunction!(learners::learner_names, m)?)?;
    m.add_function(wrap_pyfunction!(learners::scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(learners::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(byo::run_object_scenario, m)?)?;
    space::register(m)?;
    m.add_function(wrap_pyfunction!(learners::learner_settings, m)?)?;
    m.add_class::<sweep::PyLeaderboardPlan>()?;
    m.add_class::<sweep::PyLeaderboard>()?;
    m.add_function(wrap_pyfunction!(sweep::load_thresholds, m)?)?;
    m.add("MAX_SWEEP_SEEDS", throwlab_eval::leaderboard::MAX_SEEDS)?;
    m.add("MAX_TRIALS", throwlab_eval::tune::MAX_TRIALS)?;
    // The defaults of `throwlab tune` and `throwlab leaderboard`, which `throwlab.tune` and
    // `throwlab.sweep` share (one source: the eval crate's constants).
    {
        use throwlab_eval::{leaderboard, tune};
        m.add(
            "TUNING_SEEDS",
            (tune::TUNING_SEEDS[0], tune::TUNING_SEEDS[1]),
        )?;
        m.add("DEFAULT_TRIALS", tune::DEFAULT_TRIALS)?;
        m.add("DEFAULT_TUNE_SCENARIO", tune::DEFAULT_SCENARIO.name())?;
        m.add("DEFAULT_TUNE_PRESET", tune::DEFAULT_PRESET.name())?;
        m.add("DEFAULT_SAMPLER_SEED", tune::DEFAULT_SAMPLER_SEED)?;
        m.add(
            "EVALUATION_SEEDS",
            (tune::EVALUATION_SEEDS.start, tune::EVALUATION_SEEDS.end),
        )?;
        m.add("DEFAULT_SWEEP_SEEDS", leaderboard::DEFAULT_SEEDS)?;
        m.add(
            "DEFAULT_SWEEP_PRESETS",
            leaderboard::DEFAULT_PRESETS
                .map(throwlab_env::NoisePreset::name)
                .to_vec(),
        )?;
    }
    m.add_function(wrap_pyfunction!(learners::tunable_names, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::tune_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::tune_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(stats::iqm_interval, m)?)?;
    m.add_function(wrap_pyfunction!(stats::mean_interval, m)?)?;
    m.add_function(wrap_pyfunction!(page::render_leaderboard_html, m)?)?;
    m.add_function(wrap_pyfunction!(stats::probability_of_improvement, m)?)?;
    m.add_function(wrap_pyfunction!(stats::performance_profile, m)?)?;
    m.add(
        "BOOTSTRAP_RESAMPLES",
        throwlab_eval::stats::BOOTSTRAP_RESAMPLES,
    )?;
    Ok(())
}
