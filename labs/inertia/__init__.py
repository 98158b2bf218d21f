"""Rigid bodies' mass distribution: Housner & Hudson chapter 7 (7.3-7.7) as labs.

The labs read MuJoCo's compiled model (``body_mass``, ``body_ipos``, ``body_inertia``,
``body_iquat``, which the compiler computes from the geoms and their density) and compare
it with the closed forms of ``analytic/inertia.py``; nothing moves.
"""
