"""The paper's landing protocol: references for the sole, the spring top and the force.

Heights are measured from the actual ground (``z = 0``). The sole starts
``start_height`` above it, hanging from its spring. The *predicted* ground is at
``z_p = -h`` (``h`` = actual minus predicted level, so ``h > 0`` means the foot meets
the ground early). The sole reference descends to ``z_p`` on a cosine profile over
``descent_duration``; after that, the predicted touchdown, ``F_r`` ramps linearly from
0 to ``force_ref_max`` over ``force_ramp_duration``; the spring-top reference follows
from the spring equation (``x2r = x1r + l2 - F_r / K_f``) so that the foot would press
with ``F_r`` on the predicted ground. Landing control starts at the middle of the
reference trajectory (``control_start_fraction`` of ``descent_duration``).

The protocol can represent a ground error ``h`` between two limits. Below
``-start_height`` the predicted ground is above the sole's start. Above
``start_height (1 / r - 1)``, with ``r = (1 - cos(pi control_start_fraction)) / 2`` the share
of the cosine descent done when landing control starts, the sole reference reaches the
actual ground while the sole is still under position control: the foot lands before the
landing controller runs, so the experiment no longer tests it (with the paper's defaults,
``r = 1/2``: ``|h| < 0.10 m``, the paper's tests being ``|h| <= 4 cm``). The control
period is at most :data:`MAX_PERIOD`, and the command delay shorter than the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import (
    InvalidParameterError,
    check_at_most,
    check_finite,
    check_non_negative,
    check_positive,
    check_seed,
)
from pcfs.landing.controllers import DEFAULT_PERIOD
from pcfs.landing.model import FootParams

__all__ = ["MAX_DURATION", "MAX_PERIOD", "LandingScenario"]

#: The longest landing a scenario simulates [s] (the paper's run for 1–3 s).
MAX_DURATION = 60.0
#: The slowest control loop a scenario runs [s]: ten times the paper's 10 ms; a slower one
#: would take at most two samples of the 0.2 s force ramp.
MAX_PERIOD = 0.1


@dataclass(frozen=True)
class LandingScenario:
    """One landing experiment: protocol, sampling and sensing (paper defaults)."""

    h: float = 0.02  # actual minus predicted ground level [m]
    start_height: float = 0.10  # sole above the actual ground at t = 0 [m]
    descent_duration: float = 1.0  # start to predicted touchdown [s]
    force_ramp_duration: float = 0.2  # F_r rise time after predicted touchdown [s]
    force_ref_max: float = 20.0  # F_rmax: final desired force [N]
    duration: float = 3.0  # simulated time [s]
    control_start_fraction: float = 0.5  # landing control starts at this share of the descent [-]
    period: float = DEFAULT_PERIOD  # T: control period [s]
    filter_cutoff: float = 100.0  # cut-off of the first-order force filter [rad/s]
    delay_periods: int = 0  # command delay, whole control periods [-]
    noise_std: float = 0.0  # force-sensor noise, standard deviation [N]
    sensor_rate: float = 1000.0  # rate of the noisy force samples fed to the filter [Hz]
    seed: int = 0  # seed of the sensor noise [-]
    plant_step: float = 1.0e-4  # largest plant integration step [s]
    settle_band: float = 0.4  # |F - F_r| band that counts as settled [N]
    final_window: float = 0.25  # window at the end over which convergence is judged [s]

    def __post_init__(self) -> None:
        check_finite("h [m]", self.h)
        check_positive("start height [m]", self.start_height)
        if self.start_height + self.h <= 0.0:
            raise InvalidParameterError(
                "h [m]",
                self.h,
                f"> -start_height = {-self.start_height} (predicted ground above the foot)",
            )
        check_positive("descent duration [s]", self.descent_duration)
        check_non_negative("force ramp duration [s]", self.force_ramp_duration)
        check_positive("F_rmax [N]", self.force_ref_max)
        check_positive("duration [s]", self.duration)
        check_at_most("duration [s]", self.duration, MAX_DURATION)
        check_seed("noise seed", self.seed)
        fraction = check_finite("control start fraction [-]", self.control_start_fraction)
        if not 0.0 <= fraction <= 1.0:
            raise InvalidParameterError("control start fraction [-]", fraction, "in [0, 1]")
        limit = self.max_ground_error
        if self.h > limit:
            raise InvalidParameterError(
                "h [m]",
                self.h,
                f"<= {limit:.4g} (the sole's reference would reach the actual ground before "
                "landing control starts)",
            )
        check_positive("control period T [s]", self.period)
        check_at_most("control period T [s]", self.period, MAX_PERIOD)
        check_positive("filter cut-off [rad/s]", self.filter_cutoff)
        if int(self.delay_periods) != self.delay_periods or self.delay_periods < 0:
            raise InvalidParameterError("delay [periods]", self.delay_periods, "an integer >= 0")
        if self.delay_periods * self.period >= self.duration:
            raise InvalidParameterError(
                "delay [periods]",
                self.delay_periods,
                f"< duration / period = {self.duration / self.period:g} (no command would arrive)",
            )
        check_non_negative("noise std [N]", self.noise_std)
        check_positive("sensor rate [Hz]", self.sensor_rate)
        check_positive("plant step [s]", self.plant_step)
        check_positive("settle band [N]", self.settle_band)
        check_positive("final window [s]", self.final_window)
        if self.final_window >= self.duration:
            raise InvalidParameterError("final window [s]", self.final_window, "< duration")

    @property
    def max_ground_error(self) -> float:
        """The largest ``h`` the protocol represents [m] (inf: control from the start).

        A larger one has the sole reference reach the actual ground before landing control
        starts.
        """
        share = 0.5 * (1.0 - math.cos(math.pi * self.control_start_fraction))
        return math.inf if share == 0.0 else self.start_height * (1.0 / share - 1.0)

    @property
    def predicted_touchdown_time(self) -> float:
        """Time at which the sole reference reaches the predicted ground [s]."""
        return self.descent_duration

    @property
    def control_start_time(self) -> float:
        """Time at which landing control takes over from position control [s]."""
        return self.control_start_fraction * self.descent_duration

    def sole_ref(self, t: ArrayLike, h: ArrayLike | None = None) -> NDArray[np.float64]:
        """Sole reference ``x1r(t)`` [m]: cosine descent to the predicted ground ``-h``."""
        h = self.h if h is None else h
        tau = np.clip(np.asarray(t, dtype=float) / self.descent_duration, 0.0, 1.0)
        travel = self.start_height + np.asarray(h, dtype=float)
        return self.start_height - travel * 0.5 * (1.0 - np.cos(np.pi * tau))

    def force_ref(self, t: ArrayLike) -> NDArray[np.float64]:
        """Desired force ``F_r(t)`` [N]: 0, then a linear ramp to ``F_rmax``."""
        t_after = np.asarray(t, dtype=float) - self.predicted_touchdown_time
        if self.force_ramp_duration == 0.0:
            share = (t_after >= 0.0).astype(float)
        else:
            share = np.clip(t_after / self.force_ramp_duration, 0.0, 1.0)
        return self.force_ref_max * share

    def spring_top_ref(
        self, t: ArrayLike, foot: FootParams, h: ArrayLike | None = None
    ) -> NDArray[np.float64]:
        """Spring-top reference ``x2r = x1r + l2 - F_r / K_f`` [m] (the spring equation)."""
        return self.sole_ref(t, h) + foot.spring_length - self.force_ref(t) / foot.spring_stiffness

    def static_contact_height(self, foot: FootParams, ground_stiffness: ArrayLike) -> NDArray:
        """Sole height at rest on the actual ground under ``F_rmax + m g`` [m]."""
        return -(self.force_ref_max + foot.weight) / np.asarray(ground_stiffness, dtype=float)
