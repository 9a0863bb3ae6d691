"""The paper's 1-DOF landing model, its controllers and its simulation.

Public surface::

    from pcfs.landing import PIController, LandingScenario, simulate_landings
"""

from pcfs.landing.controllers import (
    CONTROLLERS,
    DEFAULT_GAINS,
    DEFAULT_PERIOD,
    ComplianceController,
    LandingController,
    LandingGains,
    PIController,
    PIDController,
    PositionController,
    make_controller,
)
from pcfs.landing.filters import LowPassFilter
from pcfs.landing.model import DEFAULT_GROUND, FootParams, GroundParams, ground_force, spring_force
from pcfs.landing.scenario import LandingScenario
from pcfs.landing.simulate import LandingBatch, LandingTrace, plant_transition, simulate_landings

__all__ = [
    "CONTROLLERS",
    "DEFAULT_GAINS",
    "DEFAULT_GROUND",
    "DEFAULT_PERIOD",
    "ComplianceController",
    "FootParams",
    "GroundParams",
    "LandingBatch",
    "LandingController",
    "LandingGains",
    "LandingScenario",
    "LandingTrace",
    "LowPassFilter",
    "PIController",
    "PIDController",
    "PositionController",
    "ground_force",
    "make_controller",
    "plant_transition",
    "simulate_landings",
    "spring_force",
]
