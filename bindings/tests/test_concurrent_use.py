"""Issue 24 item 7: while another thread is inside a native call that holds an object
(a batch step or ``bench_steps`` runs with the GIL released), every other method and property of that object
raises :class:`throwlab.ConcurrentUseError`, never PyO3's bare "Already borrowed"
``RuntimeError``; and every ``#[pymethods]`` borrow of a mutable class in
``bindings/src`` goes through ``guard::shared`` / ``guard::exclusive`` (checked on the
sources, so that a new method cannot slip past)."""

from __future__ import annotations

import copy
import re
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import throwlab

SRC = Path(__file__).resolve().parents[1] / "src"


def _refused_while_busy(busy: Callable[[], Any], calls: dict[str, Callable[[], Any]]) -> None:
    """Runs ``busy`` over and over in another thread and calls each of ``calls`` until it
    raises ConcurrentUseError (a call that lands between two busy calls may succeed and is
    retried); any other exception fails the test."""
    stop = threading.Event()
    failures: list[BaseException] = []

    def worker() -> None:
        try:
            while not stop.is_set():
                busy()
        except BaseException as e:  # noqa: BLE001
            failures.append(e)

    t = threading.Thread(target=worker)
    t.start()
    try:
        for what, call in calls.items():
            deadline = time.monotonic() + 20
            while True:
                try:
                    call()
                except throwlab.ConcurrentUseError as e:
                    assert isinstance(e, RuntimeError) and isinstance(e, throwlab.ThrowlabError)
                    assert "two threads" in str(e), (what, str(e))
                    assert "Already" not in str(e)
                    break
                assert time.monotonic() < deadline, f"{what} never saw the busy object"
                time.sleep(0.0005)
    finally:
        stop.set()
        t.join(60)
    assert not failures, failures


def test_env_accessors_raise_concurrent_use_error_during_a_step() -> None:
    env = throwlab.ThrowEnv()
    env.reset(seed=0)
    action = np.zeros(3, dtype=np.float32)
    a64 = np.zeros(3)
    _refused_while_busy(
        lambda: env._env.bench_steps((0.0, 0.0, 0.0), 400),
        {
            "goal": lambda: env.goal,
            "throws": lambda: env.throws,
            "config_toml": lambda: env.config_toml,
            "copy": lambda: copy.copy(env),
            "deepcopy": lambda: copy.deepcopy(env),
            "command_of": lambda: env.command_of(action),
            "normalize_command": lambda: env.normalize_command(-2400.0, 184.0, -0.1),
            "native step": lambda: env._env.step(a64),
            "native step_command": lambda: env._env.step_command(-2400.0, 184.0, -0.1),
            "native reset": lambda: env._env.reset(None),
            "native observation": lambda: env._env.observation(),
            "native is_active": lambda: env._env.is_active,
        },
    )
    # The env works after the refused calls (the busy loop may have ended its episode).
    env.reset(seed=1)
    env.step(action)


def test_vector_env_accessors_raise_concurrent_use_error_during_a_step() -> None:
    n = 512
    env = throwlab.ThrowVectorEnv(n)
    env.reset(seed=0)
    env.step(np.zeros((n, 3), dtype=np.float32))
    actions = np.zeros((n, 3), dtype=np.float32)
    native = env._native
    goals = [np.zeros((n, 2)) for _ in range(3)]
    _refused_while_busy(
        lambda: env.step(actions),
        {
            "report": lambda: env.report(0),
            "copy": lambda: copy.copy(env),
            "deepcopy": lambda: copy.deepcopy(env),
            "vec_goals_into": lambda: throwlab._native.vec_goals_into(native, *goals),
            "native num_envs": lambda: native.num_envs,
            "native reset_one": lambda: native.reset_one(0, None),
            "native copy": lambda: copy.copy(native),
        },
    )
    env.step(actions)


def test_learner_accessors_raise_concurrent_use_error_during_a_proposal() -> None:
    learner = throwlab.Learner("model-inverse")
    obs = np.zeros(8)
    _refused_while_busy(
        lambda: learner.propose((0.1, 0.3), obs),
        {
            "name": lambda: learner.name,
            "learned": lambda: learner.learned,
            "training_throws": lambda: learner.training_throws,
            "trajectory_parameter": lambda: learner.trajectory_parameter,
            "action_box": lambda: learner.action_box,
            "native propose": lambda: learner._native.propose((0.1, 0.3), obs, None),
            "native reset": lambda: learner._native.reset(0),
        },
    )
    assert learner.name == "model-inverse"


def _pymethods_blocks(text: str) -> list[tuple[str, str]]:
    """(class, body) of every ``#[pymethods] impl Class { ... }`` block in ``text``."""
    out = []
    for m in re.finditer(r"#\[pymethods\]\s*impl\s+(\w+)\s*\{", text):
        depth, i = 1, m.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        out.append((m.group(1), text[m.end() : i]))
    return out


def test_every_native_borrow_goes_through_the_guard() -> None:
    sources = {p.name: p.read_text() for p in sorted(SRC.glob("*.rs"))}
    assert "guard.rs" in sources
    frozen = set()
    for text in sources.values():
        for m in re.finditer(r"#\[pyclass\(([^)]*)\)\][^{;]*?struct\s+(\w+)", text, re.S):
            if re.search(r"\bfrozen\b", m.group(1)):
                frozen.add(m.group(2))
    offenders = []
    checked = 0
    for name, text in sources.items():
        for cls, body in _pymethods_blocks(text):
            if cls in frozen:
                continue  # no borrow flag: PyO3 never refuses a frozen class's `&self`
            checked += 1
            for sig in re.finditer(r"\bfn\s+(\w+)[^(]*\(([^)]*)", body):
                if re.search(r"&\s*(mut\s+)?self\b|\bself\s*[:,)]", sig.group(2)):
                    offenders.append(f"{name}: {cls}::{sig.group(1)}")
        for m in re.finditer(r"\b(PyRef|PyRefMut)<[^>]*>", text):
            line = text[: m.start()].count("\n") + 1
            if name != "guard.rs":
                offenders.append(f"{name}:{line}: {m.group(0)} (borrow through guard.rs)")
    assert checked == 3, checked  # ThrowEnv, VecThrowEnv, Learner
    assert not offenders, offenders


@pytest.mark.parametrize("factory", [throwlab.ThrowEnv, lambda: throwlab.ThrowVectorEnv(2)])
def test_concurrent_use_error_is_not_raised_without_concurrency(factory: Any) -> None:
    env = factory()
    env.reset(seed=0)
    copy.copy(env)
    copy.deepcopy(env)
