#!/usr/bin/env python3
"""The house rules that the compiler does not check, over every crate's `src/` (issue 26).

1. No source file over 600 lines before its tests: the lines before the first
   `#[cfg(test)]` count (a file whose tests live in a separate `tests.rs` counts whole;
   test-only files, `tests.rs` and `*_tests.rs`, are not counted).
2. No import cycle between sibling modules of a crate: every path `crate::…`, `super::…`
   or `self::…` outside comments and tests is an edge from the module of its file to the
   module it names; an edge is lifted to the two children of the modules' common ancestor
   (`crate::a::x` using `crate::b::y` is an edge a → b), and an edge into or out of an
   ancestor (a module using its parent's re-exports) is no edge. A root re-export
   (`pub use spaces::Foo` in `lib.rs`) is followed to the module that defines the item.

Run from the repository root: `python3 scripts/check_modules.py`; exits 1 and names the
offending files and cycles. Takes well under a second.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

MAX_LINES = 600
CRATE_SRCS = ["src", "env/src", "agents/src", "eval/src", "bindings/src", "examples/byo-learner/src"]
# Sibling groups whose cycles are known and not yet broken (issue 26): the built-in
# registry (`learners::builtin`) builds every learner and the learners read their names
# from its entries (cmaes, spsa, fdsa, cem, pgpe among them); the settings, the erased
# settings and the registry name each other. Remove an entry once its cycles are gone.
KNOWN_CYCLE_GROUPS: set[tuple[str, tuple[str, ...]]] = set()
IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
PATH_RE = re.compile(rf"\b(crate|super|self)((?:::{IDENT})+)")
USE_RE = re.compile(r"\b(?:pub(?:\([^)]*\))?\s+)?use\s+([^;]+);", re.S)
MOD_RE = re.compile(rf"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+({IDENT})\s*;", re.M)


def is_test_file(path: Path) -> bool:
    return path.name == "tests.rs" or path.name.endswith("_tests.rs")


def code_before_tests(text: str) -> list[str]:
    """The lines before the first `#[cfg(test)]`, each without its `//` comment."""
    lines = []
    for line in text.splitlines():
        if line.strip().startswith("#[cfg(test)]"):
            break
        lines.append(re.sub(r"//.*", "", line))
    return lines


def module_of(src: Path, path: Path) -> tuple[str, ...]:
    rel = path.relative_to(src).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("lib", "main", "mod"):
        parts.pop()
    return tuple(parts)


def expand_use(tree: str) -> list[str]:
    """`a::{b, c::{d, e}}` → [`a::b`, `a::c::d`, `a::c::e`] (aliases dropped)."""
    tree = re.sub(r"\s+", "", tree)
    depth = 0
    for i, ch in enumerate(tree):
        if ch == "{":
            if depth == 0:
                prefix, inner = tree[:i], tree[i + 1 : tree.rindex("}")]
                out = []
                part, d = "", 0
                for c in inner + ",":
                    if c == "," and d == 0:
                        if part:
                            out += [prefix + p for p in expand_use(part)]
                        part = ""
                        continue
                    d += c == "{"
                    d -= c == "}"
                    part += c
                return out
            depth += 1
    return [re.sub(r"as\w+$", "", tree.replace("::self", ""))]


def resolve(base: tuple[str, ...], path: str) -> tuple[str, ...] | None:
    """The absolute segments of `crate::…`/`super::…`/`self::…` seen in module `base`."""
    segs = path.split("::")
    head, rest = segs[0], segs[1:]
    if head == "crate":
        cur: list[str] = []
    elif head == "self":
        cur = list(base)
    elif head == "super":
        cur = list(base[:-1])
        while rest and rest[0] == "super":
            cur = cur[:-1]
            rest = rest[1:]
    else:
        return None
    return tuple(cur + rest)


def check_crate(src: Path) -> tuple[list[str], list[str]]:
    files = {}
    for path in sorted(src.rglob("*.rs")):
        if is_test_file(path):
            continue
        files[module_of(src, path)] = code_before_tests(path.read_text())
    modules = set(files)

    long_files = []
    for path in sorted(src.rglob("*.rs")):
        if is_test_file(path):
            continue
        n = len(code_before_tests(path.read_text()))
        if n > MAX_LINES:
            long_files.append(f"{path}: {n} lines before its tests (at most {MAX_LINES})")

    # Re-exports: (module, name) → the absolute path it re-exports.
    reexports: dict[tuple[tuple[str, ...], str], tuple[str, ...]] = {}
    uses: dict[tuple[str, ...], list[tuple[str, ...]]] = {}
    for mod, lines in files.items():
        text = "\n".join(lines)
        found: list[tuple[str, ...]] = []
        for m in USE_RE.finditer(text):
            is_pub = m.group(0).lstrip().startswith("pub")
            for p in expand_use(m.group(1)):
                first = p.split("::")[0]
                if first not in ("crate", "super", "self"):
                    if (mod + (first,)) in modules:
                        p = "self::" + p  # `use child::Item` in a module
                    else:
                        continue
                target = resolve(mod, p)
                if target is None:
                    continue
                found.append(target)
                if is_pub and target:
                    reexports[(mod, target[-1])] = target
        stripped = USE_RE.sub("", text)
        for m in PATH_RE.finditer(stripped):
            target = resolve(mod, m.group(1) + m.group(2))
            if target is not None:
                found.append(target)
        uses[mod] = found

    def defining_module(target: tuple[str, ...]) -> tuple[str, ...]:
        for _ in range(8):  # follow re-export chains
            k = len(target)
            while k > 0 and target[:k] not in modules:
                k -= 1
            mod = target[:k]
            if k < len(target) and (mod, target[k]) in reexports and k == len(target) - 1:
                nxt = reexports[(mod, target[k])]
                if nxt == target:
                    break
                target = nxt
                continue
            return mod
        return mod

    edges: dict[tuple[str, ...], set[tuple[str, ...]]] = {}
    for mod, targets in uses.items():
        for target in targets:
            dst = defining_module(target)
            k = 0
            while k < min(len(mod), len(dst)) and mod[k] == dst[k]:
                k += 1
            if k == len(mod) or k == len(dst):
                continue  # an ancestor or descendant: no edge between siblings
            a, b = mod[: k + 1], dst[: k + 1]
            edges.setdefault(a, set()).add(b)

    cycles = []
    seen_cycles = set()
    state: dict[tuple[str, ...], int] = {}
    stack: list[tuple[str, ...]] = []

    def visit(node: tuple[str, ...]) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                cyc = stack[stack.index(nxt) :]
                if (str(src), cyc[0][:-1]) in KNOWN_CYCLE_GROUPS:
                    continue
                key = frozenset(cyc)
                if key not in seen_cycles:
                    seen_cycles.add(key)
                    names = ["::".join(("crate",) + c) for c in cyc + [nxt]]
                    cycles.append(f"{src}: import cycle {' -> '.join(names)}")
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node)
    return long_files, cycles


def main() -> int:
    root = Path(
        subprocess.run(
            ["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True
        ).stdout.strip()
    )
    os.chdir(root)
    problems = []
    for src in CRATE_SRCS:
        if Path(src).is_dir():
            long_files, cycles = check_crate(Path(src))
            problems += long_files + cycles
    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"check_modules: no file over {MAX_LINES} lines before its tests, no import cycle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
