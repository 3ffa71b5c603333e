//! Regression guard for speed work on the SQP: the 100 benchmark instances of eq. 19
//! ([`benchmark_instances`]`(100, 7)`, the set `benches/peers/slsqp_compare.py` uses)
//! must keep their status and never get a worse objective than the one recorded in
//! `testdata/warm_optima.json`, written by main's code at 59242c5 (before the warm path
//! reused its KKT pattern).
//!
//! Each record holds the inputs of one warm solve exactly as `benchmark_instances` poses
//! it (goal, u_prev, the cold solve's multipliers, the limits flag), so the check does
//! not depend on the cold solve reproducing `u_prev` bit for bit; the cold solve of the
//! base goal is checked too. Tolerance: `new ≤ old + 1e-9·|old| + 1e-15` (relative 1e-9,
//! with an absolute floor far below eq. 19's O(1e-5) values).
//!
//! Regenerate (only from a commit whose optima are the reference) with
//! `THROWLAB_WRITE_OPTIMA=1 cargo test -p throwlab-agents --lib optimum_regression`.

use super::*;
use crate::model::actuator_row_count;
use rand::{RngCore, SeedableRng};
use rand_xoshiro::SplitMix64;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Record {
    base_goal: [f64; 2],
    cold_objective: f64,
    cold_status: SolveStatus,
    goal: [f64; 2],
    u_prev: [f64; 4],
    with_actuator_limits: bool,
    warm: Option<Multipliers>,
    objective: f64,
    status: SolveStatus,
    iterations: u32,
}

const DATA: &str = include_str!("testdata/warm_optima.json");
const REL_TOL: f64 = 1e-9;
const ABS_TOL: f64 = 1e-15;

fn uniform(rng: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

/// The instances of `benchmark_instances(count, seed)` with their warm inputs (the same
/// draws and solves, without the timing repetitions).
fn records(count: usize, seed: u64) -> Vec<Record> {
    let mut rng = SplitMix64::seed_from_u64(seed ^ 0x5EED_0019);
    let with = InverseSettings::default();
    let without = InverseSettings {
        with_actuator_limits: false,
        ..InverseSettings::default()
    };
    let mut cold_solver = InverseSolver::new(with.clone()).expect("default settings");
    (0..count)
        .map(|k| {
            let base = [uniform(&mut rng, 0.10, 0.35), uniform(&mut rng, 0.30, 0.42)];
            let goal = [
                base[0] + uniform(&mut rng, -0.008, 0.008),
                base[1] + uniform(&mut rng, -0.008, 0.008),
            ];
            let settings = if k % 5 == 4 { &without } else { &with };
            let cold = cold_solver.solve_cold(base);
            let warm = cold_solver
                .last_multipliers
                .clone()
                .filter(|m| m.ineq.len() == actuator_row_count(settings.with_actuator_limits));
            let mut solver = InverseSolver::new(settings.clone()).expect("default settings");
            solver.last_multipliers = warm.clone();
            let sol = solver.solve_warm(goal, cold.u);
            Record {
                base_goal: base,
                cold_objective: cold.objective,
                cold_status: cold.status,
                goal,
                u_prev: cold.u,
                with_actuator_limits: settings.with_actuator_limits,
                warm,
                objective: sol.objective,
                status: sol.status,
                iterations: sol.iterations,
            }
        })
        .collect()
}

fn no_worse(new: f64, old: f64) -> bool {
    new <= old + REL_TOL * old.abs() + ABS_TOL
}

#[test]
fn optimum_regression_benchmark_instances_no_worse() {
    if std::env::var_os("THROWLAB_WRITE_OPTIMA").is_some() {
        let recs = records(100, 7);
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/src/inverse/testdata/warm_optima.json"
        );
        let text = serde_json::to_string_pretty(&recs).expect("serialise");
        std::fs::write(path, text + "\n").expect("write warm_optima.json");
        return;
    }
    let old: Vec<Record> = serde_json::from_str(DATA).expect("warm_optima.json parses");
    assert_eq!(old.len(), 100);
    let mut worst_rel = 0.0f64;
    for (k, r) in old.iter().enumerate() {
        let settings = InverseSettings {
            with_actuator_limits: r.with_actuator_limits,
            ..InverseSettings::default()
        };
        let mut solver = InverseSolver::new(settings).expect("default settings");
        solver.last_multipliers = r.warm.clone();
        let sol = solver.solve_warm(r.goal, r.u_prev);
        assert_eq!(sol.status, r.status, "instance {k}: {sol:?}");
        assert!(
            no_worse(sol.objective, r.objective),
            "instance {k}: objective {} worse than the recorded {}",
            sol.objective,
            r.objective
        );
        let mut cold_solver = InverseSolver::new(InverseSettings::default()).expect("settings");
        let cold = cold_solver.solve_cold(r.base_goal);
        assert_eq!(cold.status, r.cold_status, "instance {k} (cold): {cold:?}");
        assert!(
            no_worse(cold.objective, r.cold_objective),
            "instance {k} (cold): objective {} worse than the recorded {}",
            cold.objective,
            r.cold_objective
        );
        for (new, old) in [
            (sol.objective, r.objective),
            (cold.objective, r.cold_objective),
        ] {
            worst_rel = worst_rel.max((new - old).abs() / old.abs().max(1e-300));
        }
    }
    eprintln!("optimum regression: largest relative objective change {worst_rel:e}");
}
