"""The leaderboard's web page in a real browser (issue 27): the committed
``docs/leaderboard/index.html`` opened from ``file://`` in headless Chromium (the Debian
package at /usr/bin/chromium, driven by Playwright; never ``playwright install``): a column
sorts, the class and preset filters hide what they should, every figure loads, and the
console shows no error; and a learner named like markup (``</script>``, ``<b>``) stays
text on a page the Rust writer renders.

Chromium missing: skipped outside CI, a failure in CI (``CI`` set), where
``scripts/test.sh`` installs it. Playwright missing: skipped in the minimal-dependency run
only (``conftest.optional``).
"""

from __future__ import annotations

import json
import math
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from throwlab import _native

from conftest import optional

CHROMIUM = "/usr/bin/chromium"
REPO = Path(__file__).resolve().parents[2]
BOARD = REPO / "docs" / "leaderboard"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
EVIL = '</script><b>bold</b><img src=x onerror="window.__pwned=1">'


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    sync_api: Any = optional("playwright.sync_api")
    if not os.path.exists(CHROMIUM):
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} is missing in CI: scripts/test.sh installs it (chromium)")
        pytest.skip(f"{CHROMIUM} is missing (apt-get install -y chromium); CI runs this test")
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(profile), executable_path=CHROMIUM, headless=True, args=ARGS
        )
        yield context
        context.close()


class Page:
    """A page opened from file://, with every console error and uncaught exception."""

    def __init__(self, context: Any, path: Path) -> None:
        self.errors: list[str] = []
        self.page = context.new_page()
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(path.as_uri())
        self.page.wait_for_selector("body[data-ready=true]", timeout=30_000)

    def rows(self, table: str) -> list[str]:
        """The learners of `table`'s visible rows, in order."""
        rows: list[str] = self.page.eval_on_selector_all(
            f"#{table} tbody tr",
            "rows => rows.filter(r => r.offsetParent !== null).map(r => r.dataset.learner)",
        )
        return rows

    def click_header(self, table: str, label: str) -> None:
        self.page.locator(f"#{table} thead th button", has_text=label).first.click()


def committed() -> dict[str, Any]:
    board: dict[str, Any] = json.loads((BOARD / "leaderboard.json").read_text())
    return board


def cells(board: dict[str, Any], scenario: str, preset: str) -> list[dict[str, Any]]:
    group = [c for c in board["cells"] if c["scenario"] == scenario and c["preset"] == preset]
    return sorted(group, key=lambda c: c["rank"])


def test_the_committed_page_sorts_filters_and_shows_every_figure(browser: Any) -> None:
    board = committed()
    page = Page(browser, BOARD / "index.html")
    table = "cell-paper-paper"
    group = cells(board, "paper", "paper")
    assert page.rows(table) == [c["learner"] for c in group]

    # Sort by the first segment's median final error: ascending, then descending; ties
    # keep their order, missing values go last.
    def value(c: dict[str, Any]) -> float | None:
        v = c["segments"][0]["final_error_mm_median"]
        return None if v is None or not math.isfinite(v) else float(v)

    page.click_header(table, "final error mm, median (goal-1)")
    up = sorted(group, key=lambda c: (value(c) is None, value(c) or 0.0))
    assert page.rows(table) == [c["learner"] for c in up]
    page.click_header(table, "final error mm, median (goal-1)")
    down = sorted(up, key=lambda c: (value(c) is None, -(value(c) or 0.0)))
    assert page.rows(table) == [c["learner"] for c in down]

    # Class filter: only the model-based rows stay, in the sorted order.
    for cls in ("model-free", "black-box"):
        page.page.uncheck(f"#class-{cls}")
    model_based = [c["learner"] for c in down if c["learner_class"] == "model-based"]
    assert page.rows(table) == model_based
    assert set(page.rows("overall-table")) == {
        r["learner"] for r in board["overall"] if r["learner_class"] == "model-based"
    }
    # Preset filter: the windy sections only.
    page.page.select_option("#preset-filter", "windy")
    assert not page.page.is_visible(f"#{table}")
    assert page.page.is_visible("#cell-paper-windy")
    assert page.rows("cell-paper-windy") == [
        c["learner"] for c in cells(board, "paper", "windy") if c["learner_class"] == "model-based"
    ]
    page.page.select_option("#preset-filter", "")
    page.page.check("#class-black-box")
    assert "spsa" in page.rows(table)

    # Every figure of figures/ is on the page and loaded.
    page.page.wait_for_function("Array.from(document.images).every(i => i.complete)")
    images = page.page.eval_on_selector_all(
        "img", "imgs => imgs.map(i => [i.dataset.stem, i.naturalWidth])"
    )
    stems = sorted(p.stem for p in (BOARD / "figures").glob("*.svg"))
    assert sorted(s for s, _ in images) == stems
    assert all(width > 0 for _, width in images), images
    # One click away: a learner's settings and its tuned file's record.
    details = page.page.locator("#cell-budget-paper tbody tr[data-learner=cmaes] details")
    details.locator("summary").click()
    assert "[tuning]" in details.inner_text()
    assert page.errors == []


def test_a_learner_named_like_markup_stays_text(browser: Any, tmp_path: Path) -> None:
    board = committed()

    def rename(v: Any) -> Any:
        if isinstance(v, dict):
            return {k: rename(x) for k, x in v.items()}
        if isinstance(v, list):
            return [rename(x) for x in v]
        return EVIL if v == "spsa" else v

    (tmp_path / "leaderboard.json").write_text(json.dumps(rename(board)))
    shutil.copytree(BOARD / "figures", tmp_path / "figures")
    _native.render_leaderboard_html(tmp_path / "leaderboard.json", tmp_path / "page")
    page = Page(browser, tmp_path / "page" / "index.html")
    assert page.page.evaluate("document.querySelectorAll('b').length") == 0
    assert page.page.evaluate("window.__pwned") is None
    summary = page.page.eval_on_selector_all(
        "#overall-table tbody tr summary", "s => s.map(x => x.textContent)"
    )
    assert EVIL in summary
    assert page.errors == []
    with pytest.raises(_native.ThrowlabError, match="nope.json"):
        _native.render_leaderboard_html(tmp_path / "nope.json", tmp_path / "page")
