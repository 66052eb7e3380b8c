"""franky-sim on a free loopback address, in-process, for FrankyRobot tests."""

from __future__ import annotations

import random
import socket
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any


def free_loopback_addresses(count: int = 200) -> Iterator[str]:
    rng = random.Random()
    for _ in range(count):
        address = f"127.{rng.randint(1, 250)}.{rng.randint(0, 250)}.{rng.randint(1, 250)}"
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
            try:
                probe.bind((address, 1337))
            except OSError:
                continue
        yield address


@dataclass
class SimServer:
    address: str
    server: Any
    sim: Any

    def stop(self) -> None:
        if self.server is not None:
            self.server.cleanup()
            self.sim.__exit__(None, None, None)
            self.server = None


def start_server(boxes: dict[str, tuple[float, float, float]] | None = None) -> SimServer:
    """Start franky-sim with optional 4.5 cm boxes (name -> centre of the box, m)."""
    from franky_sim.mujoco_simulator import MujocoSimulator
    from franky_sim.simulation_server import SimulationServer

    sim = MujocoSimulator()
    sim.__enter__()
    sim.add_robot()
    for name, (x, y, z) in (boxes or {}).items():
        body = ET.SubElement(sim.worldbody, "body", name=name, pos=f"{x} {y} {z}")
        ET.SubElement(body, "freejoint", name=f"{name}_free")
        ET.SubElement(
            body,
            "geom",
            type="box",
            size="0.0225 0.0225 0.0225",
            mass="0.05",
            friction="1.5 0.01 0.001",
            rgba="0.8 0.1 0.1 1",
        )
    server = SimulationServer(sim, hostname_candidates=free_loopback_addresses())
    server.init()
    server.run_async(realtime=True)
    return SimServer(server.robot_servers[0].hostname, server, sim)
