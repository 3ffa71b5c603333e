//! The actuator-limit ablation (paper Fig. 13–14) on second goals inside and beyond G (the
//! last two lie in SPEC §7's larger region, outside the G of issue #10): how often does
//! `virtual-goal-nolimits` leave the actuator region, and what does it cost?
//! `cargo run --release -p throwlab-eval --example ablation [-- --seeds N]` (default 16).
use throwlab_agents::learners::{build_learner, builtin};
use throwlab_agents::model::ModelParams;
use throwlab_env::{GoalSchedule, NoisePreset};
use throwlab_eval::metrics::{EPSILON, episode_metrics, summarize};
use throwlab_eval::runner::Runner;
use throwlab_eval::scenario::{Scenario, ScenarioKind};

fn main() {
    let params = ModelParams::default();
    let runner = Runner::new(params);
    // `--seeds N`: seeds 0..N (default 16; CI runs it with a few).
    let n: u64 = std::env::args()
        .skip_while(|a| a != "--seeds")
        .nth(1)
        .map_or(16, |s| s.parse().expect("--seeds needs a count"));
    let seeds: Vec<u64> = (0..n).collect();
    println!(
        "| second goal | learner | violations | sat. ticks/throw | to-eps (median) | held | final mm |"
    );
    println!("|---|---|---|---|---|---|---|");
    for second in [[0.15, 0.35], [0.25, 0.40], [0.35, 0.42]] {
        let mut s = Scenario::new(ScenarioKind::Paper, NoisePreset::Paper);
        s.env.goals = GoalSchedule::Switch {
            first: [0.10, 0.30],
            second,
            switch_at: 18,
        };
        for name in [
            builtin::VIRTUAL_GOAL.name,
            builtin::VIRTUAL_GOAL_NOLIMITS.name,
        ] {
            let logs = runner
                .run_seeds(&s, || build_learner(name, params).unwrap(), &seeds)
                .unwrap();
            let per: Vec<_> = logs
                .iter()
                .map(|l| episode_metrics(&s, l, EPSILON))
                .collect();
            let g2 = &summarize(&per)[1];
            println!(
                "| ({:.2}, {:.2}) | {name} | {} | {:.1} | {:.1} | {:.2} | {:.2} |",
                second[0],
                second[1],
                g2.violations,
                g2.saturated_ticks_per_throw,
                g2.throws_to_epsilon_median,
                g2.held_fraction_median,
                g2.final_error_mm_median
            );
        }
    }
}
