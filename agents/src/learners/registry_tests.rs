//! Tests of the registry: names, entries, registration, the erased settings.

use super::*;
use crate::learners::settings::{CmaesConfig, SpsaConfig};
use crate::learners::{LEARNER_NAMES, builtin};

/// The list `LEARNER_NAMES` was before the registry (issue #26): the leaderboard's
/// default order.
const OLD_LEARNER_NAMES: [&str; 14] = [
    "virtual-goal",
    "virtual-goal-nolimits",
    "model-inverse",
    "newton-ilc",
    "broyden-ilc",
    "secant-ilc",
    "rls-ilc",
    "spsa",
    "fdsa",
    "cmaes",
    "cem",
    "pgpe",
    "virtual-goal-transfer",
    "newton-ilc-transfer",
];

#[test]
fn the_names_are_the_old_list_in_its_order() {
    assert_eq!(*LEARNER_NAMES, OLD_LEARNER_NAMES);
    assert_eq!(Registry::builtin().default_names(), OLD_LEARNER_NAMES);
    let names = Registry::builtin().names();
    assert_eq!(names[..14], OLD_LEARNER_NAMES);
    assert_eq!(names.len(), if cfg!(feature = "torch") { 17 } else { 14 });
    assert_eq!(
        Registry::builtin().tunable_names(),
        [
            "newton-ilc",
            "broyden-ilc",
            "secant-ilc",
            "rls-ilc",
            "spsa",
            "fdsa",
            "cmaes",
            "cem",
            "pgpe"
        ]
    );
}

#[test]
fn every_builtin_reference_validates_and_builds() {
    let registry = Registry::builtin();
    for e in registry.entries() {
        let name = e.name();
        let Some(reference) = e.reference() else {
            assert!(TORCH_NAMES.contains(&name), "{name} has no settings");
            continue;
        };
        assert_eq!(reference.learner(), name);
        assert_eq!(registry.resolve(&reference).unwrap(), reference);
        let learner = registry
            .build(name, ModelParams::default(), Some(&reference))
            .unwrap();
        assert_eq!(learner.name(), name);
        let learner = registry.build(name, ModelParams::default(), None).unwrap();
        assert_eq!(learner.name(), name);
    }
}

const TORCH_NAMES: [&str; 3] = ["ppo", "ppo-finetune", "ppo-residual"];

#[test]
fn every_knob_names_a_real_field_within_its_range() {
    for e in Registry::builtin().entries() {
        let Some(reference) = e.reference() else {
            assert!(e.tune_space().is_empty());
            continue;
        };
        for k in e.tune_space() {
            let v = reference
                .get(k.field)
                .unwrap_or_else(|| panic!("{}: knob {} names no field", e.name(), k.field));
            if k.scale == KnobScale::Flag {
                assert!(v.is_boolean(), "{}.{}", e.name(), k.field);
                continue;
            }
            assert!(v.is_number(), "{}.{}", e.name(), k.field);
            for end in [k.low, k.high] {
                let mut s = reference.clone();
                s.set(
                    k.field,
                    if k.scale == KnobScale::Integer {
                        serde_json::Value::from(end as u64)
                    } else {
                        serde_json::Value::from(end)
                    },
                );
                match e.settings(s.fields_value()) {
                    Ok(_) | Err(SettingsError::Inconsistent { .. }) => {}
                    Err(err) => panic!("{}.{} = {end}: {err}", e.name(), k.field),
                }
            }
        }
    }
}

const MINE: LearnerEntry<SpsaConfig> = LearnerEntry::<SpsaConfig>::new(
    "my-spsa",
    LearnerClass::BlackBox,
    "spsa under another name",
    |p, s| Ok(Box::new(crate::learners::spsa::spsa_with(p, *s))),
);

#[test]
fn a_learner_registered_twice_or_misnamed_is_refused() {
    let mut r = Registry::with_builtins();
    r.register(MINE).unwrap();
    assert_eq!(
        r.register(MINE),
        Err(RegistryError::Duplicate("my-spsa".into()))
    );
    assert!(matches!(
        r.register(builtin::SPSA),
        Err(RegistryError::Duplicate(_))
    ));
    for bad in [
        "", "My-spsa", "my_spsa", "-a", "a-", "a--b", "1a", "tuning", "a b",
    ] {
        let e = LearnerEntry { name: bad, ..MINE };
        assert!(
            matches!(r.register(e), Err(RegistryError::BadName { .. })),
            "{bad:?} was accepted"
        );
    }
    assert_eq!(r.names().last(), Some(&"my-spsa"));
    assert_eq!(r.class_of("my-spsa"), Some(LearnerClass::BlackBox));
    // The built-in registry is unchanged.
    assert!(Registry::builtin().get("my-spsa").is_none());
    let e = Registry::builtin().unknown("nope").to_string();
    assert!(e.contains("`nope`") && e.contains("virtual-goal, "), "{e}");
}

const NO_FIELD: &[Knob] = &[Knob::new("b", 0.1, 1.0, KnobScale::Log)];
const OUTSIDE: &[Knob] = &[Knob::new("c", 0.001, 0.9, KnobScale::Log)];
const LOG0: &[Knob] = &[Knob::new("big_a", 0.0, 10.0, KnobScale::Log)];

#[test]
fn a_malformed_tune_space_is_refused() {
    let mut r = Registry::new();
    let no_field = MINE.with_tune_space(NO_FIELD);
    let e = r.register(no_field).unwrap_err().to_string();
    assert!(e.contains("`b`") && e.contains("names no field"), "{e}");
    let outside = MINE.with_tune_space(OUTSIDE);
    let e = r.register(outside).unwrap_err().to_string();
    assert!(e.contains("`c`") && e.contains("outside"), "{e}");
    let log0 = MINE.with_tune_space(LOG0);
    assert!(matches!(
        r.register(log0),
        Err(RegistryError::BadKnob { .. })
    ));
    assert!(r.names().is_empty());
}

#[test]
fn settings_from_a_value_are_completed_checked_and_ordered() {
    let r = Registry::builtin();
    let s = r
        .settings("spsa", serde_json::json!({"max_step": 0.1, "a": 0.5}))
        .unwrap();
    let c: SpsaConfig = s.typed().unwrap();
    assert_eq!(c.a, 0.5);
    assert_eq!(c.max_step, 0.1);
    assert_eq!(c.c, SpsaConfig::default().c);
    // Complete, in the struct's order.
    let fields: Vec<&str> = s.fields().map(|(k, _)| k).collect();
    assert_eq!(fields, ["a", "big_a", "c", "alpha", "gamma", "max_step"]);
    #[derive(serde::Serialize)]
    struct Typed {
        spsa: SpsaConfig,
    }
    assert_eq!(
        toml::to_string(&s).unwrap(),
        toml::to_string(&Typed { spsa: c }).unwrap()
    );
    let e = r
        .settings("spsa", serde_json::json!({"b": 1}))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`spsa`") && e.contains("unknown field `b`"),
        "{e}"
    );
    let e = r
        .settings("spsa", serde_json::json!({"c": -1.0}))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`spsa`") && e.contains("`c`"), "{e}");
    let e = r.settings("spsb", serde_json::json!({})).unwrap_err();
    assert!(matches!(e, SettingsError::UnknownLearner(_)), "{e}");
    let bad = CmaesConfig {
        sigma0: 0.3,
        sigma_max: 0.1,
        ..CmaesConfig::default()
    };
    assert!(matches!(
        r.resolve(&builtin::CMAES.settings(&bad)),
        Err(SettingsError::Inconsistent { .. })
    ));
}

#[test]
fn settings_for_another_learner_or_without_a_file_are_refused() {
    let r = Registry::builtin();
    let spsa = r.reference("spsa").unwrap();
    let e = r
        .build("cmaes", ModelParams::default(), Some(&spsa))
        .err()
        .unwrap();
    assert!(
        matches!(e, BuildError::Settings(SettingsError::WrongLearner { .. })),
        "{e}"
    );
    let e = r
        .build("nope", ModelParams::default(), Some(&spsa))
        .err()
        .unwrap();
    assert!(matches!(e, BuildError::Unknown(_)), "{e}");
    let ppo = builtin::PPO;
    assert!(DynLearnerEntry::reference(&ppo).is_none());
    assert!(matches!(
        DynLearnerEntry::settings(&ppo, serde_json::json!({})),
        Err(SettingsError::NoSettingsFor(_))
    ));
}

/// A learner name that holds a newline or is huge is shown escaped and clipped: the
/// message stays one short line (the CLI prints one `error:` line).
#[test]
fn unknown_learner_names_are_escaped_and_clipped() {
    let r = Registry::builtin();
    let e = r.unknown("spsa\nrm -rf").to_string();
    assert!(!e.contains('\n'), "{e}");
    assert!(e.contains(r"spsa\nrm -rf"), "{e}");
    let huge = "x".repeat(1_000_000);
    let e = r.unknown(&huge).to_string();
    assert!(e.len() < 2000, "{} bytes", e.len());
}
