"""The .pyi stubs agree with the native module (mypy stubtest), and the package type-checks."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import throwlab

from conftest import optional

PACKAGE_ROOT = pathlib.Path(throwlab.__file__).resolve().parent.parent


def run(*args: str) -> subprocess.CompletedProcess[str]:
    optional("mypy")
    return subprocess.run(
        [sys.executable, "-m", *args],
        cwd=PACKAGE_ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_stubtest_agrees_with_the_stubs() -> None:
    r = run("mypy.stubtest", "throwlab", "--concise")
    assert r.returncode == 0, r.stdout + r.stderr


def test_package_typechecks_strictly() -> None:
    r = run("mypy", "--strict", "--no-incremental", "-p", "throwlab")
    assert r.returncode == 0, r.stdout + r.stderr


def test_py_typed_marker_is_shipped() -> None:
    root = pathlib.Path(throwlab.__file__).parent
    assert (root / "py.typed").exists() and (root / "_native.pyi").exists()
