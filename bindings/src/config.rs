//! Configuration across the boundary: TOML text and JSON overrides resolved in Rust
//! ([`EnvConfig::from_toml_str`]), the resolved configuration as JSON, and the observation
//! bounds, so that Python parses no TOML.

use super::*;

pub(crate) fn toml_config_error(message: String) -> ConfigError {
    ConfigError::Toml { message }
}

pub(crate) fn parse_config(text: &str) -> Result<EnvConfig, ConfigError> {
    EnvConfig::from_toml_str(text)
}

fn resolve(file_text: Option<&str>, overrides_json: Option<&str>) -> Result<String, ConfigError> {
    let mut table: toml::Table = match file_text {
        Some(t) => t
            .parse()
            .map_err(|e: toml::de::Error| toml_config_error(e.to_string()))?,
        None => toml::Table::new(),
    };
    if let Some(j) = overrides_json {
        let value: serde_json::Value = serde_json::from_str(j)
            .map_err(|e| toml_config_error(format!("config overrides are not valid JSON: {e}")))?;
        if !value.is_object() {
            return Err(toml_config_error(
                "config overrides must be a mapping of field names to values".into(),
            ));
        }
        let over = toml::Table::try_from(value).map_err(|e| {
            toml_config_error(format!("config overrides: {e} (None/null is not a value)"))
        })?;
        overlay_toml(&mut table, over)?;
    }
    let config = parse_config(&table.to_string())?;
    toml::to_string(&config).map_err(|e| toml_config_error(e.to_string()))
}

/// Resolves a configuration: the TOML text of a config file (or nothing), overlaid with a
/// JSON object of overrides, on top of the preset it names (default `paper`). Returns the
/// complete, validated configuration as TOML text.
#[pyfunction]
#[pyo3(signature = (file_text=None, overrides_json=None))]
pub(crate) fn resolve_config(
    py: Python<'_>,
    file_text: Option<&str>,
    overrides_json: Option<&str>,
) -> PyResult<String> {
    resolve(file_text, overrides_json).map_err(|e| config_error(py, &e))
}

/// The complete configuration as JSON (the fields of `EnvConfig`, as its TOML text holds
/// them), so that Python reads it without a TOML parser. Validates `config_toml`.
#[pyfunction]
pub(crate) fn config_json(py: Python<'_>, config_toml: &str) -> PyResult<String> {
    let config = parse_config(config_toml).map_err(|e| config_error(py, &e))?;
    serde_json::to_string(&config).map_err(|e| config_error(py, &toml_config_error(e.to_string())))
}

/// Finite float32 bounds `(low, high)` of the observation (layout in `throwlab_env::env`):
/// for the goal [-1, 1], widened to hold every goal the schedule can aim at (in the
/// observation's form: m for `raw`, scaled over G for `scaled`); for the error ±its clip
/// (1 m raw, 20 ε scaled); [-1, 1] for the command; [0, 1] for the episode fraction.
pub fn observation_bounds_of(config: &EnvConfig) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
    let mut low = [-1.0_f32; OBS_DIM];
    low[OBS_DIM - 1] = 0.0;
    let mut high = [1.0_f32; OBS_DIM];
    let clip = config.observation.error_clip() as f32;
    for i in 2..4 {
        low[i] = -clip;
        high[i] = clip;
    }
    let goals: Vec<[f64; 2]> = match &config.goals {
        GoalSchedule::Fixed { goal } => vec![*goal],
        GoalSchedule::Switch { first, second, .. } => vec![*first, *second],
        GoalSchedule::Cycle { goals, .. } | GoalSchedule::Sequence { goals } => goals.clone(),
        GoalSchedule::Random { region } => {
            vec![[region.x[0], region.y[0]], [region.x[1], region.y[1]]]
        }
        // `GoalSchedule` is non-exhaustive: a schedule without listed goals keeps [-1, 1].
        _ => Vec::new(),
    };
    for g in goals {
        // The scaling is affine and increasing per axis, so the corners of a region map
        // onto the corners of its image.
        for (i, v) in config.observation.goal(g).into_iter().enumerate() {
            // Rounded to float32 first, as the observation is.
            let v = v as f32;
            low[i] = low[i].min(v);
            high[i] = high[i].max(v);
        }
    }
    (low, high)
}

/// Observation bounds `(low, high)` as numpy float32 arrays.
type Bounds<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>);

/// The observation bounds of a configuration (TOML text) as two float32 arrays of length
/// `OBS_DIM`: `throwlab.ThrowEnv.observation_space` is `Box(low, high)`.
#[pyfunction]
pub(crate) fn observation_bounds<'py>(py: Python<'py>, config_toml: &str) -> PyResult<Bounds<'py>> {
    let config = parse_config(config_toml).map_err(|e| config_error(py, &e))?;
    let (low, high) = observation_bounds_of(&config);
    Ok((
        PyArray1::from_slice(py, &low),
        PyArray1::from_slice(py, &high),
    ))
}

/// The complete default configuration of a noise preset, as TOML text.
#[pyfunction]
pub(crate) fn preset_config(py: Python<'_>, preset: &str) -> PyResult<String> {
    let p = preset.parse().map_err(|e| config_error(py, &e))?;
    toml::to_string(&EnvConfig::preset(p))
        .map_err(|e| config_error(py, &toml_config_error(e.to_string())))
}
