"""The CoM observer: a LIPM driven by the spring ZMP, corrected by the kinematic CoM.

The estimator's CoM comes from leg kinematics, and its velocity from a filtered finite
difference of it, which carries every jump of the odometry (a toe that slips, a foot that
lands hard). The linear inverted pendulum says how the CoM accelerates, ``c̈ = ω² (c - p)``,
with ``p`` the ZMP the toe springs measure. The observer predicts with it and corrects
with the kinematic CoM ``c`` (horizontal, world frame), once per control period ``T``::

    ĉ⁺ = ĉ + T v̂ + L_c (c - ĉ),    v̂⁺ = v̂ + T ω² (ĉ - p) + L_v (c - ĉ)

Without a ZMP (the feet carry less than the estimator's ``min_load``) it predicts with no
acceleration. The standing balance (:mod:`biped.balance`) uses it always; the walking
stabilizer when :attr:`walking.DcmStabilizer.com_observer` is set, which the biped's
episodes do on PCFS feet (``biped.model.DEFAULT_COM_OBSERVERS``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pcfs.errors import InvalidParameterError, check_non_negative, check_positive

__all__ = [
    "COM_OBSERVERS",
    "WALKING_OBSERVER_GAINS",
    "ComObserver",
    "ComObserverGains",
    "check_com_observer",
]


@dataclass(frozen=True)
class ComObserverGains:
    """Correction gains of :class:`ComObserver`, per control period."""

    position: float = 0.3  # L_c: share of the CoM innovation taken each period [-]
    velocity: float = 6.0  # L_v: velocity correction per metre of innovation [1/s]

    def __post_init__(self) -> None:
        if not 0.0 <= self.position <= 1.0:  # also rejects NaN
            raise InvalidParameterError("observer position gain", self.position, "in [0, 1]")
        check_non_negative("observer velocity gain [1/s]", self.velocity)


#: The gains of the walking stabilizer's observer: measured over the 4 cm random step
#: fields at 5 ms (the README's section "The spring ZMP in the walking stabilizer"); the
#: standing balance's gains (the defaults) lean more on the ZMP and cross fewer fields.
WALKING_OBSERVER_GAINS = ComObserverGains(position=0.6, velocity=20.0)

#: The walking stabilizer's CoM sources by command-line name (``--com-observer``): the
#: estimator's kinematic CoM and velocity (None, the default), or the spring-ZMP observer.
COM_OBSERVERS: dict[str, ComObserverGains | None] = {
    "kinematic": None,
    "zmp": WALKING_OBSERVER_GAINS,
}


def check_com_observer(name: object) -> str:
    """A name of :data:`COM_OBSERVERS`, or :class:`InvalidParameterError` listing them."""
    if not isinstance(name, str) or name not in COM_OBSERVERS:
        raise InvalidParameterError("CoM observer", name, f"one of {', '.join(COM_OBSERVERS)}")
    return name


class ComObserver:
    """Horizontal CoM and CoM velocity from the kinematic CoM and the spring ZMP.

    Args:
        omega: LIPM natural frequency ``sqrt(g / h)`` [1/s].
        dt: Control period ``T`` [s].
        gains: Correction gains.
    """

    def __init__(self, omega: float, dt: float, gains: ComObserverGains = ComObserverGains()):
        self.omega = check_positive("observer omega [1/s]", omega)
        self.dt = check_positive("observer dt [s]", dt)
        self.gains = gains
        self.c_hat = np.zeros(2)  # [m]
        self.v_hat = np.zeros(2)  # [m/s]

    def reset(self, c: NDArray, v: NDArray) -> None:
        """Start from a CoM [m] and a CoM velocity [m/s] (horizontal; more is ignored)."""
        self.c_hat = np.array(c[:2], dtype=float)
        self.v_hat = np.array(v[:2], dtype=float)

    def update(self, c: NDArray, zmp: NDArray | None) -> tuple[NDArray, NDArray]:
        """Fold in one period's kinematic CoM and spring ZMP (or None) [m].

        Returns:
            The observed horizontal CoM [m] and CoM velocity [m/s].
        """
        g = self.gains
        innovation = np.asarray(c[:2], dtype=float) - self.c_hat
        if zmp is None:
            acceleration = np.zeros(2)
        else:
            acceleration = self.omega**2 * (self.c_hat - np.asarray(zmp[:2], dtype=float))
        self.c_hat = self.c_hat + self.dt * self.v_hat + g.position * innovation
        self.v_hat = self.v_hat + self.dt * acceleration + g.velocity * innovation
        return self.c_hat, self.v_hat
