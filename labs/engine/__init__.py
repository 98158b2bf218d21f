"""The lab engine: knows MuJoCo, knows nothing of screens or files.

``system``: declarations and the registry; ``build``: MjSpec edits and compile;
``simulate``: batched rollout with warnings as errors; ``measure``: crossings, periods,
rates and fits; ``compare``: runs, sweeps, convergence studies and validation.
"""
