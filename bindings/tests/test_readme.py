"""The top-level README's Python example runs as printed (issue: the front door's examples
must not rot). The block is taken from the README itself, so an edit there is tested."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import optional

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_python_block() -> str:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Ten lines of Python") :]
    return section.split("```python\n", 1)[1].split("```", 1)[0]


def test_the_readme_python_example_is_ten_lines() -> None:
    assert len([line for line in readme_python_block().splitlines() if line.strip()]) == 10


def test_the_readme_python_example_runs_as_printed(capsys: pytest.CaptureFixture[str]) -> None:
    exec(compile(readme_python_block(), str(README), "exec"), {"__name__": "readme"})
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 5, lines
    # The command of the Rust example at the paper's first goal: measured, tens of mm off.
    first = re.fullmatch(r"(\w+): (\d+\.\d) mm off, reward (-\d+\.\d\d) \(in ε\)", lines[0])
    assert first is not None, lines[0]
    assert first[1] == "measured" and 5.0 < float(first[2]) < 100.0, lines[0]
    # The ε reward: −‖e‖/ε with ε = 5 mm (printed to 0.1 mm and 0.01).
    assert abs(float(first[3]) + float(first[2]) / 5.0) < 0.02, lines[0]
    # newton-ilc on the paper scenario: ε within a few throws at both goals, every seed.
    for seed, line in enumerate(lines[1:]):
        got = re.fullmatch(rf"{seed} \[(\d+), (\d+)\]", line)
        assert got is not None, line
        assert all(1 <= int(n) <= 6 for n in got.groups()), line


BINDINGS_README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_bindings_readme_sb3_example_runs_at_a_small_budget(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The package README's stable-baselines3 block runs as printed but for its budget
    (200,000 throws there, 2,048 here: plumbing, not learning; as printed it scored 1.7
    mm on 2026-12-24) and prints its median error over the 512 unseen goals."""
    optional("stable_baselines3")
    text = BINDINGS_README.read_text(encoding="utf-8")
    section = text[text.index("## stable-baselines3 in ten lines") :]
    block = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert "total_timesteps=200_000" in block
    block = block.replace("total_timesteps=200_000", "total_timesteps=2_048")
    exec(compile(block, str(BINDINGS_README), "exec"), {"__name__": "readme"})
    line = capsys.readouterr().out.strip()
    got = re.fullmatch(r"median error (\d+\.\d|inf) mm", line)
    assert got is not None, line
