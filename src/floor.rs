//! `throwlab floor`: the noise-floor map of issue #10.
//!
//! The engine is [`throwlab::eval::floor`]; this file parses the arguments, prints the
//! table and writes `floor.svg`, `floor.csv` and `floor.json`.

use std::path::PathBuf;

use throwlab::env::{GoalRegion, STANDARD_GOAL_REGION};
use throwlab::eval::figures;
use throwlab::eval::floor::{FloorConfig, FloorMap, NoiseSource, noise_floor};

use crate::error::CliError;
use crate::load_config;
use crate::output::say;
use throwlab::env::NoisePreset;

/// Arguments of `throwlab floor`.
#[derive(clap::Args)]
pub struct FloorArgs {
    /// Noise preset.
    #[arg(long, default_value = "paper", value_parser = crate::values::preset())]
    pub preset: NoisePreset,
    /// An environment config file (TOML, as `throwlab throw --config`): its `preset` and
    /// `[sim]` tables give the simulator that is mapped, e.g. the preset with a finer
    /// encoder (its `preset` key, if any, wins over --preset).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Grid points over the goal region, NxM (N along x, M along y), e.g. 6x3.
    #[arg(long, default_value = "6x3")]
    pub grid: String,
    /// The goal region the grid spans, m: `x0,x1,y0,y1`; default the standard region G
    /// = 0.10,0.25,0.30,0.36.
    #[arg(long, allow_hyphen_values = true)]
    pub region: Option<String>,
    /// Repeats of the converged command per goal.
    #[arg(long, default_value_t = 300)]
    pub throws: u32,
    /// Learner converged on each goal.
    #[arg(long, default_value = throwlab::agents::learners::builtin::NEWTON_ILC.name)]
    pub learner: String,
    /// Throws the learner learns from before its command is repeated.
    #[arg(long, default_value_t = 20)]
    pub learning_throws: u32,
    /// Noise sources kept: all, friction, placement, camera.
    #[arg(long, default_value = "all")]
    pub source: String,
    /// Seed (grid point i runs on a seed derived from it and i).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output folder (floor.svg, floor.csv, floor.json).
    #[arg(long, default_value = "out/floor")]
    pub out: PathBuf,
}

/// Parses `NxM` (e.g. `6x3`) into (N, M).
fn parse_grid(text: &str) -> Result<[usize; 2], CliError> {
    let bad = || CliError::Grid {
        given: text.to_owned(),
    };
    let (n, m) = text.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    Ok([
        n.trim().parse().map_err(|_| bad())?,
        m.trim().parse().map_err(|_| bad())?,
    ])
}

/// Parses `x0,x1,y0,y1` (m) into a goal region (validated by [`FloorConfig::validate`]).
fn parse_region(text: &str) -> Result<GoalRegion, CliError> {
    let bad = || CliError::Region {
        given: text.to_owned(),
    };
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x0, x1, y0, y1] => Ok(GoalRegion {
            x: [x0, x1],
            y: [y0, y1],
        }),
        _ => Err(bad()),
    }
}

pub fn run(args: FloorArgs) -> Result<(), CliError> {
    let env = load_config(args.preset, args.config.as_ref())?;
    let config = FloorConfig {
        preset: env.preset,
        sim: args.config.is_some().then_some(env.sim),
        region: match &args.region {
            Some(text) => parse_region(text)?,
            None => STANDARD_GOAL_REGION,
        },
        grid: parse_grid(&args.grid)?,
        learner: args.learner.clone(),
        learning_throws: args.learning_throws,
        throws: args.throws,
        seed: args.seed,
        source: args.source.parse::<NoiseSource>()?,
    };
    config.validate()?;
    crate::output::output_folder(&args.out)?;
    let map = noise_floor(&config)?;
    let write = |name: &str, bytes: &[u8]| {
        let path = args.out.join(name);
        std::fs::write(&path, bytes).map_err(CliError::io("write", path))
    };
    write("floor.svg", figures::floor_map(&map)?.as_bytes())?;
    write("floor.csv", map.to_csv().as_bytes())?;
    write("floor.json", serde_json::to_string_pretty(&map)?.as_bytes())?;
    // The files first, then the table: a closed standard output (`| head`) loses nothing.
    print_table(&map);
    say!(
        "\nwrote floor.svg, floor.csv, floor.json to {}",
        args.out.display()
    );
    Ok(())
}

fn print_table(map: &FloorMap) {
    let c = &map.config;
    say!(
        "noise floor: preset {}{}, source {}, learner {} ({} learning throws), {} throws per goal, seed {}",
        c.preset,
        if c.sim.is_some() {
            " (simulator from --config)"
        } else {
            ""
        },
        c.source,
        c.learner,
        c.learning_throws,
        c.throws,
        c.seed
    );
    say!(
        "region x [{:.3}, {:.3}] m, y [{:.3}, {:.3}] m",
        c.region.x[0],
        c.region.x[1],
        c.region.y[0],
        c.region.y[1]
    );
    say!(
        "{:>12} {:>9} {:>8} {:>8} {:>9} {:>10} {:>9}",
        "goal mm",
        "share",
        "sd x mm",
        "sd y mm",
        "offset mm",
        "release sd",
        "measured"
    );
    for p in &map.points {
        say!(
            "{:>12} {:>9.3} {:>8.2} {:>8.2} {:>9.2} {:>7.4} ms {:>9}",
            format!("({:.0}, {:.0})", p.goal[0] * 1e3, p.goal[1] * 1e3),
            p.share_within,
            p.sd_x_mm,
            p.sd_y_mm,
            p.offset_mm,
            p.release_sd_ms,
            p.measured
        );
    }
    say!(
        "worst share within {} mm of the mean: {:.3}; {} of {} points reach 0.95",
        map.epsilon * 1e3,
        map.worst_share(),
        map.share_at_least(0.95),
        map.points.len()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_parses_and_rejects_junk() {
        assert_eq!(parse_grid("6x3").unwrap(), [6, 3]);
        assert_eq!(parse_grid(" 2X1 ").unwrap(), [2, 1]);
        for bad in ["6", "6x", "x3", "6*3", "-1x3", "axb"] {
            assert!(
                matches!(parse_grid(bad), Err(CliError::Grid { .. })),
                "{bad}"
            );
        }
    }
}
