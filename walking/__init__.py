"""ZMP-based walking: gait, footsteps and CoM/ZMP planning, stabilizer, controller.

Public surface::

    from walking import GaitParams, WalkCommand, WalkPlanner, DcmStabilizer, WalkingController
"""

from walking.controller import WalkingController
from walking.gait import GaitParams, WalkCommand
from walking.planner import PlannedTargets, WalkPlanner, planar
from walking.stabilizer import DcmStabilizer

__all__ = [
    "DcmStabilizer",
    "GaitParams",
    "PlannedTargets",
    "WalkCommand",
    "WalkPlanner",
    "WalkingController",
    "planar",
]
