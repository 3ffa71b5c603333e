"""Learner settings from Python (issue #12): ``Learner(name, settings=...)``,
``run_scenario(..., settings=..., tuned=...)`` and ``learner_settings``; the reference
settings given as data reproduce the default learner exactly, and bad settings raise
``InvalidConfigError`` naming the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

import throwlab


def _commands(episodes: list[dict]) -> list[tuple[float, float, float]]:
    return [
        (t["command"]["alpha"], t["command"]["beta"], t["command"]["theta_s"])
        for e in episodes
        for t in e["throws"]
    ]


def test_reference_settings_as_data_reproduce_the_default_learner() -> None:
    reference = throwlab.learner_settings("spsa")
    assert reference["source"] == "reference"
    assert math.isclose(reference["settings"]["a"], 0.3)
    given = throwlab.run_scenario("spsa", "paper", seeds=[2], settings=reference["settings"])
    default = throwlab.run_scenario("spsa", "paper", seeds=[2])
    assert _commands(given) == _commands(default)


def test_settings_change_the_learner() -> None:
    bold = throwlab.run_scenario("spsa", "paper", seeds=[2], settings={"a": 5.0})
    default = throwlab.run_scenario("spsa", "paper", seeds=[2])
    assert _commands(bold) != _commands(default)


def test_hand_stepped_learner_takes_settings() -> None:
    a = throwlab.Learner("cmaes", settings={"sigma0": 0.05, "population": 9})
    b = throwlab.Learner("cmaes")
    a.reset(1)
    b.reset(1)
    goal = (0.10, 0.30)
    # Different σ0: the second sample differs (the first is drawn around the same prior).
    a.learn(goal, a.propose(goal, None, 0), (0.11, 0.31), 0)
    b.learn(goal, b.propose(goal, None, 0), (0.11, 0.31), 0)
    assert not np.array_equal(a.propose(goal, None, 1), b.propose(goal, None, 1))


def test_tuned_settings_are_used_by_default_on_their_scenario() -> None:
    tuned = throwlab.learner_settings("cmaes", "budget")
    assert tuned["source"] == "tuned: eval/tuned/budget/cmaes.toml"
    with_tuned = throwlab.run_scenario("cmaes", "budget", seeds=[0])
    explicit = throwlab.run_scenario("cmaes", "budget", seeds=[0], settings=tuned["settings"])
    reference = throwlab.run_scenario("cmaes", "budget", seeds=[0], tuned=False)
    assert _commands(with_tuned) == _commands(explicit)
    assert _commands(with_tuned) != _commands(reference)
    assert len(with_tuned[0]["throws"]) == 400
    budgets = [b[0] for b in with_tuned[0]["metrics"][0]["error_at_budget_mm"]]
    assert budgets == [8, 16, 32, 64, 128, 256, 400]


@pytest.mark.parametrize(
    ("settings", "needle"),
    [
        ({"c": -1.0}, "`c`"),
        ({"q": 1.0}, "q"),
        ({"a": "big"}, "a"),
        ({"a": float("nan")}, "not finite"),
        ([1, 2], "dict"),
        ({1: 2.0}, "field names"),
    ],
)
def test_bad_settings_are_named(settings: object, needle: str) -> None:
    with pytest.raises(throwlab.InvalidConfigError, match=None) as e:
        throwlab.run_scenario("spsa", "paper", seeds=[0], settings=settings)  # type: ignore[arg-type]
    assert needle in str(e.value)
    with pytest.raises(ValueError):
        throwlab.Learner("spsa", settings=settings)  # type: ignore[arg-type]


def test_settings_for_a_learner_without_any() -> None:
    assert throwlab.learner_settings("model-inverse")["settings"] == {}
    with pytest.raises(throwlab.InvalidConfigError):
        throwlab.learner_settings("nope")
