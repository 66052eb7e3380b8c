"""Vocabulary shared by every layer: entity names, states, Environment, Layout, settings."""

from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment, EnvironmentFormatError
from leracs.scene.layout import Layout, ObjectKind, ObjectSpec
from leracs.scene.settings import SETTINGS, make_layout, setting_names

__all__ = [
    "SETTINGS",
    "Entity",
    "Environment",
    "EnvironmentFormatError",
    "Layout",
    "ObjectKind",
    "ObjectSpec",
    "State",
    "StateKind",
    "make_layout",
    "setting_names",
]
