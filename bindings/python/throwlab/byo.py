"""Bring your own learner: a Python object run by the Rust runner, ranked beside the Rust
learners (SPEC §10, §11).

A learner is any object with three methods (:class:`PythonLearner`)::

    reset(seed)                                    # a new episode (seed: int)
    propose(goal, observation, throw_index)        # -> (alpha, beta, theta_s)
    learn(goal, command, measured_apex, throw_index)

``goal`` is the (x, y) of the throw in m, ``observation`` the env's observation (float64
of shape (8,), the layout of ``throwlab_env::env`` in the scenario env's observation form:
the default scaled form of SPEC §7, as ``ThrowEnv`` shows it), ``throw_index`` 0-based, ``command``
the (alpha, beta, theta_s) that was thrown and ``measured_apex`` the camera's (x, y) in m,
or None when the throw gave no measurement. Optional attributes: ``name`` (str, default
the class name), ``training_throws`` (int >= 0, throws spent before the episode; default
0), both read once when a run starts, ``learner_class`` (its class on the leaderboard:
``"model-based"``, ``"model-free"``, ``"black-box"`` or ``"rl"``, SPEC §10; a learner put
on the board needs one unless its name is ``py-`` plus a registry name), and
``trajectory_parameter`` (None or the model's
u = (alpha, beta, theta_s, t_t), read after every throw for the ‖Δu‖ column; without it
the runner completes u from the command, as for the Rust model-free learners).

:func:`throwlab.run_scenario` runs it with the Rust runner (``Runner::run_episode``: the
scenario's env seeds, the same records and metrics as a Rust learner), one episode per
seed in seed order on the same object (``reset(seed)`` before each). An exception raised
in one of its methods stops the run at that throw and is re-raised as
:class:`throwlab.LearnerError` naming the learner, the throw and the seed, with the
original as ``__cause__``; a command that is not one (not 3 numbers, a bool or a string,
non-finite, outside alpha < 0, beta > 0, -pi/2 < theta_s < 0) raises
:class:`throwlab.InvalidActionError` naming the field. Nothing is returned then.

:func:`episodes_jsonl` turns its episodes into the runner's ``EpisodeLog`` JSON lines,
the leaderboard's external episodes; :func:`leaderboard` runs the Rust learners and the
Python ones on the same scenarios and seeds and ranks them together (``python -m
throwlab.sweep --learner MODULE:CLASS`` does the same from the command line).
"""

from __future__ import annotations

import importlib
import json
import math
import os
from collections.abc import Iterable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from . import _native
from ._native import InvalidConfigError, Leaderboard

__all__ = [
    "PythonLearner",
    "check_learner",
    "episodes_jsonl",
    "leaderboard",
    "load_learner",
    "python_external",
]

#: The methods a Python learner must have.
METHODS: tuple[str, ...] = ("reset", "propose", "learn")


@runtime_checkable
class PythonLearner(Protocol):
    """What :func:`throwlab.run_scenario` runs (``name``, ``training_throws`` and
    ``trajectory_parameter`` are optional and not part of the protocol's check)."""

    def reset(self, seed: int) -> None: ...

    def propose(
        self, goal: tuple[float, float], observation: NDArray[np.float64], throw_index: int
    ) -> Sequence[float]: ...

    def learn(
        self,
        goal: tuple[float, float],
        command: tuple[float, float, float],
        measured_apex: tuple[float, float] | None,
        throw_index: int,
    ) -> None: ...


def check_learner(obj: Any) -> tuple[str, int]:
    """The (name, training_throws) of the Python learner ``obj``; an object without a
    callable ``reset``, ``propose`` or ``learn``, a ``name`` that cannot label a
    leaderboard row or a bad ``training_throws`` raises :class:`throwlab.InvalidConfigError`
    naming it."""
    kind = type(obj).__name__
    for method in METHODS:
        if not callable(getattr(obj, method, None)):
            raise InvalidConfigError(
                f"learner: a {kind} has no callable `{method}`; a learner is a registry name "
                f"(throwlab.learner_names()) or an object with reset(seed), propose(goal, "
                f"observation, throw_index) and learn(goal, command, measured_apex, throw_index)"
            )
    name = getattr(obj, "name", None)
    if name is None:
        name = kind
    if not isinstance(name, str) or not name.strip():
        raise InvalidConfigError(f"learner.name must be a non-empty str, got {name!r}")
    if any(not c.isprintable() or c in "|`" for c in name):
        raise InvalidConfigError(
            f"learner.name = {name!r} holds a control character, `|` or a backtick; it labels "
            "a leaderboard row: use printable characters without them"
        )
    training = getattr(obj, "training_throws", 0)
    if isinstance(training, bool) or not isinstance(training, (int, np.integer)) or not (
        0 <= training < 2**64
    ):
        raise InvalidConfigError(
            f"learner.training_throws must be an integer in [0, 2**64), got {training!r}"
        )
    return name, int(training)


def run_learner(
    obj: Any, scenario: str, preset: str, seeds: list[int], epsilon: float
) -> list[dict[str, Any]]:
    """:func:`throwlab.run_scenario` of an object (arguments checked by it)."""
    name, training = check_learner(obj)
    episodes: list[dict[str, Any]] = _native.run_object_scenario(
        obj, name, training, scenario, preset, seeds, epsilon
    )
    return episodes


LEARNER_CLASSES = ("model-based", "model-free", "black-box", "rl")


def learner_class_of(obj: Any) -> str | None:
    """The ``learner_class`` attribute of ``obj`` (None without one); a value that is not a
    class name raises :class:`throwlab.InvalidConfigError`."""
    value = getattr(obj, "learner_class", None)
    if value is None:
        return None
    if not isinstance(value, str) or value not in LEARNER_CLASSES:
        raise InvalidConfigError(
            f"learner.learner_class = {value!r}; use one of {', '.join(LEARNER_CLASSES)}"
        )
    return value


def episodes_jsonl(episodes: Iterable[dict[str, Any]]) -> str:
    """Episodes of :func:`throwlab.run_scenario` as the runner's ``EpisodeLog`` JSON lines
    (their ``metrics`` left out; floats written exactly), what ``throwlab leaderboard
    --external`` reads."""
    lines = []
    for episode in episodes:
        log = {k: v for k, v in episode.items() if k != "metrics"}
        lines.append(json.dumps(log, allow_nan=False) + "\n")
    return "".join(lines)


def python_external(
    learners: Sequence[Any],
    scenarios: Sequence[str],
    presets: Sequence[str],
    seeds: int,
) -> list[tuple[str, str]]:
    """(JSON lines, origin) of every episode of each Python learner on each scenario and
    preset with seeds ``0..seeds`` (the leaderboard's seeds), for
    :func:`throwlab.sweep.make_plan`'s ``external_episodes``."""
    from .learners import run_scenario

    out = []
    for obj in learners:
        name, _ = check_learner(obj)
        learner_class = learner_class_of(obj)
        runs = [
            run_scenario(obj, scenario, preset, range(seeds))
            for scenario in scenarios
            for preset in presets
        ]
        if learner_class is not None:
            runs = [[{**e, "learner_class": learner_class} for e in run] for run in runs]
        text = "".join(episodes_jsonl(run) for run in runs)
        out.append((text, f"Python learner `{name}`"))
    return out


def load_learner(spec: str) -> Any:
    """The learner ``MODULE:ATTRIBUTE`` (``ATTRIBUTE`` a class or a function called with no
    arguments, or a learner object itself), for ``python -m throwlab.sweep --learner``. A
    spec that does not name one raises :class:`throwlab.InvalidConfigError`."""
    module_name, sep, attribute = spec.partition(":")
    if not sep or not module_name or not attribute:
        raise InvalidConfigError(f"--learner {spec!r}: give MODULE:CLASS, e.g. mylearners:MyCma")
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        raise InvalidConfigError(f"--learner {spec!r}: cannot import {module_name}: {e}") from e
    target: Any = module
    for part in attribute.split("."):
        if not hasattr(target, part):
            raise InvalidConfigError(f"--learner {spec!r}: {module_name} has no {attribute}")
        target = getattr(target, part)
    obj = target() if isinstance(target, type) or (
        callable(target) and not callable(getattr(target, "propose", None))
    ) else target
    check_learner(obj)
    return obj


def leaderboard(
    learners: Sequence[str] | None = None,
    scenarios: Sequence[str] | None = None,
    presets: Sequence[str] | None = None,
    seeds: int = _native.DEFAULT_SWEEP_SEEDS,
    *,
    python_learners: Sequence[Any] = (),
    out: str | os.PathLike[str] | None = None,
    learner_configs: Sequence[str | os.PathLike[str]] = (),
    reference_settings: bool = False,
    statistics: bool = True,
    external: Sequence[str | os.PathLike[str]] = (),
    workers: int | None = None,
) -> Leaderboard:
    """The leaderboard of the Rust ``learners`` and the ``python_learners`` (objects of
    the protocol above) on the same scenarios, presets and seeds ``0..seeds``: the Python
    learners' episodes are run first, in this process, by the Rust runner
    (:func:`throwlab.run_scenario`), then ranked as external episodes (re-derived from
    their records, like any external episode) beside the Rust learners' (run on
    ``workers`` threads). Arguments and defaults as :func:`throwlab.sweep.make_plan`
    (``learners=[]`` ranks the Python learners alone); ``out`` (optional) is where the
    leaderboard is written (leaderboard.md, .json, .csv, .html, figures). A Python
    learner's name must differ from the Rust learners'
    (:class:`throwlab.InvalidConfigError`)."""
    from .sweep import DEFAULT_PRESETS, make_plan, run_sweep

    scenario_list = list(scenarios) if scenarios is not None else _native.scenario_names()
    preset_list = list(presets) if presets is not None else list(DEFAULT_PRESETS)
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise InvalidConfigError(f"seeds must be an integer >= 1, got {seeds!r}")
    plan = make_plan(
        learners,
        scenario_list,
        preset_list,
        seeds,
        learner_configs=learner_configs,
        reference_settings=reference_settings,
        statistics=statistics,
        external=external,
        external_episodes=python_external(python_learners, scenario_list, preset_list, seeds),
    )
    board = run_sweep(plan, workers=workers, progress=None)
    if out is not None:
        board.write(os.fspath(out))
    return board


#: The tolerances ε a run takes, m: from a micrometre (far below what the camera
#: resolves: a smaller ε only makes every throw a miss) to a metre (the env's largest
#: ``success_tolerance``).
EPSILON_RANGE: tuple[float, float] = (1e-6, 1.0)


def check_epsilon(epsilon: Any) -> float:
    """``epsilon`` as a float in :data:`EPSILON_RANGE` (m); anything else raises
    :class:`throwlab.InvalidConfigError` naming it."""
    if isinstance(epsilon, (bool, np.bool_)) or not isinstance(
        epsilon, (int, float, np.integer, np.floating)
    ):
        raise InvalidConfigError(
            f"epsilon must be a number of metres > 0, got {type(epsilon).__name__} {epsilon!r}"
        )
    value = float(epsilon)
    low, high = EPSILON_RANGE
    if not (math.isfinite(value) and low <= value <= high):
        raise InvalidConfigError(
            f"epsilon must be in [{low}, {high}] m (EPSILON_RANGE), got {value!r}"
        )
    return value
