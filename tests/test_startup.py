"""`dynlab list`, `show`, `--help` and `--version` start at once.

Two paths, each checked in a fresh interpreter that runs the commands' own code
(``labs.cli.main``) and then reports what it imported. No timing here (the machine is
shared); README's "Speed" section has the times.

* From the declarations (no catalog yet, or the source changed): the registry is built and
  the heavy modules must still be absent: no MuJoCo, scipy, matplotlib or meshcat.
  `show` prints each system's default timestep, duration and accuracy, and a few labs
  derive those from closed forms that need scipy (an elliptic integral, a root, a
  quadrature): those systems are listed below with what they need, and the test also
  fails when one of them no longer needs scipy (take it off the list). None of them may
  import MuJoCo or matplotlib.
* From the catalog (``labs/catalog.py``: the documents computed on the first path, stored
  under a hash of the source): no declaration is imported, so neither numpy nor scipy,
  and every output is byte for byte the first path's.

The catalog is keyed by the source it was computed from: an edited lab or closed form
gets new documents, and a corrupt or unwritable catalog changes nothing but the time.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from checkout import CHECKOUT

HEAVY = ("scipy", "mujoco", "matplotlib", "meshcat", "playwright")

#: systems whose `show` evaluates a scipy closed form at the defaults, and which
SHOW_NEEDS_SCIPY: dict[str, str] = {
    "simple_pendulum": "the default step from the exact period (ellipk)",
    "physical_pendulum": "the default step from the exact period (ellipk)",
    "double_pendulum": "the normal modes (scipy.linalg.eigh)",
    "dalembert": "the duration from the exact period (ellipk)",
    "gyrocompass": "the period's tolerance (the exact period, a quadrature)",
    "pendulous_gyrocompass": "check(): the equilibrium (a root)",
    "damped_gyrocompass": "check(): the equilibrium (a root)",
    "gyrocompass_scaled": "check(): the copies' equilibria (a root)",
    "bouncing_ball": "check(): the contact's damping for the restitution (a root)",
    "two_spheres": "check(): the contact's damping for the restitution (a root)",
    "oblique_impact": "check(): the contact's damping for the restitution (a root)",
    "newtons_cradle": "check(): the contact's damping for the restitution (a root)",
    "struck_rod": "check(): the contact's damping for the restitution (a root)",
    "phase_portrait": "the duration from the orbit periods (ellipk)",
    "spring_chain": "check(): the principal modes (scipy.linalg.eigh)",
    "escape": "the duration from the time to distance (a quadrature)",
    "projectile": "the default step from the flight time with drag (a root)",
    "rutherford": "the duration from the transit time (a quadrature)",
    "rolling_disk_circle": "check(): the soft-contact steady circle (a root)",
    "rolling_disk_stability": "check(): the contact's penetration (a root)",
    "rolling_incline": "check(): the contact's penetration (a root)",
    "struck_ball": "check(): the contact's penetration (a root)",
    "heavy_top_nutation": "check(): the nutation's turning points (a root)",
    "sleeping_top": "the duration from the nutation (a root)",
    "torque_free_asymmetric": "the duration from the flip period (ellipk)",
    "masses_on_spinning_rod": "check(): the innermost radius (a root)",
    "thrown_pair": "the default step from the turning radius (a root)",
    "hard_sphere_scattering": "the default step from the soft contact's duration (a root)",
    "pendulum_similarity": "the duration from the exact periods (ellipk)",
}

#: the commands both probes run, then `show` and `show --json` of every system
COMMANDS = (["--help"], ["--version"], ["list"], ["list", "--json"], ["show", "--help"])

#: the command line's own modules, all the catalog's path imports: no family package, no
#: declaration, no engine beyond its errors and the integrators' names
CATALOG_PATH_MODULES = {
    "labs.cli",
    "labs.catalog",
    "labs.math_text",
    "labs.engine",
    "labs.engine.errors",
    "labs.engine.integrators",
}

PROBE_COMMON = r"""
import builtins, contextlib, io, json, sys

HEAVY = {heavy!r}
requested = set()
original_import = builtins.__import__


def spy(name, globals=None, locals=None, fromlist=(), level=0):
    if level == 0:
        requested.add(name.split(".")[0])
    return original_import(name, globals, locals, fromlist, level)


builtins.__import__ = spy
from labs import cli

outputs = {{}}


def run(argv):
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        try:
            code = cli.main(argv)
        except SystemExit as stop:  # argparse's --help and --version
            code = stop.code
    outputs[" ".join(argv)] = out.getvalue()
    return code


def heavy_loaded():
    return {{m.split(".")[0] for m in sys.modules}} & set(HEAVY)


codes = {{}}
loaded = {{package: "import labs.cli" for package in heavy_loaded()}}  # -> what loaded it


def step(argv):
    codes[" ".join(argv)] = run(argv)
    for package in heavy_loaded() - set(loaded):
        loaded[package] = " ".join(argv)
"""

#: the first path: every system's documents computed from the declarations
PROBE_DECLARATIONS = (
    PROBE_COMMON
    + r"""
from labs.catalog import registry

for argv in {commands!r}:
    step(argv)
names = registry().names()
scipy_free = [n for n in names if n not in {needs_scipy!r}]
for name in scipy_free:
    step(["show", name])
    step(["show", name, "--json"])
requested_by = {{}}
for name in {needs_scipy!r}:
    requested.clear()
    codes["show " + name] = run(["show", name])
    requested_by[name] = sorted(requested & set(HEAVY))
    codes["show " + name + " --json"] = run(["show", name, "--json"])
print(json.dumps({{"codes": codes, "loaded": loaded, "requested_by": requested_by,
                  "systems": names, "outputs": outputs}}))
"""
)

#: the second path: the same commands answered from the catalog the first one stored
PROBE_CATALOG = (
    PROBE_COMMON
    + r"""
for argv in {commands!r}:
    step(argv)
for name in {names!r}:
    step(["show", name])
    step(["show", name, "--json"])
labs_imported = sorted(m for m in sys.modules if m.startswith("labs."))
numpy = "numpy" in sys.modules
print(json.dumps({{"codes": codes, "loaded": loaded, "outputs": outputs, "numpy": numpy,
                  "labs_modules": labs_imported}}))
"""
)


def _python(code: str, cache: str, path: str = str(CHECKOUT)) -> dict:
    env = {**os.environ, "PYTHONPATH": path, "DYNLAB_CACHE_DIR": cache}
    # run in ``path``: `python -c` puts its working directory first on sys.path
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600, cwd=path
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def from_declarations(tmp_path_factory) -> tuple[dict, str]:
    """The first path's findings, and the catalog directory it filled."""
    cache = str(tmp_path_factory.mktemp("catalog"))
    code = PROBE_DECLARATIONS.format(
        heavy=HEAVY, commands=COMMANDS, needs_scipy=sorted(SHOW_NEEDS_SCIPY)
    )
    return _python(code, cache), cache


def test_list_show_help_and_version_import_no_heavy_module(from_declarations):
    found, _ = from_declarations
    failed = {command: code for command, code in found["codes"].items() if code not in (0, None)}
    assert not failed, f"commands that did not exit 0: {failed}"
    # every system was shown: the scipy-free ones first, with nothing heavy loaded
    assert found["loaded"] == {}, (
        f"heavy packages and the first command that loaded each: {found['loaded']}"
    )
    unknown = sorted(set(SHOW_NEEDS_SCIPY) - set(found["systems"]))
    assert not unknown, f"SHOW_NEEDS_SCIPY names no such system: {unknown}"
    for name, requested in found["requested_by"].items():
        assert requested == ["scipy"], (
            f"show {name}: imports {requested}; expected scipy alone "
            f"({SHOW_NEEDS_SCIPY[name]}); take it off SHOW_NEEDS_SCIPY if it needs none"
        )


def test_the_catalog_answers_without_importing_a_lab_or_numpy(from_declarations):
    first, cache = from_declarations
    code = PROBE_CATALOG.format(heavy=HEAVY, commands=COMMANDS, names=first["systems"])
    found = _python(code, cache)
    failed = {command: code for command, code in found["codes"].items() if code not in (0, None)}
    assert not failed, f"commands that did not exit 0: {failed}"
    assert found["loaded"] == {}, found["loaded"]
    assert not found["numpy"], "numpy was imported on the catalog's path"
    # the command line's own modules only: no family package, no declaration, no engine
    # beyond its errors and the integrators' names
    allowed = CATALOG_PATH_MODULES
    assert set(found["labs_modules"]) <= allowed, sorted(set(found["labs_modules"]) - allowed)
    # byte for byte what the declarations printed, for every command and system
    assert set(found["outputs"]) == set(first["outputs"])
    differ = [c for c in first["outputs"] if found["outputs"][c] != first["outputs"][c]]
    assert not differ, f"outputs that differ from the declarations': {differ[:5]}"
    assert len(first["outputs"]) == len(COMMANDS) + 2 * len(first["systems"])


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> str:
    """The wheel built from a copy of the checkout (offline, as tests/test_grading.py
    builds it) and unpacked: a fresh install's ``site-packages``, with no user catalog."""
    root = tmp_path_factory.mktemp("install")
    source = root / "src"
    shutil.copytree(
        CHECKOUT,
        source,
        ignore=shutil.ignore_patterns(".git", "*.egg-info", "build", "__pycache__", ".venv"),
    )
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q"]
        + [str(source), "-w", str(root / "wheel")],
        check=True,
        capture_output=True,
        timeout=600,
    )
    (wheel,) = (root / "wheel").glob("dynlab-*.whl")
    site = root / "site"
    zipfile.ZipFile(wheel).extractall(site)
    return str(site)


def test_a_fresh_install_answers_from_the_wheels_catalog(from_declarations, installed, tmp_path):
    """The wheel carries every system's documents (setup.py's build step): the first
    `list` and `show` after an install import no declaration and no numpy, print byte
    for byte what the declarations print, and compute nothing (the user's catalog stays
    empty). An installed lab edited afterwards is another source: its documents are
    computed again, never the wheel's."""
    first, _ = from_declarations
    shipped = json.loads((Path(installed) / "labs" / "catalog.json").read_text())
    assert [s["name"] for s in shipped["systems"]] == first["systems"]
    cache = tmp_path / "cache"
    cache.mkdir()
    code = PROBE_CATALOG.format(heavy=HEAVY, commands=COMMANDS, names=first["systems"])
    found = _python(code, str(cache), installed)
    failed = {command: code for command, code in found["codes"].items() if code not in (0, None)}
    assert not failed, f"commands that did not exit 0: {failed}"
    assert found["loaded"] == {} and not found["numpy"], found["loaded"]
    extra = set(found["labs_modules"]) - CATALOG_PATH_MODULES
    assert not extra, sorted(extra)
    differ = [c for c in first["outputs"] if found["outputs"].get(c) != first["outputs"][c]]
    assert not differ, f"outputs that differ from the declarations': {differ[:5]}"
    assert list(cache.iterdir()) == [], "the first call computed what the wheel carries"

    module = Path(installed) / "labs" / "pendulum" / "simple_pendulum.py"
    title = next(s["title"] for s in shipped["systems"] if s["name"] == "simple_pendulum")
    module.write_text(module.read_text().replace(f'title = "{title}"', 'title = "Edited"'))
    titles = _titles(["list", "--json"], str(cache), installed)
    assert titles["simple_pendulum"] == "Edited"
    assert len(list(cache.glob("catalog-*.json"))) == 1  # computed and stored


def _tool(args: list[str], cache: str, path: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": path, "DYNLAB_CACHE_DIR": cache}
    return subprocess.run(
        [sys.executable, "-m", "labs.cli", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        cwd=path,
    )


def _titles(args: list[str], cache: str, path: str) -> dict[str, str]:
    done = _tool(args, cache, path)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    return {s["name"]: s["title"] for s in json.loads(done.stdout)["systems"]}


def test_an_edited_source_gets_new_documents_and_a_broken_catalog_changes_nothing(tmp_path):
    """A copy of the sources: list, edit a lab's title and a closed form's module, list
    again; then a corrupt catalog, and a directory that cannot be a directory."""
    tree = tmp_path / "tree"
    for package in ("labs", "analytic"):
        shutil.copytree(
            CHECKOUT / package, tree / package, ignore=shutil.ignore_patterns("__pycache__")
        )
    cache = tmp_path / "cache"
    before = _titles(["list", "--json"], str(cache), str(tree))
    (first,) = list(cache.glob("catalog-*.json"))
    assert json.loads(first.read_text())["systems"][0]["name"] == next(iter(before))

    module = tree / "labs" / "pendulum" / "simple_pendulum.py"
    source = module.read_text()
    old = f'title = "{before["simple_pendulum"]}"'
    assert old in source
    module.write_text(source.replace(old, 'title = "An edited title"'))
    after = _titles(["list", "--json"], str(cache), str(tree))
    assert after["simple_pendulum"] == "An edited title"
    assert {k: v for k, v in after.items() if k != "simple_pendulum"} == {
        k: v for k, v in before.items() if k != "simple_pendulum"
    }
    assert len(list(cache.glob("catalog-*.json"))) == 2  # one per source tree

    # a closed form's module is source the documents depend on: a comment added names
    # another catalog
    closed_form = tree / "analytic" / "pendulum.py"
    closed_form.write_text(closed_form.read_text() + "\n# edited\n")
    assert _titles(["list", "--json"], str(cache), str(tree)) == after
    catalogs = sorted(cache.glob("catalog-*.json"), key=lambda p: p.stat().st_mtime_ns)
    assert len(catalogs) == 3

    # a corrupt catalog: the documents are computed again, and the file written whole
    newest = catalogs[-1]
    newest.write_text('{"format": 1, "key": "')
    assert _titles(["list", "--json"], str(cache), str(tree)) == after
    assert json.loads(newest.read_text())["systems"]

    # a catalog "directory" that is a file: the output is the same, nothing on stderr
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    assert _titles(["list", "--json"], str(blocked), str(tree)) == after
    shown = _tool(["show", "simple_pendulum"], str(blocked), str(tree))
    assert shown.returncode == 0 and shown.stderr == ""
    assert "An edited title" in shown.stdout

    # an unknown system still names the valid ones (exit 2), from the catalog's path too
    unknown = _tool(["show", "no_such_system"], str(cache), str(tree))
    assert unknown.returncode == 2 and "simple_pendulum" in unknown.stderr


def test_a_system_registered_by_a_program_is_listed_but_never_stored(tmp_path):
    code = r"""
import contextlib, io, json, os
from labs import cli
from labs.catalog import registry
from labs.engine.system import System, register

registry()


@register
class Extra(System):
    name = "extra_system"
    title = "A system of this program's own"
    section = "0.0"


out = io.StringIO()
with contextlib.redirect_stdout(out):
    code = cli.main(["list", "--json"])
names = [s["name"] for s in json.loads(out.getvalue())["systems"]]
print(json.dumps({"code": code, "listed": "extra_system" in names,
                  "stored": os.listdir(os.environ["DYNLAB_CACHE_DIR"])}))
"""
    cache = tmp_path / "cache"
    cache.mkdir()
    found = _python(code, str(cache))
    assert found == {"code": 0, "listed": True, "stored": []}
    # a clean process lists the lab modules' systems alone, and stores them
    titles = _titles(["list", "--json"], str(cache), str(CHECKOUT))
    assert "extra_system" not in titles and "simple_pendulum" in titles
    assert len(list(cache.glob("catalog-*.json"))) == 1


def test_version_reads_what_importlib_metadata_reads():
    """`--version` reads each package's dist-info METADATA itself (no importlib.metadata
    import): the versions are the ones importlib.metadata gives, and a package that is
    not installed says so."""
    from importlib import metadata

    from labs.cli import installed_version, version_text

    for name in ("mujoco", "dm-control", "dm_control", "meshcat", "numpy", "msgpack"):
        assert installed_version(name) == metadata.version(name), name
    assert installed_version("no-such-distribution-here") == "not installed"
    assert f"mujoco {metadata.version('mujoco')}" in version_text()
