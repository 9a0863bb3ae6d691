"""Landing controllers behind one small interface.

Every controller maps the measured (filtered) spring force to the spring-top command once
per control period ``T``::

    x2 = controller.command(force, force_ref, x2_ref)

It works elementwise on NumPy arrays, so the same object drives one foot, a batch of
simulated landings, or a swing foot of the walking stack. ``reset(shape)`` clears its memory.

Implemented laws (``e = F - F_r`` [N], ``q_k = q_{k-1} + T e_k``):

* ``pi``         ``x2 = x2r + K_P e + K_I q``                          (the paper's proposal)
* ``pid``        ``x2 = x2r + K_P e + K_I q + K_D (e_k - e_{k-1}) / T`` (the paper's warning)
* ``position``   ``x2 = x2r``                                           (rigid position control)
* ``compliance`` ``x2 = x2r + (F - F_r) / K_c``                         (no integral)
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import (
    InvalidParameterError,
    UnknownControllerError,
    check_non_negative,
    check_positive,
)

__all__ = [
    "CONTROLLERS",
    "DEFAULT_GAINS",
    "DEFAULT_PERIOD",
    "ComplianceController",
    "LandingController",
    "LandingGains",
    "PIController",
    "PIDController",
    "PositionController",
    "make_controller",
]

#: Default control period of the paper [s].
DEFAULT_PERIOD = 0.010


@dataclass(frozen=True)
class LandingGains:
    """Gains of the landing force controllers.

    The defaults are justified in the README ("Default gains") from :mod:`pcfs.stability`:
    ``K_f K_P = 0.1`` and ``K_f K_I T = 0.25`` at ``T = 10 ms`` (paper's ``K_f``) keep
    the sampled loop stable on every ground of the 50x50 grid with margin, while ``K_I``
    is large enough to follow the reference descent after an early touchdown.
    """

    kp: float = 2.0e-5  # K_P: proportional gain [m/N]
    ki: float = 5.0e-3  # K_I: integral gain [m/(N s)]
    kd: float = 1.0e-6  # K_D: derivative gain, PID only [m s/N]
    kc: float = 2.0e4  # K_c: compliance stiffness, compliance only [N/m]

    def __post_init__(self) -> None:
        check_non_negative("gain kp [m/N]", self.kp)
        check_non_negative("gain ki [m/(N s)]", self.ki)
        check_non_negative("gain kd [m s/N]", self.kd)
        check_positive("compliance stiffness kc [N/m]", self.kc)


DEFAULT_GAINS = LandingGains()


class LandingController(ABC):
    """A sampled landing controller: spring force in, spring-top position out.

    Args:
        period: Control period T [s].
    """

    name: str = ""

    def __init__(self, period: float = DEFAULT_PERIOD) -> None:
        self.period = check_positive("control period T [s]", period)
        self.reset()

    def reset(self, shape: tuple[int, ...] = ()) -> None:  # noqa: B027 - optional hook
        """Clear the controller's memory for a batch of the given ``shape``."""

    @abstractmethod
    def command(
        self, force: ArrayLike, force_ref: ArrayLike, x2_ref: ArrayLike
    ) -> NDArray[np.float64]:
        """Spring-top command for this control period.

        Args:
            force: Measured (filtered) spring force F [N], compression positive.
            force_ref: Desired force F_r [N].
            x2_ref: Desired spring-top position x2r [m].

        Returns:
            Spring-top command x2 [m].
        """


class PositionController(LandingController):
    """No force feedback: ``x2 = x2r`` (a rigid position-controlled foot)."""

    name = "position"

    def command(self, force, force_ref, x2_ref):  # noqa: D102 - see base class
        return np.asarray(x2_ref, dtype=float) + 0.0 * np.asarray(force)


class ComplianceController(LandingController):
    """Reaction-force feedback without integral: ``x2 = x2r + (F - F_r) / K_c``.

    Args:
        kc: Compliance stiffness K_c [N/m]; the foot gives way 1/K_c metres per newton.
        period: Control period T [s].
    """

    name = "compliance"

    def __init__(self, kc: float = DEFAULT_GAINS.kc, period: float = DEFAULT_PERIOD) -> None:
        self.kc = check_positive("compliance stiffness kc [N/m]", kc)
        super().__init__(period)

    def command(self, force, force_ref, x2_ref):  # noqa: D102 - see base class
        error = np.asarray(force, dtype=float) - np.asarray(force_ref, dtype=float)
        return np.asarray(x2_ref, dtype=float) + error / self.kc


class PIDController(LandingController):
    """PI force control with a desired foot position, plus an optional derivative term.

    ``x2 = x2r + K_P e + K_I q + K_D (e_k - e_{k-1}) / T`` with ``e = F - F_r`` and the
    integral ``q_k = q_{k-1} + T e_k``. Too much force lifts the spring top, too little
    lowers it, so before touchdown the integral keeps reaching for the ground.

    Args:
        kp: Proportional gain K_P [m/N].
        ki: Integral gain K_I [m/(N s)].
        kd: Derivative gain K_D [m s/N].
        period: Control period T [s].
        integral_limit: Bound on ``|K_I q|`` [m], the reach limit of the integral
            (``inf``: unbounded, as in the paper).
    """

    name = "pid"

    def __init__(
        self,
        kp: float = DEFAULT_GAINS.kp,
        ki: float = DEFAULT_GAINS.ki,
        kd: float = DEFAULT_GAINS.kd,
        period: float = DEFAULT_PERIOD,
        integral_limit: float = np.inf,
    ) -> None:
        self.kp = check_non_negative("gain kp [m/N]", kp)
        self.ki = check_non_negative("gain ki [m/(N s)]", ki)
        self.kd = check_non_negative("gain kd [m s/N]", kd)
        if not integral_limit > 0.0:  # also rejects NaN; inf is allowed (no limit)
            raise InvalidParameterError("integral reach limit [m]", integral_limit, "> 0")
        self.integral_limit = float(integral_limit)
        super().__init__(period)

    def reset(self, shape: tuple[int, ...] = ()) -> None:
        """Zero the integral and forget the previous error."""
        self.integral = np.zeros(shape)  # q [N s]
        self._previous_error: NDArray[np.float64] | None = None

    @property
    def offset(self) -> NDArray[np.float64]:
        """Integral contribution ``K_I q`` to the spring-top command [m]."""
        return self.ki * self.integral

    def command(self, force, force_ref, x2_ref):  # noqa: D102 - see base class
        error = np.asarray(force, dtype=float) - np.asarray(force_ref, dtype=float)
        self.integral = self.integral + self.period * error
        if np.isfinite(self.integral_limit) and self.ki > 0.0:
            bound = self.integral_limit / self.ki
            self.integral = np.clip(self.integral, -bound, bound)
        previous = error if self._previous_error is None else self._previous_error
        self._previous_error = error
        derivative = (error - previous) / self.period
        return (
            np.asarray(x2_ref, dtype=float)
            + self.kp * error
            + self.ki * self.integral
            + self.kd * derivative
        )


class PIController(PIDController):
    """The paper's PI force controller with a desired foot position (``K_D = 0``).

    ``x2 = x2r + K_P (F - F_r) + K_I ∫(F - F_r) dt``.
    """

    name = "pi"

    def __init__(
        self,
        kp: float = DEFAULT_GAINS.kp,
        ki: float = DEFAULT_GAINS.ki,
        period: float = DEFAULT_PERIOD,
        integral_limit: float = np.inf,
    ) -> None:
        super().__init__(kp=kp, ki=ki, kd=0.0, period=period, integral_limit=integral_limit)


#: Registered controllers, by command-line name.
CONTROLLERS: dict[str, type[LandingController]] = {
    cls.name: cls for cls in (PIController, PIDController, PositionController, ComplianceController)
}


def make_controller(
    name: str,
    gains: LandingGains = DEFAULT_GAINS,
    period: float = DEFAULT_PERIOD,
    integral_limit: float = np.inf,
) -> LandingController:
    """Build a registered controller from its name and a gain set.

    Args:
        name: One of :data:`CONTROLLERS`.
        gains: The gains.
        period: Control period T [s].
        integral_limit: Reach limit ``|K_I q|`` of the integral (``pi``, ``pid``) [m].

    Raises:
        UnknownControllerError: ``name`` is not one of :data:`CONTROLLERS`.
    """
    if name == "pi":
        return PIController(kp=gains.kp, ki=gains.ki, period=period, integral_limit=integral_limit)
    if name == "pid":
        return PIDController(
            kp=gains.kp, ki=gains.ki, kd=gains.kd, period=period, integral_limit=integral_limit
        )
    if name == "position":
        return PositionController(period=period)
    if name == "compliance":
        return ComplianceController(kc=gains.kc, period=period)
    raise UnknownControllerError(name, CONTROLLERS)
