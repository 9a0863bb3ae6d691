"""Why the plan's clock waits for landings on random step fields.

Walks ``--episodes`` seeds of the random step field (default: the 4 cm field of the stress
campaign) with the landing phase on and reads every landing the plan's clock waited for
from the episode's landing log:

* how long the clock held [s] (at most ``LandingParams.max_wait``);
* whether the foot searched while it held: ``F_r`` above zero at some step of the wait
  (past the planned touchdown the reference is the search force, or the contact force
  once the foot has touched, and the integral reaches down); a wait with ``F_r`` at zero
  throughout is the bug fixed in the revision of "The waiting foot's search"
  (``docs/unknown-terrain-experiments.md``);
* the foot's true touchdown (MuJoCo) against the planned one: *late* (after it: the
  ground is lower than the plan, or the foot lags its command) or *early* (the foot had
  touched before it, yet did not carry the contact force in time), with the load it
  carried at the planned touchdown.

It prints a line per episode and a summary of the waits longer than ``--long``.

    python benchmarks/bench_landing_waits.py [--height 0.04] [--episodes 20] [--seed0 0]
        [--duration 60] [--long 0.05] [--landing pi] [--workers 2] [--json]
"""

from __future__ import annotations

import json
import time

import numpy as np
from _options import check_counts, field_parser

from biped.campaign import run_tasks
from walking.landing import LANDING_MODES


def classify(row: dict) -> dict | None:
    """The wait of one landing-log row, or None if the plan's clock did not wait for it.

    Returns ``waited_s``, ``searched`` (``F_r`` > 0 at some traced step of the wait),
    ``lateness_s`` (true touchdown minus planned touchdown [s]; None if the foot never
    touched) and ``force_at_plan_N`` (the filtered load at the planned touchdown [N]).
    """
    waited = float(row["waited_s"] or 0.0)
    if waited <= 0.0:
        return None
    planned = float(row["planned_touchdown_time_s"])
    t = np.asarray(row["trace"]["t"], dtype=float)
    f_ref = np.asarray(row["trace"]["force_ref"], dtype=float)
    force = np.asarray(row["trace"]["force"], dtype=float)
    during = (t >= planned - 1e-9) & (t <= planned + waited + 1e-9)
    at_plan = np.flatnonzero(t >= planned - 1e-9)
    true_td = row["true_touchdown_time_s"]
    return {
        "waited_s": waited,
        "searched": bool(during.any() and float(f_ref[during].max()) > 0.0),
        "lateness_s": None if true_td is None else float(true_td) - planned,
        "force_at_plan_N": float(force[at_plan[0]]) if at_plan.size else None,
    }


def summarize(waits: list[dict], long: float) -> dict:
    """Counts over the waits (``classify`` results) of a set of episodes."""
    longs = [w for w in waits if w["waited_s"] > long]
    late = [w for w in longs if w["lateness_s"] is not None and w["lateness_s"] > 0.0]
    early = [w for w in longs if w["lateness_s"] is not None and w["lateness_s"] <= 0.0]

    def median(values: list) -> float | None:
        return float(np.median(values)) if values else None

    return {
        "waits": len(waits),
        "median_wait_s": median([w["waited_s"] for w in waits]),
        "waits_without_search": sum(not w["searched"] for w in waits),
        "long_waits": len(longs),
        "long_waits_late_touchdown": len(late),
        "median_lateness_s": median([w["lateness_s"] for w in late]),
        "long_waits_touched_before_plan": len(early),
        "median_force_at_plan_touched_before_N": median([w["force_at_plan_N"] for w in early]),
        "long_waits_never_touched": sum(w["lateness_s"] is None for w in longs),
    }


def episode(args: tuple) -> dict:
    height, seed, landing, duration = args
    from biped.episodes import run_walk
    from biped.terrain import make_terrain

    terrain = make_terrain("random-steps", height=height, seed=seed)
    result = run_walk(terrain=terrain, duration=duration, landing=landing, seed=seed)
    waits = [w for w in map(classify, result.landing_log) if w is not None]
    return {
        "seed": seed,
        "crossed": result.crossed,
        "fall_time_s": result.fall_time_s,
        "landings": len(result.landing_log),
        "waits": waits,
    }


def main() -> None:
    parser = field_parser(__doc__)
    # The flat-ground walker (off) never waits.
    modes = [mode for mode in LANDING_MODES if mode != "off"]
    parser.add_argument("--landing", default="pi", choices=modes)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--long", type=float, default=0.05)
    args = parser.parse_args()
    check_counts(parser, args, "episodes", "workers")
    if not args.duration > 0.0 or not args.long >= 0.0:
        parser.error(f"--duration must be > 0 and --long >= 0, got {args.duration}, {args.long}")
    tasks = [
        (args.height, seed, args.landing, args.duration)
        for seed in range(args.seed0, args.seed0 + args.episodes)
    ]
    start = time.perf_counter()
    rows = run_tasks(episode, tasks, args.workers)
    summary = {
        "height_m": args.height,
        "landing": args.landing,
        "episodes": len(rows),
        "crossed": sum(r["crossed"] for r in rows),
        "landings": sum(r["landings"] for r in rows),
        "long_s": args.long,
        **summarize([w for r in rows for w in r["waits"]], args.long),
        "wall_time_s": time.perf_counter() - start,
    }
    if args.json:
        print(json.dumps({"summary": summary, "episodes": rows}))
        return
    print("seed  outcome        landings  waits  longer than --long  without search")
    for r in rows:
        if r["crossed"]:
            outcome = "crossed"
        elif r["fall_time_s"] is None:
            outcome = "not crossed"
        else:
            outcome = f"fell {r['fall_time_s']:.1f} s"
        longs = sum(w["waited_s"] > args.long for w in r["waits"])
        blind = sum(not w["searched"] for w in r["waits"])
        print(
            f"{r['seed']:4d}  {outcome:13s}  {r['landings']:8d}  {len(r['waits']):5d}  "
            f"{longs:18d}  {blind:14d}"
        )
    s = summary

    def ms(value: float | None) -> str:
        return "-" if value is None else f"{1e3 * value:.0f} ms"

    force = s["median_force_at_plan_touched_before_N"]
    print(
        f"{s['crossed']}/{s['episodes']} crossed; {s['landings']} landings, {s['waits']} waited "
        f"(median {ms(s['median_wait_s'])}), {s['waits_without_search']} of them without a "
        f"search; {s['long_waits']} waited over {1e3 * args.long:.0f} ms: "
        f"{s['long_waits_late_touchdown']} touched down after the planned touchdown (median "
        f"{ms(s['median_lateness_s'])} late), {s['long_waits_touched_before_plan']} had "
        f"touched before it (median load then "
        f"{'-' if force is None else f'{force:.0f} N'}), {s['long_waits_never_touched']} never "
        f"touched; wall time {s['wall_time_s']:.0f} s"
    )


if __name__ == "__main__":
    main()
