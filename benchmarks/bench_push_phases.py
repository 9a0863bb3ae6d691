"""Push the walking G1 at every phase of its gait and count the survivals.

A 30 N, 0.2 s push on the pelvis in each of x, -x, y, -y, starting at eight instants
spread over one stride (every 0.125 s from t = 3 s), while walking at 0.2 m/s for 7 s.
Prints the survived count per direction and the failing (direction, start) pairs.

    python benchmarks/bench_push_phases.py [--force 30] [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from biped.episodes import run_walk
from biped.sim import Push
from walking import WalkCommand


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--force", type=float, default=30.0, help="[N]")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    starts = np.arange(3.0, 4.0, 0.125)
    survived: dict[str, int] = {}
    failures = []
    for direction in ("x", "-x", "y", "-y"):
        survived[direction] = 0
        for start in starts:
            result = run_walk(
                WalkCommand(0.2), 7.0, push=Push(args.force, direction, float(start), 0.2)
            )
            if result.fell:
                failures.append((direction, float(start)))
            else:
                survived[direction] += 1
    out = {"force_N": args.force, "phases": len(starts), "survived": survived, "failures": failures}
    if args.json:
        print(json.dumps(out))
    else:
        for direction, n in survived.items():
            print(f"{direction:>3s}: {n}/{len(starts)} phases survived")
        print("failures:", ", ".join(f"{d} at {t:.3f} s" for d, t in failures) or "none")


if __name__ == "__main__":
    main()
