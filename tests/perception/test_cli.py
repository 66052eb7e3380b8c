from __future__ import annotations

import json
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from leracs.cli import perception
from leracs.errors import UsageError
from leracs.perception.folder_camera import write_frame
from leracs.perception.segmenter import Segment  # noqa: F401  (import check of the public API)
from tests.perception.synthetic import marker_frame


@pytest.fixture
def app() -> typer.Typer:
    app = typer.Typer()
    perception.register(app)
    return app


def test_detect_prints_markers_and_environment_and_writes_images(app: typer.Typer, tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["detect", "--setting", "complex", "--seed", "3", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert lines[0].split() == ["id", "x", "(m)", "y", "(m)", "z", "(m)"]
    ids = [line.split()[0] for line in lines[1:7]]
    assert ids == ["0", "1", "2", "3", "4", "5"]
    assert '"<yellow_rectangle(marker_id:\\"5\\")>": "on_something(<table>)"' in result.output
    for name in ("annotated.png", "segmented.png", "environment.json", "markers.json"):
        assert (tmp_path / name).stat().st_size > 0
    markers = json.loads((tmp_path / "markers.json").read_text())
    assert markers["5"]["kind"] == "rectangle" and len(markers["5"]["position_m"]) == 3


def test_detect_on_a_frame_without_markers_says_so(app: typer.Typer, tmp_path: Path) -> None:
    write_frame(marker_frame([], width=160, height=120), tmp_path / "replay")
    result = CliRunner().invoke(app, ["detect", "--folder", str(tmp_path / "replay"), "--out", str(tmp_path / "o")])
    assert result.exit_code == 0, result.output
    assert result.output.startswith("no DICT_4X4_50 markers found in the 160x120 image")
    assert '"objects": []' in result.output
    assert (tmp_path / "o" / "annotated.png").exists()


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--setting", "kitchen"], "unknown setting"),
        (["--seed", "-3"], "seed must be"),
        (["--camera", "side"], "unknown camera"),
        (["--dictionary", "DICT_1X1"], "unknown ArUco dictionary"),
        (["--segmenter", "sam"], "unknown segmenter"),
        (["--folder", "/nonexistent/replay"], "does not exist"),
    ],
)
def test_detect_bad_usage_is_a_usage_error(app: typer.Typer, tmp_path: Path, args: list[str], needle: str) -> None:
    result = CliRunner().invoke(app, ["detect", "--out", str(tmp_path), *args])
    assert isinstance(result.exception, UsageError)
    assert needle in str(result.exception)


def test_label_writes_a_coco_dataset(app: typer.Typer, tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["label", "--setting", "complex", "--seeds", "0-1", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert "images: 2  labels: 12" in result.output
    assert "f1: 1.0000" in result.output
    data = json.loads((tmp_path / "annotations.json").read_text())
    truth = json.loads((tmp_path / "ground_truth.json").read_text())
    assert len(data["images"]) == 2 and len(data["annotations"]) == 12
    assert len(truth["annotations"]) == 12
    assert {c["name"] for c in data["categories"]} == {
        "red_cube", "blue_cube", "red_case", "blue_case", "yellow_rectangle", "green_rectangle"
    }
    assert all(a["segmentation"] and a["area"] > 0 for a in data["annotations"])
    assert sorted(p.name for p in (tmp_path / "images").iterdir()) == ["000001.png", "000002.png"]
    assert len(list((tmp_path / "masks").iterdir())) == 2
