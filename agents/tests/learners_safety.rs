//! Every learner of the registry, fed random outcomes (measured, missing, huge or
//! non-finite errors) for many throws and random goal changes, only ever proposes finite
//! commands inside the command domain; and learners are deterministic given reset(seed).

use proptest::prelude::*;
use throwlab_agents::learner::{Learner, ThrowContext, ThrowOutcome};
use throwlab_agents::learners::{LEARNER_NAMES, build_learner};
use throwlab_agents::model::ModelParams;
use throwlab_env::env::OBS_DIM;

#[derive(Debug, Clone)]
enum Fake {
    None,
    Error(f64, f64),
    NonFinite,
}

fn fake() -> impl Strategy<Value = Fake> {
    prop_oneof![
        2 => Just(Fake::None),
        1 => Just(Fake::NonFinite),
        3 => (-0.05f64..0.05, -0.05f64..0.05).prop_map(|(x, y)| Fake::Error(x, y)),
        2 => (-1e6f64..1e6, -1e6f64..1e6).prop_map(|(x, y)| Fake::Error(x, y)),
    ]
}

const GOALS: [[f64; 2]; 3] = [[0.10, 0.30], [0.15, 0.35], [0.25, 0.36]];

fn drive(
    learner: &mut dyn Learner,
    seed: u64,
    goal_idx: &[usize],
    outcomes: &[Fake],
) -> Vec<[f64; 3]> {
    learner.reset(seed);
    let mut out = Vec::new();
    for (i, (g, o)) in goal_idx.iter().zip(outcomes).enumerate() {
        let goal = GOALS[*g];
        let ctx = ThrowContext {
            throw_index: i as u32,
            goal,
            observation: [0.0; OBS_DIM],
        };
        let c = learner.propose(&ctx);
        assert!(
            c.validate().is_ok(),
            "{} proposed an invalid command {c:?} at throw {i}",
            learner.name()
        );
        out.push([c.alpha, c.beta, c.theta_s]);
        let (measured, error) = match o {
            Fake::None => (None, None),
            Fake::NonFinite => (
                Some([f64::NAN, f64::INFINITY]),
                Some([f64::NAN, f64::NEG_INFINITY]),
            ),
            Fake::Error(x, y) => (Some([goal[0] - x, goal[1] - y]), Some([*x, *y])),
        };
        learner.learn(&ThrowOutcome {
            throw_index: i as u32,
            goal,
            command: c,
            measured_apex: measured,
            error,
        });
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn learners_never_command_invalid_actions(
        learner in 0..LEARNER_NAMES.len(),
        seed in any::<u64>(),
        goals in prop::collection::vec(prop_oneof![6 => Just(0usize), 1 => 0usize..3], 48),
        outcomes in prop::collection::vec(fake(), 48),
    ) {
        let name = LEARNER_NAMES[learner];
        let mut l = build_learner(name, ModelParams::default()).expect("registered");
        drive(l.as_mut(), seed, &goals, &outcomes);
    }
}

#[test]
fn every_new_learner_is_safe_and_deterministic() {
    // All the learners of this crate but the virtual-goal family (own tests), each for a
    // fixed adversarial sequence: deterministic given the seed, and the stochastic ones
    // differ between seeds.
    let outcomes: Vec<Fake> = (0..40)
        .map(|i| match i % 7 {
            0 => Fake::None,
            1 => Fake::Error(1e5, -1e5),
            2 => Fake::NonFinite,
            _ => Fake::Error(0.01 * ((i % 5) as f64 - 2.0), 0.02),
        })
        .collect();
    let goals: Vec<usize> = (0..40).map(|i| if i < 20 { 0 } else { i % 3 }).collect();
    for name in [
        "newton-ilc",
        "broyden-ilc",
        "secant-ilc",
        "rls-ilc",
        "spsa",
        "fdsa",
        "cmaes",
        "cem",
        "pgpe",
    ] {
        let mut a = build_learner(name, ModelParams::default()).expect("registered");
        let mut b = build_learner(name, ModelParams::default()).expect("registered");
        let ra = drive(a.as_mut(), 7, &goals, &outcomes);
        let rb = drive(b.as_mut(), 7, &goals, &outcomes);
        assert_eq!(ra, rb, "{name} is not deterministic");
        let again = drive(a.as_mut(), 7, &goals, &outcomes);
        assert_eq!(ra, again, "{name}: reset does not restore the start");
        if matches!(name, "spsa" | "cmaes" | "cem" | "pgpe" | "rls-ilc") {
            let rc = drive(a.as_mut(), 8, &goals, &outcomes);
            assert_ne!(ra, rc, "{name} ignores the seed");
        }
    }
}
