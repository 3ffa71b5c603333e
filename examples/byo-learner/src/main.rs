//! Tunes the user's `nelder-mead` learner and ranks it beside built-in learners (see the
//! crate docs). Usage: `byo-learner [OUT_DIR]` (default `target/byo-learner`).

use std::path::PathBuf;

use byo_learner::{NELDER_MEAD, demo};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("target/byo-learner"), PathBuf::from);
    let d = demo(&out, 8, 2)?;
    let name = NELDER_MEAD.name;
    let (best, reference) = (&d.tuning.best, &d.tuning.reference);
    println!(
        "tuned {name} on budget, seeds 1000..1003, {} trials: trial {} scored {:.3} \
         (reference {:.3}); {} tuning throws; wrote {}",
        d.tuning.trials.len(),
        best.trial,
        best.score,
        reference.score,
        d.tuning.tuning_throws,
        d.tuned_file
    );
    println!("{}", serde_json::to_string(&best.settings)?);
    println!("\nleaderboard ({} seeds): overall", d.board.seeds);
    for r in &d.board.overall {
        println!(
            "  {:>2}. {:<12} {:<12} throws to ε {:>6.1}, final error {:>6.2} mm",
            r.rank,
            r.learner,
            r.learner_class.name(),
            r.throws_to_epsilon,
            r.final_error_mm
        );
    }
    println!("per scenario:");
    for c in d.board.cells.iter() {
        println!(
            "  {:<8} {:>2}. {:<12} ({})",
            c.scenario, c.rank, c.learner, c.settings
        );
    }
    let row = d
        .board
        .overall
        .iter()
        .find(|r| r.learner == name)
        .ok_or("nelder-mead is missing from the leaderboard")?;
    println!(
        "\n{name} ranks {} of {} overall; wrote {}",
        row.rank,
        d.board.overall.len(),
        out.join("leaderboard").display()
    );
    Ok(())
}
