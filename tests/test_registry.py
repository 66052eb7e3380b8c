"""The generic backend registry: names, validated configs, lazy factories, one error type."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from leracs.errors import UsageError
from leracs.registry import BackendConfig, ConfigError, NoConfig, Registry, RegistryError, UnknownNameError


class Loud(BackendConfig):
    volume_db: float = 60.0
    voice: str = "calm"


@dataclass(frozen=True)
class Quiet:
    volume_db: float = 10.0


@dataclass
class Made:
    name: str
    config: object


def made_by_path(config: Loud) -> Made:
    return Made("by path", config)


def registry() -> Registry[Made]:
    r: Registry[Made] = Registry("speaker")
    r.register("loud", lambda config: Made("loud", config), config=Loud)
    r.register("quiet", lambda config: Made("quiet", config), config=Quiet)
    r.register("plain", lambda config: Made("plain", config))
    return r


def test_names_in_registration_order() -> None:
    r = registry()
    assert r.names() == ["loud", "quiet", "plain"] and list(r) == r.names()
    assert "quiet" in r and "shout" not in r


def test_config_is_validated_and_create_finds_the_backend_by_type() -> None:
    r = registry()
    config = r.config("loud", volume_db="72.5")
    assert config == Loud(volume_db=72.5)
    made = r.create(config)
    assert made.name == "loud" and made.config is config
    quiet = r.create(r.config("quiet", volume_db=3))
    assert quiet.name == "quiet" and quiet.config == Quiet(3.0)
    assert r.create("plain").config == NoConfig()


def test_unknown_name_lists_the_names() -> None:
    r = registry()
    for call in (lambda: r.config("shout"), lambda: r.create("shout"), lambda: r.check("shout")):
        with pytest.raises(UnknownNameError, match=r"unknown speaker 'shout'; choose one of: loud, quiet, plain"):
            call()
    assert issubclass(UnknownNameError, UsageError)


def test_bad_options_name_the_allowed_ones() -> None:
    r = registry()
    with pytest.raises(ConfigError, match=r"speaker 'loud': unknown option 'colour'; allowed: volume_db, voice"):
        r.config("loud", colour="red")
    with pytest.raises(ConfigError, match=r"speaker 'quiet': volume_db: .*number"):
        r.config("quiet", volume_db="very")
    with pytest.raises(ConfigError, match="allowed: none"):
        r.config("plain", anything=1)


def test_misuse_is_refused() -> None:
    r = registry()
    with pytest.raises(RegistryError, match="registered twice"):
        r.register("loud", lambda config: Made("again", config), config=Loud)
    with pytest.raises(RegistryError, match="takes a Loud, got a Quiet"):
        r.create("loud", Quiet())
    shared: Registry[Made] = Registry("voice")
    shared.register("a", lambda config: Made("a", config), config=Loud)
    shared.register("b", lambda config: Made("b", config), config=Loud)
    with pytest.raises(RegistryError, match=r"2 \(a, b\) voice backends take a Loud; name one"):
        shared.create(Loud())
    assert shared.create("b", Loud()).name == "b"
    with pytest.raises(RegistryError, match="neither a pydantic model nor a dataclass"):
        shared.register("c", lambda config: Made("c", config), config=int)


def test_factories_by_path_are_imported_when_first_made() -> None:
    r: Registry[object] = Registry("thing")
    r.register("by_path", "tests.test_registry:made_by_path", config=Loud)
    assert r.create(Loud(voice="deep")) == Made("by path", Loud(voice="deep"))
    r.register("broken", "no_such_module_for_leracs:make")
    r.register("bad", "fractions.Fraction")
    with pytest.raises(RegistryError, match="'module:function'"):
        r.create("bad")
    with pytest.raises(ModuleNotFoundError):
        r.create("broken")


def test_every_backend_kind_uses_the_one_registry() -> None:
    from leracs.experiments.executors import EXECUTORS
    from leracs.perception.segmenter import SEGMENTERS
    from leracs.planning.chat.registry import CHAT_MODELS
    from leracs.planning.registry import PLANNERS
    from leracs.robot.backends import ROBOTS
    from leracs.session.interpret import INTERPRETERS
    from leracs.session.rig import RIGS

    kinds = {
        "robot": (ROBOTS, ["mujoco", "franky"]),
        "rig": (RIGS, ["mujoco", "franky"]),
        "planner": (PLANNERS, ["symbolic", "openai", "llamacpp"]),
        "chat model": (CHAT_MODELS, ["openai", "llamacpp", "scripted"]),
        "segmenter": (SEGMENTERS, ["marker", "transformers"]),
        "interpreter": (INTERPRETERS, ["perception", "ground_truth", "openai", "llamacpp"]),
        "executor": (EXECUTORS, ["local", "ray"]),
    }
    for kind, (registered, names) in kinds.items():
        assert isinstance(registered, Registry), kind
        assert registered.names()[: len(names)] == names, kind


def test_a_backend_without_options_may_be_a_class_that_takes_none() -> None:
    class Plain:
        def __init__(self) -> None:
            self.made = True

    r: Registry[Plain] = Registry("plain thing")
    r.register("plain", Plain)
    assert r.create("plain").made
