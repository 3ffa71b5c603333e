//! Fuzz suite for the model and the inverse solver (issue #11): random goals (outside G
//! and absurd ones included) and absurd warm starts. `solve_warm` / `solve_cold` return a
//! status and finite commands, never hang; `first_release_time` returns for any command.
//! `THROWLAB_FUZZ_CASES` raises the case count.

use std::time::{Duration, Instant};

use proptest::prelude::*;
use throwlab_agents::inverse::{InverseSettings, InverseSolution, InverseSolver};
use throwlab_agents::model::ModelParams;
use throwlab_env::fuzz::{SPECIAL_VALUES, cases};

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        proptest::sample::select(SPECIAL_VALUES.to_vec()),
        any::<f64>(),
        -1e4..1e4f64,
        -2.0..2.0f64,
    ]
}

fn goal() -> impl Strategy<Value = [f64; 2]> {
    prop_oneof![
        (0.10..0.35f64, 0.30..0.42f64).prop_map(|(x, y)| [x, y]),
        (-2.0..2.0f64, -2.0..2.0f64).prop_map(|(x, y)| [x, y]),
        (any_value(), any_value()).prop_map(|(x, y)| [x, y]),
    ]
}

fn warm_start() -> impl Strategy<Value = [f64; 4]> {
    prop_oneof![
        (
            -4000.0..-400.0f64,
            50.0..240.0f64,
            -1.5..-0.01f64,
            0.01..0.2f64
        )
            .prop_map(|(a, b, t, r)| [a, b, t, r]),
        proptest::collection::vec(any_value(), 4).prop_map(|v| [v[0], v[1], v[2], v[3]]),
    ]
}

fn solver(limits: bool) -> InverseSolver {
    InverseSolver::new(InverseSettings {
        with_actuator_limits: limits,
        ..InverseSettings::default()
    })
    .unwrap()
}

fn check(s: &InverseSolution, started: Instant) -> Result<(), TestCaseError> {
    prop_assert!(started.elapsed() < Duration::from_secs(20), "slow solve");
    prop_assert!(s.u.iter().all(|v| v.is_finite()), "{s:?}");
    prop_assert!(s.apex.iter().all(|v| v.is_finite()), "{s:?}");
    prop_assert!(s.h_t.is_finite() && s.objective.is_finite() || !s.status.is_success());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(32)))]

    #[test]
    fn solves_return_a_status_and_finite_commands(
        g in goal(), u in warm_start(), limits in any::<bool>(),
    ) {
        let mut s = solver(limits);
        let t = Instant::now();
        check(&s.solve_warm(g, u), t)?;
        let t = Instant::now();
        check(&s.solve_cold(g), t)?;
        let t = Instant::now();
        check(&s.solve_warm(g, u), t)?;
    }

    #[test]
    fn first_release_time_returns_for_any_command(
        a in any_value(), b in any_value(), t in any_value(),
    ) {
        let started = Instant::now();
        if let Some(r) = ModelParams::default().first_release_time(a, b, t) {
            prop_assert!(r.is_finite() && r > 0.0);
        }
        prop_assert!(started.elapsed() < Duration::from_secs(5));
    }
}

#[test]
fn first_release_time_returns_for_a_root_beyond_8192_s() {
    let t = Instant::now();
    let r = ModelParams::default().first_release_time(-1e-11, 1e-4, -1.2);
    assert!(r.is_none_or(|r| r.is_finite() && r > 8192.0), "{r:?}");
    assert!(t.elapsed() < Duration::from_secs(5));
}

#[test]
fn warm_solve_with_huge_theta_s_returns() {
    let mut s = solver(false);
    let t = Instant::now();
    let sol = s.solve_warm(
        [0.20508930888785565, 0.27313906973168717],
        [-0.001, 354.9848846286475, -1e300, 0.05],
    );
    check(&sol, t).unwrap();
}

#[test]
fn warm_solve_with_non_finite_start_is_a_cold_solve() {
    let g = [0.2, 0.35];
    let mut a = solver(true);
    let mut b = solver(true);
    let warm = a.solve_warm(g, [f64::NAN, 184.0, -0.1, 0.09]);
    let cold = b.solve_cold(g);
    assert_eq!(warm, cold);
}
