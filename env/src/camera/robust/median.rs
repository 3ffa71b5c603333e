//! The median of the squared residuals for the robust fit's scale ([`super`]), exact and
//! mostly without a selection over all frames: among a band of candidates around a guess,
//! and after a step among the frames that can still hold it (see the parent's doc).

use wide::f64x2;

use super::passes::pair;
use super::{Coefficients, Frames};

/// The frames that may hold the median, and their values (scratch).
#[derive(Debug, Default)]
pub(super) struct Candidates {
    /// Frame indices, ascending.
    band: Vec<u32>,
    /// Their |r|² where recomputed.
    values: Vec<f64>,
    /// Bit patterns for the selection.
    keys: Vec<u64>,
    /// What `band` holds after [`median_after_step`] (`None` after [`median`]).
    nest: Option<Nest>,
}

impl Candidates {
    pub(super) fn with_capacity(capacity: usize) -> Self {
        Candidates {
            band: Vec::with_capacity(capacity + 1),
            values: Vec::with_capacity(capacity),
            keys: Vec::with_capacity(capacity),
            nest: None,
        }
    }
}

/// The frames with |r|² in `[lo, hi]` into `band` and the number below `lo`, two frames
/// at a time and without branches (the comparisons are unpredictable).
fn band(r2: &[f64], lo: f64, hi: f64, band: &mut Vec<u32>) -> usize {
    band.clear();
    band.resize(r2.len() + 1, 0);
    let (lo_v, hi_v) = (f64x2::splat(lo), f64x2::splat(hi));
    let (chunks, tail) = r2.as_chunks::<2>();
    let (mut below, mut count) = (0, 0);
    let mut put = |i: usize, inside: bool, band: &mut [u32]| {
        if let Some(slot) = band.get_mut(count) {
            *slot = i as u32;
        }
        count += usize::from(inside);
    };
    for (c, v) in chunks.iter().enumerate() {
        let v = pair(v);
        let inside = (v.simd_ge(lo_v) & v.simd_le(hi_v)).to_bitmask();
        below += v.simd_lt(lo_v).to_bitmask().count_ones() as usize;
        put(2 * c, inside & 1 != 0, band);
        put(2 * c + 1, inside & 2 != 0, band);
    }
    if let [v] = tail {
        put(r2.len() - 1, (*v >= lo) & (*v <= hi), band);
        below += usize::from(*v < lo);
    }
    band.truncate(count);
    below
}

/// The `rank`-th smallest of the non-negative values whose bit patterns are in `keys` (a
/// non-negative f64 sorts like its bits).
fn kth(keys: &mut [u64], rank: usize) -> Option<f64> {
    if rank >= keys.len() {
        return None;
    }
    let (_, key, _) = keys.select_nth_unstable(rank);
    Some(f64::from_bits(*key))
}

/// The first of `frames` whose value (in `values`, aligned) is `m`: ties go to the lowest
/// frame index, so the median frame does not depend on how the candidates were gathered.
fn frame_of(m: f64, values: impl Iterator<Item = f64>, frames: impl Iterator<Item = u32>) -> usize {
    let bits = m.to_bits();
    values
        .zip(frames)
        .find(|(v, _)| v.to_bits() == bits)
        .map_or(0, |(_, i)| i as usize)
}

/// The median (|r|², frame) of `r2`: among the band [lo, hi] when it holds the median's
/// rank, else among all frames.
pub(super) fn median(r2: &[f64], lo: f64, hi: f64, s: &mut Candidates) -> (f64, usize) {
    let mid = r2.len() / 2;
    s.nest = None;
    let below = band(r2, lo, hi, &mut s.band);
    if below <= mid && mid < below + s.band.len() {
        s.keys.clear();
        s.keys
            .extend(s.band.iter().map(|&i| r2[i as usize].to_bits()));
        if let Some(m) = kth(&mut s.keys, mid - below) {
            let values = s.band.iter().map(|&i| r2[i as usize]);
            return (m, frame_of(m, values, s.band.iter().copied()));
        }
    }
    s.keys.clear();
    s.keys.extend(r2.iter().map(|v| v.to_bits()));
    match kth(&mut s.keys, mid) {
        Some(m) => (m, frame_of(m, r2.iter().copied(), 0..r2.len() as u32)),
        None => (f64::NAN, 0),
    }
}

/// The band of frames around the median that [`median_after_step`] last used: |r| within
/// `width` of √median at the fit of then, `below` frames under it, and `shift`, the bound
/// on how far any |r| moved with the step that followed.
#[derive(Debug, Clone, Copy)]
struct Nest {
    width: f64,
    below: usize,
    shift: f64,
}

/// The median at `beta + step` from the residuals `r2` at `beta` (whose median is `m`),
/// if the band of frames that can hold it settles it: every |r| moves by at most `d`, so
/// the new median is among the frames whose |r| is within 2 d of √m. The band is taken
/// from the last one when it must contain it, else from all frames. `None` when the band
/// cannot settle it.
pub(super) fn median_after_step(
    fr: &Frames,
    beta: &Coefficients,
    r2: &[f64],
    m: f64,
    d: f64,
    s: &mut Candidates,
) -> Option<(f64, usize)> {
    let root = m.sqrt();
    let width = 2.5 * d + 1e-12 * root + 1e-300;
    let (lo_root, hi_root) = ((root - width).max(0.0), root + width);
    let (lo, hi) = (lo_root * lo_root, hi_root * hi_root);
    // The last band held every frame within its width of its centre; since then each |r|
    // and the median moved by at most its shift.
    let below = match s.nest {
        Some(n) if width + 2.0 * n.shift <= n.width * (1.0 - 1e-9) => {
            let mut below = n.below;
            s.band.retain(|&i| {
                let v = r2[i as usize];
                below += usize::from(v < lo);
                (v >= lo) & (v <= hi)
            });
            below
        }
        _ => band(r2, lo, hi, &mut s.band),
    };
    s.nest = Some(Nest {
        width,
        below,
        shift: d,
    });
    let mid = r2.len() / 2;
    if mid < below || mid >= below + s.band.len() {
        return None;
    }
    s.values.clear();
    s.values.extend(s.band.iter().map(|&i| {
        let (dx, dy) = fr.residual(beta, i as usize);
        dx * dx + dy * dy
    }));
    s.keys.clear();
    s.keys.extend(s.values.iter().map(|v| v.to_bits()));
    let m_new = kth(&mut s.keys, mid - below)?;
    // Frames below the band stay below (lo_root + d)², those above stay above
    // (hi_root − d)²: then the band's pick is the median (margins for rounding).
    let (lo_max, hi_min) = (lo_root + 1.000_001 * d, hi_root - 1.000_001 * d);
    let certain =
        (lo_root == 0.0 || lo_max * lo_max < m_new) && hi_min > 0.0 && m_new < hi_min * hi_min;
    certain.then(|| {
        (
            m_new,
            frame_of(m_new, s.values.iter().copied(), s.band.iter().copied()),
        )
    })
}
