"""Time the vectorised landing simulator against a per-landing solve_ivp loop.

Runs the PI landing (paper protocol, h = +2 cm) on a 100x100 log grid of grounds
(K_g in [1e2, 1e8] N/m, C_g in [1e-1, 1e5] N s/m) as one NumPy batch, then the
straightforward reference (one ``solve_ivp`` call per control period, per landing) on a
subset, and prints both times and the ratio (the reference's time extrapolated to the
whole grid). ``--json`` prints one JSON object.

    python benchmarks/bench_landing_sweep.py [--grid 100] [--subset 12] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from pcfs.landing import GroundParams, LandingScenario, PIController, simulate_landings
from pcfs.landing.model import FootParams
from pcfs.landing.reference import simulate_landing_ivp
from pcfs.stability import GroundGrid


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--grid", type=int, default=100, help="grid points per axis")
    parser.add_argument("--subset", type=int, default=12, help="landings run with solve_ivp")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    scenario = LandingScenario(h=0.02)
    foot = FootParams()
    grid = GroundGrid.log(args.grid, args.grid)
    kg, cg = grid.mesh()

    start = time.perf_counter()
    batch = simulate_landings(PIController(), scenario, foot, kg, cg)
    vectorised_s = time.perf_counter() - start

    rng = np.random.default_rng(0)
    picks = rng.choice(kg.size, size=args.subset, replace=False)
    start = time.perf_counter()
    for i in picks:
        simulate_landing_ivp(
            PIController(), scenario, foot, GroundParams(float(kg.flat[i]), float(cg.flat[i]))
        )
    ivp_per_landing_s = (time.perf_counter() - start) / args.subset
    ivp_grid_s = ivp_per_landing_s * kg.size
    result = {
        "landings": int(kg.size),
        "vectorised_s": vectorised_s,
        "vectorised_per_landing_ms": 1e3 * vectorised_s / kg.size,
        "ivp_subset": args.subset,
        "ivp_per_landing_s": ivp_per_landing_s,
        "ivp_grid_extrapolated_s": ivp_grid_s,
        "speedup": ivp_grid_s / vectorised_s,
        "stable_fraction": float(np.mean(batch.stable)),
        "cpu_count": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"vectorised: {result['landings']} landings in {vectorised_s:.1f} s "
            f"({result['vectorised_per_landing_ms']:.2f} ms each)"
        )
        print(
            f"solve_ivp : {ivp_per_landing_s:.3f} s per landing ({args.subset} run) -> "
            f"{ivp_grid_s:.0f} s for the grid"
        )
        print(f"ratio     : {result['speedup']:.0f}x")


if __name__ == "__main__":
    main()
