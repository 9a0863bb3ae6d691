"""The ``biped walk`` command: walk the G1 on PCFS feet, on flat ground or over a course.

Its parser (:func:`add_walk_parser`) and runner; ``biped`` (:mod:`biped.cli`) adds it to its
sub-commands. A user mistake is one line on stderr naming the flag, and exit code 2.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from biped.cli_common import (
    add_push_arguments,
    check_duration,
    push_of,
    report_failures,
    run_progress,
    video_callback,
    write_video,
)
from pcfs.clitools import check_output_file, json_ready

__all__ = ["DEFAULT_DISTANCE", "DEFAULT_WALK_DURATION", "add_walk_parser", "walk_summary"]

#: ``--distance``'s default [m]: :data:`biped.terrain.DEFAULT_DISTANCE` (a test holds them
#: equal; the parser is built without importing mujoco, which biped.terrain does).
DEFAULT_DISTANCE = 1.175

#: ``biped walk``'s simulated time without ``--duration`` (a terrain's course: at least
#: long enough to reach its goal at 60 % of ``--vx``, as :func:`biped.episodes.run_course`) [s]
DEFAULT_WALK_DURATION = 30.0

#: The largest ``--contact-force`` [N]: a landing foot that held more than the G1's
#: weight (33.3 kg, 327 N) before the weight comes would lift the body off the stance foot.
MAX_CONTACT_FORCE = 300.0
#: The longest ``--single-support`` [s]: five times the gait's 0.4 s; the step grows with
#: it (vx times 1.25 of it), 0.75 m at the top speed, past the G1's stride.
MAX_SINGLE_SUPPORT = 2.0
#: The largest ``--noise`` [-]: ten times the nominal noise of every sensor
#: (biped.sensing.SensorNoise).
MAX_NOISE = 10.0


def _check_at_most(flag: str, value: float | None, limit: float, unit: str) -> None:
    """Raise unless ``value`` (None: not given) is at most ``limit`` (the flag's bound)."""
    from biped.errors import BipedError

    if value is not None and value > limit:
        raise BipedError(f"argument {flag}: {value} (must be <= {limit:g}{unit})")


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
        distance=args.distance,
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
    check_duration(duration)
    log_path = check_output_file("--log", args.log, (".npz",))
    command = WalkCommand(args.vx, args.vy, args.yaw_rate)
    push = push_of(args, duration)
    video = video_callback(args.video)
    progress = run_progress(args, "walking", duration)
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
        "distance_m": args.distance,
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
    failures = write_video(video, out, progress=False if args.json else None)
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
    return report_failures("walk", failures)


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


def add_walk_parser(sub: Any) -> argparse.ArgumentParser:
    """Add ``walk`` to the ``biped`` sub-commands (``parser.add_subparsers(...)``)."""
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
        "into the scene --distance ahead, unknown to the controller",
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
    p.add_argument(
        "--distance",
        type=float,
        default=DEFAULT_DISTANCE,
        help="where the terrain (a combined terrain's first part) starts, ahead of the robot, "
        "in [0.3, 20] [m]",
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
    add_push_arguments(p, start=5.0, direction="y")
    p.add_argument("--video", metavar="MP4", help="write a short video, MP4 or GIF (default: none)")
    p.add_argument("--log", metavar="NPZ", help="write the time series (default: none)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_walk)
    return p
