//! The committed leaderboards' web pages and statistics (issue 27, items 3 and 4): each
//! committed `index.html` is the page of its `leaderboard.json` (regenerate with `throwlab
//! leaderboard --out docs/leaderboard`, or for a board whose run is long, `throwlab
//! leaderboard --render-from DIR/leaderboard.json --out DIR`); the aggregate over all
//! cells of docs/leaderboard separates every two learners whose cells differ.

use std::path::{Path, PathBuf};
use std::process::Command;

use throwlab::eval::leaderboard::Leaderboard;

const BIN: &str = env!("CARGO_BIN_EXE_throwlab");

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn committed(dir: &str) -> Leaderboard {
    let text =
        std::fs::read_to_string(repo(dir).join("leaderboard.json")).expect("committed board");
    serde_json::from_str(&text).expect("the committed board parses")
}

#[test]
fn every_committed_page_is_the_page_of_its_board() {
    for dir in [
        "docs/leaderboard",
        "docs/leaderboard-peers",
        "docs/leaderboard-torch",
        "docs/leaderboard-rl",
    ] {
        let out = std::env::temp_dir().join(format!(
            "throwlab-page-{}-{}",
            std::process::id(),
            dir.replace('/', "-")
        ));
        let json = repo(dir).join("leaderboard.json");
        let status = Command::new(BIN)
            .args(["leaderboard", "--render-from"])
            .arg(&json)
            .arg("--out")
            .arg(&out)
            .status()
            .expect("run throwlab");
        assert!(status.success(), "{dir}");
        let fresh = std::fs::read_to_string(out.join("index.html")).expect("written");
        let page = std::fs::read_to_string(repo(dir).join("index.html")).unwrap_or_default();
        assert!(
            page == fresh,
            "{dir}/index.html is not the page of {dir}/leaderboard.json: regenerate it with \
             `throwlab leaderboard --render-from {dir}/leaderboard.json --out {dir}`"
        );
        std::fs::remove_dir_all(&out).expect("clean up");
    }
}

#[test]
fn render_from_a_file_that_is_not_a_board_is_refused_naming_it() {
    let dir = std::env::temp_dir().join(format!("throwlab-page-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("not-a-board.json");
    std::fs::write(&bad, "{\"seeds\": 3}").unwrap();
    let out = Command::new(BIN)
        .args(["leaderboard", "--render-from"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .expect("run throwlab");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("missing field"),
        "{err}"
    );
    assert!(!dir.join("out").join("index.html").exists());
    let missing = Command::new(BIN)
        .args(["leaderboard", "--render-from", "no/such/leaderboard.json"])
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .expect("run throwlab");
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(
        !missing.status.success() && err.contains("no/such/leaderboard.json"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The values of `learner`'s cells that the aggregate reads: per (scenario, preset,
/// segment) the IQMs of throws to ε and of the final error, and the success rate.
fn cells_of(board: &Leaderboard, learner: &str) -> Vec<(String, u64, u64, u64)> {
    board
        .cells
        .iter()
        .filter(|c| c.learner == learner)
        .flat_map(|c| {
            c.segments.iter().map(move |s| {
                (
                    format!("{}/{}/{}", c.scenario, c.preset, s.segment),
                    s.throws_to_epsilon_iqm.to_bits(),
                    s.final_error_mm_iqm.to_bits(),
                    s.success_rate.to_bits(),
                )
            })
        })
        .collect()
}

#[test]
fn the_aggregate_over_all_cells_separates_learners_whose_cells_differ() {
    let board = committed("docs/leaderboard");
    let rows = &board.overall_statistics;
    assert_eq!(rows.len(), board.learners.len());
    for (i, a) in rows.iter().enumerate() {
        assert!(
            a.censored_share.is_finite() && a.throws_fraction_mean.is_finite(),
            "{a:?}"
        );
        assert!((0.0..=1.0).contains(&a.throws_fraction_iqm), "{a:?}");
        for b in &rows[i + 1..] {
            if cells_of(&board, &a.learner) == cells_of(&board, &b.learner) {
                continue;
            }
            let key = |r: &throwlab::eval::leaderboard::StatisticsRow| {
                (r.throws_fraction_mean.to_bits(), r.mean_rank.to_bits())
            };
            assert!(
                key(a).0 != key(b).0 && key(a).1 != key(b).1,
                "`{}` and `{}` differ in their cells but not in the aggregate: {a:?} {b:?}",
                a.learner,
                b.learner
            );
        }
    }
    // The six learners the raw pooled IQM tied at 8.3 [8.3, 8.3] are told apart.
    let six = ["spsa", "fdsa", "cmaes", "cem", "pgpe", "model-inverse"];
    let means: Vec<f64> = six
        .iter()
        .map(|l| {
            rows.iter()
                .find(|r| r.learner == *l)
                .expect(l)
                .throws_fraction_mean
        })
        .collect();
    for (i, x) in means.iter().enumerate() {
        assert!(means[i + 1..].iter().all(|y| y != x), "{six:?}: {means:?}");
    }
}
