//! What limits the held fraction of the paper's learner: `virtual-goal` on the paper
//! scenario over 32 seeds with the `paper` preset's friction and placement spreads scaled
//! by c (1 = the defaults, 2 = the former values), and with the paper's Wu = 0.1 against a
//! weaker 0.01 on the scaled Δũ. `cargo run --release -p throwlab-eval --example
//! held_fraction_study [-- --seeds N]` (default 32).
use throwlab_agents::learners::virtual_goal::{VirtualGoalConfig, VirtualGoalLearner};
use throwlab_agents::model::ModelParams;
use throwlab_env::NoisePreset;
use throwlab_eval::metrics::{EPSILON, episode_metrics, summarize};
use throwlab_eval::runner::Runner;
use throwlab_eval::scenario::{Scenario, ScenarioKind};

fn main() {
    let params = ModelParams::default();
    let runner = Runner::new(params);
    // `--seeds N`: seeds 0..N (default 32; CI runs it with a few).
    let n: u64 = std::env::args()
        .skip_while(|a| a != "--seeds")
        .nth(1)
        .map_or(32, |s| s.parse().expect("--seeds needs a count"));
    let seeds: Vec<u64> = (0..n).collect();
    let preset = NoisePreset::Paper;
    for c in [1.0, 2.0] {
        let mut s = Scenario::new(ScenarioKind::Paper, preset);
        s.env.sim.friction.mu_std *= c;
        s.env.sim.object.placement_std *= c;
        for wu in [0.1, 0.01] {
            let logs = runner
                .run_seeds(
                    &s,
                    || {
                        let mut c = VirtualGoalConfig::paper(params);
                        c.inverse.weights.wu = [wu; 4];
                        Box::new(VirtualGoalLearner::new(c).unwrap())
                    },
                    &seeds,
                )
                .unwrap();
            let per: Vec<_> = logs
                .iter()
                .map(|l| episode_metrics(&s, l, EPSILON))
                .collect();
            let sm = summarize(&per);
            println!(
                "c {c} wu {wu}: g1 to-eps {:.1} held {:.2} final {:.2} | g2 to-eps {:.1} held {:.2} final {:.2} viol {}",
                sm[0].throws_to_epsilon_median,
                sm[0].held_fraction_median,
                sm[0].final_error_mm_median,
                sm[1].throws_to_epsilon_median,
                sm[1].held_fraction_median,
                sm[1].final_error_mm_median,
                sm[1].violations
            );
        }
    }
}
