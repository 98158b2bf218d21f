"""The keyframes written a whole track at a time are those meshcat's ``set_property``
builds a keyframe at a time, and the arrows' poses computed for all frames at once are
:func:`labs.view.recording.arrow_pose`'s, frame by frame (the per-frame loops were most
of recording a run for an interactive page's new view: labs/view/recording.py).

Tolerances: the same arithmetic in another order (a batched 3x3 product, a vectorized
norm) differs by a few units in the last place of float64, 1e-15 for these unit-sized
rotations (entries of magnitude <= 1, a few roundings of 1.1e-16 each): 1e-14 is a 10x
margin, and 1e8 times finer than the page's float32 (6e-8), where any real difference
in the poses would show.
"""

from __future__ import annotations

import mujoco
import numpy as np

from labs.view import kinematics
from labs.view._meshcat import Animation
from labs.view.recording import _keyframe_poses, _keyframe_scales, arrow_pose, arrow_poses
from labs.view.scene import SceneRecorder, pack

rng = np.random.default_rng(20)


def _rotations(count: int) -> np.ndarray:
    quats = rng.normal(size=(count, 4))
    quats /= np.linalg.norm(quats, axis=1)[:, None]
    out = np.empty((count, 9))
    for q, m in zip(quats, out, strict=True):
        mujoco.mju_quat2Mat(m, q)
    return out.reshape(count, 3, 3)


def _clip():
    return Animation().at_frame(SceneRecorder(), 0)["a/b"].get_clip()


def test_whole_tracks_are_the_keyframes_set_property_builds():
    count = 57
    positions = rng.normal(size=(count, 3))
    rotations = _rotations(count)
    lengths = rng.uniform(0.1, 2.0, size=count)
    whole = _clip()
    _keyframe_poses(whole, positions, rotations)
    _keyframe_scales(whole, lengths)
    by_frame = _clip()
    for j in range(count):  # the old loop: a keyframe at a time through meshcat
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, rotations[j].ravel())
        w, x, y, z = (float(v) for v in (quat if quat[0] >= 0 else -quat))
        by_frame.set_property(j, "position", "vector3", [float(v) for v in positions[j]])
        by_frame.set_property(j, "quaternion", "quaternion", [x, y, z, w])
    for j in range(count):
        by_frame.set_property(j, "scale", "vector3", [1.0, 1.0, float(lengths[j])])
    assert whole.lower() == by_frame.lower()  # exactly: the same numbers, the same order
    quats = np.array(whole.tracks["quaternion"].values)
    assert np.all(quats[:, 3] >= 0)  # w >= 0, as meshcat's own quaternion_from_matrix


def test_a_clip_with_keyframes_already_merges_them_as_set_property_does():
    clip = _clip()
    clip.set_property(0, "position", "vector3", [9.0, 9.0, 9.0])
    _keyframe_poses(clip, np.zeros((3, 3)), np.tile(np.eye(3), (3, 1, 1)))
    track = clip.tracks["position"]
    assert track.frames == [0, 0, 1, 2] and track.values[0] == [9.0, 9.0, 9.0]


def test_arrow_poses_are_arrow_pose_of_each_row():
    vectors = np.concatenate(
        [
            rng.normal(size=(200, 3)) * rng.uniform(1e-3, 1e3, size=(200, 1)),
            [[0, 0, 0], [0, 0, 2.5], [0, 0, -0.3], [1e-14, 0, -1], [0, 1e-13, 1], [3, 0, 0]],
        ]
    )
    origins = rng.normal(size=(len(vectors), 3))
    matrices, lengths = arrow_poses(origins, vectors)
    for origin, vector, matrix, length in zip(origins, vectors, matrices, lengths, strict=True):
        one, one_length = arrow_pose(origin, vector)
        np.testing.assert_allclose(matrix, one, rtol=0, atol=1e-14)
        assert length == one_length
    # and the rotation does what it is for: +z onto the vector's direction (to 1e-12: a
    # direction within 1e-12 rad of +z or -z is taken as along it, by rotation_z_to's rule)
    turned = matrices[:, :3, 2]
    nonzero = np.linalg.norm(vectors, axis=1) > 0
    np.testing.assert_allclose(
        turned[nonzero],
        vectors[nonzero] / np.linalg.norm(vectors[nonzero], axis=1)[:, None],
        atol=1e-12,
    )
    assert np.array_equal(matrices[200, :3, :3], kinematics.rotation_z_to(np.zeros(3)))


def test_the_packed_animation_is_unchanged_by_how_it_was_built():
    """The page receives the same bytes either way (float32 msgpack of the lowered clip)."""
    from labs.view._meshcat import SetAnimation

    count = 31
    positions, rotations = rng.normal(size=(count, 3)), _rotations(count)
    animations = []
    for whole in (True, False):
        animation = Animation(default_framerate=30.0)
        clip = animation.at_frame(SceneRecorder(), 0)["sys/bodies/bob"].get_clip()
        if whole:
            _keyframe_poses(clip, positions, rotations)
        else:
            for j in range(count):
                single = _clip()
                _keyframe_poses(single, positions[j : j + 1], rotations[j : j + 1])
                for name, track in single.tracks.items():
                    clip.set_property(j, name, track.jstype, track.values[0])
        animations.append(pack(SetAnimation(animation)))
    assert animations[0] == animations[1]
