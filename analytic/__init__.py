"""Closed-form textbook predictions (Housner & Hudson, Applied Mechanics: Dynamics).

numpy and scipy only: nothing here imports MuJoCo, so the predictions stay independent
of the simulation they check. SI units and radians throughout.
"""
