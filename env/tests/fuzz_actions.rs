//! Fuzz suite for actions (issue #11): random raw and normalised actions, non-finite and
//! out-of-domain ones included. A rejected action names its field and leaves the env
//! unchanged (the next throw equals, bit for bit, that of a clone that never saw it); a
//! traced and an untraced step of the same command give the same report bits, for every
//! preset and commands in and outside the action box. `THROWLAB_FUZZ_CASES` raises the
//! case count.

use std::f64::consts::FRAC_PI_2;

use proptest::prelude::*;
use throwlab_env::fuzz::{SPECIAL_VALUES, cases};
use throwlab_env::{
    ActionError, ArmCommand, EnvConfig, EnvError, NoisePreset, Step, ThrowEnv, ThrowTrace,
};

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::sample::select(SPECIAL_VALUES.to_vec()),
        any::<f64>(),
        -1e4..1e4f64,
        -2.0..2.0f64,
    ]
}

fn preset() -> impl Strategy<Value = NoisePreset> {
    proptest::sample::select(NoisePreset::ALL.to_vec())
}

/// A step's outcome as exact text: `{:?}` of an f64 round-trips, so equal text is equal
/// bits (±0 and NaN included).
fn bits(s: &Step) -> String {
    format!(
        "{:?} {:?} {:?}",
        s.report,
        s.observation,
        s.reward.to_bits()
    )
}

fn env(preset: NoisePreset, seed: u64) -> ThrowEnv {
    let mut env = ThrowEnv::new(EnvConfig::preset(preset)).unwrap();
    env.reset(Some(seed));
    env
}

const CHECK: ArmCommand = ArmCommand::new(-2400.0, 184.0, -0.1);

fn field_is_named(e: &EnvError) -> bool {
    match e {
        EnvError::Action(ActionError::NonFinite { field, .. })
        | EnvError::Action(ActionError::OutOfRange { field, .. }) => {
            e.to_string().contains(field) && e.to_string().len() < 300
        }
        _ => false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(64)))]

    #[test]
    fn a_rejected_raw_action_names_the_field_and_leaves_the_env_unchanged(
        alpha in any_value(), beta in any_value(), theta_s in any_value(),
        p in preset(), seed in any::<u64>(),
    ) {
        let mut e = env(p, seed);
        let mut untouched = e.clone();
        let c = ArmCommand::new(alpha, beta, theta_s);
        match e.step(c) {
            Ok(s) => {
                prop_assert!(c.validate().is_ok());
                prop_assert!(s.reward.is_finite());
                prop_assert!(s.observation.iter().all(|x| x.is_finite()));
            }
            Err(err) => {
                prop_assert!(field_is_named(&err), "{err}");
                let mut trace = ThrowTrace::default();
                prop_assert!(e.step_traced(c, &mut trace).is_err());
                prop_assert_eq!(bits(&e.step(CHECK).unwrap()), bits(&untouched.step(CHECK).unwrap()));
            }
        }
    }

    #[test]
    fn a_rejected_normalised_action_names_the_field_and_leaves_the_env_unchanged(
        a in proptest::collection::vec(any_value(), 3), p in preset(), seed in any::<u64>(),
    ) {
        let mut e = env(p, seed);
        let mut untouched = e.clone();
        match e.step_normalized([a[0], a[1], a[2]]) {
            Ok(s) => {
                prop_assert!(a.iter().all(|v| (-1.0..=1.0).contains(v)));
                prop_assert!(s.reward.is_finite());
            }
            Err(err) => {
                prop_assert!(field_is_named(&err), "{err}");
                prop_assert_eq!(bits(&e.step(CHECK).unwrap()), bits(&untouched.step(CHECK).unwrap()));
            }
        }
    }

    #[test]
    fn traced_and_untraced_steps_give_the_same_report_bits(
        alpha in prop_oneof![-8000.0..-400.0f64, -30000.0..-1.0f64],
        beta in prop_oneof![20.0..400.0f64, 1e-3..2000.0f64],
        theta_s in prop_oneof![-1.5..-0.02f64, -1.5..-1e-4f64, -FRAC_PI_2 + 1e-9..-1.5f64],
        p in preset(), seed in any::<u64>(),
    ) {
        let c = ArmCommand::new(alpha, beta, theta_s);
        prop_assume!(c.validate().is_ok());
        let mut plain = env(p, seed);
        let mut traced = plain.clone();
        let mut trace = ThrowTrace::default();
        for _ in 0..2 {
            let a = plain.step(c).unwrap();
            let b = traced.step_traced(c, &mut trace).unwrap();
            prop_assert_eq!(bits(&a), bits(&b));
        }
    }
}
