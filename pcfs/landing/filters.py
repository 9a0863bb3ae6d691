"""The force filter of the landing loop."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pcfs.errors import check_positive

__all__ = ["LowPassFilter"]


class LowPassFilter:
    """First-order low-pass filter ``y' = ω_c (u - y)``, discretised exactly for a held input.

    ``y_{k+1} = y_k + (1 - exp(-ω_c dt)) (u_k - y_k)``: the analog filter in front of the
    sampler, run at the physics rate.

    Args:
        cutoff: Cut-off ω_c [rad/s].
        dt: Update step [s].
        initial: Initial output (scalar or array).
    """

    def __init__(self, cutoff: float, dt: float, initial: ArrayLike = 0.0) -> None:
        self.cutoff = check_positive("filter cut-off [rad/s]", cutoff)
        self.dt = check_positive("filter step [s]", dt)
        self.alpha = 1.0 - math.exp(-self.cutoff * self.dt)
        self.output: NDArray[np.float64] = np.asarray(initial, dtype=float).copy()

    def update(self, value: ArrayLike) -> NDArray[np.float64]:
        """Feed one input sample; return the new output."""
        self.output = self.output + self.alpha * (np.asarray(value, dtype=float) - self.output)
        return self.output
