//! The random command lines of the CLI fuzz, shared by `tests/fuzz_cli.rs` (each run as a
//! process) and the binary's in-process parse fuzz (`src/parse_fuzz.rs`, many more cases):
//! a deterministic generator and pools of adversarial values. A command that could run
//! long (reproduce, leaderboard, nlp-instances) always carries a refused count.

/// xorshift64*: a small deterministic generator (the cases are reproducible by index).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[(self.next() % items.len() as u64) as usize]
    }
    pub fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

pub const FLOATS: &[&str] = &[
    "-1e-300", "-1e-12", "-0.1", "0.3", "-1000", "120", "-0.5", "0", "-0", "NaN", "nan", "inf",
    "-inf", "1e308", "-1e308", "1e-320", "", "abc", "--", "-", "1e", "0x10", "1_000",
];
/// Counts, all refused (0, negative, beyond the limits, not integers) or tiny.
pub const BAD_COUNTS: &[&str] = &[
    "0",
    "-1",
    "100001",
    "1000000000000",
    "18446744073709551615",
    "18446744073709551616",
    "1e12",
    "1.5",
    "",
    "NaN",
    "-0",
    "999999999999999999999999",
];
pub const SEEDS: &[&str] = &[
    "0",
    "1",
    "18446744073709551615",
    "-1",
    "",
    "1e3",
    "99999999999999999999",
];
pub const NAMES: &[&str] = &[
    "paper",
    "ideal",
    "windy",
    "",
    "nope",
    "random-goal",
    "virtual-goal",
    "|",
    "\u{7f}",
    "a\nb",
];

/// One random command line: a subcommand and random flags; a run that could be long
/// (reproduce, leaderboard, nlp-instances) always carries a refused count.
pub fn random_args(rng: &mut Rng) -> Vec<String> {
    let mut a: Vec<String> = Vec::new();
    let mut push = |v: &[&str]| a.extend(v.iter().map(|s| (*s).to_owned()));
    match rng.next() % 5 {
        0 | 1 => {
            push(&["throw"]);
            // Half the values plausible for their flag, so that many throws are valid.
            for (flag, plausible) in [
                ("--alpha", &["-2400", "-1200.5", "-4000"]),
                ("--beta", &["184", "120", "240"]),
                ("--theta-s", &["-0.1", "-0.5", "-1.2"]),
            ] {
                if rng.chance(90) {
                    let v = if rng.chance(70) {
                        rng.pick(plausible)
                    } else {
                        rng.pick(FLOATS)
                    };
                    push(&[flag, v]);
                }
            }
            if rng.chance(40) {
                let (x, y) = (rng.pick(FLOATS), rng.pick(FLOATS));
                push(&["--goal", x, y]);
            }
            if rng.chance(30) {
                let v = rng.pick(NAMES);
                push(&["--preset", v]);
            }
            if rng.chance(30) {
                let v = rng.pick(SEEDS);
                push(&["--seed", v]);
            }
            if rng.chance(20) {
                push(&["--json"]);
            }
        }
        2 => {
            let n = rng.pick(BAD_COUNTS);
            push(&["reproduce", "--seeds", n]);
            if rng.chance(40) {
                let v = rng.pick(NAMES);
                push(&["--scenario", v]);
            }
            if rng.chance(40) {
                let v = rng.pick(NAMES);
                push(&["--learner", v]);
            }
        }
        3 => {
            let n = rng.pick(BAD_COUNTS);
            push(&["leaderboard", "--quiet", "--seeds", n]);
            if rng.chance(40) {
                let v = rng.pick(NAMES);
                push(&["--presets", v]);
            }
        }
        _ => {
            let n = rng.pick(BAD_COUNTS);
            push(&["nlp-instances", "--count", n]);
            if rng.chance(40) {
                let v = rng.pick(SEEDS);
                push(&["--seed", v]);
            }
        }
    }
    a
}
