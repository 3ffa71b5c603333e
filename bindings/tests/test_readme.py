"""The top-level README's Python example runs as printed (issue: the front door's examples
must not rot). The block is taken from the README itself, so an edit there is tested."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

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
