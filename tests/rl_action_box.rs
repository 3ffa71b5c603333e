//! The default action box `rl` (`throwlab_env::ActionBox::RL`, issue 13) against the model:
//! it covers the commands the model inverse [paper, eq. 19] gives for a grid over the goal
//! region [0.10, 0.35] × [0.30, 0.42] m (`REACHABLE_GOAL_REGION`, SPEC §7's G; issue #10
//! shrank G inside it) and over that region grown by the 2 cm margin, it is
//! that bounding box rounded outwards (so the constant is the model's, not a guess), and
//! it lies inside the torque row of h_M [paper, eq. 12]. The env crate cannot depend on
//! the agents crate, so the derivation is checked here, where both are at hand.

use throwlab::agents::inverse::{InverseSettings, InverseSolver};
use throwlab::env::{ActionBox, ArmCommand, EnvConfig, REACHABLE_GOAL_REGION, SimConfig};

/// The margin of the box over G, m (documented on `ActionBox::RL`).
const MARGIN: f64 = 0.02;
/// The rounding steps of α, β, θs (documented on `ActionBox::RL`).
const STEPS: [f64; 3] = [100.0, 10.0, 0.05];

/// The model-inverse commands (α, β, θs) of an n × n grid over G grown by `grow` m: the
/// `model-inverse` learner's cold solve (paper weights, actuator limits on).
fn inverse_commands(grow: f64, n: usize) -> Vec<[f64; 3]> {
    let mut solver = InverseSolver::new(InverseSettings::default()).unwrap();
    let g = REACHABLE_GOAL_REGION;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let x = g.x[0] - grow + (g.x[1] - g.x[0] + 2.0 * grow) * i as f64 / (n - 1) as f64;
            let y = g.y[0] - grow + (g.y[1] - g.y[0] + 2.0 * grow) * j as f64 / (n - 1) as f64;
            let s = solver.solve_cold([x, y]);
            assert!(s.is_ok(), "goal ({x}, {y}): {s:?}");
            // G is reachable inside h_M (the apex within 1e-3 m: the paper's wT trades up
            // to 0.7 mm); the grown region's corner near the arm is not (the inverse then
            // gives its closest command inside h_M, 7 mm short at (0.08, 0.28)).
            let miss = (s.apex[0] - x).hypot(s.apex[1] - y);
            let tol = if grow == 0.0 { 1e-3 } else { 1e-2 };
            assert!(miss < tol, "goal ({x}, {y}) not reached: {s:?}");
            assert!(s.h_m_max <= 1e-9, "goal ({x}, {y}) outside h_M: {s:?}");
            out.push([s.u[0], s.u[1], s.u[2]]);
        }
    }
    out
}

fn bounding_box(u: &[[f64; 3]]) -> [[f64; 2]; 3] {
    let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
    for c in u {
        for k in 0..3 {
            b[k][0] = b[k][0].min(c[k]);
            b[k][1] = b[k][1].max(c[k]);
        }
    }
    b
}

#[test]
fn rl_box_covers_the_model_inverse_commands_over_g_and_its_margin() {
    let rl = ActionBox::RL;
    let ranges = [rl.alpha, rl.beta, rl.theta_s];
    for (grow, what) in [(0.0, "G"), (MARGIN, "G + margin")] {
        let commands = inverse_commands(grow, 9);
        for c in &commands {
            assert!(
                rl.contains(&ArmCommand::new(c[0], c[1], c[2])),
                "{what}: {c:?} outside {rl:?}"
            );
            // and its normalised action lies in [-1, 1]^3
            let a = rl.to_normalized(&ArmCommand::new(c[0], c[1], c[2]));
            assert!(a.iter().all(|v| (-1.0..=1.0).contains(v)), "{a:?}");
        }
        let b = bounding_box(&commands);
        eprintln!(
            "{what}: inverse commands span alpha {:?}, beta {:?}, theta_s {:?}",
            b[0], b[1], b[2]
        );
        if grow == MARGIN {
            // The box is the bounding box rounded outwards: no side further than one
            // rounding step from it (the β and θs tops sit on h_M and the domain margin).
            for k in 0..3 {
                assert!(
                    ranges[k][0] > b[k][0] - STEPS[k] && ranges[k][1] < b[k][1] + STEPS[k],
                    "component {k}: box {:?} is not the rounded bounding box {:?}",
                    ranges[k],
                    b[k]
                );
            }
        } else {
            // Over G itself the box has a margin wherever the inverse commands do not lie
            // on a boundary of h_M or of the domain.
            assert!(b[0][0] - rl.alpha[0] >= 100.0 && rl.alpha[1] - b[0][1] >= 1000.0);
            assert!(b[1][0] - rl.beta[0] >= 50.0);
            assert!(b[2][0] - rl.theta_s[0] >= 0.1);
        }
    }
}

#[test]
fn rl_box_lies_inside_the_torque_row_and_the_speed_row_cuts_a_corner() {
    let limits = SimConfig::default().actuator_limits();
    let rl = ActionBox::RL;
    // eq. 12 on the whole box: β ≤ τmax/I, and the inverse commands reach it.
    assert!(rl.beta[1] <= limits.beta_max());
    assert_eq!(rl.beta[1], limits.beta_max());
    // eq. 14: the share of the (α, β) rectangle outside α + k β ≤ 0, on a fine grid.
    let n = 400;
    let mut outside = 0;
    for i in 0..=n {
        for j in 0..=n {
            let alpha = rl.alpha[0] + (rl.alpha[1] - rl.alpha[0]) * i as f64 / n as f64;
            let beta = rl.beta[0] + (rl.beta[1] - rl.beta[0]) * j as f64 / n as f64;
            if !limits.admits(&ArmCommand::new(alpha, beta, -0.5)) {
                outside += 1;
            }
        }
    }
    let share = outside as f64 / ((n + 1) * (n + 1)) as f64;
    eprintln!("share of the rl box outside the speed row: {share:.3}");
    assert!((0.15..0.23).contains(&share), "{share}");
    // the wide box: far more of it is beyond the actuator
    let w = ActionBox::WIDE;
    let mut outside_wide = 0;
    for i in 0..=n {
        for j in 0..=n {
            let alpha = w.alpha[0] + (w.alpha[1] - w.alpha[0]) * i as f64 / n as f64;
            let beta = w.beta[0] + (w.beta[1] - w.beta[0]) * j as f64 / n as f64;
            if !limits.admits(&ArmCommand::new(alpha, beta, -0.5)) {
                outside_wide += 1;
            }
        }
    }
    let share_wide = outside_wide as f64 / ((n + 1) * (n + 1)) as f64;
    eprintln!("share of the wide box outside h_M: {share_wide:.3}");
    assert!(share_wide > 2.0 * share, "{share_wide} vs {share}");
}

#[test]
fn the_default_env_throws_the_inverse_commands_as_normalised_actions() {
    // Every inverse command over G, given as its normalised action in the default box,
    // is thrown as that command (to rounding) and measured.
    let mut env = throwlab::env::ThrowEnv::new(EnvConfig::default()).unwrap();
    env.reset(Some(3));
    let rl = env.config().action_box;
    for c in inverse_commands(0.0, 3) {
        let cmd = ArmCommand::new(c[0], c[1], c[2]);
        let s = env.step_normalized(rl.to_normalized(&cmd)).unwrap();
        let u = s.report.command;
        assert!((u.alpha - c[0]).abs() < 1e-9 && (u.beta - c[1]).abs() < 1e-9);
        assert!((u.theta_s - c[2]).abs() < 1e-12);
        if !env.is_active() {
            env.reset(None);
        }
    }
}
