//! Support for the fuzz suites (`env/tests/fuzz_*.rs`, `agents/tests/fuzz_sqp.rs`): not
//! part of the simulator's API.

/// Cases per property: `THROWLAB_FUZZ_CASES` when set to a positive integer (e.g.
/// `THROWLAB_FUZZ_CASES=100000` for a long run), else `default` (a few seconds in CI).
pub fn cases(default: u32) -> u32 {
    std::env::var("THROWLAB_FUZZ_CASES")
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .filter(|&n| n > 0)
        .unwrap_or(default)
}

/// Edge values a fuzz case draws among: 0 and −0, a negative, tiny and huge magnitudes,
/// NaN and ±∞.
pub const SPECIAL_VALUES: [f64; 14] = [
    0.0,
    -0.0,
    -1.0,
    1e-300,
    -1e-300,
    1e-12,
    1e-9,
    1e300,
    -1e300,
    f64::MAX,
    f64::MIN_POSITIVE,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];
