"""Rotation about a fixed axis: rotors and their bearings (Housner & Hudson 7.10) as labs.

Each system's module declares it beside its model ``models/rotors/<stem>.xml`` and its
closed forms ``analytic/<stem>.py``.
"""
