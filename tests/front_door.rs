//! The front door: the README fits on a screen, and every page of the documentation site
//! (`docs/`, built by MkDocs with `--strict` in CI) has its Rust blocks compiled by
//! `cargo test --doc` (the `site_docs` module of `src/lib.rs`), with every other block
//! marked by its language so that rustdoc does not take it for Rust.

use std::fs;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The site's own pages: `docs/index.md` and everything under `docs/site/`.
fn site_pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in fs::read_dir(dir).expect("docs/site exists") {
            let path = entry.expect("a readable entry").path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut pages = vec![root().join("docs/index.md")];
    walk(&root().join("docs/site"), &mut pages);
    pages.sort();
    pages
}

fn relative(path: &Path) -> String {
    path.strip_prefix(root())
        .expect("inside the repository")
        .to_string_lossy()
        .replace('\\', "/")
}

/// The opening fence lines of a Markdown file that name no language, as (line, text).
fn bare_fences(text: &str) -> Vec<(usize, String)> {
    let mut inside = false;
    let mut bare = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if let Some(info) = t.strip_prefix("```") {
            if !inside && info.trim().is_empty() {
                bare.push((i + 1, line.to_string()));
            }
            inside = !inside;
        }
    }
    bare
}

#[test]
fn the_readme_fits_on_a_screen_and_names_no_issue() {
    let readme = fs::read_to_string(root().join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines <= 150, "README.md has {lines} lines (at most 150)");
    for (i, line) in readme.lines().enumerate() {
        assert!(
            !line.contains("issue #") && !line.contains("issue 1") && !line.contains("issue 2"),
            "README.md:{}: history belongs in CHANGELOG.md or docs/: {line}",
            i + 1
        );
    }
    assert!(readme.contains("```sh\ncargo run --release -- reproduce\n```"));
    assert!(readme.contains("```sh\n./scripts/test.sh\n```"));
}

#[test]
fn every_site_page_and_the_readme_are_doctested() {
    let lib = fs::read_to_string(root().join("src/lib.rs")).unwrap();
    let mut missing = Vec::new();
    for page in site_pages() {
        let include = format!("include_str!(\"../{}\")", relative(&page));
        if !lib.contains(&include) {
            missing.push(relative(&page));
        }
    }
    assert!(lib.contains("include_str!(\"../README.md\")"));
    assert!(
        missing.is_empty(),
        "pages without a `#[doc = include_str!]` in src/lib.rs `site_docs`: {missing:?}"
    );
}

#[test]
fn every_code_block_names_its_language() {
    let mut files = site_pages();
    files.push(root().join("README.md"));
    for file in files {
        let text = fs::read_to_string(&file).unwrap();
        let bare = bare_fences(&text);
        assert!(
            bare.is_empty(),
            "{}: code blocks without a language (rustdoc would compile them as Rust): {bare:?}",
            relative(&file)
        );
    }
}

#[test]
fn every_site_page_is_in_the_navigation() {
    let nav = fs::read_to_string(root().join("mkdocs.yml")).unwrap();
    for page in site_pages() {
        let rel = relative(&page);
        let in_docs = rel.strip_prefix("docs/").unwrap();
        assert!(
            nav.contains(&format!(": {in_docs}\n")),
            "{rel} is not in mkdocs.yml's nav"
        );
    }
}

#[test]
fn a_bare_fence_is_found() {
    let text = "a\n```\nfn x() {}\n```\n```sh\nls\n```\n";
    assert_eq!(bare_fences(text), vec![(2, "```".to_string())]);
}
