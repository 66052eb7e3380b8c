"""Geometry for the symbolic planner: push paths on the 5 cm lattice, and "middle".

Frames and units: the robot base frame (x forward, away from the robot; y to the robot's
left; z up; table top at z = 0), metres. Positions are marker centres as ``all_update()``
stores them: an object's marker is its top centre, a container's marker lies on its floor.

Pushes move an object 5 cm per direction, so a push path is a walk on a 5 cm lattice
anchored at the object's start; :func:`plan_push` finds the shortest walk (fewest pushes,
then fewest turns) whose every push keeps the object and the pushing fingers clear of
the other footprints and inside the reachable, visible part of the table. Footprints are
per column: a tower is one, a case is as tall as its walls and what stands in it has its
own (:meth:`leracs.planning.forward.PredictedWorld.footprints`, the forward model); the
pushing hand's sweep and yaw are the primitive's (:mod:`leracs.robot.push_hand`).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from leracs.planning.forward import size_of
from leracs.robot.context import MotionConfig
from leracs.robot.markers import MarkerInfo, MarkerMap
from leracs.robot.primitives import DIRECTION_VECTORS, half_extent_along
from leracs.robot.push_hand import push_pose
from leracs.scene.footprint import Footprint
from leracs.scene.layout import (
    REACH_MAX_M,
    REACH_MIN_M,
    VISIBLE_AREA_M,
)

#: Clearance kept between a pushed object and any other footprint (m).
PUSH_MARGIN_M = 0.005
#: How far a push may turn the pushed block (rad): its footprint is grown to hold it turned
#: by this much either way. Set from the simulated arm (bench/robot.py --pushes 20, seeds
#: 2000-2019), where the median turn of a push was 1.9-10.6 degrees.
PUSH_TURN_SLACK_RAD = math.radians(12.0)
#: Spacing of the collision samples along one push (m).
SAMPLE_STEP_M = 0.01
_MOTION = MotionConfig()
PUSH_STEP_M = _MOTION.push_step_m
#: How many pushes a search for a nearby free spot looks ahead.
ASIDE_SEARCH_PUSHES = 6


# ---- push paths ------------------------------------------------------------------------
@dataclass(frozen=True)
class PushPath:
    """Directions of consecutive 5 cm pushes and where the object ends (2,) m."""

    directions: tuple[str, ...]
    end_m: np.ndarray
    residual_m: float


def lattice_target(start_m: np.ndarray, target_m: np.ndarray) -> tuple[int, int]:
    """The lattice step (i, j) nearest to *target_m* on the 5 cm lattice anchored at *start_m*."""
    delta = (np.asarray(target_m[:2], float) - np.asarray(start_m[:2], float)) / PUSH_STEP_M
    return round(float(delta[0])), round(float(delta[1]))


def _in_bounds(xy: np.ndarray) -> bool:
    x0, x1, y0, y1 = VISIBLE_AREA_M
    reach = math.hypot(float(xy[0]), float(xy[1]))
    return x0 <= xy[0] <= x1 and y0 <= xy[1] <= y1 and REACH_MIN_M <= reach <= REACH_MAX_M


def turned_half_m(mover: MarkerInfo) -> tuple[float, float]:
    """Half extents (x, y) m of a box that holds the mover's footprint turned by up to
    :data:`PUSH_TURN_SLACK_RAD` about its centre."""
    sx, sy, _ = size_of(mover)
    c, s = math.cos(PUSH_TURN_SLACK_RAD), math.sin(PUSH_TURN_SLACK_RAD)
    return 0.5 * (sx * c + sy * s), 0.5 * (sx * s + sy * c)


STEPS: dict[str, tuple[int, int]] = {"forward": (1, 0), "backward": (-1, 0), "left": (0, 1), "right": (0, -1)}


class PushSpace:
    """The 5 cm push lattice of one object among fixed obstacles.

    A push from a lattice node is allowed when the object stays in the reachable, visible
    table area and its footprint (its box, grown to hold it turned a little by the push, plus
    a margin) and the fingertips behind it keep clear of every obstacle; an object that starts
    closer than that to an obstacle may move, but never closer still.
    """

    def __init__(self, mover: MarkerInfo, start_m: np.ndarray, obstacles: Sequence[Footprint]) -> None:
        self.start = np.asarray(start_m[:2], float)
        self.obstacles = list(obstacles)
        self.mover = mover
        self.half_m = turned_half_m(mover)
        #: How far the grown footprint reaches from its centre at most (m).
        self.radius = math.hypot(*self.half_m) + PUSH_MARGIN_M
        self.allowed = min(0.0, self._clearance(self.start)) - 1e-6
        self._edges: dict[tuple[tuple[int, int], str], bool] = {}

    def footprint_at(self, point: np.ndarray) -> Footprint:
        """The mover's grown footprint with its centre at *point* (2,) m."""
        return Footprint.box(point, self.half_m, self.mover.yaw_rad)

    def _clearance(self, point: np.ndarray) -> float:
        if not self.obstacles:
            return math.inf
        here = self.footprint_at(point)
        return min(here.separation_m(o) for o in self.obstacles) - PUSH_MARGIN_M

    def xy(self, node: tuple[int, int]) -> np.ndarray:
        return self.start + PUSH_STEP_M * np.array(node, float)

    def step_ok(self, node: tuple[int, int], direction: str) -> bool:
        key = (node, direction)
        if key not in self._edges:
            self._edges[key] = self._step_ok(node, direction)
        return self._edges[key]

    def _step_ok(self, node: tuple[int, int], direction: str) -> bool:
        a = self.xy(node)
        d = DIRECTION_VECTORS[direction]
        b = a + PUSH_STEP_M * d
        if not _in_bounds(b):
            return False
        # As the primitive: the fingers start behind the object and stop short of its end
        # position, the hand turned for a sideways push only where it needs the room.
        half = half_extent_along(size_of(self.mover), self.mover.yaw_rad, d)
        pose = push_pose(a, half, d, PUSH_STEP_M, _MOTION, self.obstacles)
        tool_start, tool_end = pose.start_m, pose.end_m
        # The arm cannot push low down closer to its base than the reach ring (it was seen to
        # fail at 28 cm).
        for tool_xy in (tool_start, tool_end):
            if not REACH_MIN_M <= math.hypot(float(tool_xy[0]), float(tool_xy[1])) <= REACH_MAX_M + 0.05:
                return False
        if not pose.clear:
            return False
        samples = max(1, math.ceil(PUSH_STEP_M / SAMPLE_STEP_M))
        return all(
            self._clearance(a + (k / samples) * (b - a)) >= self.allowed for k in range(1, samples + 1)
        )

    def walk(self, directions: Sequence[str]) -> bool:
        """True when pushing in *directions*, in order, is allowed."""
        node = (0, 0)
        for direction in directions:
            if not self.step_ok(node, direction):
                return False
            di, dj = STEPS[direction]
            node = (node[0] + di, node[1] + dj)
        return True

    def search(self, target_m: np.ndarray, max_pushes: int = 24) -> PushPath | None:
        """The fewest pushes (then fewest turns) to the lattice node nearest *target_m*."""
        target = np.asarray(target_m[:2], float)
        goal = lattice_target(self.start, target)

        def estimate(node: tuple[int, int]) -> float:
            return float(abs(goal[0] - node[0]) + abs(goal[1] - node[1]))

        origin = (0, 0)
        best: dict[tuple[tuple[int, int], str | None], float] = {(origin, None): 0.0}
        queue: list[tuple[float, int, float, tuple[int, int], str | None, tuple[str, ...]]] = [
            (estimate(origin), 0, 0.0, origin, None, ())
        ]
        counter = 1
        while queue:
            _, _, cost, node, last, path = heapq.heappop(queue)
            if node == goal:
                end = self.xy(node)
                return PushPath(path, end, float(np.max(np.abs(end - target))))
            if len(path) >= max_pushes or cost > best.get((node, last), math.inf):
                continue
            for direction, (di, dj) in STEPS.items():
                nxt = (node[0] + di, node[1] + dj)
                new_cost = cost + 1.0 + (0.2 if last is not None and last != direction else 0.0)
                if new_cost >= best.get((nxt, direction), math.inf) or not self.step_ok(node, direction):
                    continue
                best[(nxt, direction)] = new_cost
                heapq.heappush(queue, (new_cost + estimate(nxt), counter, new_cost, nxt, direction, (*path, direction)))
                counter += 1
        return None

    def reachable(self, max_pushes: int) -> list[PushPath]:
        """Every node reachable in 1..*max_pushes* straight-line-first pushes, nearest first."""
        seen = {(0, 0)}
        frontier: list[tuple[tuple[int, int], tuple[str, ...]]] = [((0, 0), ())]
        out: list[PushPath] = []
        for _ in range(max_pushes):
            nxt_frontier = []
            for node, path in frontier:
                for direction, (di, dj) in STEPS.items():
                    nxt = (node[0] + di, node[1] + dj)
                    if nxt in seen or not self.step_ok(node, direction):
                        continue
                    seen.add(nxt)
                    walk = (*path, direction)
                    nxt_frontier.append((nxt, walk))
                    out.append(PushPath(walk, self.xy(nxt), 0.0))
            frontier = nxt_frontier
        return out


def plan_push(
    mover: MarkerInfo,
    start_m: np.ndarray,
    target_m: np.ndarray,
    obstacles: Sequence[Footprint],
    max_pushes: int = 24,
) -> PushPath | None:
    """The shortest collision-free push walk from *start_m* to the lattice point nearest
    *target_m* (both (2,) or (3,) m), or None when there is none within *max_pushes*."""
    return PushSpace(mover, start_m, obstacles).search(target_m, max_pushes)


def group_directions(directions: Sequence[str]) -> list[tuple[str, int]]:
    """Runs of equal directions: ``["right", "right", "forward"]`` -> ``[("right", 2), ("forward", 1)]``."""
    runs: list[tuple[str, int]] = []
    for direction in directions:
        if runs and runs[-1][0] == direction:
            runs[-1] = (direction, runs[-1][1] + 1)
        else:
            runs.append((direction, 1))
    return runs


# ---- spatial words ---------------------------------------------------------------------
def middle_of(marker_ids: Sequence[str], markers: MarkerMap) -> str | None:
    """The marker in the middle of a row of objects, or None when that is not clear.

    With three or more, the median along the row's long axis; with two, the one nearer
    to the centre line of the table (y = 0) by more than 3 cm.
    """
    known = [m for m in marker_ids if m in markers]
    if len(known) != len(marker_ids) or not known:
        return None
    if len(known) == 1:
        return known[0]
    points = np.array([markers[m].position_m[:2] for m in known])
    if len(known) == 2:
        ys = np.abs(points[:, 1])
        if abs(float(ys[0] - ys[1])) <= 0.03:
            return None
        return known[int(np.argmin(ys))]
    spread = points.max(axis=0) - points.min(axis=0)
    axis = int(np.argmax(spread))
    order = np.argsort(points[:, axis])
    if len(known) % 2 == 0:
        return None
    return known[int(order[len(known) // 2])]


def distance_m(a: MarkerInfo, b: MarkerInfo) -> float:
    """Distance between two markers on the table plane (m)."""
    return float(np.linalg.norm(a.position_m[:2] - b.position_m[:2]))
