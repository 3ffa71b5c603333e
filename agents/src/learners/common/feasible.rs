//! The scaled command `z = (α/4000, β/(τmax/I), θs/(π/2))` ([`command_scale`]) and the
//! feasible set F every learner's command is projected onto ([`Feasible`]): the command
//! domain with the margins of [`crate::model::ActuatorMargins`], the floor
//! [`ALPHA_FLOOR`] and the actuator rows of h_M.

use throwlab_env::ArmCommand;

use crate::model::{ActuatorMargins, ModelParams};

/// Lowest α a learner commands, rad/s³ \[ours\].
pub const ALPHA_FLOOR: f64 = -40_000.0;

/// The scale of z: (4000 rad/s³, τmax/I, π/2 rad).
pub fn command_scale(p: &ModelParams) -> [f64; 3] {
    [4000.0, p.beta_max(), std::f64::consts::FRAC_PI_2]
}

/// The feasible set F on scaled commands z (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feasible {
    scale: [f64; 3],
    /// zα lower bound.
    a_min: f64,
    /// zβ bounds.
    b_min: f64,
    b_max: f64,
    /// zα ≤ −k zβ (eq. 14 row, scaled).
    k: f64,
    /// zα ≤ a_max (α ≤ −1 margin).
    a_max: f64,
    /// zθ bounds.
    t_min: f64,
    t_max: f64,
}

impl Feasible {
    /// F for the nominal model `p` with the default margins.
    pub fn new(p: &ModelParams) -> Self {
        let m = ActuatorMargins::default();
        let scale = command_scale(p);
        // The eq. 14 row moved inwards by a relative 1e-9 [ours]: a command projected onto
        // it must not land outside by the rounding of z → command (the env's check is
        // exact, boundary included).
        let k = p.actuator_limits().speed_row_slope() * scale[1] / scale[0] * (1.0 + 1e-9);
        Feasible {
            scale,
            a_min: ALPHA_FLOOR / scale[0],
            b_min: m.beta_min / scale[1],
            b_max: 1.0,
            k,
            a_max: m.alpha_max / scale[0],
            t_min: (-std::f64::consts::FRAC_PI_2 + m.theta_s_margin) / scale[2],
            t_max: -m.theta_s_margin / scale[2],
        }
    }

    /// The scale of z.
    pub fn scale(&self) -> [f64; 3] {
        self.scale
    }

    /// z of a command.
    pub fn to_z(&self, c: &ArmCommand) -> [f64; 3] {
        [
            c.alpha / self.scale[0],
            c.beta / self.scale[1],
            c.theta_s / self.scale[2],
        ]
    }

    /// The command of z (no projection).
    pub fn to_command(&self, z: &[f64; 3]) -> ArmCommand {
        ArmCommand::new(
            z[0] * self.scale[0],
            z[1] * self.scale[1],
            z[2] * self.scale[2],
        )
    }

    fn alpha_upper(&self, zb: f64) -> f64 {
        (-self.k * zb).min(self.a_max)
    }

    /// Whether z is in F (to `tol`).
    pub fn contains(&self, z: &[f64; 3], tol: f64) -> bool {
        z.iter().all(|v| v.is_finite())
            && z[1] >= self.b_min - tol
            && z[1] <= self.b_max + tol
            && z[0] >= self.a_min - tol
            && z[0] <= self.alpha_upper(z[1]) + tol
            && z[2] >= self.t_min - tol
            && z[2] <= self.t_max + tol
    }

    /// The Euclidean projection of z onto F; a non-finite entry is replaced by `fallback`'s.
    pub fn project_or(&self, z: &[f64; 3], fallback: &[f64; 3]) -> [f64; 3] {
        let mut z = *z;
        for i in 0..3 {
            if !z[i].is_finite() {
                z[i] = fallback[i];
            }
        }
        self.project(&z)
    }

    /// The Euclidean projection of a finite z onto F (θs separately, (α, β) onto the
    /// quadrilateral of the α-, β- and eq. 14 rows). Non-finite entries go to the middle of
    /// their range.
    pub fn project(&self, z: &[f64; 3]) -> [f64; 3] {
        let fin = |v: f64, d: f64| if v.is_finite() { v.clamp(-1e6, 1e6) } else { d };
        let za = fin(z[0], 0.5 * (self.a_min - self.k));
        let zb = fin(z[1], 0.5 * (self.b_min + self.b_max));
        let zt = fin(z[2], 0.5 * (self.t_min + self.t_max)).clamp(self.t_min, self.t_max);
        let (a, b) = if self.contains(&[za, zb, self.t_max], 0.0) {
            (za, zb)
        } else {
            // Vertices of the (α, β) polygon (convex), counter-clockwise.
            let v = [
                (self.a_min, self.b_min),
                (self.alpha_upper(self.b_min), self.b_min),
                (self.alpha_upper(self.b_max), self.b_max),
                (self.a_min, self.b_max),
            ];
            let mut best = (f64::INFINITY, v[0]);
            for i in 0..4 {
                let (p, q) = (v[i], v[(i + 1) % 4]);
                let d = (q.0 - p.0, q.1 - p.1);
                let len2 = d.0 * d.0 + d.1 * d.1;
                let t = if len2 > 0.0 {
                    (((za - p.0) * d.0 + (zb - p.1) * d.1) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let c = (p.0 + t * d.0, p.1 + t * d.1);
                let dist = (c.0 - za).powi(2) + (c.1 - zb).powi(2);
                if dist < best.0 {
                    best = (dist, c);
                }
            }
            best.1
        };
        // Guard against rounding at the corners.
        let b = b.clamp(self.b_min, self.b_max);
        let a = a.clamp(self.a_min, self.alpha_upper(b));
        [a, b, zt]
    }

    /// The linear rows `a·z ≤ b` of F (for the active-set Newton step).
    pub fn rows(&self) -> [([f64; 3], f64); 7] {
        [
            ([0.0, 1.0, 0.0], self.b_max),
            ([0.0, -1.0, 0.0], -self.b_min),
            ([1.0, self.k, 0.0], 0.0),
            ([1.0, 0.0, 0.0], self.a_max),
            ([-1.0, 0.0, 0.0], -self.a_min),
            ([0.0, 0.0, 1.0], self.t_max),
            ([0.0, 0.0, -1.0], -self.t_min),
        ]
    }

    /// A valid command for z: the projection of z onto F.
    pub fn safe_command(&self, z: &[f64; 3], fallback: &[f64; 3]) -> ArmCommand {
        let p = self.project_or(z, fallback);
        let c = self.to_command(&p);
        if c.validate().is_ok() {
            c
        } else {
            // Unreachable by construction; the paper's check command as a last resort.
            ArmCommand::SPEC_CHECK
        }
    }
}
