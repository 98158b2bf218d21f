"""Systems of particles (Housner & Hudson 6.1-6.4) as labs.

Each system's module declares it beside its model ``models/particle_systems/<stem>.xml``
and its closed forms ``analytic/<stem>.py``.
"""
