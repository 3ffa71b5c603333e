//! The unit tests of `floor` (kept apart so the module reads as its code).

use super::*;

fn small(source: NoiseSource) -> FloorConfig {
    FloorConfig {
        grid: [2, 1],
        learning_throws: 10,
        throws: 40,
        source,
        ..FloorConfig::default()
    }
}

#[test]
fn grid_spans_the_region_corners() {
    let c = FloorConfig::default();
    let g = c.goals();
    assert_eq!(g.len(), 18);
    assert_eq!(g[0], [0.10, 0.30]);
    assert_eq!(g[5], [0.25, 0.30]);
    assert_eq!(g[17], [0.25, 0.36]);
    let one = FloorConfig { grid: [1, 1], ..c };
    let mid = one.goals()[0];
    assert!((mid[0] - 0.175).abs() < 1e-12 && (mid[1] - 0.33).abs() < 1e-12);
}

#[test]
fn two_runs_agree_bit_for_bit() {
    let c = small(NoiseSource::All);
    let a = noise_floor(&c).unwrap();
    let b = noise_floor(&c).unwrap();
    assert_eq!(a, b);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(a.points.len(), 2);
    assert!(a.points.iter().all(|p| p.measured == 40));
}

#[test]
fn camera_only_is_much_tighter_than_all() {
    let goal_only = |source| FloorConfig {
        grid: [1, 1],
        ..small(source)
    };
    let all = noise_floor(&goal_only(NoiseSource::All)).unwrap().points[0].clone();
    let cam = noise_floor(&goal_only(NoiseSource::Camera)).unwrap().points[0].clone();
    let norm = |p: &FloorPoint| p.sd_x_mm.hypot(p.sd_y_mm);
    assert!(
        norm(&cam) < 0.5 * norm(&all),
        "camera {cam:?} vs all {all:?}"
    );
}

#[test]
fn bad_configs_name_their_field() {
    let field = |c: FloorConfig| match noise_floor(&c) {
        Err(FloorError::InvalidField { field, .. }) => field.to_owned(),
        Err(FloorError::UnknownLearner(_)) => "learner".to_owned(),
        other => panic!("expected a config error, got {other:?}"),
    };
    let d = FloorConfig::default;
    assert_eq!(
        field(FloorConfig {
            grid: [0, 3],
            ..d()
        }),
        "grid.nx"
    );
    assert_eq!(
        field(FloorConfig {
            grid: [6, 51],
            ..d()
        }),
        "grid.ny"
    );
    assert_eq!(field(FloorConfig { throws: 1, ..d() }), "throws");
    let inverted = GoalRegion {
        x: [0.35, 0.10],
        y: [0.30, 0.42],
    };
    assert_eq!(
        field(FloorConfig {
            region: inverted,
            ..d()
        }),
        "region.x"
    );
    let overflowing = GoalRegion {
        x: [0.10, 0.35],
        y: [-1e308, 1e308],
    };
    assert_eq!(
        field(FloorConfig {
            region: overflowing,
            ..d()
        }),
        "region.y"
    );
    // Regression (issue #24): a huge but finite region was blamed on the env's
    // `goals.goal` of one grid point.
    let far = GoalRegion {
        x: [1e308, 1e308],
        y: [0.30, 0.36],
    };
    assert_eq!(field(FloorConfig { region: far, ..d() }), "region.x");
    let e = noise_floor(&FloorConfig {
        learner: "nope".into(),
        ..d()
    })
    .unwrap_err();
    assert!(e.to_string().contains("`learner`"), "{e}");
    assert_eq!(
        field(FloorConfig {
            learner: "nope".into(),
            ..d()
        }),
        "learner"
    );
    assert!(matches!(
        "wind".parse::<NoiseSource>(),
        Err(FloorError::UnknownSource { .. })
    ));
}

#[test]
fn a_given_simulator_replaces_the_presets_and_is_validated() {
    // The paper preset's encoder (2^17 · 100 counts) against the 2^20 one it had
    // before issue #10: the map changes, the config says which simulator it mapped,
    // a bad one is refused.
    let base = FloorConfig {
        grid: [1, 1],
        region: GoalRegion {
            x: [0.30, 0.30],
            y: [0.42, 0.42],
        },
        learning_throws: 20,
        throws: 100,
        ..FloorConfig::default()
    };
    let mut fine = SimConfig::preset(NoisePreset::Paper);
    fine.servo.encoder_counts_per_rev = 1 << 20;
    let with = FloorConfig {
        sim: Some(fine),
        ..base.clone()
    };
    assert_eq!(with.sim(), fine);
    assert_eq!(base.sim(), SimConfig::preset(NoisePreset::Paper));
    let (a, b) = (noise_floor(&base).unwrap(), noise_floor(&with).unwrap());
    assert_ne!(a.points[0].command, b.points[0].command);
    let json = serde_json::to_string(&b).unwrap();
    assert!(
        json.contains("\"encoder_counts_per_rev\":1048576"),
        "{json}"
    );
    assert!(!serde_json::to_string(&a).unwrap().contains("\"sim\""));
    let back: FloorMap = serde_json::from_str(&json).unwrap();
    assert_eq!(back, b);
    let mut broken = fine;
    broken.servo.kp = -1.0;
    let e = noise_floor(&FloorConfig {
        sim: Some(broken),
        ..base
    })
    .unwrap_err();
    assert!(e.to_string().contains("servo.kp"), "{e}");
}

#[test]
fn sources_switch_off_the_others() {
    let sim = SimConfig::preset(NoisePreset::Windy);
    let f = NoiseSource::Friction.apply(sim);
    assert_eq!(f.friction.mu_std, sim.friction.mu_std);
    assert_eq!(
        (f.object.placement_std, f.camera.noise_std, f.air.wind_std),
        (0.0, 0.0, 0.0)
    );
    let p = NoiseSource::Placement.apply(sim);
    assert_eq!(p.object.placement_std, sim.object.placement_std);
    assert_eq!((p.friction.mu_std, p.camera.noise_std), (0.0, 0.0));
    let c = NoiseSource::Camera.apply(sim);
    assert_eq!(c.camera.noise_std, sim.camera.noise_std);
    assert_eq!((c.friction.mu_std, c.object.placement_std), (0.0, 0.0));
    assert_eq!(NoiseSource::All.apply(sim), sim);
}
