"""The two kinds of failure a user can meet, each with its exit code.

``InputError`` (exit 2): something the user asked for is not valid: an unknown system or
parameter, a value out of range, an unknown integrator. ``SimulationFailed`` (exit 3):
MuJoCo flagged the run (a warning such as bad qacc), so its numbers are not results.
"""


class DynlabError(Exception):
    """Base of the errors the tool reports as one line and an exit code."""

    exit_code = 1


class InputError(DynlabError, ValueError):
    """Bad input: the message names what was wrong and what is valid."""

    exit_code = 2


class SimulationFailed(DynlabError, RuntimeError):
    """MuJoCo flagged the simulation; the message names the warning and the time."""

    exit_code = 3
