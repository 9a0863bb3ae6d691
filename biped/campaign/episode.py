"""One episode of a campaign: the episode function, its outcome, and its results row."""

from __future__ import annotations

import datetime
import os
import socket
import time
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

from biped.campaign.grid import Condition
from biped.provenance import versions
from pcfs.clitools import json_ready

__all__ = [
    "SUCCESS_OUTCOME",
    "WALL_CLOCK_METRICS",
    "EpisodeFn",
    "EpisodeOutcome",
    "classify",
    "run_episode",
]

#: The outcome that counts as a success.
SUCCESS_OUTCOME = "crossed"
#: Metrics that depend on the wall clock: moved from ``metrics`` into ``wall_clock``.
WALL_CLOCK_METRICS = frozenset({"wall_time_s", "rtf"})


class EpisodeOutcome(NamedTuple):
    """What an episode function returns."""

    outcome: str  # "crossed" (success), "fell", "diverged", "not_crossed", ...
    cause: str | None  # None on success, else why it failed
    metrics: Mapping[str, object]  # JSON-ready figures of the episode


#: ``episode_fn(condition, seed, duration)``: one episode, deterministic in its arguments.
EpisodeFn = Callable[[Condition, int, float | None], EpisodeOutcome | tuple]


def classify(result: Any) -> EpisodeOutcome:
    """Outcome, cause and metrics of a :class:`biped.episodes.WalkResult` (or look-alike).

    Diverged before fell (a diverged simulation also counts as fallen), fell before not
    crossed; the rest crossed. The metrics are ``result.metrics()`` with
    ``peak_impact_N`` added.
    """
    if result.diverged:
        outcome = "diverged"
    elif result.fell:
        outcome = "fell"
    elif not result.crossed:
        outcome = "not_crossed"
    else:
        outcome = SUCCESS_OUTCOME
    metrics = dict(result.metrics())
    metrics["peak_impact_N"] = getattr(result, "peak_impact_N", None)
    return EpisodeOutcome(outcome, None if outcome == SUCCESS_OUTCOME else outcome, metrics)


def run_episode(condition: Condition, seed: int, duration: float | None) -> EpisodeOutcome:
    """The real episode: :func:`biped.episodes.run_course` on ``condition``, classified."""
    from biped.episodes import run_course
    from walking import DcmStabilizer
    from walking.landing import LandingParams

    landing = LandingParams.with_options(
        condition.landing,
        stance_reference=condition.stance_reference,
        touchdown_rate=condition.touchdown_rate,
        contact_force=condition.contact_force,
    )
    result = run_course(
        condition.terrain,
        condition.height,
        seed,
        landing=landing,
        feet=condition.feet,
        noise=condition.noise,
        duration=duration,
        run=condition.run,
        count=condition.count,
        gap=condition.gap,
        gait=condition.gait(),
        stabilizer=DcmStabilizer.with_com_observer(condition.com_observer),
    )
    return classify(result)


def _plain(value: object) -> object:
    """Numpy scalars and arrays, tuples and non-string keys made plain JSON values."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, str | bytes):
        return _plain(value.tolist())  # numpy scalar or array
    return value


def run_one(
    fn_blob: bytes, condition: Condition, seed: int, duration: float | None
) -> dict[str, object]:
    """Run one episode on a worker; the results row, or ``{"error": message}``.

    The episode function travels pickled by cloudpickle (so a module registered with
    ``cloudpickle.register_pickle_by_value`` needs not be importable on the workers).
    Exceptions are returned as text: a project exception need not survive pickling.
    """
    import cloudpickle

    start = time.perf_counter()
    try:
        episode_fn = cloudpickle.loads(fn_blob)
        value = episode_fn(condition, seed, duration)
        outcome, cause, metrics = value
        if not isinstance(outcome, str) or not outcome:
            raise TypeError(f"outcome must be a non-empty string, got {outcome!r}")
        if cause is not None and not isinstance(cause, str):
            raise TypeError(f"cause must be None or a string, got {cause!r}")
        if not isinstance(metrics, Mapping):
            raise TypeError(f"metrics must be a mapping, got {type(metrics).__name__}")
        metrics = _plain(metrics)
    except Exception as error:  # a runner error: counted, not written, retried on resume
        return {"error": f"{type(error).__name__}: {error}"}
    wall_clock: dict[str, object] = {
        "episode_s": time.perf_counter() - start,
        "finished_at": datetime.datetime.now(datetime.UTC).isoformat(timespec="milliseconds"),
        "worker": f"{socket.gethostname()}:{os.getpid()}",
    }
    for name in sorted(WALL_CLOCK_METRICS & set(metrics)):
        wall_clock[name] = metrics.pop(name)
    row = {
        "key": condition.key(),
        **condition.fields(),
        "seed": int(seed),
        "duration_s": duration,
        "outcome": outcome,
        "success": outcome == SUCCESS_OUTCOME,
        "cause": cause,
        "metrics": metrics,
        "versions": versions(),
        "wall_clock": wall_clock,
    }
    return json_ready(row)  # type: ignore[return-value]
