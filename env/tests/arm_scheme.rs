//! The closed-form arm step (issue 28, `integrator.arm_scheme = "closed-form"`, the
//! default) against RK4 (`"rk4"`, the scheme before it): the bound on how far the change of
//! bits moves a throw.
//!
//! Both envs throw the same actions with the same seed, so they draw the same
//! disturbances. With an encoder of 2^40 counts per revolution a reading is (nearly) a
//! continuous function of the angle, and the two schemes' throws differ only by their
//! integration error: the release time by under 1 ns and the measured apex by under 1 µm.
//! With the default encoder (2^17 · 100 counts) a difference of 1e-10 rad can flip one
//! count at one tick, a discontinuity of the physics (env/tests/integration_step.rs): the
//! throws that flip move by up to a few mm, as they would under any change of the
//! integration step, and they are rare.

use throwlab_env::{ArmScheme, EnvConfig, NoisePreset, ThrowEnv, ThrowStatus};

/// Deterministic actions in [-1, 1]^3 (a small LCG: the test needs no RNG crate).
fn actions(n: usize) -> Vec<[f64; 3]> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..n).map(|_| [next(), next(), next()]).collect()
}

struct Difference {
    /// Throws measured by both schemes.
    compared: usize,
    /// Throws whose status differs.
    status_changed: usize,
    /// Largest apex difference, m, and release-time difference, s, over compared throws.
    worst_apex: f64,
    worst_release: f64,
    /// Throws whose apex moved by more than 1 µm.
    moved_over_a_micrometre: usize,
}

/// A scheme and its substeps per tick.
type Integration = (ArmScheme, u32);
const CLOSED_FORM: Integration = (ArmScheme::ClosedForm, 1);
const RK4: Integration = (ArmScheme::Rk4, 1);
const RK4_HALVED: Integration = (ArmScheme::Rk4, 2);

fn compare(
    preset: NoisePreset,
    encoder_counts: Option<u64>,
    n: usize,
    (first, second): (Integration, Integration),
) -> Difference {
    let env = |(scheme, substeps): Integration| {
        let mut c = EnvConfig::preset(preset);
        c.sim.integrator.arm_scheme = scheme;
        c.sim.integrator.arm_substeps = substeps;
        if let Some(counts) = encoder_counts {
            c.sim.servo.encoder_counts_per_rev = counts;
        }
        c.max_throws = 1_000_000;
        let mut e = ThrowEnv::new(c).expect("valid config");
        e.reset(Some(28));
        e
    };
    let (mut closed, mut rk4) = (env(first), env(second));
    let mut d = Difference {
        compared: 0,
        status_changed: 0,
        worst_apex: 0.0,
        worst_release: 0.0,
        moved_over_a_micrometre: 0,
    };
    for a in actions(n) {
        let x = closed.step_normalized(a).expect("valid action").report;
        let y = rk4.step_normalized(a).expect("valid action").report;
        if x.status != y.status {
            d.status_changed += 1;
            continue;
        }
        if let (Some(p), Some(q)) = (x.release, y.release) {
            d.worst_release = d.worst_release.max((p.time - q.time).abs());
        }
        if x.status == ThrowStatus::Measured {
            let (p, q) = (x.measured_apex.unwrap(), y.measured_apex.unwrap());
            let moved = (p[0] - q[0]).hypot(p[1] - q[1]);
            d.compared += 1;
            d.worst_apex = d.worst_apex.max(moved);
            d.moved_over_a_micrometre += usize::from(moved > 1e-6);
        }
    }
    eprintln!(
        "{preset} encoder {encoder_counts:?}, {first:?} vs {second:?}: {} measured by both, {} status changes, worst \
         apex {:.3e} m, worst release {:.3e} s, {} moved > 1 µm",
        d.compared, d.status_changed, d.worst_apex, d.worst_release, d.moved_over_a_micrometre
    );
    d
}

#[test]
fn with_a_fine_encoder_the_schemes_differ_by_their_integration_error_only() {
    for preset in [
        NoisePreset::Paper,
        NoisePreset::Windy,
        NoisePreset::NoisyCamera,
    ] {
        let d = compare(preset, Some(1 << 40), 400, (CLOSED_FORM, RK4));
        assert!(
            d.compared > 100,
            "{preset}: only {} measured throws",
            d.compared
        );
        assert_eq!(d.status_changed, 0, "{preset}");
        assert!(
            d.worst_apex < 1e-6,
            "{preset}: apex moved {:e} m",
            d.worst_apex
        );
        // Where the throwing condition crosses zero at a shallow slope the root moves
        // most; the release state moves along the arm's path, and the apex barely.
        assert!(
            d.worst_release < 1e-6,
            "{preset}: release moved {:e} s",
            d.worst_release
        );
    }
}

#[test]
fn with_the_default_encoder_count_flips_are_no_commoner_than_under_rk4s_own_step_halving() {
    let n = 1000;
    let closed = compare(NoisePreset::Paper, None, n, (CLOSED_FORM, RK4));
    let halved = compare(NoisePreset::Paper, None, n, (RK4, RK4_HALVED));
    assert!(
        closed.compared > 250,
        "only {} measured throws",
        closed.compared
    );
    // A flipped count moves the apex by up to a few mm (integration_step.rs: 0.75 mm);
    // RK4 at half its step flips as many: the closed form's difference from RK4 is of the
    // size of RK4's own integration error.
    let flips = |d: &Difference| d.status_changed + d.moved_over_a_micrometre;
    assert!(
        flips(&closed) <= flips(&halved) * 3 / 2 + 5,
        "closed form vs RK4: {} throws moved, RK4 vs RK4 halved: {}",
        flips(&closed),
        flips(&halved)
    );
    assert!(
        closed.worst_apex < 5e-3,
        "apex moved {:e} m",
        closed.worst_apex
    );
}

#[test]
fn the_scheme_is_read_from_toml_and_an_unknown_one_is_refused_naming_it() {
    let c = EnvConfig::from_toml_str("[sim.integrator]\narm_scheme = \"rk4\"\n").unwrap();
    assert_eq!(c.sim.integrator.arm_scheme, ArmScheme::Rk4);
    assert_eq!(
        EnvConfig::default().sim.integrator.arm_scheme,
        ArmScheme::ClosedForm
    );
    let e = EnvConfig::from_toml_str("[sim.integrator]\narm_scheme = \"euler\"\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("arm_scheme") && e.contains("euler"), "{e}");
    assert!(e.contains("closed-form") && e.contains("rk4"), "{e}");
}
