//! Fuzz suite for configurations (issue #11): random TOML configs and random field values
//! (0, negatives, 1e-300, 1e300, NaN, ±∞, arrays where tables are expected). Building
//! either fails with a typed [`ConfigError`] that names a field, or gives an env whose
//! `step` returns within bounded time with a finite reward (or the documented −1); nothing
//! panics. `THROWLAB_FUZZ_CASES` raises the case count.

use std::time::{Duration, Instant};

use proptest::prelude::*;
use throwlab_env::fuzz::{SPECIAL_VALUES, cases};
use throwlab_env::{
    ArmCommand, ConfigError, EnvConfig, GoalSchedule, NO_MEASUREMENT_REWARD, ThrowEnv, ThrowTrace,
};

/// Every numeric key of the TOML config, with whether it is an integer.
const KEYS: &[(&str, bool)] = &[
    ("sim.gravity", false),
    ("sim.arm.radius", false),
    ("sim.arm.inertia", false),
    ("sim.arm.wall_height", false),
    ("sim.arm.link_mass", false),
    ("sim.arm.link_center_of_mass", false),
    ("sim.arm.viscous_friction", false),
    ("sim.arm.coulomb_friction", false),
    ("sim.arm.lower_stop", false),
    ("sim.arm.upper_stop", false),
    ("sim.motor.torque_max", false),
    ("sim.motor.speed_max", false),
    ("sim.motor.zero_torque_speed_factor", false),
    ("sim.servo.control_period", false),
    ("sim.servo.kp", false),
    ("sim.servo.kd", false),
    ("sim.servo.delay_ticks", true),
    ("sim.servo.encoder_counts_per_rev", true),
    ("sim.object.mass", false),
    ("sim.object.diameter", false),
    ("sim.object.center_radius", false),
    ("sim.object.center_height", false),
    ("sim.object.placement_std", false),
    ("sim.friction.mu_nominal", false),
    ("sim.friction.mu_std", false),
    ("sim.friction.mu_min", false),
    ("sim.friction.mu_max", false),
    ("sim.friction.mu_drift_std", false),
    ("sim.air.density", false),
    ("sim.air.drag_coefficient", false),
    ("sim.air.wind_std", false),
    ("sim.flight.floor_height", false),
    ("sim.flight.max_duration", false),
    ("sim.camera.frame_period", false),
    ("sim.camera.start_delay", false),
    ("sim.camera.window", false),
    ("sim.camera.noise_std", false),
    ("sim.camera.dropout_probability", false),
    ("sim.camera.outlier_probability", false),
    ("sim.camera.outlier_distance", false),
    ("sim.camera.min_frames", true),
    ("sim.integrator.arm_substeps", true),
    ("sim.integrator.flight_step", false),
    ("sim.integrator.release_time_tolerance", false),
    ("max_throws", true),
    ("success_tolerance", false),
];

/// Keys whose value must be a table.
const TABLES: &[&str] = &[
    "sim",
    "sim.arm",
    "sim.motor",
    "sim.servo",
    "sim.object",
    "sim.friction",
    "sim.air",
    "sim.flight",
    "sim.camera",
    "sim.integrator",
    "goals",
    "action_box",
];

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::sample::select(SPECIAL_VALUES.to_vec()),
        any::<f64>(),
        -2.0..2.0f64,
        0.0..1e-3f64,
        (-12i32..12).prop_map(|e| 10f64.powi(e)),
    ]
}

/// `key = value` as a TOML line (dotted keys), integers for integer keys.
fn toml_line(key: &str, int: bool, v: f64) -> String {
    let value = if int {
        toml::Value::Integer(v.clamp(-1e18, 1e18) as i64)
    } else {
        toml::Value::Float(v)
    };
    format!("{key} = {value}\n")
}

/// A config error must name what is wrong.
fn names_a_field(e: &ConfigError) -> bool {
    // Our own messages are short (values in shortest form); the TOML parser's echo the
    // offending line, as written.
    let text = e.to_string();
    match e {
        ConfigError::InvalidField { field, .. } | ConfigError::OutOfBounds { field, .. } => {
            !field.is_empty() && text.contains(field) && text.len() < 400
        }
        ConfigError::NotATable { key, .. } => text.contains(key.as_str()) && text.len() < 400,
        _ => !text.is_empty(),
    }
}

/// Builds the env of `text` (if valid) and throws `commands`, each within a time bound,
/// traced and untraced.
fn check_config_text(text: &str, commands: &[ArmCommand]) -> Result<(), TestCaseError> {
    match EnvConfig::from_toml_str(text) {
        Err(e) => prop_assert!(names_a_field(&e), "{e}"),
        Ok(config) => {
            let mut env = ThrowEnv::new(config).map_err(|e| TestCaseError::fail(e.to_string()))?;
            env.reset(Some(7));
            let mut trace = ThrowTrace::default();
            for (k, c) in commands.iter().enumerate() {
                let t0 = Instant::now();
                let s = if k % 2 == 0 {
                    env.step(*c)
                } else {
                    env.step_traced(*c, &mut trace)
                };
                prop_assert!(t0.elapsed() < Duration::from_secs(20), "slow throw: {text}");
                match s {
                    Ok(s) => prop_assert!(
                        s.reward.is_finite() && s.reward <= 0.0
                            || s.reward == NO_MEASUREMENT_REWARD,
                        "reward {} for {text}",
                        s.reward
                    ),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
                if !env.is_active() {
                    env.reset(None);
                }
            }
        }
    }
    Ok(())
}

fn command() -> impl Strategy<Value = ArmCommand> {
    (-8000.0..-400.0f64, 20.0..400.0f64, -1.5..-0.02f64)
        .prop_map(|(a, b, t)| ArmCommand::new(a, b, t))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(96)))]

    #[test]
    fn random_field_values_are_rejected_naming_the_field_or_throw(
        fields in proptest::collection::vec((0..KEYS.len(), any_value()), 1..4),
        preset in proptest::sample::select(vec!["ideal", "paper", "windy", "drift", "noisy-camera"]),
        c in command(),
    ) {
        let mut text = format!("preset = \"{preset}\"\n");
        // One line per key (TOML rejects a duplicate key).
        let fields: std::collections::BTreeMap<usize, f64> = fields.into_iter().collect();
        for (i, v) in &fields {
            let (key, int) = KEYS[*i];
            text.push_str(&toml_line(key, int, *v));
        }
        check_config_text(&text, &[ArmCommand::new(-2400.0, 184.0, -0.1), c])?;
    }

    #[test]
    fn non_tables_in_place_of_tables_are_rejected_naming_the_key(
        key in proptest::sample::select(TABLES.to_vec()),
        value in proptest::sample::select(vec!["[]", "[5, 6, 1.2]", "1.0", "\"x\"", "true", "[[1.0]]"]),
    ) {
        let text = format!("{key} = {value}\n");
        match EnvConfig::from_toml_str(&text) {
            Ok(c) => prop_assert!(false, "accepted {text}: {c:?}"),
            Err(e) => prop_assert!(e.to_string().contains(key), "{e}"),
        }
    }

    #[test]
    fn random_goals_and_action_boxes_are_bounded_or_rejected(
        g in proptest::collection::vec(any_value(), 4),
        b in proptest::collection::vec(any_value(), 6),
        kind in 0usize..4,
    ) {
        let goals = match kind {
            0 => format!("[goals]\nkind = \"fixed\"\ngoal = [{}, {}]\n", toml::Value::Float(g[0]), toml::Value::Float(g[1])),
            1 => format!(
                "[goals]\nkind = \"random\"\nregion = {{ x = [{}, {}], y = [{}, {}] }}\n",
                toml::Value::Float(g[0]), toml::Value::Float(g[1]), toml::Value::Float(g[2]), toml::Value::Float(g[3])
            ),
            2 => format!("[goals]\nkind = \"cycle\"\ngoals = [[{}, {}], [{}, {}]]\nthrows_per_goal = 1\n",
                toml::Value::Float(g[0]), toml::Value::Float(g[1]), toml::Value::Float(g[2]), toml::Value::Float(g[3])),
            _ => format!(
                "[action_box]\nalpha = [{}, {}]\nbeta = [{}, {}]\ntheta_s = [{}, {}]\n",
                toml::Value::Float(b[0]), toml::Value::Float(b[1]), toml::Value::Float(b[2]),
                toml::Value::Float(b[3]), toml::Value::Float(b[4]), toml::Value::Float(b[5])
            ),
        };
        check_config_text(&goals, &[ArmCommand::new(-2400.0, 184.0, -0.1)])?;
        if let Ok(config) = EnvConfig::from_toml_str(&goals) {
            let mut env = ThrowEnv::new(config).unwrap();
            env.reset(Some(3));
            for a in [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]] {
                if let Ok(s) = env.step_normalized(a) {
                    prop_assert!(s.reward.is_finite());
                }
            }
        }
    }
}

fn field_of(text: &str) -> String {
    match EnvConfig::from_toml_str(text) {
        Ok(_) => panic!("accepted {text:?}"),
        Err(e) => {
            assert!(names_a_field(&e), "{e}");
            e.to_string()
        }
    }
}

#[test]
fn tiny_control_period_is_rejected_naming_the_field() {
    for v in ["1e-300", "1e-12", "1e-9", "1e-6"] {
        let e = field_of(&format!("[sim.servo]\ncontrol_period = {v}\n"));
        assert!(e.contains("servo.control_period"), "{e}");
    }
    // The render env of the report: record_trace with control_period = 1e-9 or 1e-12.
    for v in [1e-9, 1e-12] {
        let mut c = EnvConfig {
            record_trace: true,
            ..EnvConfig::default()
        };
        c.sim.servo.control_period = v;
        let e = ThrowEnv::new(c).unwrap_err();
        assert!(e.to_string().contains("servo.control_period"), "{e}");
    }
}

#[test]
fn tiny_flight_step_is_rejected_naming_the_field() {
    for v in ["1e-300", "1e-9", "1e-10", "0.0", "-0.01", "0.5"] {
        let e = field_of(&format!("[sim.integrator]\nflight_step = {v}\n"));
        assert!(e.contains("integrator.flight_step"), "{e}");
    }
}

#[test]
fn tiny_arm_step_is_rejected_naming_the_field() {
    let e = field_of("[sim.servo]\ncontrol_period = 1e-5\n[sim.integrator]\narm_substeps = 64\n");
    assert!(e.contains("integrator.arm_substeps"), "{e}");
}

#[test]
fn tiny_camera_frame_period_is_rejected_naming_the_field() {
    let e = field_of("[sim.camera]\nframe_period = 1e-9\n");
    assert!(e.contains("camera.frame_period"), "{e}");
    let e = field_of("[sim.camera]\nframe_period = 1e-4\nwindow = 10.0\nstart_delay = 1e300\n");
    assert!(e.contains("camera.start_delay"), "{e}");
}

#[test]
fn array_in_place_of_table_is_rejected() {
    let e = field_of("sim = []\n");
    assert!(e.contains("`sim`") && e.contains("array"), "{e}");
    let e = field_of("[sim]\nmotor = [5, 6, 1.2]\n");
    assert!(e.contains("sim.motor"), "{e}");
    let e = field_of("goals = [0.1, 0.3]\n");
    assert!(e.contains("goals"), "{e}");
}

#[test]
fn huge_goal_is_rejected() {
    // ±1.8e308 itself is out of f64's range (TOML rejects it as text); f64::MAX is the
    // struct-level reproducer.
    for g in [f64::MAX, -f64::MAX] {
        let c = EnvConfig {
            goals: GoalSchedule::Fixed { goal: [g, 0.3] },
            ..EnvConfig::default()
        };
        let e = ThrowEnv::new(c).unwrap_err();
        assert!(e.to_string().contains("goals.goal"), "{e}");
    }
    for v in ["1.7e308", "-1.7e308", "11.0"] {
        let e = field_of(&format!("[goals]\nkind = \"fixed\"\ngoal = [{v}, 0.3]\n"));
        assert!(e.contains("goals.goal"), "{e}");
        let e = field_of(&format!(
            "[goals]\nkind = \"switch\"\nfirst = [0.1, 0.3]\nsecond = [0.1, {v}]\nswitch_at = 3\n"
        ));
        assert!(e.contains("goals.second"), "{e}");
    }
}

#[test]
fn huge_goal_region_is_rejected() {
    let e =
        field_of("[goals]\nkind = \"random\"\nregion = { x = [-1e308, 1e308], y = [0.3, 0.4] }\n");
    assert!(e.contains("goals.region.x"), "{e}");
}

#[test]
fn absurd_action_box_is_rejected_naming_the_field() {
    let e = field_of("[action_box]\nalpha = [-1e300, -400.0]\n");
    assert!(e.contains("action_box.alpha"), "{e}");
    let e = field_of("[action_box]\nbeta = [20.0, inf]\n");
    assert!(e.contains("action_box.beta"), "{e}");
    let e = field_of("[action_box]\ntheta_s = [-3.0, -0.1]\n");
    assert!(e.contains("action_box.theta_s"), "{e}");
}

#[test]
fn error_values_print_readably() {
    let e = field_of("[sim.object]\nmass = 1e300\n");
    assert!(e.contains("1e300") && e.len() < 200, "{e}");
    let e = field_of("[sim.servo]\ncontrol_period = 1e-9\n");
    assert!(e.contains("1e-9"), "{e}");
}

#[test]
fn huge_max_throws_is_rejected_naming_the_field() {
    let e = field_of("max_throws = 4294967295\n");
    assert!(e.contains("max_throws"), "{e}");
}

#[test]
fn defaults_and_presets_validate() {
    for p in ["ideal", "paper", "windy", "drift", "noisy-camera"] {
        let c = EnvConfig::from_toml_str(&format!("preset = \"{p}\"\n")).unwrap();
        ThrowEnv::new(c).unwrap();
    }
}
