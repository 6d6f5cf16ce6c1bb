"""Print constraints.txt: the exact version of every distribution installed in this interpreter's
environment (rotortrim itself and the installers left out), for `make constraints`.

Run it in an environment where `make test` has just passed: the file is then the tested set that
`make setup` installs on a fresh machine (scripts/install.sh).
"""

from __future__ import annotations

import platform
import sys
from importlib import metadata

SKIP = {"rotortrim", "pip", "setuptools", "wheel", "uv"}


def main() -> int:
    pins = {}
    for dist in metadata.distributions():
        name = (dist.metadata["Name"] or "").lower().replace("_", "-")
        if name and name not in SKIP:
            pins[name] = dist.version
    print("# The versions the whole suite passed with (make test), installed by make setup on a fresh machine.")
    print(f"# Written by `make constraints` on Python {platform.python_version()} ({sys.platform},"
          f" {platform.machine()}); newest releases: `make test-latest`.")
    for name in sorted(pins):
        print(f"{name}=={pins[name]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
