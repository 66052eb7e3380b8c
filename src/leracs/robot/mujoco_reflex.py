"""The simulated stand-in for the arm's collision reflex.

A real FR3 stops on its own when its estimated external forces pass the collision
thresholds, and reports only that a reflex tripped: not what was hit. In simulation a
moving link pressed into the table more than ``depth_m`` deep trips :class:`TableReflex`
(contacts with the objects, which pushes and grasps make on purpose, are left to the
robot's path check, as the real thresholds leave them). The reflex answers yes or no;
which body touched stays here, the sensor's business, and never reaches a message.

Found by name in any model that contains franky-sim's FR3 (bodies ``fr3_link0`` ...):
the moving arm is the subtree of ``fr3_link1``; the table is every geom whose own name or
body name contains ``table`` or ``floor``. Lengths in metres.
"""

from __future__ import annotations

import mujoco
import numpy as np

from leracs.robot.base import RobotError

ROBOT_ROOT_BODY = "fr3_link0"
TABLE_WORDS = ("table", "floor")
# The base link stands on the table; contacts below this link are not collisions.
FIRST_MOVING_LINK = "fr3_link1"


def _body_id(model: mujoco.MjModel, name: str) -> int:
    body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body_id < 0:
        raise RobotError(f"the world has no body {name!r}; MujocoRobot needs franky-sim's FR3 with its hand")
    return int(body_id)


def _subtree(model: mujoco.MjModel, root: int) -> np.ndarray:
    """Boolean mask (nbody,) of *root* and its descendants."""
    mask = np.zeros(model.nbody, dtype=bool)
    mask[root] = True
    for body in range(root + 1, model.nbody):  # parents always precede children
        if mask[model.body_parentid[body]]:
            mask[body] = True
    return mask


class TableReflex:
    """Trips when a moving link of the arm presses into the table (the last physics step's contacts)."""

    def __init__(self, model: mujoco.MjModel, depth_m: float = 5e-4) -> None:
        self.depth_m = depth_m
        robot_body = _subtree(model, _body_id(model, ROBOT_ROOT_BODY))
        moving_body = _subtree(model, _body_id(model, FIRST_MOVING_LINK))
        geom_body = model.geom_bodyid
        self._moving_geom = moving_body[geom_body]
        names = [
            (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "")
            + " "
            + (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(geom_body[g])) or "")
            for g in range(model.ngeom)
        ]
        self._table_geom = np.array([any(w in n.lower() for w in TABLE_WORDS) for n in names], dtype=bool)
        if model.ngeom:
            self._table_geom &= ~robot_body[geom_body]

    def tripped(self, data: mujoco.MjData) -> bool:
        """True when a moving link touches the table more than depth_m deep."""
        n = data.ncon
        # Checked every control tick: most ticks have no contact that deep, so that is asked first.
        if n == 0 or float(data.contact.dist[:n].min()) >= -self.depth_m:
            return False
        geoms = data.contact.geom[:n]
        deep = data.contact.dist[:n] < -self.depth_m
        a, b = geoms[deep, 0], geoms[deep, 1]
        hits = (self._moving_geom[a] & self._table_geom[b]) | (self._moving_geom[b] & self._table_geom[a])
        return bool(np.any(hits))
