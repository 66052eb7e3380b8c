"""World: the simulated tabletop of one Layout (arm, table, objects, cameras).

Frames and units: world frame = robot base frame (x forward towards the user, y left,
z up, table top at z = 0), metres, seconds, quaternions w x y z. Object positions are
body centres (the centre of the object's outer box; a drawer's origin moves with it).
Camera poses are in the OpenCV convention (x right, y down, z forward).
"""

from __future__ import annotations

import copy as _copy
import logging
from types import TracebackType
from typing import Literal

import mujoco
import numpy as np
import numpy.typing as npt

from leracs.errors import UsageError
from leracs.logs import timed
from leracs.registry import UnknownNameError
from leracs.scene.environment import Environment
from leracs.scene.layout import Layout, ObjectKind, ObjectSpec
from leracs.sim.appearance import AppearanceConfig
from leracs.sim.arm import ARM_ACTUATORS, ARM_JOINTS, HOME_KEY, TCP_SITE
from leracs.sim.build import MAX_IMAGE_SIZE, build_scene, compile_scene
from leracs.sim.cameras import CAMERA_SPECS, CAMERAS, intrinsics, world_from_camera
from leracs.sim.ground_truth import GroundTruth
from leracs.sim.objects import DRAWER_TRAVEL_M, BuiltObject, segment_name
from leracs.sim.render import IMAGE_KINDS, ImageKind, RendererPool

log = logging.getLogger(__name__)


class World:
    """A MuJoCo world built from a Layout; ``model`` and ``data`` are public for controllers."""

    camera_names: tuple[str, ...] = CAMERAS

    def __init__(
        self,
        layout: Layout,
        model: mujoco.MjModel,
        objects: tuple[BuiltObject, ...],
        data: mujoco.MjData | None = None,
    ) -> None:
        """Use :meth:`from_layout`; *data* None starts at the home keyframe."""
        self.layout = layout
        self.model = model
        self._objects = objects
        self._index = {o.spec: i for i, o in enumerate(objects)}
        self._ground_truth = GroundTruth(model, objects)
        self._renderers = RendererPool(model, self._geom_segments())
        self._home_key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEY)
        joints = [model.joint(j).id for j in ARM_JOINTS]
        self._arm_qadr = [int(model.jnt_qposadr[j]) for j in joints]
        self._arm_dofadr = [int(model.jnt_dofadr[j]) for j in joints]
        self._arm_actuators = [int(model.actuator(a).id) for a in ARM_ACTUATORS]
        if data is None:
            self.data = mujoco.MjData(model)
            self.reset()
        else:
            self.data = data

    @classmethod
    def from_layout(cls, layout: Layout, appearance: AppearanceConfig | None = None) -> World:
        """Build, compile and reset the world of *layout* (about 0.1-0.2 s), with the
        lights and paint of *appearance* if given."""
        with timed(log, f"world {layout.setting} seed {layout.seed}: built ({len(layout.objects)} objects)"):
            scene = build_scene(layout, appearance)
            return cls(layout, compile_scene(scene), scene.objects)

    # ---- time ----------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the FR3 home keyframe (gripper open) with the objects at their layout poses."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self._home_key)
        mujoco.mj_forward(self.model, self.data)

    def step(self, n: int = 1) -> None:
        """Advance the physics by *n* steps of ``model.opt.timestep`` seconds."""
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise UsageError(f"step count must be a non-negative integer, got {n!r}")
        if n:
            mujoco.mj_step(self.model, self.data, nstep=n)

    def forward(self) -> None:
        """Recompute positions, contacts and forces from the current qpos/qvel."""
        mujoco.mj_forward(self.model, self.data)

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warnings raised since the last reset, by name (empty when none)."""
        return {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(self.data.warning) if int(w.number) > 0}

    # ---- arm -----------------------------------------------------------------------
    def arm_joint_positions(self) -> np.ndarray:
        """(7,) FR3 joint angles (rad)."""
        return np.array([self.data.qpos[a] for a in self._arm_qadr])

    def set_arm_joint_positions(self, q_rad: npt.ArrayLike) -> None:
        """Teleport the arm to *q_rad* (7,) and make it the position actuators' target."""
        q = np.asarray(q_rad, dtype=float).reshape(-1)
        if q.shape != (len(ARM_JOINTS),):
            raise UsageError(f"the FR3 has {len(ARM_JOINTS)} joints; got {q.size} angles")
        for adr, dof, act, value in zip(self._arm_qadr, self._arm_dofadr, self._arm_actuators, q, strict=True):
            self.data.qpos[adr] = value
            self.data.qvel[dof] = 0.0
            self.data.ctrl[act] = value
        mujoco.mj_forward(self.model, self.data)

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """TCP (centre between the finger pads) position (3,) in m and rotation (3, 3);
        the rotation's z column is the approach axis, its y column the closing direction."""
        mujoco.mj_kinematics(self.model, self.data)
        site = self.model.site(TCP_SITE).id
        return np.array(self.data.site_xpos[site]), self.data.site_xmat[site].reshape(3, 3).copy()

    # ---- objects -------------------------------------------------------------------
    def _built(self, spec: ObjectSpec) -> tuple[int, BuiltObject]:
        i = self._index.get(spec)
        if i is None:
            known = ", ".join(segment_name(o.spec) for o in self._objects)
            raise UsageError(f"{spec.name} (marker {spec.marker_id}) is not in this world; objects: {known}")
        return i, self._objects[i]

    def body_id(self, spec: ObjectSpec) -> int:
        """MuJoCo id of the object's main body (a drawer's moving tray)."""
        return int(self.model.body(self._built(spec)[1].body).id)

    def object_position_m(self, spec: ObjectSpec) -> np.ndarray:
        """(3,) world position of the object's body centre (m)."""
        mujoco.mj_kinematics(self.model, self.data)
        return np.array(self.data.xpos[self.body_id(spec)])

    def object_pose(self, spec: ObjectSpec) -> tuple[np.ndarray, np.ndarray]:
        """Body centre (3,) in m and orientation quaternion (4,) w x y z, world frame."""
        mujoco.mj_kinematics(self.model, self.data)
        b = self.body_id(spec)
        return np.array(self.data.xpos[b]), np.array(self.data.xquat[b])

    def set_object_pose(
        self,
        spec: ObjectSpec,
        position_m: npt.ArrayLike,
        quat_wxyz: npt.ArrayLike | None = None,
    ) -> None:
        """Teleport a free object (body centre, orientation; None keeps it) and stop it."""
        _, built = self._built(spec)
        joint = self.model.joint(built.joint) if built.joint is not None else None
        if joint is None or self.model.jnt_type[joint.id] != mujoco.mjtJoint.mjJNT_FREE:
            raise UsageError(f"{segment_name(spec)} is not free; free kinds: cube, rectangle, case, dummy_fuse")
        qadr, vadr = int(self.model.jnt_qposadr[joint.id]), int(self.model.jnt_dofadr[joint.id])
        self.data.qpos[qadr : qadr + 3] = np.asarray(position_m, dtype=float)
        if quat_wxyz is not None:
            quat = np.asarray(quat_wxyz, dtype=float)
            self.data.qpos[qadr + 3 : qadr + 7] = quat / np.linalg.norm(quat)
        self.data.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def _drawer(self, spec: ObjectSpec) -> tuple[int, BuiltObject]:
        i, built = self._built(spec)
        if spec.kind is not ObjectKind.FUSE_HOLDER:
            raise UsageError(f"{segment_name(spec)} is a {spec.kind.value}; only fuse_holder objects are drawers")
        return i, built

    def drawer_opening_m(self, spec: ObjectSpec) -> float:
        """How far the fuse holder's drawer is pulled out (m); 0 is closed."""
        i, _ = self._drawer(spec)
        return self._ground_truth.drawer_opening_m(self.data, i)

    def set_drawer_opening(self, spec: ObjectSpec, opening_m: float) -> None:
        """Put the drawer at *opening_m* (0 .. DRAWER_TRAVEL_M) and stop it."""
        _, built = self._drawer(spec)
        if not 0.0 <= opening_m <= DRAWER_TRAVEL_M:
            raise UsageError(f"drawer opening must be 0..{DRAWER_TRAVEL_M} m, got {opening_m}")
        assert built.joint is not None
        joint = self.model.joint(built.joint).id
        self.data.qpos[self.model.jnt_qposadr[joint]] = opening_m
        self.data.qvel[self.model.jnt_dofadr[joint]] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def _drawer_point(self, spec: ObjectSpec, local: tuple[float, float, float] | None) -> np.ndarray:
        assert local is not None
        mujoco.mj_kinematics(self.model, self.data)
        b = self.body_id(spec)
        return np.array(self.data.xpos[b] + self.data.xmat[b].reshape(3, 3) @ np.asarray(local))

    def drawer_handle_position_m(self, spec: ObjectSpec) -> np.ndarray:
        """(3,) world centre of the drawer's handle bar (m)."""
        return self._drawer_point(spec, self._drawer(spec)[1].handle_m)

    def drawer_slot_position_m(self, spec: ObjectSpec) -> np.ndarray:
        """(3,) world point on the compartment floor where a fuse's bottom centre goes (m)."""
        return self._drawer_point(spec, self._drawer(spec)[1].slot_m)

    # ---- ground truth ----------------------------------------------------------------
    def ground_truth_environment(self) -> Environment:
        """The thesis-format Environment of the current state, from geometry."""
        return self._ground_truth.environment(self.data)

    def ground_truth_markers(self) -> dict[str, np.ndarray]:
        """Each marker's printed centre (3,) in world coordinates (m), keyed by marker id.

        This is the simulation's ground truth, for use until perception detects markers."""
        return {k: t[:3, 3].copy() for k, t in self._ground_truth.marker_poses(self.data).items()}

    def ground_truth_marker_poses(self) -> dict[str, np.ndarray]:
        """T_world_marker (4, 4) per marker id (OpenCV marker frame: x right, y up, z out)."""
        return self._ground_truth.marker_poses(self.data)

    # ---- cameras -------------------------------------------------------------------
    def _camera_id(self, camera: str) -> int:
        if camera not in CAMERA_SPECS:
            raise UnknownNameError("camera", camera, list(CAMERAS))
        return int(self.model.camera(camera).id)

    def _refresh_poses(self) -> None:
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def render(
        self,
        camera: str,
        kind: Literal["rgb", "depth", "segmentation"] = "rgb",
        width: int = 640,
        height: int = 480,
    ) -> np.ndarray:
        """RGB (H, W, 3) uint8, depth (H, W) float32 in m along the optical axis, or
        segmentation (H, W) int32 (ids of :meth:`segmentation_names`, -1 background)."""
        camera_id = self._camera_id(camera)
        if kind not in IMAGE_KINDS:
            raise UnknownNameError("image kind", kind, list(IMAGE_KINDS))
        max_w, max_h = MAX_IMAGE_SIZE
        for label, value, top in (("width", width, max_w), ("height", height, max_h)):
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= top:
                raise UsageError(f"image {label} must be an integer 1..{top}, got {value!r}")
        self._refresh_poses()
        image_kind: ImageKind = kind
        with timed(log, f"render {camera} {kind} {width}x{height}", logging.DEBUG):
            return self._renderers.render(self.data, camera_id, image_kind, width, height)

    def camera_intrinsics(self, camera: str, width: int, height: int) -> np.ndarray:
        """K (3, 3) in pixels for *camera* rendered at width x height."""
        camera_id = self._camera_id(camera)
        return intrinsics(float(self.model.cam_fovy[camera_id]), width, height)

    def T_world_camera(self, camera: str) -> np.ndarray:
        """(4, 4) pose of *camera* in the world; OpenCV camera frame (x right, y down, z ahead)."""
        camera_id = self._camera_id(camera)
        self._refresh_poses()
        return world_from_camera(self.data.cam_xpos[camera_id], self.data.cam_xmat[camera_id])

    def segmentation_names(self) -> dict[int, str]:
        """Segment id -> object name with marker (``red_cube_3``); -1 is everything else."""
        return {i: segment_name(o.spec) for i, o in enumerate(self._objects)}

    def _geom_segments(self) -> np.ndarray:
        segments = np.full(self.model.ngeom, -1, dtype=np.int32)
        body_segment = {self.model.body(name).id: i for i, o in enumerate(self._objects) for name in o.bodies}
        for g in range(self.model.ngeom):
            segments[g] = body_segment.get(int(self.model.geom_bodyid[g]), -1)
        return segments

    # ---- lifetime ------------------------------------------------------------------
    def copy(self) -> World:
        """An independent world in the current state (shares the compiled model)."""
        return World(self.layout, self.model, self._objects, _copy.copy(self.data))

    def close(self) -> None:
        """Free the renderers (the world stays usable; renderers are made again on demand)."""
        self._renderers.close()

    def __enter__(self) -> World:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"World({self.layout.setting!r}, seed={self.layout.seed}, t={self.time_s:.3f} s)"
