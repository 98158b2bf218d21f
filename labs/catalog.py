"""The registry with every lab module imported, and the catalog `dynlab list` and `show`
print, kept on disk so that they answer without importing the labs.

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

**The catalog.** Importing the 64 declarations costs about 0.3 s of CPU (numpy alone is
about half of it, and 33 systems' ``show`` also evaluates a scipy closed form for the
default step or duration), while `list` prints four strings a system and `show` one
JSON-able document. So :func:`listing` and :func:`description` compute those documents
from the declarations once and keep them in a file under the user's cache directory
(:func:`cache_directory`), named by a key that is a hash of everything the documents are
computed from (:func:`catalog_key`): the path and bytes of every ``.py`` file under
``labs/`` and ``analytic/``, the Python version, and numpy's and scipy's version files.
Any edit to a lab, a closed form or the engine, a new or removed module, another
numpy or scipy, names another file, so a stored document is never shown for source it
was not computed from; computing the key reads about 1.8 MB (about 6 ms of CPU). A
missing, unreadable or corrupt file, or an unwritable directory, only means the documents
are computed again from the declarations, as without the catalog.

**The wheel's catalog.** The first call after an install has no file in the cache yet, and
computing the documents costs 0.77 s of CPU for `list` and 1.1 s for `show
simple_pendulum` (2-5 s wall at load 15-28 on 2 cores). So the wheel's build
(``setup.py``) writes every system's documents into ``labs/catalog.json``
(:func:`write_shipped`, :data:`SHIPPED`), keyed by the second hash of :func:`catalog_keys`:
the same source, Python version and numpy/scipy version files, without what differs
between the build's directory and the install's (the places, the files' times). When the
cache has no file for this source, that one is read if its key is this install's: the
first `list` then costs what a stored catalog does (0.11-0.12 s of CPU, as the cache's
file). An edited install, or another numpy or scipy than the build's, has another key, and
the documents are computed and stored as before.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import json
import math
import os
import sys
from typing import TYPE_CHECKING, Any

import labs

if TYPE_CHECKING:
    from labs.engine.system import Registry, System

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

#: the layout of a catalog file; a new layout is a new number (and so a new file name)
CATALOG_FORMAT = 1
#: the environment variable that names the catalog's directory; set and empty: no catalog
CACHE_VARIABLE = "DYNLAB_CACHE_DIR"
#: catalog files kept (one per source tree and Python seen: checkouts, versions); the
#: least recently written beyond these are removed
KEPT_CATALOGS = 8
#: the packages whose source the documents are computed from (hashed into the key)
SOURCE_PACKAGES = ("labs", "analytic")
#: the libraries whose results the closed forms return (their versions enter the key)
LIBRARIES = ("numpy", "scipy")
#: the catalog a wheel carries, every system's documents computed when it was built
#: (``setup.py``'s build step calls :func:`write_shipped`), beside this module
SHIPPED = "catalog.json"


def lab_modules() -> list[str]:
    """The dotted names of every module that may declare systems, in a stable order."""
    import pkgutil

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
    from labs.engine.system import REGISTRY

    if not _loaded:
        for name in lab_modules():
            importlib.import_module(name)
        _loaded = True
    return REGISTRY


# ---- the documents ---------------------------------------------------------------------


def list_entry(system: System) -> dict[str, Any]:
    """One system as `dynlab list --json` gives it: name, title, book section, tags."""
    return {
        "name": system.name,
        "title": system.title,
        "section": system.section,
        "tags": list(system.tags),
    }


def show_document(system: System) -> dict[str, Any]:
    """`dynlab show SYSTEM --json`: the declaration (parameters with unit, default and
    range; quantities; the convergence study) and the cost at the defaults: the default
    step, the steps it takes and the accuracy it meets (the system's stated target, or its
    estimate there)."""
    study = system.convergence
    defaults = system.params()
    step = system.timestep(defaults)
    return {
        "name": system.name,
        "title": system.title,
        "section": system.section,
        "tags": list(system.tags),
        "model": system.model_file,
        "integrator": system.integrator,
        "notes": system.notes,
        "related": list(system.related),
        "parameters": [p.to_json() for p in system.parameters()],
        "quantities": [
            {
                "name": q.name,
                "unit": q.unit,
                "description": q.description,
                "error_kind": q.error_kind,
                "reason": q.reason,
                "graded": q.graded,
            }
            for q in system.quantities
        ],
        "convergence": {
            "quantity": study.quantity,
            "factors": list(study.factors),
            "expected_order": study.expected_order,
            "parameter": study.parameter,
        },
        "accuracy": {
            "target": system.default_accuracy(defaults),
            "stated": system.accuracy is not None,
            "timestep": step,
            "steps": max(1, math.ceil(system.duration(defaults) / step - 1e-9)),
        },
    }


# ---- the catalog on disk -------------------------------------------------------------------


def _package_directory(name: str) -> str | None:
    """Where package ``name`` is, found without importing it (None: not installed)."""
    if name == "labs":
        return labs.__path__[0]
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        return None
    return next(iter(spec.submodule_search_locations))


def _read_bytes(path: str) -> bytes:
    with open(path, "rb") as stream:
        return stream.read()


def catalog_keys() -> tuple[str, str]:
    """Two hashes of everything the documents are computed from, in one reading of the
    source: the relative path and bytes of every ``.py`` file of :data:`SOURCE_PACKAGES`
    (found where they are imported from), the Python version and platform, and for each
    of :data:`LIBRARIES` its ``version.py``.

    The first names the catalog in the user's cache and adds where each package is (a
    checkout and an install keep separate files) and the size and time of each library's
    ``__init__.py`` (which a reinstall rewrites). The second, :data:`SHIPPED`'s key, leaves
    out what differs between the build's directory and the install's (the packages'
    places, the files' times): it is the same wherever the same source runs with the same
    Python, numpy and scipy."""
    user = hashlib.blake2b(digest_size=16)
    shipped = hashlib.blake2b(digest_size=16)

    def feed(*parts: str | bytes, portable: bool = True) -> None:
        for part in parts:
            data = part.encode() if isinstance(part, str) else part
            framed = b"%d:" % len(data) + data
            user.update(framed)
            if portable:
                shipped.update(framed)

    feed(f"format {CATALOG_FORMAT}", sys.version, sys.platform)
    for package in SOURCE_PACKAGES:
        root = _package_directory(package)
        feed(f"package {package}")
        feed(str(root), portable=False)
        if root is None:
            feed("absent")
            continue
        for directory, subdirectories, files in os.walk(root):
            subdirectories[:] = sorted(d for d in subdirectories if d != "__pycache__")
            for name in sorted(files):
                if name.endswith(".py"):
                    path = os.path.join(directory, name)
                    relative = os.path.relpath(path, root).replace(os.sep, "/")
                    feed(relative, _read_bytes(path))
    for library in LIBRARIES:
        root = _package_directory(library)
        feed(f"library {library}")
        feed(str(root), portable=False)
        if root is None:
            feed("absent")
            continue
        version = os.path.join(root, "version.py")
        feed(_read_bytes(version) if os.path.isfile(version) else b"")
        init = os.stat(os.path.join(root, "__init__.py"))
        feed(f"{init.st_size} {init.st_mtime_ns}", portable=False)
    return user.hexdigest(), shipped.hexdigest()


def catalog_key() -> str:
    """The user's catalog's key (:func:`catalog_keys`' first)."""
    return catalog_keys()[0]


def shipped_path() -> str:
    """Where :data:`SHIPPED` is: beside this module (an installed wheel carries it; a
    checkout has none)."""
    return os.path.join(labs.__path__[0], SHIPPED)


def cache_directory() -> str | None:
    """The catalog's directory: ``$DYNLAB_CACHE_DIR`` (set and empty: None, no catalog),
    else ``dynlab`` under ``$XDG_CACHE_HOME`` (``~/.cache`` when unset; on Windows
    ``%LOCALAPPDATA%``)."""
    chosen = os.environ.get(CACHE_VARIABLE)
    if chosen is not None:
        return os.path.expanduser(chosen) if chosen.strip() else None
    base = os.environ.get("XDG_CACHE_HOME") or (
        os.environ.get("LOCALAPPDATA") if sys.platform == "win32" else None
    )
    if not base:
        home = os.path.expanduser("~")
        if home == "~":  # no home directory to hold it: no catalog
            return None
        base = os.path.join(home, ".cache")
    return os.path.join(base, "dynlab")


class Catalog:
    """The stored documents of one source tree: the list and every ``show`` computed so
    far. ``listing`` and ``description`` compute what is missing from the declarations
    and store it (best effort: a directory that cannot be written is no error)."""

    def __init__(self, directory: str | None, shipped: str | None = None) -> None:
        self.directory = directory
        self.key, self.shipped_key = catalog_keys() if directory is not None else ("", "")
        self.systems: list[dict[str, Any]] | None = None
        self.shown: dict[str, dict[str, Any]] = {}
        self.source = "declarations"  # or "cache", or "shipped": where the documents came from
        self._read()
        if self.systems is None and directory is not None:
            self._read_shipped(shipped or shipped_path())

    @property
    def path(self) -> str | None:
        if self.directory is None:
            return None
        return os.path.join(self.directory, f"catalog-{self.key}.json")

    def _read(self) -> None:
        if self.path is not None and self._take(self.path, self.key):
            self.source = "cache"

    def _read_shipped(self, path: str) -> None:
        """The wheel's catalog, if it was computed from this very source with this Python,
        numpy and scipy (its key): every system's documents, so even the first `list` or
        `show` after an install imports no declaration."""
        if self._take(path, self.shipped_key):
            self.source = "shipped"

    def _take(self, path: str, key: str) -> bool:
        """The documents of the catalog file ``path`` if it is whole and has ``key``."""
        try:
            with open(path, encoding="utf-8") as stream:
                stored = json.load(stream)
        except (OSError, ValueError):
            return False
        if (
            not isinstance(stored, dict)
            or stored.get("format") != CATALOG_FORMAT
            or stored.get("key") != key
        ):
            return False
        systems, shown = stored.get("systems"), stored.get("show")
        if not isinstance(systems, list) or not isinstance(shown, dict):
            return False
        self.systems, self.shown = systems, shown
        return True

    def _write(self) -> None:
        path = self.path
        if path is None:
            return
        document = {
            "format": CATALOG_FORMAT,
            "key": self.key,
            "systems": self.systems,
            "show": self.shown,
        }
        try:
            os.makedirs(self.directory, exist_ok=True)
            _write_whole(path, document)
            _prune(self.directory)
        except (OSError, ValueError):
            pass

    def _from_declarations(self, name: str | None) -> None:
        """Compute the list (and ``name``'s show document) from the declarations, and
        store them if every system in the registry is a lab module's (a program that
        registers a system of its own sees it, but the catalog, which stands for the lab
        modules' source, never holds it)."""
        systems = registry()
        self.systems = [list_entry(s) for s in systems]
        if name is not None:
            # an unknown name raises the registry's InputError (valid names listed)
            self.shown[name] = json.loads(json.dumps(show_document(systems.get(name))))
        modules = set(lab_modules())
        if all(type(s).__module__ in modules for s in systems):
            self._write()

    def listing(self) -> list[dict[str, Any]]:
        if self.systems is None:
            self._from_declarations(None)
        return self.systems

    def description(self, name: str) -> dict[str, Any]:
        if name not in self.shown:
            self._from_declarations(name)
        return self.shown[name]


def _write_whole(path: str, document: dict[str, Any]) -> None:
    """``document`` as JSON at ``path``, written whole to a name of this process's own and
    renamed over it: a reader sees the old file or the new one, never half of one."""
    directory = os.path.dirname(path)
    temporary = os.path.join(directory, f".catalog-{os.getpid()}-{os.urandom(4).hex()}.tmp")
    try:
        with open(temporary, "x", encoding="utf-8") as stream:
            json.dump(document, stream, allow_nan=False)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def write_shipped(path: str | None = None) -> str:
    """Compute every system's documents from the declarations and write them, under the
    shipped key (:func:`catalog_keys`), to ``path`` (default :func:`shipped_path`): the
    wheel's build step, in a fresh interpreter that imports ``labs`` from the build's
    copy of the source. Refuses (RuntimeError) a registry holding a system that no lab
    module declares. Returns the path written."""
    systems = registry()
    modules = set(lab_modules())
    foreign = [s.name for s in systems if type(s).__module__ not in modules]
    if foreign:
        raise RuntimeError(f"systems declared outside the lab modules: {foreign}")
    document = {
        "format": CATALOG_FORMAT,
        "key": catalog_keys()[1],
        "systems": [list_entry(s) for s in systems],
        "show": {s.name: json.loads(json.dumps(show_document(s))) for s in systems},
    }
    path = path or shipped_path()
    _write_whole(path, document)
    return path


def _prune(directory: str) -> None:
    """Keep the :data:`KEPT_CATALOGS` most recently written catalog files."""
    files = []
    for name in os.listdir(directory):
        if name.startswith("catalog-") and name.endswith(".json"):
            path = os.path.join(directory, name)
            try:
                files.append((os.stat(path).st_mtime_ns, path))
            except OSError:
                continue
    for _, path in sorted(files, reverse=True)[KEPT_CATALOGS:]:
        try:
            os.unlink(path)
        except OSError:
            pass


_catalog: Catalog | None = None


def catalog() -> Catalog:
    """This process's catalog (the key is computed once)."""
    global _catalog
    if _catalog is None:
        _catalog = Catalog(cache_directory())
    return _catalog


def listing() -> list[dict[str, Any]]:
    """Every system's :func:`list_entry`, in the registry's order."""
    return catalog().listing()


def description(name: str) -> dict[str, Any]:
    """System ``name``'s :func:`show_document` (an unknown name: InputError)."""
    return catalog().description(name)
