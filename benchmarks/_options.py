"""Shared by the benchmark scripts: their options and count checks.

The scripts run their episodes with :func:`biped.campaign.run_tasks` (the campaigns' runner).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from typing import NamedTuple


def field_parser(doc: str) -> argparse.ArgumentParser:
    """A parser with the options of a run over the random step field's seeds.

    ``--height`` [m], ``--episodes``, ``--seed0``, ``--workers`` and ``--json``; the
    description is the first line of ``doc``.
    """
    parser = argparse.ArgumentParser(description=doc.split("\n")[0])
    parser.add_argument("--height", type=float, default=0.04)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed0", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    return parser


class LandingOptions(NamedTuple):
    """The landing options of ``biped stress``, as :func:`check_landing_options` reads them."""

    stance_reference: bool  # LandingParams.stance_reference
    touchdown_rate: float  # LandingParams.touchdown_rate [m/s]; inf: unlimited
    foot_rise_ratio: float  # GaitParams.foot_rise_ratio [-]
    contact_force: float | None = None  # LandingParams.contact_force [N]; None: its default
    # GaitParams.single_support_duration [s]; None: its default
    single_support: float | None = None

    def gait(self):
        """The :class:`walking.GaitParams` of every walk (``off``'s too)."""
        from walking import GaitParams

        return GaitParams.with_options(
            foot_rise_ratio=self.foot_rise_ratio, single_support=self.single_support
        )

    def json_keys(self) -> dict[str, object]:
        """The keys a benchmark's JSON summary gives them (an unlimited rate, and the
        default contact force, as null)."""
        rate = None if math.isinf(self.touchdown_rate) else self.touchdown_rate
        return {
            "stance_reference": self.stance_reference,
            "touchdown_rate_m_per_s": rate,
            "foot_rise_ratio": self.foot_rise_ratio,
            "contact_force_N": self.contact_force,
            "single_support_s": self.gait().single_support_duration,
        }

    def describe(self) -> str:
        """One line for a benchmark's table, e.g. ``stance reference on, touchdown rate
        0.1 m/s; foot rise ratio 0``."""
        given = (
            ""
            if math.isinf(self.touchdown_rate)
            else f", touchdown rate {self.touchdown_rate:g} m/s"
        )
        if self.contact_force is not None:
            given += f", contact force {self.contact_force:g} N"
        reference = "on" if self.stance_reference else "off"
        gait = f"foot rise ratio {self.foot_rise_ratio:g}"
        if self.single_support is not None:
            gait += f", single support {self.single_support:g} s"
        return f"stance reference {reference}{given}; {gait}"


def add_landing_options(parser: argparse.ArgumentParser) -> None:
    """Add the landing options of ``biped stress`` to ``parser``.

    ``--stance-reference``, ``--touchdown-rate`` [m/s] and ``--contact-force`` [N]
    (``LandingParams``) and
    ``--foot-rise-ratio`` and ``--single-support`` [s] (``GaitParams``); read them back with
    :func:`check_landing_options`.
    """
    from walking import GaitParams
    from walking.landing import DEFAULT_TOUCHDOWN_RATE, LandingParams

    parser.add_argument(
        "--stance-reference",
        action=argparse.BooleanOptionalAction,
        help="LandingParams.stance_reference, for every landing but off (default: on)",
    )
    parser.add_argument(
        "--touchdown-rate",
        type=float,
        metavar="RATE",
        help="LandingParams.touchdown_rate, for every landing but off (default "
        f"{DEFAULT_TOUCHDOWN_RATE:g}; inf: as planned) [m/s]",
    )
    parser.add_argument(
        "--contact-force",
        type=float,
        metavar="F",
        help="LandingParams.contact_force, for every landing but off (default "
        f"{LandingParams().contact_force:g}) [N]",
    )
    parser.add_argument(
        "--foot-rise-ratio",
        type=float,
        default=GaitParams().foot_rise_ratio,
        metavar="R",
        help="GaitParams.foot_rise_ratio, for every walk (default %(default)s)",
    )
    parser.add_argument(
        "--single-support",
        type=float,
        metavar="T",
        help="GaitParams.single_support_duration, for every walk (default "
        f"{GaitParams().single_support_duration}) [s]",
    )


def check_landing_options(
    parser: argparse.ArgumentParser, args: argparse.Namespace, landings: Sequence[str]
) -> LandingOptions:
    """The options of :func:`add_landing_options`, checked.

    Args:
        parser: The parser they were added to (its ``error`` exits with code 2).
        args: The parsed arguments.
        landings: The landing modes the run walks.

    Returns:
        The :class:`LandingOptions`; exits with code 2
        on a rate or single support that is not > 0, a ratio outside [0, 1), a contact
        force that ``LandingParams`` refuses, or a landing option when ``off`` is the
        only landing.
    """
    from pcfs.errors import InvalidParameterError
    from walking.landing import LandingParams

    rate = args.touchdown_rate
    if rate is not None and not rate > 0.0:
        parser.error(f"--touchdown-rate must be > 0, got {rate}")
    ratio = args.foot_rise_ratio
    if not 0.0 <= ratio < 1.0:
        parser.error(f"--foot-rise-ratio must be in [0, 1), got {ratio}")
    single = args.single_support
    if single is not None and not (math.isfinite(single) and single > 0.0):
        parser.error(f"--single-support must be > 0, got {single}")
    force = args.contact_force
    if force is not None:
        try:
            LandingParams(contact_force=force)
        except InvalidParameterError as error:
            parser.error(f"--contact-force: {error}")
    options_given = args.stance_reference or rate is not None
    if set(landings) == {"off"} and (options_given or force is not None):
        parser.error(
            "--stance-reference, --touchdown-rate and --contact-force need a landing other "
            f"than off, got --landing {','.join(landings)} with --stance-reference "
            f"{args.stance_reference}, --touchdown-rate {rate}, --contact-force {force}"
        )
    default = LandingParams()  # a landing that plans: pi's defaults
    return LandingOptions(
        default.stance_reference if args.stance_reference is None else args.stance_reference,
        default.touchdown_rate if rate is None else float(rate),
        ratio,
        None if force is None else float(force),
        None if single is None else float(single),
    )


def walk_params(landing: str, options: LandingOptions) -> tuple:
    """``(LandingParams, GaitParams)`` of a walk with ``landing`` and the options of
    :func:`check_landing_options`: the landing options go to every landing but ``off``
    (which stays the walk without landing control), the gait's options to every walk."""
    from walking.landing import LandingParams

    plans = landing != "off"
    params = LandingParams.with_options(
        landing,
        stance_reference=options.stance_reference and plans,
        touchdown_rate=options.touchdown_rate if plans else None,
        contact_force=options.contact_force if plans else None,
    )
    return params, options.gait()


def check_counts(parser: argparse.ArgumentParser, args: argparse.Namespace, *names: str) -> None:
    """Exit with code 2 (``parser.error``) unless each named option is an integer >= 1."""
    for name in names:
        value = getattr(args, name)
        if value < 1:
            parser.error(f"--{name} must be >= 1, got {value}")


def parse_field_args(parser: argparse.ArgumentParser) -> argparse.Namespace:
    """Parse a :func:`field_parser`'s options; exit with code 2 on a bad count, a
    ``--height`` that is not > 0 or a negative ``--seed0``."""
    args = parser.parse_args()
    check_counts(parser, args, "episodes", "workers")
    if not args.height > 0.0:
        parser.error(f"--height must be > 0, got {args.height}")
    if args.seed0 < 0:
        parser.error(f"--seed0 must be >= 0, got {args.seed0}")
    return args


def paired_tasks(args: argparse.Namespace) -> list[tuple[float, int, bool]]:
    """``(height, seed, flag)`` for every seed of ``args``, first with ``flag`` False, then
    True: a field walked twice, without and with the change a benchmark compares."""
    seeds = range(args.seed0, args.seed0 + args.episodes)
    return [(args.height, seed, flag) for flag in (False, True) for seed in seeds]
