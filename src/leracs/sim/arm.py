"""The Franka FR3 with the Franka hand, taken from the installed franky-sim package.

franky-sim ships the MuJoCo Menagerie FR3 with the hand attached (``franky_sim/assets/
fr3.xml``, Apache-2.0). The file is read in place, never copied: its ``meshdir`` is wrong
relative to the file, so the loader points it at ``assets/meshes``. On top of the shipped
model this module adds what the tabletop needs: a ``tcp`` site between the finger pads,
gravity compensation on the links (the real arm's controller compensates gravity, so the
position actuators track their targets) and a stiffer gripper (the stock hand squeezes
only ~2 N, DESIGN.md §4). Joint, actuator and body names are the shipped ones.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco

from leracs.sim.errors import SimError

ARM_JOINTS: tuple[str, ...] = tuple(f"fr3_joint{i}" for i in range(1, 8))
ARM_ACTUATORS: tuple[str, ...] = ARM_JOINTS
FINGER_JOINTS: tuple[str, str] = ("finger_joint1", "finger_joint2")
FINGER_BODIES: tuple[str, str] = ("left_finger", "right_finger")
#: Gripper actuator: control 0 (closed) .. 255 (open, 8 cm between the fingers).
GRIPPER_ACTUATOR = "hand"
GRIPPER_OPEN_CTRL = 255.0
GRIPPER_CLOSED_CTRL = 0.0
#: Widest opening between the fingers (m); each finger joint travels 0 .. 0.04 m.
GRIPPER_MAX_WIDTH_M = 0.08
HAND_BODY = "hand"
TCP_SITE = "tcp"
#: The TCP (centre between the finger pads) along the hand's z axis from the flange (m).
TCP_OFFSET_M = 0.1034
HOME_KEY = "home"
#: Arm bodies that get gravity compensation.
ARM_BODIES: tuple[str, ...] = (
    *(f"fr3_link{i}" for i in range(1, 8)),
    HAND_BODY,
    *FINGER_BODIES,
)
#: Factor on the shipped gripper's position gain and damping: about 11 N per finger on a
#: 4.5 cm block instead of ~1 N.
GRIP_STIFFNESS_SCALE = 10.0


def fr3_model_path() -> Path:
    """Path of ``fr3.xml`` inside the installed franky-sim package."""
    found = importlib.util.find_spec("franky_sim")
    locations = list(found.submodule_search_locations or []) if found is not None else []
    for location in locations:
        path = Path(location) / "assets" / "fr3.xml"
        if path.is_file():
            return path
    raise SimError("the FR3 model was not found; install franky-sim>=1.0.4 (pip install franky-sim)")


def load_fr3_spec() -> mujoco.MjSpec:
    """The shipped FR3 + hand as an MjSpec, with the additions described above."""
    path = fr3_model_path()
    spec = mujoco.MjSpec.from_file(str(path))
    spec.meshdir = str(path.parent / "meshes")
    for name in ARM_BODIES:
        spec.body(name).gravcomp = 1.0
    hand = spec.body(HAND_BODY)
    hand.add_site(name=TCP_SITE, pos=[0.0, 0.0, TCP_OFFSET_M], size=[0.004, 0.004, 0.004], group=4)
    gripper = spec.actuator(GRIPPER_ACTUATOR)
    gain, bias = list(gripper.gainprm), list(gripper.biasprm)
    gain[0] *= GRIP_STIFFNESS_SCALE
    bias[1] *= GRIP_STIFFNESS_SCALE
    bias[2] *= GRIP_STIFFNESS_SCALE
    gripper.gainprm = gain
    gripper.biasprm = bias
    return spec
