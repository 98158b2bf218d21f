"""The registry with every lab module imported.

Each module directly under ``labs/`` (other than the tool's own) declares systems with
``@register``; importing them all fills :data:`labs.engine.system.REGISTRY`. Discovery
means a new lab is a new file, with no list to edit.
"""

from __future__ import annotations

import importlib
import pkgutil

import labs
from labs.engine.system import REGISTRY, Registry

_NOT_LABS = {"cli", "catalog", "atomic", "bench", "plots"}
_loaded = False


def registry() -> Registry:
    """The registry, after importing every lab module once."""
    global _loaded
    if not _loaded:
        for module in pkgutil.iter_modules(labs.__path__):
            if not module.ispkg and module.name not in _NOT_LABS:
                importlib.import_module(f"labs.{module.name}")
        _loaded = True
    return REGISTRY
