//! The CLI fuzz in-process: the random command lines of `tests/fuzz_cli.rs` (which spawns
//! the binary, 40 cases by default) parsed with clap's `try_parse_from` and run through
//! [`crate::run`], `main`'s own dispatch, thousands of times a second. No case may panic;
//! a refused command line is a clap usage error or a typed [`CliError`] whose message (as
//! `main` prints it) has one readable `error:` line; a throw is accepted exactly when its preset,
//! command (SPEC §3) and goal are valid, and a long command (reproduce, leaderboard,
//! nlp-instances, always given a refused count) is refused before any work.
//! `THROWLAB_PARSE_FUZZ_CASES` sets the number of cases (default 10 000).

#[path = "../tests/common/cli_args.rs"]
mod cli_args;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use clap::Parser;
use clap::error::ErrorKind;
use throwlab::env::goals::MAX_GOAL_COORDINATE;

use super::{Cli, Command, ThrowArgs};
use crate::error::CliError;
use cli_args::{Rng, random_args};
use throwlab::env::ArmCommand;

fn cases() -> u64 {
    std::env::var("THROWLAB_PARSE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000)
}

/// Whether `throw` must accept `args`, judged apart from the command's own code path.
fn valid_throw(args: &ThrowArgs) -> bool {
    let goal_ok = args.goal.as_ref().is_none_or(|g| {
        g.iter()
            .all(|c| c.is_finite() && c.abs() <= MAX_GOAL_COORDINATE)
    });
    let command = ArmCommand::new(args.alpha, args.beta, args.theta_s);
    // The preset is typed: clap's value parser refused an unknown name already.
    args.config.is_none() && args.svg.is_none() && command.validate().is_ok() && goal_ok
}

/// What `main` prints for `error` (`error: ` and the clipped message), checked as
/// `tests/fuzz_cli.rs` checks a process's stderr: one `error:` line, of at most 400
/// characters and no run of more than 30 digits. (A message may go on over more lines: a
/// TOML error's snippet, or a name that holds a newline, which is echoed as it is.)
fn check_message(args: &[String], error: &CliError) {
    let printed = format!("error: {}", throwlab::env::clip_message(&error.to_string()));
    let errors: Vec<&str> = printed
        .lines()
        .filter(|l| l.starts_with("error:"))
        .collect();
    let first = printed.lines().next().unwrap_or_default();
    let digits = first
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(
        errors.len() == 1 && first.len() <= 400 && digits <= 30 && printed.len() <= 4000,
        "{args:?}: unreadable error ({} chars): {printed}",
        printed.len()
    );
}

#[test]
fn random_command_lines_parsed_and_run_in_process_are_refused_typed_or_valid() {
    crate::output::close_stdout();
    let mut rng = Rng(0x51_7CC1_B727_220A);
    let n = cases();
    let (mut usage, mut refused, mut thrown) = (0u64, 0u64, 0u64);
    let t0 = Instant::now();
    for i in 0..n {
        let args = random_args(&mut rng);
        let argv = std::iter::once("throwlab".to_owned()).chain(args.iter().cloned());
        let cli = match Cli::try_parse_from(argv) {
            Err(e) => {
                assert!(
                    !matches!(
                        e.kind(),
                        ErrorKind::DisplayHelp
                            | ErrorKind::DisplayVersion
                            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
                    ),
                    "case {i} {args:?}: {:?}",
                    e.kind()
                );
                assert!(
                    e.to_string().starts_with("error:"),
                    "case {i} {args:?}: {e}"
                );
                usage += 1;
                continue;
            }
            Ok(cli) => cli,
        };
        let expect_ok = match &cli.command {
            Command::Throw(t) => Some(valid_throw(t)),
            // Always given a refused count (`cli_args::random_args`).
            Command::Reproduce(_) | Command::Leaderboard(_) | Command::NlpInstances(_) => {
                Some(false)
            }
            Command::Floor(_) | Command::Tune(_) => None,
        };
        let started = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| crate::run(cli.command)))
            .unwrap_or_else(|_| panic!("case {i} {args:?}: panicked"));
        assert!(
            started.elapsed() < Duration::from_secs(5),
            "case {i} {args:?}: took {:?} (work before the checks?)",
            started.elapsed()
        );
        match (&result, expect_ok) {
            (Ok(()), Some(false)) => panic!("case {i} {args:?}: accepted, but it is not valid"),
            (Err(e), Some(true)) => panic!("case {i} {args:?}: refused a valid throw: {e}"),
            (Err(e), _) => {
                check_message(&args, e);
                refused += 1;
            }
            (Ok(()), _) => thrown += 1,
        }
    }
    eprintln!(
        "parse fuzz: {n} command lines in {:.1} s: {usage} usage errors, {refused} typed \
         refusals, {thrown} throws, 0 panics",
        t0.elapsed().as_secs_f64()
    );
    assert!(usage > 0 && refused > 0 && thrown > 0);
}
