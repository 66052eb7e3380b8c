"""Execution looks with the session's own object catalogue, not perception's default."""

from __future__ import annotations

from leracs.perception.catalogue import packaged_catalogue
from leracs.perception.describe import SceneDescriber
from leracs.robot.markers import MarkerMap
from leracs.session.execution import _approach_source, _expecting
from leracs.session.perception_markers import PerceptionMarkers


class _Truth:
    def markers(self) -> MarkerMap:
        return {}


def test_a_perception_marker_source_describes_with_the_sessions_catalogue() -> None:
    tabletop = SceneDescriber(catalogue=packaged_catalogue("tabletop"))
    source = _expecting(PerceptionMarkers(lambda: None), tabletop)
    assert isinstance(source, PerceptionMarkers) and source.describer is tabletop
    assert "fuse_holder" not in {str(k.kind) for k in source.describer.catalogue.kinds}
    other = _Truth()
    assert _expecting(other, tabletop) is other  # ground truth has nothing to describe
    default = _expecting(PerceptionMarkers(lambda: None), None)
    assert isinstance(default, PerceptionMarkers) and "fuse_holder" in {
        str(k.kind) for k in default.describer.catalogue.kinds
    }


def test_the_look_from_above_uses_the_same_catalogue() -> None:
    class Rig:
        cameras = ("wrist", "top")
        markers = "perception"

        def camera_view(self, name: str):  # type: ignore[no-untyped-def]
            raise AssertionError("not called until the look")

    tabletop = SceneDescriber(catalogue=packaged_catalogue("tabletop"))
    source = _approach_source(Rig(), tabletop)
    assert isinstance(source, PerceptionMarkers) and source.describer is tabletop
