"""Robot execution: the Robot protocol, the primitive registry, plan steps and the executor."""

from leracs.robot.base import GripperState, Pose, Robot, RobotError, Workspace
from leracs.robot.calls import Call
from leracs.robot.context import ExecutionContext, MotionConfig
from leracs.robot.executor import ExecutionResult, Executor, StepEvent, StepStatus
from leracs.robot.primitives import REGISTRY
from leracs.robot.registry import Primitive, PrimitiveError, PrimitiveRegistry

__all__ = [
    "REGISTRY",
    "Call",
    "ExecutionContext",
    "ExecutionResult",
    "Executor",
    "GripperState",
    "MotionConfig",
    "Pose",
    "Primitive",
    "PrimitiveError",
    "PrimitiveRegistry",
    "Robot",
    "RobotError",
    "StepEvent",
    "StepStatus",
    "Workspace",
]
