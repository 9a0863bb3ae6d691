"""Random step fields with longer footholds: is it the edges' number or the edges?

Walks the campaign's 5 m random step field (``run_course``, the episode of ``biped
stress``) on the same seeds with footholds of each ``--runs`` length, for each
``--landings`` controller, and reports per length the crossings, their 95 % Wilson
interval, the edges a course has and the fall risk per edge that the crossing rate
implies: a course of ``n`` edges crossed at a rate ``p`` survives each edge with
``p^(1/n)``, so the risk per edge is ``1 - p^(1/n)``. If the risk per edge stays the same
while the edges thin out, what fails is the crossing of an edge, not their density.

    python benchmarks/bench_foothold_length.py [--runs 0.25,0.35,0.5] [--landings pi,off]
        [--height 0.04] [--episodes 20] [--seed0 0] [--workers 2] [--plot PNG] [--json]
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from _options import check_counts, field_parser
from bench_edge_hazard import terrain_edges

from biped.campaign import run_tasks
from pcfs.clitools import check_output_file
from pcfs.errors import PcfsError


def episode(args: tuple) -> dict:
    height, run, landing, seed = args
    from biped.episodes import run_course

    result = run_course("random-steps", height, seed=seed, landing=landing, run=run)
    return {
        "run_m": run,
        "landing": landing,
        "seed": seed,
        "crossed": bool(result.crossed),
        "distance_m": result.distance_m,
    }


def edges(height: float, run: float, seed: int) -> int:
    """The edges of a field: where its height changes (``bench_edge_hazard``'s) [-]."""
    from biped.terrain import make_terrain

    return len(terrain_edges(make_terrain("random-steps", height, seed=seed, run=run)))


def risk_per_edge(crossed: int, episodes: int, mean_edges: float) -> float | None:
    """``1 - p^(1/n)``: the fall risk per edge of a crossing rate ``p`` over ``n`` edges.

    None when nothing crossed (the rate then bounds the risk from below only).
    """
    if crossed == 0:
        return None
    return 1.0 - (crossed / episodes) ** (1.0 / mean_edges)


def _length(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"--runs: {text!r} is not a length in metres") from None


def _plot(rows: list[dict], path: Path) -> None:
    from matplotlib.figure import Figure

    from biped.campaign import wilson_interval

    fig = Figure(figsize=(5.6, 4.2), layout="constrained")
    ax = fig.subplots()
    for landing in dict.fromkeys(r["landing"] for r in rows):
        group = [r for r in rows if r["landing"] == landing]
        x = [100 * r["run_m"] for r in group]
        y = [r["success_rate"] for r in group]
        ci = [wilson_interval(r["crossed"], r["episodes"]) for r in group]
        yerr = [[p - lo for p, (lo, _) in zip(y, ci, strict=True)]]
        yerr.append([hi - p for p, (_, hi) in zip(y, ci, strict=True)])
        ax.errorbar(x, y, yerr=yerr, marker="o", capsize=3, label=landing)
    ax.set_xlabel("foothold length [cm]")
    ax.set_ylabel("courses crossed (95 % Wilson interval)")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    ax.legend(title="landing", fontsize=8)
    ax.set_title(f"random steps ±{100 * rows[0]['height_m']:g} cm, 5 m")
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = field_parser(__doc__)
    parser.add_argument("--runs", default="0.25,0.35,0.5", help="foothold lengths [m]")
    parser.add_argument("--landings", default="pi,off", help="landing controllers")
    parser.add_argument("--plot", help="write the success rate against length (PNG)")
    args = parser.parse_args()
    check_counts(parser, args, "episodes", "workers")
    try:
        runs = [_length(text) for text in args.runs.split(",")]
        landings = [text.strip() for text in args.landings.split(",")]
        plot = check_output_file("--plot", args.plot, (".png",))
        from biped.terrain import make_terrain
        from walking.landing import LandingParams

        for run in runs:
            make_terrain("random-steps", args.height, run=run)  # checks the length
        for landing in landings:
            LandingParams(mode=landing)  # checks the name
    except (ValueError, PcfsError) as error:
        parser.error(str(error))
    seeds = range(args.seed0, args.seed0 + args.episodes)
    tasks = [(args.height, run, landing, s) for run in runs for landing in landings for s in seeds]
    start = time.perf_counter()
    episodes = run_tasks(episode, tasks, args.workers)
    rows = []
    for run in runs:
        mean_edges = sum(edges(args.height, run, s) for s in seeds) / len(seeds)
        for landing in landings:
            group = [e for e in episodes if e["run_m"] == run and e["landing"] == landing]
            crossed = sum(e["crossed"] for e in group)
            rows.append(
                {
                    "height_m": args.height,
                    "run_m": run,
                    "landing": landing,
                    "episodes": len(group),
                    "crossed": crossed,
                    "success_rate": crossed / len(group),
                    "mean_edges": mean_edges,
                    "risk_per_edge": risk_per_edge(crossed, len(group), mean_edges),
                    "crossed_seeds": [e["seed"] for e in group if e["crossed"]],
                }
            )
    wall = time.perf_counter() - start
    if plot is not None:
        _plot(rows, plot)
    if args.json:
        print(json.dumps({"rows": rows, "wall_time_s": wall, "plot": args.plot}))
        return
    for r in rows:
        risk = "–" if r["risk_per_edge"] is None else f"{100 * r['risk_per_edge']:.1f} %"
        print(
            f"footholds {100 * r['run_m']:g} cm, {r['landing']}: {r['crossed']}/{r['episodes']}"
            f" crossed; {r['mean_edges']:.1f} edges a course; risk per edge {risk}"
        )
    print(f"wall time {wall:.0f} s" + (f"; plot {plot}" if plot else ""))


if __name__ == "__main__":
    main()
