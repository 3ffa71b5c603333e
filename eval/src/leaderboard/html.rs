//! The leaderboard as one self-contained web page, `index.html` (issue 27): every table
//! sortable by any column, a filter by learner class and preset, the figures inline, each
//! learner's settings and tuning record one click away. No network: it works from
//! `file://`.
//!
//! The page is the template `html/board.html` with its style and script
//! (`html/board.css`, `html/board.js`, compiled in with `include_str!`) and the data as
//! JSON in a `<script type="application/json">` block: the board as `leaderboard.json`
//! holds it, the figures as `data:image/svg+xml;base64` URIs (an SVG shown as an image
//! runs no script), and each learner's reference settings and tuned files. The script
//! builds every element with `textContent`, never from markup, and the JSON has `<`, `>`
//! and `&` written as `\u003c`, `\u003e`, `\u0026`: a learner named `</script>` or `<b>`
//! is shown as text.

use std::collections::BTreeMap;
use std::path::Path;

use base64ct::{Base64, Encoding};
use serde::Serialize;
use throwlab_agents::learners::Registry;

use super::classes::class_of_external_name;
use super::statistics::mean_ranks;
use super::{Leaderboard, LeaderboardError};

const TEMPLATE: &str = include_str!("html/board.html");
const STYLE: &str = include_str!("html/board.css");
const SCRIPT: &str = include_str!("html/board.js");

/// The page's file name in the output folder.
pub const HTML_FILE: &str = "index.html";

/// What the page's script reads.
#[derive(Serialize)]
struct PageData<'a> {
    board: &'a Leaderboard,
    /// File stem → data URI.
    figures: BTreeMap<&'a str, String>,
    /// Learner → its reference settings as TOML (learners the built-in registry knows).
    reference_settings: BTreeMap<&'a str, String>,
    /// Committed tuned file path → its text (with its `[tuning]` record).
    tuned_files: BTreeMap<&'a str, &'static str>,
}

/// `json` made safe inside a `<script>` element: no `<`, `>` or `&` survives (JSON has
/// them only inside strings, where the `\uXXXX` escapes mean the same), nor the line
/// separators U+2028 and U+2029.
pub fn script_safe_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for ch in json.chars() {
        match ch {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    out
}

impl Leaderboard {
    /// The page, with `figures` (file stem, SVG text) inline.
    pub fn to_html(&self, figures: &[(String, String)]) -> Result<String, LeaderboardError> {
        let registry = Registry::builtin();
        let mut reference_settings = BTreeMap::new();
        for name in &self.learners {
            if let Some(text) = registry
                .reference(name)
                .and_then(|settings| toml::to_string(&settings).ok())
            {
                reference_settings.insert(name.as_str(), text);
            }
        }
        let tuned_files = self
            .cells
            .iter()
            .filter_map(|c| c.settings.strip_prefix("tuned: "))
            .filter_map(|p| Some((p, crate::tuned::committed_tuned_text(p)?)))
            .collect();
        let data = PageData {
            board: self,
            figures: figures
                .iter()
                .map(|(stem, svg)| {
                    let uri = format!(
                        "data:image/svg+xml;base64,{}",
                        Base64::encode_string(svg.as_bytes())
                    );
                    (stem.as_str(), uri)
                })
                .collect(),
            reference_settings,
            tuned_files,
        };
        let json = script_safe_json(&serde_json::to_string(&data)?);
        Ok(TEMPLATE
            .replace("/*STYLE*/", STYLE)
            .replace("/*SCRIPT*/", SCRIPT)
            .replace("{{DATA}}", &json))
    }

    /// Writes `index.html` from `dir/leaderboard.json` and the figures in `dir/figures/`
    /// (as [`write`](Self::write) left them), into `out` (`throwlab leaderboard
    /// --render-from`): for a board whose run is too long to repeat, e.g. the peers'.
    /// Statistics the JSON lacks (a board written before them) are recomputed where the
    /// JSON has what they need (the mean rank over cells) and shown as missing otherwise.
    pub fn render_from(json_path: &Path, out: &Path) -> Result<Leaderboard, LeaderboardError> {
        let io = |path: &Path, source| LeaderboardError::Io {
            path: path.display().to_string(),
            source,
        };
        let text = std::fs::read_to_string(json_path).map_err(|e| io(json_path, e))?;
        let not_a_board = |error: serde_json::Error| LeaderboardError::NotABoard {
            path: json_path.display().to_string(),
            error: throwlab_env::clip(&error.to_string()),
        };
        let mut value: serde_json::Value = serde_json::from_str(&text).map_err(not_a_board)?;
        fill_classes(&mut value);
        let mut board: Leaderboard = serde_json::from_value(value).map_err(not_a_board)?;
        let ranks = mean_ranks(&board.cells);
        for row in &mut board.overall_statistics {
            if let (true, Some((_, r))) = (
                row.mean_rank.is_nan(),
                ranks.iter().find(|(l, _)| *l == row.learner),
            ) {
                row.mean_rank = *r;
            }
        }
        let fig_dir = json_path.parent().unwrap_or(Path::new(".")).join("figures");
        let mut figures = Vec::new();
        if fig_dir.is_dir() {
            let entries = std::fs::read_dir(&fig_dir).map_err(|e| io(&fig_dir, e))?;
            for entry in entries {
                let path = entry.map_err(|e| io(&fig_dir, e))?.path();
                let (Some(stem), Some("svg")) = (
                    path.file_stem().and_then(|s| s.to_str()),
                    path.extension().and_then(|s| s.to_str()),
                ) else {
                    continue;
                };
                let svg = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
                figures.push((stem.to_owned(), svg));
            }
        }
        figures.sort();
        std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
        let page = out.join(HTML_FILE);
        std::fs::write(&page, board.to_html(&figures)?).map_err(|e| io(&page, e))?;
        Ok(board)
    }
}

/// A board written before learners had classes (SPEC §10; e.g. docs/leaderboard-torch):
/// every cell and overall row without `learner_class` gets the one its name gives
/// ([`class_of_external_name`]); a name that gives none is left without, and the board
/// is refused naming the field.
fn fill_classes(board: &mut serde_json::Value) {
    for key in ["cells", "overall"] {
        let Some(rows) = board.get_mut(key).and_then(|v| v.as_array_mut()) else {
            continue;
        };
        for row in rows.iter_mut().filter_map(|r| r.as_object_mut()) {
            if row.contains_key("learner_class") {
                continue;
            }
            let class = row
                .get("learner")
                .and_then(|l| l.as_str())
                .and_then(class_of_external_name)
                .and_then(|c| serde_json::to_value(c).ok());
            if let Some(class) = class {
                row.insert("learner_class".into(), class);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use throwlab_env::NoisePreset;

    use super::*;
    use crate::leaderboard::{LeaderboardConfig, run};
    use crate::scenario::ScenarioKind;

    /// The JSON block of `page`, parsed.
    fn data_of(page: &str) -> serde_json::Value {
        let open = r#"<script type="application/json" id="board-data">"#;
        let start = page.find(open).expect("data block") + open.len();
        let len = page[start..].find("</script>").expect("closed");
        serde_json::from_str(&page[start..start + len]).expect("the block is JSON")
    }

    #[test]
    fn script_safe_json_leaves_no_markup_and_means_the_same() {
        let evil = serde_json::json!({"name": "</script><b>x</b> & <!-- \u{2028}"});
        let safe = script_safe_json(&evil.to_string());
        for bad in ['<', '>', '&', '\u{2028}'] {
            assert!(!safe.contains(bad), "{safe}");
        }
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(&safe).unwrap(),
            evil
        );
    }

    #[test]
    fn a_learner_named_like_markup_stays_text_and_the_page_is_self_contained() {
        let config = LeaderboardConfig {
            learners: vec!["model-inverse".into(), "newton-ilc".into()],
            scenarios: vec![ScenarioKind::Paper],
            presets: vec![NoisePreset::Paper],
            seeds: 2,
            statistics: false,
            ..LeaderboardConfig::default()
        };
        let mut board = run(&config).expect("run");
        let evil = "</script><b>bold</b><script>alert(1)</script>";
        for c in &mut board.cells {
            if c.learner == "newton-ilc" {
                c.learner = evil.into();
            }
        }
        board.learners[1] = evil.into();
        let figures = board.figures().expect("figures");
        let page = board.to_html(&figures).expect("page");
        // Two scripts (the data, the page's), each closed once; the name nowhere raw.
        assert_eq!(page.matches("</script>").count(), 2);
        assert!(!page.contains("<b>bold"));
        let data = data_of(&page);
        assert_eq!(data["board"]["learners"][1], evil);
        // Every figure inline as a data URI that decodes to its SVG.
        let uris = data["figures"].as_object().unwrap();
        assert_eq!(uris.len(), figures.len());
        for (stem, svg) in &figures {
            let uri = uris[stem.as_str()].as_str().unwrap();
            let b64 = uri.strip_prefix("data:image/svg+xml;base64,").unwrap();
            assert_eq!(Base64::decode_vec(b64).unwrap(), svg.as_bytes());
        }
        // No network: nothing is loaded from anywhere but the page itself.
        for needle in ["http://", "https://", "src=\"//", "@import"] {
            let outside = page.replace("http://www.w3.org/2000/svg", "");
            assert!(!outside.contains(needle), "{needle}");
        }
        assert!(page.contains("default-src 'none'"));
    }

    #[test]
    fn render_from_writes_the_page_of_a_written_board() {
        let config = LeaderboardConfig {
            learners: vec!["secant-ilc".into()],
            scenarios: vec![ScenarioKind::Paper],
            presets: vec![NoisePreset::Paper],
            seeds: 2,
            statistics: false,
            ..LeaderboardConfig::default()
        };
        let board = run(&config).expect("run");
        let dir = std::env::temp_dir().join(format!("throwlab-html-{}", std::process::id()));
        board.write(&dir).expect("write");
        let written = std::fs::read_to_string(dir.join(HTML_FILE)).unwrap();
        let out = dir.join("again");
        let back = Leaderboard::render_from(&dir.join("leaderboard.json"), &out).expect("render");
        let again = std::fs::read_to_string(out.join(HTML_FILE)).unwrap();
        assert_eq!(
            serde_json::to_value(&back.cells).unwrap(),
            data_of(&written)["board"]["cells"]
        );
        // The learner's reference settings travel with the page.
        let reference = data_of(&again)["reference_settings"]["secant-ilc"].clone();
        assert!(
            reference.as_str().is_some_and(|t| !t.is_empty()),
            "{reference}"
        );
        // The same figures, read back from figures/.
        assert_eq!(data_of(&again)["figures"], data_of(&written)["figures"]);
        // A missing file is a typed error naming it.
        let err = Leaderboard::render_from(&dir.join("nope.json"), &out).unwrap_err();
        assert!(err.to_string().contains("nope.json"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
