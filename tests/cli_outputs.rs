//! The CLI's outputs (issue #24, items 3 and 8): a closed standard output (`| head`) ends
//! a command quietly with every file written, and an output path that cannot be written
//! is refused before the work, creating no folder.

use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_throwlab");

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("throwlab-outputs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the work folder");
    dir
}

/// Runs `args` with standard output a pipe that is closed after its first `keep` bytes
/// (as `| head -c keep` does); returns the exit code and standard error.
fn run_with_closed_stdout(dir: &PathBuf, args: &[&str], keep: usize) -> (Option<i32>, String) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn throwlab");
    let mut out = child.stdout.take().expect("stdout");
    let mut first = vec![0u8; keep];
    out.read_exact(&mut first).expect("the first bytes");
    drop(out);
    let mut err = String::new();
    child
        .stderr
        .take()
        .expect("stderr")
        .read_to_string(&mut err)
        .expect("stderr");
    (child.wait().expect("wait").code(), err)
}

#[test]
fn reproduce_into_a_closed_pipe_exits_quietly_with_every_file_written() {
    let dir = workdir("reproduce");
    let (code, err) = run_with_closed_stdout(&dir, &["reproduce", "--out", "rp"], 10);
    assert_eq!(code, Some(0), "stderr: {err}");
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    for file in [
        "throws.csv",
        "throws.json",
        "summary.json",
        "throws.jsonl",
        "throw_last.svg",
    ] {
        assert!(dir.join("rp").join(file).is_file(), "{file} missing");
    }
}

#[test]
fn throw_and_tune_into_a_closed_pipe_exit_quietly() {
    let dir = workdir("throw-tune");
    for args in [
        &[
            "throw",
            "--alpha",
            "-2400",
            "--beta",
            "184",
            "--theta-s",
            "-0.1",
        ][..],
        &[
            "tune",
            "--learner",
            "secant-ilc",
            "--trials",
            "2",
            "--seeds",
            "1000..1001",
            "--out",
            "t.toml",
        ][..],
    ] {
        let (code, err) = run_with_closed_stdout(&dir, args, 4);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(dir.join("t.toml").is_file() && dir.join("t.trials.csv").is_file());
}

/// Runs `args`, expecting a refusal: exit 1, one `error:` line naming `needle`, and
/// nothing on standard output (no work was reported).
fn refused(dir: &PathBuf, args: &[&str], needle: &str) {
    let out = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("run throwlab");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(
        err.starts_with("error: ") && err.contains(needle),
        "{args:?}: {err}"
    );
    assert!(out.stdout.is_empty(), "{args:?} did work: {:?}", out.stdout);
}

#[test]
fn output_paths_are_checked_before_the_work() {
    let dir = workdir("paths");
    std::fs::create_dir_all(dir.join("a-folder")).unwrap();
    std::fs::write(dir.join("a-file"), "").unwrap();
    let tune = ["tune", "--learner", "secant-ilc", "--trials", "64", "--out"];
    refused(&dir, &[&tune[..], &["a-folder"]].concat(), "is a folder");
    refused(
        &dir,
        &[&tune[..], &["no/such/x.toml"]].concat(),
        "does not exist",
    );
    assert!(
        !dir.join("no").exists(),
        "tune created a folder for a given file"
    );
    assert!(!dir.join("a-folder.trials.csv").exists());
    refused(
        &dir,
        &["floor", "--out", "a-file"],
        "is a file, not a folder",
    );
    refused(&dir, &["floor", "--out", "/proc/nope"], "/proc/nope");
    refused(
        &dir,
        &["leaderboard", "--seeds", "32", "--out", "a-file"],
        "a-file",
    );
    refused(
        &dir,
        &["reproduce", "--seeds", "32", "--out", "a-file"],
        "a-file",
    );
    refused(&dir, &["nlp-instances", "--out", "a-folder"], "is a folder");
}
