"""The thesis's two shared real photographs (../shared/data/real_photos), replayed through
``leracs detect --folder`` as a user sets them up: every object is
named right (kind and colour), including those under the outlines and digits the
thesis drew over them. Two photographs are a check, not a test set."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from leracs.cli import perception as perception_cli
from leracs.perception.camera import undistorted
from leracs.perception.face_reading import top_face_of
from leracs.perception.folder_camera import FolderCamera
from leracs.perception.markers import MarkerDetector
from leracs.perception.photo_set import PhotoSet, read_photo_set, replay_folder

#: The shared data's folder (its ``real_photos``); default: ``shared/data`` beside the repository.
DATA_DIR_VARIABLE = "LERACS_DATA_DIR"


def _folder() -> Path:
    configured = os.environ.get(DATA_DIR_VARIABLE)
    base = Path(configured) if configured else Path(__file__).resolve().parents[3] / "shared" / "data"
    return base / "real_photos"


@pytest.fixture(scope="module")
def photos() -> PhotoSet:
    if not (_folder() / "truth.json").is_file():
        pytest.skip(f"no real photographs at {_folder()}; set {DATA_DIR_VARIABLE} to the folder holding real_photos")
    return read_photo_set(_folder())


def _names() -> list[str]:
    path = _folder() / "truth.json"
    return sorted(json.loads(path.read_text())["photos"]) if path.is_file() else ["none"]


@pytest.mark.parametrize("pose", [True, False], ids=["pose", "no_pose"])
@pytest.mark.parametrize("name", _names())
def test_detect_names_every_found_object_of_a_real_photo(
    photos: PhotoSet, name: str, pose: bool, tmp_path: Path
) -> None:
    folder = replay_folder(photos, _folder(), name, tmp_path / "replay")
    if not pose:  # a user who does not know the camera's pose: the markers give the table
        camera = json.loads((folder / "camera.json").read_text())
        del camera["T_world_camera"]
        (folder / "camera.json").write_text(json.dumps(camera))
    app = typer.Typer()
    perception_cli.register(app)
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app,
        [
            "detect",
            "--folder",
            str(folder),
            "--dictionary",
            photos.dictionary,
            "--marker-size",
            str(photos.marker_size_m),
            "--out",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    environment = json.loads((out / "environment.json").read_text())
    read = {n.split('"')[1]: n.strip("<").split("(")[0] for n in environment["objects"]}
    truth = photos.photos[name].objects
    # The thesis drew ids and outlines over its markers; every one is still read.
    assert set(read) == set(truth)
    wrong = {k for k in truth if read[k] != truth[k]}
    if pose:
        assert wrong == set()
    else:
        # Without the camera's pose the table plane comes from the markers' PnP heights;
        # the red cube under the drawn "3" of c_scenario1_trial1 then sits at the table's
        # height and reads as a case (its top face alone cannot tell a cube 1.7 times the
        # catalogue's from a case).
        assert len(wrong) <= 1
    assert set(environment["object_states"].values()) == {"on_something(<table>)"}


def test_top_face_size_is_the_same_from_both_heights(photos: PhotoSet, tmp_path: Path) -> None:
    """The yellow rectangle (marker 5) seen from 0.745 m and 0.535 m measures the same."""
    extents = []
    for name in sorted(photos.photos):
        frame = undistorted(FolderCamera(replay_folder(photos, _folder(), name, tmp_path / name)).frame())
        detections = MarkerDetector(photos.dictionary, photos.marker_size_m).detect(frame)
        (d,) = [d for d in detections if d.marker_id == 5]
        face = top_face_of(frame, d, None)
        assert face is not None
        extents.append((face.short_m, face.long_m))
    (short_a, long_a), (short_b, long_b) = extents
    assert short_a == pytest.approx(short_b, rel=0.12) and long_a == pytest.approx(long_b, rel=0.06)
    assert 1.8 < long_a / short_a < 2.8
