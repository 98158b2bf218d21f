"""The build: setuptools as ``pyproject.toml`` configures it, plus the catalog.

After the packages are copied into the build directory, a fresh interpreter imports
``labs`` from that copy and writes ``labs/catalog.json`` there (``labs.catalog.
write_shipped``): every system's `list` and `show` documents, under a hash of the very
source copied, the Python version and numpy's and scipy's versions. So the wheel carries
them, and the first `dynlab list` or `show` after an install reads them instead of
importing the 64 declarations (numpy, and scipy for 33 of them). An installed source, a
Python, a numpy or a scipy other than the build's has another hash, and the documents are
computed from the declarations as without it: never shown for source they were not
computed from. numpy and scipy are build requirements for this (``pyproject.toml``); if
the catalog cannot be computed the build goes on without it, saying why.
"""

from __future__ import annotations

import os
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

_WRITE = "from labs.catalog import write_shipped; write_shipped()"


class BuildWithCatalog(build_py):
    """build_py, then ``labs/catalog.json`` computed from the built copy."""

    def run(self) -> None:
        super().run()
        if self.dry_run:
            return
        build = os.path.abspath(self.build_lib)
        # the build's copy first, then whatever the build's environment put on the path
        # (pip's isolated build environment reaches its numpy and scipy through it)
        path = os.pathsep.join(p for p in (build, os.environ.get("PYTHONPATH", "")) if p)
        env = {**os.environ, "PYTHONPATH": path, "PYTHONDONTWRITEBYTECODE": "1"}
        done = subprocess.run(
            [sys.executable, "-c", _WRITE], cwd=build, env=env, capture_output=True, text=True
        )
        if done.returncode != 0:
            reason = (done.stderr.strip().splitlines() or ["no message"])[-1]
            print(f"warning: no catalog in the build ({reason})", file=sys.stderr)


setup(cmdclass={"build_py": BuildWithCatalog})
