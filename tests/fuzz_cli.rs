//! Fuzzes the `throwlab` binary over random and adversarial arguments (issue #11: no input
//! hangs, kills or bends the physics): huge counts, negatives, NaN, inf, 1e308, empty
//! strings. Every call runs under a timeout; none may panic (exit 101, "panicked at"),
//! die by a signal or run past the timeout, and a refused argument exits 1 or 2 with one
//! readable `error:` line. `THROWLAB_FUZZ_CASES` sets the number of random cases (default
//! 40); the regression tests below guard each reported defect.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_throwlab");
/// Longest a single call may run.
const TIMEOUT: Duration = Duration::from_secs(20);

/// What one call did.
#[derive(Debug)]
struct Outcome {
    args: Vec<String>,
    code: Option<i32>,
    stderr: String,
    elapsed: Duration,
    timed_out: bool,
}

/// A fresh, empty working folder for the calls of one test.
fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("throwlab-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the work folder");
    dir
}

/// Runs the binary with `args` in `dir`, killing it after [`TIMEOUT`].
fn call(dir: &Path, args: &[&str]) -> Outcome {
    let t = Instant::now();
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn throwlab");
    let mut stderr_pipe = child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr_pipe.read_to_string(&mut s);
        s
    });
    let mut timed_out = false;
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if t.elapsed() > TIMEOUT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait after kill");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Outcome {
        args: args.iter().map(|s| (*s).to_owned()).collect(),
        code: status.code(),
        stderr: reader.join().unwrap_or_default(),
        elapsed: t.elapsed(),
        timed_out,
    }
}

/// The faults of an outcome, if any: a panic, a signal, a timeout, a refusal without one
/// readable error line.
fn faults(o: &Outcome) -> Vec<String> {
    let mut f = Vec::new();
    if o.timed_out {
        f.push(format!("hang: killed after {:?}", o.elapsed));
    }
    if o.stderr.contains("panicked at") || o.code == Some(101) {
        f.push("panic".into());
    }
    match o.code {
        None if !o.timed_out => f.push("killed by a signal (abort?)".into()),
        Some(0) | None => {}
        Some(1 | 2) => {
            let errors: Vec<&str> = o
                .stderr
                .lines()
                .filter(|l| l.starts_with("error:"))
                .collect();
            if errors.len() != 1 {
                f.push(format!("{} `error:` lines, want 1", errors.len()));
            }
            if let Some(line) = errors.first()
                && (line.len() > 400 || longest_digit_run(line) > 30)
            {
                f.push(format!("unreadable error line ({} chars)", line.len()));
            }
        }
        Some(c) => f.push(format!("exit code {c}, want 0, 1 or 2")),
    }
    f
}

/// The longest run of decimal digits in `s` (a 300-digit decimal is unreadable; the
/// longest input the fuzz echoes has 24).
fn longest_digit_run(s: &str) -> usize {
    s.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

fn assert_clean(o: &Outcome) {
    let f = faults(o);
    assert!(f.is_empty(), "{:?}: {f:?}\nstderr:\n{}", o.args, o.stderr);
}

/// The one `error:` line of a refused call.
fn refused(o: &Outcome, code: i32) -> String {
    assert_clean(o);
    assert_eq!(o.code, Some(code), "{:?}: {}", o.args, o.stderr);
    o.stderr
        .lines()
        .find(|l| l.starts_with("error:"))
        .expect("an error line")
        .to_owned()
}

#[path = "common/cli_args.rs"]
mod cli_args;
use cli_args::{Rng, random_args};

fn cases() -> u64 {
    std::env::var("THROWLAB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(40)
}

#[test]
fn random_arguments_never_panic_hang_or_abort() {
    let dir = workdir("random");
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let n = cases();
    let (mut panics, mut hangs, mut other) = (0, 0, 0);
    let mut failures = Vec::new();
    for i in 0..n {
        let args = random_args(&mut rng);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = call(&dir, &refs);
        let f = faults(&o);
        panics += f.iter().filter(|s| s.starts_with("panic")).count();
        hangs += f.iter().filter(|s| s.starts_with("hang")).count();
        other += f
            .iter()
            .filter(|s| !s.starts_with("panic") && !s.starts_with("hang"))
            .count();
        if !f.is_empty() {
            failures.push(format!("case {i} {args:?}: {f:?}\n{}", o.stderr));
        }
    }
    eprintln!("fuzz_cli: {n} cases, {panics} panics, {hangs} hangs, {other} other faults");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn reproduce_refuses_seeds_beyond_the_limit() {
    let dir = workdir("reproduce");
    for n in ["18446744073709551615", "1000000000000", "100001"] {
        let line = refused(&call(&dir, &["reproduce", "--seeds", n]), 1);
        assert!(
            line.contains("--seeds") && line.contains("100000"),
            "{line}"
        );
    }
    let line = refused(&call(&dir, &["reproduce", "--seeds", "0"]), 1);
    assert!(line.contains("--seeds"), "{line}");
}

#[test]
fn leaderboard_refuses_seeds_beyond_the_limit() {
    let dir = workdir("leaderboard");
    for n in ["18446744073709551615", "1000000000000", "100001"] {
        let o = call(&dir, &["leaderboard", "--quiet", "--seeds", n]);
        assert!(o.elapsed < Duration::from_secs(5), "took {:?}", o.elapsed);
        let line = refused(&o, 1);
        assert!(
            line.contains("--seeds") && line.contains("100000"),
            "{line}"
        );
    }
    // Not an integer: clap's usage error.
    refused(&call(&dir, &["leaderboard", "--seeds", "1e12"]), 2);
}

#[test]
fn nlp_instances_refuses_count_beyond_the_limit() {
    let dir = workdir("nlp");
    for n in ["18446744073709551615", "100001"] {
        let line = refused(&call(&dir, &["nlp-instances", "--count", n]), 1);
        assert!(
            line.contains("--count") && line.contains("100000"),
            "{line}"
        );
    }
}

#[test]
fn count_limits_are_documented_in_the_help() {
    let dir = workdir("help");
    for (sub, flag) in [
        ("reproduce", "--seeds"),
        ("leaderboard", "--seeds"),
        ("nlp-instances", "--count"),
    ] {
        let out = Command::new(BIN)
            .args([sub, "--help"])
            .current_dir(&dir)
            .output()
            .expect("run --help");
        let help = String::from_utf8_lossy(&out.stdout);
        let line = help
            .lines()
            .skip_while(|l| !l.contains(flag))
            .take(3)
            .collect::<String>();
        assert!(line.contains("100000"), "{sub} {flag}: {line}");
    }
}

#[test]
fn negative_numbers_are_accepted_as_values() {
    let dir = workdir("negative");
    // A valid throw with a negative goal coordinate.
    let ok = call(
        &dir,
        &[
            "throw",
            "--alpha",
            "-1000",
            "--beta",
            "100",
            "--theta-s",
            "-0.5",
            "--goal",
            "-0.1",
            "0.3",
        ],
    );
    assert_clean(&ok);
    assert_eq!(ok.code, Some(0), "{}", ok.stderr);
    // Signed exponents are values: refused by the environment's range, not by the parser.
    for (flag, v) in [("--alpha", "-1e-300"), ("--theta-s", "-1e-12")] {
        let mut args = vec![
            "throw",
            "--alpha",
            "-1000",
            "--beta",
            "100",
            "--theta-s",
            "-0.5",
        ];
        let i = args.iter().position(|a| *a == flag).expect("flag") + 1;
        args[i] = v;
        let o = call(&dir, &args);
        assert_clean(&o);
        assert!(!o.stderr.contains("unexpected argument"), "{}", o.stderr);
    }
    // Negative integers are values too (refused as not unsigned).
    let line = refused(
        &call(
            &dir,
            &[
                "throw",
                "--alpha",
                "-1000",
                "--beta",
                "100",
                "--theta-s",
                "-0.5",
                "--seed",
                "-1",
            ],
        ),
        2,
    );
    assert!(!line.contains("unexpected argument"), "{line}");
}

#[test]
fn errors_print_values_readably() {
    let dir = workdir("readable");
    let line = refused(
        &call(
            &dir,
            &[
                "throw",
                "--alpha",
                "-1e-300",
                "--beta",
                "1",
                "--theta-s",
                "-0.5",
            ],
        ),
        1,
    );
    assert!(line.contains("-1e-300"), "{line}");
    assert!(line.len() < 200, "{line}");
    let line = refused(
        &call(
            &dir,
            &[
                "throw",
                "--alpha",
                "-1000",
                "--beta",
                "1e308",
                "--theta-s",
                "-0.5",
            ],
        ),
        1,
    );
    assert!(line.len() < 200, "{line}");
}

#[test]
fn floor_refuses_a_malformed_region_and_maps_the_simulator_of_a_config_file() {
    let dir = workdir("floor");
    for region in ["0.1,0.3,0.3", "0.1,0.3,0.3,x", "", "0.1;0.3;0.3;0.36"] {
        let arg = format!("--region={region}");
        let line = refused(&call(&dir, &["floor", &arg]), 1);
        assert!(line.contains("--region"), "{line}");
    }
    let line = refused(&call(&dir, &["floor", "--region=nan,0.3,0.3,0.36"]), 1);
    assert!(line.contains("region.x"), "{line}");
    std::fs::write(
        dir.join("fine.toml"),
        "[sim.servo]\nencoder_counts_per_rev = 1048576\n",
    )
    .expect("write the config");
    std::fs::write(dir.join("bad.toml"), "[sim.servo]\nkp = -1.0\n").expect("write");
    let line = refused(&call(&dir, &["floor", "--config", "bad.toml"]), 1);
    assert!(line.contains("servo.kp"), "{line}");
    let small = [
        "floor",
        "--grid",
        "2x1",
        "--throws",
        "20",
        "--learning-throws",
        "8",
        "--region",
        "0.10,0.20,0.30,0.30",
    ];
    let run = |extra: &[&str], out: &str| {
        let mut args = small.to_vec();
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--out", out]);
        let o = call(&dir, &args);
        assert_clean(&o);
        assert_eq!(o.code, Some(0), "{:?}: {}", o.args, o.stderr);
        std::fs::read_to_string(dir.join(out).join("floor.json")).expect("floor.json")
    };
    let preset = run(&[], "preset");
    let fine = run(&["--config", "fine.toml"], "fine");
    assert!(!preset.contains("encoder_counts_per_rev"));
    assert!(
        fine.contains("\"encoder_counts_per_rev\": 1048576"),
        "{fine}"
    );
    let parsed = |json: &str| -> serde_json::Value {
        serde_json::from_str(json).expect("floor.json parses")
    };
    assert_eq!(
        parsed(&fine)["config"]["region"]["x"],
        serde_json::json!([0.1, 0.2])
    );
    // A file without a `preset` key overrides --preset's fields.
    std::fs::write(dir.join("plain.toml"), "max_throws = 5\n").expect("write");
    let ideal = run(&["--preset", "ideal"], "ideal");
    let ideal_file = run(
        &["--preset", "ideal", "--config", "plain.toml"],
        "ideal-file",
    );
    assert!(ideal_file.contains("\"preset\": \"ideal\""), "{ideal_file}");
    let points = |json: &str| parsed(json)["points"].clone();
    assert_eq!(points(&ideal), points(&ideal_file));
    assert_ne!(points(&ideal), points(&preset));
}

#[test]
fn leaderboard_refuses_duplicate_names_before_any_work() {
    let dir = workdir("duplicates");
    for (args, want) in [
        (
            vec!["--scenarios", "paper,paper", "--presets", "paper,paper"],
            "--scenarios names `paper` twice",
        ),
        (
            vec!["--scenarios", "paper", "--presets", "paper,windy,paper"],
            "--presets names `paper` twice",
        ),
        (
            vec!["--learners", "model-inverse,model-inverse,newton-ilc"],
            "--learners names `model-inverse` twice",
        ),
    ] {
        let mut all = vec!["leaderboard", "--quiet", "--seeds", "2"];
        all.extend(args);
        let o = call(&dir, &all);
        assert!(o.elapsed < Duration::from_secs(5), "took {:?}", o.elapsed);
        let line = refused(&o, 1);
        assert!(line.contains(want), "{line}");
    }
}

#[test]
fn error_messages_clip_huge_values() {
    let dir = workdir("clip");
    let big = "x".repeat(50 << 20);
    std::fs::write(dir.join("big.toml"), format!("[spsa]\na = \"{big}\"\n")).unwrap();
    std::fs::write(
        dir.join("key.toml"),
        format!("[spsa]\n{} = 3\n", "y".repeat(1 << 20)),
    )
    .unwrap();
    for file in ["big.toml", "key.toml"] {
        let o = call(
            &dir,
            &[
                "leaderboard",
                "--quiet",
                "--seeds",
                "1",
                "--learners",
                "spsa",
            ]
            .into_iter()
            .chain(["--learner-config", file])
            .collect::<Vec<_>>(),
        );
        let line = refused(&o, 1);
        assert!(o.stderr.len() < 2_000, "{} bytes of stderr", o.stderr.len());
        assert!(line.contains(" bytes)"), "{line}");
    }
}

#[test]
fn inverted_ranges_report_the_pair() {
    let dir = workdir("inverted");
    std::fs::write(
        dir.join("inv.toml"),
        "[goals]\nkind = \"random\"\nregion = { x = [0.25, 0.10], y = [0.30, 0.36] }\n",
    )
    .unwrap();
    let args = [
        "throw", "--config", "inv.toml", "--alpha", "-2000", "--beta", "200",
    ];
    let o = call(&dir, &[&args[..], &["--theta-s", "-0.3"]].concat());
    let line = refused(&o, 1);
    assert!(line.contains("`goals.region.x` = [0.25, 0.1]"), "{line}");
}
