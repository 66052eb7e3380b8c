"""The simulated tabletop: a MuJoCo world built from a Layout (arm, table, objects with
ArUco markers, cameras), rendered RGB / depth / segmentation, and the ground-truth
Environment computed from the simulation state.

Offscreen rendering needs a headless GL back end; unless the caller chose one, EGL is
used (it must be chosen before mujoco is first imported).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from leracs.sim.cameras import CAMERAS
from leracs.sim.errors import SimError
from leracs.sim.snapshot import write_snapshot
from leracs.sim.world import World

__all__ = ["CAMERAS", "SimError", "World", "write_snapshot"]
