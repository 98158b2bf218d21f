"""Applied forces (drag, central, Lorentz) through MuJoCo's ``mjcb_passive`` callback.

A system that declares :meth:`~labs.engine.system.System.passive_force` adds its force
into ``data.qfrc_passive`` from the state alone. MuJoCo calls ``mjcb_passive`` inside
``mj_passive``, i.e. at every one of RK4's four stages, so a velocity- or position-dependent
force keeps the integrator's order. ``xfrc_applied`` (or an open-loop control) is held
constant over a step's four stages instead: a Kepler orbit (e = 0.5, 10 orbits,
dt = 1e-3) drifted +12 % in energy with it, and -3e-13 through ``mjcb_passive``.

``mjcb_passive`` is process-global, so :func:`passive_forces` installs a dispatcher for
the duration of a block only, under a lock, and always restores the previous callback.
The dispatcher finds each call's force by the model it is called with (the bindings
hand the callback the very ``MjModel`` object passed to rollout); a model it does not
know is passed on to the previous callback, if any. It is installed after compiling and
after the initial states are written: a callback installed during compile is called at
compile.

Threads: rollout's thread pool calls a Python callback through the GIL, so the threads
queue for it. Measured (Kepler orbit, 2 cases of 62 832 RK4 steps, 2-core machine): one
thread 11.0 s, two threads 36.5 s, with identical results. A system with a passive force
is therefore simulated on one thread (:data:`THREADS`). A minimal callback costs about
2.5 us a call, four calls a step; a 2-D inverse-square force written in plain Python
about 10 us a call (3-4x the cost of the bare RK4 step of a particle).
"""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Callable, Iterator, Mapping

import mujoco

#: rollout threads for a system with a passive force (the GIL serializes the callbacks)
THREADS = 1

PassiveForce = Callable[[mujoco.MjModel, mujoco.MjData], None]

_lock = threading.Lock()


@contextlib.contextmanager
def passive_forces(forces: Mapping[int, PassiveForce]) -> Iterator[None]:
    """Install ``mjcb_passive`` for the block: ``forces[id(model)](model, data)`` per call.

    ``forces`` maps ``id(model)`` of each model simulated in the block to the function that
    adds its force into ``data.qfrc_passive``. The previous callback is restored on exit,
    whatever happens in the block.
    """
    table = dict(forces)
    with _lock:
        previous = mujoco.get_mjcb_passive()

        def dispatch(model: mujoco.MjModel, data: mujoco.MjData) -> None:
            force = table.get(id(model))
            if force is not None:
                force(model, data)
            elif previous is not None:
                previous(model, data)

        mujoco.set_mjcb_passive(dispatch)
        try:
            yield
        finally:
            mujoco.set_mjcb_passive(previous)


def has_passive_force(system: object) -> bool:
    """Whether ``system`` overrides :meth:`System.passive_force`."""
    return type(system).passive_force is not _base_passive_force()


@functools.cache
def _base_passive_force() -> Callable:
    """:meth:`System.passive_force` itself, looked up once (an import statement in
    :func:`has_passive_force` had run the import machinery every run)."""
    from labs.engine.system import System

    return System.passive_force
