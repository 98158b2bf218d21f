"""meshcat-python's pieces this package uses, imported once, quietly.

meshcat 0.3.2's package ``__init__`` imports its own zmq server, which imports the
deprecated ``zmq.eventloop.ioloop`` (a DeprecationWarning at import). This package uses
only meshcat's geometry, command and animation classes and its bundled viewer script,
never that server, so the warning is silenced for this import alone.
"""

from __future__ import annotations

import warnings
from pathlib import Path as _FilePath

with warnings.catch_warnings():
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    import meshcat
    import meshcat.geometry as geometry
    import umsgpack
    from meshcat.animation import Animation, AnimationTrack
    from meshcat.commands import Delete, SetAnimation, SetObject, SetProperty, SetTransform
    from meshcat.path import Path

#: meshcat's bundled viewer (three.js and the command handler)
VIEWER_SCRIPT = _FilePath(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"

__all__ = [
    "Animation",
    "AnimationTrack",
    "Delete",
    "Path",
    "SetAnimation",
    "SetObject",
    "SetProperty",
    "SetTransform",
    "VIEWER_SCRIPT",
    "geometry",
    "umsgpack",
]
