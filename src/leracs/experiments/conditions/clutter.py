"""``clutter``: a table as people leave it.

Every block is turned (up to 45 degrees); one block is pushed against another so they
touch; one stands near the edge of the view or the arm's reach; one starts inside a
case, or stacked on another block; one or two distractors without markers (boxes of
other sizes and colours, some in the objects' own colours) stand among the objects.
The distractors are not task objects: the user does not ask for them in the environment,
and goals do not count them (see :func:`task_environment`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from leracs.experiments.conditions.base import Condition
from leracs.scene.layout import CASE_WALL_M, REACH_MAX_M, REACH_MIN_M, VISIBLE_AREA_M, ObjectKind, ObjectSpec
from leracs.sim.perturb import footprint_clear, moved, replace_objects, rotated

if TYPE_CHECKING:
    from leracs.scene.environment import Environment
    from leracs.scene.layout import Layout

TURN_DEG = 45.0
TOUCH_GAP_M = 0.001
#: How far inside the view's edge and the reach limit an "edge" block stands (m).
EDGE_MARGIN_M = (0.03, 0.05)
DISTRACTOR_COLOURS = ("grey", "white", "black", "red", "blue", "yellow")


def task_environment(environment: Environment) -> Environment:
    """*environment* without the objects that carry no marker (distractors)."""
    keep = [o for o in environment.objects if o.marker_id is not None]
    states = {k: v for k, v in environment.object_states.items() if k in {str(o) for o in keep}}
    return environment.model_copy(update={"objects": keep, "object_states": states})


def _blocks(objects: list[ObjectSpec]) -> list[int]:
    return [i for i, s in enumerate(objects) if s.kind in (ObjectKind.CUBE, ObjectKind.RECTANGLE) and not s.is_asset]


def _inside_view(x: float, y: float, margin_m: float) -> bool:
    x0, x1, y0, y1 = VISIBLE_AREA_M
    reach = math.hypot(x, y)
    return (
        x0 + margin_m <= x <= x1 - margin_m
        and y0 + margin_m <= y <= y1 - margin_m
        and REACH_MIN_M + margin_m <= reach <= REACH_MAX_M - margin_m
    )


class Clutter(Condition):
    name = "clutter"
    summary = "turned, touching, near the edge or reach limit, in cases or stacked; unmarked distractors"

    def layout(self, layout: Layout) -> Layout:
        objects = list(layout.objects)
        for i in _blocks(objects):
            objects[i] = rotated(objects[i], math.radians(self.rng.uniform(-TURN_DEG, TURN_DEG)))
        blocks = _blocks(objects)
        self.rng.shuffle(blocks)
        if len(blocks) >= 3:
            self._touch(objects, blocks[0], blocks[1])
            self._edge(objects, blocks[2])
        if len(blocks) >= 4:
            self._in_case_or_stacked(objects, blocks[3], blocks[1])
        for n in range(self.rng.choice((1, 2))):
            self._distractor(objects, n)
        return replace_objects(layout, objects)

    def _touch(self, objects: list[ObjectSpec], mover: int, anchor: int) -> None:
        a, m = objects[anchor], objects[mover]
        for _ in range(24):
            angle = self.rng.uniform(-math.pi, math.pi)
            # Square blocks: the centre distance where the footprints first touch along *angle*.
            reach = 0.5 * (a.size_m[0] + m.size_m[0]) / max(abs(math.cos(angle)), abs(math.sin(angle)))
            x = a.position_m[0] + (reach + TOUCH_GAP_M) * math.cos(angle)
            y = a.position_m[1] + (reach + TOUCH_GAP_M) * math.sin(angle)
            candidate = moved(m, x, y).model_copy(update={"yaw_rad": a.yaw_rad})
            others = [o for j, o in enumerate(objects) if j not in (anchor, mover)]
            if _inside_view(x, y, 0.03) and footprint_clear(candidate, others, 0.005):
                objects[mover] = candidate
                self.applied["touching"] = [m.name, a.name]
                return

    def _edge(self, objects: list[ObjectSpec], index: int) -> None:
        spec = objects[index]
        for _ in range(48):
            margin = self.rng.uniform(*EDGE_MARGIN_M)
            if self.rng.random() < 0.5:  # near the reach limit
                angle = self.rng.uniform(-0.5, 0.5)
                r = REACH_MAX_M - margin
                x, y = r * math.cos(angle), r * math.sin(angle)
            else:  # near a side edge of the view
                x0, x1, y0, y1 = VISIBLE_AREA_M
                x = self.rng.uniform(x0 + 0.06, x1 - 0.08)
                y = (y1 - margin) if self.rng.random() < 0.5 else (y0 + margin)
            candidate = moved(spec, x, y)
            others = [o for j, o in enumerate(objects) if j != index]
            if _inside_view(x, y, 0.0) and footprint_clear(candidate, others, 0.01):
                objects[index] = candidate
                self.applied["near_edge"] = {"object": spec.name, "x_m": round(x, 3), "y_m": round(y, 3)}
                return

    def _in_case_or_stacked(self, objects: list[ObjectSpec], index: int, base: int) -> None:
        spec = objects[index]
        cases = [j for j, s in enumerate(objects) if s.kind is ObjectKind.CASE]
        if cases and self.rng.random() < 0.5:
            case = objects[self.rng.choice(cases)]
            offset = 0.25 * (case.size_m[0] - 2 * CASE_WALL_M)
            x = case.position_m[0] + offset * math.cos(case.yaw_rad)
            y = case.position_m[1] + offset * math.sin(case.yaw_rad)
            objects[index] = moved(spec, x, y, CASE_WALL_M).model_copy(update={"yaw_rad": case.yaw_rad})
            self.applied["starts_inside"] = [spec.name, case.name]
        else:
            below = objects[base]
            x, y, z = below.position_m
            objects[index] = moved(spec, x, y, z + below.size_m[2]).model_copy(update={"yaw_rad": below.yaw_rad})
            self.applied["stacked"] = [spec.name, below.name]

    def _distractor(self, objects: list[ObjectSpec], n: int) -> None:
        colour = self.rng.choice(DISTRACTOR_COLOURS)
        side = self.rng.uniform(0.03, 0.06)
        size = (side, self.rng.uniform(0.03, 0.06), self.rng.uniform(0.02, 0.05))
        x0, x1, y0, y1 = VISIBLE_AREA_M
        for _ in range(64):
            x, y = self.rng.uniform(x0 + 0.04, x1 - 0.04), self.rng.uniform(y0 + 0.04, y1 - 0.04)
            spec = ObjectSpec(
                name=f"distractor_{n}",
                kind=ObjectKind.CUBE,
                colour=colour,
                size_m=size,
                position_m=(x, y, 0.0),
                yaw_rad=self.rng.uniform(-math.pi, math.pi),
            )
            if _inside_view(x, y, 0.02) and footprint_clear(spec, objects, 0.015):
                objects.append(spec)
                self.applied.setdefault("distractors", []).append(
                    {"colour": colour, "size_m": [round(v, 3) for v in size], "at_m": [round(x, 3), round(y, 3)]}
                )
                return
