//! Tests of the tuner.

use super::*;

fn small(learner: &str) -> TuneConfig {
    TuneConfig {
        trials: 4,
        seeds: [1000, 1003],
        ..TuneConfig::new(learner, ScenarioKind::Paper)
    }
}

#[test]
fn every_sampled_setting_is_valid_and_inside_its_space() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    for learner in [
        "spsa",
        "fdsa",
        "cmaes",
        "cem",
        "pgpe",
        "newton-ilc",
        "broyden-ilc",
        "secant-ilc",
        "rls-ilc",
    ] {
        let space = search_space(learner).unwrap();
        for _ in 0..200 {
            let s = sample_valid(&Registry::builtin(), learner, space, &mut rng).unwrap();
            let v = serde_json::to_value(&s).unwrap();
            for k in space.iter().filter(|k| k.scale != KnobScale::Flag) {
                let x = v[learner][k.field].as_f64().unwrap();
                assert!((k.low..=k.high).contains(&x), "{learner}.{} = {x}", k.field);
            }
        }
    }
    assert!(search_space("virtual-goal").is_none());
}

#[test]
fn tuning_is_deterministic_and_never_worse_than_the_reference() {
    let a = tune(&small("spsa")).unwrap();
    let b = tune(&small("spsa")).unwrap();
    assert_eq!(a.chosen, b.chosen);
    assert_eq!(a.trials, b.trials);
    assert!(better(&a.best, &a.reference).is_le());
    assert_eq!(
        a.reference.settings,
        LearnerSettings::reference("spsa").unwrap()
    );
    assert!(a.tuning_throws >= 4 * 32);
    assert!(trials_csv(&a).lines().count() == 5);
}

#[test]
fn another_executor_of_the_trials_gives_the_same_tuning() {
    let config = small("cmaes");
    let direct = tune(&config).unwrap();
    // Each rung's trials evaluated last to first, each alone on one thread, as
    // separate Ray Tune trials would.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut rungs = Vec::new();
    let other = tune_with(&config, |batch, seeds| {
        rungs.push((batch.len(), seeds.len()));
        let mut scores: Vec<TrialScore> = batch
            .iter()
            .rev()
            .map(|(_, s)| pool.install(|| evaluate_trial(&config, s, seeds)))
            .collect::<Result<_, _>>()?;
        scores.reverse();
        Ok(scores)
    })
    .unwrap();
    assert_eq!(other.chosen, direct.chosen);
    assert_eq!(other.trials, direct.trials);
    assert_eq!(other.tuning_throws, direct.tuning_throws);
    // 4 seeds: rungs of 1, 2 and 4 seeds, keeping the best third (rounded up).
    assert_eq!(rungs[..3], [(4, 1), (2, 2), (1, 4)]);
    let short = tune_with(&config, |_, _| Ok(Vec::new())).unwrap_err();
    assert!(
        short
            .to_string()
            .contains("0 scores for 4 trials in rung 0"),
        "{short}"
    );
}

#[test]
fn bad_tuning_requests_are_named() {
    let e = |c: TuneConfig| tune(&c).unwrap_err().to_string();
    assert!(
        e(TuneConfig {
            seeds: [0, 31],
            ..small("spsa")
        })
        .contains("overlap")
    );
    assert!(
        e(TuneConfig {
            seeds: [1031, 1000],
            ..small("spsa")
        })
        .contains("below")
    );
    assert!(
        e(TuneConfig {
            trials: 0,
            ..small("spsa")
        })
        .contains("--trials")
    );
    assert!(e(small("virtual-goal")).contains("no search space"));
}
