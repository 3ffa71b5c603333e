//! The median of the squared residuals for the robust fit's scale ([`super`]), exact and
//! mostly without a selection over all frames: among a band of candidates around a guess
//! (the last fit's median).

use wide::f64x2;

use super::passes::pair;

/// The frames that may hold the median, and their values (scratch).
#[derive(Debug, Default)]
pub(super) struct Candidates {
    /// Frame indices, ascending.
    band: Vec<u32>,
    /// Bit patterns for the selection.
    keys: Vec<u64>,
}

impl Candidates {
    pub(super) fn with_capacity(capacity: usize) -> Self {
        Candidates {
            band: Vec::with_capacity(capacity + 1),
            keys: Vec::with_capacity(capacity),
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

/// The median of `r2` (the upper one of an even count; NaN for none): among the band
/// [lo, hi] when it holds the median's rank, else among all frames. Exact whatever the
/// band.
pub(super) fn median(r2: &[f64], lo: f64, hi: f64, s: &mut Candidates) -> f64 {
    let mid = r2.len() / 2;
    let below = band(r2, lo, hi, &mut s.band);
    if below <= mid && mid < below + s.band.len() {
        s.keys.clear();
        s.keys
            .extend(s.band.iter().map(|&i| r2[i as usize].to_bits()));
        if let Some(m) = kth(&mut s.keys, mid - below) {
            return m;
        }
    }
    s.keys.clear();
    s.keys.extend(r2.iter().map(|v| v.to_bits()));
    kth(&mut s.keys, mid).unwrap_or(f64::NAN)
}
