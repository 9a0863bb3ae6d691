"""Shared by the speed benchmarks: cProfile's top functions and the process's peak memory."""

from __future__ import annotations

import cProfile
import pstats
import resource
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

T = TypeVar("T")

#: How many functions a profile lists, by cumulative and by own time.
TOP = 15


def peak_rss_mib() -> float:
    """The process's peak resident memory so far [MiB] (``getrusage``'s ``ru_maxrss``)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes / KiB


def _where(key: tuple[str, int, str]) -> str:
    filename, line, name = key
    if filename == "~":  # a built-in
        return name
    parts = Path(filename).parts
    # From the package on (walking/…, biped/…, numpy/…), not the machine's folders.
    for i, part in enumerate(parts):
        if part in ("walking", "biped", "pcfs", "numpy", "benchmarks", "placo", "mujoco"):
            return f"{'/'.join(parts[i:])}:{line}({name})"
    return f"{parts[-1]}:{line}({name})"


def profiled(fn: Callable[[], T], top: int = TOP) -> tuple[T, dict[str, list[dict]]]:
    """Run ``fn`` under cProfile; its result and its top functions.

    Returns:
        ``fn()`` and ``{"by_cumulative": [...], "by_own": [...]}``: the ``top`` functions
        by cumulative and by own (``tottime``) time, each ``{"function", "calls",
        "own_s", "cumulative_s"}`` [s] (profiled times: cProfile slows Python code down
        more than the compiled calls it makes).
    """
    profile = cProfile.Profile()
    result = profile.runcall(fn)
    stats = pstats.Stats(profile).stats  # {key: (prim calls, calls, own, cumulative, callers)}
    rows = [
        {"function": _where(key), "calls": int(v[1]), "own_s": v[2], "cumulative_s": v[3]}
        for key, v in stats.items()
    ]
    return result, {
        "by_cumulative": sorted(rows, key=lambda r: -r["cumulative_s"])[:top],
        "by_own": sorted(rows, key=lambda r: -r["own_s"])[:top],
    }


def print_top(top_functions: dict[str, list[dict]]) -> None:
    """Print the two tables of :func:`profiled`."""
    for key, title in (("by_own", "own time"), ("by_cumulative", "cumulative time")):
        print(f"top functions by {title} (cProfile):")
        print(f"  {'own [s]':>8s} {'cum [s]':>8s} {'calls':>8s}  function")
        for r in top_functions[key]:
            print(f"  {r['own_s']:8.3f} {r['cumulative_s']:8.3f} {r['calls']:8d}  {r['function']}")
