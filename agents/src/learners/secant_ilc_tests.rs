//! The unit tests of `secant_ilc` (kept apart so the module reads as its code).

use super::*;
use crate::learners::common::throw_at_biased_model;

#[test]
fn probes_then_converges_on_a_biased_robot_without_a_model() {
    let p = ModelParams::default();
    let mut l = secant_ilc(p);
    l.reset(0);
    let goal = [0.15, 0.35];
    let bias = |a: [f64; 2]| [a[0] - 0.03, a[1] - 0.02];
    let errors: Vec<f64> = (0..12)
        .map(|i| throw_at_biased_model(&mut l, &p, i, goal, bias))
        .collect();
    assert!(l.jacobian().is_some());
    // Base + 3 probes, then Newton steps on the secant Jacobian.
    assert!(errors[0] > 0.02, "{errors:?}");
    assert!(errors[11] < 1e-3, "{errors:?}");
    // The Jacobian carries to a new goal: no probe there, close within a few throws.
    let goal2 = [0.20, 0.32];
    let e2: Vec<f64> = (12..17)
        .map(|i| throw_at_biased_model(&mut l, &p, i, goal2, bias))
        .collect();
    assert!(e2[2] < 0.005, "{e2:?}");
}

#[test]
fn a_new_goal_starts_at_its_start_command_moved_by_half_the_last_correction() {
    let p = ModelParams::default();
    let mut l = secant_ilc(p);
    l.reset(0);
    let (g1, g2) = ([0.15, 0.35], [0.20, 0.32]);
    let bias = |a: [f64; 2]| [a[0] - 0.03, a[1] - 0.02];
    for i in 0..10 {
        throw_at_biased_model(&mut l, &p, i, g1, bias);
    }
    let f = *l.prior.feasible();
    let (z1, z2) = (l.prior.z_for(g1), l.prior.z_for(g2));
    let best = l.slots.get_mut(g1).and_then(|s| s.best).unwrap().z;
    let ctx = ThrowContext {
        throw_index: 10,
        goal: g2,
        observation: [0.0; throwlab_env::env::OBS_DIM],
    };
    let c = l.propose(&ctx);
    let want = f.project(&std::array::from_fn(|i| z2[i] + 0.5 * (best[i] - z1[i])));
    let got = f.to_z(&c);
    assert!(
        (0..3).all(|i| (got[i] - want[i]).abs() < 1e-12),
        "{got:?} vs {want:?}"
    );
    assert_ne!(want, z2);
}

#[test]
fn out_of_range_settings_are_named() {
    let bad = SecantIlcSettings {
        probe_size: 0.0,
        ..SecantIlcSettings::default()
    };
    let e = SecantIlc::new(ModelParams::default(), bad).err().unwrap();
    assert!(e.to_string().contains("probe_size"), "{e}");
}
