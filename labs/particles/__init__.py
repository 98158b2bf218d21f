"""Particles and moving frames: Housner & Hudson chapters 2-4 as labs, one module a system.

The family's shared helpers live in :mod:`labs.particles.common`; each system's module
declares it beside its model ``models/particles/<stem>.xml`` and its closed forms
``analytic/<stem>.py``. Applied forces (drag, central, Lorentz) are each system's
:meth:`~labs.engine.system.System.passive_force`, which the engine installs as MuJoCo's
``mjcb_passive`` for the run (``labs/engine/forces.py``).
"""
