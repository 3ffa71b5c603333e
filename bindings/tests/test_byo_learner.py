"""Bring your own learner (SPEC §10): a Python object run by the Rust runner.

- A Python object wrapping the native ``throwlab.Learner("newton-ilc")`` gives the native
  learner's episodes bit for bit (every record and metric but the learner's name and the
  timings), on ``paper`` and ``budget``.
- An exception in the object is a ``LearnerError`` naming the learner, the throw and the
  seed, chained to the original, and nothing is returned; a bad command is an
  ``InvalidActionError`` naming the field; bad ``seeds``/``epsilon`` are
  ``InvalidConfigError``s naming the argument, raised before the object is called.
- Its episodes go onto the leaderboard beside the Rust learners with the metrics
  ``run_scenario`` gave them (``throwlab.leaderboard`` and ``python -m throwlab.sweep
  --learner MODULE:CLASS``).
"""

from __future__ import annotations

import json
import math
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import throwlab
from throwlab import sweep


class Wrapped:
    """The native learner ``name`` behind the Python protocol."""

    def __init__(self, name: str = "newton-ilc", settings: dict[str, Any] | None = None) -> None:
        self.inner = throwlab.Learner(name, settings=settings)
        self.name = f"py-{name}"
        self.calls: list[tuple[str, int]] = []

    def reset(self, seed: int) -> None:
        self.calls.append(("reset", seed))
        self.inner.reset(seed)

    def propose(self, goal: Any, observation: Any, throw_index: int) -> Any:
        assert isinstance(observation, np.ndarray) and observation.shape == (throwlab.OBS_DIM,)
        self.calls.append(("propose", throw_index))
        return self.inner.propose(goal, observation, throw_index)

    def learn(self, goal: Any, command: Any, measured_apex: Any, throw_index: int) -> None:
        self.calls.append(("learn", throw_index))
        self.inner.learn(goal, command, measured_apex, throw_index)

    @property
    def trajectory_parameter(self) -> Any:
        return self.inner.trajectory_parameter


def without_timing(episodes: list[dict[str, Any]], learner: bool = True) -> list[dict[str, Any]]:
    out = []
    for e in episodes:
        e = dict(e)
        if learner:
            e.pop("learner")
        e["throws"] = [{k: v for k, v in r.items() if k != "update_micros"} for r in e["throws"]]
        e["metrics"] = [
            {k: v for k, v in m.items() if k != "median_update_micros"} for m in e["metrics"]
        ]
        out.append(e)
    return out


@pytest.mark.parametrize(("scenario", "seeds"), [("paper", [0, 1, 2]), ("budget", [0, 1])])
def test_a_wrapped_native_learner_gives_its_episodes_bit_for_bit(
    scenario: str, seeds: list[int]
) -> None:
    # run_scenario("newton-ilc", scenario) uses the committed tuned settings where there
    # are some (budget); the wrapped learner gets the same.
    settings = throwlab.learner_settings("newton-ilc", scenario)["settings"]
    obj = Wrapped("newton-ilc", settings)
    mine = throwlab.run_scenario(obj, scenario, "paper", seeds)
    native = throwlab.run_scenario("newton-ilc", scenario, "paper", seeds)
    assert [e["learner"] for e in mine] == ["py-newton-ilc"] * len(seeds)
    assert [e["seed"] for e in mine] == seeds
    assert without_timing(mine) == without_timing(native)
    # Exact floats, not approximate ones: the comparison above is ==, and a float that
    # differed in its last bit would differ here too.
    assert mine[0]["throws"][-1]["error_norm"] == native[0]["throws"][-1]["error_norm"]
    # The runner's loop: reset, then propose/learn per throw, one seed after another.
    throws = len(native[0]["throws"])
    first = [("reset", seeds[0])] + [
        (call, i) for i in range(throws) for call in ("propose", "learn")
    ]
    assert obj.calls[: len(first)] == first
    assert len(obj.calls) == len(seeds) * (1 + 2 * throws)


class NoTrajectory:
    """A learner without ``trajectory_parameter`` (the runner completes u itself)."""

    name = "plain"

    def __init__(self) -> None:
        self.inner = throwlab.Learner("model-inverse")

    def reset(self, seed: int) -> None:
        self.inner.reset(seed)

    def propose(self, goal: Any, observation: Any, throw_index: int) -> Any:
        return tuple(float(x) for x in self.inner.propose(goal, observation, throw_index))

    def learn(self, goal: Any, command: Any, measured_apex: Any, throw_index: int) -> None:
        self.inner.learn(goal, command, measured_apex, throw_index)


def test_a_learner_without_trajectory_parameter_throws_the_same() -> None:
    mine = throwlab.run_scenario(NoTrajectory(), "paper", "paper", [4])
    native = throwlab.run_scenario("model-inverse", "paper", "paper", [4])
    for a, b in zip(mine[0]["throws"], native[0]["throws"], strict=True):
        assert (a["command"], a["error_norm"], a["status"]) == (
            b["command"],
            b["error_norm"],
            b["status"],
        )
    assert without_timing(mine)[0]["metrics"] == without_timing(native)[0]["metrics"]


class Failing(Wrapped):
    """Raises ``error`` in ``where`` at 0-based throw ``at`` of seed ``seed``."""

    def __init__(self, where: str, at: int = 6, seed: int = 3, error: BaseException | None = None):
        super().__init__("virtual-goal")
        self.name = "my-cma"
        self.where, self.at, self.seed_to_fail = where, at, seed
        self.error = error if error is not None else ValueError("bad luck")
        self.seed = -1

    def reset(self, seed: int) -> None:
        self.seed = seed
        if self.where == "reset" and seed == self.seed_to_fail:
            raise self.error
        super().reset(seed)

    def propose(self, goal: Any, observation: Any, throw_index: int) -> Any:
        if self.where == "propose" and (self.seed, throw_index) == (self.seed_to_fail, self.at):
            raise self.error
        return super().propose(goal, observation, throw_index)

    def learn(self, goal: Any, command: Any, measured_apex: Any, throw_index: int) -> None:
        if self.where == "learn" and (self.seed, throw_index) == (self.seed_to_fail, self.at):
            raise self.error
        super().learn(goal, command, measured_apex, throw_index)


@pytest.mark.parametrize(
    ("where", "at"),
    [
        ("propose", "throw 7 (seed 3): propose raised ValueError: bad luck"),
        ("learn", "throw 7 (seed 3): learn raised ValueError: bad luck"),
        ("reset", "the start of the episode (seed 3): reset raised ValueError: bad luck"),
    ],
)
def test_an_exception_in_the_learner_is_a_learner_error_naming_the_throw(
    where: str, at: str
) -> None:
    obj = Failing(where)
    with pytest.raises(throwlab.LearnerError) as info:
        throwlab.run_scenario(obj, "paper", "paper", [0, 3, 5])
    e = info.value
    assert isinstance(e, throwlab.ThrowlabError)
    assert not isinstance(e, throwlab.InvalidActionError)
    assert str(e) == f"learner `my-cma` failed at {at}"
    assert e.__cause__ is obj.error
    # The episode stopped there: seed 0 ran whole, seed 3 up to the failure, seed 5 never.
    assert ("reset", 5) not in obj.calls
    calls_of_3 = obj.calls[obj.calls.index(("reset", 3)) + 1 :] if where != "reset" else []
    expected = [(c, i) for i in range(6) for c in ("propose", "learn")]
    if where == "learn":
        expected.append(("propose", 6))
    assert calls_of_3 == (expected if where != "reset" else [])


def test_a_keyboard_interrupt_in_the_learner_is_not_wrapped() -> None:
    with pytest.raises(KeyboardInterrupt):
        throwlab.run_scenario(Failing("propose", 2, 0, KeyboardInterrupt()), "paper", seeds=[0])


class Returns:
    """Proposes ``command`` at throw 5 (a valid one before)."""

    name = "returns"

    def __init__(self, command: Any) -> None:
        self.command = command
        self.learned: list[int] = []

    def reset(self, seed: int) -> None:
        pass

    def propose(self, goal: Any, observation: Any, throw_index: int) -> Any:
        return self.command if throw_index == 4 else (-2400.0, 184.0, -0.1)

    def learn(self, goal: Any, command: Any, measured_apex: Any, throw_index: int) -> None:
        self.learned.append(throw_index)


@pytest.mark.parametrize(
    ("command", "why"),
    [
        ((-2400.0, 184.0), "has 2 components"),
        ((-2400.0, 184.0, -0.1, 0.0), "has more than 3 components"),
        (np.array([-2400.0, 184.0, -0.1, 0.0, 1.0]), "has more than 3 components"),
        ((math.nan, 184.0, -0.1), "`alpha`"),
        ((-2400.0, math.inf, -0.1), "`beta`"),
        ((2400.0, 184.0, -0.1), "`alpha`"),
        ((-2400.0, -184.0, -0.1), "`beta`"),
        ((-2400.0, 184.0, 0.0), "`theta_s`"),
        ((-2400.0, 184.0, -2.0), "`theta_s`"),
        ((-2400.0, 184.0, "x"), "field `theta_s` is a str, not a number"),
        ((True, 184.0, -0.1), "field `alpha` is a bool, not a number"),
        ((np.bool_(True), 184.0, -0.1), "field `alpha` is a bool, not a number"),
        ((-2400.0, None, -0.1), "field `beta` is a NoneType, not a number"),
        ("abc", "is a str, not a sequence of 3 numbers"),
        (None, "is a NoneType, not a sequence of 3 numbers"),
        (5, "is a int, not a sequence of 3 numbers"),
    ],
)
def test_a_bad_command_is_an_invalid_action_error_naming_the_field(command: Any, why: str) -> None:
    obj = Returns(command)
    with pytest.raises(throwlab.InvalidActionError) as info:
        throwlab.run_scenario(obj, "paper", seeds=[2])
    assert obj.learned == [0, 1, 2, 3], "the bad command was not thrown nor learned from"
    message = str(info.value)
    assert message.startswith(
        "learner `returns` failed at throw 5 (seed 2): propose returned an invalid command: "
    ), message
    assert why in message


def test_valid_commands_of_any_numeric_type_are_thrown() -> None:
    for command in [np.array([-2400, 184, -0.1], dtype=np.float32), [-2400, 184, -0.1]]:
        (episode,) = throwlab.run_scenario(Returns(command), "paper", seeds=[2])
        assert episode["throws"][4]["command"]["alpha"] == -2400.0


class Counting(Wrapped):
    def __init__(self) -> None:
        super().__init__("model-inverse")


@pytest.mark.parametrize(
    "epsilon",
    [0, 0.0, -1, -0.005, 1e-300, 2.0, math.nan, math.inf, -math.inf, True, "0.005", None],
)
@pytest.mark.parametrize("learner", ["model-inverse", "object"])
def test_a_bad_epsilon_is_named_before_any_work(learner: str, epsilon: Any) -> None:
    obj = Counting()
    with pytest.raises(throwlab.InvalidConfigError, match="epsilon"):
        throwlab.run_scenario(obj if learner == "object" else learner, seeds=[0], epsilon=epsilon)
    assert obj.calls == []


@pytest.mark.parametrize(
    "seeds", [None, [1, 1], [0, 2, 0], [-1], [True], ["a"], [1.5], [], "12", 3, 5, [2**64]]
)
@pytest.mark.parametrize("learner", ["model-inverse", "object"])
def test_bad_seeds_are_named_before_any_work(learner: str, seeds: Any) -> None:
    obj = Counting()
    with pytest.raises(throwlab.InvalidConfigError, match="seed"):
        throwlab.run_scenario(obj if learner == "object" else learner, seeds=seeds)
    assert obj.calls == []


def test_a_bad_scenario_or_preset_is_named_before_any_work() -> None:
    obj = Counting()
    with pytest.raises(throwlab.InvalidConfigError, match="scenario"):
        throwlab.run_scenario(obj, "no-such-scenario")
    with pytest.raises(throwlab.InvalidConfigError, match="preset"):
        throwlab.run_scenario(obj, "paper", "no-such-preset")
    assert obj.calls == []


class Incomplete:
    def reset(self, seed: int) -> None:
        pass

    def propose(self, goal: Any, observation: Any, throw_index: int) -> Any:
        return (-2400.0, 184.0, -0.1)


def test_objects_that_are_not_learners_are_named() -> None:
    with pytest.raises(throwlab.InvalidConfigError, match="Incomplete has no callable `learn`"):
        throwlab.run_scenario(Incomplete())  # type: ignore[arg-type]
    for name, match in [("", "non-empty"), ("a|b", "backtick"), ("a\nb", "control"), (3, "str")]:
        obj = Counting()
        obj.name = name  # type: ignore[assignment]
        with pytest.raises(throwlab.InvalidConfigError, match=match):
            throwlab.run_scenario(obj)
    for throws in [-1, 1.5, True, "3"]:
        obj = Counting()
        obj.training_throws = throws  # type: ignore[attr-defined]
        with pytest.raises(throwlab.InvalidConfigError, match="training_throws"):
            throwlab.run_scenario(obj)
    with pytest.raises(throwlab.InvalidConfigError, match="settings"):
        throwlab.run_scenario(Counting(), settings={"gain": 0.5})


def test_name_and_training_throws_are_reported() -> None:
    obj = Counting()
    obj.training_throws = 1234  # type: ignore[attr-defined]
    (episode,) = throwlab.run_scenario(obj, seeds=[1])
    assert (episode["learner"], episode["training_throws"]) == ("py-model-inverse", 1234)
    del obj.name  # the class name, without one
    (episode,) = throwlab.run_scenario(obj, seeds=[1])
    assert episode["learner"] == "Counting"


def test_a_bad_trajectory_parameter_is_a_learner_error() -> None:
    class Bad(Counting):
        trajectory_parameter = (1.0, 2.0)

    with pytest.raises(throwlab.LearnerError, match="throw 1 .*trajectory_parameter"):
        throwlab.run_scenario(Bad(), seeds=[0])


def board_cells(board: Any) -> dict[str, dict[str, Any]]:
    cells = json.loads(board.to_json())["cells"]
    return {c["learner"]: c for c in cells}


def test_a_python_learner_is_ranked_beside_the_rust_learners() -> None:
    seeds = 3
    obj = Wrapped("newton-ilc")
    board = throwlab.leaderboard(
        ["newton-ilc", "spsa"], ["paper"], ["paper"], seeds, python_learners=[obj],
        reference_settings=True, statistics=False,
    )
    cells = board_cells(board)
    assert set(cells) == {"newton-ilc", "spsa", "py-newton-ilc"}
    assert cells["py-newton-ilc"]["settings"] == "external"
    assert "| `py-newton-ilc` |" in board.markdown_cell_table("paper", "paper")
    # Its row holds the metrics run_scenario gave its episodes...
    episodes = throwlab.run_scenario(obj, "paper", "paper", range(seeds))
    for k, segment in enumerate(cells["py-newton-ilc"]["segments"]):
        finals = [e["metrics"][k]["final_error_mm"] for e in episodes]
        throws = [e["metrics"][k]["throws_to_epsilon"] for e in episodes]
        assert segment["seeds"] == seeds
        assert segment["final_error_mm_median"] == pytest.approx(float(np.median(finals)), abs=0)
        assert segment["throws_to_epsilon_median"] == float(np.median(throws))
    # ...which are the Rust newton-ilc's (same episodes), timing aside.
    timing = {"update_micros_median"}
    for a, b in zip(
        cells["py-newton-ilc"]["segments"], cells["newton-ilc"]["segments"], strict=True
    ):
        assert {k: v for k, v in a.items() if k not in timing} == {
            k: v for k, v in b.items() if k not in timing
        }


def test_a_python_learner_named_like_a_rust_one_is_refused() -> None:
    obj = Counting()
    obj.name = "spsa"
    with pytest.raises(throwlab.InvalidConfigError, match="spsa"):
        throwlab.leaderboard(["spsa"], ["paper"], ["paper"], 1, python_learners=[obj])


def test_the_sweep_command_takes_a_python_learner(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "my_learners.py").write_text(
        textwrap.dedent(
            """
            import throwlab

            class MyInverse:
                name = "my-inverse"
                learner_class = "model-based"

                def __init__(self):
                    self.inner = throwlab.Learner("model-inverse")

                def reset(self, seed):
                    self.inner.reset(seed)

                def propose(self, goal, observation, throw_index):
                    return self.inner.propose(goal, observation, throw_index)

                def learn(self, goal, command, measured_apex, throw_index):
                    self.inner.learn(goal, command, measured_apex, throw_index)
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "board"
    code = sweep.main(
        [
            "--learners", "model-inverse", "--learner", "my_learners:MyInverse",
            "--scenarios", "paper", "--presets", "paper", "--seeds", "2",
            "--no-statistics", "--quiet", "--workers", "1", "--out", str(out),
        ]
    )
    assert code == 0
    table = (out / "leaderboard.md").read_text()
    assert "`my-inverse`" in table and "`model-inverse`" in table
    cells = {c["learner"]: c for c in json.loads((out / "leaderboard.json").read_text())["cells"]}
    timing = {"update_micros_median"}
    for a, b in zip(cells["my-inverse"]["segments"], cells["model-inverse"]["segments"]):
        assert {k: v for k, v in a.items() if k not in timing} == {
            k: v for k, v in b.items() if k not in timing
        }
    assert "my-inverse" in capsys.readouterr().out
    (tmp_path / "my_failing.py").write_text(
        "class Boom:\n"
        "    def reset(self, seed): pass\n"
        "    def propose(self, goal, observation, throw_index): raise RuntimeError('no')\n"
        "    def learn(self, goal, command, measured_apex, throw_index): pass\n"
    )
    code = sweep.main(
        ["--learners", "spsa", "--learner", "my_failing:Boom", "--scenarios", "paper",
         "--presets", "paper", "--seeds", "1", "--quiet", "--out", str(tmp_path / "no")]
    )
    assert code == 1 and not (tmp_path / "no").exists()
    assert "learner `Boom` failed at throw 1 (seed 0): propose raised RuntimeError: no" in (
        capsys.readouterr().err
    )
    for bad in ["my_learners", "my_learners:Nope", "no_such_module:X"]:
        with pytest.raises(SystemExit) as exit_info:
            sweep.main(["--learner", bad, "--scenarios", "paper", "--presets", "paper"])
        assert exit_info.value.code == 2
    sys.modules.pop("my_learners", None)
    sys.modules.pop("my_failing", None)


def test_the_readme_example_prints_what_the_readme_says(capsys: pytest.CaptureFixture[str]) -> None:
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme[readme.index("## Bring your own learner") :]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    printed = section.split("which printed", 1)[1].split("```\n", 1)[1].split("```", 1)[0]
    exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    out = capsys.readouterr().out
    assert out.startswith(printed), out
    assert "| 1 | `py-virtual-goal` |" in out


def test_a_learner_class_places_a_python_learner_and_a_bad_one_is_named() -> None:
    obj = Counting()
    obj.name = "my-counting"
    with pytest.raises(throwlab.ThrowlabError, match="learner_class"):
        throwlab.leaderboard(["spsa"], ["paper"], ["paper"], 1, python_learners=[obj])
    setattr(obj, "learner_class", "model-free")
    board = throwlab.leaderboard(
        ["spsa"], ["paper"], ["paper"], 1, python_learners=[obj], statistics=False
    )
    assert board_cells(board)["my-counting"]["learner_class"] == "model-free"
    setattr(obj, "learner_class", "clever")
    with pytest.raises(throwlab.InvalidConfigError, match="learner_class"):
        throwlab.leaderboard(["spsa"], ["paper"], ["paper"], 1, python_learners=[obj])
