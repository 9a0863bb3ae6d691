"""Wall time of campaign episodes: the 5 m random step field at 0.2 m/s, one core.

Runs ``biped.episodes.run_course("random-steps", --height, seed)`` for ``--episodes``
seeds from ``--seed0`` in this process, one after the other, and prints each one's wall
and CPU time, its simulated time and outcome, and the process's peak memory (target: at
most 4 s of wall time an episode). With ``--profile``, the first episode again under
cProfile: its top functions.

    python benchmarks/bench_course_episode.py [--episodes 3] [--seed0 0] [--profile] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

from biped.episodes import run_course

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _profiling import peak_rss_mib, print_top, profiled  # noqa: E402

TARGET_WALL_S = 4.0


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--height", type=float, default=0.04, help="step height [m]")
    parser.add_argument("--episodes", type=int, default=3, help="how many seeds")
    parser.add_argument("--seed0", type=int, default=0, help="the first seed")
    parser.add_argument(
        "--profile", action="store_true", help="also list the top functions (cProfile)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.exit(2, f"--episodes: {args.episodes!r} is not >= 1\n")
    if args.seed0 < 0:
        parser.exit(2, f"--seed0: {args.seed0!r} is not >= 0\n")
    if not 0.0 <= args.height <= 0.2:
        parser.exit(2, f"--height: {args.height!r} is not in [0, 0.2] m\n")

    rows = []
    for seed in range(args.seed0, args.seed0 + args.episodes):
        wall, cpu = time.perf_counter(), time.process_time()
        result = run_course("random-steps", args.height, seed=seed)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        rows.append(
            {
                "seed": seed,
                "wall_time_s": wall,
                "cpu_time_s": cpu,
                "loop_wall_time_s": result.wall_time_s,
                "sim_time_s": result.sim_time_s,
                "crossed": result.crossed,
                "fell": result.fell,
            }
        )
    out = {
        "episodes": rows,
        "mean_wall_time_s": statistics.fmean(r["wall_time_s"] for r in rows),
        "max_wall_time_s": max(r["wall_time_s"] for r in rows),
        "target_wall_time_s": TARGET_WALL_S,
        "peak_rss_MiB": peak_rss_mib(),
        "load_average_1min": os.getloadavg()[0],
    }
    if args.profile:
        _, out["top_functions"] = profiled(
            lambda: run_course("random-steps", args.height, seed=args.seed0)
        )
    if args.json:
        print(json.dumps(out))
        return
    print(f"random-steps {args.height * 100:g} cm, 0.2 m/s (target <= {TARGET_WALL_S:g} s wall):")
    for r in rows:
        outcome = "crossed" if r["crossed"] else ("FELL" if r["fell"] else "timed out")
        print(
            f"  seed {r['seed']:3d}: {r['wall_time_s']:6.2f} s wall, {r['cpu_time_s']:6.2f} s CPU "
            f"for {r['sim_time_s']:5.1f} s simulated ({outcome})"
        )
    print(f"mean {out['mean_wall_time_s']:.2f} s, max {out['max_wall_time_s']:.2f} s wall")
    print(f"peak memory: {out['peak_rss_MiB']:.0f} MiB resident (the whole process)")
    print(f"load       : {out['load_average_1min']:.2f} (1 min average, {os.cpu_count()} CPUs)")
    if args.profile:
        print_top(out["top_functions"])


if __name__ == "__main__":
    main()
