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
from pcfs.errors import InvalidParameterError, check_finite

__all__ = [
    "MIN_EPISODE_TIMEOUT",
    "SUCCESS_OUTCOME",
    "TIMEOUT_FACTOR",
    "TIMEOUT_OUTCOME",
    "WALL_CLOCK_METRICS",
    "EpisodeFn",
    "EpisodeOutcome",
    "check_episode_timeout",
    "classify",
    "default_episode_timeout",
    "episode_row",
    "run_episode",
    "run_one",
]

#: The outcome that counts as a success.
SUCCESS_OUTCOME = "crossed"
#: Metrics that depend on the wall clock: moved from ``metrics`` into ``wall_clock``.
WALL_CLOCK_METRICS = frozenset({"wall_time_s", "rtf"})
#: The outcome (and cause) of an episode stopped at its wall-clock limit.
TIMEOUT_OUTCOME = "timeout"
#: The default wall-clock limit of an episode: this many times its simulated time [-] ...
TIMEOUT_FACTOR = 20.0
#: ... and at least this long [s].
MIN_EPISODE_TIMEOUT = 60.0
#: The forward speed of a campaign's walks (run_course's default) [m/s].
COURSE_VX = 0.2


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
        distance=condition.distance,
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


def episode_row(
    fn_blob: bytes, condition: Condition, seed: int, duration: float | None
) -> dict[str, object]:
    """Run one episode here; the results row, or ``{"error": message}``.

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
    return _row(condition, seed, duration, outcome, cause, metrics, start)  # type: ignore[arg-type]


def _row(
    condition: Condition,
    seed: int,
    duration: float | None,
    outcome: str,
    cause: str | None,
    metrics: dict[str, object],
    start: float,
) -> dict[str, object]:
    """The results row of an episode that began at ``start`` (``time.perf_counter``)."""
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


def check_episode_timeout(timeout: float) -> float:
    """``timeout`` as a float, if it is a wall-clock limit > 0 [s].

    Raises:
        InvalidParameterError: Not a finite number > 0.
    """
    timeout = check_finite("episode timeout [s]", timeout)
    if timeout <= 0.0:
        raise InvalidParameterError("episode timeout [s]", timeout, "> 0")
    return timeout


def default_episode_timeout(condition: Condition, duration: float | None) -> float:
    """The wall-clock limit of an episode without ``--episode-timeout`` [s].

    :data:`TIMEOUT_FACTOR` times its simulated time (``duration``, or the course's as
    :func:`biped.episodes.run_course` works it out), at least :data:`MIN_EPISODE_TIMEOUT`.
    """
    if duration is None:
        from biped.episodes import course_duration
        from biped.terrain import make_terrain

        goal = make_terrain(
            condition.terrain,
            condition.height,
            run=condition.run,
            count=condition.count,
            gap=condition.gap,
            **({} if condition.distance is None else {"distance": condition.distance}),
        ).goal_x
        duration = course_duration(goal if goal is not None else 3.0, COURSE_VX)
    return max(MIN_EPISODE_TIMEOUT, TIMEOUT_FACTOR * float(duration))


def run_one(
    fn_blob: bytes,
    condition: Condition,
    seed: int,
    duration: float | None,
    timeout: float | None = None,
) -> dict[str, object]:
    """Run one episode on a worker; the results row, or ``{"error": message}``.

    Without ``timeout``, here (:func:`episode_row`); with it, in this thread's child
    process (:func:`biped.campaign.sandbox.run_in_child`): an episode still running after
    ``timeout`` seconds of wall-clock time is killed and becomes a failed row, outcome and
    cause ``timeout`` (written: a resume does not retry it); a child that keeps dying is a
    runner error.
    """
    if timeout is None:
        return episode_row(fn_blob, condition, seed, duration)
    import cloudpickle

    from biped.campaign.sandbox import EpisodeProcessDiedError, EpisodeTimeoutError, run_in_child

    start = time.perf_counter()
    try:
        row = run_in_child(cloudpickle.dumps((fn_blob, condition, seed, duration)), timeout)
    except EpisodeTimeoutError:
        metrics: dict[str, object] = {"episode_timeout_s": float(timeout)}
        return _row(condition, seed, duration, TIMEOUT_OUTCOME, TIMEOUT_OUTCOME, metrics, start)
    except EpisodeProcessDiedError as error:
        return {"error": f"{type(error).__name__}: {error}"}
    if isinstance(row.get("wall_clock"), dict):  # the worker's process, not its child's
        row["wall_clock"]["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row
