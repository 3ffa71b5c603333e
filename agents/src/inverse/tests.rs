use super::*;
use crate::model::in_actuator_region;

/// (Nearly) apex-only objective. wT = 0 exactly is degenerate (a 1-D family of exact
/// solutions), so a small wT = 1e-5 regularises it (apex shift ~1e-7 m), with the
/// eigenvalue floor lowered below the resulting tangential curvature (~3e-7) and the
/// Gauss–Newton Hessian (the exact one converges only linearly on this near-degenerate
/// problem).
fn settings_pure_apex() -> InverseSettings {
    let mut s = InverseSettings {
        weights: Weights {
            wt: 1e-5,
            ..Weights::default()
        },
        ..InverseSettings::default()
    };
    s.sqp.min_eigenvalue = 1e-9;
    s.sqp.hessian = HessianMode::GaussNewton;
    s.sqp.max_iter = 200;
    s
}

fn check_feasible(s: &InverseSettings, sol: &InverseSolution) {
    assert!(sol.status.is_success(), "{sol:?}");
    assert!(sol.first_root_ok, "{sol:?}");
    assert!(sol.h_t.abs() < 1e-9, "h_T = {}", sol.h_t);
    assert!(
        in_actuator_region(&s.params, &s.margins, s.with_actuator_limits, &sol.u, 1e-9),
        "{sol:?}"
    );
    let p = &s.params;
    if s.with_actuator_limits {
        let [a, b, _, _] = sol.u;
        assert!(b <= p.beta_max() + 1e-9);
        assert!(a + p.actuator_limits().speed_row_slope() * b <= 1e-9);
    }
}

#[test]
fn cold_solve_paper_goals() {
    for goal in [[0.10, 0.30], [0.15, 0.35]] {
        // Pure apex objective: the goal is reached exactly.
        let s = settings_pure_apex();
        let mut solver = InverseSolver::new(s.clone()).unwrap();
        let sol = solver.solve_cold(goal);
        eprintln!("wT=1e-5 goal {goal:?}: {sol:?}");
        check_feasible(&s, &sol);
        let err = (sol.apex[0] - goal[0]).hypot(sol.apex[1] - goal[1]);
        assert!(err < 1e-6, "apex error {err}");

        // Paper weights: the wT term shifts the apex slightly.
        let s = InverseSettings::default();
        let mut solver = InverseSolver::new(s.clone()).unwrap();
        let sol = solver.solve_cold(goal);
        let err = (sol.apex[0] - goal[0]).hypot(sol.apex[1] - goal[1]);
        eprintln!("paper goal {goal:?}: apex err {err:e} {sol:?}");
        check_feasible(&s, &sol);
        assert!(err < 2e-3, "apex error {err}");
        assert_eq!(sol.status, SolveStatus::Solved);
    }
}

#[test]
fn warm_solve_converges_from_nearby() {
    let s = InverseSettings::default();
    let mut solver = InverseSolver::new(s.clone()).unwrap();
    let cold = solver.solve_cold([0.10, 0.30]);
    check_feasible(&s, &cold);
    // Nearby virtual goal, warm from the cold command.
    let goal = [0.105, 0.305];
    let warm = solver.solve_warm(goal, cold.u);
    eprintln!("warm: {warm:?}");
    check_feasible(&s, &warm);
    assert_eq!(warm.status, SolveStatus::Solved);
    // The Δu term keeps u close to u_prev, and the apex moves towards the new goal.
    let d_old = (cold.apex[0] - goal[0]).hypot(cold.apex[1] - goal[1]);
    let d_new = (warm.apex[0] - goal[0]).hypot(warm.apex[1] - goal[1]);
    assert!(d_new < d_old, "{d_new} vs {d_old}");
    // A perturbed start converges to the same point.
    let mut u = warm.u;
    u[0] *= 1.01;
    u[2] -= 0.01;
    let mut solver2 = InverseSolver::new(s.clone()).unwrap();
    let prob = InverseProblem::new(&s, goal, Some(cold.u));
    let sol = crate::nlp::solve(&prob, &prob.to_scaled(&u), &s.sqp).unwrap();
    assert_eq!(sol.status, SolveStatus::Solved);
    for i in 0..4 {
        assert!(
            (sol.x[i] * u_scale(&s.params)[i] - warm.u[i]).abs() < 1e-6 * warm.u[i].abs().max(1.0)
        );
    }
    // Switching to the second goal warm from the first converges too.
    let sw = solver2.solve_warm([0.15, 0.35], cold.u);
    check_feasible(&s, &sw);
}

#[test]
fn other_hessian_modes_agree() {
    let goal = [0.15, 0.35];
    let base = InverseSolver::new(InverseSettings::default())
        .unwrap()
        .solve_cold(goal);
    for mode in [
        HessianMode::Exact,
        HessianMode::Bfgs,
        HessianMode::GaussNewton,
    ] {
        let mut s = InverseSettings::default();
        s.sqp.hessian = mode;
        s.sqp.max_iter = 200;
        let sol = InverseSolver::new(s.clone()).unwrap().solve_cold(goal);
        eprintln!("{mode:?}: {sol:?}");
        check_feasible(&s, &sol);
        assert!(
            (sol.objective - base.objective).abs() < 1e-6 * base.objective,
            "{} vs {}",
            sol.objective,
            base.objective
        );
    }
}

#[test]
fn ablation_without_limits() {
    let s = InverseSettings {
        with_actuator_limits: false,
        ..InverseSettings::default()
    };
    let mut solver = InverseSolver::new(s.clone()).unwrap();
    for goal in [[0.10, 0.30], [0.15, 0.35]] {
        let sol = solver.solve_cold(goal);
        eprintln!("no limits {goal:?}: {sol:?}");
        check_feasible(&s, &sol);
    }
}

#[test]
fn objective_value_is_eq19_unscaled() {
    let s = InverseSettings::default();
    let u_prev = [-2400.0, 184.0, -0.1, 0.095];
    let u = [-2300.0, 190.0, -0.15, 0.09];
    let goal = [0.1, 0.3];
    let prob = InverseProblem::new(&s, goal, Some(u_prev));
    let j = prob.objective(&prob.to_scaled(&u));
    let a = apex(&s.params, &u);
    let sc = u_scale(&s.params);
    let mut expect =
        (goal[0] - a[0]).powi(2) + (goal[1] - a[1]).powi(2) + 0.01 * (u[1] / u[0]).powi(2);
    for i in 0..4 {
        expect += 0.1 * ((u[i] - u_prev[i]) / sc[i]).powi(2);
    }
    assert!((j - expect).abs() < 1e-15, "{j} vs {expect}");
}

#[test]
fn bad_inputs_give_status_not_panic() {
    let mut solver = InverseSolver::new(InverseSettings::default()).unwrap();
    let sol = solver.solve_cold([f64::NAN, 0.3]);
    assert_eq!(sol.status, SolveStatus::NumericalError);
    assert!(sol.u.iter().all(|v| v.is_finite()));
    // Non-finite u_prev falls back to the cold solve.
    let sol = solver.solve_warm([0.1, 0.3], [f64::NAN, 1.0, 0.0, 0.0]);
    assert!(sol.is_ok(), "{sol:?}");
    // α = 0 makes β/α infinite: falls back to the cold solve.
    let sol = solver.solve_warm([0.1, 0.3], [0.0, 100.0, -0.1, 0.05]);
    assert!(sol.is_ok(), "{sol:?}");
    let bad = InverseSettings {
        first_root_tol: -1.0,
        ..InverseSettings::default()
    };
    assert!(InverseSolver::new(bad).is_err());
}

#[test]
fn reachability_of_goal_region() {
    // REACHABLE_GOAL_REGION = [0.10, 0.35] × [0.30, 0.42] m (today's G lies inside), 6 × 4
    // grid, limits on.
    let s = settings_pure_apex();
    let mut solver = InverseSolver::new(s.clone()).unwrap();
    let paper = InverseSettings::default();
    let mut paper_solver = InverseSolver::new(paper.clone()).unwrap();
    let (mut worst, mut worst_paper) = (0.0f64, 0.0f64);
    for i in 0..6 {
        for j in 0..4 {
            let goal = [0.10 + 0.05 * i as f64, 0.30 + 0.04 * j as f64];
            let sol = solver.solve_cold(goal);
            check_feasible(&s, &sol);
            let err = (sol.apex[0] - goal[0]).hypot(sol.apex[1] - goal[1]);
            assert!(err < 1e-6, "goal {goal:?} unreachable: {sol:?}");
            worst = worst.max(err);
            let sp = paper_solver.solve_cold(goal);
            check_feasible(&paper, &sp);
            worst_paper = worst_paper.max((sp.apex[0] - goal[0]).hypot(sp.apex[1] - goal[1]));
        }
    }
    eprintln!(
        "G reachable: worst apex error {worst:e} (wT = 1e-5, Gauss-Newton), {worst_paper:e} (paper weights)"
    );
}

#[test]
fn benchmark_instances_are_deterministic_and_solved() {
    let a = benchmark_instances(10, 3);
    let b = benchmark_instances(10, 3);
    assert_eq!(a.len(), 10);
    for (x, y) in a.iter().zip(&b) {
        // Everything but the wall time is reproducible.
        assert_eq!(x.goal, y.goal);
        assert_eq!(x.u_prev, y.u_prev);
        assert_eq!(x.u, y.u);
        assert_eq!(x.objective, y.objective);
        assert!(x.status.is_success(), "{x:?}");
        assert!(x.h_t.abs() < 1e-9 && x.h_m_max <= 1e-9, "{x:?}");
        assert!(x.solve_time_us.is_finite() && x.solve_time_us > 0.0);
        assert_eq!(
            x.row_scale.len(),
            actuator_row_count(x.with_actuator_limits)
        );
        // The objective is eq. 19 at u (recomputed from the inputs).
        let s = InverseSettings {
            with_actuator_limits: x.with_actuator_limits,
            ..InverseSettings::default()
        };
        let prob = InverseProblem::new(&s, x.goal, Some(x.u_prev));
        let j = prob.objective(&prob.to_scaled(&x.u));
        assert!(
            (j - x.objective).abs() <= 1e-15 + 1e-12 * j,
            "{j} vs {}",
            x.objective
        );
    }
    assert!(a.iter().any(|x| !x.with_actuator_limits));
    assert_ne!(benchmark_instances(2, 4)[0].goal, a[0].goal);
}
