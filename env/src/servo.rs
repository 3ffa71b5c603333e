//! The servo (SPEC §4): a "simple PD" compensator at the control rate [paper, Sec. IV-B]
//! acting on a quantised encoder, with a control delay, and the motor's torque–speed
//! envelope.
//!
//! At tick k the controller reads the encoder θ̂_k (quantised to the encoder's counts),
//! estimates the speed by the backward difference θ̂̇_k = (θ̂_k − θ̂_{k−1})/T and computes
//! τ_k = Kp(θd(t_k) − θ̂_k) + Kd(θ̇d(t_k) − θ̂̇_k). That torque acts `delay_ticks` ticks later,
//! clipped by the motor (see [`MotorEnvelope`]) and held for one tick (zero-order hold).

use std::f64::consts::TAU;

use crate::config::{MAX_DELAY_TICKS, MotorConfig, ServoConfig};
use crate::trajectory::DesiredState;

/// The motor's available torque as a function of speed \[ours\]: |τ| ≤ τmax, and while
/// motoring (τ·θ̇ > 0) the limit is τmax up to θ̇max, falling linearly to 0 at
/// `zero_torque_speed_factor`·θ̇max (back-EMF). Braking torque is always available up to τmax.
#[derive(Debug, Clone, Copy)]
pub struct MotorEnvelope {
    torque_max: f64,
    speed_max: f64,
    zero_torque_speed: f64,
}

impl MotorEnvelope {
    /// The envelope of a motor config.
    pub fn new(c: &MotorConfig) -> Self {
        MotorEnvelope {
            torque_max: c.torque_max,
            speed_max: c.speed_max,
            zero_torque_speed: c.speed_max * c.zero_torque_speed_factor,
        }
    }

    /// Torque available in the direction of `torque` at joint speed `speed`, N m.
    #[inline]
    pub fn available(&self, torque: f64, speed: f64) -> f64 {
        let motoring = torque * speed > 0.0;
        let s = speed.abs();
        if !motoring || s <= self.speed_max {
            self.torque_max
        } else if s >= self.zero_torque_speed {
            0.0
        } else {
            self.torque_max * (self.zero_torque_speed - s)
                / (self.zero_torque_speed - self.speed_max)
        }
    }

    /// The delivered torque and whether the request was clipped.
    #[inline]
    pub fn clip(&self, torque: f64, speed: f64) -> (f64, bool) {
        let limit = self.available(torque, speed);
        if torque.abs() > limit {
            (limit.copysign(torque), true)
        } else {
            (torque, false)
        }
    }
}

/// PD compensator with encoder quantisation and a control delay line.
#[derive(Debug, Clone)]
pub struct PdServo {
    kp: f64,
    kd: f64,
    inverse_period: f64,
    twice_counts_per_radian: f64,
    radians_per_count: f64,
    delay: usize,
    /// Ring buffer of computed torques; slot `head` is the oldest.
    pending: [f64; MAX_DELAY_TICKS as usize + 1],
    head: usize,
    last_reading: f64,
}

impl PdServo {
    /// A servo from its config.
    pub fn new(c: &ServoConfig) -> Self {
        PdServo {
            kp: c.kp,
            kd: c.kd,
            inverse_period: 1.0 / c.control_period,
            // Exactly twice the counts per radian (a power-of-two scaling).
            twice_counts_per_radian: 2.0 * (c.encoder_counts_per_rev as f64 / TAU),
            radians_per_count: TAU / c.encoder_counts_per_rev as f64,
            delay: c.delay_ticks as usize,
            pending: [0.0; MAX_DELAY_TICKS as usize + 1],
            head: 0,
            last_reading: 0.0,
        }
    }

    /// The encoder's reading of the true angle, rad.
    #[inline]
    pub fn quantise(&self, angle: f64) -> f64 {
        // angle · 2c is exactly twice angle · c: scaling by two rounds nowhere.
        round_half_away_of_half(angle * self.twice_counts_per_radian) * self.radians_per_count
    }

    /// Puts the servo at rest holding `angle` with `holding_torque` in every pending slot,
    /// as it would be after a long hold before the command starts.
    pub fn settle(&mut self, angle: f64, holding_torque: f64) {
        self.last_reading = self.quantise(angle);
        self.pending = [holding_torque; MAX_DELAY_TICKS as usize + 1];
        self.head = 0;
    }

    /// One control tick: reads the encoder at `measured_angle`, computes the PD torque
    /// for the desired state `d`, and returns the torque that acts during this tick
    /// (computed `delay` ticks ago).
    #[inline]
    pub fn tick(&mut self, d: &DesiredState, measured_angle: f64) -> f64 {
        let reading = self.quantise(measured_angle);
        let speed = (reading - self.last_reading) * self.inverse_period;
        self.last_reading = reading;
        let torque = self.kp * (d.angle - reading) + self.kd * (d.velocity - speed);
        if self.delay == 0 {
            return torque;
        }
        // pending holds `delay` torques, oldest at `head`.
        let acting = self.pending[self.head];
        self.pending[self.head] = torque;
        self.head += 1;
        if self.head == self.delay {
            self.head = 0;
        }
        acting
    }
}

/// `(y / 2).round()` (half away from zero) from y = 2x, without the libm call that
/// `f64::round` is on the baseline x86-64 target and without a branch on the fraction (an
/// encoder reading's fraction is as good as random from tick to tick, so a branch on it is
/// mispredicted about every other tick).
///
/// With i = trunc(y), round(x) = (i + sign i) / 2 in integers, the division truncating:
/// for y ≥ 0, floor((floor(y) + 1) / 2) = floor(x + ½), and the negative side is its
/// mirror. The arithmetic after the truncation is on integers, which leaves the tick's
/// floating-point units (where its time seems to go, `docs/site/speed.md`) two conversions
/// and two comparisons fewer than rounding x by its fraction did. |y| ≥ 2^53 means x is an
/// integer already, and NaN stays NaN.
#[inline]
fn round_half_away_of_half(y: f64) -> f64 {
    // Negated so that NaN takes this branch too, in one comparison.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(y.abs() < 9_007_199_254_740_992.0) {
        return 0.5 * y;
    }
    let i = y as i64;
    ((i + i.signum()) / 2) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x.round()` the way the servo did it before (d926d86): truncation, then a step of ±1
    /// by the fraction. The reference for the bits.
    fn round_by_fraction(x: f64) -> f64 {
        if x.is_nan() || x.abs() >= 4_503_599_627_370_496.0 {
            return x;
        }
        let t = x as i64;
        let frac = x - t as f64;
        (t + i64::from(frac >= 0.5) - i64::from(frac <= -0.5)) as f64
    }

    #[test]
    fn fast_round_equals_f64_round() {
        let cases = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            1e-300,
            -1e-300,
            0.49999999999999994,
            -0.49999999999999994,
            123456.5,
            -98765.49999,
            2_251_799_813_685_247.5,
            -2_251_799_813_685_248.5,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in cases {
            assert_eq!(round_half_away_of_half(2.0 * x), x.round(), "{x}");
        }
        assert!(round_half_away_of_half(f64::NAN).is_nan());
        let mut x = -3.7e5;
        while x < 3.7e5 {
            assert_eq!(round_half_away_of_half(2.0 * x), x.round(), "{x}");
            x += 0.123_456_7;
        }
    }

    #[test]
    fn rounding_from_twice_the_value_gives_the_former_bits() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(28);
        for _ in 0..200_000 {
            // Magnitudes from 1e-3 to 1e17 of either sign, with halves and near-halves.
            let sign = if rng.random() { 1.0 } else { -1.0 };
            let x = sign * 10f64.powf(rng.random_range(-3.0..17.0));
            let t = x.trunc();
            for x in [x, t + 0.5, t - 0.5, t + 0.499_999_999_999_9, -x] {
                let got = round_half_away_of_half(2.0 * x);
                assert_eq!(got.to_bits(), round_by_fraction(x).to_bits(), "{x:e}");
            }
        }
    }

    #[test]
    fn the_reading_is_the_nearest_count() {
        let servo = PdServo::new(&ServoConfig::default());
        let count = TAU / ServoConfig::default().encoder_counts_per_rev as f64;
        for angle in [-1.2, -0.1, 0.0, 0.3, 1.4] {
            let reading = servo.quantise(angle);
            assert!(
                (reading - angle).abs() <= 0.5 * count * (1.0 + 1e-9),
                "{angle}"
            );
            let counts = reading / count;
            assert!((counts - counts.round()).abs() < 1e-6, "{angle}: {counts}");
        }
    }

    #[test]
    fn envelope_falls_linearly_above_rated_speed() {
        let m = MotorEnvelope::new(&MotorConfig::default());
        let vmax = 4.0 * std::f64::consts::PI;
        assert_eq!(m.available(1.0, vmax), 18.0);
        assert!((m.available(1.0, 1.05 * vmax) - 9.0).abs() < 1e-9);
        assert_eq!(m.available(1.0, 1.2 * vmax), 0.0);
        // braking is not limited by back-EMF
        assert_eq!(m.available(-1.0, 1.2 * vmax), 18.0);
        assert_eq!(m.clip(30.0, 0.0), (18.0, true));
        assert_eq!(m.clip(-5.0, 0.0), (-5.0, false));
    }

    #[test]
    fn delay_line_delays_by_configured_ticks() {
        use crate::trajectory::ArmCommand;
        let cmd = ArmCommand::new(-2400.0, 184.0, -0.1);
        for delay in 0..=3u32 {
            let cfg = ServoConfig {
                delay_ticks: delay,
                ..ServoConfig::default()
            };
            let mut s = PdServo::new(&cfg);
            s.settle(-0.1, 0.5);
            // Torques computed at each tick for a fixed measurement.
            let mut computed = Vec::new();
            let mut acting = Vec::new();
            for k in 0..6 {
                let t = k as f64 * 1e-3;
                let mut probe = s.clone();
                probe.delay = 0;
                let d = cmd.desired(t);
                computed.push(probe.tick(&d, -0.1));
                acting.push(s.tick(&d, -0.1));
            }
            for k in 0..6 {
                if k < delay as usize {
                    assert_eq!(acting[k], 0.5);
                } else {
                    assert_eq!(
                        acting[k],
                        computed[k - delay as usize],
                        "delay {delay} k {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn encoder_quantises_to_counts() {
        let config = ServoConfig::default();
        let s = PdServo::new(&config);
        let q = TAU / config.encoder_counts_per_rev as f64;
        let r = s.quantise(0.123_456_789);
        assert!((r / q - (r / q).round()).abs() < 1e-6);
        assert!((r - 0.123_456_789).abs() <= q / 2.0 + 1e-15);
    }
}
