//! Contact and release: where the object leaves the arm (SPEC §5) [paper, eq. 10].
//!
//! The object is a point mass at (r_c, h_c) in the arm frame (r_c along the arm from the
//! axis, h_c above the arm surface), held from outside by the wall at the tip and from
//! below by the arm surface. Per unit mass, the arm surface must push along the arm's
//! normal with
//!
//! ```text
//! n(t) = r_c θ̈ − h_c θ̇² + g cos θ
//! ```
//!
//! and the wall must push inwards along the arm with
//!
//! ```text
//! w(t) = r_c θ̇² + h_c θ̈ − g sin θ
//! ```
//!
//! where θ̈ is the arm's *actual* acceleration. The wall's friction μ w can hold the object
//! against a negative normal force, so the object stays on the arm while
//!
//! ```text
//! h(t) = n(t) + μ w(t) > 0                                    [paper, eq. 10]
//! ```
//!
//! and leaves it at the **first** instant h(t) ≤ 0. With h_c = 0 and r_c = l these are the
//! paper's terms and h is its h_T. If w < 0 while the object is on the arm, the wall no
//! longer holds it: it slides away along the arm and the throw fails as `Slipped`.
//!
//! The release instant is located inside an integration substep by a bracketing root
//! finder ([`locate_first_root`], the Illinois variant of regula falsi with a bisection
//! guard), to a tolerance of 1e-10 s by default. It is written by hand because it runs
//! inside the allocation-free step and needs nothing a root-finding crate adds.

/// Forces per unit mass the arm must supply to keep the object in place, m/s².
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForces {
    /// n: along the arm's normal (positive pushes the object up off the surface).
    pub normal: f64,
    /// w: from the wall, inwards along the arm (positive presses the object on the wall).
    pub wall: f64,
}

impl ContactForces {
    /// n and w for the arm's angle, speed and acceleration with the object centre at
    /// (r_c, h_c).
    #[inline]
    pub fn new(
        angle_sin: f64,
        angle_cos: f64,
        velocity: f64,
        acceleration: f64,
        center_radius: f64,
        center_height: f64,
        gravity: f64,
    ) -> Self {
        let v2 = velocity * velocity;
        ContactForces {
            normal: center_radius * acceleration - center_height * v2 + gravity * angle_cos,
            wall: center_radius * v2 + center_height * acceleration - gravity * angle_sin,
        }
    }

    /// The throwing condition h = n + μ w [paper, eq. 10]; the object leaves at h ≤ 0.
    #[inline]
    pub fn throwing_condition(&self, mu: f64) -> f64 {
        self.normal + mu * self.wall
    }
}

/// What a [`ContactWatch`] sees at one instant while the object is on the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactCheck {
    /// h > 0, w ≥ 0 and the arm inside its stops: the object stays.
    OnArm,
    /// h ≤ 0: the throwing condition holds; the release instant is the first root of h
    /// before this instant ([`locate_first_root`]), where [`ContactWatch::leave`] decides
    /// between a release and a slip.
    ThrowingCondition,
    /// w < 0 with h > 0: the wall no longer holds the object, which slides off (SPEC §5).
    Slipped,
    /// The arm reached a hard stop with the object on it (SPEC §5).
    JointLimit,
}

/// How the object's time on the arm ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactOutcome {
    /// The object left the arm at the first root of h with w ≥ 0: a throw.
    Released(ReleaseState),
    /// The wall force was negative where the object left: `Slipped`.
    Slipped,
    /// The arm hit a hard stop first: `JointLimit`.
    JointLimit,
}

/// The contact of one throw: the object at (r_c, h_c) with this throw's μ, and the
/// joint's hard stops. Both arm paths (the PD servo and the `ideal` arm) ask it the same
/// questions in the same order, so the release condition lives here only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactWatch {
    /// Object centre r_c along the arm from the axis, m.
    pub center_radius: f64,
    /// Object centre h_c above the arm surface, m.
    pub center_height: f64,
    /// This throw's wall friction coefficient μ.
    pub friction_coefficient: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
    /// Lower hard stop of the joint, rad.
    pub lower_stop: f64,
    /// Upper hard stop of the joint, rad.
    pub upper_stop: f64,
}

impl ContactWatch {
    /// n and w for the arm's angle (as sin, cos), speed and acceleration.
    #[inline]
    pub fn forces(&self, sin: f64, cos: f64, velocity: f64, acceleration: f64) -> ContactForces {
        ContactForces::new(
            sin,
            cos,
            velocity,
            acceleration,
            self.center_radius,
            self.center_height,
            self.gravity,
        )
    }

    /// The throwing condition h = n + μ w [paper, eq. 10], m/s².
    #[inline]
    pub fn condition(&self, sin: f64, cos: f64, velocity: f64, acceleration: f64) -> f64 {
        self.forces(sin, cos, velocity, acceleration)
            .throwing_condition(self.friction_coefficient)
    }

    /// Checks one instant, in the order of SPEC §5: the throwing condition first (a
    /// release inside the step wins over a slip at its end), then the wall, then the stops.
    /// Returns the check and h at this instant.
    #[inline]
    pub fn check(
        &self,
        angle: f64,
        sin: f64,
        cos: f64,
        velocity: f64,
        acceleration: f64,
    ) -> (ContactCheck, f64) {
        let f = self.forces(sin, cos, velocity, acceleration);
        let h = f.throwing_condition(self.friction_coefficient);
        let check = if h <= 0.0 {
            ContactCheck::ThrowingCondition
        } else if f.wall < 0.0 {
            ContactCheck::Slipped
        } else if angle <= self.lower_stop || angle >= self.upper_stop {
            ContactCheck::JointLimit
        } else {
            ContactCheck::OnArm
        };
        (check, h)
    }

    /// The object leaves the arm at `time` with the arm's state there (the angle also as
    /// its sin and cos): released with its point's position and velocity, or slipped when
    /// the wall pulls (w < 0).
    pub fn leave(
        &self,
        time: f64,
        angle: f64,
        (sin, cos): (f64, f64),
        velocity: f64,
        acceleration: f64,
    ) -> ContactOutcome {
        if self.forces(sin, cos, velocity, acceleration).wall < 0.0 {
            ContactOutcome::Slipped
        } else {
            ContactOutcome::Released(ReleaseState::new(
                time,
                angle,
                velocity,
                acceleration,
                self.center_radius,
                self.center_height,
            ))
        }
    }
}

/// The arm and object at the release instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ReleaseState {
    /// Release time since the start of the command, s.
    pub time: f64,
    /// Arm angle θt, rad.
    pub angle: f64,
    /// Arm speed θ̇t, rad/s.
    pub angular_velocity: f64,
    /// Arm acceleration θ̈t, rad/s².
    pub angular_acceleration: f64,
    /// Object position (x, y), m.
    pub position: [f64; 2],
    /// Object velocity (vx, vy), m/s.
    pub velocity: [f64; 2],
}

impl ReleaseState {
    /// The object's position and velocity for the arm state, with the object centre at
    /// (r_c, h_c) in the arm frame.
    pub fn new(
        time: f64,
        angle: f64,
        angular_velocity: f64,
        angular_acceleration: f64,
        center_radius: f64,
        center_height: f64,
    ) -> Self {
        let (s, c) = angle.sin_cos();
        // Position r_c e_r + h_c e_n with e_r = (cos, sin), e_n = (−sin, cos); the velocity
        // is θ̇ times its derivative in θ.
        let position = [
            center_radius * c - center_height * s,
            center_radius * s + center_height * c,
        ];
        let velocity = [
            angular_velocity * (-center_radius * s - center_height * c),
            angular_velocity * (center_radius * c - center_height * s),
        ];
        ReleaseState {
            time,
            angle,
            angular_velocity,
            angular_acceleration,
            position,
            velocity,
        }
    }

    /// Object speed at release, m/s.
    pub fn speed(&self) -> f64 {
        self.velocity[0].hypot(self.velocity[1])
    }
}

/// The first root of `f` in `[a, b]`, given `fa = f(a) > 0` and `fb = f(b) ≤ 0`, to within
/// `tol` in the argument. Returns the point where `f ≤ 0` of the final bracket (the object
/// is released at the first instant the condition holds), so `f(result) ≤ 0` whenever
/// `f` is evaluated consistently.
pub fn locate_first_root(
    mut f: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tol: f64,
) -> f64 {
    // Illinois: regula falsi that halves the stale end's value when the same end is kept
    // twice, which restores superlinear convergence. Every third iteration without the
    // bracket halving we bisect, so the width always shrinks geometrically.
    let mut side = 0i8;
    let mut width = b - a;
    let mut since_halving = 0;
    for _ in 0..200 {
        if b - a <= tol || fb == 0.0 {
            break;
        }
        let x = if since_halving >= 3 || !(fa - fb).is_normal() {
            since_halving = 0;
            0.5 * (a + b)
        } else {
            let x = b - fb * (b - a) / (fb - fa);
            if x > a && x < b { x } else { 0.5 * (a + b) }
        };
        let fx = f(x);
        if !fx.is_finite() {
            // Physics went bad inside the bracket: keep the known released end.
            break;
        }
        if fx > 0.0 {
            a = x;
            fa = fx;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            b = x;
            fb = fx;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if b - a <= 0.5 * width {
            width = b - a;
            since_halving = 0;
        } else {
            since_halving += 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forces_reduce_to_paper_terms() {
        // h_c = 0, r_c = l: h = l θ̈ + g cos θ + μ(l θ̇² − g sin θ), the SPEC §9 check value.
        let (t, v, a) = (0.387_35_f64, 6.65, -44.0);
        let f = ContactForces::new(t.sin(), t.cos(), v, a, 0.3, 0.0, 9.81);
        let h = f.throwing_condition(0.3);
        assert!((h + 1.2484).abs() < 2e-3, "h = {h}");
    }

    #[test]
    fn root_finder_hits_tolerance_and_stays_on_released_side() {
        let f = |x: f64| (1.0 - x).powi(3) + 0.1 * (0.7 - x);
        let root = {
            // reference by plain bisection
            let (mut a, mut b) = (0.0, 2.0);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if f(m) > 0.0 { a = m } else { b = m }
            }
            b
        };
        let mut calls = 0;
        let r = locate_first_root(
            |x| {
                calls += 1;
                f(x)
            },
            0.0,
            2.0,
            f(0.0),
            f(2.0),
            1e-12,
        );
        assert!((r - root).abs() < 1e-12);
        assert!(f(r) <= 0.0);
        assert!(calls < 60, "{calls} evaluations");
    }

    #[test]
    fn release_velocity_is_tangential() {
        let r = ReleaseState::new(0.1, 0.4, 6.0, -40.0, 0.3, 0.0);
        let dot = r.position[0] * r.velocity[0] + r.position[1] * r.velocity[1];
        assert!(dot.abs() < 1e-12);
        assert!((r.speed() - 1.8).abs() < 1e-12);
    }
}
