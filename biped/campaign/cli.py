"""The ``biped stress`` command: a campaign from the command line.

A user mistake (a bad value, an unknown name, an output folder that is a file) is one line
on stderr naming the flag, and exit code 2; episodes that failed to run give exit code 1
(rerun with ``--resume``).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from biped.campaign.episode import EpisodeFn, check_episode_timeout, run_episode
from biped.campaign.grid import FEET, LANDINGS
from biped.campaign.ranges import parse_float_list, parse_heights, parse_seeds
from biped.campaign.runner import ProgressBar, run_campaign
from biped.campaign.spec import CampaignSpec
from biped.campaign.store import RESULTS_FILE, ResultsFileError
from pcfs.clitools import EXIT_USAGE, UsageParser, check_output_dir
from pcfs.errors import InvalidParameterError, PcfsError

__all__ = ["FlagError", "add_stress_parser", "cmd_stress", "main_for_tests"]

#: The flag of each value a campaign checks, by the name its error gives (before any unit;
#: a part of a combined terrain is named "terrain 'lava' of 'step-up+lava'").
_FLAGS = {
    "step height": "--heights",
    "episodes": "--episodes",
    "seeds": "--seeds",
    "terrain": "--terrain",
    "landing": "--landing",
    "feet": "--feet",
    "noise": "--noise",
    "CoM observer": "--com-observer",
    "duration": "--duration",
    "run": "--run",
    "stairs count": "--count",
    "gap": "--gap",
    "stance_reference": "--stance-reference",
    "touchdown_rate": "--touchdown-rate",
    "contact_force": "--contact-force",
    "foot_rise_ratio": "--foot-rise-ratio",
    "single_support_duration": "--single-support",
    "workers": "--workers",
    "episode timeout": "--episode-timeout",
}


class FlagError(PcfsError):
    """A user mistake on the command line; the message names the flag."""


def _name_list(text: str) -> list[str]:
    items = [item.strip() for item in text.split(",")]
    if any(not item for item in items):
        raise argparse.ArgumentTypeError(f"empty name in {text!r}")
    return items


def _shown_list(values: Sequence[object]) -> str:
    return ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)


def add_stress_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``stress`` to the ``biped`` sub-commands (``parser.add_subparsers(...)``).

    Every option's help names its default (walking's defaults as of this revision; a test
    holds them to the library's).
    """
    p = subparsers.add_parser(
        "stress",
        help="terrain stress-test campaign on dask.distributed (seeded episodes)",
        description="Run a grid of conditions (terrain x heights x distances x landing x feet "
        "x noise) "
        "for the seeds of --seeds (or 0..N-1) on a dask cluster; results, summary and plot go "
        "to --out.",
    )
    p.add_argument(
        "--terrain",
        type=_name_list,
        default=["random-steps"],
        help="terrain(s), comma-separated (flat, step-up, step-down, stairs, random-steps, "
        "slope, soft, or several joined by +: step-up+stairs) (default: random-steps)",
    )
    heights = [0.01, 0.02, 0.04, 0.06]
    p.add_argument(
        "--heights",
        type=parse_heights,
        default=heights,
        help="step heights [m], comma-separated or a ladder start:stop:step (stop included: "
        f"0.02:0.10:0.01) (default: {_shown_list(heights)})",
    )
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument(
        "--episodes",
        type=int,
        metavar="N",
        help="seeds 0..N-1 per condition, the same as --seeds 0-(N-1) (default: 20)",
    )
    seeds.add_argument(
        "--seeds",
        type=parse_seeds,
        metavar="SEEDS",
        help="the seeds of each condition: ranges and lists, ends included (100000-100199, "
        "3,7,11, 1-3,9); tuning seeds are 0-99999, evaluation seeds 100000 and up (default: "
        "0-19)",
    )
    p.add_argument(
        "--landing",
        type=_name_list,
        default=["pi"],
        help=f"comma-separated: {', '.join(LANDINGS)} (default: pi)",
    )
    p.add_argument(
        "--feet",
        type=_name_list,
        default=["pcfs"],
        help=f"comma-separated: {', '.join(FEET)} (default: pcfs)",
    )
    p.add_argument(
        "--noise",
        type=parse_float_list,
        default=[0.0],
        help="sensor noise levels, comma-separated (default: 0)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        help="local worker processes, one thread each (default: the CPUs available, at most "
        "one per episode)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing dask scheduler, e.g. tcp://host:8786 (default: a local cluster)",
    )
    p.add_argument(
        "--duration",
        type=float,
        help="simulated time per episode [s] (default: long enough to reach the course's goal)",
    )
    p.add_argument(
        "--run",
        type=float,
        help="length of each stair, random-steps foothold or soft plate [m] (default: 0.3, "
        "0.25, 0.25)",
    )
    p.add_argument("--count", type=int, help="how many stairs (default: 5)")
    where_ = p.add_mutually_exclusive_group()
    where_.add_argument(
        "--distance",
        type=float,
        metavar="D",
        help="where the terrain (a combined terrain's first part) starts, ahead of the robot, "
        "in [0.3, 20] [m] (default: 1.175)",
    )
    where_.add_argument(
        "--distances",
        type=parse_heights,
        metavar="LIST",
        help="a grid axis of --distance values, comma-separated or a ladder start:stop:step "
        "(1.0:1.3:0.05 sweeps the step position over a stride) [m] (default: 1.175)",
    )
    p.add_argument(
        "--gap",
        type=float,
        help="level ground between a combined terrain's parts [m] (default: 0.8)",
    )
    p.add_argument(
        "--stance-reference",
        action=argparse.BooleanOptionalAction,
        help="plan the swing's end and the CoM height from the stance foot's command "
        "(LandingParams.stance_reference), for every landing but off (default: on)",
    )
    p.add_argument(
        "--touchdown-rate",
        type=float,
        metavar="RATE",
        help="after touchdown the swing foot's planned height comes down at most this fast "
        "(LandingParams.touchdown_rate; inf: as planned), for every landing but off [m/s] "
        "(default: 0.1)",
    )
    p.add_argument(
        "--foot-rise-ratio",
        type=float,
        metavar="R",
        help="share of the swing the foot spends at its apex, in [0, 1) (GaitParams."
        "foot_rise_ratio), for every walk (default: 0)",
    )
    p.add_argument(
        "--contact-force",
        type=float,
        metavar="F",
        help="the force a landing foot holds after touchdown, before the weight comes; it has "
        "found the ground at 20 N under it (LandingParams.contact_force), for every landing "
        "but off [N] (default: 50)",
    )
    p.add_argument(
        "--single-support",
        type=float,
        metavar="T",
        help="duration of a single support (GaitParams.single_support_duration), for every "
        "walk [s] (default: 0.4)",
    )
    p.add_argument(
        "--com-observer",
        type=_name_list,
        help="the stabilizer's CoM, comma-separated: kinematic (leg odometry) or zmp (a LIPM "
        "observer driven by the spring ZMP) (default: zmp on pcfs feet, kinematic on rigid)",
    )
    p.add_argument(
        "--episode-timeout",
        type=float,
        metavar="S",
        help="wall-clock limit of each episode, > 0; an episode past it is stopped and "
        "counted as failed, cause timeout [s] (default: 20 times its simulated time, at "
        "least 60)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (required)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="run only the episodes missing from DIR (default: off; without it a results "
        "file in DIR is an error)",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the summary as one JSON object, no progress bar (default: off)",
    )
    p.set_defaults(func=cmd_stress, episode_fn=run_episode)
    return p


def _spec(args: argparse.Namespace) -> CampaignSpec:
    return CampaignSpec(
        heights=tuple(args.heights),
        episodes=20 if args.episodes is None else args.episodes,
        seeds=None if args.seeds is None else tuple(args.seeds),
        distances=(
            (args.distance,)
            if args.distance is not None
            else None
            if args.distances is None
            else tuple(args.distances)
        ),
        terrains=tuple(args.terrain),
        landings=tuple(args.landing),
        feet=tuple(args.feet),
        noises=tuple(args.noise),
        duration=args.duration,
        run=args.run,
        count=args.count,
        gap=args.gap,
        stance_reference=args.stance_reference,
        touchdown_rate=args.touchdown_rate,
        foot_rise_ratio=args.foot_rise_ratio,
        contact_force=args.contact_force,
        single_support=args.single_support,
        com_observers=None if args.com_observer is None else tuple(args.com_observer),
    )


def _with_flag(error: PcfsError, flags: dict[str, str] = _FLAGS) -> str:
    """``error``'s message after the flag it is about, as argparse's own errors give it.

    ``argument --episodes: invalid episodes: 0 (must be >= 1)``; a results file's error is
    about ``--out``; an error that names no known value (or its flag already) as it is.
    """
    if isinstance(error, InvalidParameterError):
        name = str(error.name).split(" [")[0]
        flag = flags.get("terrain" if name.startswith("terrain '") else name)
        return f"argument {flag}: {error}" if flag else str(error)
    if isinstance(error, ResultsFileError):
        return f"argument --out: {error}"
    return str(error)


def cmd_stress(args: argparse.Namespace) -> int:
    """Run ``biped stress``; 0, or 1 if some episodes failed to run (rerun with --resume).

    Raises:
        PcfsError: A user mistake (the caller prints it as one line and exits 2); its
            message names the flag.
    """
    try:
        spec = _spec(args)
        if args.episode_timeout is not None:
            check_episode_timeout(args.episode_timeout)
        check_output_dir("--out", args.out)
        bar = ProgressBar(not args.json)
        try:
            summary = run_campaign(
                spec,
                args.out,
                resume=args.resume,
                episode_fn=args.episode_fn,
                workers=args.workers,
                scheduler=args.scheduler,
                progress=bar,
                episode_timeout=args.episode_timeout,
            )
        finally:
            bar.close()
    except KeyboardInterrupt:
        print(
            f"biped stress: interrupted; finished episodes are kept in "
            f"{Path(args.out) / RESULTS_FILE}, rerun with --resume",
            file=sys.stderr,
        )
        return 130
    except PcfsError as error:
        distance = "--distance" if args.distance is not None else "--distances"
        raise FlagError(_with_flag(error, {**_FLAGS, "terrain distance": distance})) from error
    if args.json:
        print(json.dumps(summary))
    else:
        print(Path(summary["summary_md"]).read_text(), end="")
        print(
            f"{summary['episodes_run']} episodes run, {summary['episodes_total']} in "
            f"{summary['results']}"
        )
        print(f"summary: {summary['summary_json']}, plot: {summary['plot']}")
    if summary["failed_to_run"]:
        first = summary["errors"][0]
        print(
            f"biped stress: {summary['failed_to_run']} episodes failed to run (first: "
            f"{first['key']} seed {first['seed']}: {first['error']}); rerun with --resume",
            file=sys.stderr,
        )
        return 1
    return 0


def main_for_tests(argv: Sequence[str], episode_fn: EpisodeFn | None = None) -> int:
    """``biped stress ARGV`` as the ``biped`` command runs it, with an episode function.

    Returns the exit code (2 on a user mistake, printed as one line on stderr).
    """
    parser = UsageParser(prog="biped")
    add_stress_parser(
        parser.add_subparsers(dest="command", required=True, parser_class=UsageParser)
    )
    try:
        args = parser.parse_args(["stress", *argv])
    except SystemExit as exit_:
        return int(exit_.code or 0)
    if episode_fn is not None:
        args.episode_fn = episode_fn
    try:
        return args.func(args)
    except (PcfsError, OSError) as error:
        print(f"biped stress: error: {error}", file=sys.stderr)
        return EXIT_USAGE
