//! The object's flight after the release (SPEC §6): gravity plus quadratic drag relative to
//! the (possibly windy) air,
//!
//! ```text
//! ẍ = −k |v − w| (v − w),   w = (wind, 0),   k = ½ ρ C_d A / m
//! ```
//!
//! integrated by fixed-step RK4, with positions between steps (at the camera's frame
//! times) by cubic Hermite interpolation (hand-written for the same reason as the arm's: it sits in
//! the allocation-free hot loop). The true apex is where v_y changes sign, located inside
//! the step by Newton's method on v_y (not the nearest sample); it is kept for analysis and
//! never shown to a learner.

/// Position and velocity of the object.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyState {
    /// (x, y), m.
    pub position: [f64; 2],
    /// (vx, vy), m/s.
    pub velocity: [f64; 2],
}

impl BodyState {
    /// Whether all components are finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .all(|v| v.is_finite())
    }
}

/// The forces on the flying object.
#[derive(Debug, Clone, Copy)]
pub struct Ballistics {
    gravity: f64,
    drag: f64,
    wind: f64,
}

impl Ballistics {
    /// Gravity g (m/s²), drag constant k (1/m) and horizontal wind (m/s).
    pub fn new(gravity: f64, drag: f64, wind: f64) -> Self {
        Ballistics {
            gravity,
            drag,
            wind,
        }
    }

    /// Acceleration at velocity `v`, m/s².
    #[inline]
    pub fn acceleration(&self, v: [f64; 2]) -> [f64; 2] {
        if self.drag == 0.0 {
            return [0.0, -self.gravity];
        }
        let rx = v[0] - self.wind;
        let ry = v[1];
        let s = self.drag * (rx * rx + ry * ry).sqrt();
        [-s * rx, -self.gravity - s * ry]
    }

    /// One RK4 step of length `h`.
    #[inline]
    pub fn rk4_step(&self, s: BodyState, h: f64) -> BodyState {
        let [x, y] = s.position;
        let [vx, vy] = s.velocity;
        let a1 = self.acceleration([vx, vy]);
        let v2 = [vx + 0.5 * h * a1[0], vy + 0.5 * h * a1[1]];
        let a2 = self.acceleration(v2);
        let v3 = [vx + 0.5 * h * a2[0], vy + 0.5 * h * a2[1]];
        let a3 = self.acceleration(v3);
        let v4 = [vx + h * a3[0], vy + h * a3[1]];
        let a4 = self.acceleration(v4);
        let sixth = h * (1.0 / 6.0);
        BodyState {
            position: [
                x + sixth * (vx + 2.0 * v2[0] + 2.0 * v3[0] + v4[0]),
                y + sixth * (vy + 2.0 * v2[1] + 2.0 * v3[1] + v4[1]),
            ],
            velocity: [
                vx + sixth * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0]),
                vy + sixth * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1]),
            ],
        }
    }

    /// The position at offset τ ∈ [0, h] of a step from `a` to `b` of length `h`, by cubic
    /// Hermite interpolation of positions and velocities.
    #[inline]
    pub fn interpolate(a: &BodyState, b: &BodyState, h: f64, tau: f64) -> [f64; 2] {
        HermiteSegment::new(a, b, h).position(tau)
    }

    /// Given `start` with v_y > 0 and a step of length `h` after which v_y ≤ 0, the offset
    /// τ ∈ [0, h] at which v_y = 0 and the state there (the apex).
    pub fn apex_within(&self, start: BodyState, end: BodyState, h: f64) -> (f64, BodyState) {
        let vy0 = start.velocity[1];
        let vy1 = end.velocity[1];
        let mut tau = (h * vy0 / (vy0 - vy1)).clamp(0.0, h);
        let mut s = self.rk4_step(start, tau);
        for _ in 0..4 {
            let ay = self.acceleration(s.velocity)[1];
            if ay == 0.0 || !ay.is_finite() {
                break;
            }
            let next = (tau - s.velocity[1] / ay).clamp(0.0, h);
            if (next - tau).abs() < 1e-15 {
                break;
            }
            tau = next;
            s = self.rk4_step(start, tau);
        }
        (tau, s)
    }
}

/// The cubic Hermite interpolant of one flight step in the power basis,
/// p(τ) = p₀ + v₀ τ + c₂ τ² + c₃ τ³ per axis, so that a camera frame costs three
/// multiply-adds per axis (the two axes side by side, one pair per power).
#[derive(Debug, Clone, Copy)]
pub struct HermiteSegment {
    coefficients: [[f64; 2]; 4],
}

impl HermiteSegment {
    /// The interpolant of a step of length `h` from `a` to `b`.
    #[inline]
    pub fn new(a: &BodyState, b: &BodyState, h: f64) -> Self {
        let inv_h = 1.0 / h;
        let axis = |i: usize| {
            let slope = (b.position[i] - a.position[i]) * inv_h;
            let (v0, v1) = (a.velocity[i], b.velocity[i]);
            [
                a.position[i],
                v0,
                (3.0 * slope - 2.0 * v0 - v1) * inv_h,
                (v0 + v1 - 2.0 * slope) * inv_h * inv_h,
            ]
        };
        let (x, y) = (axis(0), axis(1));
        HermiteSegment {
            coefficients: std::array::from_fn(|m| [x[m], y[m]]),
        }
    }

    /// The same cubic with its origin moved to τ₀ (Taylor shift), as a function of
    /// u = τ − τ₀: q₀ = p(τ₀), q₁ = p′(τ₀), q₂ = p″(τ₀)/2, q₃ = c₃.
    pub fn shifted(&self, tau0: f64) -> Self {
        let c = &self.coefficients;
        let t = tau0;
        let mut q = [[0.0; 2]; 4];
        for i in 0..2 {
            q[0][i] = c[0][i] + t * (c[1][i] + t * (c[2][i] + t * c[3][i]));
            q[1][i] = c[1][i] + t * (2.0 * c[2][i] + 3.0 * t * c[3][i]);
            q[2][i] = c[2][i] + 3.0 * t * c[3][i];
            q[3][i] = c[3][i];
        }
        HermiteSegment { coefficients: q }
    }

    /// The power-basis coefficients, `[power][axis]`.
    pub fn coefficients(&self) -> &[[f64; 2]; 4] {
        &self.coefficients
    }

    /// The position at offset τ from the step's start.
    #[inline]
    pub fn position(&self, tau: f64) -> [f64; 2] {
        std::array::from_fn(|i| self.coordinate(i, tau))
    }

    /// [`HermiteSegment::position`]'s coordinate `axis` (0: x, 1: y) alone.
    #[inline(always)]
    pub fn coordinate(&self, axis: usize, tau: f64) -> f64 {
        let c = &self.coefficients;
        c[0][axis] + tau * (c[1][axis] + tau * (c[2][axis] + tau * c[3][axis]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_free_flight_is_exact_parabola_and_apex_is_located() {
        let b = Ballistics::new(9.81, 0.0, 0.0);
        let s0 = BodyState {
            position: [0.1, 0.2],
            velocity: [-0.5, 2.0],
        };
        let h = 0.001;
        let mut s = s0;
        let mut t = 0.0;
        loop {
            let n = b.rk4_step(s, h);
            if n.velocity[1] <= 0.0 {
                let (tau, apex) = b.apex_within(s, n, h);
                let ta = 2.0 / 9.81;
                assert!((t + tau - ta).abs() < 1e-12);
                assert!((apex.position[1] - (0.2 + 4.0 / (2.0 * 9.81))).abs() < 1e-12);
                assert!((apex.position[0] - (0.1 - 0.5 * ta)).abs() < 1e-12);
                break;
            }
            s = n;
            t += h;
        }
    }

    #[test]
    fn hermite_interpolation_matches_fine_integration() {
        let b = Ballistics::new(9.81, 0.011, 1.0);
        let s0 = BodyState {
            position: [0.1, 0.2],
            velocity: [-0.5, 2.0],
        };
        // At the default 40 ms step, against RK4 straight to each offset: the interpolation
        // error is about 1e-8 m (it scales as h⁴: 1e-11 m at the former 5 ms).
        let h = 0.04;
        let end = b.rk4_step(s0, h);
        let p0 = Ballistics::interpolate(&s0, &end, h, 0.0);
        let p1 = Ballistics::interpolate(&s0, &end, h, h);
        assert!((p0[0] - s0.position[0]).abs() < 1e-15 && (p1[1] - end.position[1]).abs() < 1e-15);
        for k in 1..8 {
            let tau = h * f64::from(k) / 8.0;
            let fine = b.rk4_step(s0, tau).position;
            let p = Ballistics::interpolate(&s0, &end, h, tau);
            assert!(
                (p[0] - fine[0]).abs() < 2e-8 && (p[1] - fine[1]).abs() < 2e-8,
                "{p:?} {fine:?}"
            );
        }
    }

    #[test]
    fn drag_lowers_the_apex_and_wind_pushes_downwind() {
        let s0 = BodyState {
            position: [0.0, 0.0],
            velocity: [0.0, 3.0],
        };
        let apex = |b: &Ballistics| {
            let mut s = s0;
            loop {
                let n = b.rk4_step(s, 0.001);
                if n.velocity[1] <= 0.0 {
                    return b.apex_within(s, n, 0.001).1.position;
                }
                s = n;
            }
        };
        let free = apex(&Ballistics::new(9.81, 0.0, 0.0));
        let drag = apex(&Ballistics::new(9.81, 0.011, 0.0));
        let windy = apex(&Ballistics::new(9.81, 0.011, 2.0));
        assert!(drag[1] < free[1]);
        assert!(windy[0] > 0.0);
    }
}
