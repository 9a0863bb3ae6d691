"""Record, or compare, a fixed set of episodes: the check that a change leaves walks alone.

Runs 14 episodes through the command line (`biped walk|stand --json`): the default step-up
and step-down, stairs, slope and soft courses, three random fields, one with
`--landing off`, one on rigid feet, a pushed stand, a 30 s flat walk, a turn and a noisy
step-up. Each episode's JSON goes to `OUT/NAME.json` (about 4 min on one core).

    python benchmarks/record_walks.py --out out/walks_before
    python benchmarks/record_walks.py --out out/walks_after --compare out/walks_before

With `--compare DIR`, every figure but the wall-clock ones (`wall_time_s`, `rtf`,
`versions`, keys containing `wall`) must be equal to the last bit; it prints one line an
episode and exits 1 on any difference.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

EPISODES = {
    "step_up": ["walk", "--terrain", "step-up"],
    "step_down": ["walk", "--terrain", "step-down"],
    "stairs": ["walk", "--terrain", "stairs"],
    "slope": ["walk", "--terrain", "slope"],
    "soft": ["walk", "--terrain", "soft"],
    "rand0": ["walk", "--terrain", "random-steps", "--seed", "0"],
    "rand4": ["walk", "--terrain", "random-steps", "--seed", "4"],
    "rand9": ["walk", "--terrain", "random-steps", "--seed", "9"],
    "rand_off": ["walk", "--terrain", "random-steps", "--seed", "1", "--landing", "off"],
    "rand_rigid": ["walk", "--terrain", "random-steps", "--seed", "2", "--feet", "rigid"],
    "stand_push": ["stand", "--duration", "10", "--push", "40", "--push-direction", "-y"],
    "flat": ["walk", "--duration", "30", "--vx", "0.2"],
    "turn": ["walk", "--duration", "20", "--vx", "0", "--yaw-rate", "0.3"],
    "noisy": ["walk", "--terrain", "step-up", "--noise", "1", "--seed", "5"],
}
WALL_CLOCK = {"wall_time_s", "rtf", "versions"}


def _figures(value: object) -> object:
    """``value`` without its wall-clock keys (recursively)."""
    if isinstance(value, dict):
        return {k: _figures(v) for k, v in value.items() if k not in WALL_CLOCK and "wall" not in k}
    if isinstance(value, list):
        return [_figures(v) for v in value]
    return value


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path, help="folder for the JSON files")
    parser.add_argument("--compare", type=Path, help="a folder recorded before, to compare")
    args = parser.parse_args()
    if args.compare is not None and not args.compare.is_dir():
        parser.error(f"--compare: {args.compare} is not a folder")
    args.out.mkdir(parents=True, exist_ok=True)
    differ = 0
    for name, argv in EPISODES.items():
        run = subprocess.run(
            [sys.executable, "-m", "biped.cli", *argv, "--json"],
            capture_output=True,
            text=True,
            check=False,
        )
        if run.returncode != 0:
            print(f"{name}: exit {run.returncode}: {run.stderr.strip()[-300:]}")
            differ += 1
            continue
        (args.out / f"{name}.json").write_text(run.stdout)
        if args.compare is None:
            print(f"{name}: recorded")
            continue
        before = args.compare / f"{name}.json"
        if not before.is_file():
            print(f"{name}: not in {args.compare}")
            differ += 1
            continue
        a, b = _figures(json.loads(before.read_text())), _figures(json.loads(run.stdout))
        if a == b:
            print(f"{name}: identical")
        else:
            keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            print(f"{name}: DIFFERS in {keys}")
            differ += 1
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
