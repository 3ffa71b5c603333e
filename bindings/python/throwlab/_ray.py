"""Ray, imported only when a ``--ray`` path runs: ``import throwlab`` needs no Ray."""

from __future__ import annotations

import importlib
from typing import Any

from ._native import ThrowlabError


def import_ray(module: str = "ray", extra: str = "default") -> Any:
    """``module`` (``ray`` or one of its submodules), or a :class:`throwlab.ThrowlabError`
    that says what to install (``ray[extra]``; the tested pins are in
    ``bindings/requirements-ray.txt``)."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ThrowlabError(
            f"this needs {module}: pip install 'ray[{extra}]' (the tested pins are in "
            "bindings/requirements-ray.txt)"
        ) from e
