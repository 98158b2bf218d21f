"""The meshcat scene of a compiled MjModel: shapes, colours, floor, camera, and the recorder.

Layout of the viewer's tree (each a path the user can switch off in "Open Controls"):

    /meshcat/<system>/bodies/<body>                    the body's world pose (xpos, xmat;
                                                       animated)
    /meshcat/<system>/bodies/<body>/<geom>             the geom's fixed pose in the body
                                                       (geom_pos, geom_quat)
    /meshcat/<system>/bodies/<body>/<geom>/shape       its shape
    /meshcat/<system>/bodies/<body>/<geom>/cap_top     (capsules: cylinder + two spheres)
    /meshcat/<system>/overlays/<overlay>/...           trails, vectors, ghosts
    /meshcat/<system>/floor                            a floor under the motion

So a geom's world pose is MuJoCo's own composition, geom_xpos = xpos + xmat geom_pos,
and one track per moving body (not per geom) keeps the offline page small: a hoop of 37
capsules animates as one body. The pose goes on a parent path and the shape on a child
(FIDELITY.md, meshcat 0.3.2): the shape's own fixed transform (a cylinder turned from
three.js's +Y axis to MuJoCo's +Z, an ellipsoid's radii, a capsule's cap offsets) is the
object's matrix, never touched by an animation. meshcat refuses numpy scalars and
arrays as property values: every value sent is a Python float, int, bool, str or list.

:class:`SceneRecorder` keeps the commands as meshcat's own server tree does (the last
object, transform or property of a path wins; one animation) so that a page opened at
any time, or the offline HTML, replays the same scene.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable

import msgpack
import mujoco
import numpy as np

from labs.view._meshcat import (
    Path,
    SetAnimation,
    SetObject,
    SetProperty,
    SetTransform,
    umsgpack,
)
from labs.view._meshcat import geometry as mg

# mjtGeom values
_PLANE, _HFIELD, _SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = range(8)
#: MuJoCo's viewer shows geom groups 0, 1 and 2 by default; so does this one
VISIBLE_GROUPS = (0, 1, 2)
#: three.js cylinders run along +Y, MuJoCo's along +Z: a quarter turn about x maps y to z
Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])


def _as_ext(value: object) -> msgpack.ExtType:
    """meshcat's typed arrays (``umsgpack.Ext``) as msgpack's own extension type."""
    if isinstance(value, umsgpack.Ext):
        return msgpack.ExtType(value.type, value.data)
    raise TypeError(f"cannot pack {type(value).__name__}")


def packb(value: object, *, single_float: bool = False) -> bytes:
    """msgpack bytes of ``value``, by the C ``msgpack`` package: the very bytes meshcat's
    pure-Python umsgpack writes (tests/test_view_pack.py compares them), 50x faster (1.0 s
    against 0.02 s for the 109 commands of four systems' views: most of a slider move's
    wall time on the server was umsgpack)."""
    return msgpack.packb(value, use_single_float=single_float, default=_as_ext)


def pack(command: object) -> bytes:
    """A meshcat command as the viewer's WebSocket expects it: msgpack of ``lower()``.

    Floats go as float32: three.js keeps positions, matrices and keyframes in Float32Array
    anyway, so nothing the page shows is lost, and the offline page is half the size.
    """
    return packb(command.lower(), single_float=True)


class SceneRecorder:
    """Commands keyed by what they set, replayed in order to every new page.

    ``path`` is the meshcat root, so that ``Animation.at_frame(recorder, k)`` records
    keyframes under ``/meshcat`` as meshcat's own Visualizer would.
    """

    def __init__(self) -> None:
        self.path = Path(("meshcat",))
        self._commands: dict[tuple, bytes] = {}
        self._lock = threading.Lock()

    def __getitem__(self, path: str) -> _Node:
        return _Node(self, self.path.append(path))

    def record(self, key: tuple, command: object) -> bytes:
        message = pack(command)
        with self._lock:
            if key[0] == "animation":
                self._commands.pop(key, None)  # the animation goes last, after its targets
            self._commands[key] = message
        return message

    def delete_under(self, prefix: str) -> None:
        """Forget every recorded command on ``prefix`` and below."""
        with self._lock:
            for key in [
                k for k in self._commands if k[1] == prefix or k[1].startswith(prefix + "/")
            ]:
                del self._commands[key]

    def set_animation(
        self, animation: object, *, play: bool = True, repetitions: float = float("inf")
    ) -> bytes:
        return self.record(
            ("animation", ""), SetAnimation(animation, play=play, repetitions=repetitions)
        )

    def messages(self) -> list[bytes]:
        with self._lock:
            return list(self._commands.values())


class _Node:
    """A path of a :class:`SceneRecorder`, with meshcat Visualizer's setters."""

    def __init__(self, recorder: SceneRecorder, path: Path) -> None:
        self.recorder, self.path = recorder, path

    def __getitem__(self, path: str) -> _Node:
        return _Node(self.recorder, self.path.append(path))

    def set_object(self, obj: object) -> bytes:
        return self.recorder.record(("object", self.path.lower()), SetObject(obj, path=self.path))

    def set_transform(self, matrix: np.ndarray) -> bytes:
        matrix = np.asarray(matrix, dtype=float)
        return self.recorder.record(
            ("transform", self.path.lower()), SetTransform(matrix, self.path)
        )

    def set_property(self, key: str, value: object) -> bytes:
        return self.recorder.record(
            ("property", self.path.lower(), key), SetProperty(key, value, self.path)
        )


# ---- shapes ------------------------------------------------------------------------------


class Shape(mg.Mesh):
    """A mesh whose fixed transform in its parent frame is ``matrix`` (4x4).

    meshcat's Mesh flattens its intrinsic transform row-major, which three.js reads
    column-major; that is harmless for its diagonal ellipsoid scale but not for a
    rotation, so the matrix is written column-major here.
    """

    def __init__(
        self, geometry: mg.Geometry, material: mg.Material, matrix: np.ndarray | None = None
    ) -> None:
        super().__init__(geometry, material)
        self.matrix = np.eye(4) if matrix is None else np.asarray(matrix, dtype=float)

    def lower(self) -> dict:
        data = super().lower()
        data["object"]["matrix"] = [float(v) for v in self.matrix.T.flatten()]
        return data


class Plane(mg.Geometry):
    """three.js PlaneGeometry: width along x, height along y, normal +z (MuJoCo's plane)."""

    def __init__(self, width: float, height: float) -> None:
        super().__init__()
        self.width, self.height = float(width), float(height)

    def lower(self, object_data: dict) -> dict:
        return {
            "uuid": self.uuid,
            "type": "PlaneGeometry",
            "width": self.width,
            "height": self.height,
            "widthSegments": 1,
            "heightSegments": 1,
        }


def translation(offset: Iterable[float]) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = list(offset)
    return matrix


def pose(position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = position
    return matrix


def color_of(rgba: Iterable[float]) -> tuple[int, float]:
    """(0xRRGGBB, opacity) from an RGBA in [0, 1]."""
    r, g, b, a = (float(c) for c in rgba)
    to_byte = [int(round(255 * min(max(c, 0.0), 1.0))) for c in (r, g, b)]
    return int((to_byte[0] << 16) | (to_byte[1] << 8) | to_byte[2]), float(a)


def geom_rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    """The colour MuJoCo draws a geom in: its material's rgba if it has one, else its own."""
    material = int(model.geom_matid[geom])
    return np.array(model.mat_rgba[material] if material >= 0 else model.geom_rgba[geom])


def material(rgba: Iterable[float], opacity: float | None = None) -> mg.MeshPhongMaterial:
    color, alpha = color_of(rgba)
    alpha = alpha if opacity is None else float(opacity)
    return mg.MeshPhongMaterial(
        color=color, opacity=alpha, transparent=alpha < 1, depthWrite=alpha >= 1
    )


def geom_name(model: mujoco.MjModel, geom: int) -> str:
    return model.geom(geom).name or f"geom{geom}"


def geom_parts(
    model: mujoco.MjModel, geom: int, mat: mg.Material, plane_extent: float = 10.0
) -> dict[str, Shape]:
    """The meshcat shapes of geom ``geom`` in its own frame, by child name.

    sphere: radius size[0]; capsule: a cylinder of length 2 size[1] (along z) and two
    spheres at its ends; cylinder: radius size[0], length 2 size[1], along z; box: full
    lengths 2 size; ellipsoid: radii size (a unit sphere scaled); plane: 2 size[0] by
    2 size[1] (``plane_extent`` where MuJoCo's plane is infinite, size 0); mesh: the
    compiled vertices (already in the geom frame) and faces.
    """
    kind = int(model.geom_type[geom])
    size = [float(s) for s in model.geom_size[geom]]
    if kind == _SPHERE:
        return {"shape": Shape(mg.Sphere(size[0]), mat)}
    if kind == _CAPSULE:
        return {
            "shape": Shape(mg.Cylinder(2 * size[1], size[0]), mat, Y_TO_Z),
            "cap_top": Shape(mg.Sphere(size[0]), mat, translation([0, 0, size[1]])),
            "cap_bottom": Shape(mg.Sphere(size[0]), mat, translation([0, 0, -size[1]])),
        }
    if kind == _CYLINDER:
        return {"shape": Shape(mg.Cylinder(2 * size[1], size[0]), mat, Y_TO_Z)}
    if kind == _BOX:
        return {"shape": Shape(mg.Box([2 * s for s in size]), mat)}
    if kind == _ELLIPSOID:
        return {"shape": Shape(mg.Sphere(1.0), mat, np.diag(size + [1.0]))}
    if kind == _PLANE:
        width = 2 * size[0] if size[0] > 0 else plane_extent
        height = 2 * size[1] if size[1] > 0 else plane_extent
        return {"shape": Shape(Plane(width, height), mat)}
    if kind == _MESH:
        mesh = int(model.geom_dataid[geom])
        v0, nv = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        f0, nf = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        vertices = model.mesh_vert[v0 : v0 + nv]
        faces = model.mesh_face[f0 : f0 + nf]
        return {"shape": Shape(mg.TriangularMeshGeometry(vertices, faces), mat)}
    raise ValueError(
        f"geom {geom_name(model, geom)!r}: type {kind} (height field or SDF) "
        "is not drawn by the viewer"
    )


def drawn_geoms(model: mujoco.MjModel) -> list[int]:
    """The geoms the view draws: visible groups, not fully transparent, drawable types."""
    return [
        g
        for g in range(model.ngeom)
        if int(model.geom_group[g]) in VISIBLE_GROUPS
        and geom_rgba(model, g)[3] > 0
        and int(model.geom_type[g]) not in (_HFIELD, 8)
    ]


def set_camera(recorder: SceneRecorder, target: np.ndarray, radius: float) -> None:
    """Look at ``target`` from the front (-y), a little above and to the side, from far
    enough that a sphere of ``radius`` fills most of meshcat's 75-degree view.

    meshcat's camera sits in /Cameras/default/rotated, turned a quarter about x (three.js
    is y-up): a world offset (x, y, z) is (x, z, -y) there. Orbiting is about the parent's
    origin, so /Cameras/default goes to the target.
    """
    direction = np.array([0.35, -1.0, 0.55])
    offset = direction / np.linalg.norm(direction) * max(radius, 0.05) * 1.7
    recorder["/Cameras/default"].set_transform(translation(target))
    recorder["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
    )
    if radius > FAR_PLANE / 4:
        # meshcat's camera clips beyond 100 m: a run of a few hundred metres (a fall
        # through 30 time constants) would show nothing
        recorder["/Cameras/default/rotated/<object>"].set_property("far", float(8 * radius))


#: meshcat's camera far plane (m), PerspectiveCamera(75, 1, 0.01, 100) in its viewer
FAR_PLANE = 100.0


def set_floor(
    recorder: SceneRecorder,
    system_path: str,
    model: mujoco.MjModel,
    height: float,
    centre: np.ndarray,
    radius: float,
) -> None:
    """A floor plane at ``height`` (the model's "floor" material where it has one) and
    meshcat's grid moved onto it; meshcat's axes at the origin are hidden."""
    try:
        rgba = np.array(model.material("floor").rgba)
    except KeyError:
        rgba = np.array([0.8, 0.8, 0.8, 1.0])
    extent = max(4 * radius, 2.0)
    floor = Shape(Plane(extent, extent), material(rgba))
    recorder[f"{system_path}/floor"].set_transform(translation([centre[0], centre[1], height]))
    recorder[f"{system_path}/floor/shape"].set_object(floor)
    recorder["/Grid"].set_transform(translation([0, 0, height + 1e-3]))
    recorder["/Axes"].set_property("visible", False)
