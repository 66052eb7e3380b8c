"""One registry for every backend chosen by name: robots and rigs, planners, chat models,
segmenters, interpreters and experiment executors.

A :class:`Registry` maps a name to a factory, written ``"module:function"`` so that the
module (and its optional dependencies: ``openai``, ``llama_cpp``, ``franky``, torch) is
imported only when that backend is made, and to the typed config the factory takes::

    RIGS = Registry("robot")
    RIGS.register("mujoco", "leracs.session.sim_rig:SimRig.create", config=SimRigConfig)

    config = RIGS.config("mujoco", setting="simple", seed=3)   # validated, or UsageError
    rig = RIGS.create(config)                                  # the backend of that type
    planner = PLANNERS.create("symbolic")                      # by name, default config

Configs are pydantic models or (for older ones) dataclasses; :meth:`Registry.config`
validates the options through pydantic and names the allowed ones when one is unknown.
:meth:`Registry.create` finds the backend by the config's type; backends that share a
config type (the chat models, the LLM planners) are made with ``create(name, config)``.
An unknown name raises :class:`UnknownNameError`, whose message lists the names. A
backend without options may register a factory that takes no argument (a class).

The primitive registry (:mod:`leracs.robot.registry`) is a different thing: primitives
carry metadata for prompts and the checker, not a factory and a config.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import logging
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from pydantic import BaseModel, ConfigDict, TypeAdapter, ValidationError

from leracs.errors import UsageError
from leracs.logs import timed

log = logging.getLogger(__name__)

T = TypeVar("T")


class BackendConfig(BaseModel):
    """Base of the typed backend configs: frozen, unknown fields refused."""

    model_config = ConfigDict(frozen=True, extra="forbid", arbitrary_types_allowed=True)


class NoConfig(BackendConfig):
    """The config of a backend that takes no options."""


class UnknownNameError(UsageError):
    """A backend name that is not registered; the message lists the registered ones."""

    def __init__(self, kind: str, name: object, names: list[str]) -> None:
        self.kind, self.name, self.names = kind, name, names
        super().__init__(f"unknown {kind} {name!r}; choose one of: {', '.join(names)}")


class RegistryError(UsageError):
    """A registry used wrongly: a name registered twice, a config of the wrong type."""


class ConfigError(UsageError):
    """Options that do not fit a backend's config."""


@dataclass
class _Entry:
    name: str
    factory: Callable[..., Any] | str
    config: type


def _load(path: str) -> Callable[..., Any]:
    """``"package.module:attr.attr"`` -> the object (imported now)."""
    module_name, _, attribute = path.partition(":")
    if not attribute:
        raise RegistryError(f"factory {path!r} is not written as 'module:function'")
    target: Any = importlib.import_module(module_name)
    for part in attribute.split("."):
        target = getattr(target, part)
    return target


def _takes_an_argument(factory: Callable[..., Any]) -> bool:
    """False for a factory of a backend without options that takes no argument (a class
    whose ``__init__`` takes none), which is then called without its config."""
    try:
        parameters = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):  # a builtin without a signature
        return True
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return any(p.kind in positional or p.kind is inspect.Parameter.VAR_POSITIONAL for p in parameters)


def field_names(config_type: type) -> list[str]:
    """The option names a config type takes."""
    if isinstance(config_type, type) and issubclass(config_type, BaseModel):
        return list(config_type.model_fields)
    if dataclasses.is_dataclass(config_type):
        return [f.name for f in dataclasses.fields(config_type)]
    raise RegistryError(f"{config_type!r} is neither a pydantic model nor a dataclass")


def _validate(config_type: type[T], options: Mapping[str, Any], where: str) -> T:
    allowed = field_names(config_type)
    unknown = [key for key in options if key not in allowed]
    if unknown:
        raise ConfigError(f"{where}: unknown option {unknown[0]!r}; allowed: {', '.join(allowed) or 'none'}")
    try:
        if issubclass(config_type, BaseModel):
            return config_type.model_validate(dict(options))
        return TypeAdapter(config_type).validate_python(dict(options))
    except ValidationError as exc:
        first = exc.errors()[0]
        field = ".".join(str(part) for part in first["loc"]) or "options"
        raise ConfigError(f"{where}: {field}: {first['msg']} (got {first.get('input')!r})") from None


class Registry(Generic[T]):
    """Backends of one kind (``robot``, ``planner``, ...) by name, in registration order."""

    def __init__(self, kind: str, *, config: type = NoConfig) -> None:
        """*config*: the config type of a backend registered without one."""
        self.kind = kind
        self.default_config = config
        self._entries: dict[str, _Entry] = {}

    def register(self, name: str, factory: Callable[..., T] | str, *, config: type | None = None) -> None:
        """Add *factory* (a callable or its ``"module:function"`` path) taking a *config*
        (default: the registry's)."""
        if name in self._entries:
            raise RegistryError(f"{self.kind} {name!r} is registered twice")
        config_type = self.default_config if config is None else config
        field_names(config_type)  # a pydantic model or a dataclass
        self._entries[name] = _Entry(name, factory, config_type)

    def names(self) -> list[str]:
        return list(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(list(self._entries))

    def check(self, name: str) -> str:
        """*name* if it is registered, else :class:`UnknownNameError`."""
        if name not in self._entries:
            raise UnknownNameError(self.kind, name, self.names())
        return name

    def config_type(self, name: str) -> type:
        return self._entries[self.check(name)].config

    def config(self, name: str, **options: Any) -> Any:
        """The validated config of backend *name* from *options* (ConfigError names the allowed)."""
        entry = self._entries[self.check(name)]
        return _validate(entry.config, options, f"{self.kind} {name!r}")

    def config_from(self, name: str, options: Mapping[str, Any]) -> Any:
        """The validated config of backend *name* from those of *options* that its config
        takes (options shared by several backends, each taking what it needs)."""
        taken = field_names(self.config_type(name))
        return self.config(name, **{key: value for key, value in options.items() if key in taken})

    def name_of(self, config: object) -> str:
        """The one registered name whose config type is ``type(config)``."""
        matches = [e.name for e in self._entries.values() if type(config) is e.config]
        if len(matches) != 1:
            which = "no" if not matches else f"{len(matches)} ({', '.join(matches)})"
            raise RegistryError(f"{which} {self.kind} backends take a {type(config).__name__}; name one")
        return matches[0]

    def create(self, what: object, config: object | None = None) -> T:
        """Make a backend: ``create(config)`` (the backend that takes that config type),
        ``create(name)`` (with its default config) or ``create(name, config)``."""
        if isinstance(what, str):
            name = what
        else:
            name, config = self.name_of(what), what
        entry = self._entries[self.check(name)]
        if config is None:
            config = self.config(name)
        elif not isinstance(config, entry.config):
            raise RegistryError(
                f"{self.kind} {name!r} takes a {entry.config.__name__}, got a {type(config).__name__}"
            )
        if isinstance(entry.factory, str):
            entry.factory = _load(entry.factory)
        with timed(log, f"{self.kind} {name!r}: made"):
            made: T = entry.factory(config) if _takes_an_argument(entry.factory) else entry.factory()
        return made
