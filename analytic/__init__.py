"""Closed-form textbook predictions (Housner & Hudson, Applied Mechanics: Dynamics).

numpy and scipy only: nothing here imports MuJoCo, so the predictions stay independent
of the simulation they check. SI units and radians throughout. scipy is imported inside
the functions that use it, so that declaring the systems (``dynlab list``, ``show``) loads
none of it (tests/test_startup.py).
"""
