"""ZMP-based walking: gait, footsteps and CoM/ZMP planning, stabilizer, controller.

Public surface::

    from walking import GaitParams, WalkCommand, WalkPlanner, DcmStabilizer, WalkingController
    from walking import ComObserverGains, WALKING_OBSERVER_GAINS  # the spring-ZMP CoM observer
    from walking import RobotDescription, Snapshot, RobotEstimate  # what the controller is given

The package knows no robot: the controller is given a :class:`RobotDescription` (the
G1's is :func:`biped.robot.g1_robot`), and each step a :class:`Snapshot` and a
:class:`RobotEstimate`. It imports neither :mod:`biped` nor MuJoCo.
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
from walking.robot import RobotDescription
from walking.stabilizer import DcmStabilizer
from walking.state import RobotEstimate, Snapshot

__all__ = [
    "COM_OBSERVERS",
    "WALKING_OBSERVER_GAINS",
    "ComObserver",
    "ComObserverGains",
    "DcmStabilizer",
    "GaitParams",
    "PlannedTargets",
    "RobotDescription",
    "RobotEstimate",
    "Snapshot",
    "WalkCommand",
    "WalkPlanner",
    "WalkingController",
    "check_com_observer",
    "planar",
]
