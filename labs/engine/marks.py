"""Visual marks on a rolling body that make its spin visible in the 3-D view.

A disk, cylinder, hoop or ball that rolls looks the same at every angle of its spin: the
view cannot show whether it rolls, slides or spins in place. Its model carries a mark, a
geom that neither collides (``contype`` and ``conaffinity`` 0) nor weighs (``mass`` 0, or
the body's explicit ``inertial``), so the physics is the unmarked body's. A lab that
changes the body's size through the spec calls these helpers so that the mark follows.

* :func:`fit_spoke`: a box along the body's radius (a spoke from near the axis to 0.85 r)
  through the body's length, standing 0.5 mm proud of its faces: it turns with the spin.
* :func:`fit_band`: a flattened ellipsoid just outside a ball, a belt around one great
  circle: it tumbles as the ball rolls.

A rolling body's geometry changes nothing in its motion: the marks are checked to leave
every measured quantity where it was (``tests/test_view_marks.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import mujoco


#: how far a mark stands proud of the surface it marks (m): seen, never z-fighting
PROUD = 5e-4


def fit_spoke(spec: mujoco.MjSpec, name: str, radius: float, half_length: float) -> None:
    """Size and place the spoke geom ``name``: from 0.05 r to 0.85 r along the body's x
    axis, 0.16 r wide, ``half_length`` (m, the body's half-length along its axis) plus
    :data:`PROUD` each way along the geom's z axis (the body's axis)."""
    geom = spec.geom(name)
    geom.size = [0.4 * radius, 0.08 * radius, half_length + PROUD]
    geom.pos = [0.45 * radius, 0.0, 0.0]


def fit_band(spec: mujoco.MjSpec, name: str, radius: float) -> None:
    """Size the band geom ``name`` around a ball of ``radius`` (m): an ellipsoid of
    semi-axes 1.03 r, 1.03 r and 0.3 r, a belt about the ball's equator (its own xy
    plane). It stands 3 % proud, not :data:`PROUD`: the view draws spheres as polygons
    whose corners reach r, and a thinner belt hides between them."""
    spec.geom(name).size = [1.03 * radius, 1.03 * radius, 0.3 * radius]


__all__ = ["PROUD", "fit_band", "fit_spoke"]
