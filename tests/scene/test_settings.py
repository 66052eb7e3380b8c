"""The thesis's settings as seeded layouts."""

from __future__ import annotations

from collections import Counter

import pytest

from leracs.errors import UsageError
from leracs.scene import SETTINGS, make_layout, setting_names
from leracs.scene.layout import ObjectKind
from leracs.scene.settings import arrangement_names

SEEDS = range(50)
SIMPLE = {"red_cube": 3, "blue_cube": 4, "red_case": 2, "blue_case": 1}
COMPLEX = {**SIMPLE, "yellow_rectangle": 5, "green_rectangle": 0}


def markers(setting: str, seed: int = 0) -> dict[str, int | None]:
    return {spec.name: spec.marker_id for spec in make_layout(setting, seed).objects}


def test_the_registry_names_the_three_settings() -> None:
    assert setting_names() == ["simple", "complex", "fuse_rack"]
    assert set(SETTINGS) == set(setting_names())
    assert all(SETTINGS[name].description for name in SETTINGS)


@pytest.mark.parametrize("setting", ["simple", "complex", "fuse_rack"])
def test_fifty_seeds_give_valid_layouts(setting: str) -> None:
    for seed in SEEDS:
        layout = make_layout(setting, seed)
        assert (layout.setting, layout.seed) == (setting, seed)
        assert layout.problems() == [], (setting, seed)


@pytest.mark.parametrize("setting", ["simple", "complex"])
def test_seeds_vary_the_configuration(setting: str) -> None:
    names = Counter(make_layout(setting, seed).configuration for seed in SEEDS)
    assert len(names) >= 4
    assert set(names) <= set(arrangement_names())
    positions = {make_layout(setting, seed).by_name("red_cube").position_m for seed in SEEDS}
    assert len(positions) >= 40


def test_marker_ids_are_the_thesis_ones() -> None:
    for seed in (0, 1, 17):
        assert markers("simple", seed) == SIMPLE
        assert markers("complex", seed) == COMPLEX


def test_kinds_follow_the_names() -> None:
    layout = make_layout("complex", 3)
    kinds = {spec.name: spec.kind for spec in layout.objects}
    assert kinds["red_case"] is ObjectKind.CASE
    assert kinds["yellow_rectangle"] is ObjectKind.RECTANGLE
    assert kinds["blue_cube"] is ObjectKind.CUBE
    assert all(spec.colour == spec.name.split("_")[0] for spec in layout.objects)


def test_fuse_rack_is_appendix_9() -> None:
    layout = make_layout("fuse_rack", 0)
    by_kind = {(spec.kind, spec.marker_id) for spec in layout.objects}
    assert by_kind == {
        (ObjectKind.FUSE_HOLDER, 0),
        (ObjectKind.FUSE_HOLDER, 4),
        (ObjectKind.DUMMY_FUSE, 2),
        (ObjectKind.FUSE_RAIL, None),
        (ObjectKind.BUS_BARS, None),
    }
    assert {spec.name for spec in layout.objects if spec.is_asset} == {"fuse_rail", "bus_bars"}
    assert layout.by_name("bus_bars").position_m[2] > 0  # on the rail
    assert make_layout("fuse_rack", 4) != layout


def test_same_seed_same_layout() -> None:
    for setting in setting_names():
        assert make_layout(setting, 11) == make_layout(setting, 11)
    assert make_layout("simple") == make_layout("simple", 0)


def test_bad_setting_names_the_valid_ones() -> None:
    with pytest.raises(UsageError) as exc:
        make_layout("kitchen", 0)
    message = str(exc.value)
    assert "kitchen" in message
    assert all(name in message for name in setting_names())


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_bad_seed_says_what_is_allowed(seed: object) -> None:
    with pytest.raises(UsageError, match="non-negative integer"):
        make_layout("simple", seed)  # type: ignore[arg-type,unused-ignore]
