//! The camera's frame clock during one throw (SPEC §6): frames at `phase + j·T` on the
//! camera's own clock, kept inside the observation window.
//!
//! The flight asks, step after step, for the frames inside each step. They are a run of
//! consecutive indices j, and which ones is a question of where the step's ends and the
//! window's ends fall on the grid: [`FrameClock::run_between`] answers it with a division
//! per boundary (then a step or two of exact comparisons), instead of visiting the frames
//! one by one as [`FrameClock::frames_between`] does (about 19 instructions a frame, 300
//! frames a throw: 7 % of a `paper` throw before this). Both compute the frame times
//! `phase + j·T` and compare them in the same floating-point operations, and the times
//! never decrease in j, so every condition (after the step's start and the window's start,
//! up to the step's end and the window's end) holds on a contiguous range of j: the run is
//! the same, bit for bit (tested against the iterator).

/// The camera's own clock during one throw ([`super::Camera::frame_clock`]): it hands out
/// the frame times of successive intervals of the flight, each frame once, inside the
/// observation window only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameClock {
    phase: f64,
    period: f64,
    next_index: i64,
    window_start: f64,
    window: f64,
}

impl FrameClock {
    /// Frames at `phase + j·period` from j = `next_index` on, kept inside
    /// [`window_start`, `window_start + window`] (to 1e-12 s).
    pub(super) fn new(
        phase: f64,
        period: f64,
        next_index: i64,
        window_start: f64,
        window: f64,
    ) -> Self {
        FrameClock {
            phase,
            period,
            next_index,
            window_start,
            window,
        }
    }

    /// The frame period T, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The time of frame `index`, s.
    #[inline(always)]
    fn time(&self, index: i64) -> f64 {
        self.phase + index as f64 * self.period
    }

    /// The earliest window time a frame may have (to 1e-12 s), s.
    #[inline(always)]
    fn window_open(&self) -> f64 {
        self.window_start - 1e-12
    }

    /// The latest window time a frame may have (to 1e-12 s), s.
    #[inline(always)]
    fn window_close(&self) -> f64 {
        self.window_start + self.window + 1e-12
    }

    /// Whether a frame at `t` falls inside the observation window (to 1e-12 s).
    #[inline]
    fn in_window(&self, t: f64) -> bool {
        t >= self.window_open() && t <= self.window_close()
    }

    /// The frame times in `[t0, t1]` inside the observation window, in order. Frames up to
    /// `t1` are consumed (a later call starts after them), including those skipped for
    /// lying before `t0` or outside the window.
    pub fn frames_between(&mut self, t0: f64, t1: f64) -> FramesBetween<'_> {
        FramesBetween {
            clock: self,
            t0,
            t1,
        }
    }

    /// The frames [`FrameClock::frames_between`] hands out for `[t0, t1]`, as the time of
    /// the first and their number (the others follow every period; `(NaN, 0)` when there
    /// is none), found without visiting them (module doc). Consumes the same frames.
    #[inline]
    pub fn run_between(&mut self, t0: f64, t1: f64) -> (f64, usize) {
        let first = self.next_index;
        let end = self.first_index(first, i64::MAX, t1, |t| t > t1);
        self.next_index = end;
        let (open, close) = (self.window_open(), self.window_close());
        let lower = if t0 >= open { t0 } else { open };
        let lo = self.first_index(first, end, lower, |t| t >= t0 && t >= open);
        let hi = self.first_index(lo, end, close, |t| t > close);
        if hi > lo {
            (self.time(lo), (hi - lo) as usize)
        } else {
            (f64::NAN, 0)
        }
    }

    /// The first index in `[a, b)` whose frame time satisfies `holds`, or `b`: `holds`
    /// must be false up to some time and true from it on (the frame times never decrease
    /// in the index, so its indices are a range's tail). The search starts at the index of
    /// time `near` and steps by one from there; the guess only saves steps.
    #[inline(always)]
    fn first_index(&self, a: i64, b: i64, near: f64, holds: impl Fn(f64) -> bool) -> i64 {
        // A saturating cast: NaN gives 0, ±inf the extremes; then clamped into [a, b].
        let mut j = (((near - self.phase) / self.period) as i64).clamp(a, b);
        while j > a && holds(self.time(j - 1)) {
            j -= 1;
        }
        // The guess is off by a step or two at most: take those before the general loop
        // (which the compiler vectorises, at a cost only worth a long walk).
        for _ in 0..4 {
            if j >= b || holds(self.time(j)) {
                return j;
            }
            j += 1;
        }
        while j < b && !holds(self.time(j)) {
            j += 1;
        }
        j
    }
}

/// The iterator of [`FrameClock::frames_between`].
#[derive(Debug)]
pub struct FramesBetween<'a> {
    clock: &'a mut FrameClock,
    t0: f64,
    t1: f64,
}

impl Iterator for FramesBetween<'_> {
    type Item = f64;

    #[inline]
    fn next(&mut self) -> Option<f64> {
        loop {
            let c = &mut *self.clock;
            let t = c.time(c.next_index);
            if t > self.t1 {
                return None;
            }
            c.next_index += 1;
            if t >= self.t0 && c.in_window(t) {
                return Some(t);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn a_run_is_the_frames_the_iterator_hands_out_bit_for_bit() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        for _ in 0..2000 {
            let release = rng.random::<f64>() * 0.3;
            let phase = rng.random::<f64>() * 1e-3;
            let period = 1e-3;
            let clock = FrameClock::new(
                phase,
                period,
                ((release - phase) / period).ceil() as i64,
                release + 0.01,
                0.3,
            );
            let (mut a, mut b) = (clock, clock);
            let mut t = release;
            while t < release + 0.5 {
                // Steps of every size around the frame period, and some at the grid.
                let h = match rng.random_range(0..4) {
                    0 => rng.random::<f64>() * 2e-3,
                    1 => 0.04,
                    2 => f64::from(rng.random_range(1..40)) * period,
                    _ => rng.random::<f64>() * 0.05,
                };
                let t1 = t + h;
                let frames: Vec<f64> = a.frames_between(t, t1).collect();
                let before = b.next_index;
                let (start, n) = b.run_between(t, t1);
                assert_eq!(n, frames.len(), "{t} {t1}");
                if n > 0 {
                    assert_eq!(start.to_bits(), frames[0].to_bits());
                    // The frames are consecutive on the clock, from the first's index.
                    let j0 = (before..).find(|&j| b.time(j) == start).unwrap();
                    for (k, &f) in frames.iter().enumerate() {
                        assert_eq!(f.to_bits(), b.time(j0 + k as i64).to_bits());
                    }
                }
                assert_eq!(a, b);
                t = t1;
            }
        }
    }
}
