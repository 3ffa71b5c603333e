"""``bindings/examples/learning_curves.py`` (issue 25, item 3): the checkpoints, the
throws-to-a-level counting and its interval over seeds, and the report written from the
CSV rows (no training here: scripts/run-examples.sh runs the script with a tiny budget)."""

from __future__ import annotations

import importlib.util
import json
import pathlib
from types import ModuleType

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def curves() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "learning_curves", EXAMPLES / "learning_curves.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_checkpoints_are_log_spaced_and_end_at_the_budget() -> None:
    lc = curves()
    assert lc.checkpoints(4000) == [1000, 1414, 2000, 2828, 4000]
    assert lc.checkpoints(5000) == [1000, 1414, 2000, 2828, 4000, 5000]
    assert lc.checkpoints(1000) == [1000]
    assert lc.checkpoints(16) == [16]
    with pytest.raises(ValueError, match="at least 1 throw"):
        lc.checkpoints(0)


def rows(agent: str, seed: int, medians: list[float]) -> list[dict[str, object]]:
    throws = [1000, 1414, 2000, 2828, 4000]
    return [{"agent": agent, "seed": seed, "throws": t, "median_mm": m, "p90_mm": 2 * m,
             "miss_share": 0.0, "wall_s": 1.0} for t, m in zip(throws, medians)]


def test_throws_to_a_level_is_the_first_checkpoint_at_or_below_it() -> None:
    lc = curves()
    curve = rows("a", 0, [60.0, 5.0, 6.0, 1.9, 1.0])
    assert lc.throws_to(curve, 5.0) == 1414  # at the level counts
    assert lc.throws_to(curve, 2.0) == 2828
    assert lc.throws_to(curve, 0.5) is None


def test_the_interval_over_seeds_counts_a_seed_that_never_reached_as_above_all() -> None:
    lc = curves()
    assert lc.interval([2000, 1000, 4000]) == {
        "per_seed": [2000, 1000, 4000], "median": 2000, "min": 1000, "max": 4000}
    assert lc.interval([2000, None, 4000])["median"] == 4000
    assert lc.interval([2000, None, None]) == {
        "per_seed": [2000, None, None], "median": None, "min": 2000, "max": None}


def test_the_report_summarises_every_csv_in_the_folder(tmp_path: pathlib.Path) -> None:
    pytest.importorskip("matplotlib")
    lc = curves()
    lc.write_rows(tmp_path / "curves-a.csv", rows("a", 0, [60, 9, 4, 3, 1.5])
                  + rows("a", 1, [70, 20, 8, 4, 2.5]) + rows("a", 2, [50, 4, 3, 1.9, 1.2]))
    lc.write_rows(tmp_path / "curves-b.csv", rows("b", 0, [90, 80, 70, 60, 50]))
    summary = lc.report(tmp_path)
    a = summary["a"]
    assert a["seeds"] == [0, 1, 2] and a["budget"] == 4000
    assert a["curve"][1] == {"throws": 1414, "median_mm": 9, "min_mm": 4, "max_mm": 20}
    assert a["throws_to_5mm"] == {"per_seed": [2000, 2828, 1414], "median": 2000,
                                  "min": 1414, "max": 2828}
    assert a["throws_to_2mm"]["per_seed"] == [4000, None, 2828]
    assert summary["b"]["throws_to_5mm"]["median"] is None
    assert json.loads((tmp_path / "curves.json").read_text())["a"]["final_median_mm"] == [1.5, 2.5, 1.2]
    table = (tmp_path / "curves.md").read_text()
    assert "| a | 4,000 | 0, 1, 2 | 1.5, 2.5, 1.2 | 2.0 k [1.4 k, 2.8 k] (3/3 seeds) |" in table
    assert "never [never, never] (0/1 seeds)" in table
    svg = (tmp_path / "curves.svg").read_text()
    assert svg.startswith("<?xml") and "training throws" in svg
    # the same rows give the same figure (no date, a fixed hash salt)
    lc.report(tmp_path)
    assert (tmp_path / "curves.svg").read_text() == svg


def test_every_goal_agent_names_a_goal_algorithm_and_an_existing_recipe() -> None:
    lc = curves()
    goal = {a: v for a, v in lc.AGENTS.items() if v[0] in lc.sb3_zoo.GOAL_ALGOS}
    assert set(goal) == {"sb3-sac-her", "sb3-sac-small", "sb3-td3-her"}
    assert goal["sb3-td3-her"] == ("td3-her", "td3_her.yml")
    for kind, recipe in goal.values():
        assert recipe is not None and (lc.sb3_zoo.HYPERPARAMS_DIR / recipe).is_file()
    assert {v[0] for v in lc.AGENTS.values()} <= {"sb3", "tch", *lc.sb3_zoo.GOAL_ALGOS}


def test_save_writes_the_model_under_the_name_sb3_compare_loads(tmp_path: pathlib.Path) -> None:
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("matplotlib")
    lc = curves()
    lc.main(["--agents", "sb3-ppo", "--seeds", "3", "--max-budget", "1000", "--eval-throws", "8",
             "--out", str(tmp_path / "curves"), "--save", str(tmp_path / "models")])
    spec = importlib.util.spec_from_file_location("sb3_compare", EXAMPLES / "sb3_compare.py")
    assert spec is not None and spec.loader is not None
    compare = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(compare)
    path = tmp_path / "models" / compare.model_file("ppo", 3)
    assert path.is_file()
    from stable_baselines3 import PPO

    model = PPO.load(path, device="cpu")
    # the saved model is the run's last: it trained at least the budget's throws
    assert model.num_timesteps >= 1000
    import csv

    with open(tmp_path / "curves" / "curves-sb3-ppo.csv", encoding="utf-8") as f:
        last = list(csv.DictReader(f))[-1]
    # the curve's last point is the saved model (PPO finishes its rollout past the
    # budget), whose throws the board then counts, scored after its last update
    assert last["seed"] == "3" and int(last["throws"]) == model.num_timesteps >= 1000
    again = lc.sb3_zoo.evaluate(model, 8, lc.sb3_zoo.EVAL_SEED)
    assert float(last["median_mm"]) == again["median_error_mm"]
    assert float(last["p90_mm"]) == again["p90_error_mm"]
