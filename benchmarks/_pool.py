"""Shared by the benchmark scripts: options, count checks, a process pool with progress."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed


def field_parser(doc: str) -> argparse.ArgumentParser:
    """A parser with the options of a run over the random step field's seeds.

    ``--height`` [m], ``--episodes``, ``--seed0``, ``--workers`` and ``--json``; the
    description is the first line of ``doc``.
    """
    parser = argparse.ArgumentParser(description=doc.split("\n")[0])
    parser.add_argument("--height", type=float, default=0.04)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed0", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    return parser


def check_counts(parser: argparse.ArgumentParser, args: argparse.Namespace, *names: str) -> None:
    """Exit with code 2 (``parser.error``) unless each named option is an integer >= 1."""
    for name in names:
        value = getattr(args, name)
        if value < 1:
            parser.error(f"--{name} must be >= 1, got {value}")


def run_tasks(fn: Callable, tasks: Sequence, workers: int) -> list:
    """``fn(task)`` for every task on ``workers`` processes, progress on stderr.

    Returns the results in the order of ``tasks``.
    """
    with ProcessPoolExecutor(workers) as pool:
        futures = [pool.submit(fn, task) for task in tasks]
        for done, future in enumerate(as_completed(futures), 1):
            future.result()  # an episode's error surfaces as soon as it happens
            print(f"\r{done}/{len(tasks)} episodes", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return [future.result() for future in futures]
