"""MJCF models of the textbook systems, shipped with the package.

One folder a family (``pendulum/``, ``top/``, ...), each with a README saying where
its numbers come from; ``common/`` holds the materials (named by role) and the floor.
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parent


def path(relative: str) -> Path:
    """Absolute path of a model file given relative to ``models/``, e.g. ``pendulum/simple.xml``."""
    return ROOT / relative
