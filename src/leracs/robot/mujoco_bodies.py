"""Which bodies and geoms of a MuJoCo world are the arm, its fingers and the table.

Found by name in any model that contains franky-sim's FR3 (bodies ``fr3_link0`` ...,
``left_finger``, ``right_finger``): the robot is the subtree of ``fr3_link0``; the table
is every geom whose own name or body name contains ``table`` or ``floor``. Contact queries
read the contacts of the last physics step. Lengths in metres.
"""

from __future__ import annotations

import mujoco
import numpy as np

from leracs.robot.base import RobotError

ROBOT_ROOT_BODY = "fr3_link0"
FINGER_BODIES = ("left_finger", "right_finger")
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


class RobotBodies:
    """Masks over bodies/geoms of the arm, the fingers and the table, plus contact queries."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.robot_body = _subtree(model, _body_id(model, ROBOT_ROOT_BODY))
        self.moving_body = _subtree(model, _body_id(model, FIRST_MOVING_LINK))
        self.finger_ids = tuple(_body_id(model, n) for n in FINGER_BODIES)
        geom_body = model.geom_bodyid
        self.robot_geom = self.robot_body[geom_body]
        self.moving_geom = self.moving_body[geom_body]
        names = [
            (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "")
            + " "
            + (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, int(geom_body[g])) or "")
            for g in range(model.ngeom)
        ]
        self.table_geom = np.array([any(w in n.lower() for w in TABLE_WORDS) for n in names], dtype=bool)
        if model.ngeom:
            self.table_geom &= ~self.robot_geom

    def _contact_geoms(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = data.ncon
        if n == 0:
            empty = np.zeros(0, dtype=int)
            return empty, empty, np.zeros(0)
        geoms = data.contact.geom[:n]
        return geoms[:, 0], geoms[:, 1], data.contact.dist[:n]

    def table_contact(self, data: mujoco.MjData, depth_m: float = 5e-4) -> tuple[str, np.ndarray] | None:
        """(robot body, contact point (3,)) of a moving link touching the table > depth_m deep."""
        # Checked every control tick: most ticks have no contact that deep, so that is asked first.
        if data.ncon == 0 or float(data.contact.dist[: data.ncon].min()) >= -depth_m:
            return None
        g1, g2, dist = self._contact_geoms(data)
        deep = np.flatnonzero(dist < -depth_m)
        a, b = g1[deep], g2[deep]
        hits = (self.moving_geom[a] & self.table_geom[b]) | (self.moving_geom[b] & self.table_geom[a])
        if not np.any(hits):
            return None
        k = int(np.flatnonzero(hits)[0])
        i = int(deep[k])
        robot_geom = int(a[k]) if self.moving_geom[a[k]] else int(b[k])
        body = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[robot_geom]))
        return body or "robot", np.array(data.contact.pos[i])

    def bodies_touching(self, data: mujoco.MjData, body_id: int) -> set[int]:
        """Non-robot, non-table bodies in contact with the subtree root *body_id*."""
        g1, g2, _ = self._contact_geoms(data)
        b1, b2 = self.model.geom_bodyid[g1], self.model.geom_bodyid[g2]
        touching: set[int] = set()
        for mine, other, other_geom in ((b1, b2, g2), (b2, b1, g1)):
            sel = (mine == body_id) & ~self.robot_geom[other_geom] & ~self.table_geom[other_geom]
            touching.update(int(b) for b in other[sel])
        return touching

    def held_body(self, data: mujoco.MjData) -> int | None:
        """The body both fingers touch (the held object), or None."""
        left, right = (self.bodies_touching(data, f) for f in self.finger_ids)
        both = left & right
        return min(both) if both else None
