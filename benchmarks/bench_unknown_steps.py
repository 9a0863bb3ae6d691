"""Crossing rates of single unknown steps over the phase of the gait at the edge.

A blind walker cannot choose where its feet meet an edge, and whether a course is crossed
depends on it (which foot straddles the edge, and how far). This sweep moves the step
over one 0.2 m stride in ``--positions`` even steps from 1.0 m (8: 2.5 cm apart) and walks
each course with each landing mode and foot; it prints the crossing rate, the largest
touchdown force, the worst felt-height error and on how many courses the unknown-step
landing was harder than every landing on predicted ground (``harder``; the sorting of
:func:`biped.episodes.split_landing_peaks`).

    python benchmarks/bench_unknown_steps.py [--terrain step-up,step-down]
        [--heights 0.04] [--landing pi,off] [--feet pcfs] [--positions 8] [--workers 2]
        [--com-observer kinematic|zmp] [--stance-reference] [--touchdown-rate 0.1]
        [--foot-rise-ratio 0] [--single-support 0.35] [--contact-force 50] [--json]

Each foot walks with its default CoM source (the spring-ZMP observer on PCFS feet, the
leg kinematics on rigid ones; :data:`biped.model.DEFAULT_COM_OBSERVERS`) unless
``--com-observer`` names one for all. ``--stance-reference``, ``--touchdown-rate``
[m/s] and ``--contact-force`` [N] go to every landing but ``off`` (``LandingParams``),
``--foot-rise-ratio`` and ``--single-support`` [s] to every walk (``GaitParams``,
``off``'s too). The sweep spans 0.2 m, one stride of the default gait; a shorter single
support walks shorter steps, so the sweep then spans a little more than one stride.
"""

from __future__ import annotations

import argparse
import json
import math
import time

from _options import add_landing_options, check_counts, check_landing_options, walk_params

from biped.campaign import run_tasks
from walking.observer import COM_OBSERVERS

STRIDE = 0.2  # one stride of the default gait: two 0.1 m steps [m]


def distances(positions: int, start: float = 1.0) -> list[float]:
    """``positions`` step distances [m], evenly over one stride from ``start``."""
    return [start + STRIDE * i / positions for i in range(positions)]


def harder_than_predicted(rows: list[dict]) -> list[float]:
    """Step distances [m] of the courses whose unknown-step landing was harder than every
    landing on predicted ground (a course with either kind missing is not counted)."""
    return [
        r["distance_m"]
        for r in rows
        if r["unpredicted_peak_N"] is not None
        and r["predicted_peak_N"] is not None
        and r["unpredicted_peak_N"] > r["predicted_peak_N"]
    ]


def episode(args: tuple) -> dict:
    terrain, height, landing, feet, distance, observer, options = args
    from biped.episodes import run_course, split_landing_peaks
    from biped.model import default_com_observer
    from walking import DcmStabilizer

    observer = default_com_observer(feet) if observer is None else observer
    stabilizer = DcmStabilizer.with_com_observer(observer)
    params, gait = walk_params(landing, options)
    result = run_course(
        terrain,
        height,
        landing=params,
        feet=feet,
        distance=distance,
        stabilizer=stabilizer,
        gait=gait,
    )
    unpredicted, predicted = split_landing_peaks(result.landing_log)
    return {
        "terrain": terrain,
        "height_m": height,
        "landing": landing,
        "feet": feet,
        "com_observer": observer,
        "distance_m": distance,
        "crossed": result.crossed,
        "fall_time_s": result.fall_time_s,
        "peak_impact_N": result.peak_impact_N,
        "max_landing_height_error_m": result.max_landing_height_error_m,
        "waited_s": result.waited_s,
        # The hardest landing on ground the plan did not predict (the unknown step), and
        # the hardest on predicted ground [N]; None where the walk had none.
        "unpredicted_peak_N": max(unpredicted) if unpredicted else None,
        "predicted_peak_N": max(predicted) if predicted else None,
        "stance_reference": params.stance_reference,
        "touchdown_rate_m_per_s": None
        if math.isinf(params.touchdown_rate)
        else params.touchdown_rate,
        "foot_rise_ratio": gait.foot_rise_ratio,
        "single_support_s": gait.single_support_duration,
        "contact_force_N": None if landing == "off" else params.contact_force,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--terrain", default="step-up,step-down")
    parser.add_argument("--heights", default="0.04")
    parser.add_argument("--landing", default="pi,off")
    parser.add_argument("--feet", default="pcfs")
    parser.add_argument("--positions", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--com-observer",
        choices=tuple(COM_OBSERVERS),
        help="the stabilizer's CoM (default: zmp on pcfs feet, kinematic on rigid ones)",
    )
    add_landing_options(parser)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    check_counts(parser, args, "positions", "workers")
    landings = args.landing.split(",")
    options = check_landing_options(parser, args, landings)
    try:
        heights = [float(h) for h in args.heights.split(",")]
    except ValueError:
        parser.error(f"--heights must be comma-separated heights [m], got {args.heights!r}")
    if any(not h > 0.0 for h in heights):
        parser.error(f"--heights must be > 0, got {args.heights!r}")
    tasks = [
        (terrain, h, landing, feet, d, args.com_observer, options)
        for terrain in args.terrain.split(",")
        for h in heights
        for landing in landings
        for feet in args.feet.split(",")
        for d in distances(args.positions)
    ]
    start = time.perf_counter()
    rows = run_tasks(episode, tasks, args.workers)
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        key = (row["terrain"], row["height_m"], row["landing"], row["feet"], row["com_observer"])
        groups.setdefault(key, []).append(row)
    summary = []
    for (terrain, h, landing, feet, observer), group in groups.items():
        peaks = [r["peak_impact_N"] for r in group if r["peak_impact_N"] is not None]
        errors = [
            r["max_landing_height_error_m"]
            for r in group
            if r["crossed"] and r["max_landing_height_error_m"] is not None
        ]
        harder = harder_than_predicted(group)
        unknown = sorted(r["unpredicted_peak_N"] for r in group if r["unpredicted_peak_N"])
        summary.append(
            {
                "terrain": terrain,
                "height_m": h,
                "landing": landing,
                "feet": feet,
                "com_observer": observer,
                "crossed": sum(r["crossed"] for r in group),
                "positions": len(group),
                "crossed_at_m": [r["distance_m"] for r in group if r["crossed"]],
                "median_peak_impact_N": sorted(peaks)[len(peaks) // 2] if peaks else None,
                # the unknown step's landing, over the positions (upper median) [N]
                "median_unpredicted_peak_N": unknown[len(unknown) // 2] if unknown else None,
                "max_felt_height_error_when_crossed_m": max(errors) if errors else None,
                # Courses whose unknown-step landing was harder than every landing on
                # predicted ground: the force control did not find the step softly.
                "harder_than_predicted": len(harder),
                "harder_than_predicted_at_m": harder,
            }
        )
    wall = time.perf_counter() - start
    if args.json:
        observers = sorted({s["com_observer"] for s in summary})
        observer = observers[0] if len(observers) == 1 else "by feet"
        out = {"com_observer": observer, "wall_time_s": wall, "conditions": summary}
        out |= options.json_keys()
        print(json.dumps({**out, "episodes": rows}))
        return
    print(f"landing options: {options.describe()}")
    print(
        f"{'terrain':10s} {'h [m]':>6s} {'landing':8s} {'feet':5s} crossed  peak [N]  "
        "unknown [N]  felt err  harder"
    )
    for s in summary:
        peak = s["median_peak_impact_N"]
        unknown = s["median_unpredicted_peak_N"]
        err = s["max_felt_height_error_when_crossed_m"]
        print(
            f"{s['terrain']:10s} {s['height_m']:6.3f} {s['landing']:8s} {s['feet']:5s} "
            f"{s['crossed']}/{s['positions']}      "
            f"{'-' if peak is None else f'{peak:7.0f}'}  "
            f"{'-' if unknown is None else f'{unknown:11.0f}'}  "
            f"{'-' if err is None else f'{1e3 * err:.1f} mm':>8s}  "
            f"{s['harder_than_predicted']}/{s['positions']}"
        )
    print(f"wall time {wall:.0f} s")


if __name__ == "__main__":
    main()
