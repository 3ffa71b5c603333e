//! `throwlab reproduce`: the paper's experiment (Section IV) in simulation.

use std::fs;

use throwlab::agents::learners::build_learner_with;
use throwlab::agents::model::ModelParams;
use throwlab::env::{ThrowEnv, ThrowTrace, render_svg};
use throwlab::eval::figures;
use throwlab::eval::leaderboard::MAX_SEEDS;
use throwlab::eval::metrics::{EPSILON, episode_metrics, summarize};
use throwlab::eval::observer::{CsvLog, JsonLinesLog};
use throwlab::eval::record::EpisodeLog;
use throwlab::eval::runner::Runner;
use throwlab::eval::runner::replay;
use throwlab::eval::scenario::Scenario;

use crate::ReproduceArgs;
use crate::error::CliError;
use crate::output::say;

pub fn run(args: ReproduceArgs) -> Result<(), CliError> {
    let (kind, preset) = (args.scenario, args.preset);
    let params = ModelParams::default();
    let (settings, label) = match (&args.learner_config, args.reference_settings) {
        (Some(path), _) => (
            Some(crate::read_settings(path)?),
            format!("given ({})", path.display()),
        ),
        (None, false) => match throwlab::eval::tuned::tuned_settings(&args.learner, kind.name()) {
            Some(t) => (Some(t.file.settings), format!("tuned ({})", t.path)),
            None => (None, "reference".to_owned()),
        },
        (None, true) => (None, "reference".to_owned()),
    };
    build_learner_with(&args.learner, params, settings.as_ref())?;
    let scenario = Scenario::new(kind, preset);
    let seeds: Vec<u64> = match args.seeds {
        Some(n) => {
            CliError::check_count("--seeds", n, MAX_SEEDS)?;
            (0..n).collect()
        }
        None => vec![args.seed],
    };
    crate::output::output_folder(&args.out)?;
    let runner = Runner::new(params).with_progress(seeds.len() > 1);
    let name = args.learner.clone();
    let logs = runner.run_seeds(
        &scenario,
        || build_learner_with(&name, params, settings.as_ref()).expect("checked above"),
        &seeds,
    )?;
    let shown = &logs[0];
    let per_seed: Vec<_> = logs
        .iter()
        .map(|l| episode_metrics(&scenario, l, EPSILON))
        .collect();
    let summary = summarize(&per_seed);
    // The files first, then the table: a closed standard output (`| head`) loses nothing.
    let write = |file: &str, text: &[u8]| {
        let p = args.out.join(file);
        fs::write(&p, text).map_err(CliError::io("write", p))
    };
    // Every throw of every seed through the runner's CSV and JSON-lines observers.
    let mut csv = CsvLog::new(Vec::new());
    let mut jsonl = JsonLinesLog::new(Vec::new());
    for l in &logs {
        replay(l, &mut [&mut csv, &mut jsonl])?;
    }
    write("throws.csv", &csv.into_inner())?;
    write(
        "throws.json",
        serde_json::to_string_pretty(&logs)?.as_bytes(),
    )?;
    write(
        "summary.json",
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    write("throws.jsonl", &jsonl.into_inner())?;
    for (file, svg) in figures::paper_figures(shown, &scenario, &params)? {
        write(&file, svg.as_bytes())?;
    }
    write(
        "throw_last.svg",
        draw_last_throw(&scenario, shown)?.as_bytes(),
    )?;
    print_table(shown);
    say!();
    say!("settings: {label}");
    say!(
        "summary: {} on {} / {} over {} seed(s), epsilon = {} mm",
        args.learner,
        kind,
        preset,
        seeds.len(),
        EPSILON * 1e3
    );
    say!(
        "{:<10} {:>9} {:>7} {:>8} {:>9} {:>10} {:>9} {:>10} {:>7} {:>10}",
        "segment",
        "to-eps",
        "p90",
        "success",
        "held",
        "final mm",
        "p90 mm",
        "violation",
        "failed",
        "update us"
    );
    for s in &summary {
        say!(
            "{:<10} {:>9.1} {:>7.1} {:>8.2} {:>9.2} {:>10.2} {:>9.2} {:>10} {:>7} {:>10.0}",
            s.segment,
            s.throws_to_epsilon_median,
            s.throws_to_epsilon_p90,
            s.success_rate,
            s.held_fraction_median,
            s.final_error_mm_median,
            s.final_error_mm_p90,
            s.violations,
            s.failed_throws,
            s.update_micros_median
        );
    }
    say!("\nwrote figures and data to {}", args.out.display());
    Ok(())
}

/// Replays the shown episode's commands (the env is deterministic for its seed) and draws
/// its last throw: arm, object path, camera frames, apexes and goal.
fn draw_last_throw(scenario: &Scenario, log: &EpisodeLog) -> Result<String, CliError> {
    let mut env = ThrowEnv::new(scenario.env_for_seed(log.seed))?;
    env.reset(Some(log.seed));
    let mut trace = ThrowTrace::default();
    for (i, r) in log.throws.iter().enumerate() {
        if i + 1 == log.throws.len() {
            env.step_traced(r.command, &mut trace)?;
        } else {
            env.step(r.command)?;
        }
    }
    Ok(render_svg(&trace, 800, 700)?)
}

fn print_table(log: &EpisodeLog) {
    say!(
        "{} on {} / {}, seed {}",
        log.learner,
        log.scenario,
        log.preset,
        log.seed
    );
    say!(
        "{:>5} {:>15} {:>17} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>4} {:>4}",
        "throw",
        "goal mm",
        "apex mm",
        "|e| mm",
        "alpha",
        "beta",
        "theta_s",
        "t_t",
        "|du|",
        "sat",
        "viol"
    );
    for r in &log.throws {
        let apex = r
            .measured_apex
            .map(|a| format!("({:.1}, {:.1})", a[0] * 1e3, a[1] * 1e3))
            .unwrap_or_else(|| r.status.to_string());
        let e = r
            .error_norm
            .map(|e| format!("{:.2}", e * 1e3))
            .unwrap_or_else(|| "-".into());
        say!(
            "{:>5} {:>15} {:>17} {:>8} {:>8.0} {:>7.1} {:>7.3} {:>7.4} {:>7.4} {:>4} {:>4}",
            r.throw,
            format!("({:.0}, {:.0})", r.goal[0] * 1e3, r.goal[1] * 1e3),
            apex,
            e,
            r.command.alpha,
            r.command.beta,
            r.command.theta_s,
            r.u[3],
            r.delta_u,
            r.saturated_ticks,
            if r.violation { "yes" } else { "no" }
        );
    }
}
