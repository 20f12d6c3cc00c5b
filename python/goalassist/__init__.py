"""goalassist: intention-driven optimal assistive control of pneumatic exoskeletons.

Plant models (Rust core)
    TwoLinkArm, PamParams, ArmPam, LinearModel
Wearer and task
    Subject, ExoskeletonLinks, ThrowTask, ball_flight, BallFlight
Optimal control
    Cost, solve, Solution, ThrowWeights, plan_throw, Policy
"""

from ._core import ArmPam, LinearModel, PamParams, TwoLinkArm
from .planning import Cost, Policy, Solution, ThrowWeights, plan_throw, solve
from .subject import ExoskeletonLinks, Subject
from .throw import BallFlight, ThrowTask, ball_flight

__all__ = [
    "ArmPam",
    "BallFlight",
    "Cost",
    "ExoskeletonLinks",
    "LinearModel",
    "PamParams",
    "Policy",
    "Solution",
    "Subject",
    "ThrowTask",
    "ThrowWeights",
    "TwoLinkArm",
    "ball_flight",
    "plan_throw",
    "solve",
]
