"""Would perfect feeling of the ground cross the random fields? A counterfactual.

Walks the campaign's random step field twice per seed with the ``pi`` landing: as it is,
and with every felt height of the walking controller (each toe's felt ground, each foot's
felt height, the landing foot's felt candidate) overwritten after every control step by
the true ground under that toe (the terrain's height at the toe's x, from MuJoCo). The
plan then predicts every landing from the truth, and the stance correction aligns the
odometry to it. If the crossing rate does not rise, the felt-height errors are not what
loses the fields.

This reaches into the controller's attributes on purpose (it is a diagnostic, not a
feature: the walker never sees the terrain).

    python benchmarks/bench_felt_oracle.py [--height 0.04] [--episodes 20] [--seed0 0]
        [--workers 2] [--json]
"""

from __future__ import annotations

import json
import time

import numpy as np
from _options import field_parser, paired_tasks, parse_field_args

from biped.campaign import run_tasks


def episode(args: tuple) -> dict:
    height, seed, oracle = args
    import walking.controller as controller_module
    from biped.episodes import run_walk
    from biped.g1 import FOOT_SIDES, TOES
    from biped.terrain import make_terrain

    terrain = make_terrain("random-steps", height=height, seed=seed)
    held: dict = {}
    step = controller_module.WalkingController.step

    def keep(self, snapshot, estimate, advance=True):
        held["walker"] = self
        return step(self, snapshot, estimate, advance)

    def true_toes(sim, side: str) -> np.ndarray:
        data, model = sim.data, sim.model
        return np.array(
            [
                terrain.height_at(float(data.site_xpos[model.site(f"{side}_toe_{t}").id][0]))
                for t in TOES
            ]
        )

    def overwrite(sim) -> None:
        walker = held.get("walker")
        if walker is None:
            return
        for side in FOOT_SIDES:
            felt = walker.ground.felt_toes[side]
            known = np.isfinite(felt)
            if known.any():
                felt[known] = true_toes(sim, side)[known]
                walker.ground.felt[side] = float(np.mean(felt[known]))
        candidate = walker.ground.candidate
        if candidate is not None and walker._landing is not None:
            known = np.isfinite(candidate)
            candidate[known] = true_toes(sim, walker._landing.record.side)[known]

    controller_module.WalkingController.step = keep
    try:
        result = run_walk(
            terrain=terrain,
            duration=60.0,
            landing="pi",
            seed=seed,
            frame_callback=overwrite if oracle else None,
        )
    finally:
        controller_module.WalkingController.step = step
    return {
        "seed": seed,
        "oracle": oracle,
        "crossed": result.crossed,
        "distance_m": result.distance_m,
        "max_landing_height_error_m": result.max_landing_height_error_m,
    }


def main() -> None:
    parser = field_parser(__doc__)
    args = parse_field_args(parser)
    tasks = paired_tasks(args)
    start = time.perf_counter()
    rows = run_tasks(episode, tasks, args.workers)
    summary = {"height_m": args.height, "episodes": args.episodes}
    for oracle, key in ((False, "felt"), (True, "oracle")):
        group = [r for r in rows if r["oracle"] == oracle]
        summary[f"crossed_{key}"] = sum(r["crossed"] for r in group)
        summary[f"mean_distance_{key}_m"] = float(np.mean([r["distance_m"] for r in group]))
    summary["wall_time_s"] = time.perf_counter() - start
    if args.json:
        print(json.dumps({"summary": summary, "episodes": rows}))
        return
    s = summary
    print(
        f"H = {s['height_m']} m, {s['episodes']} seeds: felt ground crosses "
        f"{s['crossed_felt']} (mean distance {s['mean_distance_felt_m']:.2f} m), the true "
        f"ground {s['crossed_oracle']} ({s['mean_distance_oracle_m']:.2f} m); "
        f"wall time {s['wall_time_s']:.0f} s"
    )


if __name__ == "__main__":
    main()
