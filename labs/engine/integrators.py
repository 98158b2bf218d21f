"""The integrators a run may use: MuJoCo's ``mjtIntegrator`` names, spelled out here so
that the command line's parser names them without importing MuJoCo or the declarations
(``labs.engine.build`` checks the names against MuJoCo's enum)."""

INTEGRATORS = ("Euler", "RK4", "implicit", "implicitfast", "discrete")
