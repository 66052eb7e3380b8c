"""Sub-commands of the vision component: ``detect`` (markers, environment, masks) and
``label`` (automatic labeling into a COCO dataset)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from leracs.cli import options
from leracs.cli.common import parse_choice, parse_seed, parse_seeds, parse_setting
from leracs.errors import UsageError

if TYPE_CHECKING:
    from leracs.perception.camera import Frame
    from leracs.perception.catalogue import Catalogue
    from leracs.perception.pipeline import Perception
    from leracs.perception.segmenter import Segmenter


def _segmenter(name: str, detector_model: str | None, sam_model: str | None) -> Segmenter | None:
    from leracs.perception.segmenter import SEGMENTERS, make_segmenter

    parse_choice("segmenter", name, list(SEGMENTERS))
    if name == "marker":
        return None
    options: dict[str, object] = {}
    if detector_model:
        options["detector_model"] = detector_model
    if sam_model:
        options["segmenter_model"] = None if sam_model == "none" else sam_model
    return make_segmenter(name, **options)


def _catalogue(objects: str | None) -> Catalogue | None:
    """The object catalogue of ``--objects`` (None: the default)."""
    if objects is None:
        return None
    from leracs.perception.catalogue import load_catalogue
    from leracs.perception.errors import PerceptionError

    try:
        return load_catalogue(objects)
    except PerceptionError as exc:
        raise UsageError(str(exc)) from None


def _write_rgb(path: Path, rgb: object) -> None:
    import cv2
    import numpy as np

    cv2.imwrite(str(path), cv2.cvtColor(np.asarray(rgb), cv2.COLOR_RGB2BGR))


def _marker_json(result: Perception) -> dict[str, dict[str, object]]:
    out: dict[str, dict[str, object]] = {}
    for key, obj in result.description.marker_map().items():
        out[key] = {
            "position_m": [round(float(v), 5) for v in obj.position_m],
            "yaw_rad": round(float(obj.yaw_rad), 5),
            "kind": obj.kind.value,
            "size_m": list(obj.size_m),
        }
    return out


def detect(
    setting: str = typer.Option("complex", help="simple, complex or fuse_rack (simulated camera)"),
    seed: options.Seed = "0",
    camera: str = typer.Option("top", help="simulated camera: wrist, top or front"),
    folder: Path | None = typer.Option(None, help="replay this image folder instead (rgb.png, camera.json)"),
    device: int | None = typer.Option(None, help="use the real camera with this OpenCV index instead"),
    out: Path = typer.Option(Path("out/detect"), help="folder for the annotated and segmented images"),
    width: options.Width = 640,
    height: options.Height = 480,
    dictionary: str = typer.Option("DICT_4X4_50", help="ArUco dictionary, e.g. DICT_5X5_100"),
    marker_size: float = typer.Option(0.03, help="edge of the black marker square (m)"),
    segmenter: str = typer.Option("marker", help="marker (no weights) or transformers"),
    detector_model: str | None = typer.Option(None, help="transformers: local detector model dir or cached id"),
    sam_model: str | None = typer.Option(None, help="transformers: local SAM dir or cached id; 'none' = boxes"),
    objects: str | None = typer.Option(
        None, help="object catalogue: a JSON/YAML file, or thesis (default), tabletop, fuse_rack"
    ),
) -> None:
    """Find the markers, describe the scene and ground its objects; print the marker table
    (id, x, y, z in metres: world frame, or camera frame for a photo whose camera.json has
    no pose) and the environment JSON, write the annotated and segmented images."""
    from leracs.perception.markers import MarkerDetector, dictionary_names
    from leracs.perception.pipeline import perceive

    if dictionary not in dictionary_names():
        raise UsageError(f"unknown ArUco dictionary {dictionary!r}; e.g. DICT_4X4_50, DICT_5X5_100")
    if not marker_size > 0:
        raise UsageError(f"marker size must be a positive number of metres, got {marker_size}")
    if folder is not None and device is not None:
        raise UsageError("give either --folder or --device, not both")
    chosen = _segmenter(segmenter, detector_model, sam_model)
    catalogue = _catalogue(objects)
    frame = _frame(setting, seed, camera, folder, device, width, height)
    result = perceive(frame, detector=MarkerDetector(dictionary, marker_size), segmenter=chosen, catalogue=catalogue)
    message = result.message()
    if message is not None:
        typer.echo(message)
    else:
        if result.T_table_camera is not None:
            typer.echo("no camera pose: positions in the camera frame, relations from the markers' table plane")
        typer.echo(f"{'id':>4} {'x (m)':>9} {'y (m)':>9} {'z (m)':>9}")
        for key, x, y, z in result.marker_table():
            typer.echo(f"{key:>4} {x:9.4f} {y:9.4f} {z:9.4f}")
    typer.echo(result.environment.dumps())
    out.mkdir(parents=True, exist_ok=True)
    paths = {"annotated": out / "annotated.png", "segmented": out / "segmented.png"}
    _write_rgb(paths["annotated"], result.annotated())
    _write_rgb(paths["segmented"], result.segmented())
    paths["environment"] = out / "environment.json"
    paths["environment"].write_text(result.environment.dumps() + "\n")
    paths["markers"] = out / "markers.json"
    paths["markers"].write_text(json.dumps(_marker_json(result), indent=2) + "\n")
    for kind, path in paths.items():
        typer.echo(f"{kind}: {path}")


def _frame(
    setting: str, seed: str, camera: str, folder: Path | None, device: int | None, width: int, height: int
) -> Frame:
    from leracs.perception.errors import CameraError

    try:
        if folder is not None:
            from leracs.perception.folder_camera import FolderCamera

            return FolderCamera(folder).frame()
        if device is not None:
            from leracs.perception.opencv_camera import OpenCVCamera

            real = OpenCVCamera(device)
            try:
                return real.frame()
            finally:
                real.close()
    except CameraError as exc:
        raise UsageError(str(exc)) from None
    from leracs.perception.sim_camera import SimCamera
    from leracs.scene.settings import make_layout
    from leracs.sim import CAMERAS, World

    name = parse_setting(setting)
    seed_value = parse_seed(seed)
    parse_choice("camera", camera, CAMERAS)
    world = World.from_layout(make_layout(name, seed_value))
    try:
        return SimCamera(world, camera, width=width, height=height).frame()
    finally:
        world.close()


def label(
    setting: options.Setting = "complex",
    seeds: str = typer.Option("0-49", help="layout seeds: 0-49, 1,3,5 or 7"),
    camera: options.Camera = "top",
    out: Path = typer.Option(Path("out/labels"), help="folder for the COCO dataset"),
    width: options.Width = 640,
    height: options.Height = 480,
    segmenter: str = typer.Option("marker", help="marker (no weights) or transformers"),
    detector_model: str | None = typer.Option(None, help="transformers: local detector model dir or cached id"),
    sam_model: str | None = typer.Option(None, help="transformers: local SAM dir or cached id; 'none' = boxes"),
) -> None:
    """Label seeded layouts automatically: images, masks and labels as a COCO dataset
    (annotations.json), the simulator's ground truth beside it (ground_truth.json), and
    the labels' precision, recall and F1 against it."""
    from leracs.perception.coco import CocoDataset
    from leracs.perception.metrics import aggregate, ground_truth_masks, score_image
    from leracs.perception.pipeline import perceive, world_entities
    from leracs.perception.sim_camera import SimCamera
    from leracs.scene.settings import make_layout
    from leracs.sim import CAMERAS, World
    from leracs.ui.progress import track

    name = parse_setting(setting)
    seed_values = parse_seeds(seeds)
    parse_choice("camera", camera, CAMERAS)
    chosen = _segmenter(segmenter, detector_model, sam_model)
    labels = CocoDataset(description=f"LERACS automatic labels: {name}, {camera} camera")
    truth = CocoDataset(description=f"LERACS simulator ground truth: {name}, {camera} camera")
    scores = []
    for seed_value in track(seed_values, f"labeling {name}"):
        world = World.from_layout(make_layout(name, seed_value))
        try:
            sim_camera = SimCamera(world, camera, width=width, height=height)
            frame = sim_camera.frame()
            result = perceive(frame, segmenter=chosen)
            meta = {"setting": name, "seed": seed_value, "camera": camera}
            image_id = labels.add_image(frame.rgb, meta=meta)
            truth.add_image(frame.rgb, meta=meta)
            labels.add_segments(image_id, result.segments)
            masks = ground_truth_masks(sim_camera.segmentation(), world_entities(world))
            for entity, mask in masks.items():
                truth.add_annotation(image_id, str(entity), mask)
            scores.append(score_image(result.segments, masks))
        finally:
            world.close()
    annotations = labels.write(out)
    truth_path = truth.write(out, name="ground_truth.json", images=False)
    total = aggregate(scores)
    typer.echo(f"images: {len(labels.images)}  labels: {len(labels.annotations)}")
    typer.echo(f"precision: {total.precision:.4f}  recall: {total.recall:.4f}  f1: {total.f1:.4f}")
    typer.echo(f"annotations: {annotations}")
    typer.echo(f"ground_truth: {truth_path}")


def register(app: typer.Typer) -> None:
    app.command()(detect)
    app.command()(label)
