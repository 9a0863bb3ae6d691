"""The ``biped`` command line: ``stand``, ``walk``, ``stress`` and ``model export``.

Every command prints a human summary, or with ``--json`` one JSON object on stdout.
A user mistake prints one line on stderr and exits 2. Output files (``--video``,
``--log``) are checked before the simulation runs; if one still cannot be written after
it, the results are printed all the same, the error follows on stderr, and the exit code
is 1.
"""

from __future__ import annotations

import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, before mujoco loads

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402

from biped.cli_common import (  # noqa: E402
    add_push_arguments,
    check_duration,
    push_of,
    report_failures,
    run_progress,
    video_callback,
    write_video,
)
from biped.walk_cli import add_walk_parser, walk_summary  # noqa: E402
from pcfs.clitools import (  # noqa: E402
    EXIT_USAGE,
    UsageParser,
    check_output_dir,
    flag_message,
    json_ready,
)
from pcfs.errors import PcfsError  # noqa: E402

__all__ = ["main", "walk_summary"]

#: The flag that sets each parameter the library may refuse (its error's ``name``), so
#: that an error names the flag (:func:`pcfs.clitools.flag_message`).
FLAGS = {
    "duration [s]": "--duration",
    "terrain": "--terrain",
    "terrain height [m]": "--height",
    "terrain distance [m]": "--distance",
    "run [m]": "--run",
    "stairs count": "--count",
    "gap [m]": "--gap",
    "slope angle [deg]": "--angle",
    "soft ground stiffness [N/m]": "--stiffness",
    "stance_reference": "--stance-reference",
    "touchdown_rate [m/s]": "--touchdown-rate",
    "contact_force [N]": "--contact-force",
    "foot_rise_ratio": "--foot-rise-ratio",
    "single_support_duration": "--single-support",
    "sensor noise scale": "--noise",
    "vx": "--vx",
    "vy": "--vy",
    "yaw_rate": "--yaw-rate",
    "terrain seed": "--seed",
    "landing": "--landing",
    "CoM observer": "--com-observer",
}


def _cmd_stand(args: argparse.Namespace) -> int:
    from biped.balance import BalanceGains
    from biped.episodes import run_stand
    from biped.provenance import versions

    check_duration(args.duration)
    push = push_of(args, args.duration)
    video = video_callback(args.video)
    progress = run_progress(args, "standing", args.duration)
    try:
        result = run_stand(
            duration=args.duration,
            push=push,
            gains=BalanceGains(enabled=not args.no_balance),
            frame_callback=video,
            progress=progress,
        )
    except BaseException:
        progress.close()
        raise
    progress.finish(result.sim_time_s)  # 100 %, also after a fall
    out = {
        "duration_s": args.duration,
        "push_N": args.push,
        "push_direction": args.push_direction if args.push else None,
        "push_duration_s": args.push_duration if args.push else None,
        "balance": not args.no_balance,
        **result.metrics(),
        "versions": versions(),
    }
    failures = write_video(video, out, progress=False if args.json else None)
    if args.json:
        print(json.dumps(json_ready(out)))
    else:
        print(
            f"stood {result.sim_time_s:.2f} s: {'FELL' if result.fell else 'did not fall'}"
            f" (max tilt {result.max_tilt_deg:.1f} deg)"
        )
        if result.zmp_error_rms_m is not None:
            print(f"ZMP from springs vs MuJoCo CoP: RMS {1e3 * result.zmp_error_rms_m:.3f} mm")
        print(f"base position estimate error: RMS {1e3 * result.base_position_error_m:.2f} mm")
        print(f"real-time factor {result.rtf:.1f}")
        if "video" in out:
            print(f"video: {out['video']}")
    return report_failures("stand", failures)


def _cmd_export(args: argparse.Namespace) -> int:
    from biped.model import export_model

    files = export_model(check_output_dir("--out", args.out))
    out = {"out": str(Path(args.out).resolve()), "files": [str(f) for f in files]}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"wrote {', '.join(f.name for f in files)} and assets/ to {out['out']}")
        print(f"view it: python -m mujoco.viewer --mjcf {files[-1]}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``biped`` argument parser."""
    parser = UsageParser(
        prog="biped",
        description="The biped command line: stand, walk, stress and model export, on the "
        "G1 with PCFS feet.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=UsageParser)

    p = sub.add_parser(
        "stand",
        help="stand on PCFS feet, optionally pushed",
        description="Stand the G1 on PCFS feet, optionally pushed, under the balance loop.",
    )
    p.add_argument(
        "--duration", type=float, default=10.0, help="simulated time, > 0, at most 3600 [s]"
    )
    add_push_arguments(p, start=2.0, direction="x")
    p.add_argument("--no-balance", action="store_true", help="hold the posture, no feedback")
    p.add_argument("--video", metavar="MP4", help="write a short video, MP4 or GIF (default: none)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_stand)

    add_walk_parser(sub)

    p = sub.add_parser(
        "model", help="robot model files", description="Files of the G1 on PCFS feet."
    )
    msub = p.add_subparsers(dest="model_command", required=True, parser_class=UsageParser)
    e = msub.add_parser(
        "export",
        help="write a self-contained MJCF folder",
        description="Write the G1 on PCFS feet as a self-contained MJCF folder.",
    )
    e.add_argument("--out", required=True, help="output folder (required)")
    e.add_argument("--json", action="store_true", help="print one JSON object")
    e.set_defaults(func=_cmd_export)

    from biped.campaign import add_stress_parser

    add_stress_parser(sub)
    return parser


def _join_dash_values(argv: Sequence[str]) -> list[str]:
    """Let ``--push-direction -x`` through argparse (it would read ``-x`` as an option)."""
    out: list[str] = []
    it = iter(argv)
    for token in it:
        if token == "--push-direction":
            value = next(it, None)
            out.append(token if value is None else f"{token}={value}")
        else:
            out.append(token)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``biped`` console script; returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(_join_dash_values(argv))
    try:
        return args.func(args)
    except PcfsError as error:
        print(f"biped {args.command}: error: {flag_message(error, FLAGS)}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as error:
        print(f"biped {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
