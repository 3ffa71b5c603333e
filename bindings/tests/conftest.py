"""Shared helpers of the throwlab binding tests."""

from __future__ import annotations

import importlib
import os
from types import ModuleType
from typing import Any

import numpy as np
import pytest

#: Set by the minimal-dependency run of ``bindings/run-tests.sh`` (the lowest Python the
#: package declares, with only the required packages and pytest). There the optional
#: packages (stable-baselines3, torch, mypy) are missing and the tests that need them skip;
#: in any other run a missing optional package fails those tests.
MINIMAL_DEPS = os.environ.get("THROWLAB_MINIMAL_DEPS") == "1"


def optional(module: str) -> ModuleType:
    """Imports the optional package ``module``; a missing one skips the caller (a test, or
    a whole test module at import) in the minimal-dependency run, and is an error
    otherwise."""
    if MINIMAL_DEPS:
        return pytest.importorskip(module)
    return importlib.import_module(module)


def sb3_vec_env() -> Any:
    """``throwlab.sb3.ThrowVecEnv`` (needs stable-baselines3: see :func:`optional`)."""
    optional("stable_baselines3")
    return importlib.import_module("throwlab.sb3").ThrowVecEnv


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def random_actions(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Actions in [-1, 1] as float32, like an SB3 policy emits them."""
    return rng.uniform(-1.0, 1.0, size=shape).astype(np.float32)
