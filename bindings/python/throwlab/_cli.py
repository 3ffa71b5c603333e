"""What the Python command lines (``python -m throwlab.sweep``, ``python -m
throwlab.tune``) check before any work, as ``throwlab``'s Rust CLI does
(``src/output.rs``): bounded integers as argparse types (an error naming the flag, exit 2,
never an ``OverflowError``) and output paths that can be written."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path

__all__ = ["U64_MAX", "bounded_int", "output_file", "output_folder", "readable_file"]

U64_MAX = 2**64 - 1

#: Name of the probe file that the output checks create and remove (the Rust CLI's).
PROBE = ".throwlab-write-check"


def _echo(text: str) -> str:
    return repr(text) if len(text) <= 80 else f"{text[:80]!r}… ({len(text)} characters)"


def bounded_int(low: int, high: int, limit: str | None = None) -> Callable[[str], int]:
    """An argparse ``type``: an integer in ``[low, high]`` (``limit`` names the bound)."""

    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{_echo(text)} is not an integer; give one in {low}..={high}"
            ) from None
        if not low <= value <= high:
            bound = f" ({limit})" if limit else ""
            shown = text if len(text) <= 40 else f"{text[:40]}… ({len(text)} digits)"
            raise argparse.ArgumentTypeError(f"{shown} is out of range; give {low}..={high}{bound}")
        return value

    parse.__name__ = "integer"
    return parse


def _probe(folder: Path) -> str | None:
    probe = folder / PROBE
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        return f"cannot write in {folder}: {e.strerror or e}"
    return None


def output_folder(folder: Path) -> str | None:
    """Checks that the output folder ``folder`` can be created (with its parents) and
    files written in it, by doing so; what it created for the check is removed again (the
    writer creates it), so that a run refused later leaves nothing. The problem, or None."""
    if folder.exists() and not folder.is_dir():
        return f"{folder} is not a folder"
    missing = []
    parent = folder
    while not parent.exists() and parent != parent.parent:
        missing.append(parent)
        parent = parent.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        return f"cannot create {folder}: {e.strerror or e}"
    try:
        return _probe(folder)
    finally:
        for made in missing:  # deepest first
            try:
                made.rmdir()
            except OSError:
                break


def output_file(file: Path) -> str | None:
    """Checks that the output file ``file`` can be written: not a folder, in a folder that
    exists (none is created) and is writable; the problem, or None."""
    if file.is_dir():
        return f"{file} is a folder; give a file path"
    folder = file.parent if str(file.parent) else Path(".")
    if not folder.is_dir():
        return f"{folder} is not an existing folder (none is created for a given file)"
    return _probe(folder)


def readable_file(file: Path) -> str | None:
    """Checks that ``file`` is a file that can be read; the problem, or None."""
    if not file.is_file():
        return f"{file} is not an existing file"
    if not os.access(file, os.R_OK):
        return f"{file} cannot be read"
    return None
