"""The 1-DOF PCFS landing model: foot parameters, ground, spring and ground forces.

Symbols follow the landing model of the PCFS landing-control paper (International Journal
of Advanced Robotic Systems, doi:10.5772/7238)::

    F      = K_f (l2 - (x2 - x1))                       spring force, compression > 0  [N]
    m x1'' = G - F - m g                                 sole dynamics                  [N]
    G      = max(0, K_g (z_g - x1) - C_g x1')  if x1 < z_g, else 0                      [N]

``x1`` is the sole height, ``x2`` the top of the foot spring (the control input) and ``z_g``
the actual ground level. The ground is unilateral: it pushes, never pulls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import check_finite, check_non_negative, check_positive

__all__ = [
    "DEFAULT_GROUND",
    "FootParams",
    "GroundParams",
    "ground_force",
    "spring_force",
]


@dataclass(frozen=True)
class FootParams:
    """Parameters of the 1-DOF foot (the paper's Fig. 3 model).

    Defaults are the paper's: 0.35 kg sole, 5000 N/m foot spring.
    """

    mass: float = 0.35  # m: sole mass [kg]
    spring_stiffness: float = 5000.0  # K_f: foot spring stiffness [N/m]
    spring_length: float = 0.05  # l2: natural length of the foot spring [m]
    gravity: float = 9.81  # g: gravitational acceleration [m/s^2]

    def __post_init__(self) -> None:
        check_positive("foot mass [kg]", self.mass)
        check_positive("foot spring stiffness K_f [N/m]", self.spring_stiffness)
        check_positive("foot spring length l2 [m]", self.spring_length)
        check_non_negative("gravity [m/s^2]", self.gravity)

    @property
    def weight(self) -> float:
        """Weight of the sole, ``m g`` [N]."""
        return self.mass * self.gravity


@dataclass(frozen=True)
class GroundParams:
    """Virtual ground: a unilateral spring-damper, unknown to the controller."""

    stiffness: float  # K_g [N/m]
    damping: float  # C_g [N s/m]
    height: float = 0.0  # z_g: actual ground level [m]

    def __post_init__(self) -> None:
        check_positive("ground stiffness K_g [N/m]", self.stiffness)
        check_non_negative("ground damping C_g [N s/m]", self.damping)
        check_finite("ground height [m]", self.height)


#: Default ground of the landing scenario: firm, slightly damped ground (rubber on
#: concrete). The sole's own contact mode, sqrt(K_g/m) = 378 rad/s at 0.35 kg, lies well
#: above the 100 rad/s force filter, damped at zeta = C_g / (2 sqrt(K_g m)) = 0.38.
DEFAULT_GROUND = GroundParams(stiffness=5.0e4, damping=100.0)


def spring_force(x1: ArrayLike, x2: ArrayLike, foot: FootParams) -> NDArray[np.float64]:
    """Foot spring force ``F = K_f (l2 - (x2 - x1))`` [N], compression positive.

    Args:
        x1: Sole height [m].
        x2: Spring-top height [m].
        foot: Foot parameters.
    """
    return foot.spring_stiffness * (foot.spring_length - (np.asarray(x2) - np.asarray(x1)))


def ground_force(
    x1: ArrayLike,
    v1: ArrayLike,
    stiffness: ArrayLike,
    damping: ArrayLike,
    height: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Unilateral ground reaction ``max(0, K_g (z_g - x1) - C_g v1)`` in contact [N].

    Args:
        x1: Sole height [m].
        v1: Sole vertical velocity [m/s].
        stiffness: Ground stiffness K_g [N/m].
        damping: Ground damping C_g [N s/m].
        height: Ground level z_g [m].
    """
    x1 = np.asarray(x1, dtype=float)
    penetration = np.asarray(height) - x1
    force = np.asarray(stiffness) * penetration - np.asarray(damping) * np.asarray(v1)
    return np.where(penetration > 0.0, np.maximum(force, 0.0), 0.0)
