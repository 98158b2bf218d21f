"""`dynlab list`, `show`, `--help` and `--version` start at once: they import no MuJoCo,
scipy, matplotlib or meshcat.

A fresh interpreter builds the registry and runs the commands' own code (``labs.cli.main``),
then reports what it imported: the heavy modules must be absent from ``sys.modules``. No
timing here (the machine is shared); README's "Speed" section has the times.

`show` prints each system's default timestep, duration and accuracy, and a few labs derive
those from closed forms that need scipy (an elliptic integral, a root, a quadrature): those
systems are listed below with what they need, and the test also fails when one of them no
longer needs scipy (take it off the list). None of them may import MuJoCo or matplotlib.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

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
    "accelerometer": "the tolerance's held-input error (scipy.linalg.expm)",
    "forced_vibration": "the tolerance's held-input error (scipy.linalg.expm)",
    "seismometer": "the tolerance's held-input error (scipy.linalg.expm)",
    "vibration_isolation": "the tolerance's held-input error (scipy.linalg.expm)",
    "masses_on_spinning_rod": "check(): the innermost radius (a root)",
    "thrown_pair": "the default step from the turning radius (a root)",
    "hard_sphere_scattering": "the default step from the soft contact's duration (a root)",
    "pendulum_similarity": "the duration from the exact periods (ellipk)",
}

PROBE = r"""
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
from labs.catalog import registry


def run(argv):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            return cli.main(argv)
        except SystemExit as stop:  # argparse's --help and --version
            return stop.code


def heavy_loaded():
    return {{m.split(".")[0] for m in sys.modules}} & set(HEAVY)


codes = {{}}
loaded = {{package: "import labs.cli" for package in heavy_loaded()}}  # -> what loaded it


def step(argv):
    codes[" ".join(argv)] = run(argv)
    for package in heavy_loaded() - set(loaded):
        loaded[package] = " ".join(argv)


for argv in (["--help"], ["--version"], ["list"], ["list", "--json"], ["show", "--help"]):
    step(argv)
names = registry().names()
scipy_free = [n for n in names if n not in {needs_scipy!r}]
for name in scipy_free:
    step(["show", name])
step(["show", scipy_free[0], "--json"])
requested_by = {{}}
for name in {needs_scipy!r}:
    requested.clear()
    codes["show " + name] = run(["show", name])
    requested_by[name] = sorted(requested & set(HEAVY))
print(json.dumps({{"codes": codes, "loaded": loaded, "requested_by": requested_by,
                  "systems": names}}))
"""


def _probe() -> dict:
    code = PROBE.format(heavy=HEAVY, needs_scipy=sorted(SHOW_NEEDS_SCIPY))
    env = {**os.environ, "PYTHONPATH": str(CHECKOUT)}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def test_list_show_help_and_version_import_no_heavy_module():
    found = _probe()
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
