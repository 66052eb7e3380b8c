"""The Foxglove channels of a session, with its values turned into Foxglove's built-in schemas.

One :class:`Channels` is bound to one ``foxglove.Context``: an execution's MCAP file, or the
live WebSocket server (:mod:`leracs.session.foxglove_live`). Topics and frames:

* ``/joint_states`` (``foxglove.JointStates``): the arm's seven joints (rad) and the gripper
  width (``gripper_width``, m) at the control rate;
* ``/tf`` (``foxglove.FrameTransforms``): ``world`` -> ``base`` -> ``tcp`` (the end effector)
  -> ``wrist_camera``, a fixed camera under ``world`` (``front_camera``), and ``marker_<id>``
  under ``base`` for every marker the session knows;
* ``/camera/<name>/image`` (``foxglove.CompressedImage``, JPEG) and
  ``/camera/<name>/calibration`` (``foxglove.CameraCalibration``) of the recorded camera;
* ``/plan/steps`` (``foxglove.Log``): each step of the plan when it starts and when it ends;
* ``/chat`` (``foxglove.Log``): the conversation, one message per turn;
* ``/scene`` (``foxglove.SceneUpdate``): the objects as boxes in the colour perception named.

Times are nanoseconds on the recording's clock (see :class:`leracs.session.mcap_log.Timeline`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from foxglove import Context
from foxglove.channels import (
    CameraCalibrationChannel,
    CompressedImageChannel,
    FrameTransformsChannel,
    JointStatesChannel,
    LogChannel,
    SceneUpdateChannel,
)
from foxglove.messages import (
    CameraCalibration,
    Color,
    CompressedImage,
    CubePrimitive,
    FrameTransform,
    FrameTransforms,
    JointState,
    JointStates,
    Log,
    LogLevel,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    TextPrimitive,
    Timestamp,
    Vector3,
)

from leracs.scene.entities import Entity, EntityNameError
from leracs.scene.layout import COLOUR_RGBA, DEFAULT_SIZE_M, ObjectKind

JOINTS, TF, STEPS, CHAT, SCENE = "/joint_states", "/tf", "/plan/steps", "/chat", "/scene"
WORLD, BASE, TCP, WRIST = "world", "base", "tcp", "wrist_camera"
GRIPPER_JOINT = "gripper_width"
#: Boxes of objects whose name has no colour word.
UNCOLOURED_RGBA = (0.6, 0.6, 0.6, 1.0)


def camera_slug(camera: str) -> str:
    """``front`` -> ``front``, ``camera 0`` -> ``camera_0`` (topic and frame names)."""
    return re.sub(r"[^A-Za-z0-9_]+", "_", camera).strip("_") or "camera"


def image_topic(camera: str) -> str:
    return f"/camera/{camera_slug(camera)}/image"


def calibration_topic(camera: str) -> str:
    return f"/camera/{camera_slug(camera)}/calibration"


def camera_frame(camera: str) -> str:
    """The frame of a camera's images: ``wrist_camera`` on the hand, ``<name>_camera`` elsewhere."""
    slug = camera_slug(camera)
    return WRIST if slug == "wrist" else f"{slug}_camera"


def stamp(ns: int) -> Timestamp:
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def quat_of(rotation: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation matrix (3, 3)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(np.asarray(rotation, float)[:3, :3]).as_quat()
    return float(w), float(x), float(y), float(z)


def transform(
    parent: str, child: str, ns: int, position_m: Sequence[float], quat_wxyz: Sequence[float]
) -> FrameTransform:
    w, x, y, z = (float(v) for v in quat_wxyz)
    px, py, pz = (float(v) for v in position_m)
    return FrameTransform(
        timestamp=stamp(ns),
        parent_frame_id=parent,
        child_frame_id=child,
        translation=Vector3(x=px, y=py, z=pz),
        rotation=Quaternion(x=x, y=y, z=z, w=w),
    )


def matrix_transform(parent: str, child: str, ns: int, T: Sequence[Sequence[float]]) -> FrameTransform:
    """A FrameTransform of *child* in *parent* from a 4x4 homogeneous matrix (m)."""
    matrix = np.asarray(T, float)
    return transform(parent, child, ns, matrix[:3, 3].tolist(), quat_of(matrix[:3, :3]))


class Channels:
    """The session's channels on one Foxglove context (see the module docstring)."""

    def __init__(self, context: Context, camera: str) -> None:
        self.camera = camera
        self._joints = JointStatesChannel(JOINTS, context=context)
        self._tf = FrameTransformsChannel(TF, context=context)
        self._image = CompressedImageChannel(image_topic(camera), context=context)
        self._calibration = CameraCalibrationChannel(calibration_topic(camera), context=context)
        self._steps = LogChannel(STEPS, context=context)
        self._chat = LogChannel(CHAT, context=context)
        self._scene = SceneUpdateChannel(SCENE, context=context)

    def subscribed(self) -> bool:
        """Whether a sink takes the joint states or the images (a live client subscribed)."""
        return bool(self._joints.has_sinks() or self._image.has_sinks())

    def close(self) -> None:
        for channel in (self._joints, self._tf, self._image, self._calibration, self._steps, self._chat, self._scene):
            channel.close()

    # ---- at the control rate ---------------------------------------------------------
    def motion(self, ns: int, names: Sequence[str], values: Sequence[float]) -> None:
        """One sample: joint positions then the gripper width, then the TCP (x y z, w x y z) in base."""
        n = len(names)
        if self._joints.has_sinks():
            joints = [JointState(name=name, position=float(v)) for name, v in zip(names, values[:n], strict=True)]
            self._joints.log(JointStates(timestamp=stamp(ns), joints=joints), log_time=ns)
        if self._tf.has_sinks():
            tcp = transform(BASE, TCP, ns, values[n : n + 3], values[n + 3 : n + 7])
            self._tf.log(FrameTransforms(transforms=[tcp]), log_time=ns)

    # ---- at the frame rate -----------------------------------------------------------
    def image(self, ns: int, jpeg: bytes) -> None:
        if self._image.has_sinks():
            message = CompressedImage(timestamp=stamp(ns), frame_id=camera_frame(self.camera), data=jpeg, format="jpeg")
            self._image.log(message, log_time=ns)

    def calibration(self, ns: int, width: int, height: int, K: Sequence[Sequence[float]], D: Sequence[float]) -> None:
        """The camera's intrinsics K (3x3, px) and OpenCV distortion D (none: a pinhole)."""
        k = [float(v) for row in K for v in row]
        fx, cx, fy, cy = k[0], k[2], k[4], k[5]
        message = CameraCalibration(
            timestamp=stamp(ns),
            frame_id=camera_frame(self.camera),
            width=int(width),
            height=int(height),
            distortion_model="plumb_bob" if len(D) == 5 else ("rational_polynomial" if len(D) == 8 else ""),
            D=[float(v) for v in D] if len(D) in (5, 8) else [],
            K=k,
            R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            P=[fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
        )
        self._calibration.log(message, log_time=ns)

    def transforms(self, ns: int, transforms: Iterable[FrameTransform]) -> None:
        listed = list(transforms)
        if listed:
            self._tf.log(FrameTransforms(transforms=listed), log_time=ns)

    # ---- events ----------------------------------------------------------------------
    def step(self, ns: int, index: int, total: int, call: str, status: str, message: str = "") -> None:
        """A plan step starting (``running``) or ending (``done``, ``failed``, ``cancelled``)."""
        what = "start" if status == "running" else f"end ({status})"
        text = f"step {index + 1}/{total} {call}: {what}" + (f" - {message}" if message else "")
        level = LogLevel.Error if status == "failed" else (LogLevel.Warning if status == "cancelled" else LogLevel.Info)
        self._steps.log(Log(timestamp=stamp(ns), level=level, message=text, name="plan"), log_time=ns)

    def turn(self, ns: int, role: str, kind: str, text: str) -> None:
        level = LogLevel.Error if kind == "error" else LogLevel.Info
        self._chat.log(Log(timestamp=stamp(ns), level=level, message=text, name=f"{role} ({kind})"), log_time=ns)

    def scene(self, ns: int, environment: dict[str, Any], markers: dict[str, Any] | None) -> None:
        """The objects of *environment* (thesis dict) with a marker in *markers* (JSON form) as
        boxes in the base frame, and a transform per marker."""
        known = markers or {}
        self.transforms(ns, marker_transforms(ns, known))
        entities = [e for e in (_entity(ns, name, known) for name in environment.get("objects", [])) if e is not None]
        self._scene.log(SceneUpdate(entities=entities), log_time=ns)


def marker_transforms(ns: int, markers: dict[str, Any]) -> list[FrameTransform]:
    """``base`` -> ``marker_<id>`` for each marker (position m, yaw rad about z)."""
    out = []
    for key, info in sorted(markers.items()):
        half = 0.5 * float(info.get("yaw_rad", 0.0))
        out.append(transform(BASE, f"marker_{key}", ns, info["position_m"], (np.cos(half), 0.0, 0.0, np.sin(half))))
    return out


def _entity(ns: int, name: str, markers: dict[str, Any]) -> SceneEntity | None:
    try:
        entity = Entity.parse(name)
    except EntityNameError:
        return None
    info = markers.get(entity.marker_id or "")
    if info is None:
        return None
    try:
        kind: ObjectKind | None = ObjectKind(info.get("kind") or entity.kind)
    except ValueError:
        kind = None
    size = info.get("size_m") or (DEFAULT_SIZE_M.get(kind) if kind is not None else None) or (0.045, 0.045, 0.045)
    sx, sy, sz = (float(v) for v in size)
    x, y, z = (float(v) for v in info["position_m"])
    # A block's marker lies on its top face, a case's on its floor.
    centre_z = z + sz / 2 if kind is not None and kind.container else z - sz / 2
    half = 0.5 * float(info.get("yaw_rad", 0.0))
    orientation = Quaternion(x=0.0, y=0.0, z=float(np.sin(half)), w=float(np.cos(half)))
    r, g, b, a = COLOUR_RGBA.get(entity.colour or "", UNCOLOURED_RGBA)
    cube = CubePrimitive(
        pose=Pose(position=Vector3(x=x, y=y, z=centre_z), orientation=orientation),
        size=Vector3(x=sx, y=sy, z=sz),
        color=Color(r=r, g=g, b=b, a=min(a, 0.9)),
    )
    label = TextPrimitive(
        pose=Pose(position=Vector3(x=x, y=y, z=centre_z + sz / 2 + 0.03), orientation=Quaternion(w=1.0)),
        billboard=True,
        font_size=12.0,
        scale_invariant=True,
        color=Color(r=1.0, g=1.0, b=1.0, a=1.0),
        text=str(entity),
    )
    return SceneEntity(timestamp=stamp(ns), frame_id=BASE, id=str(entity), cubes=[cube], texts=[label])
