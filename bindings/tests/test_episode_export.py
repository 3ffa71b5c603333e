"""`sb3_compare.py --episodes` writes the Rust runner's EpisodeLog, which
`throwlab leaderboard --external` reads: a Rust learner stepped by hand and exported
through the script's own functions must give the records `run_scenario` gives."""

from __future__ import annotations

import importlib.util
import json
import pathlib
from types import ModuleType

import throwlab

from conftest import optional

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "sb3_compare.py"


def load_example() -> ModuleType:
    optional("torch")
    optional("stable_baselines3")
    spec = importlib.util.spec_from_file_location("sb3_compare", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_exported_records_match_run_scenario() -> None:
    sb3 = load_example()
    seed = 2
    rust_seed = sb3.EVAL_SEED_OFFSET + seed
    env = throwlab.ThrowEnv(goals="paper", preset="paper", max_throws=32)
    obs, _ = env.reset(options={"rust_seed": rust_seed})
    learner = throwlab.Learner("virtual-goal", env=env)
    learner.reset(rust_seed)
    records = []
    previous = None
    done = False
    while not done:
        i = len(records)
        goal = env.goal
        # The raw command (a float32 action would round it): exact equality below.
        obs, reward, terminated, truncated, info = env.step_command(*learner.propose(goal, obs, i))
        learner.learn(goal, info["command"], info["measured_apex"], i)
        records.append(sb3.throw_record(i + 1, info, float(reward), previous))
        previous = info["command"]
        done = terminated or truncated
    log = sb3.episode_log("ext", "paper", seed, 0, records)
    (episode,) = throwlab.run_scenario("virtual-goal", "paper", "paper", [rust_seed])
    assert set(log) == set(episode) - {"metrics"}
    assert log["seed"] == episode["seed"] and log["scenario"] == "paper"
    assert len(log["throws"]) == len(episode["throws"]) == 32
    # Stepped by hand, the learner throws exactly as in the runner, so every field the
    # leaderboard's metrics read must agree bit for bit (`u`, `delta_u` and the timing
    # are the learner's own in the runner).
    for ours, theirs in zip(log["throws"], episode["throws"]):
        assert set(ours) == set(theirs)
        for key in (
            "throw",
            "segment",
            "goal",
            "command",
            "status",
            "measured_apex",
            "error_norm",
            "reward",
            "saturated_ticks",
            "violation",
        ):
            assert ours[key] == theirs[key], key
        assert ours["u"][:3] == theirs["u"][:3]
    # One JSON line per episode, as the leaderboard reads them.
    line = json.dumps(log)
    assert "\n" not in line and json.loads(line)["throws"][0]["command"]["alpha"] < 0
