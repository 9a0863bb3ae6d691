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

from pcfs.clitools import (  # noqa: E402
    EXIT_USAGE,
    RunProgress,
    UsageParser,
    check_output_dir,
    check_output_file,
    flag_message,
    json_ready,
)
from pcfs.errors import PcfsError  # noqa: E402

__all__ = ["main", "walk_summary"]

#: Exit code of a run whose results were printed but whose output file was not written.
EXIT_OUTPUT_FAILED = 1
#: ``biped walk``'s simulated time without ``--duration`` (a terrain's course: at least
#: long enough to reach its goal at 60 % of ``--vx``, as :func:`biped.episodes.run_course`) [s]
DEFAULT_WALK_DURATION = 30.0


#: The strongest push the command line applies [N]: 1 kN, some three times the G1's
#: weight; held for the default 0.2 s it is an impulse of 200 N s, far past any push the
#: robot can take, so a larger one tells nothing more.
MAX_PUSH = 1000.0

#: The largest ``--contact-force`` [N]: a landing foot that held more than the G1's
#: weight (33.3 kg, 327 N) before the weight comes would lift the body off the stance foot.
MAX_CONTACT_FORCE = 300.0
#: The longest ``--single-support`` [s]: five times the gait's 0.4 s; the step grows with
#: it (vx times 1.25 of it), 0.75 m at the top speed, past the G1's stride.
MAX_SINGLE_SUPPORT = 2.0
#: The largest ``--noise`` [-]: ten times the nominal noise of every sensor
#: (biped.sensing.SensorNoise).
MAX_NOISE = 10.0

#: The flag that sets each parameter the library may refuse (its error's ``name``), so
#: that an error names the flag (:func:`pcfs.clitools.flag_message`).
FLAGS = {
    "duration [s]": "--duration",
    "terrain": "--terrain",
    "terrain height [m]": "--height",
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


def _progress(args: argparse.Namespace, label: str, total: float) -> RunProgress:
    """The run's progress bar on stderr: off with --json, or when stderr is no terminal."""
    return RunProgress(label, total, "s", enabled=False if args.json else None)


def _check_duration(duration: float) -> float:
    """``--duration``, or raise unless it is > 0 (the episodes bound it above)."""
    from biped.errors import BipedError

    if not duration > 0:
        raise BipedError(f"argument --duration: {duration} (must be > 0)")
    return duration


def _check_at_most(flag: str, value: float | None, limit: float, unit: str) -> None:
    """Raise unless ``value`` (None: not given) is at most ``limit`` (the flag's bound)."""
    from biped.errors import BipedError

    if value is not None and value > limit:
        raise BipedError(f"argument {flag}: {value} (must be <= {limit:g}{unit})")


def _push(args: argparse.Namespace, duration: float):
    """The push of ``--push`` and its options, within the run (None: no push).

    Raises:
        BipedError: A force outside [0, MAX_PUSH], or a push that does not start and end
            within ``duration`` [s] (it would be silently left out or cut).
    """
    from biped.errors import BipedError
    from biped.sim import DIRECTIONS, Push

    if not 0.0 <= args.push <= MAX_PUSH:
        raise BipedError(f"argument --push: {args.push} (must be in [0, {MAX_PUSH:g}] N)")
    if not args.push:
        return None
    if args.push_direction not in DIRECTIONS:
        raise BipedError(
            f"argument --push-direction: {args.push_direction!r} (must be one of "
            f"{', '.join(DIRECTIONS)})"
        )
    if not 0.0 <= args.push_time < duration:
        raise BipedError(
            f"argument --push-time: {args.push_time} (must be in [0, --duration = {duration:g}) s)"
        )
    if not 0.0 < args.push_duration <= duration - args.push_time:
        raise BipedError(
            f"argument --push-duration: {args.push_duration} (must be in (0, "
            f"{duration - args.push_time:g}] s: after --push-time, within --duration)"
        )
    return Push(args.push, args.push_direction, args.push_time, args.push_duration)


def _cmd_stand(args: argparse.Namespace) -> int:
    from biped.balance import BalanceGains
    from biped.episodes import run_stand
    from biped.provenance import versions

    _check_duration(args.duration)
    push = _push(args, args.duration)
    video = _video_callback(args.video)
    progress = _progress(args, "standing", args.duration)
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
    failures = _write_video(video, out, progress=False if args.json else None)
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
    return _report_failures("stand", failures)


def _report_failures(command: str, failures: list[str]) -> int:
    """Print the output files that could not be written; the command's exit code."""
    for failure in failures:
        print(f"biped {command}: error: {failure}", file=sys.stderr)
    return EXIT_OUTPUT_FAILED if failures else 0


def _write_video(video, out: dict, progress: bool | None = False) -> list[str]:
    """Render and write a recorded video, if any, and add its path to the result ``out``.

    Args:
        video: A :class:`biped.video.FrameVideo`, or None.
        out: The command's result.
        progress: Show the rendering's progress bar (None: only on a terminal).

    Returns:
        What could not be written (empty: nothing failed).
    """
    if video is None:
        return []
    try:
        written = video.write(progress=progress)
    except Exception as error:  # noqa: BLE001 - imageio and ffmpeg raise various types
        return [f"cannot write the video {video.path}: {error}"]
    if written is not None:
        out["video"] = str(written)
    return []


def _video_callback(path: str | None):
    """A frame callback that records a video into ``path`` (None: no callback)."""
    checked = check_output_file("--video", path, (".mp4", ".gif"))
    if checked is None:
        return None
    from biped.video import FrameVideo

    return FrameVideo(checked)


def _cmd_walk(args: argparse.Namespace) -> int:
    import math

    import numpy as np

    from biped.episodes import course_duration, run_walk
    from biped.errors import BipedError
    from biped.model import FEET, default_com_observer
    from biped.provenance import versions
    from biped.terrain import (
        DEFAULT_GAP,
        DEFAULT_RUNS,
        DEFAULT_STAIRS,
        default_run,
        make_terrain,
        terrain_parts,
    )
    from walking import DcmStabilizer, GaitParams, WalkCommand
    from walking.landing import LandingParams

    if args.feet not in FEET:
        raise BipedError(f"argument --feet: {args.feet!r} (must be one of {', '.join(FEET)})")
    _check_at_most("--contact-force", args.contact_force, MAX_CONTACT_FORCE, " N")
    _check_at_most("--single-support", args.single_support, MAX_SINGLE_SUPPORT, " s")
    _check_at_most("--noise", args.noise, MAX_NOISE, "")
    observer = default_com_observer(args.feet) if args.com_observer is None else args.com_observer
    stabilizer = DcmStabilizer.with_com_observer(observer)
    terrain = make_terrain(
        args.terrain,
        args.height,
        seed=args.seed,
        angle=math.radians(args.angle),
        stiffness=args.stiffness,
        run=args.run,
        count=args.count,
        gap=args.gap,
    )
    parts = terrain_parts(args.terrain)
    if args.contact_force is not None and args.landing == "off":
        raise BipedError(
            f"--contact-force {args.contact_force:g} needs a landing that plans (not off)"
        )
    landing = LandingParams.with_options(
        args.landing,
        stance_reference=args.stance_reference,
        touchdown_rate=args.touchdown_rate,
        contact_force=args.contact_force,
    )
    rate = landing.touchdown_rate
    gait = GaitParams.with_options(
        foot_rise_ratio=args.foot_rise_ratio, single_support=args.single_support
    )
    duration = args.duration
    if duration is None:
        duration = DEFAULT_WALK_DURATION
        if terrain.goal_x is not None and args.vx > 0:  # run_course's rule
            duration = max(duration, course_duration(terrain.goal_x, args.vx))
    _check_duration(duration)
    log_path = check_output_file("--log", args.log, (".npz",))
    command = WalkCommand(args.vx, args.vy, args.yaw_rate)
    push = _push(args, duration)
    video = _video_callback(args.video)
    progress = _progress(args, "walking", duration)
    try:
        result = run_walk(
            command,
            duration,
            terrain=terrain,
            push=push,
            gait=gait,
            stabilizer=stabilizer,
            frame_callback=video,
            progress=progress,
            landing=landing,
            feet=args.feet,
            noise=args.noise,
            seed=args.seed,
        )
    except BaseException:
        progress.close()
        raise
    progress.finish(result.sim_time_s)  # 100 %, also on a course crossed early
    out = {
        "terrain": args.terrain,
        "height_m": args.height,
        "slope_deg": args.angle if "slope" in parts else None,
        "soft_stiffness_N_per_m": args.stiffness if "soft" in parts else None,
        "run_m": default_run(args.terrain) if args.run is None else args.run,
        # each part's piece length, in the course's order (None: a part without pieces)
        "part_runs_m": [
            (DEFAULT_RUNS[part] if args.run is None else args.run) if part in DEFAULT_RUNS else None
            for part in parts
        ],
        "stairs_count": (args.count or DEFAULT_STAIRS) if "stairs" in parts else None,
        "gap_m": (DEFAULT_GAP if args.gap is None else args.gap) if len(parts) > 1 else None,
        "noise": args.noise,
        "vx": args.vx,
        "vy": args.vy,
        "yaw_rate": args.yaw_rate,
        "seed": args.seed,
        "com_observer": observer,
        "stance_reference": landing.stance_reference,
        "touchdown_rate_m_per_s": None if math.isinf(rate) else rate,
        "contact_force_N": None if args.landing == "off" else landing.contact_force,
        "foot_rise_ratio": gait.foot_rise_ratio,
        "single_support_s": gait.single_support_duration,
        **result.metrics(),
        "versions": versions(),
    }
    failures = _write_video(video, out, progress=False if args.json else None)
    if log_path is not None:
        try:
            np.savez(log_path, **result.log)
        except OSError as error:
            failures.append(f"cannot write the log {log_path}: {error}")
        else:
            out["log"] = args.log
    if args.json:
        print(json.dumps(json_ready(out)))
    else:
        print("\n".join(walk_summary(result, course=args.terrain != "flat")))
        for key in ("video", "log"):
            if key in out:
                print(f"{key}: {out[key]}")
    return _report_failures("walk", failures)


def walk_summary(result, course: bool = True) -> list[str]:
    """The human summary of a walk: ``biped walk``'s, and the examples'.

    Args:
        result: The walk's figures (a :class:`biped.episodes.WalkResult`).
        course: The walk had a terrain course: a line says whether it was crossed.

    Returns:
        The summary's lines.
    """
    status = f"FELL at {result.fall_time_s:.2f} s" if result.fell else "did not fall"
    lines = [
        f"walked {result.sim_time_s:.1f} s: {status}; {result.distance_m:.2f} m, "
        f"{result.steps} steps, turned {result.turned_rad:.2f} rad"
    ]
    if result.zmp_error_rms_m is not None:
        lines.append(
            f"spring ZMP vs MuJoCo CoP (single support): RMS {1e3 * result.zmp_error_rms_m:.2f} mm"
        )
    if course:
        lines.append(f"course {'CROSSED' if result.crossed else 'not crossed'}")
    peak = result.peak_impact_N
    err = result.max_landing_height_error_m
    conv = result.mean_force_convergence_s
    lines.append(
        f"landing {result.landing} on {result.feet} feet: {result.landings} landings, "
        f"peak impact {'-' if peak is None else f'{peak:.0f} N'}, worst felt height "
        f"{'-' if err is None else f'{1e3 * err:.1f} mm'} from the truth, force "
        f"convergence {'-' if conv is None else f'{1e3 * conv:.0f} ms'} on average, "
        f"plan waited {result.waited_s:.2f} s, stood {result.unsensed_contact_time_s:.2f} s "
        f"on unsensed (non-toe) contacts"
    )
    lines.append(f"max tilt {result.max_tilt_deg:.1f} deg, real-time factor {result.rtf:.1f}")
    return lines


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
    _push_arguments(p, start=2.0, direction="x")
    p.add_argument("--no-balance", action="store_true", help="hold the posture, no feedback")
    p.add_argument("--video", metavar="MP4", help="write a short video, MP4 or GIF (default: none)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_stand)

    p = sub.add_parser(
        "walk",
        help="walk on PCFS feet",
        description="Walk the G1 on PCFS feet, on flat ground or over a terrain course it "
        "cannot see.",
    )
    p.add_argument(
        "--terrain",
        default="flat",
        help="flat, step-up, step-down, stairs, random-steps, slope or soft, or several of "
        "them joined by + (step-up+slope+stairs: one after the other, --gap apart); built "
        "into the scene 1.175 m ahead, unknown to the controller",
    )
    p.add_argument(
        "--height",
        type=float,
        default=0.04,
        help="step height; largest foothold difference (random-steps); rise (slope); "
        "soft plates above their platform (soft); in [0, 1] [m]",
    )
    p.add_argument(
        "--run",
        type=float,
        help="length of each stair, random-steps foothold or soft plate, in [0.05, 2] "
        "(default: 0.3 for stairs, 0.25 for random-steps and soft) [m]",
    )
    p.add_argument("--count", type=int, help="how many stairs, in [1, 50] (default: 5)")
    p.add_argument(
        "--gap",
        type=float,
        help="level ground between a combined terrain's parts, in [0, 10] (default: 0.8) [m]",
    )
    p.add_argument("--angle", type=float, default=10.0, help="slope angle, in (0, 30) [deg]")
    p.add_argument(
        "--stiffness", type=float, default=2.0e4, help="soft ground K_g per plate, > 0 [N/m]"
    )
    p.add_argument(
        "--landing",
        default="pi",
        help="pi (the paper's PI force control), pid, compliance, or off (flat-ground walk)",
    )
    p.add_argument(
        "--stance-reference",
        action=argparse.BooleanOptionalAction,
        help="plan the swing's end and the CoM height from the stance foot's command, not "
        "its felt height (LandingParams.stance_reference; default: on, off with --landing "
        "off)",
    )
    p.add_argument(
        "--touchdown-rate",
        type=float,
        metavar="RATE",
        help="after touchdown the swing foot's planned height comes down at most this fast, "
        "> 0; inf: as planned (LandingParams.touchdown_rate; default: 0.1, inf with "
        "--landing off) [m/s]",
    )
    p.add_argument(
        "--contact-force",
        type=float,
        metavar="F",
        help="the force a landing foot holds after touchdown, before the weight comes, "
        "> 20; it has found the ground at 20 N under it (LandingParams.contact_force; "
        "default: 50), at most 300 [N]",
    )
    p.add_argument(
        "--foot-rise-ratio",
        type=float,
        metavar="R",
        help="share of the swing the foot spends at its apex, in [0, 1) (GaitParams."
        "foot_rise_ratio; default: 0, the descent takes the whole second half)",
    )
    p.add_argument(
        "--single-support",
        type=float,
        metavar="T",
        help="duration of a single support, in (0, 2] (GaitParams.single_support_duration; "
        "default: 0.4); the double support stays a quarter of it, the step vx times both [s]",
    )
    p.add_argument("--feet", default="pcfs", help="pcfs (spring toes) or rigid")
    p.add_argument(
        "--com-observer",
        help="the stabilizer's CoM velocity: kinematic (leg odometry) or zmp (a LIPM observer "
        "driven by the spring ZMP) (default: zmp on pcfs feet, kinematic on rigid ones)",
    )
    p.add_argument(
        "--noise",
        type=float,
        default=0.0,
        help="sensor noise scale, in [0, 10] (0: exact, 1: nominal)",
    )
    p.add_argument(
        "--duration",
        type=float,
        help=f"simulated time, > 0, at most 3600 (default: {DEFAULT_WALK_DURATION:g}; on a "
        "terrain, at least long enough to reach the course's goal at 60 %% of --vx); a "
        "terrain walk ends once its course is crossed [s]",
    )
    p.add_argument("--vx", type=float, default=0.2, help="forward speed, within ±0.3 [m/s]")
    p.add_argument("--vy", type=float, default=0.0, help="leftward speed, within ±0.15 [m/s]")
    p.add_argument("--yaw-rate", type=float, default=0.0, help="turn rate, within ±0.6 [rad/s]")
    p.add_argument("--seed", type=int, default=0, help="seed of the terrain and sensor noise, >= 0")
    _push_arguments(p, start=5.0, direction="y")
    p.add_argument("--video", metavar="MP4", help="write a short video, MP4 or GIF (default: none)")
    p.add_argument("--log", metavar="NPZ", help="write the time series (default: none)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_walk)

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


def _push_arguments(p: argparse.ArgumentParser, start: float, direction: str) -> None:
    """The push options of ``stand`` and ``walk`` (their defaults differ)."""
    p.add_argument(
        "--push",
        type=float,
        default=0.0,
        help=f"push force on the pelvis, in [0, {MAX_PUSH:g}]; 0: no push [N]",
    )
    p.add_argument("--push-direction", default=direction, help="x, -x, y or -y")
    p.add_argument(
        "--push-duration",
        type=float,
        default=0.2,
        help="how long the push lasts, > 0, within --duration [s]",
    )
    p.add_argument(
        "--push-time",
        type=float,
        default=start,
        help="when the push starts, in [0, --duration) [s]",
    )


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
