"""What the primitives run against: a robot, a marker source, the stored marker map."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from leracs.robot import blocked
from leracs.robot.base import Q_DOWN, Pose, Robot, Workspace
from leracs.robot.clearance import Obstacle, Surroundings, surroundings_of
from leracs.robot.markers import MarkerError, MarkerInfo, MarkerMap, MarkerSource, is_unmarked, without_explained


@dataclass
class MotionConfig:
    """Heights, poses and distances the primitives use (m, base frame)."""

    hover_m: float = 0.10
    low_camera: tuple[float, float, float] = (0.45, 0.0, 0.45)
    #: Where the wrist camera looks as well, relative to the low camera state. From the
    #: low camera state the simulated wrist camera sees the table over x 0.10-0.92 m and
    #: y -0.31..0.31 m (its image corners cast on the table); a look 22 cm to either side
    #: covers y -0.53..0.53 m, past the workspace's y -0.36..0.36 m. Derived from that
    #: footprint, not tuned on any trial.
    survey_offsets_m: tuple[tuple[float, float, float], ...] = ((0.0, 0.22, 0.0), (0.0, -0.22, 0.0))
    hand_over: tuple[float, float, float] = (0.62, 0.0, 0.30)
    push_step_m: float = 0.05
    push_height_m: float = 0.018
    push_standoff_m: float = 0.03
    #: Half the closed fingers' thickness across their broad face (m), and along their
    #: finger axis (the edge that leads an unturned sideways push).
    tool_half_m: float = 0.008
    tool_half_finger_axis_m: float = 0.013
    grasp_depth_m: float = 0.022
    release_gap_m: float = 0.012
    case_slot_offset_m: float = 0.036
    drawer_pull_m: float = 0.06
    release_width_m: float = 0.06
    handle_open_width_m: float = 0.036
    workspace: Workspace = field(default_factory=Workspace)

    def survey_poses(self) -> list[Pose]:
        """The camera poses of a survey: the low camera state moved by each survey offset."""
        low = np.asarray(self.low_camera, float)
        return [Pose.at(*(low + np.asarray(offset, float))) for offset in self.survey_offsets_m]


#: Half the Franka hand's length along its finger axis (m).
HAND_HALF_SPAN_M = 0.11


def down_quat(yaw_rad: float) -> np.ndarray:
    """Gripper pointing down, turned by *yaw_rad* about world z (w, x, y, z)."""
    from mink.lie import SO3  # imported when first needed: mink takes seconds to import

    return np.asarray((SO3.from_z_radians(yaw_rad) @ SO3(wxyz=Q_DOWN)).wxyz)


def square_yaw(yaw_rad: float) -> float:
    """The equivalent grasp yaw of a square footprint closest to zero (|yaw| <= pi/4)."""
    return (yaw_rad + math.pi / 4) % (math.pi / 2) - math.pi / 4


def grasp_yaw(info: MarkerInfo, markers: MarkerMap, blocked: Callable[[float], bool] | None = None) -> float:
    """Of the two top-down grasps of a square block, the one whose hand (about 22 cm
    long along the finger axis) stays furthest from the other markers of *markers*; a
    grasp *blocked* says the arm was stopped on before gives way to the other one."""
    base = square_yaw(info.yaw_rad)
    others = [m.position_m[:2] - info.position_m[:2] for m in markers.values() if m.marker_id != info.marker_id]

    def clearance(yaw: float) -> float:
        # Down-pointing hand turned by yaw: fingers open along (sin yaw, -cos yaw).
        axis = np.array([math.sin(yaw), -math.cos(yaw)])
        gaps = [
            float(np.linalg.norm(d - np.clip(d @ axis, -HAND_HALF_SPAN_M, HAND_HALF_SPAN_M) * axis)) for d in others
        ]
        return min(gaps, default=1.0)

    other = base - math.pi / 2 if base > 0 else base + math.pi / 2
    choices = sorted((base, other), key=clearance, reverse=True)
    if blocked is not None and blocked(choices[0]) and not blocked(choices[1]):
        return choices[1]
    return choices[0]


@dataclass
class ExecutionContext:
    """Mutable state while a plan executes."""

    robot: Robot
    source: MarkerSource
    config: MotionConfig = field(default_factory=MotionConfig)
    markers: MarkerMap = field(default_factory=dict)
    held: str | None = None
    held_offset_m: float = 0.0
    at: str | None = None
    case_contents: dict[str, list[str]] = field(default_factory=dict)
    #: Obstacles perception reported that carry no marker (depth regions above the table).
    obstacles: tuple[Obstacle, ...] = ()

    def marker(self, marker_id: str) -> MarkerInfo:
        if marker_id not in self.markers:
            ids = sorted((k for k in self.markers if not is_unmarked(k)), key=int)
            known = ", ".join(ids) or "none (run all_update() first)"
            raise MarkerError(f'unknown marker "{marker_id}"; stored markers: {known}')
        return self.markers[marker_id]

    def update_markers(self) -> None:
        """Merge fresh detections in; markers not seen now keep their stored position.
        A look that reports unknown obstacles replaces the stored ones (they carry no
        marker to match them by); one on a stored object's footprint is that object with
        its marker covered (a case with a block in it) and is dropped."""
        fresh = self.source.markers()
        if any(is_unmarked(k) for k in fresh):
            self.markers = {k: v for k, v in self.markers.items() if not is_unmarked(k)}
        self.markers.update(fresh)
        self.markers = without_explained(self.markers)
        self._recount_cases()

    def _recount_cases(self) -> None:
        self.case_contents = {}
        for case in self.markers.values():
            if not case.is_container or case.size_m is None:
                continue
            inner = 0.5 * min(case.size_m[0], case.size_m[1])
            inside = [
                m.marker_id
                for m in self.markers.values()
                if not m.is_container
                and float(np.linalg.norm(m.position_m[:2] - case.position_m[:2])) < inner
                and m.position_m[2] < case.top_z_m + 0.05
            ]
            self.case_contents[case.marker_id] = inside

    def surroundings(self) -> Surroundings:
        """What the robot is told of the table: the stored markers, the unknown obstacles
        and what the hand holds (:mod:`leracs.robot.clearance`)."""
        return surroundings_of(self.markers, self.held, self.held_offset_m, self.obstacles)

    def grasp_yaw(self, info: MarkerInfo) -> float:
        """The grasp yaw of *info* among the stored markers, away from a grasp of it the
        arm was blocked on before (see :func:`grasp_yaw`)."""
        return grasp_yaw(info, self.markers, lambda yaw: blocked.grasp_blocked(self.robot, info.marker_id, yaw))

    def grasp_pose(self, info: MarkerInfo, z_m: float) -> Pose:
        return Pose(np.array([info.position_m[0], info.position_m[1], z_m]), down_quat(self.grasp_yaw(info)))
