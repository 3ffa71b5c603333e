//! Statistics over seeds the way `rliable` computes them (SPEC §11; Agarwal et al., "Deep
//! reinforcement learning at the edge of the statistical precipice", 2021): the
//! interquartile mean (IQM), percentile stratified-bootstrap 95 % confidence intervals,
//! the probability of improvement and performance profiles.
//!
//! Written by hand: no maintained Rust crate implements rliable's stratified bootstrap
//! (resampling runs within each task independently, then aggregating over all tasks).
//! `bindings/tests/test_stats_rliable.py` checks these numbers against the `rliable`
//! Python package on the same episodes.
//!
//! * **IQM** ([`iqm`], [`pooled_iqm`]): `scipy.stats.trim_mean(x, 0.25)` of all scores
//!   pooled (rliable's `aggregate_iqm` over a runs × tasks matrix): sort, drop
//!   `floor(n / 4)` scores from each end, mean of the rest.
//! * **Mean** ([`pooled_mean`], [`mean_ci`]): rliable's `aggregate_mean`, with the same
//!   bootstrap; for scores bunched at a censoring value, where the IQM is that value.
//! * **Stratified bootstrap** ([`iqm_ci`]): rliable's `StratifiedBootstrap` with
//!   `task_bootstrap = False` and the `percentile` method: each resample draws, in every
//!   stratum (task) independently, as many runs with replacement as the stratum has,
//!   and takes the pooled IQM; the interval is the 2.5 and 97.5 percentiles (linear
//!   interpolation, numpy's default) of [`BOOTSTRAP_RESAMPLES`] resamples. For one
//!   leaderboard cell the single stratum is its seeds; for the overall table the strata
//!   are a learner's (scenario, preset, segment) cells. Strata may differ in size (rliable
//!   needs a rectangular matrix; with equal sizes the two agree).
//! * **Determinism**: the generator is [`Xoshiro256PlusPlus`] seeded with
//!   [`BOOTSTRAP_SEED`] xor a hash of a caller's label and of the scores
//!   ([`seed_of`]): the same episodes give the same interval bit for bit, on any thread
//!   count. A resample allocates nothing: it counts draws per sorted score in one reused
//!   buffer, and the trimmed mean is one pass over those counts (no sort per resample).
//!   A draw among m runs is `(32 random bits · m) >> 32` (Lemire's multiply-shift without
//!   rejection: each run's probability is off by less than m / 2³², 10⁻⁸ for 32 seeds).
//! * **Probability of improvement** ([`probability_of_improvement`]): rliable's average
//!   over tasks of the Mann–Whitney U statistic over `n·m`, ties counting ½. rliable reads
//!   "improvement" as the larger score; for errors and throws to ε smaller is better, so
//!   [`Better::Lower`] counts `x < y` (rliable's number on the negated scores).
//! * **Performance profile** ([`performance_profile`]): the share of scores ≤ τ (for
//!   errors; rliable's score distribution is the share > τ of higher-is-better scores).

use rand::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Resamples of every bootstrap interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Coverage of the intervals.
pub const CONFIDENCE: f64 = 0.95;

/// Base seed of the bootstrap generators (xor [`seed_of`]'s hash).
pub const BOOTSTRAP_SEED: u64 = 0x7468_726f_776c_6162;

/// The interquartile mean of `values`: `scipy.stats.trim_mean(values, 0.25)` (NaN if
/// empty).
pub fn iqm(values: &[f64]) -> f64 {
    pooled_iqm(&[values])
}

/// The IQM of all scores of all strata pooled (rliable's `aggregate_iqm` of a runs × tasks
/// matrix); NaN without scores.
pub fn pooled_iqm(strata: &[&[f64]]) -> f64 {
    pooled(strata, Aggregate::Iqm)
}

/// The mean of all scores of all strata pooled (rliable's `aggregate_mean`); NaN without
/// scores.
pub fn pooled_mean(strata: &[&[f64]]) -> f64 {
    pooled(strata, Aggregate::Mean)
}

/// rliable's two point estimates over a pooled runs × tasks matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Aggregate {
    /// Interquartile mean: `floor(n / 4)` scores dropped from each end.
    Iqm,
    /// Mean of every score.
    Mean,
}

impl Aggregate {
    /// Scores dropped from each end of `n` sorted ones.
    fn cut(self, n: usize) -> usize {
        match self {
            Aggregate::Iqm => n / 4,
            Aggregate::Mean => 0,
        }
    }
}

fn pooled(strata: &[&[f64]], aggregate: Aggregate) -> f64 {
    let mut all: Vec<f64> = strata.iter().flat_map(|s| s.iter().copied()).collect();
    all.sort_by(f64::total_cmp);
    let n = all.len();
    if n == 0 {
        return f64::NAN;
    }
    let cut = aggregate.cut(n);
    let kept = &all[cut..n - cut];
    kept.iter().sum::<f64>() / kept.len() as f64
}

/// Whether a larger or a smaller score is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Better {
    /// Larger is better (rliable's convention).
    Higher,
    /// Smaller is better (errors, throws to ε).
    Lower,
}

/// The seed of the bootstrap of `strata` under `label`: [`BOOTSTRAP_SEED`] xor an FNV-1a
/// hash of the label and of every score's bits, stratum by stratum.
pub fn seed_of(label: &str, strata: &[&[f64]]) -> u64 {
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(PRIME);
        }
    };
    eat(label.as_bytes());
    for s in strata {
        eat(&(s.len() as u64).to_le_bytes());
        for v in *s {
            eat(&v.to_bits().to_le_bytes());
        }
    }
    BOOTSTRAP_SEED ^ h
}

/// The 95 % percentile stratified-bootstrap interval `[lo, hi]` of the pooled IQM of
/// `strata` ([`BOOTSTRAP_RESAMPLES`] resamples, generator seeded with `seed`); empty strata
/// are ignored, and without scores the interval is `[NaN, NaN]`.
pub fn iqm_ci(strata: &[&[f64]], seed: u64) -> [f64; 2] {
    iqm_ci_with(strata, seed, BOOTSTRAP_RESAMPLES)
}

/// [`iqm_ci`] with `resamples` resamples.
pub fn iqm_ci_with(strata: &[&[f64]], seed: u64, resamples: usize) -> [f64; 2] {
    bootstrap_ci(strata, seed, resamples, Aggregate::Iqm)
}

/// [`iqm_ci`] of the pooled mean ([`pooled_mean`]) instead of the IQM.
pub fn mean_ci(strata: &[&[f64]], seed: u64) -> [f64; 2] {
    mean_ci_with(strata, seed, BOOTSTRAP_RESAMPLES)
}

/// [`mean_ci`] with `resamples` resamples.
pub fn mean_ci_with(strata: &[&[f64]], seed: u64, resamples: usize) -> [f64; 2] {
    bootstrap_ci(strata, seed, resamples, Aggregate::Mean)
}

fn bootstrap_ci(strata: &[&[f64]], seed: u64, resamples: usize, aggregate: Aggregate) -> [f64; 2] {
    // Every score once, sorted, with its stratum; per stratum the sorted positions.
    let mut tagged: Vec<(f64, usize)> = strata
        .iter()
        .enumerate()
        .flat_map(|(k, s)| s.iter().map(move |&v| (v, k)))
        .collect();
    let n = tagged.len();
    if n == 0 || resamples == 0 {
        return [f64::NAN; 2];
    }
    tagged.sort_by(|a, b| a.0.total_cmp(&b.0));
    let sorted: Vec<f64> = tagged.iter().map(|t| t.0).collect();
    let mut positions: Vec<Vec<u32>> = vec![Vec::new(); strata.len()];
    for (pos, &(_, k)) in tagged.iter().enumerate() {
        positions[k].push(pos as u32);
    }
    positions.retain(|p| !p.is_empty());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut counts = vec![0u32; n];
    let cut = aggregate.cut(n);
    let (lo, hi) = (cut, n - cut);
    let mut estimates: Vec<f64> = (0..resamples)
        .map(|_| {
            counts.fill(0);
            for p in &positions {
                let m = p.len() as u64;
                let mut draw = |bits: u64| counts[p[((bits * m) >> 32) as usize] as usize] += 1;
                // Two draws from each 64 random bits.
                for _ in 0..m / 2 {
                    let r = rng.next_u64();
                    draw(r & 0xffff_ffff);
                    draw(r >> 32);
                }
                if m % 2 == 1 {
                    draw(rng.next_u64() >> 32);
                }
            }
            trimmed_mean_of_counts(&sorted, &counts, lo, hi)
        })
        .collect();
    estimates.sort_by(f64::total_cmp);
    let tail = (1.0 - CONFIDENCE) / 2.0;
    [
        sorted_quantile(&estimates, tail),
        sorted_quantile(&estimates, 1.0 - tail),
    ]
}

/// Linear-interpolation quantile of ascending `v` (numpy's default `percentile`).
fn sorted_quantile(v: &[f64], q: f64) -> f64 {
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// The mean of the ranks `lo..hi` of the multiset that holds `counts[i]` copies of
/// `sorted[i]` (`sorted` ascending).
fn trimmed_mean_of_counts(sorted: &[f64], counts: &[u32], lo: usize, hi: usize) -> f64 {
    // Branch-free: each score adds its copies that fall in ranks lo..hi.
    let mut rank = 0usize;
    let mut sum = 0.0;
    for (&v, &c) in sorted.iter().zip(counts) {
        let end = rank + c as usize;
        let kept = end.min(hi).saturating_sub(rank.max(lo));
        sum += v * kept as f64;
        rank = end;
    }
    sum / (hi - lo) as f64
}

/// P(X better than Y) on one task: the Mann–Whitney U statistic of `x` against `y` over
/// `x.len() · y.len()`, ties counting ½ (NaN if either is empty).
pub fn prob_better(x: &[f64], y: &[f64], better: Better) -> f64 {
    if x.is_empty() || y.is_empty() {
        return f64::NAN;
    }
    let mut u = 0.0;
    for &a in x {
        for &b in y {
            let wins = match better {
                Better::Higher => a > b,
                Better::Lower => a < b,
            };
            if wins {
                u += 1.0;
            } else if a == b {
                u += 0.5;
            }
        }
    }
    u / (x.len() * y.len()) as f64
}

/// rliable's `probability_of_improvement`: the mean over tasks of [`prob_better`] of
/// `x[k]` against `y[k]`; tasks where either side has no score are left out (NaN if none
/// is left).
pub fn probability_of_improvement(x: &[&[f64]], y: &[&[f64]], better: Better) -> f64 {
    let per_task: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| prob_better(a, b, better))
        .filter(|p| !p.is_nan())
        .collect();
    if per_task.is_empty() {
        return f64::NAN;
    }
    per_task.iter().sum::<f64>() / per_task.len() as f64
}

/// Performance profile: for each τ of `taus`, the share of `values` that are ≤ τ (NaN
/// without values).
pub fn performance_profile(values: &[f64], taus: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    taus.iter()
        .map(|&t| v.partition_point(|&x| x <= t) as f64 / v.len() as f64)
        .collect()
}

/// `n` values of τ spaced evenly in log from `lo` to `hi` (both included).
pub fn log_taus(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|i| (a + (b - a) * i as f64 / (n.max(2) - 1) as f64).exp())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iqm_matches_scipy_trim_mean() {
        // trim_mean cuts int(0.25 n) from each end of the sorted values.
        // n = 4: cut 1, mean(2, 3) = 2.5.
        assert_eq!(iqm(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        // n = 3: cut 0, plain mean.
        assert_eq!(iqm(&[1.0, 2.0, 9.0]), 4.0);
        // n = 10 (0..9 and an outlier): cut 2, mean of 2..=7 = 4.5.
        assert_eq!(
            iqm(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 1e9]),
            4.5
        );
        // n = 7: cut 1, mean(2, 3, 5, 8, 13) = 6.2.
        assert!((iqm(&[13.0, 1.0, 21.0, 2.0, 3.0, 5.0, 8.0]) - 6.2).abs() < 1e-12);
        assert!(iqm(&[]).is_nan());
        // Pooled over strata: the same as one array.
        assert_eq!(
            pooled_iqm(&[&[4.0, 1.0], &[3.0, 2.0]]),
            iqm(&[4.0, 1.0, 3.0, 2.0])
        );
    }

    fn sample(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n)
            .map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 10.0)
            .collect()
    }

    #[test]
    fn bootstrap_is_deterministic_contains_the_estimate_and_narrows() {
        let x = sample(16, 1);
        let s = seed_of("test", &[&x]);
        let a = iqm_ci(&[&x], s);
        let b = iqm_ci(&[&x], s);
        assert_eq!(a[0].to_bits(), b[0].to_bits());
        assert_eq!(a[1].to_bits(), b[1].to_bits());
        let point = iqm(&x);
        assert!(a[0] <= point && point <= a[1], "{a:?} {point}");
        // Bit for bit on any thread count.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let par: Vec<[f64; 2]> = pool.install(|| {
            use rayon::prelude::*;
            (0..4).into_par_iter().map(|_| iqm_ci(&[&x], s)).collect()
        });
        assert!(par.iter().all(|c| c == &a));
        // More seeds, narrower interval.
        let many = sample(256, 2);
        let wide = iqm_ci(&[&many[..16]], 7);
        let narrow = iqm_ci(&[&many], 7);
        assert!(
            narrow[1] - narrow[0] < 0.6 * (wide[1] - wide[0]),
            "{wide:?} {narrow:?}"
        );
        // Stratified: a constant stratum adds no width; the interval contains the pooled IQM.
        let c = [5.0; 16];
        let both = iqm_ci(&[&x, &c], 3);
        let p = pooled_iqm(&[&x, &c]);
        assert!(both[0] <= p && p <= both[1]);
        assert!(iqm_ci(&[], 1)[0].is_nan());
        assert!(iqm_ci(&[&[]], 1)[1].is_nan());
        // One score: no spread.
        assert_eq!(iqm_ci(&[&[2.0]], 1), [2.0, 2.0]);
    }

    #[test]
    fn the_mean_sees_what_a_censored_iqm_hides() {
        // 7 of 8 scores at the censoring value 1: the IQM is 1, the mean is not.
        let a = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.2];
        let b = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.6];
        assert_eq!(pooled_iqm(&[&a]), pooled_iqm(&[&b]));
        assert!((pooled_mean(&[&a]) - 0.9).abs() < 1e-12);
        assert!(pooled_mean(&[&a]) < pooled_mean(&[&b]));
        let ci = mean_ci(&[&a], 5);
        assert!(ci[0] <= 0.9 && 0.9 <= ci[1] && ci[0] < ci[1], "{ci:?}");
        assert_eq!(mean_ci(&[&a], 5), mean_ci(&[&a], 5));
        assert!(pooled_mean(&[]).is_nan() && mean_ci(&[], 1)[0].is_nan());
    }

    #[test]
    fn counted_trimmed_mean_equals_sorted_trimmed_mean() {
        let sorted = [1.0, 2.0, 3.0, 5.0];
        let counts = [0, 3, 1, 2]; // 2 2 2 3 5 5: cut 1 → mean(2, 2, 3, 5)
        assert_eq!(trimmed_mean_of_counts(&sorted, &counts, 1, 5), 3.0);
    }

    #[test]
    fn probability_of_improvement_of_identical_and_dominating_samples() {
        let x = sample(10, 4);
        for better in [Better::Higher, Better::Lower] {
            assert_eq!(probability_of_improvement(&[&x], &[&x], better), 0.5);
        }
        let high: Vec<f64> = x.iter().map(|v| v + 100.0).collect();
        assert_eq!(prob_better(&high, &x, Better::Higher), 1.0);
        assert_eq!(prob_better(&high, &x, Better::Lower), 0.0);
        assert_eq!(prob_better(&x, &high, Better::Lower), 1.0);
        // Ties count one half; tasks average.
        assert_eq!(prob_better(&[1.0, 2.0], &[1.0], Better::Higher), 0.75);
        assert_eq!(
            probability_of_improvement(&[&high, &x], &[&x, &x], Better::Higher),
            0.75
        );
        assert!(probability_of_improvement(&[&[]], &[&x], Better::Lower).is_nan());
    }

    #[test]
    fn performance_profile_counts_shares_at_or_below_tau() {
        let p = performance_profile(&[1.0, 2.0, 2.0, 8.0], &[0.5, 2.0, 7.9, 8.0]);
        assert_eq!(p, vec![0.0, 0.75, 0.75, 1.0]);
        let t = log_taus(0.5, 300.0, 5);
        assert!((t[0] - 0.5).abs() < 1e-12 && (t[4] - 300.0).abs() < 1e-9);
    }
}
