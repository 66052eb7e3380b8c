"""Robot backends by name: ``--robot mujoco`` (the default) or ``--robot franky``.

Each backend takes its own config: :class:`MujocoRobotConfig` (the simulated world) or
:class:`FrankyRobotConfig` (the real arm's address and camera mount).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from leracs.errors import UsageError
from leracs.registry import BackendConfig, Registry
from leracs.robot.base import Robot


class MujocoRobotConfig(BackendConfig):
    """The simulated arm: the :class:`~leracs.sim.world.World` it moves in."""

    world: Any = None


class FrankyRobotConfig(BackendConfig):
    """A real Franka arm: FCI address, real-time scheduling, command timeout (s), camera mount file."""

    address: str | None = None
    realtime: bool = False
    timeout_s: float = 20.0
    camera_mount: Path | None = None


def _mujoco(config: MujocoRobotConfig) -> Robot:
    from leracs.robot.mujoco_robot import MujocoRobot

    if config.world is None:
        raise UsageError("--robot mujoco needs a simulated world (give --setting and --seed)")
    return MujocoRobot(config.world)


def _franky(config: FrankyRobotConfig) -> Robot:
    from leracs.robot.franky_robot import FrankyConfig, FrankyRobot
    from leracs.robot.mount import CameraMount

    if not config.address:
        raise UsageError("--robot franky needs --robot-address HOST (the arm's FCI address)")
    mount = CameraMount.load(config.camera_mount) if config.camera_mount is not None else None
    return FrankyRobot(FrankyConfig(config.address, realtime=config.realtime, timeout_s=config.timeout_s), mount=mount)


#: The registered arms (without cameras; :mod:`leracs.session.rig` adds those).
ROBOTS: Registry[Robot] = Registry("robot")
ROBOTS.register("mujoco", _mujoco, config=MujocoRobotConfig)
ROBOTS.register("franky", _franky, config=FrankyRobotConfig)
