//! Embeds the committed tuned settings (`tuned/<scenario>/<learner>.toml`, written by
//! `throwlab tune`) into the crate, so that a leaderboard run does not depend on the
//! working directory: generates `$OUT_DIR/tuned_files.rs`, a table of
//! (scenario, learner, path, text).

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tuned");
    println!("cargo:rerun-if-changed={}", root.display());
    let mut rows = Vec::new();
    if let Ok(scenarios) = std::fs::read_dir(&root) {
        for scenario in scenarios.flatten() {
            println!("cargo:rerun-if-changed={}", scenario.path().display());
            let Ok(files) = std::fs::read_dir(scenario.path()) else {
                continue;
            };
            for file in files.flatten() {
                let path = file.path();
                if path.extension().and_then(|e| e.to_str()) != Some("toml") {
                    continue;
                }
                println!("cargo:rerun-if-changed={}", path.display());
                let (Some(s), Some(l)) = (
                    scenario.file_name().to_str().map(str::to_owned),
                    path.file_stem().and_then(|n| n.to_str()).map(str::to_owned),
                ) else {
                    continue;
                };
                rows.push((s, l, path.display().to_string()));
            }
        }
    }
    rows.sort();
    let mut out = String::from("&[\n");
    for (s, l, p) in rows {
        let _ = writeln!(
            out,
            "    ({s:?}, {l:?}, \"eval/tuned/{s}/{l}.toml\", include_str!({p:?})),"
        );
    }
    out.push(']');
    let dest =
        Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("tuned_files.rs");
    std::fs::write(dest, out).expect("OUT_DIR is writable");
}
