"""The thesis's fuse-rack use case in the chat as ``leracs chat --setting fuse_rack`` runs it.

For each layout seed a session is built exactly as the chat builds it (the deployment's
defaults: the simulated FR3, the default planner and interpreter, the chat's recovery
policy, which shows a new plan for approval), and the user's part is the plain one:
approve the environment, type the thesis's instruction "Can you prepare the fuse holders
and then place the dummy fuse in the middle holder", approve the plan, and approve each
new plan a recovery shows (an empty line). The goal is judged on the simulated world with
the scenario's predicate (both holders open, the dummy fuse standing in the middle holder,
marker 0). Prints ``goal_<seed>: yes|no`` with the last failure, then
``goal_reached: k/n`` and ``recoveries_mean: V``.

    .venv/bin/python bench/fuse_rack.py [--seeds 0-9]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from leracs.cli.common import parse_seeds
from leracs.cli.service_options import ServiceOptions, make_service
from leracs.experiments.scenarios import scenario
from leracs.experiments.validation.judge import GoalCheck, TableView
from leracs.session.machine import State
from leracs.session.sim_rig import SimRig

INSTRUCTION = "Can you prepare the fuse holders and then place the dummy fuse in the middle holder"
#: Re-plans a person approves in one run at most (the chat's own bound is the policy's).
MAX_APPROVALS = 4


def run(seed: int, root: Path) -> tuple[bool, str, int]:
    """(goal reached, the last failure, recoveries) of one chat on layout *seed*."""
    service = make_service(root, ServiceOptions(setting="fuse_rack", seed=str(seed)), threaded=False)
    try:
        rig = service.rig
        assert isinstance(rig, SimRig)
        goal = GoalCheck(scenario("fuse_rack", 1).textual_goal, TableView(rig.world))
        session = service.create_session()
        session.snapshot()
        session.approve()
        session.instruction(INSTRUCTION)
        failure, recoveries = "", 0
        for _ in range(MAX_APPROVALS):
            if session.machine.state is not State.PLAN_REVIEW:
                break
            session.approve()
            outcome = session.execute()
            failure, recoveries = outcome.failure, recoveries + outcome.recoveries
        ok, why = goal(rig.world)
        return ok, failure or why, recoveries
    finally:
        service.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9")
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            ok, why, recoveries = run(seed, Path(tmp) / str(seed))
            results.append((ok, recoveries))
            print(f"goal_{seed}: {'yes' if ok else 'no'} ({why[:200]})", flush=True)
    print(f"goal_reached: {sum(ok for ok, _ in results)}/{len(results)}")
    print(f"recoveries_mean: {sum(r for _, r in results) / max(len(results), 1):.2f}")


if __name__ == "__main__":
    main()
