"""The plan's clock ``τ``: it follows the control time but waits for a landing foot.

``τ`` advances by one control period a step, except at a planned touchdown whose
landing foot has not found the ground yet: there it holds (up to
``LandingParams.max_wait``), so that the plan's weight transfer waits for the foot
(:mod:`walking.landing`). The clock also measures the progress through the current
support, which the swing foot's references follow.
"""

from __future__ import annotations

import math

from walking.landing import FootLanding, LandingParams
from walking.planner import WalkPlanner

__all__ = ["PlanClock"]


class PlanClock:
    """The plan's clock over a planner's trajectory.

    Args:
        planner: The planner whose trajectory the clock runs along.
        params: The landing phase's parameters (``enabled``, ``max_wait``).
        dt: Control period [s].

    Attributes:
        tau: The plan's time ``τ`` [s].
        last_wait: The ``τ`` at which the clock last waited for a landing [s].
    """

    def __init__(self, planner: WalkPlanner, params: LandingParams, dt: float) -> None:
        self.planner, self.params, self.dt = planner, params, dt
        self.tau = 0.0
        self.last_wait = -math.inf
        # The current support ("both" or a side) and the τ it started at [s].
        self._part: tuple[str, float] | None = None

    def start(self, t: float) -> None:
        """Start the clock at ``t`` [s] (the plan starts there)."""
        self.tau = t
        self._part = None

    def advance(self, landing: FootLanding | None) -> None:
        """τ += dt, unless the landing foot has not found the ground at its planned touchdown.

        Args:
            landing: The landing under way, if any (its record's ``waited`` grows while
                the clock waits for it).
        """
        if landing is not None and self.params.enabled:
            # Touchdown (and the weight transfer after it) waits for the foot to find the
            # ground.
            hold = self.at_touchdown() and not landing.supporting
            if hold and landing.record.waited < self.params.max_wait:
                landing.record.waited += self.dt
                self.last_wait = self.tau
                return
        self.tau += self.dt

    def at_touchdown(self) -> bool:
        """τ is the last of a single support: the clock's next step enters the double one."""
        traj = self.planner.trajectory
        return not traj.support_is_both(self.tau) and traj.support_is_both(self.tau + self.dt)

    def past_touchdown(self, support: str) -> bool:
        """The plan's clock has reached the landing's planned touchdown.

        In double support, or at the last τ of the single support (:meth:`at_touchdown`).
        That τ is where the clock holds while it waits for the landing
        (:meth:`advance`), so the waiting foot searches for the ground. It is the
        part's end or, since placo's part times carry rounding (2.0399999 for 2.04), one
        control period short of it; compared with the end (``τ + T/2 >= end``), a clock
        waiting there never reached the touchdown, ``F_r`` stayed at zero and the waiting
        foot followed its reference in the air.

        Args:
            support: The plan's support now (``left``, ``right`` or ``both``).
        """
        return support == "both" or self.at_touchdown()

    def progress(self, support: str) -> tuple[float, float]:
        """Progress through the current support [-] and the τ at which it ends [s].

        ``(τ - t_start) / (t_end - t_start)`` from the τ at which the support began: a
        replan (a step adjustment mid-swing) starts a new placo part at the τ of the
        replan, but the swing goes on from where it lifted off. Measured from the new part
        instead, the progress fell back to 0, and with it the swing foot's height and
        tilt references jumped back to the lift-off's for one part.

        Args:
            support: The plan's support now (``left``, ``right`` or ``both``).
        """
        traj = self.planner.trajectory
        if self._part is None or self._part[0] != support:
            self._part = (support, float(traj.get_part_t_start(self.tau)))
        t0, t1 = self._part[1], float(traj.get_part_t_end(self.tau))
        return (self.tau - t0) / max(t1 - t0, 1e-9), t1
