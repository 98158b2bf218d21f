"""The benchmark bicycle's eigenvalues against speed: the paper's figure 3, simulated.

Meijaard et al. (2007), figure 3: the real parts of the four eigenvalues of the
linearized benchmark bicycle from 0 to 10 m/s, and the imaginary part of the weave pair.
At rest the four roots are the inverted pendulum's, +-3.13 and +-5.53 1/s; the two
positive ones meet near 0.68 m/s and become the weave oscillation; the weave's real
part falls through zero at v_w = 4.29 m/s, the capsize root rises through zero at
v_c = 6.02 m/s, and the castering root falls roughly as -2.5 v.

Measured at each speed from the simulation alone: MuJoCo's linearization of steady
upright rolling at that speed (labs.bicycle.common.lateral_eigenvalues), the four real
parts sorted ascending (``real_1`` .. ``real_4``) and the largest imaginary part
(``imag``, 0 where all four are real). ``report_sweep`` draws them over 0-10 m/s.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from analytic import bicycle as theory
from labs.bicycle import common
from labs.engine.errors import InputError
from labs.engine.system import Convergence, Quantity, System, param, register

if TYPE_CHECKING:
    import mujoco

    from labs.engine.simulate import Trajectory

#: speeds (m/s) of :data:`SPECTRUM_SLOPE`: every 0.25 m/s, and every 0.01 m/s from 0.55
#: to 0.8 m/s, around the double root at 0.6843 m/s where the weave is born
SPECTRUM_SPEEDS = tuple(
    sorted(
        {0.25 * k for k in range(41) if not 0.55 <= 0.25 * k <= 0.8}
        | {round(0.55 + 0.01 * k, 2) for k in range(26)}
    )
)
#: |linearization - benchmark| / tc (1/s per s of contact time constant) of each sorted
#: real part and of the largest imaginary part, at each speed of
#: :data:`SPECTRUM_SPEEDS`: the larger of the values measured at tc = 2 ms and 0.5 ms
#: (they agree to a few per cent: first order in tc). A sorted value changes its mode
#: where two real parts cross (4.5-4.75 m/s), so the tolerance takes the largest of
#: each speed's neighbours (:func:`_slope`). Near the double root the slope peaks
#: (10 1/s per s at 0.68 m/s against 2.3 at 0.55)
SPECTRUM_SLOPE = {
    "real_1": (
        0.0585,
        0.9,
        1.92,
        2.14,
        2.18,
        2.23,
        2.27,
        2.32,
        2.36,
        2.41,
        2.45,
        2.5,
        2.54,
        2.59,
        2.64,
        2.69,
        2.73,
        2.78,
        2.83,
        2.88,
        2.93,
        2.98,
        3.02,
        3.07,
        3.12,
        3.17,
        3.22,
        3.27,
        3.32,
        4.4,
        5.91,
        7.63,
        9.58,
        11.8,
        14.2,
        16.9,
        19.9,
        23.1,
        26.7,
        30.5,
        34.6,
        39,
        43.8,
        48.8,
        54.1,
        59.7,
        65.6,
        71.8,
        78.3,
        85.1,
        92.2,
        99.6,
        107,
        115,
        124,
        132,
        141,
        150,
        160,
        170,
        180,
        191,
        201,
        212,
        224,
        236,
    ),
    "real_2": (
        0.0216,
        0.0289,
        0.0157,
        0.013,
        0.012,
        0.012,
        0.011,
        0.011,
        0.01,
        0.009,
        0.009,
        0.009,
        0.008,
        0.008,
        0.007,
        0.007,
        0.006,
        0.006,
        0.006,
        0.005,
        0.005,
        0.005,
        0.004,
        0.00407,
        0.004,
        0.004,
        0.004,
        0.004,
        0.004,
        0.00782,
        0.038,
        0.104,
        0.216,
        0.38,
        0.603,
        0.891,
        1.25,
        1.66,
        2.12,
        2.55,
        2.8,
        2.6,
        1.9,
        1.15,
        6.39,
        7.09,
        7.76,
        8.43,
        9.12,
        9.83,
        10.6,
        11.3,
        12.1,
        13,
        13.8,
        14.7,
        15.7,
        16.6,
        17.6,
        18.6,
        19.7,
        20.8,
        21.9,
        23,
        24.2,
        25.4,
    ),
    "real_3": (
        0.0119,
        0.0848,
        0.478,
        0.703,
        0.766,
        0.836,
        0.918,
        1.01,
        1.12,
        1.26,
        1.42,
        1.63,
        1.91,
        2.3,
        2.92,
        4.09,
        8.14,
        0.977,
        0.989,
        1,
        1.01,
        1.02,
        1.03,
        1.05,
        1.06,
        1.07,
        1.08,
        1.09,
        1.1,
        1.32,
        1.55,
        1.77,
        1.96,
        2.13,
        2.29,
        2.43,
        2.57,
        2.7,
        2.84,
        3.02,
        3.33,
        3.9,
        4.73,
        5.61,
        6.39,
        7.09,
        7.76,
        8.43,
        9.12,
        9.83,
        10.6,
        11.3,
        12.1,
        13,
        13.8,
        14.7,
        15.7,
        16.6,
        17.6,
        18.6,
        19.7,
        20.8,
        21.9,
        23,
        24.2,
        25.4,
    ),
    "real_4": (
        0.0505,
        0.865,
        1.94,
        2.29,
        2.38,
        2.47,
        2.58,
        2.69,
        2.83,
        2.98,
        3.17,
        3.4,
        3.69,
        4.11,
        4.75,
        5.94,
        10,
        0.977,
        0.989,
        1,
        1.01,
        1.02,
        1.03,
        1.05,
        1.06,
        1.07,
        1.08,
        1.09,
        1.1,
        1.32,
        1.55,
        1.77,
        1.96,
        2.13,
        2.29,
        2.43,
        2.57,
        2.7,
        2.84,
        3.02,
        3.33,
        3.9,
        4.73,
        5.61,
        0.655,
        0.385,
        0.242,
        0.165,
        0.122,
        0.0965,
        0.0813,
        0.0719,
        0.0658,
        0.0617,
        0.0589,
        0.0568,
        0.0551,
        0.0538,
        0.0527,
        0.0516,
        0.0506,
        0.0497,
        0.0488,
        0.0479,
        0.0471,
        0.0462,
    ),
    "imag": (
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        8.78,
        5.03,
        3.91,
        3.32,
        2.94,
        2.68,
        2.48,
        2.32,
        2.19,
        2.08,
        1.99,
        1.91,
        1.2,
        0.849,
        0.587,
        0.335,
        0.0685,
        0.269,
        0.609,
        1.01,
        1.48,
        2.05,
        2.76,
        3.62,
        4.58,
        5.4,
        5.98,
        6.47,
        6.96,
        7.5,
        8.08,
        8.71,
        9.38,
        10.1,
        10.8,
        11.6,
        12.4,
        13.2,
        14.1,
        15,
        15.9,
        16.9,
        17.8,
        18.8,
        19.9,
        20.9,
        22,
        23.1,
        24.3,
    ),
}
NAMES = ("real_1", "real_2", "real_3", "real_4", "imag")


def _slope(name: str, speed: float) -> float:
    """The measured slope at ``speed``: the envelope of the table's neighbours,
    interpolated (a sorted value's error jumps where its mode changes)."""
    table = np.asarray(SPECTRUM_SLOPE[name])
    envelope = np.maximum(table, np.maximum(np.roll(table, 1), np.roll(table, -1)))
    envelope[0], envelope[-1] = table[:2].max(), table[-2:].max()
    return float(np.interp(speed, SPECTRUM_SPEEDS, envelope))


def _tolerance(name: str):
    return lambda p, dt: (
        common.CONTACT_MARGIN
        * (_slope(name, p.speed) * p.contact_timeconst + common.CONTACT_FLOOR["capsize"])
    )


def sorted_parts(values: np.ndarray) -> dict[str, float]:
    """Real parts ascending and the largest imaginary part of four eigenvalues."""
    real = np.sort(np.asarray(values).real)
    return {
        **{f"real_{k + 1}": float(real[k]) for k in range(4)},
        "imag": float(np.abs(np.asarray(values).imag).max()),
    }


@dataclass(frozen=True)
class SpectrumParams:
    speed: float = param(
        5.0, unit="m/s", min=0.0, max=10.0, description="forward speed v of the rear contact"
    )
    contact_timeconst: float = param(
        0.002, unit="s", min=2e-4, max=0.004, description="contact time constant tc (solref[0])"
    )


REASON = (
    "first order in the contact time constant: $k(v)\\,t_c + e_0$, the slope $k(v)$ "
    "measured at $t_c$ = 2 and 0.5 ms every 0.25 m/s, $e_0 = 10^{-4}$/s the rim's floor; "
    "tolerance $1.5\\,(k(v)\\,t_c + e_0)$. At the default $t_c$ = 2 ms the compliant "
    "tyre moves the weave's real part by 1.8 %, so its tolerance (1.5x that) admits a 3 % "
    "error: the contact's, not the theory's; the stiff runs (0.25 ms) carry the 0.5 % "
    "check"
)


@register
class BicycleSpectrum(System):
    name = "bicycle_spectrum"
    title = "Whipple bicycle: eigenvalues against speed (the benchmark's figure 3)"
    section = "7.16"
    tags = ("bicycle", "rolling", "contact", "stability", "linearization")
    model_file = "bicycle/spectrum.xml"
    Params = SpectrumParams
    integrator = "implicitfast"
    named_elements = ("rear_frame", "steer", "rear_wheel", "front_wheel", "floor")
    report_sweep = ("speed", 0.0, 10.0, 21)
    notes = (
        "Sorted real parts: real_1 is the castering root at every speed; real_4 is the "
        "largest real part (positive below v_w = 4.29 and above v_c = 6.02 m/s). A "
        "limit of the lab: at 0.6843 m/s the two positive roots meet and the weave is "
        "born; at that double root the error goes as the square root of tc, not as tc "
        "(0.057 1/s at 2 ms, 0.020 at 0.25 ms: 2.85x for 8x), and the first-order "
        "tolerance fails within about 3 mm/s of it (measured: 0.683-0.686 m/s at "
        "tc = 2 ms). Around it the slope table is measured every 0.01 m/s (the slope "
        "peaks at 10 1/s per s at 0.68 m/s), and every point of 0.40-0.89 m/s at that "
        "spacing passes at tc = 4, 2 and 0.25 ms."
    )
    quantities = tuple(
        Quantity(
            name,
            "1/s",
            (
                f"real part number {name[-1]} of the four, ascending"
                if name != "imag"
                else "largest imaginary part (the weave's angular frequency; 0 if none)"
            ),
            "absolute",
            _tolerance(name),
            REASON,
        )
        for name in NAMES
    )
    convergence = Convergence(
        "real_1",
        factors=(1.0, 0.5, 0.25, 0.125),
        expected_order=1.0,
        parameter="contact_timeconst",
    )

    def edit(self, spec: mujoco.MjSpec, p: SpectrumParams) -> None:
        common.set_contact(spec, p.contact_timeconst)

    def timestep(self, p: SpectrumParams) -> float:
        return common.timestep(p.contact_timeconst)

    def duration(self, p: SpectrumParams) -> float:
        return 1.5 * common.SETTLE_TIMECONSTS * p.contact_timeconst

    def initial_states(self, data: mujoco.MjData, p: SpectrumParams) -> Iterator[None]:
        common.start_rolling(data, p.speed, 0.0)
        yield

    def measure(self, trajectories: list[Trajectory], p: SpectrumParams) -> dict[str, float]:
        (upright,) = trajectories
        steady = common.settled_index(upright, p.contact_timeconst)
        return sorted_parts(
            common.lateral_eigenvalues(upright.model, upright.qpos[steady], upright.qvel[steady])
        )

    def predict(self, p: SpectrumParams) -> dict[str, float]:
        return sorted_parts(theory.eigenvalues(p.speed))

    def diagram(self, path: str, *, progress: Callable[[str], None] | None = None) -> dict:
        """The paper's figure 3: the real parts of the four eigenvalues (solid) and the
        weave's imaginary part (dashed) from the closed form, 0-10 m/s, with the
        simulation's linearization at every 0.5 m/s as points (one batched run through
        the engine at the defaults). PNG or SVG by the suffix of ``path``.

        Returns the speeds (m/s), the simulated and predicted real parts and imaginary
        parts (1/s), and v_w, v_c of the closed form (m/s).
        """
        import matplotlib

        matplotlib.use("Agg")
        from matplotlib.figure import Figure

        from labs.engine import compare
        from labs.plots import save_figure

        if not str(path).lower().endswith((".png", ".svg")):
            raise InputError(f"diagram file {path!r} must end in .png or .svg")
        speeds = [0.5 * k for k in range(21)]
        if progress:
            progress(f"{self.name}: {len(speeds)} speeds")
        results = compare.run_many(self, [{"speed": v} for v in speeds])

        def column(name: str, kind: str) -> list[float]:
            return [getattr(next(q for q in r.quantities if q.name == name), kind) for r in results]

        dense = np.linspace(0.0, 10.0, 401)
        curves = np.array([theory.eigenvalues(v) for v in dense])
        figure = Figure(figsize=(7.5, 5.0))
        axes = figure.subplots()
        for k in range(4):
            axes.plot(dense, curves[:, k].real, "-", color="#1f4e79", lw=1.2)
        axes.plot(dense, np.abs(curves.imag).max(axis=1), "--", color="#1f4e79", lw=1.2)
        for k, name in enumerate(NAMES[:4]):
            axes.plot(
                speeds,
                column(name, "simulated"),
                "o",
                ms=3.5,
                color="#c0392b",
                label="simulated real parts (mjd_transitionFD)" if k == 0 else None,
            )
        axes.plot(
            speeds,
            column("imag", "simulated"),
            "s",
            ms=3.5,
            mfc="none",
            color="#c0392b",
            label="simulated imaginary part",
        )
        axes.plot([], [], "-", color="#1f4e79", label="benchmark: real parts")
        axes.plot([], [], "--", color="#1f4e79", label="benchmark: imaginary part (weave)")
        weave, capsize = theory.weave_speed(), theory.capsize_speed()
        axes.axvspan(weave, capsize, color="0.85", label=f"stable: {weave:.3f}-{capsize:.3f} m/s")
        axes.axhline(0.0, color="k", lw=0.6)
        axes.set_ylim(-10.0, 10.0)
        axes.set_xlim(0.0, 10.0)
        axes.set_xlabel("speed v (m/s)")
        axes.set_ylabel("eigenvalue (1/s)")
        axes.set_title(
            "Benchmark bicycle: eigenvalues against speed (Meijaard et al. 2007, fig. 3)"
        )
        axes.legend(fontsize=7, loc="lower right")
        axes.grid(alpha=0.3)
        save_figure(figure, path)
        return {
            "system": self.name,
            "speeds": speeds,
            "simulated_real": [column(n, "simulated") for n in NAMES[:4]],
            "predicted_real": [column(n, "predicted") for n in NAMES[:4]],
            "simulated_imag": column("imag", "simulated"),
            "predicted_imag": column("imag", "predicted"),
            "weave_speed": weave,
            "capsize_speed": capsize,
            "path": str(path),
        }
