"""The Whipple bicycle (Meijaard, Papadopoulos, Ruina and Schwab 2007): the benchmark's
eigenvalues, its self-stable speed range, free runs and the eigenvalues against speed.

One module per system beside the family's shared helpers (``common``); the closed form is
``analytic/bicycle.py`` and the model ``models/bicycle/``.
"""
