"""ZMP-based walking: gait, footsteps and CoM/ZMP planning, stabilizer, controller.

Public surface::

    from walking import GaitParams, WalkCommand, WalkPlanner, DcmStabilizer, WalkingController
    from walking import ComObserverGains, WALKING_OBSERVER_GAINS  # the spring-ZMP CoM observer
"""

from walking.controller import WalkingController
from walking.gait import GaitParams, WalkCommand
from walking.observer import (
    COM_OBSERVERS,
    WALKING_OBSERVER_GAINS,
    ComObserver,
    ComObserverGains,
    check_com_observer,
)
from walking.planner import PlannedTargets, WalkPlanner, planar
from walking.stabilizer import DcmStabilizer

__all__ = [
    "COM_OBSERVERS",
    "WALKING_OBSERVER_GAINS",
    "ComObserver",
    "ComObserverGains",
    "DcmStabilizer",
    "GaitParams",
    "PlannedTargets",
    "WalkCommand",
    "WalkPlanner",
    "WalkingController",
    "check_com_observer",
    "planar",
]
