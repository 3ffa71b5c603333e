//! The frames the camera keeps during one throw ([`super`]): stored positions for the
//! robust fit and the trace, and the plain fit's sums, added frame by frame or for a run
//! of frames in closed form.

use crate::flight::HermiteSegment;

use super::fit::FitSums;
use super::robust::RobustScratch;

/// The frames kept during one throw, in a buffer allocated once (its `Clone` keeps the
/// capacity, so a cloned environment does not allocate in its step either).
#[derive(Debug, Default)]
pub struct CameraFrames {
    /// Most frames kept.
    limit: usize,
    /// Frame times since the start of the command, s.
    pub time: Vec<f64>,
    /// Measured x, m.
    pub x: Vec<f64>,
    /// Measured y, m.
    pub y: Vec<f64>,
    /// Scratch of the robust fit.
    pub(super) robust: RobustScratch,
    /// Sums of the plain fit over the kept frames (those of a run are left out for a
    /// robust fit, which sums the stored frames itself).
    pub(super) sums: FitSums,
    /// The noise [`Camera::measure`](super::Camera::measure) added to the x and y sums (sufficient-statistics
    /// sampling), for the traced frames.
    pub(super) sums_noise: Option<[[f64; 3]; 2]>,
    /// Frames kept, stored or not.
    count: usize,
    /// Whether frames added as a run are stored too (for a trace).
    store_runs: bool,
}

impl CameraFrames {
    /// A buffer for up to `capacity` frames.
    pub fn with_capacity(capacity: usize) -> Self {
        CameraFrames {
            limit: capacity,
            time: Vec::with_capacity(capacity),
            x: Vec::with_capacity(capacity),
            y: Vec::with_capacity(capacity),
            robust: RobustScratch::with_capacity(capacity),
            sums: FitSums::new(0.0),
            sums_noise: None,
            count: 0,
            store_runs: true,
        }
    }

    /// Number of kept frames (stored or, for runs, only summed).
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether no frame was kept.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Forgets all frames, keeping the allocation; the fit's sums use the time origin
    /// `reference_time` (s; best near the middle of the frames, for conditioning), and
    /// runs of frames ([`CameraFrames::add_run`]) are stored only if `store_runs`.
    pub fn clear(&mut self, reference_time: f64, store_runs: bool) {
        self.time.clear();
        self.x.clear();
        self.y.clear();
        self.sums = FitSums::new(reference_time);
        self.sums_noise = None;
        self.count = 0;
        self.store_runs = store_runs;
    }

    /// Adds a frame at time `t` (s) at (x, y) (m).
    #[inline]
    pub fn push(&mut self, t: f64, x: f64, y: f64) {
        // The buffer is sized for the whole window; a frame past it would be outside the
        // window, but guard against growing anyway.
        if self.count < self.limit {
            self.store(t, x, y);
            self.sums.add(t, x, y, 1.0);
            self.count += 1;
        }
    }

    #[inline]
    fn store(&mut self, t: f64, x: f64, y: f64) {
        self.time.push(t);
        self.x.push(x);
        self.y.push(y);
    }

    /// Adds `n` frames at the times t₀ + j·`period` (j = 0..n), whose positions are `run`
    /// at the offsets j·`period` (the flight segment shifted to the first frame), with the
    /// sums in closed form (module doc). The caller has checked that they are all in view
    /// ([`Camera::contains_run`](super::Camera::contains_run)).
    pub fn add_run(&mut self, t0: f64, period: f64, n: usize, run: &HermiteSegment) {
        let n = n.min(self.limit - self.count);
        if n == 0 {
            return;
        }
        if self.store_runs {
            self.store_run_positions(t0, period, n, run);
        }
        self.sums.add_run(t0, period, n, run.coefficients());
        self.count += n;
    }
}

impl CameraFrames {
    /// Stores the true positions of `n` frames at t₀ + j·`period` on `run` (as
    /// [`CameraFrames::add_run`] stores them, without their sums), at most as many as the
    /// buffer holds; returns the index of the first.
    pub(super) fn store_run_positions(
        &mut self,
        t0: f64,
        period: f64,
        n: usize,
        run: &HermiteSegment,
    ) -> usize {
        let start = self.time.len();
        let n = n.min(self.limit - self.count);
        // Coordinate by coordinate, which the compiler vectorises (same values as
        // `run.position`).
        let offset = |j: usize| j as f64 * period;
        self.time.extend((0..n).map(|j| t0 + offset(j)));
        self.x.extend((0..n).map(|j| run.coordinate(0, offset(j))));
        self.y.extend((0..n).map(|j| run.coordinate(1, offset(j))));
        start
    }

    /// Keeps the stored frames from `start` on for which `keep` (called in frame order with
    /// the frame's true position, which it may change) returns true, and adds them to the
    /// sums if `add_sums` (a robust fit sums its frames itself).
    pub(super) fn keep_from(
        &mut self,
        start: usize,
        add_sums: bool,
        mut keep: impl FnMut(&mut f64, &mut f64) -> bool,
    ) {
        let mut kept = start;
        for i in start..self.time.len() {
            let (mut x, mut y) = (self.x[i], self.y[i]);
            if keep(&mut x, &mut y) {
                self.time[kept] = self.time[i];
                self.x[kept] = x;
                self.y[kept] = y;
                kept += 1;
            }
        }
        self.time.truncate(kept);
        self.x.truncate(kept);
        self.y.truncate(kept);
        if add_sums {
            for i in start..kept {
                self.sums.add(self.time[i], self.x[i], self.y[i], 1.0);
            }
        }
        self.count += kept - start;
    }
}

impl Clone for CameraFrames {
    fn clone(&self) -> Self {
        let mut c = CameraFrames::with_capacity(self.limit);
        c.time.extend_from_slice(&self.time);
        c.x.extend_from_slice(&self.x);
        c.y.extend_from_slice(&self.y);
        c.robust = self.robust.clone_with_capacity(self.limit);
        c.sums = self.sums;
        c.sums_noise = self.sums_noise;
        c.count = self.count;
        c.store_runs = self.store_runs;
        c
    }
}
