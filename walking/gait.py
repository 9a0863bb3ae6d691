"""Gait parameters and walk commands, and their translation to placo's parameters."""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import placo

from pcfs.errors import InvalidParameterError, check_finite, check_positive

__all__ = ["GaitParams", "WalkCommand"]


@dataclass(frozen=True)
class GaitParams:
    """A ZMP walk for the G1 (SI units)."""

    single_support_duration: float = 0.4  # [s]
    double_support_ratio: float = 0.25  # double support / single support [-]
    startend_double_support_ratio: float = 1.5  # first and last double supports [-]
    single_support_timesteps: int = 10  # LIPM samples per single support [-]
    planned_timesteps: int = 48  # preview horizon of the ZMP planner, samples [-]
    com_height: float = 0.66  # walking CoM height [m]
    foot_height: float = 0.08  # swing apex [m] (over unknown rises: README, unknown terrain)
    # Share of the swing spent at the apex (placo's walk_foot_rise_ratio): the foot rises
    # over the first (1 - r) / 2 of the swing and comes down over the last (1 - r) / 2.
    # 0 (the default since the defaults revision): the apex at mid-swing, where the
    # landing starts, and the descent the whole second half, 20 % slower near the ground
    # than placo's 0.2 (the experiment log's fifteenth round) [-]
    foot_rise_ratio: float = 0.0
    feet_spacing: float = 0.237  # lateral distance between the feet [m] (G1 stance)
    foot_length: float = 0.17  # support polygon length [m] (G1 sole contacts)
    foot_width: float = 0.09  # support polygon width [m]
    zmp_margin: float = 0.02  # ZMP kept this far inside the support [m]
    steps_ahead: int = 6  # footsteps planned ahead at each replan [-]
    replan_period: float = 0.5  # time between replans [s]
    max_dx: float = 0.15  # G1 limit: forward step [m]
    max_dy: float = 0.08  # G1 limit: lateral step [m]
    max_dtheta: float = 0.3  # G1 limit: turn per step [rad]
    step_adjust_gain: float = 2.0  # footstep shift per metre of DCM error [-]
    step_adjust_threshold: float = 0.05  # DCM error that triggers a step adjustment [m]
    step_adjust_interval: float = 0.1  # at most one adjustment per this time [s]

    def __post_init__(self) -> None:
        for name in (
            "single_support_duration",
            "com_height",
            "foot_height",
            "feet_spacing",
            "foot_length",
            "foot_width",
            "replan_period",
            "max_dx",
            "max_dy",
            "max_dtheta",
        ):
            check_positive(name, getattr(self, name))
        ratio = self.foot_rise_ratio
        if isinstance(ratio, bool) or not isinstance(ratio, numbers.Real) or not 0.0 <= ratio < 1.0:
            raise InvalidParameterError("foot_rise_ratio", ratio, "in [0, 1)")
        for name in ("single_support_timesteps", "planned_timesteps", "steps_ahead"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise InvalidParameterError(name, value, "an integer >= 1")

    @classmethod
    def with_options(
        cls, *, foot_rise_ratio: float | None = None, single_support: float | None = None
    ) -> GaitParams:
        """The default gait with the command line's gait options.

        Args:
            foot_rise_ratio: ``foot_rise_ratio`` [-]; None: the default.
            single_support: ``single_support_duration`` [s]; None: the default.
        """
        given = {"foot_rise_ratio": foot_rise_ratio, "single_support_duration": single_support}
        return cls(**{name: value for name, value in given.items() if value is not None})

    @property
    def step_duration(self) -> float:
        """One step: single plus double support [s]."""
        return self.single_support_duration * (1.0 + self.double_support_ratio)

    def to_placo(self) -> placo.HumanoidParameters:
        """Placo's ``HumanoidParameters`` for this gait."""
        p = placo.HumanoidParameters()
        p.single_support_duration = self.single_support_duration
        p.single_support_timesteps = int(self.single_support_timesteps)
        p.double_support_ratio = self.double_support_ratio
        p.startend_double_support_ratio = self.startend_double_support_ratio
        p.planned_timesteps = int(self.planned_timesteps)
        p.walk_com_height = self.com_height
        p.walk_foot_height = self.foot_height
        p.walk_foot_rise_ratio = self.foot_rise_ratio
        p.walk_trunk_pitch = 0.0
        p.feet_spacing = self.feet_spacing
        p.foot_length = self.foot_length
        p.foot_width = self.foot_width
        p.zmp_margin = self.zmp_margin
        p.foot_zmp_target_x = 0.0
        p.foot_zmp_target_y = 0.0
        p.walk_max_dx_forward = self.max_dx
        p.walk_max_dx_backward = self.max_dx
        p.walk_max_dy = self.max_dy
        p.walk_max_dtheta = self.max_dtheta
        return p


@dataclass(frozen=True)
class WalkCommand:
    """A walk velocity command, within the G1's limits."""

    vx: float = 0.2  # forward [m/s]
    vy: float = 0.0  # leftward [m/s]
    yaw_rate: float = 0.0  # counter-clockwise [rad/s]

    LIMITS = {"vx": 0.3, "vy": 0.15, "yaw_rate": 0.6}

    def __post_init__(self) -> None:
        for name, limit in self.LIMITS.items():
            value = check_finite(f"{name}", getattr(self, name))
            if abs(value) > limit:
                raise InvalidParameterError(name, value, f"within ±{limit}")

    def step(self, gait: GaitParams) -> tuple[float, float, float]:
        """Displacement of one footstep ``(dx [m], dy [m], dθ [rad])``.

        A step lasts ``gait.step_duration``; a stride is two steps, so ``dx = vx T_step``.
        """
        t = gait.step_duration
        return self.vx * t, self.vy * t, self.yaw_rate * t
