"""Provenance: the versions of what a result was computed with.

A walk over edges is chaotic in the physics engine (a 4 cm field that MuJoCo 4.1.0
crosses falls on 4.2.0: README, "Versions"), so every result that a person may compare
across machines carries these: the rows of ``biped stress`` and the JSON of ``biped
walk`` and ``biped stand``.
"""

from __future__ import annotations

import platform
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, version

__all__ = ["versions"]

#: JSON key -> distribution name, of what decides a result's numbers.
_DISTRIBUTIONS = (
    ("pcfs_walking", "pcfs-walking"),
    ("mujoco", "mujoco"),
    ("numpy", "numpy"),
    ("placo", "placo"),
)


def versions() -> dict[str, str | None]:
    """Installed versions of this project, MuJoCo, NumPy, placo and Python.

    Returns:
        ``{"pcfs_walking", "mujoco", "numpy", "placo", "python"}`` to version strings;
        None for a distribution that is not installed. Looked up once per process; each
        call returns a new dictionary.
    """
    return dict(_lookup())


@lru_cache(maxsize=1)
def _lookup() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for key, dist in _DISTRIBUTIONS:
        try:
            out[key] = version(dist)
        except PackageNotFoundError:
            out[key] = None
    out["python"] = platform.python_version()
    return out
