"""The registry with every lab module imported.

Systems are declared with ``@register`` in two places, and importing them all fills
:data:`labs.engine.system.REGISTRY`:

* a family package under ``labs/`` (``labs/pendulum/``, one module per system, named by
  the system, beside the family's shared helpers in ``common.py``): every module in it, at
  any depth, is imported, except its drawings (``diagrams.py``: matplotlib code, imported
  only when a diagram is drawn), in the order of the package's ``SYSTEMS`` (module
  names, the book's order) and then by name;
* a module directly under ``labs/`` (a family in one file), still accepted.

The tool's own modules and packages (the engine, the viewer, the report, the exercises,
the command line) are not labs. Discovery means a new lab is a new file, with no list to
edit.
"""

from __future__ import annotations

import importlib
import pkgutil

import labs
from labs.engine.system import REGISTRY, Registry

#: modules and packages under labs/ that declare no systems
NOT_LABS = frozenset(
    {
        "cli",
        "catalog",
        "math_text",
        "atomic",
        "output",
        "bench",
        "plots",
        "engine",
        "view",
        "report",
        "exercises",
    }
)
#: modules inside a family package that declare no systems and are imported on demand
ON_DEMAND = frozenset({"diagrams"})
_loaded = False


def lab_modules() -> list[str]:
    """The dotted names of every module that may declare systems, in a stable order."""
    names: list[str] = []
    for module in sorted(pkgutil.iter_modules(labs.__path__), key=lambda m: m.name):
        if module.name in NOT_LABS or module.name.startswith("_"):
            continue
        dotted = f"labs.{module.name}"
        names.append(dotted)
        if module.ispkg:
            package = importlib.import_module(dotted)
            # the package's SYSTEMS (its modules in the book's order) first, then the
            # rest by name
            order = {f"{dotted}.{n}": i for i, n in enumerate(getattr(package, "SYSTEMS", ()))}
            for inner in sorted(
                pkgutil.walk_packages(package.__path__, prefix=f"{dotted}."),
                key=lambda m: (order.get(m.name, len(order)), m.name),
            ):
                if inner.name.rsplit(".", 1)[-1] not in ON_DEMAND:
                    names.append(inner.name)
    return names


def registry() -> Registry:
    """The registry, after importing every lab module once."""
    global _loaded
    if not _loaded:
        for name in lab_modules():
            importlib.import_module(name)
        _loaded = True
    return REGISTRY
