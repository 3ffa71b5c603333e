//! The reinforcement-learning options of the step API (issue 13; `throwlab_env::spaces`):
//! the action box by name or table, the observation form and the reward form, through
//! `EnvConfig` and TOML, and what they do to a step.

use throwlab_env::{
    ActionBox, ArmCommand, ConfigError, EnvConfig, GOAL_TOLERANCE, GoalSchedule,
    NO_MEASUREMENT_REWARD, ObservationMode, REWARD_CLIP, RewardMode, SCALED_ERROR_CLIP,
    STANDARD_GOAL_REGION, ThrowEnv,
};

fn field(e: &ConfigError) -> String {
    match e {
        ConfigError::InvalidField { field, .. } | ConfigError::OutOfBounds { field, .. } => {
            (*field).to_owned()
        }
        other => panic!("not a field error: {other}"),
    }
}

#[test]
fn defaults_are_the_rl_ones_and_the_old_forms_stay_by_name() {
    let c = EnvConfig::default();
    assert_eq!(c.action_box, ActionBox::RL);
    assert_eq!(c.observation, ObservationMode::Scaled);
    assert_eq!(c.reward, RewardMode::Epsilon);
    assert_eq!(c.reward_clip, REWARD_CLIP);
    let old = EnvConfig::from_toml_str(
        "action_box = \"wide\"\nobservation = \"raw\"\nreward = \"metres\"\n",
    )
    .unwrap();
    assert_eq!(old.action_box, ActionBox::WIDE);
    assert_eq!(old.observation, ObservationMode::Raw);
    assert_eq!(old.reward, RewardMode::Metres);
}

#[test]
fn toml_round_trips_every_option() {
    for (boxed, obs, rew, clip) in [
        (
            ActionBox::RL,
            ObservationMode::Scaled,
            RewardMode::Epsilon,
            20.0,
        ),
        (
            ActionBox::WIDE,
            ObservationMode::Raw,
            RewardMode::Metres,
            3.5,
        ),
        (
            ActionBox {
                alpha: [-3000.0, -1000.0],
                beta: [50.0, 200.0],
                theta_s: [-0.8, -0.1],
            },
            ObservationMode::Raw,
            RewardMode::Epsilon,
            1e6,
        ),
    ] {
        let c = EnvConfig {
            action_box: boxed,
            observation: obs,
            reward: rew,
            reward_clip: clip,
            ..EnvConfig::default()
        };
        let text = toml::to_string(&c).unwrap();
        let back = EnvConfig::from_toml_str(&text).unwrap();
        assert_eq!(back, c, "{text}");
        // serde alone (without from_toml_str's merge) reads it back too
        let direct: EnvConfig = toml::from_str(&text).unwrap();
        assert_eq!(direct, c);
    }
}

#[test]
fn a_table_overrides_the_fields_of_a_named_box() {
    // A partial table on the default (rl) box.
    let c = EnvConfig::from_toml_str("[action_box]\nalpha = [-5000.0, -1000.0]\n").unwrap();
    assert_eq!(c.action_box.alpha, [-5000.0, -1000.0]);
    assert_eq!(c.action_box.beta, ActionBox::RL.beta);
    // serde directly: a name or a table
    let b: ActionBox = toml::Value::String("wide".into()).try_into().unwrap();
    assert_eq!(b, ActionBox::WIDE);
    let e = toml::Value::String("narrow".into())
        .try_into::<ActionBox>()
        .unwrap_err();
    assert!(e.to_string().contains("action_box"), "{e}");
    // A named box, then a partial table over it (Python's config_file + config=...).
    let mut base: toml::Table = "action_box = \"wide\"\n".parse().unwrap();
    let over: toml::Table = "action_box = { theta_s = [-1.0, -0.1] }\n".parse().unwrap();
    throwlab_env::overlay_toml(&mut base, over).unwrap();
    let c = EnvConfig::from_toml_str(&toml::to_string(&base).unwrap()).unwrap();
    assert_eq!(c.action_box.alpha, ActionBox::WIDE.alpha);
    assert_eq!(c.action_box.beta, ActionBox::WIDE.beta);
    assert_eq!(c.action_box.theta_s, [-1.0, -0.1]);
}

#[test]
fn bad_option_values_are_errors_naming_the_field() {
    let cases = [
        ("action_box = \"narrow\"\n", "action_box"),
        ("observation = \"normalised\"\n", "observation"),
        ("reward = \"mm\"\n", "reward"),
        ("reward_clip = 0.0\n", "reward_clip"),
        ("reward_clip = -1.0\n", "reward_clip"),
        ("reward_clip = nan\n", "reward_clip"),
        ("reward_clip = inf\n", "reward_clip"),
        ("reward_clip = 1e7\n", "reward_clip"),
    ];
    for (text, name) in cases {
        let e = EnvConfig::from_toml_str(text).unwrap_err();
        assert_eq!(field(&e), name, "{text}: {e}");
        assert!(e.to_string().contains(name), "{e}");
    }
    // Values of the wrong type: the parser's message names the key.
    for (text, name) in [
        ("observation = 1\n", "observation"),
        ("reward = true\n", "reward"),
        ("reward_clip = \"big\"\n", "reward_clip"),
        ("action_box = 3\n", "action_box"),
    ] {
        let e = EnvConfig::from_toml_str(text).unwrap_err();
        assert!(e.to_string().contains(name), "{text}: {e}");
    }
    // ThrowEnv::new validates a config built in code the same way.
    let c = EnvConfig {
        reward_clip: f64::NAN,
        ..EnvConfig::default()
    };
    assert_eq!(field(&ThrowEnv::new(c).unwrap_err()), "reward_clip");
}

/// Throws `commands` from seed `seed` under `config`.
fn throws(config: EnvConfig, seed: u64, commands: &[ArmCommand]) -> Vec<throwlab_env::Step> {
    let mut env = ThrowEnv::new(config).unwrap();
    env.reset(Some(seed));
    commands.iter().map(|c| env.step(*c).unwrap()).collect()
}

#[test]
fn the_forms_change_the_observation_and_reward_only() {
    let raw = EnvConfig {
        goals: GoalSchedule::random_standard(),
        observation: ObservationMode::Raw,
        reward: RewardMode::Metres,
        ..EnvConfig::default()
    };
    let scaled = EnvConfig {
        observation: ObservationMode::Scaled,
        reward: RewardMode::Epsilon,
        reward_clip: 4.0,
        ..raw.clone()
    };
    let commands = [
        ArmCommand::new(-2400.0, 184.0, -0.1),
        ArmCommand::new(-50.0, 1.0, -1.0), // no release: no measurement
        ArmCommand::new(-2000.0, 200.0, -0.3),
        ArmCommand::new(-3000.0, 240.0, -0.2),
    ];
    let a = throws(raw, 11, &commands);
    let b = throws(scaled, 11, &commands);
    let r = STANDARD_GOAL_REGION;
    let mut measured = 0;
    for (x, y) in a.iter().zip(&b) {
        // Same physics and RNG stream, bit for bit.
        assert_eq!(x.report, y.report);
        assert_eq!(x.reward_metres().to_bits(), y.reward_metres().to_bits());
        let g = x.report.goal;
        assert_eq!(x.observation[0..2], g);
        let gs = [
            2.0 * (g[0] - r.x[0]) / (r.x[1] - r.x[0]) - 1.0,
            2.0 * (g[1] - r.y[0]) / (r.y[1] - r.y[0]) - 1.0,
        ];
        assert_eq!(y.observation[0..2], gs);
        assert!(gs.iter().all(|v| (-1.0..=1.0).contains(v)), "{gs:?}");
        assert_eq!(x.observation[4..], y.observation[4..]);
        match x.report.error {
            Some(e) => {
                measured += 1;
                let n = e[0].hypot(e[1]);
                assert_eq!(x.reward, -n);
                assert_eq!(y.reward, -(n / GOAL_TOLERANCE).min(4.0));
                assert_eq!(
                    x.observation[2..4],
                    [e[0].clamp(-1.0, 1.0), e[1].clamp(-1.0, 1.0)]
                );
                let es = [
                    (e[0] / GOAL_TOLERANCE).clamp(-SCALED_ERROR_CLIP, SCALED_ERROR_CLIP),
                    (e[1] / GOAL_TOLERANCE).clamp(-SCALED_ERROR_CLIP, SCALED_ERROR_CLIP),
                ];
                assert_eq!(y.observation[2..4], es);
            }
            None => {
                assert_eq!(x.reward, NO_MEASUREMENT_REWARD);
                assert_eq!(y.reward, -4.0);
            }
        }
    }
    assert!(measured >= 2, "{measured}");
    assert!(a[1].report.error.is_none());
}

#[test]
fn the_epsilon_reward_is_clipped_for_a_far_miss() {
    // A fixed goal far from where the command throws: the error is beyond 20 ε.
    let c = EnvConfig {
        goals: GoalSchedule::Fixed { goal: [0.9, 0.9] },
        ..EnvConfig::default()
    };
    let s = &throws(c, 5, &[ArmCommand::new(-2400.0, 184.0, -0.1)])[0];
    let n = s.report.error_norm().unwrap();
    assert!(n / GOAL_TOLERANCE > REWARD_CLIP, "{n}");
    assert_eq!(s.reward, -REWARD_CLIP);
    assert_eq!(s.reward_metres(), -n);
    // The goal outside G maps outside [-1, 1], the error to the clip.
    assert!(s.observation[0] > 1.0 && s.observation[1] > 1.0);
    assert!(
        s.observation[2..4]
            .iter()
            .all(|v| v.abs() <= SCALED_ERROR_CLIP)
    );
}

#[test]
fn normalised_actions_map_onto_the_configured_box() {
    for (name, b) in [("rl", ActionBox::RL), ("wide", ActionBox::WIDE)] {
        let c = EnvConfig::from_toml_str(&format!("action_box = \"{name}\"\n")).unwrap();
        let mut env = ThrowEnv::new(c).unwrap();
        env.reset(Some(1));
        let s = env.step_normalized([-1.0, 1.0, 0.0]).unwrap();
        assert_eq!(s.report.command.alpha, b.alpha[0]);
        assert_eq!(s.report.command.beta, b.beta[1]);
        assert_eq!(s.observation[4..6], [-1.0, 1.0]);
        assert!(s.observation[6].abs() < 1e-12, "{}", s.observation[6]);
    }
}
