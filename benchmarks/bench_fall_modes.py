"""How the G1 falls on random step fields: which way, on what support, during which landing.

Walks ``--episodes`` seeds of a terrain (default: the 4 cm random step field of the
stress campaign) and, for each episode that falls, records the instant the pelvis last
tilted beyond ``--tilt-deg`` before the fall (the excursion it did not recover from):

* the direction: ``lateral`` (roll larger than pitch), ``forward`` or ``backward``;
* the support at that instant, from MuJoCo's contacts: the load of each foot and which of
  its toes touch (``fl fr rl rr``; ``x`` touching, ``.`` not);
* the landing in progress: its side, how long the plan's clock waited for it [s], and
  whether it had touched down before the tilt;
* the worst felt-ground error (felt toe against its true contact) of the landings in the
  2 s before the tilt [m].

It prints one line per fallen episode and a summary (how many falls of each direction,
how many with a wait for a late landing in progress, how many on a foot bearing on one
side or one end of its toes only, how many on one bearing on a diagonal of them).

    python benchmarks/bench_fall_modes.py [--terrain random-steps] [--height 0.04]
        [--episodes 20] [--seed0 0] [--landing pi] [--tilt-deg 8] [--workers 2]
        [--stance-reference] [--touchdown-rate 0.1] [--foot-rise-ratio 0]
        [--contact-force 50] [--single-support 0.35] [--json]

``--stance-reference``, ``--touchdown-rate`` [m/s] and ``--contact-force`` [N] go to the
landing (``LandingParams``; not with ``--landing off``), ``--foot-rise-ratio`` and
``--single-support`` [s] to the gait (``GaitParams``), as in ``biped stress``.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
from _options import (
    add_landing_options,
    check_landing_options,
    field_parser,
    parse_field_args,
    walk_params,
)

from biped.campaign import run_tasks
from walking.landing import LANDING_MODES

#: Toe patterns (``TOES`` order fl, fr, rl, rr) of a foot bearing on one side or one end.
EDGE_PATTERNS = {"x.x.", ".x.x", "xx..", "..xx", "x...", ".x..", "..x.", "...x"}
#: ... and on a diagonal (front left with rear right, or front right with rear left): a line
#: of support too, about which the foot rolls and pitches at once.
DIAGONAL_PATTERNS = {"x..x", ".xx."}


def direction(roll_deg: float, pitch_deg: float) -> str:
    """``lateral`` when the roll is the larger tilt, else ``forward`` / ``backward``."""
    if abs(roll_deg) >= abs(pitch_deg):
        return "lateral"
    return "forward" if pitch_deg > 0.0 else "backward"


def pattern(heights) -> str:
    """``x`` for each toe touching (finite contact height), ``.`` for one in the air."""
    return "".join("x" if np.isfinite(h) else "." for h in heights)


def episode(args: tuple) -> dict:
    terrain_name, height, seed, landing, tilt_deg, duration, options = args
    from biped.episodes import run_walk
    from biped.terrain import make_terrain

    params, gait = walk_params(landing, options)

    first: dict = {}  # the last excursion beyond tilt_deg so far (the one that fell)
    above = [False]

    def watch(sim) -> None:
        data, model = sim.data, sim.model
        R = data.xmat[model.body("pelvis").id].reshape(3, 3)
        pitch = math.degrees(math.atan2(-R[2, 0], R[2, 2]))
        roll = math.degrees(math.atan2(R[2, 1], R[2, 2]))
        tilted = max(abs(roll), abs(pitch)) > tilt_deg
        if tilted and not above[0]:
            contacts = sim.truth.contacts(data)
            loads, toes = contacts.feet(), contacts.toe_heights()
            first.update(
                time_s=float(data.time),
                roll_deg=roll,
                pitch_deg=pitch,
                load_N={side: float(loads[side][0]) for side in loads},
                toes={side: pattern(toes[side]) for side in toes},
            )
        above[0] = tilted

    terrain = make_terrain(terrain_name, height=height, seed=seed)
    result = run_walk(
        terrain=terrain,
        duration=duration,
        landing=params,
        gait=gait,
        seed=seed,
        frame_callback=watch,
    )
    row = {
        "seed": seed,
        "crossed": result.crossed,
        "fell": result.fell,
        "fall_time_s": result.fall_time_s,
        "distance_m": result.distance_m,
    }
    if result.fell and first:
        t = first["time_s"]
        started = [r for r in result.landing_log if r["start_time_s"] <= t]
        current = started[-1] if started else None
        touched = current is not None and current["touchdown_time_s"] is not None
        bearing = [side for side, load in first["load_N"].items() if load > 50.0]
        recent = [
            r["height_error_m"]
            for r in started
            if r["start_time_s"] >= t - 2.0 and r["height_error_m"] is not None
        ]
        row.update(
            tilt=first,
            direction=direction(first["roll_deg"], first["pitch_deg"]),
            landing_side=None if current is None else current["side"],
            landing_waited_s=None if current is None else current["waited_s"],
            landing_touched_before_tilt=touched and current["touchdown_time_s"] <= t,
            on_edge=any(first["toes"][side] in EDGE_PATTERNS for side in bearing),
            on_diagonal=any(first["toes"][side] in DIAGONAL_PATTERNS for side in bearing),
            felt_error_before_m=max(recent) if recent else None,
        )
    return row


def main() -> None:
    parser = field_parser(__doc__)
    parser.add_argument("--terrain", default="random-steps")
    parser.add_argument("--landing", default="pi", choices=LANDING_MODES)
    parser.add_argument("--tilt-deg", type=float, default=8.0)
    parser.add_argument("--duration", type=float, default=60.0)
    add_landing_options(parser)
    args = parse_field_args(parser)
    options = check_landing_options(parser, args, [args.landing])
    if not args.tilt_deg > 0.0 or not args.duration > 0.0:
        parser.error(f"--tilt-deg and --duration must be > 0, got {args.tilt_deg}, {args.duration}")
    tasks = [
        (args.terrain, args.height, seed, args.landing, args.tilt_deg, args.duration, options)
        for seed in range(args.seed0, args.seed0 + args.episodes)
    ]
    start = time.perf_counter()
    rows = run_tasks(episode, tasks, args.workers)
    falls = [r for r in rows if r["fell"] and "direction" in r]
    waits = [r for r in falls if (r["landing_waited_s"] or 0.0) > 0.05]
    summary = {
        "terrain": args.terrain,
        "height_m": args.height,
        "landing": args.landing,
        **options.json_keys(),
        "episodes": len(rows),
        "crossed": sum(r["crossed"] for r in rows),
        "falls": len(falls),
        "falls_without_tilt": sum(r["fell"] and "direction" not in r for r in rows),
        "lateral": sum(r["direction"] == "lateral" for r in falls),
        "forward": sum(r["direction"] == "forward" for r in falls),
        "backward": sum(r["direction"] == "backward" for r in falls),
        "during_a_wait": len(waits),
        "on_an_edge_of_the_toes": sum(r["on_edge"] for r in falls),
        "on_a_diagonal_of_the_toes": sum(r["on_diagonal"] for r in falls),
        "felt_off_by_over_5mm_before": sum(
            (r["felt_error_before_m"] or 0.0) > 0.005 for r in falls
        ),
        "wall_time_s": time.perf_counter() - start,
    }
    if args.json:
        print(json.dumps({"summary": summary, "episodes": rows}))
        return
    print(f"landing {args.landing}: {options.describe()}")
    print(
        "seed  tilt t [s]  direction  roll/pitch [deg]  toes L / R   landing  waited [s]"
        "  felt err [mm]"
    )
    for r in falls:
        tilt = r["tilt"]
        felt = r["felt_error_before_m"]
        felt_mm = "-" if felt is None else f"{1e3 * felt:.1f}"
        print(
            f"{r['seed']:4d}  {tilt['time_s']:9.2f}  {r['direction']:9s}  "
            f"{tilt['roll_deg']:5.1f} / {tilt['pitch_deg']:5.1f}    "
            f"{tilt['toes']['left']} / {tilt['toes']['right']}  "
            f"{r['landing_side'] or '-':7s}  {r['landing_waited_s'] or 0.0:.3f}      "
            f"{felt_mm}"
        )
    s = summary
    print(
        f"{s['crossed']}/{s['episodes']} crossed; {s['falls']} falls: {s['lateral']} lateral, "
        f"{s['forward']} forward, {s['backward']} backward; {s['during_a_wait']} during a wait "
        f"of over 0.05 s; {s['on_an_edge_of_the_toes']} on a foot bearing on an edge of its "
        f"toes, {s['on_a_diagonal_of_the_toes']} on a diagonal; "
        f"{s['felt_off_by_over_5mm_before']} with the felt ground off by over 5 mm in the "
        f"2 s before; wall time {s['wall_time_s']:.0f} s"
    )


if __name__ == "__main__":
    main()
