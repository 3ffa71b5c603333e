"""Keyword arguments → a validated Rust ``EnvConfig`` (as TOML text).

Precedence, lowest first: the preset's defaults, ``config_file`` (TOML, the format of
``EnvConfig::from_toml_str``), the ``config`` mapping (same shape, nested dicts), then the
explicit keyword arguments (``preset``, ``goals``/``goal``, ``max_throws`` ...). Every field
of the Rust configuration is reachable; unknown keys and bad values raise
:class:`throwlab.InvalidConfigError` with the Rust message, which names the field.

No TOML is parsed here: the file's text and the overrides (as JSON) go to Rust
(``_native.resolve_config``), which merges them as ``EnvConfig::from_toml_str`` does.
"""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import _native
from ._native import InvalidConfigError

__all__ = ["GoalsArg", "build_config", "goal_schedule"]

GoalsArg = str | Mapping[str, Any] | None

# The paper's schedule, as Rust defines it (`GoalSchedule::paper()`): the default config's.
PAPER_GOALS: dict[str, Any] = json.loads(_native.config_json(""))["goals"]


def _pair(goal: Any, what: str) -> list[float]:
    try:
        x, y = (float(v) for v in goal)
    except (TypeError, ValueError) as e:
        raise InvalidConfigError(f"{what} must be an (x, y) pair of numbers, got {goal!r}") from e
    return [x, y]


def goal_schedule(goals: GoalsArg, goal: Any = None) -> dict[str, Any]:
    """The Rust ``GoalSchedule`` (as a dict) for the ``goals``/``goal`` arguments.

    ``"paper"``: (0.10, 0.30) m, then (0.15, 0.35) m from throw 18. ``"random"``: a goal
    per episode drawn uniformly from G = [0.10, 0.25] × [0.30, 0.36] m. ``"fixed"`` (or
    ``goals=None``) with ``goal=(x, y)``. ``"cycle"`` with ``goal=[(x, y), ...]`` (one throw
    per goal, repeating). A mapping is passed through as the schedule itself, e.g.
    ``{"kind": "switch", "first": [...], "second": [...], "switch_at": 10}``.
    """
    if isinstance(goals, Mapping):
        if goal is not None:
            raise InvalidConfigError("pass either goals=<mapping> or goal=..., not both")
        return dict(goals)
    if goals is None or goals == "fixed":
        if goal is None:
            raise InvalidConfigError('goals="fixed" needs goal=(x, y)')
        return {"kind": "fixed", "goal": _pair(goal, "goal")}
    if goals == "paper":
        return copy.deepcopy(PAPER_GOALS)
    if goals == "random":
        (x0, x1), (y0, y1) = _native.STANDARD_GOAL_REGION
        return {"kind": "random", "region": {"x": [x0, x1], "y": [y0, y1]}}
    if goals == "cycle":
        if not isinstance(goal, Sequence) or len(goal) == 0:
            raise InvalidConfigError('goals="cycle" needs goal=[(x, y), ...] with at least one goal')
        return {
            "kind": "cycle",
            "goals": [_pair(g, "goal") for g in goal],
            "throws_per_goal": 1,
        }
    raise InvalidConfigError(
        f"unknown goal schedule {goals!r}: use 'paper', 'random', 'fixed' (with goal=...), "
        "'cycle' (with goal=[...]) or a mapping"
    )


def build_config(
    *,
    preset: str | None = None,
    goals: GoalsArg = None,
    goal: Any = None,
    max_throws: int | None = None,
    terminate_on_success: bool | None = None,
    success_tolerance: float | None = None,
    record_trace: bool | None = None,
    action_box: str | Mapping[str, Any] | None = None,
    observation: str | None = None,
    reward: str | None = None,
    reward_clip: float | None = None,
    config: Mapping[str, Any] | None = None,
    config_file: str | os.PathLike[str] | None = None,
) -> str:
    """The complete, validated configuration as TOML text (see the module doc).

    ``action_box`` is a name (``"rl"``, the default, or ``"wide"``) or a mapping of
    ``alpha``/``beta``/``theta_s`` ranges (a partial one overrides the default box);
    ``observation`` is ``"scaled"`` (default) or ``"raw"``; ``reward`` is ``"epsilon"``
    (default) or ``"metres"``; ``reward_clip`` the ε reward's clip (default 20). Rust
    validates every value and names the field of a bad one."""
    file_text = None
    if config_file is not None:
        try:
            with open(config_file, encoding="utf-8") as f:
                file_text = f.read()
        except OSError as e:
            raise InvalidConfigError(f"cannot read config file {config_file!s}: {e}") from e
    if config is None:
        overrides: dict[str, Any] = {}
    elif isinstance(config, Mapping):
        overrides = copy.deepcopy(dict(config))
    else:
        raise InvalidConfigError(
            f"config must be a mapping of config fields, got {type(config).__name__}"
        )
    if preset is not None:
        overrides["preset"] = preset
    if goals is not None or goal is not None:
        overrides["goals"] = goal_schedule(goals, goal)
    for key, value in (
        ("max_throws", max_throws),
        ("terminate_on_success", terminate_on_success),
        ("success_tolerance", success_tolerance),
        ("record_trace", record_trace),
        ("action_box", action_box),
        ("observation", observation),
        ("reward", reward),
        ("reward_clip", reward_clip),
    ):
        if value is not None:
            overrides[key] = value
    try:
        text = json.dumps(overrides, allow_nan=False, default=_json_default)
    except (TypeError, ValueError) as e:
        where, what = _bad_value(overrides) or ("", str(e))
        raise InvalidConfigError(
            f"config field `{where}` {what}: config values must be finite numbers, "
            "strings, booleans, lists or mappings"
        ) from e
    return _native.resolve_config(file_text, text)


def _bad_value(value: Any, path: str = "") -> tuple[str, str] | None:
    """The dotted path of the first value JSON cannot encode in ``value`` (a NaN or an
    infinity, an object that is not a config value) and what is wrong with it."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            if not isinstance(key, str):
                return path or "<top>", f"has a key {key!r} that is not a str"
            found = _bad_value(item, f"{path}.{key}" if path else key)
            if found:
                return found
        return None
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        for k, item in enumerate(value):
            found = _bad_value(item, f"{path}[{k}]")
            if found:
                return found
        return None
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return path, f"= {value!r} is not finite"
    if value is None or isinstance(value, (bool, int, float, str)):
        return None
    return path, f"is a {type(value).__name__}, not a config value"


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a config value")
