//! The runner (SPEC §10): owns the throw loop, the observers and the progress bar, so
//! that every learner is run, measured and logged the same way.
//!
//! Measurement: only the learner's `propose` and `learn` are timed
//! ([`ThrowRecord::update_micros`]); the record is completed (u, Δũ, segment) and the
//! observers are called outside the timed windows.

use std::fmt;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use throwlab_agents::inverse::u_scale;
use throwlab_agents::learner::{Learner, ThrowContext, ThrowOutcome};
use throwlab_agents::model::ModelParams;
use throwlab_env::{EnvError, ThrowEnv};

use crate::observer::{EpisodeStart, Observer, ObserverError};
use crate::record::{EpisodeLog, ThrowRecord};
use crate::scenario::Scenario;

/// The observer hook an error came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hook {
    /// [`Observer::on_start`].
    Start,
    /// [`Observer::on_throw`] of the throw with this 1-based number.
    Throw(u32),
    /// [`Observer::on_end`].
    End,
}

impl fmt::Display for Hook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Hook::Start => f.write_str("the start of the episode"),
            Hook::Throw(n) => write!(f, "throw {n}"),
            Hook::End => f.write_str("the end of the episode"),
        }
    }
}

/// Error of an episode.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The environment refused the scenario's configuration or a command.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// An observer failed; the episode was aborted there.
    #[error("observer failed at {hook}, episode aborted: {source}")]
    Observer {
        /// Where it failed.
        hook: Hook,
        /// Why.
        #[source]
        source: ObserverError,
    },
    /// The learner reported a failure ([`Learner::failure`]); the episode was aborted
    /// there.
    #[error(transparent)]
    Learner(#[from] LearnerFailure),
}

/// A learner's failure ([`Learner::failure`]), where the runner met it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("learner `{learner}` failed at {at} (seed {seed}): {message}")]
pub struct LearnerFailure {
    /// The learner's name.
    pub learner: String,
    /// The episode seed.
    pub seed: u64,
    /// Where: [`Hook::Start`] (its `reset`) or [`Hook::Throw`] with the 1-based throw
    /// whose `propose` or `learn` failed.
    pub at: Hook,
    /// What the learner said.
    pub message: String,
}

/// Err with the learner's failure, if it reports one.
fn check_learner(learner: &mut dyn Learner, seed: u64, at: Hook) -> Result<(), LearnerFailure> {
    match learner.failure() {
        None => Ok(()),
        Some(message) => Err(LearnerFailure {
            learner: learner.name().to_owned(),
            seed,
            at,
            message,
        }),
    }
}

/// Calls `hook` on every observer in order; the first error stops and is returned.
pub(crate) fn notify(
    observers: &mut [&mut dyn Observer],
    hook: Hook,
    mut call: impl FnMut(&mut dyn Observer) -> Result<(), ObserverError>,
) -> Result<(), RunError> {
    for o in observers.iter_mut() {
        call(&mut **o).map_err(|source| RunError::Observer { hook, source })?;
    }
    Ok(())
}

/// Feeds a finished episode to `observers` hook by hook, as the runner would have during
/// the run (here, beside `notify`, so that the observers never reach back into the
/// runner); the first error stops it and is returned with the hook it came from.
pub fn replay(log: &EpisodeLog, observers: &mut [&mut dyn Observer]) -> Result<(), RunError> {
    let start = EpisodeStart::of(log, log.throws.len());
    notify(observers, Hook::Start, |o| o.on_start(&start))?;
    for record in &log.throws {
        notify(observers, Hook::Throw(record.throw), |o| o.on_throw(record))?;
    }
    notify(observers, Hook::End, |o| o.on_end(log))
}

/// Microseconds since `t0`.
fn micros_since(t0: Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e6
}

/// Runs learners on scenarios.
pub struct Runner {
    params: ModelParams,
    progress: bool,
}

impl Runner {
    /// A runner; `params` is the nominal model used to complete u for model-free learners.
    pub fn new(params: ModelParams) -> Self {
        Runner {
            params,
            progress: false,
        }
    }

    /// Show an indicatif progress bar in multi-episode runs.
    pub fn with_progress(mut self, on: bool) -> Self {
        self.progress = on;
        self
    }

    /// One episode of `learner` on `scenario` with `seed`, the observers called at its
    /// start, after every throw and at its end. An observer's error aborts the episode,
    /// and so does a learner's failure ([`Learner::failure`], [`RunError::Learner`]): the
    /// observers have seen the throws before it, none after.
    pub fn run_episode(
        &self,
        scenario: &Scenario,
        learner: &mut dyn Learner,
        seed: u64,
        observers: &mut [&mut dyn Observer],
    ) -> Result<EpisodeLog, RunError> {
        self.episode(scenario, learner, seed, |event| match event {
            Event::Start(info) => notify(observers, Hook::Start, |o| o.on_start(info)),
            Event::Throw(r) => notify(observers, Hook::Throw(r.throw), |o| o.on_throw(r)),
            Event::End(log) => notify(observers, Hook::End, |o| o.on_end(log)),
        })
    }

    /// The throw loop; `event` sees the start, every record and the end.
    fn episode<E: From<EnvError> + From<LearnerFailure>>(
        &self,
        scenario: &Scenario,
        learner: &mut dyn Learner,
        seed: u64,
        mut event: impl FnMut(Event<'_>) -> Result<(), E>,
    ) -> Result<EpisodeLog, E> {
        let config = scenario.env_for_seed(seed);
        let arm_scheme = config.sim.integrator.arm_scheme;
        let mut env = ThrowEnv::new(config).map_err(EnvError::from)?;
        let mut observation = env.reset(Some(seed));
        learner.reset(seed);
        check_learner(learner, seed, Hook::Start)?;
        let scale = u_scale(&self.params);
        let mut log = EpisodeLog {
            learner: learner.name().to_owned(),
            scenario: scenario.kind.name().to_owned(),
            preset: scenario.preset.name().to_owned(),
            seed,
            learner_class: None,
            arm_scheme,
            training_throws: learner.training_throws(),
            throws: Vec::with_capacity(scenario.throws()),
        };
        event(Event::Start(&EpisodeStart::of(&log, scenario.throws())))?;
        let mut previous_u: Option<[f64; 4]> = None;
        let mut learn_micros = 0.0;
        for i in 0..scenario.throws() as u32 {
            let context = ThrowContext {
                throw_index: i,
                goal: env.goal(),
                observation,
            };
            let t0 = Instant::now();
            let command = learner.propose(&context);
            let propose_micros = micros_since(t0);
            check_learner(learner, seed, Hook::Throw(i + 1))?;
            debug_assert!(
                command.validate().is_ok(),
                "{} proposed {command:?}",
                learner.name()
            );
            let step = env.step(command)?;
            let r = &step.report;
            let outcome = ThrowOutcome {
                throw_index: i,
                goal: context.goal,
                command,
                measured_apex: r.measured_apex,
                error: r.error,
            };
            let t1 = Instant::now();
            learner.learn(&outcome);
            let next_learn_micros = micros_since(t1);
            // Bookkeeping, outside the timed windows.
            let u = learner.trajectory_parameter().unwrap_or_else(|| {
                let t = self
                    .params
                    .first_release_time(command.alpha, command.beta, command.theta_s)
                    .unwrap_or(0.0);
                [command.alpha, command.beta, command.theta_s, t]
            });
            check_learner(learner, seed, Hook::Throw(i + 1))?;
            let delta_u = previous_u.map_or(0.0, |p| {
                (0..4)
                    .map(|k| ((u[k] - p[k]) / scale[k]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            });
            previous_u = Some(u);
            let record = ThrowRecord {
                throw: i + 1,
                segment: scenario.segment_of(i as usize).to_owned(),
                goal: context.goal,
                command,
                u,
                delta_u,
                status: r.status,
                measured_apex: r.measured_apex,
                error_norm: r.error_norm(),
                reward: step.reward,
                saturated_ticks: r.saturated_ticks,
                violation: r.outside_actuator_region,
                update_micros: propose_micros + learn_micros,
            };
            learn_micros = next_learn_micros;
            event(Event::Throw(&record))?;
            log.throws.push(record);
            observation = step.observation;
        }
        event(Event::End(&log))?;
        Ok(log)
    }

    /// Episodes for every seed in `seeds`, in parallel (rayon), each with a fresh learner
    /// from `make_learner` and no observers; results in seed order, identical for any
    /// thread count.
    ///
    /// # Panics
    ///
    /// If a learner reports a failure ([`Learner::failure`]; no Rust learner of the
    /// registry does): run learners that can fail with [`Runner::run_episode`], which
    /// returns it as [`RunError::Learner`].
    pub fn run_seeds<F>(
        &self,
        scenario: &Scenario,
        make_learner: F,
        seeds: &[u64],
    ) -> Result<Vec<EpisodeLog>, EnvError>
    where
        F: Fn() -> Box<dyn Learner> + Sync,
    {
        let bar = if self.progress && seeds.len() > 1 {
            let b = ProgressBar::new(seeds.len() as u64);
            b.set_style(
                ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} episodes ({eta})")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b.set_message(format!("{}", scenario.kind));
            Some(b)
        } else {
            None
        };
        let result = seeds
            .par_iter()
            .map(|&seed| {
                let mut learner = make_learner();
                let log = self
                    .episode(scenario, learner.as_mut(), seed, |_: Event<'_>| Ok(()))
                    .map_err(|e| match e {
                        RunError::Env(e) => e,
                        other => panic!("{other}; run learners that can fail with run_episode"),
                    });
                if let Some(b) = &bar {
                    b.inc(1);
                }
                log
            })
            .collect();
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        result
    }
}

/// What the throw loop reports to the observers.
enum Event<'a> {
    Start(&'a EpisodeStart<'a>),
    Throw(&'a ThrowRecord),
    End(&'a EpisodeLog),
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use throwlab_env::{ArmCommand, NoisePreset};

    use super::*;
    use crate::scenario::ScenarioKind;

    /// A learner that always throws the same command and does nothing else.
    struct Fixed;

    impl Learner for Fixed {
        fn name(&self) -> &str {
            "fixed"
        }
        fn reset(&mut self, _seed: u64) {}
        fn propose(&mut self, _context: &ThrowContext) -> ArmCommand {
            ArmCommand::new(-2400.0, 184.0, -0.1)
        }
        fn learn(&mut self, _outcome: &ThrowOutcome) {}
    }

    /// Counts its hooks; fails `on_throw` at throw `fail_at`; sleeps `sleep` per throw.
    #[derive(Default)]
    struct Counting {
        calls: Vec<&'static str>,
        throws: u32,
        fail_at: Option<u32>,
        sleep: Duration,
    }

    impl Observer for Counting {
        fn on_start(&mut self, info: &EpisodeStart<'_>) -> Result<(), ObserverError> {
            assert!(["fixed", "failing"].contains(&info.learner));
            assert_eq!((info.seed, info.throws), (3, 32));
            self.calls.push("start");
            Ok(())
        }
        fn on_throw(&mut self, record: &ThrowRecord) -> Result<(), ObserverError> {
            std::thread::sleep(self.sleep);
            self.throws += 1;
            assert_eq!(record.throw, self.throws);
            if self.fail_at == Some(record.throw) {
                return Err(ObserverError::Stopped("enough".into()));
            }
            self.calls.push("throw");
            Ok(())
        }
        fn on_end(&mut self, log: &EpisodeLog) -> Result<(), ObserverError> {
            assert_eq!(log.throws.len() as u32, self.throws);
            self.calls.push("end");
            Ok(())
        }
    }

    fn paper() -> Scenario {
        Scenario::new(ScenarioKind::Paper, NoisePreset::Paper)
    }

    #[test]
    fn hooks_are_called_in_order() {
        let mut o = Counting::default();
        let log = Runner::new(ModelParams::default())
            .run_episode(&paper(), &mut Fixed, 3, &mut [&mut o])
            .expect("run");
        assert_eq!(log.throws.len(), 32);
        assert_eq!(o.throws, 32);
        assert_eq!(o.calls.len(), 34);
        assert_eq!(
            (o.calls[0], o.calls[1], o.calls[33]),
            ("start", "throw", "end")
        );
        assert!(o.calls[1..33].iter().all(|c| *c == "throw"));
        // Replaying the log calls the same hooks.
        let mut again = Counting::default();
        replay(&log, &mut [&mut again]).expect("replay");
        assert_eq!(again.calls, o.calls);
    }

    #[test]
    fn an_observer_error_aborts_the_episode() {
        let mut o = Counting {
            fail_at: Some(5),
            ..Counting::default()
        };
        let mut after = Counting::default();
        let e = Runner::new(ModelParams::default())
            .run_episode(&paper(), &mut Fixed, 3, &mut [&mut o, &mut after])
            .unwrap_err();
        assert!(
            matches!(
                e,
                RunError::Observer {
                    hook: Hook::Throw(5),
                    source: ObserverError::Stopped(_)
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("throw 5"), "{e}");
        assert_eq!(o.throws, 5);
        assert_eq!(
            after.throws, 4,
            "later observers do not see the failed throw"
        );
        assert!(!o.calls.contains(&"end"));
    }

    /// Throws like [`Fixed`] and fails in `propose` (`Some(n)`: of 1-based throw n; `Some(0)`:
    /// in `reset`) or after `learn` of throw `learn_fails_at`.
    #[derive(Default)]
    struct Failing {
        propose_fails_at: Option<u32>,
        learn_fails_at: Option<u32>,
        failure: Option<String>,
    }

    impl Learner for Failing {
        fn name(&self) -> &str {
            "failing"
        }
        fn reset(&mut self, _seed: u64) {
            if self.propose_fails_at == Some(0) {
                self.failure = Some("reset raised".into());
            }
        }
        fn propose(&mut self, context: &ThrowContext) -> ArmCommand {
            if self.propose_fails_at == Some(context.throw_index + 1) {
                self.failure = Some("propose raised".into());
            }
            ArmCommand::new(-2400.0, 184.0, -0.1)
        }
        fn learn(&mut self, outcome: &ThrowOutcome) {
            if self.learn_fails_at == Some(outcome.throw_index + 1) {
                self.failure = Some("learn raised".into());
            }
        }
        fn failure(&mut self) -> Option<String> {
            self.failure.take()
        }
    }

    #[test]
    fn a_learner_failure_aborts_the_episode_at_its_throw() {
        let runner = Runner::new(ModelParams::default());
        let cases = [
            (Some(0), None, Hook::Start, 0, "reset raised"),
            (Some(5), None, Hook::Throw(5), 4, "propose raised"),
            (None, Some(7), Hook::Throw(7), 6, "learn raised"),
        ];
        for (propose_fails_at, learn_fails_at, at, seen, message) in cases {
            let mut learner = Failing {
                propose_fails_at,
                learn_fails_at,
                failure: None,
            };
            let mut o = Counting::default();
            let e = runner
                .run_episode(&paper(), &mut learner, 3, &mut [&mut o])
                .unwrap_err();
            let RunError::Learner(f) = &e else {
                panic!("{e:?}")
            };
            assert_eq!(
                f,
                &LearnerFailure {
                    learner: "failing".into(),
                    seed: 3,
                    at,
                    message: message.into()
                }
            );
            assert_eq!(o.throws, seen, "the observers saw the throws before it");
            assert_eq!(o.calls.contains(&"start"), at != Hook::Start);
            assert!(!o.calls.contains(&"end"));
        }
        let e = runner
            .run_episode(
                &paper(),
                &mut Failing {
                    propose_fails_at: Some(5),
                    ..Failing::default()
                },
                3,
                &mut [],
            )
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "learner `failing` failed at throw 5 (seed 3): propose raised"
        );
    }

    #[test]
    fn update_time_excludes_observers() {
        // The observer sleeps 2 ms per throw; a learner that does nothing stays far below.
        let mut o = Counting {
            sleep: Duration::from_millis(2),
            ..Counting::default()
        };
        let log = Runner::new(ModelParams::default())
            .run_episode(&paper(), &mut Fixed, 3, &mut [&mut o])
            .expect("run");
        for r in &log.throws {
            assert!(
                r.update_micros < 1000.0,
                "throw {}: {} us",
                r.throw,
                r.update_micros
            );
        }
    }
}
