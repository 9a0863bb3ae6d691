"""The landing phase: each swing foot finds the ground under PCFS force control.

The plan (placo) believes the ground is where the feet last felt it. From the middle of
each swing (the paper's rule: the foot cannot touch before the middle point of its
reference trajectory, and the springs read non-zero in the air only from their own
weight), the swing foot's vertical target is handed to a controller of
:mod:`pcfs.landing`::

    x2 = x2r + K_P (F - F_r) + K_I ∫(F - F_r) dt       (the ``pi`` controller)

* ``x2r``: the planned height of the foot, ending at the predicted ground (the height the
  stance foot felt);
* ``F``: the foot's load from its four toe springs (:class:`biped.estimation`), low-pass
  filtered at ``filter_cutoff``;
* ``F_r``: zero before the planned touchdown; after it, while the foot has not touched,
  ``search_force`` (the integral reaches down at ``K_I search_force``); once touched,
  ``contact_force``, then the foot's planned share of the weight ``m g s`` over the double
  support (``s`` from 0 to 1). Each level along a ``force_ramp_time`` ramp.

An early touchdown (ground higher) makes ``F > F_r``: the foot stops and lifts back to keep
the force on its reference. A late one (ground lower) leaves ``F = 0 < F_r``: the integral
keeps lowering the foot, down to ``reach_limit``. The plan's clock waits at the planned
touchdown until the foot has found the ground (``F`` above its reference less
``converge_tolerance`` for ``converge_time``), at most ``max_wait``: weight transfer and
the next step wait for the landing. Then (once the foot has also conformed, below) its
height is frozen and the plan moves the weight onto it by position. The force has
*converged* (the landing's convergence time, a figure of the walk) once
``|F - F_r| < converge_tolerance`` for ``converge_time`` on a reference of at least
``contact_force``; over the double support ``F_r`` climbs at the weight's rate, and the
force rarely settles within the tolerance before the foot's height is frozen.

What the foot felt is the terrain estimate, toe by toe (the controller's ``felt_toes``):
in double support the landing toes are measured against the stance toes' felt heights in
the same kinematic snapshot, so the odometry's drift cancels. A landing is recorded with
what its foot feels as its single support starts: those toes, with any that slid since or
began to bear felt through them (:class:`LandingRecord`). The next swing foot is planned
to land at the stance foot's felt height, and the CoM height follows it.

A blind walker cannot choose where its feet meet a step edge: with 0.1 m steps and a
0.17 m sole, some foot straddles every edge, its front (or rear) toes on one level and the
others in the air. After touchdown the landing foot's ankle servos therefore go compliant
(``ankle_compliance`` times their stiffness, as a G1 motor command allows): the load on
the toes that touched turns the foot until all four share it, on an edge or a slope, the
way the paper's foot conforms passively. When the foot becomes the stance foot its
orientation as it conformed is taken as its stance orientation, the ankle stiffens around
it, and the tilt is unwound during the foot's next swing.

A toe resting on an edge can slip off it during the stance: the foot turns, and the stiff
leg and the trunk turn with it. Once all four toes bear again, the stance foot's measured
orientation is the ground's, and the held tilt follows it (``retilt_threshold``,
``retilt_time_constant``), so that the whole-body IK stands the trunk up again; while a
front and a rear toe bear, its pitch follows.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from pcfs.errors import InvalidParameterError, check_finite, check_non_negative, check_positive
from pcfs.landing import LandingController, LandingGains, LowPassFilter, make_controller

__all__ = [
    "DEFAULT_TOUCHDOWN_RATE",
    "LANDING_MODES",
    "FootLanding",
    "LandingParams",
    "LandingRecord",
]

#: ``--landing`` choices: the three force controllers, and ``off`` (the flat-ground walk).
LANDING_MODES = ("pi", "pid", "compliance", "off")
#: The touchdown rate of the landings that plan (``LandingParams.touchdown_rate``) [m/s].
DEFAULT_TOUCHDOWN_RATE = 0.1


@dataclass(frozen=True)
class LandingParams:
    """The landing phase of the walk (SI units).

    The gains are the paper's law sized for the robot's foot: the four toe springs
    (4 x 1e5 N/m) in series with the servoed leg make a contact stiffness of the order of
    1e5 N/m, twenty times the paper's K_f, so K_P and K_I are scaled down from
    :class:`pcfs.landing.LandingGains` to keep the sampled loop's gains
    ``K K_P`` and ``K K_I T`` in the same stable range (see the README's landing section).
    """

    mode: str = "pi"  # one of LANDING_MODES
    kp: float = 1.0e-6  # K_P [m/N]
    ki: float = 1.0e-3  # K_I [m/(N s)]
    kd: float = 1.0e-7  # K_D, pid only [m s/N]
    kc: float = 2.0e5  # K_c, compliance only [N/m]
    start_fraction: float = 0.5  # swing fraction where force control starts [-]
    # F_r after touchdown, before the weight transfer; the foot has found the ground at
    # contact_force - converge_tolerance (50 N since the defaults revision, found at 30 N:
    # the experiment log's seventeenth round; 60 N before) [N]
    contact_force: float = 50.0
    search_force: float = 250.0  # F_r after the planned touchdown, before touchdown [N]
    force_ramp_time: float = 0.05  # F_r ramp from 0 to contact_force [s]
    reach_limit: float = 0.07  # largest |integral offset| [m]
    filter_cutoff: float = 100.0  # force low-pass filter [rad/s] (paper)
    touch_force: float = 20.0  # filtered load that counts as touchdown [N]
    converge_tolerance: float = 20.0  # |F - F_r| for convergence [N]
    converge_time: float = 0.02  # within tolerance this long [s]
    max_wait: float = 0.6  # longest wait of the plan for a landing [s]
    com_height_time_constant: float = 0.3  # CoM height following the felt ground [s]
    adjust_hold: float = 0.3  # no capture-point step adjustment this long after a wait [s]
    ankle_compliance: float = 0.015  # ankle servo stiffness scale after touchdown [-]
    conform_time: float = 0.15  # longest wait for all four toes to touch [s]
    max_tilt: float = 0.35  # largest stance foot tilt from the plan [rad]
    refeel_force: float = 5.0  # a support toe below this load is felt anew when it bears [N]
    # ... once it has been below it for longer than this (0: at once). 20 ms: a bounce of
    # up to four 5 ms control periods keeps its felt toes, and the foot's offset then
    # re-anchors the odometry (the -4 cm course's worst felt toe 6.7 mm at 0, 0.8 mm) [s]
    refeel_delay: float = 0.02
    slip_tolerance: float = 0.003  # a support toe this far off its foot's offset is re-felt [m]
    # A support foot that lost all its felt toes (it bounced clear of the ground) and bears
    # again with a lone toe within this distance of where that toe last bore, in x and in
    # y of the odometry's frame, takes that toe's felt height back; 0: never re-land [m]
    reland_tolerance: float = 0.012
    # ... when the lone toe is also within this of that point in height: the odometry's
    # drift through the flight (up to 10 mm when the foot pivoted on a corner) [m]
    reland_drift: float = 0.012
    # Two or more toes that re-land together with the same height change (within
    # slip_tolerance): within this of where they bore in x and in y, ... [m]
    reland_pair_tolerance: float = 0.025
    # ... and this in height (the drift of a flight reaches 14 mm in height, 20 mm in x) [m]
    reland_pair_drift: float = 0.02
    retilt_threshold: float = 0.03  # stance foot tilt error that re-takes its tilt [rad]
    retilt_time_constant: float = 0.03  # stance tilt following the measured one [s]
    roll_weight: float = 10.0  # a partly landed foot's roll against its pitch [-]
    # The swing foot's predicted ground and the CoM height follow the stance foot's
    # command (``stance_depth`` above it) instead of its felt height: the body stands where
    # the landed foot's frozen command puts it, which the felt ground does not say. None:
    # the mode's default, on for the landings that plan and off for ``off`` (the defaults
    # revision; before it, off for every mode). The landing log's ``predicted_height``
    # stays the felt ground under the stance foot either way.
    stance_reference: bool | None = None
    # ... how far a landed foot's frozen command sits below its felt ground on flat ground,
    # with the default gains (measured: 3.3 to 4.1 mm over nine flat steps) [m]
    stance_depth: float = 0.0036
    # After touchdown the planned height x2r comes down at most this fast. Against a
    # reference still descending at v the integral holds the force v / K_I above F_r
    # (a foot meeting an unknown step up in its descent: 0.5-0.7 m/s, 500-700 N); at
    # this rate at most rate / K_I (0.1 m/s: 100 N). inf: as planned. None: the mode's
    # default, DEFAULT_TOUCHDOWN_RATE for the landings that plan and inf for ``off`` (the
    # defaults revision; before it, inf: the experiment log's fourteenth round) [m/s]
    touchdown_rate: float | None = None

    def __post_init__(self) -> None:
        if self.mode not in LANDING_MODES:
            raise InvalidParameterError("landing", self.mode, f"one of {', '.join(LANDING_MODES)}")
        set_ = object.__setattr__  # frozen: the mode's defaults resolved once, here
        if self.stance_reference is None:
            set_(self, "stance_reference", self.enabled)
        if self.touchdown_rate is None:
            set_(self, "touchdown_rate", DEFAULT_TOUCHDOWN_RATE if self.enabled else math.inf)
        for name in (
            "kp",
            "ki",
            "kd",
            "max_wait",
            "force_ramp_time",
            "max_tilt",
            "adjust_hold",
            "retilt_threshold",
            "refeel_force",
            "refeel_delay",
            "slip_tolerance",
            "reland_tolerance",
            "reland_drift",
            "reland_pair_tolerance",
            "reland_pair_drift",
        ):
            check_non_negative(name, getattr(self, name))
        for name in (
            "kc",
            "contact_force",
            "search_force",
            "reach_limit",
            "filter_cutoff",
            "touch_force",
            "converge_tolerance",
            "converge_time",
            "com_height_time_constant",
            "ankle_compliance",
            "conform_time",
            "retilt_time_constant",
            "roll_weight",
        ):
            check_positive(name, getattr(self, name))
        if not self.contact_force > self.converge_tolerance:
            # A foot has found the ground at contact_force - converge_tolerance: at zero or
            # below, any touch (or none) would count.
            raise InvalidParameterError(
                "contact_force [N]",
                self.contact_force,
                f"> converge_tolerance ({self.converge_tolerance:g} N)",
            )
        rate = self.touchdown_rate
        if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not rate > 0:
            raise InvalidParameterError("touchdown_rate [m/s]", rate, "> 0 (inf: not limited)")
        if not self.enabled and rate != math.inf:
            raise InvalidParameterError(
                "touchdown_rate [m/s]", rate, "inf with landing off (it plans no landing)"
            )
        if not isinstance(self.stance_reference, bool):
            raise InvalidParameterError("stance_reference", self.stance_reference, "True or False")
        if self.stance_reference and not self.enabled:
            raise InvalidParameterError(
                "stance_reference", True, "False with landing off (it plans no landing)"
            )
        depth = self.stance_depth
        if isinstance(depth, bool) or not isinstance(depth, numbers.Real):
            raise InvalidParameterError("stance_depth [m]", depth, "a real number")
        if not abs(check_finite("stance_depth [m]", depth)) <= 0.05:
            raise InvalidParameterError("stance_depth [m]", depth, "in [-0.05, 0.05]")
        if not 0.0 < self.start_fraction < 1.0:
            raise InvalidParameterError("landing start fraction", self.start_fraction, "in (0, 1)")

    @classmethod
    def with_options(
        cls,
        mode: str,
        *,
        stance_reference: bool | None = None,
        touchdown_rate: float | None = None,
        contact_force: float | None = None,
    ) -> LandingParams:
        """The landing of ``mode`` with the command line's landing options.

        Args:
            mode: One of :data:`LANDING_MODES`.
            stance_reference: ``stance_reference``; None: the mode's default (on for the
                landings that plan, off for ``off``).
            touchdown_rate: ``touchdown_rate`` [m/s]; None: the mode's default
                (:data:`DEFAULT_TOUCHDOWN_RATE` for the landings that plan, inf for
                ``off``); inf: not limited.
            contact_force: ``contact_force`` [N]; None: the default.
        """
        given = {"contact_force": contact_force}
        return cls(
            mode=mode,
            stance_reference=stance_reference,
            touchdown_rate=touchdown_rate,
            **{name: value for name, value in given.items() if value is not None},
        )

    @property
    def enabled(self) -> bool:
        """Force control, felt heights and waiting are on (every mode but ``off``)."""
        return self.mode != "off"

    def make_controller(self, period: float) -> LandingController:
        """The :mod:`pcfs.landing` controller of this mode (``off``: position control)."""
        gains = LandingGains(kp=self.kp, ki=self.ki, kd=self.kd, kc=self.kc)
        name = "position" if self.mode == "off" else self.mode
        return make_controller(name, gains, period, integral_limit=self.reach_limit)


@dataclass
class LandingRecord:
    """One landing as the controller lived it (world frame, SI units)."""

    side: str
    start_time: float  # force control switched on [s]
    # The plan's touchdown in simulation time [s]: predicted when the landing starts, then
    # the time the plan's clock reached it (a wait for the landing starts there).
    planned_touchdown_time: float
    predicted_height: float  # ground height the plan expected [m]
    touchdown_time: float | None = None  # filtered load above touch_force [s]
    converged_time: float | None = None  # [s]
    # Load-weighted height of the felt toes as the foot's single support starts [m].
    felt_height: float | None = None
    # (4,) felt ground under each toe then (its foot's, once felt that period), NaN:
    # unfelt [m].
    felt_toes: np.ndarray | None = None
    p_world_foot: np.ndarray | None = None  # (3,) foot contact centroid when it landed [m]
    waited: float = 0.0  # the plan's clock held for this landing [s]
    trace: dict[str, list[float]] = field(
        default_factory=lambda: {"t": [], "force": [], "force_ref": [], "x2": [], "x2_ref": []},
        repr=False,
    )

    @property
    def convergence_time(self) -> float | None:
        """From touchdown to force convergence [s]."""
        if self.touchdown_time is None or self.converged_time is None:
            return None
        return self.converged_time - self.touchdown_time


class FootLanding:
    """The landing of one swing foot: filter, controller, touchdown and convergence.

    Args:
        params: Landing parameters.
        period: Control period [s].
        record: The record to fill.
        initial_force: Load read when the landing starts [N] (filter initial state).
    """

    def __init__(
        self,
        params: LandingParams,
        period: float,
        record: LandingRecord,
        initial_force: float = 0.0,
    ) -> None:
        self.params = params
        self.period = period
        self.record = record
        self.controller = params.make_controller(period)
        self.controller.reset(())
        self.filter = LowPassFilter(params.filter_cutoff, period, initial_force)
        self._since_td_plan: float | None = None  # time since the planned touchdown [s]
        self._within = 0.0
        self._supporting = 0.0
        self._error: float | None = None
        self._x2_ref: float | None = None  # the reference of the last period [m]
        self.x2 = math.nan

    @property
    def converged(self) -> bool:
        """The force has converged on its reference."""
        return self.record.converged_time is not None

    @property
    def supporting(self) -> bool:
        """The foot has found the ground: its force has reached its reference.

        Within the tolerance, for ``converge_time``. The plan waits for this, not for an
        excess of force to be shed: a foot that lands early and hard already carries the
        robot.
        """
        return self._supporting >= self.params.converge_time - 1e-12

    def force_reference(self, share: float, weight: float) -> float:
        """The force reference ``F_r`` [N].

        Zero before the planned touchdown; then, while the foot has not touched,
        ``search_force`` (the integral reaches down at ``K_I search_force``); once touched,
        ``contact_force``, then the planned weight share ``m g s``. Each level is reached
        along a ``force_ramp_time`` ramp.
        """
        if self._since_td_plan is None:
            return 0.0
        p = self.params
        ramp = 1.0 if p.force_ramp_time <= 0 else min(1.0, self._since_td_plan / p.force_ramp_time)
        if self.record.touchdown_time is None:
            return p.search_force * ramp
        return max(p.contact_force * ramp, weight * share)

    def step(
        self,
        t: float,
        force: float,
        x2_ref: float,
        past_touchdown: bool,
        share: float,
        weight: float,
    ) -> float:
        """One control period; returns the foot's height command x2 [m].

        Args:
            t: Time [s].
            force: The foot's load from its springs [N].
            x2_ref: Planned foot height [m]; after touchdown the controller follows it
                down at most ``touchdown_rate`` (the trace records what it followed).
            past_touchdown: The plan's clock has reached the planned touchdown.
            share: The foot's planned share of the weight [-].
            weight: Robot weight [N].
        """
        if past_touchdown:
            if self._since_td_plan is None:
                self._since_td_plan = 0.0
                self.record.planned_touchdown_time = t
            else:
                self._since_td_plan += self.period
        rec, p = self.record, self.params
        if rec.touchdown_time is not None and self._x2_ref is not None:
            x2_ref = max(x2_ref, self._x2_ref - p.touchdown_rate * self.period)
        self._x2_ref = x2_ref
        f = float(self.filter.update(force))
        f_ref = self.force_reference(share, weight)
        x2 = float(self.controller.command(f, f_ref, x2_ref))
        self._error = f - f_ref
        if rec.touchdown_time is None and f >= p.touch_force:
            rec.touchdown_time = t
        if rec.touchdown_time is not None:
            # Only on a reference that has reached the contact force: on the first steps of
            # its ramp from zero a foot that bounced back into the air (F = 0) is within the
            # tolerance too.
            if past_touchdown and not self.converged and f_ref >= p.contact_force:
                close = abs(f - f_ref) < p.converge_tolerance
                self._within = self._within + self.period if close else 0.0
                if self._within >= p.converge_time - 1e-12:
                    rec.converged_time = t
            # Found the ground: at least the contact force (or the reference, if higher).
            found = f > max(f_ref, p.contact_force) - p.converge_tolerance
            self._supporting = self._supporting + self.period if found else 0.0
        for key, value in zip(
            ("t", "force", "force_ref", "x2", "x2_ref"), (t, f, f_ref, x2, x2_ref), strict=True
        ):
            rec.trace[key].append(value)
        self.x2 = x2
        return x2
