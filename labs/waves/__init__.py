"""Longitudinal waves in an elastic bar (Housner & Hudson 8.1-8.3) as labs, one module a
system, beside ``models/waves/<stem>.xml`` and ``analytic/<stem>.py``.

The bar is lumped: N segments whose masses sit at the segment ends, joined by springs of
the segments' stiffness E A/dx. Fluid flow (8.4-8.8) is out of scope for a rigid-body
simulator.
"""
