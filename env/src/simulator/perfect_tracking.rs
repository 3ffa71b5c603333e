//! The arm phase of the `ideal` preset (SPEC §8): perfect tracking, the arm follows θd
//! exactly, so only the release is computed, with the contact watch of SPEC §5 on a grid of
//! the arm's substep length and the first root of h located between two grid points.
//!
//! ## The grid scan without a libm `sin_cos` per point
//!
//! The watch needs sin θ and cos θ at every grid point, and libm's `sin_cos` was half of
//! an `ideal` throw. The scan now carries them from point to point by the angle-addition
//! formulas with the small offset's Taylor series (as the arm's RK4 does,
//! [`crate::arm_dynamics`]), back on libm's values every [`RESYNC_POINTS`] points. The
//! carried values are off by a few rounding errors per point, at most 1e-14 between two
//! syncs, so h = n + μ w and w are off by g(1 + μ)·1e-14 at most; a point whose carried
//! h and w clear [`TRIG_TOLERANCE`]·g(1 + μ) (a hundredfold margin) is certainly one where
//! the object stays. Any other point, and the point before it as the root's bracket, is
//! evaluated exactly as before, with libm: the scan takes the same decisions and the
//! release is the same, bit for bit (the determinism and model-consistency tests, and the
//! equality of the two scans over many commands in this module's test).
//!
//! ## Skipping grid points that are certainly on the arm
//!
//! Along θd the arm's jerk, speed and acceleration are bounded by |α|, the peak speed
//! V = β²/(2|α|) and |β| (SPEC §3: θ̈d runs linearly from β to −β and back), so
//! (differentiating SPEC §5's n and w)
//!
//! ```text
//! |ẇ| ≤ 2 r_c V |β| + h_c |α| + g V =: B_w
//! |ḣ| ≤ r_c |α| + 2 h_c V |β| + g V + μ B_w =: B_h,   |θ̇| ≤ V
//! ```
//!
//! on the whole command. A point with h, w and the distance to the stops well clear of 0
//! therefore vouches for the next m points, m grid steps Δ with h − B_h m Δ, w − B_w m Δ and
//! the stops' distance − V m Δ above the margin: the original scan found each of them on
//! the arm, and only the bracket's end before the first root is needed again (evaluated
//! exactly when it comes). The command's last point, where θ̈d jumps to the hold's 0, is
//! never skipped. The scan jumps straight to the first point not vouched for (walking
//! the vouched ones one by one cost 2.4 k of an `ideal` throw's 14.35 k instructions).
//!
//! Within the cubic's forward piece (t ≤ t_stop, where θ⃛d = α) the scan also uses the
//! second-order bound: with the point's own slopes
//!
//! ```text
//! ẇ = 2 r_c θ̇ θ̈ + h_c θ⃛ − g cos θ θ̇,   ḣ = r_c θ⃛ − 2 h_c θ̇ θ̈ − g sin θ θ̇ + μ ẇ
//! |ẅ| ≤ 2 r_c (|β|² + V |α|) + g (V² + |β|) =: C_w,
//! |ḧ| ≤ 2 h_c (|β|² + V |α|) + g (V² + |β|) + μ C_w =: C_h
//! ```
//!
//! h stays above the margin for as long as h + ḣ s − C_h s²/2 does (likewise w), which
//! vouches for far more points while h is large and falling slowly; each condition takes
//! the larger of its two reaches, and a second-order reach never crosses t_stop, where θ⃛d
//! jumps. The slopes' carried-trig error, g(1 + μ) V · [`TRIG_TOLERANCE`], is taken off
//! them. The same equality test holds the scan to libm's.

use super::{ArmPhase, Simulator, TRACE_SETTLE_TIME, ThrowDisturbance};
use crate::arm_dynamics::offset_sin_cos;
use crate::release::{ContactCheck, ContactOutcome, locate_first_root};
use crate::report::ThrowTrace;
use crate::trajectory::ArmCommand;

/// Grid points between two libm evaluations of sin θ and cos θ in the scan.
const RESYNC_POINTS: u32 = 32;

/// Bound on the error of the carried sin θ and cos θ that the scan's margin assumes, a
/// hundred times what [`RESYNC_POINTS`] carried points can accumulate (module doc).
const TRIG_TOLERANCE: f64 = 1e-12;

/// sin θ and cos θ carried along the grid (module doc).
#[derive(Debug, Clone, Copy)]
struct CarriedTrig {
    angle: f64,
    sin: f64,
    cos: f64,
    since_sync: u32,
}

impl CarriedTrig {
    fn new(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        CarriedTrig {
            angle,
            sin,
            cos,
            since_sync: 0,
        }
    }

    /// sin and cos (approximately, module doc) of `angle`, the next grid point's.
    #[inline]
    fn advance(&mut self, angle: f64) -> (f64, f64) {
        let d = angle - self.angle;
        if self.since_sync >= RESYNC_POINTS || d.abs() > 0.02 {
            *self = CarriedTrig::new(angle);
        } else {
            let (sd, cd) = offset_sin_cos(d);
            let (s, c) = (self.sin, self.cos);
            self.sin = s * cd + c * sd;
            self.cos = c * cd - s * sd;
            self.angle = angle;
            self.since_sync += 1;
        }
        (self.sin, self.cos)
    }
}

/// How far ahead, s, a function with value `value` > 0, slope `slope` and |second
/// derivative| ≤ `curvature` certainly stays positive: the positive root of
/// value + slope·s − curvature·s²/2 (infinite without curvature and a falling slope).
#[inline]
fn quadratic_reach(value: f64, slope: f64, curvature: f64) -> f64 {
    if curvature > 0.0 {
        (slope + (slope * slope + 2.0 * curvature * value).sqrt()) / curvature
    } else if slope >= 0.0 {
        f64::INFINITY
    } else {
        value / -slope
    }
}

impl Simulator {
    /// The `ideal` arm: it follows θd exactly, so only the release is computed. A trace
    /// draws θd for as long as [`Simulator::arm_servo`] draws the arm.
    #[inline(always)]
    pub(super) fn arm_perfect_tracking(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        trace: Option<&mut ThrowTrace>,
    ) -> ArmPhase {
        let out = self.perfect_tracking_release(command, d, true);
        if let Some(tr) = trace {
            let period = self.config.servo.control_period;
            let end = match out.release {
                Some(r) => r.time + tr.arm_after_release_or_zero(),
                None => 2.0 * command.stop_time() + TRACE_SETTLE_TIME,
            };
            // A saturating cast, as in `arm_servo`; never past the command and its settling.
            let limit = 2.0 * command.stop_time() + TRACE_SETTLE_TIME;
            let ticks = (end.min(limit) / period).ceil() as usize;
            for k in 0..ticks {
                let t = k as f64 * period;
                let s = command.desired(t);
                tr.push_tick(t, s.angle, s.angle, s.velocity, f64::NAN);
            }
        }
        out
    }

    /// The release (or failure) of the `ideal` arm; `carried_trig` scans the grid with
    /// carried sin/cos (module doc), else with libm's at every point. Inlined into both
    /// builds of `simulator/cpu_features.rs`.
    #[inline(always)]
    fn perfect_tracking_release(
        &self,
        command: &ArmCommand,
        d: &ThrowDisturbance,
        carried_trig: bool,
    ) -> ArmPhase {
        let c = &self.config;
        let watch = self.contact_watch(d);
        let period = c.servo.control_period;
        let h = period / f64::from(c.integrator.arm_substeps);
        let t_stop = command.stop_time();
        let t_end = 2.0 * t_stop;
        let steps = (t_end / h).ceil() as usize;
        let mut out = ArmPhase {
            release: None,
            failure: None,
            max_tracking_error: 0.0,
            saturated_ticks: 0,
        };
        let check_at = |t: f64| {
            let s = command.desired(t);
            let (si, co) = s.angle.sin_cos();
            watch.check(s.angle, si, co, s.velocity, s.acceleration)
        };
        let leave_at = |t: f64| {
            let s = command.desired(t);
            watch.leave(t, s.angle, s.angle.sin_cos(), s.velocity, s.acceleration)
        };
        let (first, mut h_prev) = check_at(0.0);
        if matches!(
            first,
            ContactCheck::ThrowingCondition | ContactCheck::Slipped
        ) {
            // The condition holds at t = 0 already: released (or slipped) at once.
            out.record(leave_at(0.0));
            return out;
        }
        // The margin that carried sin/cos must clear (module doc).
        let mu = watch.friction_coefficient;
        let margin = TRIG_TOLERANCE * watch.gravity * (1.0 + mu.abs());
        let mut trig = CarriedTrig::new(command.desired(0.0).angle);
        // Bounds of the grid's look-ahead (module doc), per grid step.
        let speed = command.peak_speed().abs();
        let (jerk, accel) = (command.alpha.abs(), command.beta.abs());
        let (r, hc, g) = (
            watch.center_radius,
            watch.center_height.abs(),
            watch.gravity,
        );
        let wall_rate = (2.0 * r * speed * accel + hc * jerk + g * speed) * h;
        let condition_rate =
            (r * jerk + 2.0 * hc * speed * accel + g * speed) * h + mu.abs() * wall_rate;
        let angle_rate = speed * h;
        // Bounds of ḧ and ẅ within one piece of the cubic (θ⃛ = ±α constant; module doc).
        let (v2_plus_j, hc_signed) = (accel * accel + speed * jerk, watch.center_height);
        let wall_curvature = 2.0 * r * v2_plus_j + g * (speed * speed + accel);
        let condition_curvature =
            2.0 * hc * v2_plus_j + g * (speed * speed + accel) + mu.abs() * wall_curvature;
        // The carried trig's error in ḣ and ẇ, per second of look-ahead (module doc).
        let rate_margin = TRIG_TOLERANCE * g * (1.0 + mu.abs()) * speed;
        // The last grid point of the cubic's forward piece (t ≤ t_stop).
        let forward_end = (t_stop / h).floor() as usize;
        // Whether `h_prev` is h at `t_prev` (else it is to be evaluated if needed).
        let mut h_prev_known = true;
        let mut t_prev = 0.0;
        // The grid's time of point k.
        let grid = |k: usize| (k as f64 * h).min(t_end);
        let mut k = 0;
        while k < steps {
            k += 1;
            let t = grid(k);
            if carried_trig {
                let s = command.desired_with_stop_time(t, t_stop);
                let (si, co) = trig.advance(s.angle);
                let f = watch.forces(si, co, s.velocity, s.acceleration);
                let hv = f.throwing_condition(mu);
                if hv > margin
                    && f.wall > margin
                    && s.angle > watch.lower_stop
                    && s.angle < watch.upper_stop
                {
                    // The points this one vouches for (a saturating cast; NaN gives 0): by
                    // the first-order bounds, and within the forward piece also by the
                    // second-order ones, whichever vouches for more (module doc).
                    let mut condition_ahead = (hv - margin) / condition_rate;
                    let mut wall_ahead = (f.wall - margin) / wall_rate;
                    let piece_end = if k < forward_end { forward_end } else { steps };
                    if k < forward_end {
                        let jerk = command.alpha;
                        let (v, acc) = (s.velocity, s.acceleration);
                        let wall_slope = 2.0 * r * v * acc + hc_signed * jerk - g * co * v;
                        let condition_slope =
                            r * jerk - 2.0 * hc_signed * v * acc - g * si * v + mu * wall_slope;
                        condition_ahead = condition_ahead.max(
                            quadratic_reach(
                                hv - margin,
                                condition_slope - rate_margin,
                                condition_curvature,
                            ) / h,
                        );
                        wall_ahead = wall_ahead.max(
                            quadratic_reach(
                                f.wall - margin,
                                wall_slope - rate_margin,
                                wall_curvature,
                            ) / h,
                        );
                    }
                    let ahead = condition_ahead
                        .min(wall_ahead)
                        .min((s.angle - watch.lower_stop - margin) / angle_rate)
                        .min((watch.upper_stop - s.angle - margin) / angle_rate);
                    let ahead = (ahead as usize).saturating_sub(1);
                    // Never past the command's last point, which is always evaluated, nor
                    // (by the second-order bounds) past the forward piece's last point.
                    let skip_until = (k + 1).saturating_add(ahead).min(piece_end).min(steps);
                    // Jump over the points vouched for: the scan resumes at `skip_until`
                    // with the last of them as its previous point, h there unevaluated.
                    h_prev_known = false;
                    k = skip_until.max(k + 1) - 1;
                    t_prev = grid(k);
                    continue;
                }
            }
            let (check, hv) = check_at(t);
            match check {
                ContactCheck::OnArm => {}
                ContactCheck::ThrowingCondition => {
                    if !h_prev_known {
                        h_prev = check_at(t_prev).1;
                    }
                    let tr = locate_first_root(
                        |t| {
                            let s = command.desired(t);
                            let (si, co) = s.angle.sin_cos();
                            watch.condition(si, co, s.velocity, s.acceleration)
                        },
                        t_prev,
                        t,
                        h_prev,
                        hv,
                        c.integrator.release_time_tolerance,
                    );
                    out.record(leave_at(tr));
                    return out;
                }
                ContactCheck::Slipped => {
                    out.record(ContactOutcome::Slipped);
                    return out;
                }
                ContactCheck::JointLimit => {
                    out.record(ContactOutcome::JointLimit);
                    return out;
                }
            }
            h_prev = hv;
            h_prev_known = true;
            t_prev = t;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::config::SimConfig;
    use crate::{ArmCommand, EnvConfig, NoisePreset, Simulator};

    #[test]
    fn quadratic_reach_is_the_first_zero_of_the_lower_bound() {
        use super::quadratic_reach;
        // 1 − s²: zero at 1.
        assert_eq!(quadratic_reach(1.0, 0.0, 2.0), 1.0);
        // 2 − s − s²: zero at 1.
        assert_eq!(quadratic_reach(2.0, -1.0, 2.0), 1.0);
        // without curvature: linear, or never for a rising slope
        assert_eq!(quadratic_reach(3.0, -1.5, 0.0), 2.0);
        assert_eq!(quadratic_reach(3.0, 0.5, 0.0), f64::INFINITY);
    }

    #[test]
    fn carried_trig_scan_takes_the_libm_scans_decisions_bit_for_bit() {
        let config: SimConfig = EnvConfig::preset(NoisePreset::Ideal).sim;
        let sim = Simulator::new(config).unwrap();
        let mut d = sim.nominal_disturbance();
        let mut outcomes = [0usize; 3];
        for i in 0..4000u64 {
            let u = |k: u64| ((i * 2_654_435_761 + k * 40_503) % 10_007) as f64 / 10_007.0;
            // Commands well beyond the usual ones too: slips, stops, no release.
            let cmd = ArmCommand::new(-300.0 - 6000.0 * u(1), 20.0 + 400.0 * u(2), -1.5 * u(3));
            d.friction_coefficient = 0.05 + 0.95 * u(4);
            // The object on the arm's surface (h = 0, the preset's) and above it, as the
            // other presets place it (the h_c terms of the look-ahead's bounds).
            (d.center_radius, d.center_height) = if i % 2 == 0 {
                (0.3, 0.0)
            } else {
                (0.275, 0.025 + 0.02 * u(5))
            };
            let fast = sim.perfect_tracking_release(&cmd, &d, true);
            let exact = sim.perfect_tracking_release(&cmd, &d, false);
            let bits = |p: &super::ArmPhase| {
                (
                    p.failure,
                    p.release.map(|r| {
                        (
                            r.time.to_bits(),
                            r.angle.to_bits(),
                            r.position.map(f64::to_bits),
                        )
                    }),
                )
            };
            assert_eq!(
                bits(&fast),
                bits(&exact),
                "{cmd:?} μ {}",
                d.friction_coefficient
            );
            outcomes[match (fast.failure, fast.release) {
                (None, Some(_)) => 0,
                (Some(_), _) => 1,
                (None, None) => 2,
            }] += 1;
        }
        // The commands reach every outcome.
        assert!(outcomes.iter().all(|&n| n > 50), "{outcomes:?}");
    }
}
