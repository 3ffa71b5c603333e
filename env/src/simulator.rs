//! One throw, end to end: the phases of SPEC §3–§6 in order, as [`Simulator::throw`] calls
//! them (like rapier's `PhysicsPipeline::step`, one named step per phase, each in its own
//! module):
//!
//! 1. **Rest.** The arm rests at the start angle, sagged by gravity under the PD hold
//!    ([`crate::servo::PdServo::settle`]).
//! 2. **Arm phase** (`arm_servo`, or `arm_perfect_tracking` for the `ideal` arm, in
//!    `simulator/perfect_tracking.rs`, whose doc says how its grid scan is kept cheap). Tick by
//!    tick the servo ([`crate::servo`]) computes the torque and the arm dynamics
//!    ([`crate::arm_dynamics`]) integrate it; after every substep the contact watch
//!    ([`crate::release::ContactWatch`]) decides whether the object stays, leaves
//!    (the release instant located by root finding), slips or hits a joint stop. The arm
//!    phase is compiled for the baseline CPU and for AVX2, picked at run time with the
//!    same bits (`simulator/cpu_features.rs`).
//! 3. **Flight** (`flight`). The object flies ([`crate::flight`]) while the camera's own
//!    frame clock ([`crate::camera::FrameClock::run_between`]) hands out the run of frame
//!    times of each flight step, found without visiting them; the camera keeps the frames in
//!    view.
//! 4. **Measurement.** The camera fits the apex from the kept frames
//!    ([`crate::camera::Camera::measure`]), or reports why it has none.
//!
//! Everything a throw needs is allocated when the simulator is built; [`Simulator::throw`]
//! without a trace does not allocate. A trace only observes: saturation, tracking error,
//! the release and the failures are decided up to the release or the command's end, so a
//! throw with and without a trace reports the same bits.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::arm_dynamics::{ArmDynamics, ArmState, CurrentLoop};
use crate::camera::{Camera, CameraFrames, FitFailure};
use crate::config::{ArmScheme, SimConfig};
use crate::error::ConfigError;
use crate::flight::{Ballistics, BodyState, HermiteSegment};
use crate::release::{ContactCheck, ContactOutcome, ContactWatch, ReleaseState, locate_first_root};
use crate::report::{ThrowReport, ThrowStatus, ThrowTrace};
use crate::servo::{MotorEnvelope, PdServo};
use crate::trajectory::ArmCommand;

mod cpu_features;
mod perfect_tracking;

/// How long the arm is traced after the command ends when the object never left it
/// (trace only), s \[ours\]. After a release the trace ends sooner:
/// [`ThrowTrace::arm_after_release`].
const TRACE_SETTLE_TIME: f64 = 0.1;

/// Longest interval between two traced points of the object's path, s \[ours\].
const TRACE_PATH_INTERVAL: f64 = 0.005;

/// The random conditions of one throw, drawn by [`Simulator::draw_disturbance`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrowDisturbance {
    /// Object–wall friction coefficient μ.
    pub friction_coefficient: f64,
    /// Object centre distance r_c from the axis, m.
    pub center_radius: f64,
    /// Object centre height h_c above the arm surface, m.
    pub center_height: f64,
    /// Horizontal wind, m/s.
    pub wind: f64,
    /// Camera clock phase in [0, frame_period), s.
    pub camera_phase: f64,
}

/// The outcome of the arm phase.
#[derive(Debug, Clone, Copy)]
struct ArmPhase {
    release: Option<ReleaseState>,
    failure: Option<ThrowStatus>,
    max_tracking_error: f64,
    saturated_ticks: u32,
}

impl ArmPhase {
    /// Records how the object's time on the arm ended.
    fn record(&mut self, outcome: ContactOutcome) {
        match outcome {
            ContactOutcome::Released(release) => self.release = Some(release),
            ContactOutcome::Slipped => self.failure = Some(ThrowStatus::Slipped),
            ContactOutcome::JointLimit => self.failure = Some(ThrowStatus::JointLimit),
        }
    }
}

/// The simulated robot, camera and object. See the module doc for the phases.
#[derive(Debug, Clone)]
pub struct Simulator {
    config: SimConfig,
    camera: Camera,
    envelope: MotorEnvelope,
    current_loop: CurrentLoop,
    drag: f64,
    frames: CameraFrames,
}

impl Simulator {
    /// Validates `config` and allocates the throw's buffers.
    pub fn new(config: SimConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Simulator {
            camera: Camera::new(config.camera),
            envelope: MotorEnvelope::new(&config.motor),
            current_loop: CurrentLoop::new(
                config.motor.torque_lag,
                config.servo.control_period / f64::from(config.integrator.arm_substeps),
            ),
            drag: config.drag_constant(),
            frames: CameraFrames::with_capacity(config.camera.max_frames()),
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The conditions of a throw with every random quantity at its nominal value.
    pub fn nominal_disturbance(&self) -> ThrowDisturbance {
        ThrowDisturbance {
            friction_coefficient: self.config.friction.mu_nominal,
            center_radius: self.config.object.center_radius,
            center_height: self.config.object.center_height,
            wind: 0.0,
            camera_phase: 0.0,
        }
    }

    /// Draws the conditions of one throw; `mu_mean` is the friction coefficient's current
    /// mean (the nominal one, or the drifting one of the `drift` preset). Always draws four
    /// numbers, in the order μ, r_c, wind, camera phase.
    pub fn draw_disturbance<R: Rng + ?Sized>(&self, rng: &mut R, mu_mean: f64) -> ThrowDisturbance {
        let c = &self.config;
        let n_mu: f64 = StandardNormal.sample(rng);
        let n_r: f64 = StandardNormal.sample(rng);
        let n_w: f64 = StandardNormal.sample(rng);
        let phase: f64 = rng.random::<f64>() * c.camera.frame_period;
        ThrowDisturbance {
            friction_coefficient: (mu_mean + c.friction.mu_std * n_mu)
                .clamp(c.friction.mu_min, c.friction.mu_max),
            center_radius: (c.object.center_radius + c.object.placement_std * n_r)
                .clamp(1e-3, c.arm.radius),
            center_height: c.object.center_height,
            wind: c.air.wind_std * n_w,
            camera_phase: phase,
        }
    }

    /// Whether `command` lies outside the actuator region h_M of the nominal robot
    /// ([`ActuatorLimits`](crate::ActuatorLimits), paper eq. 12 and 14).
    pub fn outside_actuator_region(&self, command: &ArmCommand) -> bool {
        !self.config.actuator_limits().admits(command)
    }

    /// Throws once. `command` must be valid ([`ArmCommand::validate`]); the env checks it.
    /// The report's `goal` and `error` are left for the caller to fill.
    pub fn throw<R: Rng + ?Sized>(
        &mut self,
        command: &ArmCommand,
        disturbance: &ThrowDisturbance,
        rng: &mut R,
        mut trace: Option<&mut ThrowTrace>,
    ) -> ThrowReport {
        if let Some(tr) = trace.as_deref_mut() {
            tr.clear();
            tr.arm_radius = self.config.arm.radius;
        }
        let arm = if self.config.servo.perfect_tracking {
            self.arm_perfect_tracking_dispatched(command, disturbance, trace.as_deref_mut())
        } else {
            // Monomorphised on whether there is a trace: without one the loop carries none of
            // a trace's bookkeeping (the arithmetic, and so the bits, are the same). The same
            // for one substep per tick (the default), whose substep loop then compiles away.
            // Each is compiled for AVX2 as well (`simulator/cpu_features.rs`).
            let single = self.config.integrator.arm_substeps == 1;
            let d = disturbance;
            match (trace.as_deref_mut(), single) {
                (Some(tr), _) => self.arm_servo_dispatched::<true, false>(command, d, Some(tr)),
                (None, true) => self.arm_servo_dispatched::<false, true>(command, d, None),
                (None, false) => self.arm_servo_dispatched::<false, false>(command, d, None),
            }
        };
        let mut report = ThrowReport {
            command: *command,
            status: ThrowStatus::Measured,
            goal: [0.0, 0.0],
            measured_apex: None,
            error: None,
            true_apex: None,
            release: arm.release,
            friction_coefficient: disturbance.friction_coefficient,
            object_center_radius: disturbance.center_radius,
            wind: disturbance.wind,
            max_tracking_error: arm.max_tracking_error,
            saturated_ticks: arm.saturated_ticks,
            outside_actuator_region: self.outside_actuator_region(command),
            camera_frames: 0,
        };
        match (arm.failure, arm.release) {
            (Some(failure), _) => report.status = failure,
            (None, None) => report.status = ThrowStatus::NoRelease,
            (None, Some(release)) => self.flight(
                &release,
                disturbance,
                rng,
                &mut report,
                trace.as_deref_mut(),
            ),
        }
        if let Some(tr) = trace {
            tr.report = Some(report);
        }
        report
    }

    /// The contact of this throw: the object where `d` put it, with its μ.
    fn contact_watch(&self, d: &ThrowDisturbance) -> ContactWatch {
        ContactWatch {
            center_radius: d.center_radius,
            center_height: d.center_height,
            friction_coefficient: d.friction_coefficient,
            gravity: self.config.gravity,
            lower_stop: self.config.arm.lower_stop,
            upper_stop: self.config.arm.upper_stop,
        }
    }

    /// The arm under the PD servo, with torque limits, until the release (or a failure, or
    /// the end of the command). With a trace the arm is drawn on, observed only, for
    /// [`ThrowTrace::arm_after_release`] after the release, or for [`TRACE_SETTLE_TIME`]
    /// after the command when there was none: nothing after the release or the command's
    /// end changes the throw (SPEC §5: no release before 2 t_stop is `NoRelease`).
    /// `ONE_SUBSTEP` is for a config of one arm substep per tick: the substep loop then
    /// compiles away. Inlined into both builds of `simulator/cpu_features.rs`.
    #[inline(always)]
    fn arm_servo<const TRACED: bool, const ONE_SUBSTEP: bool>(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        mut trace: Option<&mut ThrowTrace>,
    ) -> ArmPhase {
        let c = &self.config;
        let watch = self.contact_watch(d);
        let mut dynamics = ArmDynamics::loaded(c, d.center_radius, d.center_height);
        let unloaded = ArmDynamics::unloaded(c);
        let mut servo = PdServo::new(&c.servo);
        // Before the command the arm rests at θs, sagged under the PD hold of gravity.
        let hold = dynamics.gravity_torque(command.theta_s);
        let theta0 = if c.servo.kp > 0.0 {
            command.theta_s - hold / c.servo.kp
        } else {
            command.theta_s
        };
        servo.settle(theta0, hold);
        let mut state = ArmState {
            angle: theta0,
            velocity: 0.0,
        };
        let period = c.servo.control_period;
        let n_sub = if ONE_SUBSTEP {
            1
        } else {
            c.integrator.arm_substeps
        };
        let h = period / f64::from(n_sub);
        let scheme = c.integrator.arm_scheme;
        let constants = self.current_loop.step_constants(h);
        let t_stop = command.stop_time();
        let command_ticks = (2.0 * t_stop / period).ceil() as usize;
        let total_ticks = if trace.is_some() {
            command_ticks + (TRACE_SETTLE_TIME / period).ceil() as usize
        } else {
            command_ticks
        };
        let tol = c.integrator.release_time_tolerance;
        // A trace stops drawing the arm at this tick once the object has left it.
        let arm_after_release = trace
            .as_deref()
            .map_or(0.0, ThrowTrace::arm_after_release_or_zero);
        let mut trace_end_tick = total_ticks;
        let trace_end = |left: &ContactOutcome| match left {
            // A saturating cast: +inf keeps every tick.
            ContactOutcome::Released(r) => ((r.time + arm_after_release) / period).ceil() as usize,
            _ => usize::MAX,
        };

        let mut out = ArmPhase {
            release: None,
            failure: None,
            max_tracking_error: 0.0,
            saturated_ticks: 0,
        };
        // The torque the motor delivers: at rest it holds the arm against gravity.
        let mut delivered = hold;
        // `watching`: the object is on the arm and the throw is undecided; release
        // detection and the on-arm accounting are live. It ends at the release, a failure
        // or the end of the command.
        let mut watching = true;
        // Whether the throw is undecided: an untraced throw returns at its decision, so
        // there it always is (known at compile time, so the untraced loop tests nothing).
        let undecided = |watching: bool| !TRACED || watching;
        // θ̈ at the end of the last tick and the torque it was computed with.
        let mut carried: Option<(f64, f64)> = None;
        let (mut sin, mut cos) = state.angle.sin_cos();
        for k in 0..total_ticks {
            if TRACED && k >= trace_end_tick {
                break;
            }
            if TRACED && k == command_ticks {
                // The command ended with the object on the arm (`NoRelease`); a trace goes
                // on drawing the arm with the object still on it.
                watching = false;
            }
            // Through i64: one conversion instruction where usize → f64 takes five, and the
            // same value (k is far below 2^53).
            let t = k as i64 as f64 * period;
            let desired = command.desired_with_stop_time(t, t_stop);
            let requested = servo.tick(&desired, state.angle);
            // The held torque command of this tick, within the motor's envelope.
            let (command_torque, clipped) = self.envelope.clip(requested, state.velocity);
            // With an instant current loop the delivered torque jumps to the command.
            let torque = if self.current_loop.is_instant() {
                command_torque
            } else {
                delivered
            };
            if undecided(watching) {
                out.saturated_ticks += u32::from(clipped);
                let err = (desired.angle - state.angle).abs();
                // `f64::max` without its NaN handling (a NaN error is skipped either way).
                if err > out.max_tracking_error {
                    out.max_tracking_error = err;
                }
            }
            if TRACED && let Some(tr) = trace.as_deref_mut() {
                tr.push_tick(t, state.angle, desired.angle, state.velocity, torque);
            }
            // θ̈ at the start of the tick with the delivered torque: θ̈ is linear in τ, so it
            // is the end of the last tick's θ̈ plus the torque step over the inertia (a jump
            // only with an instant current loop; with the lag the step is 0).
            let mut a0 = match carried {
                Some((a_end, old_torque)) if undecided(watching) => {
                    dynamics.with_torque_step(a_end, old_torque, torque)
                }
                _ => dynamics.acceleration_with(state, torque, sin, cos),
            };
            // With a lagging current loop the delivered torque is continuous across the
            // tick boundary, so the start of this tick is the end of the last one, with the
            // same θ̈, and it was checked there already.
            let checked = undecided(watching) && matches!(carried, Some((_, old)) if old == torque);
            for j in 0..n_sub {
                let t0 = t + f64::from(j) * h;
                let profile = self.current_loop.profile(command_torque, delivered);
                let torque = profile.start();
                // Within a tick the start of a substep is the end of the last one, which
                // was checked; only a torque change at the tick boundary needs a check.
                if undecided(watching) && j == 0 && !checked {
                    let (check, _) = watch.check(state.angle, sin, cos, state.velocity, a0);
                    if matches!(
                        check,
                        ContactCheck::ThrowingCondition | ContactCheck::Slipped
                    ) {
                        // Released (or slipped) exactly at the substep's start.
                        let left = watch.leave(t0, state.angle, (sin, cos), state.velocity, a0);
                        trace_end_tick = trace_end_tick.min(trace_end(&left));
                        out.record(left);
                        watching = false;
                        if !TRACED {
                            return out;
                        }
                        dynamics = unloaded;
                        a0 = dynamics.acceleration_with(state, torque, sin, cos);
                    }
                }
                let torque_end = profile.end();
                let (next, s1, c1) =
                    dynamics.step_trig(scheme, state, sin, cos, a0, &profile, &constants);
                let a1 = dynamics.acceleration_with(next, torque_end, s1, c1);
                if !(next.angle.is_finite() && next.velocity.is_finite() && a1.is_finite()) {
                    if undecided(watching) {
                        out.failure = Some(ThrowStatus::NumericalFault);
                    }
                    return out;
                }
                if undecided(watching) {
                    let (check, h1) = watch.check(next.angle, s1, c1, next.velocity, a1);
                    let left = match check {
                        ContactCheck::OnArm => None,
                        ContactCheck::ThrowingCondition => {
                            let h0 = watch.condition(sin, cos, state.velocity, a0);
                            // The state at τ into the substep, by a step of the scheme of
                            // length τ from its start. The closed form uses the end angle's
                            // sin/cos the step returns; RK4 those of libm, from the start
                            // and the end angle, as the simulator before issue 28 did (so
                            // that `"rk4"` is that simulator bit for bit).
                            let libm_trig = scheme == ArmScheme::Rk4;
                            let start_trig = if libm_trig {
                                state.angle.sin_cos()
                            } else {
                                (sin, cos)
                            };
                            let at = |tau: f64| {
                                let k = self.current_loop.step_constants(tau);
                                let (s0, c0) = start_trig;
                                let (s, s1, c1) =
                                    dynamics.step_trig(scheme, state, s0, c0, a0, &profile, &k);
                                let trig = if libm_trig {
                                    s.angle.sin_cos()
                                } else {
                                    (s1, c1)
                                };
                                let a =
                                    dynamics.acceleration_with(s, profile.at(tau), trig.0, trig.1);
                                (s, a, trig)
                            };
                            // The root is the bracket's released end: the last point
                            // evaluated with a finite h ≤ 0 (or the substep's end). That
                            // point's state is kept rather than evaluated again.
                            let mut last_released = None;
                            let tau = locate_first_root(
                                |tau| {
                                    let (s, a, (si, co)) = at(tau);
                                    let condition = watch.condition(si, co, s.velocity, a);
                                    if condition <= 0.0 && condition.is_finite() {
                                        last_released = Some((tau, (s, a, (si, co))));
                                    }
                                    condition
                                },
                                0.0,
                                h,
                                h0,
                                h1,
                                tol,
                            );
                            let (s, a, trig) = match last_released {
                                Some((kept, state)) if kept.to_bits() == tau.to_bits() => state,
                                _ => at(tau),
                            };
                            Some(watch.leave(t0 + tau, s.angle, trig, s.velocity, a))
                        }
                        ContactCheck::Slipped => Some(ContactOutcome::Slipped),
                        ContactCheck::JointLimit => {
                            out.failure = Some(ThrowStatus::JointLimit);
                            return out;
                        }
                    };
                    if let Some(left) = left {
                        trace_end_tick = trace_end_tick.min(trace_end(&left));
                        out.record(left);
                        watching = false;
                        if !TRACED {
                            return out;
                        }
                        dynamics = unloaded;
                    }
                }
                if next.angle <= c.arm.lower_stop || next.angle >= c.arm.upper_stop {
                    // Traced arm after the release (or the command): stop at the hard stop.
                    return out;
                }
                state = next;
                sin = s1;
                cos = c1;
                delivered = torque_end;
                a0 = if undecided(watching) {
                    a1
                } else {
                    dynamics.acceleration_with(state, torque_end, sin, cos)
                };
            }
            carried = Some((a0, delivered));
        }
        out
    }

    /// Flight and camera after the release; fills apexes, frames and status.
    fn flight<R: Rng + ?Sized>(
        &mut self,
        release: &ReleaseState,
        d: &ThrowDisturbance,
        rng: &mut R,
        report: &mut ThrowReport,
        mut trace: Option<&mut ThrowTrace>,
    ) {
        let c = &self.config;
        let cam = c.camera;
        let ball = Ballistics::new(c.gravity, self.drag, d.wind);
        let t_release = release.time;
        let mut clock = self.camera.frame_clock(t_release, d.camera_phase);
        let period = clock.period();
        let window_end = t_release + cam.start_delay + cam.window;
        let t_max = t_release + c.flight.max_duration;
        let floor = c.flight.floor_height;
        let step = c.integrator.flight_step;
        let mut t = t_release;
        let mut s = BodyState {
            position: release.position,
            velocity: release.velocity,
        };
        if let Some(tr) = trace.as_deref_mut() {
            tr.object_time.push(0.0);
            tr.object_path.push(s.position);
        }
        self.frames.clear(
            t_release + cam.start_delay + 0.5 * cam.window,
            trace.is_some(),
        );
        // Runs of frames go in closed form when nothing random happens per frame, else with
        // their positions evaluated at once (`Camera::observe_run`).
        let closed_form =
            self.camera.samples_sufficient_statistics() && cam.dropout_probability <= 0.0;
        let mut rising = s.velocity[1] > 0.0;
        loop {
            let h = step.min(t_max - t);
            if h <= 0.0 {
                break;
            }
            let next = ball.rk4_step(s, h);
            if !next.is_finite() {
                report.status = ThrowStatus::NumericalFault;
                return;
            }
            if rising && next.velocity[1] <= 0.0 {
                let (_, apex) = ball.apex_within(s, next, h);
                report.true_apex = Some(apex.position);
                rising = false;
            }
            let t_end = t + h;
            let segment = HermiteSegment::new(&s, &next, h);
            // Camera frames inside [t, t_end] (and the window), a run found without
            // visiting its frames (`FrameClock::run_between`); taken as a run, or one by
            // one near the field of view's edge.
            let (run_start, run_len) = clock.run_between(t, t_end);
            if run_len > 0 {
                let run = segment.shifted(run_start - t);
                if self
                    .camera
                    .contains_run(&run, (run_len - 1) as f64 * period)
                {
                    if closed_form {
                        self.frames.add_run(run_start, period, run_len, &run);
                    } else {
                        let frames = &mut self.frames;
                        self.camera
                            .observe_run(run_start, period, run_len, &run, rng, frames);
                    }
                } else {
                    for k in 0..run_len {
                        let t_frame = run_start + k as f64 * period;
                        let p = segment.position(t_frame - t);
                        if self.camera.in_view(p) {
                            self.camera.observe(t_frame, p, rng, &mut self.frames);
                        }
                    }
                }
            }
            if let Some(tr) = trace.as_deref_mut() {
                // The path is drawn every TRACE_PATH_INTERVAL at most, from the interpolant.
                let pieces = (h / TRACE_PATH_INTERVAL).ceil().max(1.0);
                for k in 1..pieces as usize {
                    let tau = h * k as f64 / pieces;
                    tr.object_time.push(t + tau - t_release);
                    tr.object_path.push(segment.position(tau));
                }
                tr.object_time.push(t_end - t_release);
                tr.object_path.push(next.position);
            }
            s = next;
            t = t_end;
            if s.position[1] < floor || (trace.is_none() && t > window_end && !rising) {
                break;
            }
        }
        report.camera_frames = self.frames.len() as u32;
        let measurement = self.camera.measure(&mut self.frames, rng);
        if let Some(tr) = trace {
            self.camera.noise_frames_for_display(&mut self.frames);
            let f = &self.frames;
            let frames = f.time.iter().zip(&f.x).zip(&f.y);
            tr.camera_frames
                .extend(frames.map(|((&t, &x), &y)| [t, x, y]));
        }
        match measurement {
            Ok(fit) => {
                report.status = ThrowStatus::Measured;
                report.measured_apex = Some(fit.apex());
            }
            Err(FitFailure::TooFewFrames) => report.status = ThrowStatus::OutOfView,
            Err(FitFailure::BadFit) => report.status = ThrowStatus::BadFit,
        }
    }
}
