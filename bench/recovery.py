"""Closed-loop recovery on the simulated FR3: each kind of disturbance, with and without recovery.

For every layout seed and disturbance kind one chat session runs "put the red cube in the
blue case" on the simple setting (ground-truth interpreter, symbolic planner, top camera)
and the disturbance strikes after approval:

* ``moved``: the cube is moved 5-15 cm (uniform, seeded) to a free spot before execution;
* ``slip``: 60 control ticks into the transport the cube leaves the fingers and lands on a
  free spot 10 cm from where it stood;
* ``taken``: the cube is taken off the table.

Prints, per kind and condition, ``success_<kind>_<on|off>: k/n`` (the goal was reached;
for ``taken`` the run ended with the "can no longer be reached" message instead) and
``recoveries_<kind>_on: mean``. Seeds default to 100-104, outside the experiment's seeds.

    .venv/bin/python bench/recovery.py [--seeds 100 101 102]
"""

from __future__ import annotations

import argparse
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from leracs.scene.layout import ObjectSpec
from leracs.session.events import Outcome, StepEventModel
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import SimRigConfig
from leracs.session.service import ServiceConfig, SessionService
from leracs.session.sim_rig import SimRig
from leracs.sim import World

INSTRUCTION = "put the red cube in the blue case"
CUBE, CASE = 3, 1
KINDS = ("moved", "slip", "taken")


def free_spot(world: World, spec: ObjectSpec, distance_m: float) -> np.ndarray:
    """A point *distance_m* from *spec* on the table, at least 12 cm from every other object."""
    here = world.object_position_m(spec)
    others = [world.object_position_m(o)[:2] for o in world.layout.objects if o.marker_id != spec.marker_id]
    for angle in np.linspace(0.0, 2 * np.pi, 24, endpoint=False):
        spot = here[:2] + distance_m * np.array([np.cos(angle), np.sin(angle)])
        if 0.35 <= spot[0] <= 0.62 and abs(spot[1]) <= 0.30 and all(np.linalg.norm(spot - o) > 0.12 for o in others):
            return np.array([spot[0], spot[1], here[2]])
    raise RuntimeError("no free spot on the table")


def _slip(world: World, cube: ObjectSpec) -> Callable[[StepEventModel], None]:
    landing = free_spot(world, cube, 0.10)
    step = world.step
    ticks = {"left": -1}

    def stepping(n: int = 1) -> None:
        step(n)
        if ticks["left"] > 0:
            ticks["left"] -= 1
            if ticks["left"] == 0:
                world.set_object_pose(cube, landing, [1.0, 0.0, 0.0, 0.0])

    world.step = stepping  # type: ignore[method-assign]

    def arm(event: StepEventModel) -> None:
        if event.call == f'move_to_marker("{CASE}")' and event.status == "running" and ticks["left"] == -1:
            ticks["left"] = 60

    return arm


def trial(seed: int, kind: str, enabled: bool, root: Path) -> Outcome:
    config = ServiceConfig(
        root=root,
        rig=SimRigConfig(setting="simple", seed=seed, camera="top"),
        planner="symbolic",
        interpreter="ground_truth",
        threaded=False,
        recovery=RecoveryPolicy(enabled=enabled, auto_approve=True),
    )
    service = SessionService(config)
    try:
        rig = service.rig
        assert isinstance(rig, SimRig)
        world = rig.world
        session = service.create_session()
        session.snapshot()
        session.approve()
        session.instruction(INSTRUCTION)
        session.approve()
        cube = world.layout.by_marker(CUBE)
        on_step = None
        if kind == "moved":
            distance_m = float(np.random.default_rng(seed).uniform(0.05, 0.15))
            world.set_object_pose(cube, free_spot(world, cube, distance_m))
        elif kind == "slip":
            on_step = _slip(world, cube)
        else:
            world.set_object_pose(cube, [1.6, 1.6, -0.72])  # on the floor, out of every view
        return session.execute(on_step)
    finally:
        service.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[100, 101, 102, 103, 104])
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for kind in KINDS:
            for enabled in (True, False):
                outcomes = [trial(seed, kind, enabled, Path(tmp) / f"{kind}{enabled}{seed}") for seed in args.seeds]
                if kind == "taken":
                    good = sum("can no longer be reached" in o.failure for o in outcomes)
                else:
                    good = sum(o.goal_reached for o in outcomes)
                tag = "on" if enabled else "off"
                print(f"success_{kind}_{tag}: {good}/{len(outcomes)}", flush=True)
                if enabled:
                    print(f"recoveries_{kind}_on: {np.mean([o.recoveries for o in outcomes]):.2f}", flush=True)


if __name__ == "__main__":
    main()
