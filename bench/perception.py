"""Perception over many random layouts: markers, scene description, grounded labels.

Run as ``.venv/bin/python bench/perception.py [--seeds 50] [--width 640 --height 480]``.
For each setting (simple, complex, fuse_rack) and seed it builds the simulated world
and looks from the top camera and from the wrist camera in the low camera state (TCP at
(0.45, 0, 0.45) m pointing down, hand turned as at home: the image's long side spans the
table). It prints one ``name: value unit`` line each:

    detect_ms, describe_ms, segment_ms   median milliseconds per frame
    marker_error_mm                      median distance detected -> true marker centre
    markers_detected                     fraction of (view, marker) pairs detected
    environment_exact                    fraction of (layout, view) pairs whose described
                                         Environment equals the ground truth exactly
    label_f1_simple, label_f1_complex    pooled F1 of the grounded labels (IoU >= 0.5)

and a few per-setting lines (label_f1_fuse_rack, environment_exact_<setting>). Then what
the session sees (``--session-views``, on by default):

    markers_detected_session_wrist       fraction of markers read from the wrist frame the
                                         simulated rig takes (its low camera state keeps the
                                         hand's zero yaw, so the image's short side spans the
                                         table and some objects fall outside it)
    markers_found_fused                  fraction of markers in the description of that frame
                                         and the top camera's together (the session's default)
    environment_exact_fused              ... and how often that Environment is exact
    fused_describe_ms                    median milliseconds for the fused description
    after_sorting_exact_<view>           (simple, complex) each block put into its colour's
                                         case beside the marker, where the robot sets it down
                                         (it hides an edge of the case's marker), described with
                                         the earlier look remembered: top (first look with the
                                         arm at home), session_wrist, fused; every look after
                                         has the arm in the low camera state, where the plan
                                         ends; judged on the objects the look knows

Then, over randomised scenes (``--randomised 200``; :mod:`leracs.sim.appearance`: one
to three lights of random direction, colour and intensity, shadows, glare, exposure,
white balance, uneven light with clipped highlights, blur, noise, JPEG, depth noise and
holes, paint shifted in hue/saturation/brightness, blocks and cases scaled up to ±40%),
top camera, simple / complex / fuse_rack in turn, the thesis catalogue:

    kind_colour_accuracy_randomised      share of detected markers whose object is named right
    markers_detected_randomised          share of markers detected
    false_markers_randomised             detected ids that no marker of the scene has
    ..._heldout                          the same on held-out seeds (from 2_000_000): the
                                         parameters were tuned on seeds from 1_000_000 on,
                                         both outside the validation experiment's 0..999_999

Then the sim-to-real split (``--sim-to-real 60``, simple and complex in turn): the same
randomised scenes seen as the thesis's photographs were taken, without depth: a camera
0.5-0.78 m straight above the objects (a few degrees off) with the photographs' field of
view (f = 1070 px at 1920x1080, rendered at 1280x720), so side faces show in perspective;
a white paper table; soft shadows around each object; the paint given a brush texture;
then the sensor's noise and JPEG:

    kind_colour_accuracy_sim_to_real     share of detected markers whose object is named
    markers_detected_sim_to_real         right, and of markers detected (tuning seeds
    ..._heldout                          from 1_000_000; held out from 2_000_000)

and last the layouts that went wrong, if any. ``--folder DIR`` instead scores a folder
of real photographs with a ``truth.json`` (:mod:`leracs.perception.photo_set`):

    real_photo_accuracy: V (N objects)   share of the truth's objects named right (an object
                                         whose marker is not read counts as wrong)
    real_photo_accuracy_read_markers: V (k objects)
                                         the same over the k objects whose marker was read
    real_photo_markers_detected: V (k of N)
    gpt4o_accuracy: V (N objects)        the thesis's GPT-4o on all objects, when given
    gpt4o_accuracy_same_markers: V       ... and on the k objects whose marker was read
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from leracs.perception.describe import SceneDescriber, SceneDescription
from leracs.perception.metrics import aggregate, ground_truth_masks, score_image
from leracs.perception.pipeline import perceive, world_entities
from leracs.perception.sim_camera import SimCamera
from leracs.scene.environment import Environment
from leracs.scene.settings import make_layout
from leracs.sim import World

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.perception.poses import set_low_camera_state

SETTINGS = ("simple", "complex", "fuse_rack")
T = TypeVar("T")
R = TypeVar("R")
#: Where the robot sets the first block down in a case: this far from its marker (m).
CASE_SLOT_M = 0.036
SORTING = {"simple": (("red_cube", 2), ("blue_cube", 1)), "complex": (("red_cube", 2), ("blue_cube", 1))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--no-session-views", dest="session_views", action="store_false")
    parser.add_argument("--randomised", type=int, default=200, help="randomised scenes per split (0: none)")
    parser.add_argument("--only-randomised", action="store_true", help="skip the clean-scene figures")
    parser.add_argument("--segmenter", default=None, help="also score this segmenter (e.g. owlv2) on them")
    parser.add_argument("--workers", type=int, default=1, help="processes for the randomised scenes")
    parser.add_argument(
        "--split", choices=("both", "tuning", "heldout"), default="both", help="which randomised split to run"
    )
    parser.add_argument("--sim-to-real", type=int, default=60, help="sim-to-real scenes per split (0: none)")
    parser.add_argument("--only-sim-to-real", action="store_true", help="run only the sim-to-real split")
    parser.add_argument("--folder", type=Path, default=None, help="score this folder of photos (truth.json) only")
    args = parser.parse_args()
    if args.folder is not None:
        _real_photos(args.folder)
        return
    if args.only_sim_to_real:
        _sim_to_real(args)
        return
    if args.only_randomised:
        _randomised(args)
        _sim_to_real(args)
        return

    timings: dict[str, list[float]] = {"detect_ms": [], "describe_ms": [], "segment_ms": []}
    errors_mm: list[float] = []
    detected = expected = 0
    exact: dict[str, list[bool]] = {s: [] for s in SETTINGS}
    scores: dict[str, list] = {s: [] for s in SETTINGS}
    session = _SessionFigures()
    problems: list[str] = []
    for setting in SETTINGS:
        for seed in range(args.seeds):
            world = World.from_layout(make_layout(setting, seed))
            try:
                truth_env = world.ground_truth_environment().canonical()
                for view in ("top", "wrist"):
                    if view == "wrist":
                        set_low_camera_state(world)
                    camera = SimCamera(world, view, width=args.width, height=args.height)
                    frame = camera.frame()
                    result = perceive(frame)
                    for key in timings:
                        timings[key].append(result.timings_ms[key])
                    truth_markers = world.ground_truth_markers()
                    seen = {d.key: d for d in result.detections}
                    expected += len(truth_markers)
                    detected += len(set(seen) & set(truth_markers))
                    missing = sorted(set(truth_markers) - set(seen))
                    if missing:
                        problems.append(f"{setting} {seed} {view}: markers {missing} not detected")
                    for key, d in seen.items():
                        if key in truth_markers:
                            errors_mm.append(1e3 * float(np.linalg.norm(d.position_m - truth_markers[key])))
                    same = result.environment.canonical() == truth_env
                    exact[setting].append(same)
                    if not same:
                        diff = "; ".join(truth_env.differences(result.environment, case_on_equals_inside=False))
                        problems.append(f"{setting} {seed} {view}: environment differs: {diff}")
                    truth_masks = ground_truth_masks(camera.segmentation(), world_entities(world))
                    scores[setting].append(score_image(result.segments, truth_masks))
            finally:
                world.close()
            if args.session_views:
                session.measure(setting, seed, args.width, args.height, problems)

    def median(values: list[float]) -> float:
        return statistics.median(values) if values else float("nan")

    for key, values in timings.items():
        print(f"{key}: {median(values):.1f} ms")
    print(f"marker_error_mm: {median(errors_mm):.2f} mm")
    print(f"markers_detected: {detected / max(expected, 1):.4f}")
    all_exact = [e for values in exact.values() for e in values]
    print(f"environment_exact: {sum(all_exact) / max(len(all_exact), 1):.4f}")
    for setting in SETTINGS:
        print(f"label_f1_{setting}: {aggregate(scores[setting]).f1:.4f}")
    for setting in SETTINGS:
        print(f"environment_exact_{setting}: {sum(exact[setting]) / max(len(exact[setting]), 1):.4f}")
    print(f"marker_error_p95_mm: {float(np.percentile(errors_mm, 95)) if errors_mm else float('nan'):.2f} mm")
    if args.session_views:
        session.report()
    for line in problems[:40]:
        print(f"  {line}")
    _randomised(args)
    _sim_to_real(args)


#: First layout seed of the tuning and of the held-out randomised scenes.
TUNING_SEED = 1_000_000
HELD_OUT_SEED = 2_000_000


def _splits(args: argparse.Namespace) -> tuple[tuple[str, int], ...]:
    """(figure suffix, first seed) of the splits ``--split`` asks for."""
    splits = (("", TUNING_SEED), ("_heldout", HELD_OUT_SEED))
    if args.split == "both":
        return splits
    return tuple(sp for sp in splits if (sp[0] == "_heldout") == (args.split == "heldout"))


def _run(job: Callable[[T], R], jobs: list[T], workers: int) -> list[R]:
    """*job* over *jobs*, in *workers* spawned processes when more than one."""
    if workers <= 1:
        return [job(j) for j in jobs]
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        return list(pool.imap(job, jobs))


def _randomised(args: argparse.Namespace) -> None:
    if args.randomised <= 0:
        return
    for suffix, base in _splits(args):
        problems: list[str] = []
        right = named = found = expected = false = 0
        scores = []
        jobs = [
            (SETTINGS[i % len(SETTINGS)], base + i, args.width, args.height, args.segmenter)
            for i in range(args.randomised)
        ]
        results = _run(_randomised_job, jobs, args.workers)
        for ok, total, det, exp, score, lines, extra in results:
            right, named, found, expected = right + ok, named + total, found + det, expected + exp
            false += extra
            problems += lines
            if score is not None:
                scores.append(score)
        print(f"kind_colour_accuracy_randomised{suffix}: {right / max(named, 1):.4f}")
        print(f"markers_detected_randomised{suffix}: {found / max(expected, 1):.4f}")
        print(f"false_markers_randomised{suffix}: {false} ({len(jobs)} scenes)")
        if scores:
            print(f"label_f1_randomised_{args.segmenter}{suffix}: {aggregate(scores).f1:.4f}")
        for line in problems[: 20 if args.workers <= 1 else 200]:
            print(f"  {line}")


def _randomised_job(
    job: tuple[str, int, int, int, str | None],
) -> tuple[int, int, int, int, object | None, list[str], int]:
    setting, seed, width, height, segmenter = job
    problems: list[str] = []
    args = argparse.Namespace(width=width, height=height, segmenter=segmenter)
    ok, total, det, exp, score, false = _randomised_scene(setting, seed, args, problems)
    return ok, total, det, exp, score, problems, false


def _randomised_scene(
    setting: str, seed: int, args: argparse.Namespace, problems: list[str]
) -> tuple[int, int, int, int, object | None, int]:
    """(right, named, detected, expected, segmentation score, false markers) of one scene;
    a false marker is a detected id that no marker of the scene has."""
    from leracs.perception.camera import Frame
    from leracs.sim.appearance import apply_sensor, sample_appearance, scale_sizes

    rng = np.random.default_rng(seed)
    layout = make_layout(setting, seed)
    if setting != "fuse_rack":
        layout = scale_sizes(layout, rng)
    appearance = sample_appearance(rng)
    world = World.from_layout(layout, appearance)
    try:
        camera = SimCamera(world, "top", width=args.width, height=args.height)
        clean = camera.frame()
        assert appearance.sensor is not None
        rgb, depth = apply_sensor(clean.rgb, clean.depth, appearance.sensor, rng)
        frame = Frame(rgb=rgb, depth=depth, K=clean.K, T_world_camera=clean.T_world_camera, camera="top")
        result = perceive(frame)
        truth = {str(s.marker_id): s.name for s in layout.objects if s.marker_id is not None}
        seen = {o.entity.marker_id: o.entity.name for o in result.description.objects if o.entity.marker_id}
        both = set(truth) & set(seen)
        ok = sum(truth[k] == seen[k] for k in both)
        for k in sorted(both, key=int):
            if truth[k] != seen[k]:
                problems.append(f"{setting} {seed}: marker {k} {truth[k]} read as {seen[k]}")
        missing = sorted(set(truth) - set(seen), key=int)
        if missing:
            problems.append(f"{setting} {seed}: markers {missing} not detected")
        false = sorted({d.key for d in result.detections} - set(world.ground_truth_markers()), key=int)
        if false:
            problems.append(f"{setting} {seed}: markers {false} detected, which the scene does not hold")
        score = None
        if args.segmenter:
            from leracs.perception.segmenter import make_segmenter

            labels = [str(s.entity) for s in layout.objects if s.marker_id is not None]
            segments = make_segmenter(args.segmenter).segment(frame, labels)
            score = score_image(segments, ground_truth_masks(camera.segmentation(), world_entities(world)))
        return ok, len(both), len(both), len(truth), score, len(false)
    finally:
        world.close()


def _real_photos(folder: Path) -> None:
    import tempfile

    from leracs.perception.photo_set import read_photo_set, score_photo

    photos = read_photo_set(folder)
    right = detected = total = gpt_right = 0
    problems: list[str] = []
    with tempfile.TemporaryDirectory() as work:
        for name in sorted(photos.photos):
            score = score_photo(photos, folder, name, Path(work))
            right, detected, total = right + score.right, detected + len(score.detected), total + len(score.truth)
            gpt = photos.photos[name].gpt4o
            gpt_right += sum(gpt.get(k) == score.truth[k] for k in score.detected)
            problems += score.misses
    # Every object of the truth counts: one whose marker is not read is named wrong.
    print(f"real_photo_accuracy: {right / max(total, 1):.4f} ({total} objects)")
    print(f"real_photo_accuracy_read_markers: {right / max(detected, 1):.4f} ({detected} objects)")
    print(f"real_photo_markers_detected: {detected / max(total, 1):.4f} ({detected} of {total})")
    if any(p.gpt4o for p in photos.photos.values()):
        gpt_all = sum(p.gpt4o.get(k) == v for p in photos.photos.values() for k, v in p.objects.items())
        print(f"gpt4o_accuracy: {gpt_all / max(total, 1):.4f} ({total} objects)")
        print(f"gpt4o_accuracy_same_markers: {gpt_right / max(detected, 1):.4f}")
    for line in problems:
        print(f"  {line}")


def _sim_to_real(args: argparse.Namespace) -> None:
    if args.sim_to_real <= 0:
        return
    for suffix, base in _splits(args):
        jobs = [(("simple", "complex")[i % 2], base + i) for i in range(args.sim_to_real)]
        results = _run(_sim_to_real_job, jobs, args.workers)
        right = sum(r[0] for r in results)
        named = sum(r[1] for r in results)
        expected = sum(r[2] for r in results)
        print(f"kind_colour_accuracy_sim_to_real{suffix}: {right / max(named, 1):.4f}")
        print(f"markers_detected_sim_to_real{suffix}: {named / max(expected, 1):.4f}")
        for line in [line for r in results for line in r[3]][:20]:
            print(f"  {line}")


def _sim_to_real_job(job: tuple[str, int]) -> tuple[int, int, int, list[str]]:
    from sim_to_real import sim_to_real_frame

    setting, seed = job
    frame, layout, world = sim_to_real_frame(setting, seed)
    try:
        result = perceive(frame)
    finally:
        world.close()
    truth = {str(s.marker_id): s.name for s in layout.objects if s.marker_id is not None}
    seen = {o.entity.marker_id: o.entity.name for o in result.description.objects if o.entity.marker_id}
    both = sorted(set(truth) & set(seen), key=int)
    problems = [
        f"{setting} {seed} (sim to real): marker {k} {truth[k]} read as {seen[k]}" for k in both if truth[k] != seen[k]
    ]
    missing = sorted(set(truth) - set(seen), key=int)
    if missing:
        problems.append(f"{setting} {seed} (sim to real): markers {missing} not detected")
    return sum(truth[k] == seen[k] for k in both), len(both), len(truth), problems


class _SessionFigures:
    """The frames the session takes: the rig's wrist frame, alone and with the top camera's."""

    def __init__(self) -> None:
        self.wrist_found = self.fused_found = self.expected = 0
        self.fused_exact: list[bool] = []
        self.fused_ms: list[float] = []
        self.after: dict[str, list[bool]] = {"top": [], "session_wrist": [], "fused": []}

    def measure(self, setting: str, seed: int, width: int, height: int, problems: list[str]) -> None:
        from leracs.session.rig import RigConfig
        from leracs.session.sim_rig import SimRig

        world = World.from_layout(make_layout(setting, seed))
        try:
            rig = SimRig(world, RigConfig(setting, seed, "wrist", width, height))
            describer = SceneDescriber()
            top_home = rig.camera_view("top").frame()  # the arm at home, as a top-camera session starts
            wrist, top = rig.frame(), rig.camera_view("top").frame()  # the arm in the low camera state
            truth = world.ground_truth_markers()
            self.expected += len(truth)
            self.wrist_found += len({d.key for d in describer.detector.detect(wrist)} & set(truth))
            started = time.perf_counter()
            fused = describer.describe_views([wrist, top])
            self.fused_ms.append(1e3 * (time.perf_counter() - started))
            self.fused_found += len(set(fused.marker_map()) & set(truth))
            self._exact_to(
                world.ground_truth_environment(), fused, self.fused_exact, f"{setting} {seed} fused", problems
            )
            if setting not in SORTING:
                return
            looks = {"top": [top_home], "session_wrist": [wrist], "fused": [wrist, top]}
            before = {name: describer.describe_views(frames) for name, frames in looks.items()}
            for block, case in SORTING[setting]:
                _into_case_slot(world, block, before["fused"].by_marker(case))
            # The plan ends in the low camera state: every look after it has the arm there.
            wrist, top = rig.camera_view("wrist").frame(), rig.camera_view("top").frame()
            looks = {"top": [top], "session_wrist": [wrist], "fused": [wrist, top]}
            for name, frames in looks.items():
                after = describer.describe_views(frames, remembered=before[name].objects)
                # Objects this look never saw stay unknown to it; judge it on the others.
                expected = _truth_of(world, before[name], after)
                self._exact_to(expected, after, self.after[name], f"{setting} {seed} after sorting, {name}", problems)
        finally:
            world.close()

    @staticmethod
    def _exact_to(
        truth: Environment, description: SceneDescription, out: list[bool], what: str, problems: list[str]
    ) -> None:
        same = description.environment.canonical() == truth.canonical()
        out.append(same)
        if not same:
            diff = "; ".join(truth.differences(description.environment, case_on_equals_inside=False))
            problems.append(f"{what}: environment differs: {diff}")

    def report(self) -> None:
        def share(values: list[bool]) -> float:
            return sum(values) / max(len(values), 1)

        print(f"markers_detected_session_wrist: {self.wrist_found / max(self.expected, 1):.4f}")
        print(f"markers_found_fused: {self.fused_found / max(self.expected, 1):.4f}")
        print(f"environment_exact_fused: {share(self.fused_exact):.4f}")
        print(f"fused_describe_ms: {statistics.median(self.fused_ms) if self.fused_ms else float('nan'):.1f} ms")
        for name, values in self.after.items():
            print(f"after_sorting_exact_{name}: {share(values):.4f}")


def _into_case_slot(world: World, block: str, case: object) -> None:
    """Set *block* down in *case* (an ObservedObject) beside its marker, turned with it."""
    from leracs.perception.describe import ObservedObject

    assert isinstance(case, ObservedObject)
    spec = world.layout.by_name(block)
    along = np.array([math.cos(case.yaw_rad), math.sin(case.yaw_rad)])
    x, y = case.position_m[:2] - CASE_SLOT_M * along
    half = 0.5 * case.yaw_rad
    z = case.footprint.bottom_z_m + 0.006 + spec.size_m[2] / 2 + 0.002
    world.set_object_pose(spec, (x, y, z), (math.cos(half), 0.0, 0.0, math.sin(half)))
    world.step(300)


def _truth_of(world: World, before: SceneDescription, after: SceneDescription) -> Environment:
    """The true environment now, restricted to the objects known before or seen now."""
    truth = world.ground_truth_environment()
    names = {str(o.entity) for o in before.objects} | {str(o.entity) for o in after.objects if o.seen}
    objects = [o for o in truth.objects if str(o) in names]
    return Environment(
        assets=list(truth.assets),
        asset_states=dict(truth.asset_states),
        objects=objects,
        object_states={k: v for k, v in truth.object_states.items() if k in names},
    )


if __name__ == "__main__":
    main()
