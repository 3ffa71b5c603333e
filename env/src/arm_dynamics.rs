//! The arm's equation of motion and its fixed-step RK4 integrator (SPEC §4).
//!
//! While the object is on the arm,
//!
//! ```text
//! (I + m(r_c² + h_c²)) θ̈ = τ − b θ̇ − τ_c sign(θ̇) − g(m_a l_a cos θ + m(r_c cos θ − h_c sin θ))
//! ```
//!
//! with sign(θ̇) replaced by a smooth step ([`smoothed_sign`]), and after the release the
//! object's terms vanish. τ is the torque the motor delivers. The servo's torque *command*
//! is held for a control tick (zero-order hold); the delivered torque follows it through the
//! motor's current loop, a first-order lag τ̇ = (τ_cmd − τ)/T_lag [ours, SPEC §4], whose
//! exact solution inside a substep, τ(s) = τ_cmd + (τ₀ − τ_cmd) e^(−s/T_lag), is what the RK4
//! stages see ([`CurrentLoop`], [`TorqueProfile`]). With T_lag = 0 the torque jumps to the
//! command at each tick, the pure zero-order hold, bit for bit as before the lag existed. The integrator is written by hand: it is a dozen lines, and a generic ODE crate
//! would cost the allocation-free, branch-light inner loop that the throw's speed target
//! needs (a whole throw should cost less than one step of Gymnasium's `Pendulum-v1`).
//!
//! Two things keep a tick cheap. The Coulomb term is exactly constant above
//! [`COULOMB_SMOOTHING_SPEED`], so on almost every stage it costs nothing; and the stages'
//! gravity terms come from sin/cos of the tick's start by the angle-addition formulas with a
//! Taylor series of the small stage offset, so a tick calls no `sin_cos`.

use crate::config::SimConfig;

mod closed_form;
pub use closed_form::{LagMoments, StepConstants};

/// Speed v_s below which the Coulomb friction τ_c·sign(θ̇) is smoothed, rad/s \[ours\].
///
/// An exact sign(θ̇) makes the arm chatter about θ̇ = 0 at the start of every throw, and
/// the chatter depends on the step size; a linear ramp has a kink that drops RK4 to first
/// order (measured: the release angle moved 3e-9 rad per halving). [`smoothed_sign`] is
/// the odd polynomial step that is C³ at ±v_s, so RK4 stays fourth order, and it is exactly
/// ±1 above v_s: the friction is the true Coulomb law at speed, and it costs nothing on
/// the RK4 stages' critical path (no square root or division per stage).
///
/// Why 1 rad/s: the arm leaves rest with θ̈ of order 100 rad/s², so it crosses the
/// smoothing zone within the first ticks, and the step's polynomial has derivatives of
/// order v_s⁻ᵏ. Measured with `env/examples/halving_probe.rs` (1 → 2 arm substeps, five
/// commands): at v_s = 0.2 rad/s the release angle moved by 2.4e-7 rad and the apex by
/// 1.1 µm; at 0.5 rad/s one command's release jumped across a tick boundary; at 1 rad/s
/// the apex moves by at most 0.12 µm. The friction is then 86 % of τ_c at 0.5 rad/s and
/// its slope at rest 35 τ_c/(16 v_s) ≈ 0.44 N m s/rad; the throw's speeds are 5–14 rad/s.
pub const COULOMB_SMOOTHING_SPEED: f64 = 1.0;
const INVERSE_SMOOTHING_SPEED: f64 = 1.0 / COULOMB_SMOOTHING_SPEED;

/// sign(v) smoothed below [`COULOMB_SMOOTHING_SPEED`] v_s: with x = v/v_s,
/// x(35 − 35x² + 21x⁴ − 5x⁶)/16 for |x| < 1 (the odd step whose derivative 35(1 − x²)³/16
/// vanishes to third order at |x| = 1), and ±1 outside.
#[inline]
pub fn smoothed_sign(v: f64) -> f64 {
    let x = v * INVERSE_SMOOTHING_SPEED;
    if x >= 1.0 {
        1.0
    } else if x <= -1.0 {
        -1.0
    } else {
        let x2 = x * x;
        x * (35.0 - x2 * (35.0 - x2 * (21.0 - 5.0 * x2))) / 16.0
    }
}

/// The motor's current loop \[ours\]: the delivered torque lags the held command by a
/// first-order lag of time constant T_lag (`MotorConfig::torque_lag`). The lag is linear,
/// so it is integrated exactly: over a substep of length h the decay e^(−h/T) and the
/// arm's exact response to the decaying torque at h/2 and h (see `lag_response`) are
/// computed once, when the simulator is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentLoop {
    /// T_lag, s (0: instant).
    lag: f64,
    /// Substep length h, s.
    substep: f64,
    /// e^(−h/T); 0 for an instant loop.
    decay_full: f64,
    /// `lag_response` at h/2 and h.
    response: [[f64; 2]; 2],
    /// The closed form's constants of a substep ([`StepConstants`]).
    constants: StepConstants,
}

impl CurrentLoop {
    /// The loop with time constant `lag` (s, ≥ 0; 0 is an instant loop, the zero-order
    /// hold) for substeps of length `substep` (s).
    pub fn new(lag: f64, substep: f64) -> Self {
        if lag > 0.0 {
            CurrentLoop {
                lag,
                substep,
                decay_full: (-substep / lag).exp(),
                response: [lag_response(lag, 0.5 * substep), lag_response(lag, substep)],
                constants: StepConstants::new(lag, substep),
            }
        } else {
            CurrentLoop {
                lag: 0.0,
                substep,
                decay_full: 0.0,
                response: [[0.0; 2]; 2],
                constants: StepConstants::new(0.0, substep),
            }
        }
    }

    /// The closed form's constants of a step of length `h`: the precomputed ones for a
    /// substep, else computed (the release's root finding steps into a substep).
    #[inline]
    pub fn step_constants(&self, h: f64) -> StepConstants {
        if h == self.substep {
            self.constants
        } else {
            StepConstants::new(self.lag, h)
        }
    }

    /// Whether the delivered torque jumps to the command at once (T_lag = 0).
    #[inline]
    pub fn is_instant(&self) -> bool {
        self.lag == 0.0
    }

    /// The delivered torque over a substep that starts delivering `start` under the held
    /// `command` (N m). An instant loop delivers the command throughout.
    #[inline]
    pub fn profile(&self, command: f64, start: f64) -> TorqueProfile<'_> {
        TorqueProfile {
            command,
            gap: if self.is_instant() {
                0.0
            } else {
                start - command
            },
            current_loop: self,
        }
    }
}

/// The exact response, after `s`, of the arm's speed and angle to a torque share
/// e^(−t/T) (per unit of its initial value, with nothing else acting):
/// g(s) = T(1 − e^(−s/T)) and G(s) = ∫g = T(s − g(s)).
fn lag_response(lag: f64, s: f64) -> [f64; 2] {
    let g = -lag * (-s / lag).exp_m1();
    [g, lag * (s - g)]
}

/// An instant current loop (the constants of `CurrentLoop::new(0.0, 1.0)`), for
/// [`TorqueProfile::held`].
static INSTANT_LOOP: CurrentLoop = CurrentLoop {
    lag: 0.0,
    substep: 1.0,
    decay_full: 0.0,
    response: [[0.0; 2]; 2],
    constants: StepConstants::ZERO,
};

/// The delivered torque τ(s) = τ_cmd + (τ₀ − τ_cmd) e^(−s/T_lag) over one substep, s from
/// the substep's start (see [`CurrentLoop`]). It refers to the loop's constants rather than
/// copying them: it is built once per substep in the arm's inner loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueProfile<'a> {
    command: f64,
    /// τ₀ − τ_cmd; exactly 0 for a held torque.
    gap: f64,
    current_loop: &'a CurrentLoop,
}

impl TorqueProfile<'static> {
    /// A torque held constant over the substep, N m.
    #[inline]
    pub fn held(torque: f64) -> Self {
        INSTANT_LOOP.profile(torque, torque)
    }
}

impl TorqueProfile<'_> {
    /// Whether the torque is constant over the substep (the gap is 0).
    #[inline]
    pub fn is_held(&self) -> bool {
        self.gap == 0.0
    }

    /// τ once the gap to the command has decayed by `decay` (= e^(−s/T_lag)), N m.
    #[inline]
    fn decayed(&self, decay: f64) -> f64 {
        if self.is_held() {
            self.command
        } else {
            self.command + self.gap * decay
        }
    }

    /// τ at the substep's start, N m.
    #[inline]
    pub fn start(&self) -> f64 {
        self.decayed(1.0)
    }

    /// τ at the end of a full substep, N m.
    #[inline]
    pub fn end(&self) -> f64 {
        self.decayed(self.current_loop.decay_full)
    }

    /// τ at `s` (s) after the substep's start, N m.
    #[inline]
    pub fn at(&self, s: f64) -> f64 {
        if self.is_held() {
            self.command
        } else {
            self.decayed((-s * (1.0 / self.current_loop.lag)).exp())
        }
    }

    /// `lag_response` at s = h/2 and s = h, from the constants of a full substep when
    /// `h` is one.
    #[inline]
    fn responses(&self, h: f64) -> [[f64; 2]; 2] {
        let c = self.current_loop;
        if h == c.substep {
            c.response
        } else {
            [lag_response(c.lag, 0.5 * h), lag_response(c.lag, h)]
        }
    }
}

/// Angle and speed of the arm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmState {
    /// θ, rad.
    pub angle: f64,
    /// θ̇, rad/s.
    pub velocity: f64,
}

/// The arm's rigid-body parameters, with or without the object on it. The coefficients are
/// stored divided by the inertia, so that θ̈ = τ/I − (b/I) θ̇ − (τ_c/I) sign~(θ̇) − G(θ)/I.
#[derive(Debug, Clone, Copy)]
pub struct ArmDynamics {
    inertia: f64,
    inverse_inertia: f64,
    viscous: f64,
    coulomb: f64,
    /// Gravity acceleration coefficients: G(θ)/I = gc cos θ − gs sin θ.
    gravity_cos: f64,
    gravity_sin: f64,
}

impl ArmDynamics {
    fn with_inertia(c: &SimConfig, inertia: f64, gravity_cos: f64, gravity_sin: f64) -> Self {
        let inv = 1.0 / inertia;
        ArmDynamics {
            inertia,
            inverse_inertia: inv,
            viscous: c.arm.viscous_friction * inv,
            coulomb: c.arm.coulomb_friction * inv,
            gravity_cos: gravity_cos * inv,
            gravity_sin: gravity_sin * inv,
        }
    }

    /// The arm carrying an object whose centre is at (r_c, h_c) in the arm frame.
    pub fn loaded(c: &SimConfig, center_radius: f64, center_height: f64) -> Self {
        let m = c.object.mass;
        let g = c.gravity;
        Self::with_inertia(
            c,
            c.arm.inertia + m * (center_radius * center_radius + center_height * center_height),
            g * (c.arm.link_mass * c.arm.link_center_of_mass + m * center_radius),
            g * m * center_height,
        )
    }

    /// The arm alone (after the release).
    pub fn unloaded(c: &SimConfig) -> Self {
        let g = c.gravity;
        Self::with_inertia(
            c,
            c.arm.inertia,
            g * c.arm.link_mass * c.arm.link_center_of_mass,
            0.0,
        )
    }

    /// Gravity torque on the joint at angle θ, N m (positive pulls the arm down).
    #[inline]
    pub fn gravity_torque(&self, angle: f64) -> f64 {
        let (s, c) = angle.sin_cos();
        (self.gravity_cos * c - self.gravity_sin * s) * self.inertia
    }

    /// θ̈ from the torque's share τ/I, the speed and the gravity share G(θ)/I.
    #[inline]
    fn combine(&self, torque_share: f64, velocity: f64, gravity_share: f64) -> f64 {
        torque_share
            - self.viscous * velocity
            - self.coulomb * smoothed_sign(velocity)
            - gravity_share
    }

    /// θ̈ for motor torque `torque` at `state`, with sin/cos of the angle precomputed.
    #[inline]
    pub fn acceleration_with(&self, state: ArmState, torque: f64, sin: f64, cos: f64) -> f64 {
        self.combine(
            torque * self.inverse_inertia,
            state.velocity,
            self.gravity_cos * cos - self.gravity_sin * sin,
        )
    }

    /// θ̈ at the same state as `acceleration` (computed with `old_torque`) under
    /// `new_torque`: θ̈ is linear in τ.
    #[inline]
    pub fn with_torque_step(&self, acceleration: f64, old_torque: f64, new_torque: f64) -> f64 {
        acceleration + (new_torque - old_torque) * self.inverse_inertia
    }

    /// θ̈ for motor torque `torque` at `state`.
    #[inline]
    pub fn acceleration(&self, state: ArmState, torque: f64) -> f64 {
        let (s, c) = state.angle.sin_cos();
        self.acceleration_with(state, torque, s, c)
    }

    /// One classical RK4 step of length `h` under the delivered torque `torque` (its
    /// value at `h/2` and `h` is used; the value at 0 is in `a0`), given the acceleration
    /// `a0` at `state` (the first stage, which the caller usually has already).
    #[inline]
    pub fn rk4_step(&self, state: ArmState, a0: f64, torque: &TorqueProfile, h: f64) -> ArmState {
        let (s, c) = state.angle.sin_cos();
        self.rk4_step_trig(state, s, c, a0, torque, h).0
    }

    /// [`ArmDynamics::rk4_step`] given sin θ and cos θ of `state`; also returns sin and
    /// cos of the new angle. With G/I = gc cos θ − gs sin θ, the gravity share at θ + d is
    /// A cos d − B sin d with A = G(θ)/I and B = gc sin θ + gs cos θ, and sin d, cos d of
    /// the small stage offset come by a Taylor series.
    ///
    /// The lagging part of the torque is integrated exactly: with the delivered torque
    /// τ(s) = τ_cmd + (τ₀ − τ_cmd) e^(−s/T), the speed and angle are written as
    /// v = w + q g(s), θ = φ + q G(s) with q = (τ₀ − τ_cmd)/I and g, G the exact response to
    /// the decaying share (see `lag_response`); RK4 then integrates (φ, w) under the
    /// constant command and the state-dependent terms evaluated at the true (θ, v). A
    /// held torque (q = 0) is plain RK4.
    #[inline(always)]
    pub fn rk4_step_trig(
        &self,
        state: ArmState,
        sin: f64,
        cos: f64,
        a0: f64,
        torque: &TorqueProfile,
        h: f64,
    ) -> (ArmState, f64, f64) {
        let p = torque.command * self.inverse_inertia;
        let ga = self.gravity_cos * cos - self.gravity_sin * sin;
        let gb = self.gravity_cos * sin + self.gravity_sin * cos;
        let stage = |d: f64, v: f64| {
            let (sd, cd) = offset_sin_cos(d);
            self.combine(p, v, ga * cd - gb * sd)
        };
        let half = 0.5 * h;
        let sixth = h * (1.0 / 6.0);
        let v0 = state.velocity;
        let (d_end, v_end) = if torque.is_held() {
            let v1 = v0 + half * a0;
            let a1 = stage(half * v0, v1);
            let v2 = v0 + half * a1;
            let a2 = stage(half * v1, v2);
            let v3 = v0 + h * a2;
            let a3 = stage(h * v2, v3);
            (
                sixth * (v0 + 2.0 * v1 + 2.0 * v2 + v3),
                v0 + sixth * (a0 + 2.0 * a1 + 2.0 * a2 + a3),
            )
        } else {
            let q = torque.gap * self.inverse_inertia;
            let [[gv_half, gd_half], [gv_end, gd_end]] = torque.responses(h);
            let (gv_half, gd_half, gv_end, gd_end) =
                (q * gv_half, q * gd_half, q * gv_end, q * gd_end);
            // ẇ = θ̈ − q e^(−s/T); at s = 0 that is a0 − q.
            let b0 = a0 - q;
            let w1 = v0 + half * b0;
            let b1 = stage(half * v0 + gd_half, w1 + gv_half);
            let w2 = v0 + half * b1;
            let b2 = stage(half * w1 + gd_half, w2 + gv_half);
            let w3 = v0 + h * b2;
            let b3 = stage(h * w2 + gd_end, w3 + gv_end);
            (
                sixth * (v0 + 2.0 * w1 + 2.0 * w2 + w3) + gd_end,
                v0 + sixth * (b0 + 2.0 * b1 + 2.0 * b2 + b3) + gv_end,
            )
        };
        let (sd, cd) = offset_sin_cos(d_end);
        (
            ArmState {
                angle: state.angle + d_end,
                velocity: v_end,
            },
            sin * cd + cos * sd,
            cos * cd - sin * sd,
        )
    }
}

/// (sin d, cos d) of a stage offset d: Taylor series for |d| ≤ 0.02 rad (truncation error
/// below 1e-20; a stage moves the arm by at most 0.007 rad at 1 ms), else `sin_cos`.
#[inline]
pub(crate) fn offset_sin_cos(d: f64) -> (f64, f64) {
    if d.abs() > 0.02 {
        return d.sin_cos();
    }
    // Horner in d² with the reciprocal factorials as constants (no division in the loop).
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    const C8: f64 = 1.0 / 40320.0;
    let d2 = d * d;
    let sd = d + d * d2 * (S3 + d2 * (S5 + d2 * S7));
    let cd = 1.0 + d2 * (-0.5 + d2 * (C4 + d2 * (C6 + d2 * C8)));
    (sd, cd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_a_pendulum() {
        // Unforced, frictionless arm: a physical pendulum. Compare h and h/2 against h/8.
        let mut c = SimConfig::default();
        c.arm.viscous_friction = 0.0;
        c.arm.coulomb_friction = 0.0;
        let d = ArmDynamics::unloaded(&c);
        let run = |n: usize| {
            let h = 0.2 / n as f64;
            let mut s = ArmState {
                angle: 0.3,
                velocity: 0.0,
            };
            for _ in 0..n {
                let a = d.acceleration(s, 0.0);
                s = d.rk4_step(s, a, &TorqueProfile::held(0.0), h);
            }
            s.angle
        };
        let reference = run(1024);
        let e1 = (run(16) - reference).abs();
        let e2 = (run(32) - reference).abs();
        let order = (e1 / e2).log2();
        assert!(order > 3.7 && order < 4.3, "observed order {order}");
    }

    #[test]
    fn offset_trig_matches_libm() {
        for &d in &[0.001, -0.019, 0.0, 0.5, 0.02, -0.0200001] {
            let (s, c) = offset_sin_cos(d);
            assert!((s - d.sin()).abs() < 1e-17, "sin {d}");
            assert!((c - d.cos()).abs() < 2e-16, "cos {d}");
        }
    }

    #[test]
    fn smoothed_sign_is_a_c3_step_that_is_exact_above_the_smoothing_speed() {
        let vs = COULOMB_SMOOTHING_SPEED;
        assert_eq!(smoothed_sign(vs), 1.0);
        assert_eq!(smoothed_sign(-3.0), -1.0);
        assert_eq!(smoothed_sign(0.0), 0.0);
        // Odd and monotone on (−v_s, v_s).
        let mut last = -1.0;
        for k in -99..100 {
            let v = vs * f64::from(k) / 100.0;
            let y = smoothed_sign(v);
            assert_eq!(y, -smoothed_sign(-v));
            assert!(y > last, "not increasing at {v}");
            last = y;
        }
        // Value and first three derivatives continuous at v_s: the one-sided finite
        // differences from inside vanish like (v_s − v)^3, (…)^2, (…)^1.
        let e = 1e-3 * vs;
        let inside = |k: f64| smoothed_sign(vs - k * e);
        assert!((1.0 - inside(1.0)) < 1e-8);
        let d1 = (inside(0.0) - inside(1.0)) / e;
        assert!(d1.abs() < 1e-5, "first derivative {d1}");
        // Slope at rest 35/(16 v_s).
        let slope = smoothed_sign(1e-9) / 1e-9;
        assert!((slope - 35.0 / (16.0 * vs)).abs() < 1e-6);
    }

    #[test]
    fn loaded_arm_is_heavier() {
        let c = SimConfig::default();
        let l = ArmDynamics::loaded(&c, 0.275, 0.025);
        let u = ArmDynamics::unloaded(&c);
        let s = ArmState {
            angle: 0.0,
            velocity: 1.0,
        };
        assert!(l.acceleration(s, 10.0) < u.acceleration(s, 10.0));
        assert!(l.gravity_torque(0.0) > u.gravity_torque(0.0));
    }
}
