"""The deployment file ``leracs.toml``: which robot, camera, planner and model a machine uses.

Read once by the command line (``--config FILE``, else ``$LERACS_CONFIG``, else
``./leracs.toml`` when present) into the typed configs the backends take; a flag given on
the command line overrides the file. Example::

    robot = "franky"            # a registered rig: mujoco, franky
    planner = "openai"          # a registered planner: symbolic, openai, llamacpp
    interpreter = "perception"

    [rig]                       # options of the robot's config (SimRigConfig / FrankyRigConfig)
    address = "172.16.0.2"
    camera = "0"
    camera_mount = "camera_mount.json"

    [model]                     # ChatOptions of the LLM planners and interpreters
    model = "qwen2.5-7b-instruct"
    base_url = "http://127.0.0.1:8080/v1"
    timeout_s = 60

Unknown keys, names that are not registered and values of the wrong type are one-line
usage errors that name what is allowed.
"""

from __future__ import annotations

import logging
import os
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from leracs.errors import UsageError
from leracs.planning.chat.registry import CHAT_MODELS, ChatOptions
from leracs.planning.registry import PLANNERS, PlannerOptions
from leracs.session.interpret import INTERPRETERS
from leracs.session.rig import RIGS, AnyRigConfig

log = logging.getLogger(__name__)

ENV_VAR = "LERACS_CONFIG"
DEFAULT_FILE = Path("leracs.toml")


class Deployment(BaseModel):
    """The file's contents, names checked; :meth:`rig_config` and :meth:`planner_options`
    turn them (with command-line overrides) into the backends' own configs."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    robot: str = "mujoco"
    planner: str = "symbolic"
    interpreter: str = "perception"
    rig: dict[str, Any] = {}
    model: dict[str, Any] = {}
    source: Path | None = None

    def checked(self) -> Deployment:
        RIGS.check(self.robot)
        PLANNERS.check(self.planner)
        INTERPRETERS.check(self.interpreter)
        self.rig_config()
        self.chat_options()
        return self

    def _where(self) -> str:
        return str(self.source) if self.source is not None else "the deployment"

    def rig_config(self, robot: str | None = None, **overrides: Any) -> AnyRigConfig:
        """The config of rig *robot* (default: the file's) from ``[rig]`` and *overrides*.

        The ``[rig]`` table applies only to the robot the file names."""
        name = robot or self.robot
        options = dict(self.rig) if name == self.robot else {}
        options |= {key: value for key, value in overrides.items() if value is not None}
        try:
            config: AnyRigConfig = RIGS.config(name, **options)
        except UsageError as exc:
            raise UsageError(f"{self._where()} [rig]: {exc}") from None
        return config

    def chat_options(self, **overrides: Any) -> ChatOptions:
        """``[model]`` with *overrides* (None values ignored), validated as ChatOptions."""
        options = dict(self.model) | {key: value for key, value in overrides.items() if value is not None}
        try:
            chat: ChatOptions = CHAT_MODELS.config("openai", **options)
        except UsageError as exc:
            raise UsageError(f"{self._where()} [model]: {exc}") from None
        return chat

    def planner_options(self, max_repairs: int | None = None, **overrides: Any) -> PlannerOptions:
        base = PlannerOptions(chat=self.chat_options(**overrides))
        return base if max_repairs is None else replace(base, max_repairs=max_repairs)


def config_path(path: Path | None = None) -> Path | None:
    """The file to read: *path*, else ``$LERACS_CONFIG``, else ``./leracs.toml`` if it exists."""
    if path is not None:
        return path
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env)
    return DEFAULT_FILE if DEFAULT_FILE.is_file() else None


def load_deployment(path: Path | None = None) -> Deployment:
    """The deployment of :func:`config_path`, or the defaults when there is no file."""
    chosen = config_path(path)
    if chosen is None:
        return Deployment()
    try:
        data = tomllib.loads(chosen.read_text(encoding="utf-8"))
    except OSError as exc:
        raise UsageError(f"cannot read the deployment file {chosen}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"{chosen} is not valid TOML: {exc}") from None
    try:
        deployment = Deployment.model_validate(data | {"source": chosen})
    except ValidationError as exc:
        first = exc.errors()[0]
        field = ".".join(str(part) for part in first["loc"])
        allowed = ", ".join(name for name in Deployment.model_fields if name != "source")
        raise UsageError(f"{chosen}: {field}: {first['msg']}; the file takes: {allowed}") from None
    log.info("deployment from %s: robot %s, planner %s", chosen, deployment.robot, deployment.planner)
    return deployment.checked()
