"""Closed-loop recovery on the simulated FR3: each kind of disturbance, with and without recovery.

For every layout seed and disturbance kind one chat session runs "put the red cube in the
blue case" on the simple setting (ground-truth interpreter, symbolic planner, top camera)
and the validation experiment's ``disturbance`` condition
(:class:`leracs.experiments.conditions.disturbance.Disturbance`, the one injector) strikes
during the execution, after the plan's first look:

* ``moved``: as the arm sets off toward an object it is about to pick, a person slides it
  5-15 cm (uniform, seeded) to a free spot;
* ``slip``: 20-60 control ticks into the transport the cube leaves the fingers and lands
  upright on the table below the hand;
* ``taken``: as the arm sets off toward it, the object is taken off the table.

Prints, per kind and condition, ``success_<kind>_<on|off>: k/n`` (the goal was reached;
for ``taken`` the run ended with the "can no longer be reached" message instead) and
``recoveries_<kind>_on: mean``. Seeds default to 100-104, outside the experiment's seeds.

    .venv/bin/python bench/recovery.py [--seeds 100 101 102]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from leracs.experiments.conditions.disturbance import Disturbance
from leracs.session.events import Outcome, StepEventModel
from leracs.session.recovery import RecoveryPolicy
from leracs.session.rig import SimRigConfig
from leracs.session.service import ServiceConfig, SessionService
from leracs.session.sim_rig import SimRig

INSTRUCTION = "put the red cube in the blue case"
CUBE = "3"
KINDS = ("moved", "slip", "taken")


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
        disturbance = Disturbance(seed, kind=kind)
        disturbance.attach(rig.robot)
        plan = session.plan
        assert plan is not None
        steps = list(plan.task_cohesion.task_sequence)
        disturbance.before_execution(world, [CUBE], steps)

        def on_step(event: StepEventModel) -> None:
            disturbance.on_step(world, event)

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
