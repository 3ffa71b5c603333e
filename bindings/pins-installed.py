"""Exits 0 when every pin (``name==version``, extras allowed) of the requirements file
given as the only argument is installed in this interpreter at its version, else 1.

The test scripts (run-tests.sh, run-ray-tests.sh) call it to skip pip when the venv is
already as pinned."""

import re
import sys
from importlib import metadata

ok = True
for line in open(sys.argv[1]):
    line = line.split("#", 1)[0].strip()
    if not line:
        continue
    name, _, version = line.partition("==")
    name = re.sub(r"\[.*\]", "", name)
    try:
        ok &= metadata.version(name) == version
    except metadata.PackageNotFoundError:
        ok = False
sys.exit(0 if ok else 1)
