"""Time the whole walking loop against MuJoCo stepping the same model alone.

Walks the G1 on PCFS feet forward at 0.2 m/s for ``--duration`` simulated seconds and
prints the real-time factor of the whole loop (physics, sensing and estimation, planning,
stabilizer and whole-body IK, scoring), the share of each stage, and MuJoCo alone on the
same model and number of steps (joint targets held). MuJoCo standing still with its
targets held is cheaper than MuJoCo under a walk (contacts made and broken every step):
``mujoco_replay_*`` replays the walk's own joint targets and servo gains on a fresh copy
of the scene, period by period, and times MuJoCo alone on them (the physics the loop
cannot do without). One process, one core. With ``--profile``, the same walk again under
cProfile: its top functions by own and by cumulative time (the timed figures come from
the walk without the profiler).

    python benchmarks/bench_walk_loop.py [--duration 20] [--profile] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from biped.episodes import run_walk
from biped.model import compile_scene
from walking import WalkCommand

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _profiling import peak_rss_mib, print_top, profiled  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
    parser.add_argument(
        "--profile", action="store_true", help="also list the top functions (cProfile)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    if not 0.0 < args.duration <= 3600.0:
        parser.exit(2, f"--duration: {args.duration!r} is not in (0, 3600] s\n")

    timings: dict[str, float] = {}
    periods: list[tuple] = []  # per control period: its targets, the next one's gains
    last_qpos = []

    def record(sim) -> None:
        m = sim.model
        periods.append(
            (sim.data.ctrl.copy(), m.actuator_gainprm[:, 0].copy(), m.actuator_biasprm.copy())
        )
        last_qpos[:] = [sim.data.qpos.copy()]

    cpu = time.process_time()
    result = run_walk(WalkCommand(0.2), args.duration, timings=timings, frame_callback=record)
    cpu = time.process_time() - cpu
    loop_rtf = result.rtf
    peak = peak_rss_mib()

    model = compile_scene()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    n = int(round(result.sim_time_s / model.opt.timestep))
    start = time.perf_counter()
    mujoco.mj_step(model, data, nstep=n)
    physics_alone = time.perf_counter() - start
    physics_rtf = result.sim_time_s / physics_alone
    replay, replay_qpos = _replay(periods, round(0.005 / model.opt.timestep))
    total = sum(timings.values())
    out = {
        "sim_time_s": result.sim_time_s,
        "fell": result.fell,
        "loop_wall_time_s": result.wall_time_s,
        "loop_cpu_time_s": cpu,
        "loop_rtf": loop_rtf,
        "mujoco_alone_wall_time_s": physics_alone,
        "mujoco_alone_rtf": physics_rtf,
        "loop_over_mujoco_alone": result.wall_time_s / physics_alone,
        "mujoco_replay_wall_time_s": replay,
        "mujoco_replay_rtf": result.sim_time_s / replay,
        "loop_over_mujoco_replay": result.wall_time_s / replay,
        "mujoco_replay_same_walk": bool(np.array_equal(replay_qpos, last_qpos[0])),
        "stage_share": {k: v / total for k, v in timings.items()},
        "stage_time_s": timings,
        "peak_rss_MiB": peak,
        "cpu_count": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
    }
    if args.profile:
        _, out["top_functions"] = profiled(lambda: run_walk(WalkCommand(0.2), args.duration))
    if args.json:
        print(json.dumps(out))
        return
    print(
        f"whole loop : {result.sim_time_s:.1f} s simulated in {result.wall_time_s:.2f} s "
        f"-> RTF {loop_rtf:.2f}{' (FELL)' if result.fell else ''} ({cpu:.2f} s CPU)"
    )
    print(f"MuJoCo only: {physics_alone:.2f} s -> RTF {physics_rtf:.1f}")
    print(f"ratio      : the loop costs {out['loop_over_mujoco_alone']:.1f}x MuJoCo alone")
    print(
        f"MuJoCo replaying the walk's targets: {replay:.2f} s -> RTF "
        f"{out['mujoco_replay_rtf']:.1f} (the loop costs {out['loop_over_mujoco_replay']:.1f}x it"
        f"{'' if out['mujoco_replay_same_walk'] else '; NOT the same walk'})"
    )
    for stage, share in sorted(out["stage_share"].items(), key=lambda kv: -kv[1]):
        print(f"  {stage:18s} {100 * share:5.1f} %  ({timings[stage]:.2f} s)")
    print(f"peak memory: {peak:.0f} MiB resident (the whole process, after the walk)")
    print(f"load       : {out['load_average_1min']:.2f} (1 min average, {os.cpu_count()} CPUs)")
    if args.profile:
        print_top(out["top_functions"])


def _replay(periods: list[tuple], n_sub: int) -> tuple[float, np.ndarray]:
    """Wall time of MuJoCo alone stepping a fresh scene through a walk's periods [s].

    Also returns the configuration it ends in (the walk's own, if it replayed the walk).

    Args:
        periods: Per control period, the joint targets held through it and the servo
            gains of the next period (as ``run_walk``'s frame callback sees them).
        n_sub: Physics steps a period.
    """
    model = compile_scene()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_forward(model, data)
    elapsed = 0.0
    for ctrl, gain, bias in periods:
        data.ctrl[:] = ctrl
        start = time.perf_counter()
        mujoco.mj_step(model, data, nstep=n_sub)
        elapsed += time.perf_counter() - start
        model.actuator_gainprm[:, 0] = gain
        model.actuator_biasprm[:] = bias
    return elapsed, data.qpos.copy()


if __name__ == "__main__":
    main()
