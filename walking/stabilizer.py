"""The walking stabilizer: DCM feedback on the commanded CoM.

With stiff position servos and PCFS springs under the soles, the robot follows a CoM
command only approximately; the divergent component of motion ``ξ = c + ċ / ω`` measured
by the estimator (IMU orientation, leg kinematics from the loaded feet, spring ZMP in the
estimate) is driven back to the plan's by moving the commanded CoM against the error::

    c_cmd = c_plan - K_ξ (ξ - ξ_plan),   |c_cmd - c_plan| <= max_offset

``c`` and ``ċ`` are the estimator's (leg kinematics, and a filtered finite difference of
them) unless ``com_observer`` is set: then they come from a LIPM observer driven by the
ZMP that the toe springs measure (:class:`walking.observer.ComObserver`), as the standing
balance's do. This class's default is the former, since it knows no feet; the biped's
episodes and command line choose the latter on PCFS feet
(``biped.model.DEFAULT_COM_OBSERVERS``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pcfs.errors import InvalidParameterError, check_non_negative, check_positive
from walking.observer import COM_OBSERVERS, ComObserverGains, check_com_observer

__all__ = ["DcmStabilizer"]


@dataclass(frozen=True)
class DcmStabilizer:
    """DCM feedback gain and bound, and where the CoM and its velocity come from."""

    gain: float = 1.0  # K_ξ [-]
    max_offset: float = 0.05  # [m]
    # None: the estimator's kinematic CoM and velocity; gains: the spring-ZMP observer's.
    com_observer: ComObserverGains | None = None

    @classmethod
    def with_com_observer(cls, name: str) -> DcmStabilizer:
        """The default stabilizer with the CoM source named ``name`` (``--com-observer``).

        Raises:
            InvalidParameterError: ``name`` is not one of :data:`walking.COM_OBSERVERS`.
        """
        return cls(com_observer=COM_OBSERVERS[check_com_observer(name)])

    def __post_init__(self) -> None:
        check_non_negative("stabilizer gain", self.gain)
        check_positive("stabilizer max offset [m]", self.max_offset)
        if self.com_observer is not None and not isinstance(self.com_observer, ComObserverGains):
            raise InvalidParameterError(
                "stabilizer com_observer", self.com_observer, "ComObserverGains or None"
            )

    def com_command(
        self, c_plan: NDArray, v_plan: NDArray, c: NDArray, v: NDArray, omega: float
    ) -> NDArray:
        """Commanded CoM [m] from the planned and estimated CoM positions and velocities."""
        error = (c[:2] + v[:2] / omega) - (c_plan[:2] + v_plan[:2] / omega)
        offset = -self.gain * error
        norm = float(np.linalg.norm(offset))
        if norm > self.max_offset:
            offset *= self.max_offset / norm
        command = np.array(c_plan, dtype=float)
        command[:2] += offset
        return command
