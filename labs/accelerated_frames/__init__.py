"""Accelerated frames: D'Alembert's principle (Housner & Hudson 7.17) as labs.

Each system's module declares it beside its model ``models/accelerated_frames/<stem>.xml``
and its closed forms ``analytic/<stem>.py``.
"""
