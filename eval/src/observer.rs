//! Observers of a run (SPEC §10): hooks at the start of an episode, after every throw and
//! at its end, in argmin's observer shape. Each hook returns a `Result`; an error aborts
//! the episode with [`crate::runner::RunError::Observer`]. Two observers write logs: CSV
//! ([`CsvLog`]) and JSON lines ([`JsonLinesLog`]); [`replay`](crate::runner::replay) feeds finished episodes to
//! observers, in order, as the runner would have.

use std::io::Write;

use crate::record::{EpisodeLog, ThrowRecord};

/// What an observer learns when an episode starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeStart<'a> {
    /// Learner name.
    pub learner: &'a str,
    /// Scenario name.
    pub scenario: &'a str,
    /// Noise preset name.
    pub preset: &'a str,
    /// Seed of the episode.
    pub seed: u64,
    /// Throws the episode will have.
    pub throws: usize,
    /// Training throws the learner spent before the episode.
    pub training_throws: u64,
}

impl<'a> EpisodeStart<'a> {
    /// The start of the episode whose header is `log`, with `throws` throws to come.
    pub fn of(log: &'a EpisodeLog, throws: usize) -> Self {
        EpisodeStart {
            learner: &log.learner,
            scenario: &log.scenario,
            preset: &log.preset,
            seed: log.seed,
            throws,
            training_throws: log.training_throws,
        }
    }
}

/// Why an observer failed; the runner aborts the episode with it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ObserverError {
    /// Writing the log failed.
    #[error("cannot write the log: {0}; check that the output is writable and has space")]
    Io(#[from] std::io::Error),
    /// A record did not serialise.
    #[error("cannot serialise the record: {0}")]
    Json(#[from] serde_json::Error),
    /// A throw came before any episode started.
    #[error(
        "a throw came before the start of an episode; call on_start first (the runner and `replay` do)"
    )]
    NotStarted,
    /// The observer's own reason to stop the run (early stopping, a failed check).
    #[error("the observer stopped the run: {0}")]
    Stopped(Box<dyn std::error::Error + Send + Sync>),
}

/// Watches the episodes of a run (logging, plotting, early stopping...). Hooks are
/// called in order: `on_start` once, `on_throw` after every throw, `on_end` once.
pub trait Observer {
    /// Called before the first throw of an episode. Default: nothing.
    fn on_start(&mut self, info: &EpisodeStart<'_>) -> Result<(), ObserverError> {
        let _ = info;
        Ok(())
    }

    /// Called after every throw, with its record.
    fn on_throw(&mut self, record: &ThrowRecord) -> Result<(), ObserverError>;

    /// Called after the last throw, with the whole episode. Default: nothing.
    fn on_end(&mut self, log: &EpisodeLog) -> Result<(), ObserverError> {
        let _ = log;
        Ok(())
    }
}

/// The CSV header of [`csv_row`]: the seed, then the fields of a [`ThrowRecord`]
/// (`update_us` is its timing column).
pub const CSV_HEADER: &str = "seed,throw,segment,goal_x,goal_y,alpha,beta,theta_s,t_t,delta_u,status,apex_x,apex_y,error_norm,reward,saturated_ticks,violation,update_us";

/// One CSV row (without newline) of a record of the episode with `seed`.
pub fn csv_row(seed: u64, r: &ThrowRecord) -> String {
    let opt = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
    format!(
        "{seed},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.1}",
        r.throw,
        r.segment,
        r.goal[0],
        r.goal[1],
        r.command.alpha,
        r.command.beta,
        r.command.theta_s,
        r.u[3],
        r.delta_u,
        r.status,
        opt(r.measured_apex.map(|a| a[0])),
        opt(r.measured_apex.map(|a| a[1])),
        opt(r.error_norm),
        r.reward,
        r.saturated_ticks,
        r.violation,
        r.update_micros
    )
}

/// Writes every throw of every episode it sees as a CSV row, after one [`CSV_HEADER`].
pub struct CsvLog<W: Write> {
    out: W,
    header: bool,
    seed: Option<u64>,
}

impl<W: Write> CsvLog<W> {
    /// A CSV log into `out`.
    pub fn new(out: W) -> Self {
        CsvLog {
            out,
            header: false,
            seed: None,
        }
    }

    /// The writer, with everything written so far.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> Observer for CsvLog<W> {
    fn on_start(&mut self, info: &EpisodeStart<'_>) -> Result<(), ObserverError> {
        self.seed = Some(info.seed);
        Ok(())
    }

    fn on_throw(&mut self, record: &ThrowRecord) -> Result<(), ObserverError> {
        let seed = self.seed.ok_or(ObserverError::NotStarted)?;
        if !self.header {
            writeln!(self.out, "{CSV_HEADER}")?;
            self.header = true;
        }
        writeln!(self.out, "{}", csv_row(seed, record))?;
        Ok(())
    }

    fn on_end(&mut self, _log: &EpisodeLog) -> Result<(), ObserverError> {
        self.out.flush()?;
        Ok(())
    }
}

/// Writes every throw as one JSON object per line.
pub struct JsonLinesLog<W: Write> {
    out: W,
}

impl<W: Write> JsonLinesLog<W> {
    /// A JSON-lines log into `out`.
    pub fn new(out: W) -> Self {
        JsonLinesLog { out }
    }

    /// The writer, with everything written so far.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> Observer for JsonLinesLog<W> {
    fn on_throw(&mut self, record: &ThrowRecord) -> Result<(), ObserverError> {
        serde_json::to_writer(&mut self.out, record)?;
        writeln!(self.out)?;
        Ok(())
    }

    fn on_end(&mut self, _log: &EpisodeLog) -> Result<(), ObserverError> {
        self.out.flush()?;
        Ok(())
    }
}
