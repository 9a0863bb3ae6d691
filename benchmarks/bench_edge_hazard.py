"""Per-edge fall risk on random step fields, by the height of the edge.

Walks ``--episodes`` seeds of the random step field (default: the 4 cm field of the
stress campaign) with ``run_course`` (the campaign's episode) and counts, for each bin of
edge height ``|Δh|``:

* the edges *reached*: those a foot's toes got to (the edge lies behind the foremost toe
  position of the episode);
* the *falls* put on an edge: at the pelvis's last excursion beyond ``--tilt-deg`` before
  a fall (the one it did not recover from), the edge nearest to the toes of either foot.

``falls / reached`` is the risk that an edge of that height ends the walk. A 5 m field has
twenty edges; crossing 19 of 20 fields needs a risk of about 0.26 % an edge. The
attribution is a proximity rule, not a cause: a fall that began at one edge and ended on
the next is put on the next.

    python benchmarks/bench_edge_hazard.py [--height 0.04] [--episodes 20] [--seed0 0]
        [--landing pi] [--tilt-deg 8] [--bins 0.01,0.02,0.03] [--workers 2] [--json]
"""

from __future__ import annotations

import json
import math
import time

from _options import check_counts, field_parser

from biped.campaign import run_tasks


def terrain_edges(terrain) -> list[tuple[float, float]]:
    """The edges of a terrain of blocks: ``(x [m], rise [m])`` where the height changes.

    The ground before the first block is at 0; a rise is the height after the edge less
    the height before it. Neighbouring blocks of the same height make no edge.
    """
    edges = []
    level, end = 0.0, None
    for block in terrain.blocks:
        if end is not None and block.x0 > end + 1e-9:
            level = 0.0  # a gap between blocks: the floor
        rise = float(block.height) - level
        if abs(rise) > 1e-9:
            edges.append((float(block.x0), rise))
        level, end = float(block.height), float(block.x1)
    return edges


def nearest_edge(
    edges: list[tuple[float, float]], spans: list[tuple[float, float]]
) -> tuple[float, float, float] | None:
    """The edge nearest to any of the feet: ``(x, rise, distance)`` [m].

    Args:
        edges: ``(x, rise)`` of each edge [m].
        spans: Per foot, the ``(x_min, x_max)`` of its toes [m]; an edge inside a span is at
            distance 0.
    """
    best = None
    for x, rise in edges:
        for lo, hi in spans:
            d = 0.0 if lo <= x <= hi else min(abs(x - lo), abs(x - hi))
            if best is None or d < best[2]:
                best = (x, rise, d)
    return best


def hazard_by_height(
    reached: list[float], fallen: list[float], bins: list[float]
) -> list[dict[str, float]]:
    """Per bin of ``|rise|``: edges reached, falls put on them, and the risk.

    Args:
        reached: Rise of every edge reached, over all episodes [m].
        fallen: Rise of the edge each fall was put on [m].
        bins: Inner bin limits of ``|rise|`` [m], increasing; the last bin is open.
    """
    limits = [0.0, *bins, math.inf]
    rows = []
    for lo, hi in zip(limits[:-1], limits[1:], strict=True):
        n = sum(lo <= abs(r) < hi for r in reached)
        k = sum(lo <= abs(r) < hi for r in fallen)
        up_n = sum(lo <= abs(r) < hi and r > 0 for r in reached)
        up_k = sum(lo <= abs(r) < hi and r > 0 for r in fallen)
        rows.append(
            {
                "min_m": lo,
                "max_m": hi,
                "reached": n,
                "reached_up": up_n,
                "falls": k,
                "falls_up": up_k,
                "risk": k / n if n else None,
            }
        )
    return rows


def episode(args: tuple) -> dict:
    height, seed, landing, tilt_deg = args
    from biped.episodes import run_course
    from biped.g1 import FOOT_SIDES, TOES
    from biped.terrain import make_terrain

    state = {"above": False, "spans": None, "front": -math.inf, "toe_sites": None}

    def watch(sim) -> None:
        data, model = sim.data, sim.model
        if state["toe_sites"] is None:  # the toes' contact-point sites, per foot
            state["toe_sites"] = [
                [model.site(f"{side}_toe_{toe}").id for toe in TOES] for side in FOOT_SIDES
            ]
        spans = []
        for sites in state["toe_sites"]:
            x = data.site_xpos[sites, 0]
            spans.append((float(x.min()), float(x.max())))
        state["front"] = max(state["front"], max(hi for _, hi in spans))
        tilted = sim.truth.tilt_deg(data) > tilt_deg
        if tilted and not state["above"]:
            state["spans"] = spans
        state["above"] = tilted

    terrain = make_terrain("random-steps", height=height, seed=seed)
    result = run_course("random-steps", height, seed=seed, landing=landing, frame_callback=watch)
    edges = terrain_edges(terrain)
    reached = [rise for x, rise in edges if x <= state["front"]]
    edge = None
    if result.fell and state["spans"] is not None:
        edge = nearest_edge(edges, state["spans"])
    fall_edge = None
    if edge is not None:
        fall_edge = {"x_m": edge[0], "rise_m": edge[1], "distance_m": edge[2]}
    return {
        "seed": seed,
        "crossed": bool(result.crossed),
        "fell": bool(result.fell),
        "reached_rises_m": reached,
        "fall_edge": fall_edge,
    }


def main() -> None:
    parser = field_parser(__doc__)
    parser.add_argument("--landing", default="pi")
    parser.add_argument("--tilt-deg", type=float, default=8.0)
    parser.add_argument("--bins", default="0.01,0.02,0.03")
    args = parser.parse_args()
    check_counts(parser, args, "episodes", "workers")
    if not args.tilt_deg > 0.0:
        parser.error(f"--tilt-deg must be > 0, got {args.tilt_deg}")
    try:
        bins = [float(b) for b in args.bins.split(",")]
    except ValueError:
        parser.error(f"--bins must be comma-separated heights [m], got {args.bins!r}")
    if any(b <= 0.0 for b in bins) or bins != sorted(bins):
        parser.error(f"--bins must be positive and increasing, got {args.bins!r}")
    tasks = [
        (args.height, seed, args.landing, args.tilt_deg)
        for seed in range(args.seed0, args.seed0 + args.episodes)
    ]
    start = time.perf_counter()
    rows = run_tasks(episode, tasks, args.workers)
    reached = [rise for r in rows for rise in r["reached_rises_m"]]
    fallen = [r["fall_edge"]["rise_m"] for r in rows if r["fall_edge"] is not None]
    table = hazard_by_height(reached, fallen, bins)
    summary = {
        "height_m": args.height,
        "landing": args.landing,
        "episodes": len(rows),
        "crossed": sum(r["crossed"] for r in rows),
        "falls": sum(r["fell"] for r in rows),
        "falls_put_on_an_edge": len(fallen),
        "edges_reached": len(reached),
        "risk_per_edge": len(fallen) / len(reached) if reached else None,
        "by_height": table,
        "wall_time_s": time.perf_counter() - start,
    }
    if args.json:
        print(json.dumps({"summary": summary, "episodes": rows}))
        return
    for r in rows:
        e = r["fall_edge"]
        if e is not None:
            print(
                f"seed {r['seed']:3d}: fell; nearest edge at x = {e['x_m']:.3f} m, "
                f"rise {100 * e['rise_m']:+.1f} cm, {100 * e['distance_m']:.1f} cm from the toes"
            )
    print("|rise| [cm]   edges reached (up)   falls (up)   risk per edge")
    for b in table:
        hi = "" if math.isinf(b["max_m"]) else f"{100 * b['max_m']:.0f}"
        risk = "-" if b["risk"] is None else f"{100 * b['risk']:.1f} %"
        print(
            f"{100 * b['min_m']:3.0f} - {hi:3s}     {b['reached']:5d} ({b['reached_up']:4d})"
            f"        {b['falls']:3d} ({b['falls_up']:3d})    {risk}"
        )
    s = summary
    risk = "-" if s["risk_per_edge"] is None else f"{100 * s['risk_per_edge']:.1f} %"
    print(
        f"{s['crossed']}/{s['episodes']} crossed; {s['falls_put_on_an_edge']} falls over "
        f"{s['edges_reached']} edges reached: {risk} an edge; wall time {s['wall_time_s']:.0f} s"
    )


if __name__ == "__main__":
    main()
