"""Issue 24 item 4 (and item 9's ``env=3``): a hand-stepped :class:`throwlab.Learner`
refuses non-finite or malformed input with a typed error naming the argument, and a
refused call leaves the learner as it was: its next proposal equals a fresh learner's
that saw the same valid calls."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import throwlab

NAME = "virtual-goal"
GOAL = (0.1, 0.3)
COMMAND = (-2400.0, 184.0, -0.1)
APEX = (0.11, 0.29)
NAN, INF = math.nan, math.inf


def _history(learner: throwlab.Learner) -> None:
    """Two valid throws, so that a refused call has learnt state to disturb."""
    for _ in range(2):
        learner.propose(GOAL, np.zeros(8))
        learner.learn(GOAL, COMMAND, APEX)


def _expected() -> tuple[np.ndarray, int]:
    fresh = throwlab.Learner(NAME)
    fresh.reset(5)
    _history(fresh)
    return fresh.propose(GOAL, np.zeros(8)), fresh.learned


BAD_PROPOSE: list[tuple[dict[str, Any], type[Exception], str]] = [
    ({"goal": (NAN, 0.3)}, throwlab.InvalidConfigError, "goal"),
    ({"goal": (0.1, INF)}, throwlab.InvalidConfigError, "goal"),
    ({"goal": (1e308, 0.3)}, throwlab.InvalidConfigError, "goal"),
    ({"goal": (0.1,)}, throwlab.InvalidConfigError, "goal"),
    ({"observation": [None] * 8}, throwlab.InvalidActionError, "observation"),
    ({"observation": np.zeros((2, 4))}, throwlab.InvalidActionError, "observation"),
    ({"observation": np.zeros(9)}, throwlab.InvalidActionError, "observation"),
    ({"observation": [NAN] + [0.0] * 7}, throwlab.InvalidActionError, r"observation\[0\]"),
    ({"observation": [0.0] * 7 + [INF]}, throwlab.InvalidActionError, r"observation\[7\]"),
    ({"observation": ["a"] * 8}, throwlab.InvalidActionError, "observation"),
    (
        {"observation": np.ma.masked_array(np.zeros(8), mask=[1] + [0] * 7)},
        throwlab.InvalidActionError,
        "masked",
    ),
]


@pytest.mark.parametrize("method", ["propose", "propose_normalized"])
@pytest.mark.parametrize(("bad", "error", "match"), BAD_PROPOSE)
def test_bad_proposal_input_is_refused_and_leaves_the_learner_unchanged(
    method: str, bad: dict[str, Any], error: type[Exception], match: str
) -> None:
    learner = throwlab.Learner(NAME)
    learner.reset(5)
    _history(learner)
    args = {"goal": GOAL, "observation": np.zeros(8), **bad}
    with pytest.raises(error, match=match) as info:
        getattr(learner, method)(args["goal"], args["observation"])
    assert isinstance(info.value, throwlab.ThrowlabError)
    expected, learned = _expected()
    assert learner.learned == learned
    np.testing.assert_array_equal(learner.propose(GOAL, np.zeros(8)), expected)


BAD_LEARN: list[tuple[dict[str, Any], type[Exception], str]] = [
    ({"measured_apex": (NAN, 0.3)}, throwlab.InvalidConfigError, "measured_apex"),
    ({"measured_apex": (0.1, INF)}, throwlab.InvalidConfigError, "measured_apex"),
    ({"measured_apex": (0.1, -INF)}, throwlab.InvalidConfigError, "measured_apex"),
    ({"measured_apex": (1e308, 0.3)}, throwlab.InvalidConfigError, "measured_apex"),
    ({"goal": (NAN, 0.3)}, throwlab.InvalidConfigError, "goal"),
    ({"goal": (0.1, 1e308)}, throwlab.InvalidConfigError, "goal"),
    ({"command": (NAN, 184.0, -0.1)}, throwlab.InvalidActionError, "alpha"),
    ({"command": (-2400.0, INF, -0.1)}, throwlab.InvalidActionError, "beta"),
    ({"command": (5.0, 184.0, -0.1)}, throwlab.InvalidActionError, "alpha"),
    ({"command": (-2400.0, 184.0, 0.5)}, throwlab.InvalidActionError, "theta_s"),
    ({"command": (1.0, 2.0)}, throwlab.InvalidConfigError, "command"),
]


@pytest.mark.parametrize(("bad", "error", "match"), BAD_LEARN)
def test_bad_learning_input_is_refused_and_leaves_the_learner_unchanged(
    bad: dict[str, Any], error: type[Exception], match: str
) -> None:
    learner = throwlab.Learner(NAME)
    learner.reset(5)
    _history(learner)
    args = {"goal": GOAL, "command": COMMAND, "measured_apex": APEX, **bad}
    with pytest.raises(error, match=match) as info:
        learner.learn(args["goal"], args["command"], args["measured_apex"])
    assert isinstance(info.value, throwlab.ThrowlabError)
    expected, learned = _expected()
    assert learner.learned == learned
    np.testing.assert_array_equal(learner.propose(GOAL, np.zeros(8)), expected)


def test_a_missing_measurement_is_still_learnt() -> None:
    learner = throwlab.Learner(NAME)
    learner.learn(GOAL, COMMAND, None)
    assert learner.learned == 1


@pytest.mark.parametrize("env", [3, "paper", object(), None.__class__])
def test_a_learner_env_that_is_not_an_env_is_named(env: Any) -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="env must be a throwlab.ThrowEnv"):
        throwlab.Learner(NAME, env=env)


def test_a_learner_env_may_be_wrapped() -> None:
    import gymnasium as gym

    env = gym.wrappers.TimeLimit(throwlab.ThrowEnv(action_box="wide"), 10)
    learner = throwlab.Learner(NAME, env=env)
    assert learner.action_box[0] == tuple(env.unwrapped.config["action_box"]["alpha"])
