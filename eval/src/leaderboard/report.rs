//! The leaderboard's outputs (SPEC §11): the ranked Markdown tables, one CSV row per
//! segment, one error-per-throw figure per (scenario, preset) (SPEC §12), and the output
//! folder with all of them. The overall and per-(scenario, preset) tables group their
//! rows by learner class (SPEC §10: model-based, model-free, black-box, rl), each group
//! in rank order (the rank column stays the rank among all learners); the CSV carries the
//! class of every row; "What the model is worth" is [`super::model_worth`]'s.

use std::fmt::Write as _;
use std::path::Path;

use super::statistics::profile_scores;
use super::{Cell, Leaderboard, LeaderboardError};
use crate::figures;
use crate::metrics::SegmentSummary;
use crate::scenario::GENERALIZE_LEARNED_GOALS;
use throwlab_agents::learners::builtin::{
    MODEL_INVERSE, NEWTON_ILC, NEWTON_ILC_TRANSFER, VIRTUAL_GOAL, VIRTUAL_GOAL_TRANSFER,
};

fn join<T>(segs: &[SegmentSummary], f: impl Fn(&SegmentSummary) -> T) -> String
where
    T: std::fmt::Display,
{
    segs.iter()
        .map(|s| f(s).to_string())
        .collect::<Vec<_>>()
        .join(" / ")
}

pub(super) fn f1(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1}")
    } else {
        "–".into()
    }
}

/// "IQM [lo, hi]" with one decimal ("–" for what is missing).
pub(super) fn iqm_ci(iqm: f64, ci: [f64; 2]) -> String {
    if ci.iter().all(|v| v.is_finite()) {
        format!("{} [{}, {}]", f1(iqm), f1(ci[0]), f1(ci[1]))
    } else {
        format!("{} [–]", f1(iqm))
    }
}

/// File stem of the performance-profile figure.
pub const PROFILE_STEM: &str = "performance_profile";

/// The τ range of the performance profile, mm.
pub const PROFILE_TAUS_MM: (f64, f64) = (0.5, 300.0);

impl Leaderboard {
    /// A learner as the tables show it: `` `name` ``, with ` †` when it is unverified
    /// ([`Leaderboard::unverified_learners`])
    /// and ` ‡` when some of its cells do not have the run's seeds ([`Cell::coverage`]).
    pub fn shown(&self, learner: &str) -> String {
        let mut s = format!("`{learner}`");
        if self.unverified_learners.iter().any(|l| l == learner) {
            s.push_str(" †");
        }
        if self
            .cells
            .iter()
            .any(|c| c.learner == learner && !c.coverage.is_empty())
        {
            s.push_str(" ‡");
        }
        s
    }

    /// [`shown`](Self::shown) with the cell's seed coverage, e.g. `` `sb3-ppo` (3 of 32
    /// seeds) ``, where its seeds are not the run's.
    pub(super) fn shown_cell(&self, c: &Cell) -> String {
        if c.coverage.is_empty() {
            self.shown(&c.learner)
        } else {
            format!("{} ({})", self.shown(&c.learner), c.coverage)
        }
    }

    /// The cells of one (scenario, preset), ranked.
    pub fn cell_group(&self, scenario: &str, preset: &str) -> Vec<&Cell> {
        self.cells
            .iter()
            .filter(|c| c.scenario == scenario && c.preset == preset)
            .collect()
    }

    /// One cell.
    pub fn cell(&self, learner: &str, scenario: &str, preset: &str) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|c| c.learner == learner && c.scenario == scenario && c.preset == preset)
    }

    /// The ranked Markdown table of one (scenario, preset), rows grouped by class and in
    /// rank order within a class; values per segment joined by " / " in segment order.
    pub fn markdown_cell_table(&self, scenario: &str, preset: &str) -> String {
        let mut group = self.cell_group(scenario, preset);
        group.sort_by_key(|c| (c.learner_class, c.rank));
        let mut s = String::new();
        let segs = group
            .first()
            .map(|c| {
                c.segments
                    .iter()
                    .map(|s| s.segment.as_str())
                    .collect::<Vec<_>>()
                    .join(" / ")
            })
            .unwrap_or_default();
        let _ = writeln!(s, "Segments: {segs}.\n");
        let _ = writeln!(
            s,
            "| rank | learner | class | throws to ε, median | p90 | throws to ε, IQM [95 % CI] | success rate | held fraction | first-throw error mm, median | final error mm, median | final error mm, IQM [95 % CI] | violations | failed throws | update µs |"
        );
        let _ = writeln!(
            s,
            "|---:|---|---|---|---|---|---|---|---|---|---|---:|---:|---|"
        );
        for c in group {
            let g = &c.segments;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                c.rank,
                self.shown_cell(c),
                c.learner_class,
                join(g, |x| f1(x.throws_to_epsilon_median)),
                join(g, |x| f1(x.throws_to_epsilon_p90)),
                join(g, |x| iqm_ci(
                    x.throws_to_epsilon_iqm,
                    x.throws_to_epsilon_ci95
                )),
                join(g, |x| format!("{:.2}", x.success_rate)),
                join(g, |x| format!("{:.2}", x.held_fraction_median)),
                join(g, |x| f1(x.first_throw_error_mm_median)),
                join(g, |x| f1(x.final_error_mm_median)),
                join(g, |x| iqm_ci(x.final_error_mm_iqm, x.final_error_mm_ci95)),
                g.iter().map(|x| x.violations).sum::<usize>(),
                g.iter().map(|x| x.failed_throws).sum::<usize>(),
                join(g, |x| format!("{:.0}", x.update_micros_median)),
            );
        }
        s
    }

    /// Episodes behind the tables (the run's and the external ones).
    pub fn episodes(&self) -> usize {
        self.cells
            .iter()
            .map(|c| c.segments.first().map_or(0, |s| s.seeds))
            .sum()
    }

    /// The whole leaderboard as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# throwlab leaderboard\n");
        let _ = writeln!(
            s,
            "Generated by `throwlab leaderboard --seeds {} --scenarios {} --presets {} --learners {}` \
             (SPEC §11). ε = {} mm; seeds 0..{}; {} episodes; wall time {:.1} s on {} threads \
             (timing columns vary from run to run, everything else is deterministic).\n",
            self.seeds,
            self.scenarios.join(","),
            self.presets.join(","),
            self.learners.join(","),
            self.epsilon * 1e3,
            self.seeds,
            self.episodes(),
            self.wall_seconds,
            self.threads
        );
        if !self.external_learners.is_empty() {
            let _ = writeln!(
                s,
                "External learners (episodes run elsewhere, read with `--external`, scored by \
                 the same metrics; their own seeds and training budgets, see the cost table): \
                 {}.\n",
                self.external_learners
                    .iter()
                    .map(|n| self.shown(n))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if self.cells.iter().any(|c| !c.coverage.is_empty()) {
            let _ = writeln!(
                s,
                "‡ some cells of this learner do not have the run's seeds 0..{}: the cell \
                 tables say which they cover; its ranks there rest on those seeds only.\n",
                self.seeds
            );
        }
        if !self.unverified_learners.is_empty() {
            let _ = writeln!(
                s,
                "† unverified: these external episodes were not replayed in this simulator \
                 (`--unverified-external`, e.g. recorded with another simulator version); \
                 their goals, errors and violations were re-derived, their measured apexes \
                 are as recorded.\n"
            );
        }
        let _ = writeln!(
            s,
            "Metrics per goal segment, over seeds: throws to ε (1-based index of the first throw \
             with ‖e‖ ≤ ε; a segment that never gets there counts as its length + 1), its p90, \
             success rate (share of seeds reaching ε), held fraction (share of later throws \
             within ε); in a segment that holds several goals these three are counted per \
             goal (1-based within that goal's throws) over goals and seeds; first-throw error \
             (‖e‖ of the first throw at each goal new in the episode, median over those goals \
             and seeds; – where the segment starts no new goal), final error (median ‖e‖ of the segment's last 10 throws), violations \
             (commands outside h_M, all seeds), failed throws (no measurement, all seeds), \
             median learner update time. Rank: mean over segments of the median throws to ε, \
             then of the final error. Every throw counts, including the exploratory throws of \
             the model-free learners. Tables group learners by class (SPEC §10: `model-based` \
             use the throwing model, `model-free` the measured apex without a model, \
             `black-box` only ‖e‖, `rl` a policy trained on a reward), rank order within a \
             class.\n"
        );
        let _ = writeln!(
            s,
            "## Overall (mean over {} scenario × preset cells)\n",
            self.scenarios.len() * self.presets.len()
        );
        let _ = writeln!(
            s,
            "| rank | learner | class | throws to ε (mean of medians) | success rate | final error mm | violations | failed throws |"
        );
        let _ = writeln!(s, "|---:|---|---|---:|---:|---:|---:|---:|");
        let mut overall: Vec<_> = self.overall.iter().collect();
        overall.sort_by_key(|r| (r.learner_class, r.rank));
        for r in overall {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.1} | {:.2} | {:.1} | {} | {} |",
                r.rank,
                self.shown(&r.learner),
                r.learner_class,
                r.throws_to_epsilon,
                r.success_rate,
                r.final_error_mm,
                r.violations,
                r.failed_throws
            );
        }
        let _ = writeln!(s);
        s.push_str(&self.markdown_model_worth());
        let _ = writeln!(s);
        self.markdown_statistics(&mut s);
        for sc in &self.scenarios {
            for p in &self.presets {
                let _ = writeln!(s, "## {sc} / {p}\n");
                s.push_str(&self.markdown_cell_table(sc, p));
                let _ = writeln!(s, "\n![{sc} / {p}](figures/{}.svg)\n", figure_stem(sc, p));
                if self
                    .first_throws
                    .iter()
                    .any(|((fs, fp), _)| fs == sc && fp == p)
                {
                    let _ = writeln!(
                        s,
                        "First-throw error at the unseen goals over G ({sc} / {p}, every seed; \
                         crosses: the learned goals):\n\n![first throw, {sc} / {p}](figures/{}.svg)\n",
                        first_throw_stem(sc, p)
                    );
                }
                if self
                    .cell_group(sc, p)
                    .iter()
                    .any(|c| c.segments.iter().any(|g| !g.budgets.is_empty()))
                {
                    s.push_str(&self.markdown_budget_table(sc, p));
                    let _ = writeln!(
                        s,
                        "\n![learning curves, {sc} / {p}](figures/{}.svg)\n",
                        learning_stem(sc, p)
                    );
                }
            }
        }
        self.markdown_settings(&mut s);
        let _ = writeln!(s, "## Cost per learner (timing)\n");
        let _ = writeln!(
            s,
            "| learner | episodes | throws | training throws per episode | episode time total s | ms per episode | update µs median | update µs mean |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for c in &self.costs {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.2} | {:.2} | {:.0} | {:.0} |",
                self.shown(&c.learner),
                c.episodes,
                c.throws,
                c.training_throws,
                c.total_seconds,
                c.total_seconds / c.episodes.max(1) as f64 * 1e3,
                c.update_micros_median,
                c.update_micros_mean
            );
        }
        s
    }

    /// "Throws to ε by budget" for a `budget` cell group: per learner (in rank order), at
    /// each budget B the share of seeds that reached ε within B throws and the IQM [95 %
    /// CI] of the error at B.
    pub fn markdown_budget_table(&self, scenario: &str, preset: &str) -> String {
        let group = self.cell_group(scenario, preset);
        let Some(budgets) = group.iter().find_map(|c| {
            c.segments
                .first()
                .map(|g| g.budgets.iter().map(|b| b.budget).collect::<Vec<_>>())
        }) else {
            return String::new();
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Throws to ε by budget, {scenario} / {preset}: at each budget B, the share of seeds \
             that reached ε within B throws, and the IQM [95 % CI] of the error at B (median \
             ‖e‖ of throws B − 4 … B, mm).\n"
        );
        let head: Vec<String> = budgets.iter().map(|b| format!("B = {b}")).collect();
        let _ = writeln!(s, "| learner | settings | {} |", head.join(" | "));
        let _ = writeln!(s, "|---|---|{}", "---|".repeat(budgets.len()));
        for c in group {
            let Some(g) = c.segments.first() else {
                continue;
            };
            let cols: Vec<String> = g
                .budgets
                .iter()
                .map(|b| {
                    format!(
                        "{:.2} · {}",
                        b.reached_share,
                        iqm_ci(b.error_mm_iqm, b.error_mm_ci95)
                    )
                })
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                self.shown_cell(c),
                settings_label(&c.settings),
                cols.join(" | ")
            );
        }
        s
    }

    /// Which settings each learner ran with, where they are not the reference ones.
    fn markdown_settings(&self, s: &mut String) {
        let mut rows: Vec<(&str, &str, &str)> = Vec::new();
        for c in &self.cells {
            if c.settings != "reference"
                && !c.settings.is_empty()
                && !rows.iter().any(|r| r.0 == c.learner && r.1 == c.scenario)
            {
                rows.push((&c.learner, &c.scenario, &c.settings));
            }
        }
        let _ = writeln!(s, "## Settings\n");
        if rows.is_empty() {
            let _ = writeln!(s, "Every learner ran with its reference settings.\n");
            return;
        }
        let _ = writeln!(
            s,
            "Learners ran with their reference settings except these (tuned files were chosen \
             by `throwlab tune` on seeds 1000…1031, disjoint from the evaluation seeds; each \
             file records its tuning):\n"
        );
        let _ = writeln!(s, "| learner | scenario | settings |");
        let _ = writeln!(s, "|---|---|---|");
        for (l, sc, set) in rows {
            let _ = writeln!(s, "| {} | {sc} | {} |", self.shown(l), settings_label(set));
        }
        let _ = writeln!(s);
    }

    /// One CSV row per (learner, scenario, preset, segment).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "learner,learner_class,scenario,preset,rank,segment,seeds,throws_to_epsilon_median,throws_to_epsilon_p90,success_rate,held_fraction_median,final_error_mm_median,final_error_mm_p90,violations,saturated_ticks_per_throw,failed_throws,update_micros_median,first_throw_error_mm_median\n",
        );
        for c in &self.cells {
            for g in &c.segments {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.1},{}",
                    c.learner,
                    c.learner_class,
                    c.scenario,
                    c.preset,
                    c.rank,
                    g.segment,
                    g.seeds,
                    g.throws_to_epsilon_median,
                    g.throws_to_epsilon_p90,
                    g.success_rate,
                    g.held_fraction_median,
                    g.final_error_mm_median,
                    g.final_error_mm_p90,
                    g.violations,
                    g.saturated_ticks_per_throw,
                    g.failed_throws,
                    g.update_micros_median,
                    g.first_throw_error_mm_median
                );
            }
        }
        s
    }

    /// The figures: (file stem, SVG) per (scenario, preset), then the performance profile
    /// (when the board has its per-seed scores, that is, from a run).
    pub fn figures(&self) -> Result<Vec<(String, String)>, figures::FigureError> {
        let mut out: Vec<(String, String)> = self
            .curves
            .iter()
            .map(|((sc, p), curves)| {
                let title = format!(
                    "Error per throw, {sc} / {p}, {} seeds (median, p10-p90)",
                    self.seeds
                );
                Ok((figure_stem(sc, p), figures::learner_curves(curves, &title)?))
            })
            .collect::<Result<_, figures::FigureError>>()?;
        for ((sc, p), curves) in &self.curves {
            if !self
                .cell_group(sc, p)
                .iter()
                .any(|c| c.segments.iter().any(|g| !g.budgets.is_empty()))
            {
                continue;
            }
            let title = format!(
                "Learning curves, {sc} / {p}, {} seeds (IQM, 95 % CI)",
                self.seeds
            );
            out.push((
                learning_stem(sc, p),
                figures::learning_curves(curves, &title)?,
            ));
        }
        for ((sc, p), points) in &self.first_throws {
            let title = format!(
                "First-throw error at unseen goals, {sc} / {p}, {} seeds (dark 0 mm to yellow {} mm and above; +: learned goals)",
                self.seeds,
                figures::FIRST_THROW_COLOUR_TOP_MM
            );
            out.push((
                first_throw_stem(sc, p),
                figures::first_throw_map(points, &GENERALIZE_LEARNED_GOALS, &title)?,
            ));
        }
        let scores: Vec<(String, Vec<f64>)> = self
            .overall
            .iter()
            .map(|r| (r.learner.clone(), profile_scores(&self.cells, &r.learner)))
            .filter(|(_, v)| !v.is_empty())
            .collect();
        if !scores.is_empty() {
            let title = format!(
                "Performance profile: final error over all cells, {} seeds",
                self.seeds
            );
            out.push((
                PROFILE_STEM.to_owned(),
                figures::performance_profile(&scores, PROFILE_TAUS_MM, &title)?,
            ));
        }
        Ok(out)
    }

    /// Writes leaderboard.md, leaderboard.json, leaderboard.csv, figures/*.svg and the web
    /// page index.html ([`super::html`]) into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), LeaderboardError> {
        let put = |path: &Path, text: &str| {
            std::fs::write(path, text).map_err(|source| io_error(path, source))
        };
        let fig_dir = dir.join("figures");
        std::fs::create_dir_all(&fig_dir).map_err(|source| io_error(&fig_dir, source))?;
        put(&dir.join("leaderboard.md"), &self.to_markdown())?;
        put(
            &dir.join("leaderboard.json"),
            &serde_json::to_string_pretty(self)?,
        )?;
        put(&dir.join("leaderboard.csv"), &self.to_csv())?;
        let figures = self.figures()?;
        for (stem, svg) in &figures {
            put(&fig_dir.join(format!("{stem}.svg")), svg)?;
        }
        put(&dir.join(super::html::HTML_FILE), &self.to_html(&figures)?)
    }
}

/// The error of writing `path`.
/// `tuned: eval/tuned/x/y.toml` as a Markdown link-free label.
fn settings_label(settings: &str) -> String {
    match settings.strip_prefix("tuned: ") {
        Some(path) => format!("tuned (`{path}`)"),
        None if settings.is_empty() => "reference".into(),
        None => settings.to_owned(),
    }
}

/// The file stem of the learning-curve figure of a (scenario, preset).
pub fn learning_stem(scenario: &str, preset: &str) -> String {
    format!("learning_{}", figure_stem(scenario, preset))
}

fn io_error(path: &Path, source: std::io::Error) -> LeaderboardError {
    LeaderboardError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// File stem of the first-throw map of a (scenario, preset) (the `generalize` scenario).
pub fn first_throw_stem(scenario: &str, preset: &str) -> String {
    format!("first_throw_{scenario}_{preset}")
}

/// File stem of the figure of a (scenario, preset).
pub fn figure_stem(scenario: &str, preset: &str) -> String {
    format!("errors_{scenario}_{preset}")
}

/// The learners of the first-throw figure (issue #14), where they are in the run: the
/// model alone, the base learners and the transfer learners.
pub const FIRST_THROW_LEARNERS: [&str; 5] = [
    MODEL_INVERSE.name,
    NEWTON_ILC.name,
    VIRTUAL_GOAL.name,
    NEWTON_ILC_TRANSFER.name,
    VIRTUAL_GOAL_TRANSFER.name,
];

/// First throws at unseen goals of one (scenario, preset): per learner, (goal m, ‖e‖ mm).
pub type FirstThrowSet = ((String, String), Vec<(String, crate::figures::FirstThrows)>);

/// Error curves of one (scenario, preset): per learner, ‖e‖ per throw per seed.
pub type CurveSet = ((String, String), Vec<(String, figures::SeedCurves)>);
