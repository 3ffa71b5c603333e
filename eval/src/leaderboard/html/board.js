// The throwlab leaderboard page: builds every table from the JSON block #board-data.
// Every string reaches the page through textContent or an attribute, never as markup.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("board-data").textContent);
  const b = data.board;
  const main = document.getElementById("board");
  const CLASSES = ["model-based", "model-free", "black-box", "rl"];

  // el("td", {class: "num"}, child...): children are nodes or text.
  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v !== undefined && v !== null) e.setAttribute(k, String(v));
    }
    for (const c of children) {
      if (c === undefined || c === null) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }
  const finite = (v) => typeof v === "number" && Number.isFinite(v);
  const fx = (d) => (v) => (finite(v) ? v.toFixed(d) : "–");
  const f0 = fx(0), f1 = fx(1), f2 = fx(2), f3 = fx(3);
  const pct = (v) => (finite(v) ? (v * 100).toFixed(1) + " %" : "–");
  const withCi = (f) => (v, ci) =>
    f(v) + (ci && finite(ci[0]) && finite(ci[1]) ? " [" + f(ci[0]) + ", " + f(ci[1]) + "]" : " [–]");
  const ci1 = withCi(f1), ci3 = withCi(f3);
  const classOf = {};
  for (const c of b.cells) classOf[c.learner] = c.learner_class;
  for (const r of b.overall) classOf[r.learner] = r.learner_class;
  const unverified = new Set(b.unverified_learners || []);
  const partial = new Set(b.cells.filter((c) => c.coverage).map((c) => c.learner));
  const shown = (name) => name + (unverified.has(name) ? " †" : "") + (partial.has(name) ? " ‡" : "");

  // The learner's name, and one click away its settings and tuning records.
  function learnerDetails(name, cells) {
    const body = [];
    for (const c of cells) {
      const label = c.settings || "reference";
      body.push(el("div", {}, (cells.length > 1 ? c.scenario + " / " + c.preset + ": " : "settings: ") + label +
        (c.coverage ? " (" + c.coverage + ")" : "")));
      const path = label.startsWith("tuned: ") ? label.slice(7) : null;
      if (path && data.tuned_files[path]) body.push(el("pre", {"data-kind": "tuned"}, data.tuned_files[path]));
    }
    const ref = data.reference_settings[name];
    if (ref) body.push(el("div", {}, "reference settings:"), el("pre", {"data-kind": "reference"}, ref));
    if (!body.length) body.push(el("div", {}, "no settings recorded"));
    const uniq = [];
    for (const n of body) if (!(n.tagName === "PRE" && uniq.some((u) => u.tagName === "PRE" && u.textContent === n.textContent))) uniq.push(n);
    return el("details", {}, el("summary", {}, shown(name)), ...uniq);
  }

  // A sortable table: columns [{label, value(row) → number|string, cell(row) → text|node, num}].
  function table(id, columns, rows, rowAttrs) {
    const head = el("tr", {});
    const tbody = el("tbody", {});
    const t = el("table", {id: id}, el("thead", {}, head), tbody);
    columns.forEach((col, i) => {
      const th = el("th", {scope: "col", "aria-sort": "none"}, el("button", {type: "button"}, col.label));
      th.querySelector("button").addEventListener("click", () => sortBy(t, columns, i, th));
      head.append(th);
    });
    for (const r of rows) {
      const tr = el("tr", rowAttrs(r));
      columns.forEach((col) => {
        const v = col.cell(r);
        const td = el("td", {class: col.num ? "num" : col.ci ? "ci" : null}, v);
        const key = col.value(r);
        td.dataset.sort = typeof key === "number" ? (finite(key) ? String(key) : "") : key == null ? "" : String(key);
        tr.append(td);
      });
      tbody.append(tr);
    }
    return el("div", {class: "table-wrap"}, t);
  }

  // Click: ascending, again: descending. Missing values sort last either way; ties keep
  // their order (the rank order the table was built in).
  function sortBy(t, columns, i, th) {
    const descending = th.getAttribute("aria-sort") === "ascending";
    for (const h of t.tHead.rows[0].cells) h.setAttribute("aria-sort", "none");
    th.setAttribute("aria-sort", descending ? "descending" : "ascending");
    const numeric = columns[i].numericSort !== false && typeof columns[i].value(null) !== "string";
    const rows = Array.from(t.tBodies[0].rows);
    const key = (tr) => tr.cells[i].dataset.sort;
    rows.sort((x, y) => {
      const a = key(x), c = key(y);
      if (a === "" || c === "") return (a === "") - (c === "");
      const d = numeric ? Number(a) - Number(c) : a.localeCompare(c);
      return descending ? -d : d;
    });
    t.tBodies[0].append(...rows);
  }

  // Columns: value(null) tells the sort whether a column is numeric.
  const col = (label, get, show, opts) => Object.assign({
    label, value: (r) => (r === null ? 0 : get(r)), cell: (r) => show(get(r), r), num: true}, opts || {});
  const text = (label, get, show) => ({label, value: (r) => (r === null ? "" : get(r)),
    cell: (r) => (show ? show(r) : get(r)), num: false});

  function figure(stem, caption) {
    const uri = data.figures[stem];
    if (!uri) return null;
    return el("figure", {}, el("img", {src: uri, alt: caption, "data-stem": stem, loading: "eager"}),
      el("figcaption", {}, caption));
  }

  function section(title, attrs, ...children) {
    return el("section", attrs, el("h2", {}, title), ...children);
  }

  // The run.
  const episodes = b.cells.reduce((n, c) => n + (c.segments.length ? c.segments[0].seeds : 0), 0);
  document.getElementById("run").textContent =
    "throwlab leaderboard --seeds " + b.seeds + " --scenarios " + b.scenarios.join(",") +
    " --presets " + b.presets.join(",") + " --learners " + b.learners.join(",") + " · ε = " +
    f1(b.epsilon * 1e3) + " mm · " + episodes + " episodes · wall time " + f1(b.wall_seconds) +
    " s on " + b.threads + " threads (timing varies from run to run; everything else is deterministic).";

  // Filters: learner class (rows) and preset (sections).
  const filters = document.getElementById("filters");
  const present = CLASSES.filter((c) => Object.values(classOf).includes(c));
  const boxes = present.map((c) => {
    const box = el("input", {type: "checkbox", id: "class-" + c, "data-class": c});
    box.checked = true;
    filters.append(el("label", {}, box, " " + c));
    return box;
  });
  const presetSelect = el("select", {id: "preset-filter"}, el("option", {value: ""}, "every preset"),
    ...b.presets.map((p) => el("option", {value: p}, p)));
  filters.append(el("label", {}, "preset ", presetSelect));
  function applyFilters() {
    const on = new Set(boxes.filter((x) => x.checked).map((x) => x.dataset.class));
    for (const tr of main.querySelectorAll("tbody tr[data-class]")) tr.hidden = !on.has(tr.dataset.class);
    const p = presetSelect.value;
    for (const s of main.querySelectorAll("section[data-preset]")) s.hidden = p !== "" && s.dataset.preset !== p;
    for (const tr of main.querySelectorAll("tbody tr[data-preset]")) tr.hidden = p !== "" && tr.dataset.preset !== p;
  }
  for (const x of [...boxes, presetSelect]) x.addEventListener("change", applyFilters);

  const learnerRow = (r) => ({"data-learner": r.learner, "data-class": r.learner_class || classOf[r.learner]});
  const cellsOf = (name) => b.cells.filter((c) => c.learner === name);

  // Overall.
  main.append(section("Overall (mean over " + b.scenarios.length * b.presets.length + " scenario × preset cells)", {id: "overall"},
    el("p", {class: "note"}, "Rank: mean over cells of the mean over segments of the median throws to ε, then of the final error. Click a column to sort, click again to reverse."),
    table("overall-table", [
      col("rank", (r) => r.rank, String),
      text("learner", (r) => r.learner, (r) => learnerDetails(r.learner, cellsOf(r.learner).filter((c) => c.settings && c.settings !== "reference"))),
      text("class", (r) => r.learner_class),
      col("throws to ε (mean of medians)", (r) => r.throws_to_epsilon, f1),
      col("success rate", (r) => r.success_rate, f2),
      col("final error mm", (r) => r.final_error_mm, f1),
      col("violations", (r) => r.violations, String),
      col("failed throws", (r) => r.failed_throws, String),
    ], b.overall.slice().sort((x, y) => x.rank - y.rank), learnerRow)));

  // Over all cells (rliable).
  const stats = b.overall_statistics || [];
  const statsRow = (r) => ({"data-learner": r.learner, "data-class": classOf[r.learner]});
  main.append(section("Over all cells (rliable)", {id: "statistics"},
    el("p", {class: "note"}, "Per (scenario, preset, segment) cell, scores normalised before pooling: throws to ε ÷ (segment length + 1), exactly 1 when ε was never reached (censored). Censored: share of runs that never reached ε. Mean rank: rank in every cell by the IQM of throws to ε then of the final error, averaged over cells. Final error in mm. 95 % stratified-bootstrap intervals. Lower is better everywhere."),
    table("statistics-table", [
      text("learner", (r) => r.learner, (r) => shown(r.learner)),
      text("class", (r) => classOf[r.learner] || ""),
      col("cells", (r) => r.tasks, String),
      col("scores", (r) => r.runs, String),
      col("censored", (r) => r.censored_share, pct),
      col("throws to ε ÷ (length + 1), IQM [95 % CI]", (r) => r.throws_fraction_iqm, (v, r) => ci3(v, r.throws_fraction_iqm_ci95), {num: false, ci: true}),
      col("throws to ε ÷ (length + 1), mean [95 % CI]", (r) => r.throws_fraction_mean, (v, r) => ci3(v, r.throws_fraction_mean_ci95), {num: false, ci: true}),
      col("mean rank", (r) => r.mean_rank, f1),
      col("final error mm, IQM [95 % CI]", (r) => r.final_error_mm_iqm, (v, r) => ci1(v, r.final_error_mm_ci95), {num: false, ci: true}),
    ], stats, statsRow),
    stats.length && stats.every((r) => !finite(r.throws_fraction_mean))
      ? el("p", {class: "note", id: "statistics-predate"}, "This board's leaderboard.json was written before the normalised statistics (censored, throws to ε ÷ (length + 1)), which need its per-seed scores: rerun its command to fill them. The mean rank is recomputed from its cells.")
      : null,
    improvement(), figure("performance_profile", "Performance profile: share of segments (all cells and seeds) whose final error is ≤ τ")));

  function improvement() {
    const t = b.probability_of_improvement;
    if (!t || !t.learners || !t.learners.length) return null;
    return el("div", {},
      el("h3", {}, "Probability of improvement (final error)"),
      el("p", {class: "note"}, "P(row has a smaller final error than column) on a random seed, averaged over the cells both have (ties count ½)."),
      el("div", {class: "table-wrap"}, el("table", {id: "improvement-table"},
        el("thead", {}, el("tr", {}, el("th", {}, "P(row < column)"), ...t.learners.map((l) => el("th", {}, shown(l))))),
        el("tbody", {}, ...t.learners.map((l, i) => el("tr", {}, el("th", {}, shown(l)),
          ...t.probability[i].map((p) => el("td", {class: "num"}, f2(p)))))))));
  }

  // What the model is worth.
  if ((b.model_worth || []).length) {
    const best = (x) => (x ? shown(x.learner) + " (" + f1(x.throws_to_epsilon_iqm) + ")" : "–");
    const delta = (d) => (d ? ci1(d.iqm, d.ci95) : "–");
    main.append(section("What the model is worth", {id: "model-worth"},
      el("p", {class: "note"}, "Per cell and segment, the best learner of each class (IQM of throws to ε) and Δ = its throws to ε minus the best model-based learner's, the IQM over seeds of paired differences with a 95 % paired bootstrap interval. Δ > 0: the model saves that many throws."),
      table("model-worth-table", [
        text("scenario / preset", (r) => r.scenario + " / " + r.preset),
        text("segment", (r) => r.segment),
        text("best model-based", (r) => best(r.model_based)),
        text("best model-free", (r) => best(r.model_free)),
        col("Δ model-free − model-based [95 % CI]", (r) => (r.model_free_minus_model_based || {}).iqm, (v, r) => delta(r.model_free_minus_model_based), {num: false, ci: true}),
        text("best black-box", (r) => best(r.black_box)),
        col("Δ black-box − model-based [95 % CI]", (r) => (r.black_box_minus_model_based || {}).iqm, (v, r) => delta(r.black_box_minus_model_based), {num: false, ci: true}),
      ], b.model_worth, (r) => ({"data-preset": r.preset}))));
  }

  // One section per (scenario, preset).
  for (const sc of b.scenarios) {
    for (const p of b.presets) {
      const group = b.cells.filter((c) => c.scenario === sc && c.preset === p).sort((x, y) => x.rank - y.rank);
      if (!group.length) continue;
      const segs = group[0].segments.map((s) => s.segment);
      const seg = (c, k) => c.segments[k] || {};
      const columns = [
        col("rank", (c) => c.rank, String),
        text("learner", (c) => c.learner, (c) => learnerDetails(c.learner, [c])),
        text("class", (c) => c.learner_class),
        col("score: throws to ε, mean of medians", (c) => c.score_throws_to_epsilon, f1),
      ];
      segs.forEach((name, k) => {
        const tag = segs.length > 1 ? " (" + name + ")" : "";
        columns.push(
          col("throws to ε, median" + tag, (c) => seg(c, k).throws_to_epsilon_median, f1),
          col("throws to ε, IQM [95 % CI]" + tag, (c) => seg(c, k).throws_to_epsilon_iqm, (v, c) => ci1(v, seg(c, k).throws_to_epsilon_ci95), {num: false, ci: true}),
          col("success rate" + tag, (c) => seg(c, k).success_rate, f2),
          col("final error mm, median" + tag, (c) => seg(c, k).final_error_mm_median, f1),
          col("final error mm, IQM [95 % CI]" + tag, (c) => seg(c, k).final_error_mm_iqm, (v, c) => ci1(v, seg(c, k).final_error_mm_ci95), {num: false, ci: true}));
      });
      const sum = (c, f) => c.segments.reduce((n, s) => n + (s[f] || 0), 0);
      columns.push(
        col("violations", (c) => sum(c, "violations"), String),
        col("failed throws", (c) => sum(c, "failed_throws"), String),
        col("update µs, median", (c) => (c.segments[0] || {}).update_micros_median, f0),
        col("ms per episode", (c) => c.episode_millis, f2));
      const id = "cell-" + sc + "-" + p;
      const parts = [
        el("p", {class: "note"}, "Segments: " + segs.join(" / ") + "."),
        table(id, columns, group, (c) => ({"data-learner": c.learner, "data-class": c.learner_class})),
      ];
      const budgets = group.some((c) => c.segments.some((s) => (s.budgets || []).length));
      if (budgets) parts.push(budgetTable(sc, p, group));
      parts.push(el("div", {class: "figures"},
        figure("errors_" + sc + "_" + p, "Error per throw, " + sc + " / " + p + ", " + b.seeds + " seeds (median, p10–p90)"),
        figure("learning_errors_" + sc + "_" + p, "Learning curves, " + sc + " / " + p + " (IQM, 95 % CI)"),
        figure("first_throw_" + sc + "_" + p, "First-throw error at the unseen goals, " + sc + " / " + p)));
      main.append(section(sc + " / " + p, {id: id + "-section", "data-scenario": sc, "data-preset": p}, ...parts));
    }
  }

  function budgetTable(sc, p, group) {
    const first = group.find((c) => c.segments.length && (c.segments[0].budgets || []).length);
    const budgets = first.segments[0].budgets.map((x) => x.budget);
    const at = (c, j) => ((c.segments[0] || {}).budgets || [])[j] || {};
    return el("div", {},
      el("h3", {}, "Throws to ε by budget"),
      el("p", {class: "note"}, "At each budget B: the share of seeds that reached ε within B throws · the IQM [95 % CI] of the error at B (median ‖e‖ of throws B − 4 … B, mm)."),
      table("budget-" + sc + "-" + p, [
        text("learner", (c) => c.learner, (c) => shown(c.learner)),
        text("settings", (c) => c.settings || "reference"),
        ...budgets.map((B, j) => col("B = " + B, (c) => at(c, j).error_mm_iqm,
          (v, c) => f2(at(c, j).reached_share) + " · " + ci1(v, at(c, j).error_mm_ci95), {num: false, ci: true})),
      ], group, (c) => ({"data-learner": c.learner, "data-class": c.learner_class})));
  }

  // Cost.
  main.append(section("Cost per learner (timing)", {id: "cost"}, table("cost-table", [
    text("learner", (c) => c.learner, (c) => shown(c.learner)),
    col("episodes", (c) => c.episodes, String),
    col("throws", (c) => c.throws, String),
    col("training throws per episode", (c) => c.training_throws, String),
    col("episode time total s", (c) => c.total_seconds, f2),
    col("update µs median", (c) => c.update_micros_median, f0),
    col("update µs mean", (c) => c.update_micros_mean, f0),
  ], b.costs, (c) => ({"data-learner": c.learner, "data-class": classOf[c.learner]}))));

  applyFilters();
  document.body.dataset.ready = "true";
})();
