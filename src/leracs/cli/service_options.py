"""The options that make a session service (rig, planner, interpreter, objects), shared by
``chat``, ``serve`` and ``demo``.

:func:`service_options` adds them to a command's signature, so that Typer shows them, and
hands them to the command as one :class:`ServiceOptions`; :func:`make_service` turns that
into the service of the deployment file (``leracs.toml``) with the flags overriding it.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, get_type_hints

import typer

from leracs.cli.common import load_deployment, parse_seed, parse_setting
from leracs.errors import UsageError
from leracs.planning.registry import planner_names

if TYPE_CHECKING:
    from leracs.session.service import SessionService


@dataclass(frozen=True)
class ServiceOptions:
    """The flags given (None: the deployment file's value, else the default)."""

    setting: str | None = None
    seed: str | None = None
    camera: str | None = None
    robot: str | None = None
    robot_address: str | None = None
    camera_mount: Path | None = None
    realtime: bool | None = None
    planner: str | None = None
    interpreter: str | None = None
    objects: Path | None = None


#: The help of each field of ServiceOptions: its option is ``--field-name`` (default None).
_HELP: dict[str, str] = {
    "setting": "simple, complex (default) or fuse_rack",
    "seed": "layout seed (a non-negative integer; default 0)",
    "camera": "wrist (default), top or front; the index for franky",
    "robot": "registered robot (rig): mujoco (simulated, default) or franky (real arm)",
    "robot_address": "FCI address of the real arm (--robot franky)",
    "camera_mount": "camera_mount.json from leracs calibrate (--robot franky)",
    "realtime": "enforce real-time scheduling on a real-time kernel (--robot franky)",
    "planner": "registered planner (of new sessions): " + ", ".join(planner_names()) + " (default: symbolic)",
    "interpreter": "perception (offline, default) or ground_truth",
    "objects": "object catalogue (JSON/YAML, or thesis, tabletop, fuse_rack) for the perception interpreter",
}
assert list(_HELP) == [f.name for f in dataclasses.fields(ServiceOptions)]


def service_options(*names: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate a command that takes ``options: ServiceOptions``: its command line gets the
    options *names* (default: all of them), and the command gets them in ``options``."""
    chosen = names or tuple(_HELP)
    unknown = [name for name in chosen if name not in _HELP]
    if unknown:
        raise ValueError(f"no service option {unknown[0]!r}; options: {', '.join(_HELP)}")
    types = get_type_hints(ServiceOptions)

    def decorate(command: Callable[..., Any]) -> Callable[..., Any]:
        signature = inspect.signature(command, eval_str=True)
        own = [p for p in signature.parameters.values() if p.name != "options"]
        added = [
            inspect.Parameter(
                name,
                inspect.Parameter.KEYWORD_ONLY,
                default=typer.Option(None, help=_HELP[name]),
                annotation=types[name],
            )
            for name in chosen
        ]

        @functools.wraps(command)
        def wrapper(**kwargs: Any) -> Any:
            given = {name: kwargs.pop(name) for name in chosen}
            return command(options=ServiceOptions(**given), **kwargs)

        parameters = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in own] + added
        wrapper.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {p.name: p.annotation for p in parameters}
        return wrapper

    return decorate


def make_service(out: Path, options: ServiceOptions, *, threaded: bool) -> SessionService:
    """The service of the deployment file (``leracs.toml``) with *options* overriding it."""
    from leracs.session.service import ServiceConfig, SessionService

    objects = options.objects
    if objects is not None and objects.suffix and not objects.is_file():
        raise UsageError(f"object catalogue not found: {objects} (a JSON/YAML file, or thesis, tabletop, fuse_rack)")
    deployment = load_deployment()
    name = deployment.robot if options.robot is None else options.robot
    rig = deployment.rig_config(
        name,
        setting=None if options.setting is None else parse_setting(options.setting),
        seed=None if options.seed is None else parse_seed(options.seed),
        camera=options.camera,
        address=options.robot_address or None,
        camera_mount=str(options.camera_mount) if options.camera_mount else None,
        realtime=options.realtime,
    )
    config = ServiceConfig(
        root=out,
        rig=rig,
        planner=deployment.planner if options.planner is None else options.planner,
        interpreter=deployment.interpreter if options.interpreter is None else options.interpreter,
        threaded=threaded,
        planner_options=deployment.planner_options(),
        objects=str(objects) if objects is not None else None,
    ).validate()
    return SessionService(config)
