"""Hand-eye calibration of the wrist camera: where the camera sits on the arm.

Eye in hand: a ChArUco board lies still on the table and the arm shows it to the camera
from several poses (:mod:`.views`). Each view gives the TCP pose in the base frame (from
the arm) and the board's pose in the camera frame (ChArUco corners + solvePnP,
:mod:`.board`). The mount X = T_tcp_camera keeps the board still in the base frame:
``T_base_tcp_i @ X @ T_camera_board_i = T_base_board`` for every view i. OpenCV's
``calibrateHandEye`` solves this in closed form by five methods (:mod:`.hand_eye`); each
is scored by the corners' reprojection error through the whole chain, and the best one
starts a bundle adjustment that weighs the image noise against the arm's pose noise
(:mod:`.refine`). The input is (T_base_tcp, image, K) per view, so the same code serves
the real arm (FrankyRobot.tcp_pose and an OpenCV camera) and the simulated one
(MujocoRobot and the world's ``wrist`` camera); ``leracs calibrate`` runs it.

Frames and units: metres and pixels (degrees only in reports); camera frames use OpenCV
axes (x right, y down, z forward).
"""

from leracs.robot.calibration.board import BoardObservation, CalibrationBoard, board_layout, board_top_m
from leracs.robot.calibration.errors import CalibrationError
from leracs.robot.calibration.hand_eye import (
    ARM_POSE_SIGMA_DEG,
    ARM_POSE_SIGMA_M,
    HAND_EYE_METHODS,
    MAX_VIEW_RMS_PX,
    MIN_VIEWS,
    REFINED,
    HandEyeResult,
    HandEyeView,
    MethodScore,
    calibrate_hand_eye,
    solve_hand_eye,
)
from leracs.robot.calibration.intrinsics import CameraIntrinsics, estimate_intrinsics
from leracs.robot.calibration.transforms import matrix_pose, pose_matrix, transform_error
from leracs.robot.calibration.views import (
    SKIPPABLE_REASONS,
    CollectedViews,
    ViewPlan,
    coarse_mount,
    collect_views,
    plan_tcp_poses,
    with_intrinsics,
)

__all__ = [
    "ARM_POSE_SIGMA_DEG",
    "ARM_POSE_SIGMA_M",
    "HAND_EYE_METHODS",
    "MAX_VIEW_RMS_PX",
    "MIN_VIEWS",
    "REFINED",
    "SKIPPABLE_REASONS",
    "BoardObservation",
    "CalibrationBoard",
    "CalibrationError",
    "CameraIntrinsics",
    "CollectedViews",
    "HandEyeResult",
    "HandEyeView",
    "MethodScore",
    "ViewPlan",
    "board_layout",
    "board_top_m",
    "calibrate_hand_eye",
    "coarse_mount",
    "collect_views",
    "estimate_intrinsics",
    "matrix_pose",
    "plan_tcp_poses",
    "pose_matrix",
    "solve_hand_eye",
    "transform_error",
    "with_intrinsics",
]
