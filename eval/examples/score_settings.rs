//! Scores learner settings on tuning seeds with the tuner's own evaluation
//! ([`throwlab_eval::tune::evaluate_trial`]): one JSON object of settings per line on
//! stdin, one line of scores per setting on stdout. This is how the equal-effort grid of
//! docs/leaderboard-peers/README.md was run for `cmaes`:
//!
//! ```text
//! echo '{"sigma0": 0.08, "population": 7, "box_width": 0.2}' \
//!     | cargo run --release -p throwlab-eval --example score_settings -- cmaes budget 1000 1031
//! ```
//!
//! Arguments: LEARNER SCENARIO FIRST_SEED LAST_SEED (both included; the tuning seeds must
//! not meet the evaluation seeds 0..31).
use std::io::BufRead;
use std::process::ExitCode;

use throwlab_eval::scenario::{Scenario, ScenarioKind};
use throwlab_eval::tune::{TuneConfig, evaluate_trial};

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [learner, scenario, first, last] = args.as_slice() else {
        return Err("usage: score_settings LEARNER SCENARIO FIRST_SEED LAST_SEED".into());
    };
    let scenario: ScenarioKind = scenario.parse().map_err(|e| format!("SCENARIO: {e}"))?;
    let seed = |name: &str, v: &str| v.parse::<u64>().map_err(|e| format!("{name} {v:?}: {e}"));
    let (first, last) = (seed("FIRST_SEED", first)?, seed("LAST_SEED", last)?);
    if first > last || last - first >= 100_000 || first < 32 {
        return Err(format!(
            "seeds {first}..{last}: give FIRST_SEED ≤ LAST_SEED, at most 100000 seeds, none of 0..31"
        ));
    }
    let config = TuneConfig::new(learner, scenario);
    let throws = Scenario::new(scenario, config.preset).throws();
    let seeds: Vec<u64> = (first..=last).collect();
    for (k, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line.map_err(|e| format!("stdin: {e}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let fields: serde_json::Value =
            serde_json::from_str(&line).map_err(|e| format!("line {}: {e}", k + 1))?;
        let settings = config
            .registry
            .settings(learner, fields)
            .map_err(|e| format!("line {}: {e}", k + 1))?;
        let score = evaluate_trial(&config, &settings, &seeds).map_err(|e| e.to_string())?;
        println!(
            "{}\tscore {:.4}\tthrows to ε IQM {:.2}\tfinal error IQM {:.3} mm\t{} throws",
            line.trim(),
            score.score,
            score.throws_to_epsilon_iqm,
            score.final_error_mm_iqm,
            seeds.len() * throws,
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("score_settings: {e}");
            ExitCode::from(2)
        }
    }
}
