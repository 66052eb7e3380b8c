"""Robot backends by name: ``--robot mujoco`` (the default) or ``--robot franky``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from leracs.errors import UsageError
from leracs.robot.base import Robot

if TYPE_CHECKING:
    from leracs.sim.world import World


@dataclass
class RobotOptions:
    """What a backend may need: the simulated world, or the real arm's address."""

    world: World | None = None
    address: str | None = None
    realtime: bool = False
    timeout_s: float = 20.0
    camera_mount: Path | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def _mujoco(options: RobotOptions) -> Robot:
    from leracs.robot.mujoco_robot import MujocoRobot

    if options.world is None:
        raise UsageError("--robot mujoco needs a simulated world (give --setting and --seed)")
    return MujocoRobot(options.world)


def _franky(options: RobotOptions) -> Robot:
    from leracs.robot.franky_robot import FrankyConfig, FrankyRobot
    from leracs.robot.mount import CameraMount

    if not options.address:
        raise UsageError("--robot franky needs --robot-address HOST (the arm's FCI address)")
    mount = CameraMount.load(options.camera_mount) if options.camera_mount is not None else None
    config = FrankyConfig(options.address, realtime=options.realtime, timeout_s=options.timeout_s)
    return FrankyRobot(config, mount=mount)


ROBOTS: dict[str, Callable[[RobotOptions], Robot]] = {"mujoco": _mujoco, "franky": _franky}


def robot_names() -> list[str]:
    return list(ROBOTS)


def make_robot(name: str, options: RobotOptions) -> Robot:
    if name not in ROBOTS:
        raise UsageError(f"unknown robot {name!r}; choose one of: {', '.join(ROBOTS)}")
    return ROBOTS[name](options)
