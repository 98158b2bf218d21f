"""Theory of models (Housner & Hudson 1.7-1.8) as labs.

Each system's module declares it beside its model ``models/similarity/<stem>.xml`` and its
closed forms ``analytic/<stem>.py``. The scaled gyrocompass (``gyrocompass_scaled``) is
the other use of similarity in the lab; the two declare each other ``related``.
"""
