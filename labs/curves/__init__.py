"""Descent along curves: the brachistochrone and the tautochrone (Housner & Hudson
9.13-9.14) as labs, one module a system, beside ``models/curves/<stem>.xml`` and
``analytic/<stem>.py``.
"""
