"""Throughput of ``biped stress`` on 1 local worker process against N (default 2).

Runs the same small campaign (``--episodes`` seeds of one condition: real episodes of
``biped.episodes.run_course`` with ``--duration`` simulated seconds each, or with ``--fake``
a stand-in that burns one CPU second) on a dask LocalCluster of 1 worker process and
then of ``--workers`` processes, one thread each (``OMP_NUM_THREADS=1`` and the like).
Each cluster is started and its workers have imported the walking stack before the clock
starts; the timed part is ``run_campaign`` itself (episodes, results file, summary, plot).
Prints the wall times and the throughput ratio (target on a 2-core machine: >= 1.7), and
the same ratio for plain busy processes without dask, before and after: the ceiling that
whatever else runs on the machine leaves.

    python benchmarks/bench_stress_workers.py [--episodes 8] [--duration 3] [--fake] [--json]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import tempfile
import time

from distributed import Client

from biped.campaign import (
    RESULTS_FILE,
    CampaignSpec,
    EpisodeOutcome,
    load_results,
    local_cluster,
    run_campaign,
    run_episode,
)

TARGET_RATIO = 1.7


def _busy_seconds(seconds: float) -> int:
    """Spin for about ``seconds`` of CPU time; the work done (for the ceiling)."""
    end, work = time.process_time() + seconds, 0
    while time.process_time() < end:
        work += sum(range(10_000))
    return work


def fake_episode(condition, seed, duration):
    """One second of pure-Python CPU time, whatever the seed (pickled by value)."""
    _busy_seconds(1.0)
    return EpisodeOutcome("crossed", None, {"peak_impact_N": None})


def _ceiling_ratio(n_workers: int, seconds: float = 1.5) -> float:
    """Work per wall second of N plain processes over 1 (no dask): what the CPUs allow now."""
    ctx = multiprocessing.get_context("spawn")
    rates = []
    for n in (1, n_workers):
        with ctx.Pool(n) as pool:
            start = time.perf_counter()
            pool.map(_busy_seconds, [seconds] * n, chunksize=1)
            rates.append(n / (time.perf_counter() - start))
    return rates[1] / rates[0]


def _warm() -> None:
    """Import what an episode needs, so that no worker pays for it on the clock."""
    import biped.episodes  # noqa: F401
    import walking  # noqa: F401


def _timed_campaign(spec: CampaignSpec, n_workers: int, episode_fn, real: bool) -> dict:
    with local_cluster(n_workers) as cluster, Client(cluster) as client:
        client.wait_for_workers(n_workers)
        if real:
            client.run(_warm)
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            summary = run_campaign(
                spec, out, episode_fn=episode_fn, scheduler=cluster.scheduler_address
            )
            wall = time.perf_counter() - start
            rows = load_results(os.path.join(out, RESULTS_FILE))
    episode_s = [r["wall_clock"]["episode_s"] for r in rows]
    return {
        "workers": n_workers,
        "wall_time_s": wall,
        "episodes_per_s": summary["episodes_run"] / wall,
        # Longer episodes with more workers: the workers compete for the CPUs.
        "mean_episode_s": sum(episode_s) / len(episode_s) if episode_s else None,
        "episodes_run": summary["episodes_run"],
        "failed_to_run": summary["failed_to_run"],
        "successes": summary["conditions"][0]["successes"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=8, help="seeds of the one condition")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated s per episode")
    parser.add_argument("--workers", type=int, default=2, help="worker processes to compare")
    parser.add_argument("--fake", action="store_true", help="CPU-bound stand-in episodes")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    real = not args.fake
    spec = CampaignSpec(heights=(0.02,), episodes=args.episodes, duration=args.duration)
    episode_fn = run_episode if real else fake_episode
    import matplotlib.figure  # noqa: F401  (the summary plot: not on the first run's clock)

    load_before = os.getloadavg()
    ceiling_before = _ceiling_ratio(args.workers)
    one = _timed_campaign(spec, 1, episode_fn, real)
    many = _timed_campaign(spec, args.workers, episode_fn, real)
    ceiling_after = _ceiling_ratio(args.workers)
    ratio = one["wall_time_s"] / many["wall_time_s"]
    out = {
        "episode": "run_course" if real else "fake",
        "episodes": args.episodes,
        "duration_s": args.duration if real else None,
        "one_worker": one,
        "n_workers": many,
        "throughput_ratio": ratio,
        "target_ratio": TARGET_RATIO if args.workers == 2 else None,
        "meets_target": ratio >= TARGET_RATIO if args.workers == 2 else None,
        # N plain busy processes against 1, without dask, before and after: below N when
        # something else is using the CPUs (then the ratio above cannot reach its target).
        "cpu_ceiling_ratio": [ceiling_before, ceiling_after],
        "cpu_count": os.cpu_count(),
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
    }
    if args.json:
        print(json.dumps(out))
        return
    kind = f"run_course, {args.duration:g} s simulated" if real else "fake CPU-bound"
    print(f"{args.episodes} episodes ({kind}), {os.cpu_count()} CPUs")
    for run in (one, many):
        print(
            f"  {run['workers']} worker(s): {run['wall_time_s']:6.1f} s "
            f"({run['episodes_per_s']:.3f} episodes/s, {run['mean_episode_s']:.2f} s each, "
            f"{run['failed_to_run']} failed to run)"
        )
    verdict = ""
    if args.workers == 2:
        verdict = f" (target >= {TARGET_RATIO}: {'met' if out['meets_target'] else 'NOT met'})"
    print(f"throughput ratio {ratio:.2f}x{verdict}")
    print(
        f"CPU ceiling ({args.workers} plain processes / 1): {ceiling_before:.2f}x before, "
        f"{ceiling_after:.2f}x after; load average before {load_before[0]:.2f}, "
        f"after {out['load_average_after'][0]:.2f}"
    )


if __name__ == "__main__":
    main()
