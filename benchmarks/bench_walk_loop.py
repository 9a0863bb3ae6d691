"""Time the whole walking loop against MuJoCo stepping the same model alone.

Walks the G1 on PCFS feet forward at 0.2 m/s for ``--duration`` simulated seconds and
prints the real-time factor of the whole loop (physics, sensing and estimation, planning,
stabilizer and whole-body IK, scoring), the share of each stage, and MuJoCo alone on the
same model and number of steps (joint targets held). One process, one core.

    python benchmarks/bench_walk_loop.py [--duration 20] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import mujoco

from biped.episodes import run_walk
from biped.model import compile_scene
from walking import WalkCommand


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()

    timings: dict[str, float] = {}
    result = run_walk(WalkCommand(0.2), args.duration, timings=timings)
    loop_rtf = result.rtf

    model = compile_scene()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    n = int(round(result.sim_time_s / model.opt.timestep))
    start = time.perf_counter()
    mujoco.mj_step(model, data, nstep=n)
    physics_alone = time.perf_counter() - start
    physics_rtf = result.sim_time_s / physics_alone
    total = sum(timings.values())
    out = {
        "sim_time_s": result.sim_time_s,
        "fell": result.fell,
        "loop_wall_time_s": result.wall_time_s,
        "loop_rtf": loop_rtf,
        "mujoco_alone_wall_time_s": physics_alone,
        "mujoco_alone_rtf": physics_rtf,
        "loop_over_mujoco_alone": result.wall_time_s / physics_alone,
        "stage_share": {k: v / total for k, v in timings.items()},
        "stage_time_s": timings,
        "cpu_count": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(out))
        return
    print(
        f"whole loop : {result.sim_time_s:.1f} s simulated in {result.wall_time_s:.2f} s "
        f"-> RTF {loop_rtf:.2f}{' (FELL)' if result.fell else ''}"
    )
    print(f"MuJoCo only: {physics_alone:.2f} s -> RTF {physics_rtf:.1f}")
    print(f"ratio      : the loop costs {out['loop_over_mujoco_alone']:.1f}x MuJoCo alone")
    for stage, share in sorted(out["stage_share"].items(), key=lambda kv: -kv[1]):
        print(f"  {stage:18s} {100 * share:5.1f} %  ({timings[stage]:.2f} s)")


if __name__ == "__main__":
    main()
