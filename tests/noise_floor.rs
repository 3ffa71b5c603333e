//! Issue #10's target: a perfect learner can hold ε everywhere in G. `newton-ilc` converged
//! at each point of a 6 × 3 grid over G, its command thrown 300 times on the `paper`
//! preset: every point keeps at least 95 % of the throws within ε of their own mean
//! (measured on seeds 0–9: worst 0.990–1.000; before the motor-side encoder and the
//! smaller G, 11 of 18 points and a worst of 0.62). docs/site/noise-floor.md.

use throwlab::eval::floor::{FloorConfig, noise_floor};

#[test]
fn every_point_of_g_holds_epsilon_on_95_percent_of_identical_throws() {
    for seed in [0, 1] {
        let map = noise_floor(&FloorConfig {
            seed,
            ..FloorConfig::default()
        })
        .expect("the default floor map runs");
        assert_eq!(map.points.len(), 18);
        for p in &map.points {
            assert!(
                p.share_within >= 0.95,
                "seed {seed}: ({:.0}, {:.0}) mm holds {:.3}, sd {:.2} / {:.2} mm",
                p.goal[0] * 1e3,
                p.goal[1] * 1e3,
                p.share_within,
                p.sd_x_mm,
                p.sd_y_mm
            );
            // The learner converged: the throws' mean is near the goal.
            assert!(p.offset_mm < 5.0, "{p:?}");
        }
    }
}
