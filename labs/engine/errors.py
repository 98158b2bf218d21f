"""The failures a user can meet, each with its exit code.

``InputError`` (exit 2): something the user asked for is not valid: an unknown system or
parameter, a value out of range, an unknown integrator. ``SimulationFailed`` (exit 3):
MuJoCo flagged the run (a warning such as bad qacc), so its numbers are not results.
``MeasurementFailed`` (exit 4): the run finished but a quantity could not be read from
its trajectory (no zero crossing within the simulated time, an empty window); the
message names the system, what was being measured and the cause. The same exit when a
lab's own hook (``check``, ``edit``, ``timestep`` ...) fails with an error of its code: the
message names the system, the hook and the line.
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


class MeasurementFailed(DynlabError, RuntimeError):
    """A quantity could not be measured from a finished run (too short, no event), or a
    lab's own hook failed (a fault in the lab's code, not in the input)."""

    exit_code = 4


#: exit codes of ``dynlab``, for the README and ``dynlab --help``
EXIT_CODES = (
    (0, "success (every graded quantity within its tolerance)"),
    (1, "a graded quantity or a convergence order outside its tolerance (run, validate)"),
    (2, "bad input: the message names what was wrong and what is valid"),
    (3, "MuJoCo flagged the simulation (a blown-up state); its numbers are not results"),
    (
        4,
        "a quantity could not be measured from the run (e.g. no zero crossing), or a "
        "lab's own code failed (its check, edit ... hook)",
    ),
)
