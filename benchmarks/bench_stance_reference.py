"""The random step fields with the swing and the CoM height planned from the felt ground or
from the stance foot's command (``LandingParams.stance_reference``), seed by seed.

Each seed of the field is walked twice with the ``pi`` landing, as ``biped stress`` walks
it (``run_course``): with the default (the stance foot's felt height) and with the stance
foot's command ``stance_depth`` above its ground, with ``--touchdown-rate`` also
``LandingParams.touchdown_rate`` [m/s]. Prints, for each, the courses crossed, the seeds
that fell, the median and the count within 5 mm of the worst felt toe, and the median
peak impact.

    python benchmarks/bench_stance_reference.py [--height 0.04] [--episodes 20]
        [--seed0 0] [--touchdown-rate 0.1] [--workers 2] [--json]
"""

from __future__ import annotations

import json
import math
import statistics
import time

from _options import field_parser, paired_tasks, parse_field_args

from biped.campaign import run_tasks

#: The felt-ground tolerance of the issue [m].
FELT_TOLERANCE = 0.005


def episode(args: tuple) -> dict:
    height, seed, stance_reference, rate = args
    from biped.episodes import run_course
    from walking.landing import LandingParams

    rate = rate if stance_reference else math.inf
    landing = LandingParams(stance_reference=stance_reference, touchdown_rate=rate)
    result = run_course("random-steps", height, seed, landing=landing)
    return {
        "seed": seed,
        "stance_reference": stance_reference,
        "crossed": bool(result.crossed and not result.fell),
        "max_landing_height_error_m": result.max_landing_height_error_m,
        "peak_impact_N": result.peak_impact_N,
    }


def summarize(rows: list[dict]) -> dict:
    """Crossed count, falling seeds and felt and peak medians of one setting's rows."""
    errors = [r["max_landing_height_error_m"] for r in rows]
    errors = [e for e in errors if e is not None]
    peaks = [r["peak_impact_N"] for r in rows if r["peak_impact_N"] is not None]
    return {
        "episodes": len(rows),
        "crossed": sum(r["crossed"] for r in rows),
        "not_crossed_seeds": sorted(r["seed"] for r in rows if not r["crossed"]),
        "median_worst_felt_error_m": statistics.median(errors) if errors else None,
        "within_5mm": sum(e <= FELT_TOLERANCE for e in errors),
        "median_peak_impact_N": statistics.median(peaks) if peaks else None,
    }


def main() -> None:
    parser = field_parser(__doc__)
    parser.add_argument("--touchdown-rate", type=float, default=math.inf)
    args = parse_field_args(parser)
    if not args.touchdown_rate > 0.0:
        parser.error(f"--touchdown-rate must be > 0, got {args.touchdown_rate}")
    tasks = [(*task, args.touchdown_rate) for task in paired_tasks(args)]
    start = time.perf_counter()
    rows = run_tasks(episode, tasks, args.workers)
    out = {
        "height_m": args.height,
        "seed0": args.seed0,
        "touchdown_rate_m_per_s": None if math.isinf(args.touchdown_rate) else args.touchdown_rate,
        "felt": summarize([r for r in rows if not r["stance_reference"]]),
        "stance_reference": summarize([r for r in rows if r["stance_reference"]]),
        "wall_time_s": time.perf_counter() - start,
    }
    if args.json:
        print(json.dumps({**out, "episodes": rows}))
        return
    print(f"H = {args.height} m, seeds {args.seed0}..{args.seed0 + args.episodes - 1}:")
    option = "stance command"
    if not math.isinf(args.touchdown_rate):
        option += f" + touchdown rate {args.touchdown_rate:g} m/s"
    for key, label in (("felt", "felt ground"), ("stance_reference", option)):
        s = out[key]
        felt = s["median_worst_felt_error_m"]
        peak = s["median_peak_impact_N"]
        print(
            f"  {label:15s}: crossed {s['crossed']}/{s['episodes']} "
            f"(not: {s['not_crossed_seeds']}); worst felt toe median "
            f"{'-' if felt is None else f'{1e3 * felt:.1f} mm'}, {s['within_5mm']} within 5 mm; "
            f"median peak {'-' if peak is None else f'{peak:.0f} N'}"
        )
    print(f"wall time {out['wall_time_s']:.0f} s")


if __name__ == "__main__":
    main()
