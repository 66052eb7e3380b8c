"""Perception over many random layouts: markers, scene description, grounded labels.

Run as ``.venv/bin/python bench/perception.py [--seeds 50] [--width 640 --height 480]``.
For each setting (simple, complex, fuse_rack) and seed it builds the simulated world
and looks from the top camera and from the wrist camera in the low camera state (TCP at
(0.45, 0, 0.45) m pointing down). It prints one ``name: value unit`` line each:

    detect_ms, describe_ms, segment_ms   median milliseconds per frame
    marker_error_mm                      median distance detected -> true marker centre
    markers_detected                     fraction of (view, marker) pairs detected
    environment_exact                    fraction of (layout, view) pairs whose described
                                         Environment equals the ground truth exactly
    label_f1_simple, label_f1_complex    pooled F1 of the grounded labels (IoU >= 0.5)

and a few per-setting lines (label_f1_fuse_rack, environment_exact_<setting>), then the
layouts that went wrong, if any.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from leracs.perception.metrics import aggregate, ground_truth_masks, score_image
from leracs.perception.pipeline import perceive, world_entities
from leracs.perception.sim_camera import SimCamera
from leracs.scene.settings import make_layout
from leracs.sim import World

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.perception.poses import set_low_camera_state

SETTINGS = ("simple", "complex", "fuse_rack")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    args = parser.parse_args()

    timings: dict[str, list[float]] = {"detect_ms": [], "describe_ms": [], "segment_ms": []}
    errors_mm: list[float] = []
    detected = expected = 0
    exact: dict[str, list[bool]] = {s: [] for s in SETTINGS}
    scores: dict[str, list] = {s: [] for s in SETTINGS}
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
    for line in problems[:40]:
        print(f"  {line}")


if __name__ == "__main__":
    main()
