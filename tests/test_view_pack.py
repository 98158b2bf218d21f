"""The views' messages packed by the C msgpack package are the very bytes meshcat's own
pure-Python umsgpack writes (labs/view/scene.py: ``packb``), for the commands of real
recordings (typed arrays as extension types, float32) and the interactive page's state
(float64)."""

from __future__ import annotations

import pytest

pytest.importorskip("meshcat")

import labs.view.scene as scene
from labs.engine import compare
from labs.view._meshcat import umsgpack
from labs.view.interactive import InteractiveServer, _KeyedRecorder, _pack
from labs.view.recording import record_run

SYSTEMS = ("simple_pendulum", "heavy_top_nutation", "newtons_cradle", "rolling_disk_circle")


def test_scene_commands_pack_as_umsgpack_does(registry, monkeypatch):
    lowered = []
    original = scene.pack

    def capture(command):
        lowered.append(command.lower())
        return original(command)

    monkeypatch.setattr(scene, "pack", capture)
    for name in SYSTEMS:
        system = registry.get(name)
        record_run(system, compare.run(system), _KeyedRecorder())
    assert len(lowered) > 50
    kinds = {type(v).__name__ for c in lowered for v in _leaves(c)}
    assert "Ext" in kinds and "float" in kinds  # typed arrays and plain floats both met
    for command in lowered:
        expected = umsgpack.packb(command, force_float_precision="single")
        assert scene.packb(command, single_float=True) == expected


def test_the_interactive_state_packs_as_umsgpack_does(registry):
    system = registry.get("simple_pendulum")
    result = compare.run(system)
    state = {
        "type": "dynlab_state",
        "wall_time": result.wall_time,
        "quantities": [q.to_json() for q in result.quantities],
        "messages": [b"\x00\x01", b""],
        "sliders": {"length (m)": 1.25, "n": 3},
        "busy": False,
        "tuple": (1, -2.5e-300, None),
    }
    assert _pack(state) == umsgpack.packb(state)
    assert InteractiveServer  # the server module imports with the C packer


def _leaves(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _leaves(v)
    elif isinstance(value, list | tuple):
        for v in value:
            yield from _leaves(v)
    else:
        yield value
