"""Fuzzing issue 24's Python surfaces: a hand-stepped :class:`throwlab.Learner` fed random
(often malformed) goals, observations, commands and apexes; Python learner objects that
return garbage or raise, run by :func:`throwlab.run_scenario`; random command lines of
``python -m throwlab.sweep`` and ``python -m throwlab.tune`` parsed in-process. Each
accepted input must be valid by an independent check (nothing contradictory is
accepted), each refused one must raise inside ``ThrowlabError`` (argparse's exit 2 for a
command line) and leave the learner as it was. ``THROWLAB_FUZZ_CASES`` scales the counts
(default 150: 100,050 learner calls, 6,000 Python learners and 3,000 command lines, over
10^5 cases, about 15 s in all; the command lines are the slow ones, ~1 ms each)."""

from __future__ import annotations

import math
import os
import random
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import throwlab
from throwlab import _native, sweep
from throwlab import tune as tl_tune

U64_MAX = 2**64 - 1
MAX_COORD = 10.0  # throwlab_env::goals::MAX_GOAL_COORDINATE

FLOATS: list[Any] = [
    0.0, 0.1, 0.3, -0.2, 9.99, 10.0, 10.01, -10.5, 1e308, -1e308, 1e-300, math.nan,
    math.inf, -math.inf, "0.1", "x", None, True, np.float32(0.2), np.nan,
]


def cases() -> int:
    return int(os.environ.get("THROWLAB_FUZZ_CASES", "150"))


def as_float(v: Any) -> float | None:
    """What the API makes of one component: a real number (not a bool, not a string) as a
    float, else None."""
    if isinstance(v, (bool, np.bool_, str, bytes)) or v is None:
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def valid_point(p: Any) -> bool:
    if isinstance(p, (str, bytes)):
        return False
    try:
        xs = [as_float(c) for c in p]
    except TypeError:
        return False
    return len(xs) == 2 and all(
        x is not None and math.isfinite(x) and abs(x) <= MAX_COORD for x in xs
    )


def valid_command(c: Any) -> bool:
    if isinstance(c, (str, bytes)):
        return False
    try:
        xs = [as_float(v) for v in c]
    except TypeError:
        return False
    if len(xs) != 3 or any(x is None or not math.isfinite(x) for x in xs):
        return False
    alpha, beta, theta = xs  # type: ignore[misc]
    # SPEC §3's domain, and a stop time -2β/α of at most MAX_STOP_TIME = 10 s.
    return alpha < 0 < beta and -math.pi / 2 < theta < 0 and -2 * beta / alpha <= 10.0


def valid_observation(o: Any) -> bool:
    if o is None:
        return True
    if isinstance(o, np.ma.MaskedArray) and np.ma.is_masked(o):
        return False
    try:
        a = np.asarray(o, dtype=np.float64)
    except (TypeError, ValueError):
        return False
    return a.shape == (8,) and bool(np.all(np.isfinite(a)))


def random_point(rng: random.Random) -> Any:
    kind = rng.randrange(4)
    if kind == 0:
        return (rng.uniform(0.1, 0.25), rng.uniform(0.3, 0.36))
    if kind == 1:
        return (rng.choice(FLOATS), rng.choice(FLOATS))
    if kind == 2:
        return tuple(rng.choice(FLOATS) for _ in range(rng.randrange(4)))
    return rng.choice([None, 3, "ab", np.array([0.1, 0.3]), [0.1, math.nan]])


def random_command(rng: random.Random) -> Any:
    kind = rng.randrange(3)
    if kind == 0:
        return (rng.uniform(-4000, -1000), rng.uniform(100, 240), rng.uniform(-0.9, -0.05))
    if kind == 1:
        pool = FLOATS + [-2400.0, 184.0, -0.1, 5.0, -2.0]
        return tuple(rng.choice(pool) for _ in range(rng.choice([3, 3, 3, 2, 4])))
    return rng.choice([None, 7, "abc", [-2400.0, 184.0, -0.1]])


def random_observation(rng: random.Random) -> Any:
    kind = rng.randrange(6)
    if kind == 0:
        return None
    if kind == 1:
        return np.array([rng.uniform(-1, 1) for _ in range(8)], dtype=np.float32)
    if kind == 2:
        return [rng.choice(FLOATS[:14]) for _ in range(8)]
    if kind == 3:
        return np.zeros(rng.choice([(2, 4), (7,), (9,), (8, 1), (0,)]))
    if kind == 4:
        mask = [rng.random() < 0.2 for _ in range(8)]
        return np.ma.masked_array(np.zeros(8), mask=mask)
    return rng.choice([[None] * 8, "abcdefgh", 8, [[0.0] * 8]])


def test_random_learner_input_is_refused_or_valid_and_a_refusal_changes_nothing() -> None:
    rng = random.Random(24)
    n = cases() * 667
    learner = throwlab.Learner("virtual-goal")
    shadow = throwlab.Learner("virtual-goal")  # sees only the accepted calls
    accepted = refused = 0
    for _ in range(n):
        goal = random_point(rng) if rng.random() < 0.6 else (0.12, 0.31)
        if rng.random() < 0.5:
            obs = random_observation(rng)
            valid = valid_point(goal) and valid_observation(obs)
            try:
                got = learner.propose(goal, obs)
            except throwlab.ThrowlabError:
                assert not valid, (goal, obs)
                refused += 1
                continue
            assert valid, (goal, obs)
            np.testing.assert_array_equal(got, shadow.propose(goal, obs))
        else:
            command = random_command(rng)
            apex = None if rng.random() < 0.2 else random_point(rng)
            valid = valid_point(goal) and valid_command(command) and (
                apex is None or valid_point(apex)
            )
            try:
                learner.learn(goal, command, apex)
            except throwlab.ThrowlabError:
                assert not valid, (goal, command, apex)
                refused += 1
                continue
            assert valid, (goal, command, apex)
            shadow.learn(goal, command, apex)
        accepted += 1
        assert learner.learned == shadow.learned
    np.testing.assert_array_equal(learner.propose((0.1, 0.3)), shadow.propose((0.1, 0.3)))
    assert accepted > n // 10 and refused > n // 10, (accepted, refused)
    print(f"learner input fuzz: {n} calls, {accepted} accepted, {refused} refused")


class Garbage:
    """A Python learner whose throw ``bad_at`` returns ``value`` (or raises it)."""

    def __init__(self, bad_at: int, value: Any, raises: bool) -> None:
        self.bad_at, self.value, self.raises = bad_at, value, raises
        self.returned: list[Any] = []

    def reset(self, seed: int) -> None:
        self.returned = []

    def propose(self, goal: Any, observation: Any, throw_index: int) -> Any:
        if throw_index == self.bad_at:
            if self.raises:
                raise self.value
            self.returned.append(self.value)
            return self.value
        c = (-2400.0, 184.0, -0.1)
        self.returned.append(c)
        return c

    def learn(self, goal: Any, command: Any, measured_apex: Any, throw_index: int) -> None:
        pass


def test_python_learners_returning_garbage_or_raising_are_refused_or_recorded_as_given() -> None:
    rng = random.Random(7)
    errors = [ValueError("v"), ZeroDivisionError(), KeyError("k"), RuntimeError("r")]
    n = max(cases() * 40, 10)
    refused = 0
    for _ in range(n):
        raises = rng.random() < 0.3
        value = rng.choice(errors) if raises else random_command(rng)
        obj = Garbage(rng.randrange(3), value, raises)
        try:
            (episode,) = throwlab.run_scenario(obj, "paper", "ideal", seeds=[rng.randrange(5)])
        except throwlab.ThrowlabError as e:
            assert raises or not valid_command(value), (value, e)
            if raises:
                assert isinstance(e, throwlab.LearnerError) and e.__cause__ is value
            refused += 1
            continue
        assert not raises and valid_command(value), value
        for throw, given in zip(episode["throws"], obj.returned):
            c = throw["command"]
            assert (c["alpha"], c["beta"], c["theta_s"]) == tuple(float(x) for x in given)
    assert refused > 0
    print(f"python learner fuzz: {n} episodes, {refused} refused")


class Reached(Exception):
    """The command line got as far as its work."""

    def __init__(self, **kwargs: Any) -> None:
        self.kwargs = kwargs


def random_value(rng: random.Random) -> str:
    return rng.choice([
        "0", "1", "2", "3", "-1", "-3", "10", "4096", "4097", "100000", "100001", "1" * 20,
        "-" + "9" * 25, "nan", "inf", "1e3", "1.5", "", " 2", "0x10", "abc", "1000..1003",
        "1000..=1001", "-5..10", "1031..1000", "1000..99999999999999999999", "5..", "..",
        "/nonexistent", "/proc/x", "/proc/x/y.toml", "{out}", "{out}/f.toml", "{file}",
        "spsa", "paper", "spsa,spsa", "paper,paper", "nope", "windy", "budget",
    ])


SWEEP_FLAGS = [
    "--seeds", "--workers", "--shard-size", "--retries", "--check", "--out", "--learners",
    "--scenarios", "--presets", "--external", "--learner-config",
]
TUNE_FLAGS = [
    "--trials", "--seeds", "--sampler-seed", "--retries", "--storage", "--out", "--learner",
    "--scenario", "--preset",
]


def random_argv(rng: random.Random, flags: list[str], base: list[str], tmp: Path) -> list[str]:
    argv = list(base)
    for _ in range(rng.randrange(5)):
        flag = rng.choice(flags)
        value = random_value(rng).format(out=tmp / "out", file=tmp / "file")
        argv += [f"{flag}={value}"] if rng.random() < 0.3 else [flag, value]
    return argv


def test_random_sweep_and_tune_command_lines_are_refused_as_usage_or_valid(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "file").write_text("")
    monkeypatch.chdir(tmp_path)

    def reached_sweep(plan: Any, **kwargs: Any) -> Any:
        raise Reached(plan=plan, **kwargs)

    def reached_tune(*args: Any, **kwargs: Any) -> Any:
        raise Reached(args=args, **kwargs)

    monkeypatch.setattr(sweep, "run_sweep", reached_sweep)
    monkeypatch.setattr(tl_tune, "tune", reached_tune)
    rng = random.Random(2024)
    n = cases() * 20
    outcomes = {"usage": 0, "reached": 0}
    for k in range(n):
        is_sweep = k % 2 == 0
        if is_sweep:
            base = ["--learners", "spsa", "--scenarios", "paper", "--presets", "paper", "--quiet"]
            argv = random_argv(rng, SWEEP_FLAGS, base, tmp_path)
            main = sweep.main
        else:
            base = ["--learner", "spsa", "--scenario", "paper", "--out", str(tmp_path / "t.toml")]
            argv = random_argv(rng, TUNE_FLAGS, base, tmp_path)
            main = tl_tune.main
        try:
            main(argv)
        except SystemExit as e:
            err = capsys.readouterr().err
            assert e.code == 2, (argv, e.code, err)
            assert "usage:" in err and "Traceback" not in err, (argv, err)
            outcomes["usage"] += 1
            continue
        except Reached as r:
            capsys.readouterr()
            outcomes["reached"] += 1
            if is_sweep:
                plan, kw = r.kwargs["plan"], r.kwargs
                assert 1 <= plan.seeds <= _native.MAX_SWEEP_SEEDS, argv
                workers = kw["workers"]
                assert workers is None or 1 <= workers <= sweep.MAX_WORKERS, argv
                assert 0 <= kw["retries"] <= 10, argv
                assert kw["shard_size"] is None or kw["shard_size"] >= 1, argv
            else:
                learner, scenario, preset, trials, seeds, sampler_seed = r.kwargs["args"]
                assert 1 <= trials <= _native.MAX_TRIALS, argv
                assert 0 <= seeds[0] <= seeds[1] <= U64_MAX, argv
                assert 0 <= sampler_seed <= U64_MAX, argv
                out = Path(r.kwargs["out"])
                assert out.parent.is_dir() and not out.is_dir(), argv
                assert "--storage" not in " ".join(argv) and "--retries" not in " ".join(argv)
            continue
        except BaseException as e:  # noqa: BLE001
            pytest.fail(f"{argv} raised {type(e).__name__}: {e}")
        pytest.fail(f"{argv} returned without reaching the work")
    assert outcomes["usage"] > 0 and outcomes["reached"] > 0, outcomes
    print(f"command line fuzz: {n} command lines, {outcomes}")
