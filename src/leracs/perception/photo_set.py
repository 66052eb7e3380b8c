"""Folders of real photographs with their truth, scored the way a user replays them.

A folder holds the photographs and a ``truth.json``::

    {"camera": {"K": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], "dist": [k1, k2, p1, p2, k3],
                "width": 1920, "height": 1080},
     "dictionary": "DICT_5X5_100", "marker_size_m": 0.04,          (optional; these defaults)
     "photos": {"a.jpg": {"height_m": 0.745, "objects": {"0": "green_rectangle", ...},
                          "gpt4o": {"0": "green_rectangle", ...}}}}                (optional)

Each photograph is replayed as ``leracs detect --folder`` reads one: a folder with
``rgb.jpg`` and a ``camera.json`` holding K, the distortion and a straight-down pose at
the height the camera looked down from (:func:`replay_folder`).
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import BaseModel, Field, ValidationError

from leracs.perception.errors import PerceptionError
from leracs.perception.markers import MarkerDetector

TRUTH_FILE = "truth.json"


class PhotoCamera(BaseModel):
    """The camera of every photograph of a folder: K (3x3 px), distortion, size (px)."""

    K: list[list[float]]
    dist: list[float] | None = None
    width: int
    height: int


class PhotoTruth(BaseModel):
    """One photograph: the camera's height above the table (m) and the object on each marker."""

    height_m: float = Field(gt=0.0)
    objects: dict[str, str]
    gpt4o: dict[str, str] = Field(default_factory=dict)


class PhotoSet(BaseModel):
    """A ``truth.json``."""

    camera: PhotoCamera
    photos: dict[str, PhotoTruth]
    dictionary: str = "DICT_5X5_100"
    marker_size_m: float = Field(0.04, gt=0.0)
    about: str = ""


def read_photo_set(folder: Path) -> PhotoSet:
    """The truth of *folder* (its ``truth.json``); a missing or malformed one is a PerceptionError."""
    path = Path(folder) / TRUTH_FILE
    try:
        return PhotoSet.model_validate_json(path.read_text())
    except OSError as exc:
        raise PerceptionError(f"cannot read {path}: {exc.strerror or exc}") from None
    except ValidationError as exc:
        first = str(exc).splitlines()
        raise PerceptionError(
            f"{path} is not a photo truth file ({first[1].strip() if len(first) > 1 else first[0]}); expected "
            "camera {K, dist, width, height} and photos {name: {height_m, objects {marker id: name}}}"
        ) from None


def straight_down(height_m: float) -> list[list[float]]:
    """T_world_camera of a camera *height_m* above the table origin looking straight down
    (image x along world x, image y along world -y)."""
    return [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, height_m], [0.0, 0.0, 0.0, 1.0]]


def replay_folder(photos: PhotoSet, folder: Path, name: str, out: Path) -> Path:
    """A replay folder *out* for photograph *name* of *folder*: ``rgb<ext>`` and a
    ``camera.json`` with K, distortion and the straight-down pose at its height."""
    truth = photos.photos[name]
    source = Path(folder) / name
    if not source.is_file():
        raise PerceptionError(f"{TRUTH_FILE} names {name}, which is not in {folder}")
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, out / f"rgb{source.suffix.lower()}")
    camera = {**photos.camera.model_dump(), "name": "photo", "T_world_camera": straight_down(truth.height_m)}
    (out / "camera.json").write_text(json.dumps(camera, indent=2))
    return out


@dataclass
class PhotoScore:
    """What perception read from one photograph against its truth."""

    name: str
    read: dict[str, str]
    truth: dict[str, str]
    misses: list[str] = field(default_factory=list)

    @property
    def detected(self) -> list[str]:
        """Truth markers that were detected."""
        return sorted(set(self.read) & set(self.truth), key=int)

    @property
    def right(self) -> int:
        return sum(self.read[k] == self.truth[k] for k in self.detected)


def score_photo(photos: PhotoSet, folder: Path, name: str, work: Path) -> PhotoScore:
    """Replay photograph *name* through the folder camera and perception, as
    ``leracs detect --folder`` does, and compare the object on each marker with the truth."""
    from leracs.perception.folder_camera import FolderCamera
    from leracs.perception.pipeline import perceive

    frame = FolderCamera(replay_folder(photos, folder, name, work / Path(name).stem)).frame()
    result = perceive(frame, detector=MarkerDetector(photos.dictionary, photos.marker_size_m))
    read = {o.entity.marker_id: o.entity.name for o in result.description.objects if o.entity.marker_id is not None}
    score = PhotoScore(name, read, dict(photos.photos[name].objects))
    for key in score.detected:
        if read[key] != score.truth[key]:
            score.misses.append(f"{name}: marker {key} {score.truth[key]} read as {read[key]}")
    hidden = sorted(set(score.truth) - set(read), key=int)
    if hidden:
        score.misses.append(f"{name}: markers {hidden} not detected")
    return score
