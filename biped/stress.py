"""Terrain stress-test campaigns: a grid of conditions times seeded episodes, on dask.

A campaign runs every condition (terrain x step height x landing controller x feet x
sensor noise) for the seeds ``0 .. episodes-1`` on a ``dask.distributed`` cluster (a local
one started here, or an existing scheduler) and appends each finished episode at once to
``results.jsonl`` in the output folder (one JSON object a line, flushed and fsync'd), so a
crash loses nothing that finished and ``resume=True`` runs only the missing episodes.

Everything in a row but its ``wall_clock`` entry is deterministic: the same seeds give the
same rows. An episode that diverges is a failed episode (cause ``"diverged"``); an episode
function that raises is a runner error, counted in ``failed_to_run`` and not written, so a
resume retries it. A worker that dies has its episodes rerun elsewhere by dask; rows are
deduplicated on their (condition, seed) key when written.

The summary (``summary.json``, ``summary.md``) gives per condition the success rate with its
Wilson score interval, the median peak impact and the failure causes, and pairs the
conditions that walk the same course seed by seed (McNemar's exact test on the seeds only
one of them crossed); ``success_rate.png`` plots the success rate against the step height.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import itertools
import json
import math
import numbers
import os
import socket
import statistics
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, NamedTuple

from biped.errors import BipedError
from biped.provenance import versions
from pcfs.clitools import EXIT_USAGE, UsageParser, check_output_dir, json_ready
from pcfs.errors import InvalidParameterError, PcfsError, check_at_most, check_finite

if TYPE_CHECKING:
    from walking import GaitParams

__all__ = [
    "COURSE_FIELDS",
    "FEET",
    "LANDINGS",
    "RESULTS_FILE",
    "SUCCESS_OUTCOME",
    "WALL_CLOCK_METRICS",
    "Z95",
    "CampaignProgress",
    "CampaignSpec",
    "Condition",
    "EpisodeOutcome",
    "add_stress_parser",
    "classify",
    "cmd_stress",
    "load_results",
    "local_cluster",
    "main_for_tests",
    "mcnemar_exact_p",
    "paired_comparisons",
    "run_campaign",
    "run_episode",
    "summarize",
    "wilson_interval",
]

#: Landing controllers a campaign may compare (``off``: no landing control).
LANDINGS = ("pi", "pid", "compliance", "off")
#: Feet a campaign may compare.
FEET = ("pcfs", "rigid")
#: The outcome that counts as a success.
SUCCESS_OUTCOME = "crossed"
#: z of a two-sided 95 % normal interval.
Z95 = 1.959964
#: The condition fields that fix the course: conditions equal in them walk the same terrain
#: for each seed (their controllers, feet or sensor noise differ, the ground does not).
COURSE_FIELDS = ("terrain", "height_m", "run_m", "stairs_count", "gap_m")
#: Files written into the output folder.
RESULTS_FILE = "results.jsonl"
SUMMARY_JSON = "summary.json"
SUMMARY_MD = "summary.md"
PLOT_FILE = "success_rate.png"
#: Metrics that depend on the wall clock: moved from ``metrics`` into ``wall_clock``.
WALL_CLOCK_METRICS = frozenset({"wall_time_s", "rtf"})
#: Environment of the local workers: one thread each, whatever the BLAS.
_WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
#: Delay before a local cluster gives up on a dead worker's nanny (see _client).
_LOST_WORKER_TIMEOUT = "3650 days"
#: The landing options and gait values a condition's key leaves out: the defaults before
#: the defaults revision (which made the stance reference, a 0.1 m/s touchdown rate, a 50 N
#: contact force and a 0 rise ratio the defaults). A key names every other value, so a
#: results file written before that revision resumes with the conditions it ran.
KEYLESS: dict[str, float] = {
    "stance_reference": False,
    "touchdown_rate": math.inf,  # [m/s]
    "foot_rise_ratio": 0.2,  # [-]
    "contact_force": 60.0,  # [N]
    "single_support": 0.4,  # [s]
}
#: Runner errors listed in the summary (the count is always complete).
_MAX_ERRORS_LISTED = 20
#: Tries at starting a dask client or local cluster whose event loop is slow to start.
_LOOP_START_TRIES = 3


# --------------------------------------------------------------------------- conditions


@dataclass(frozen=True)
class Condition:
    """One cell of the campaign grid."""

    terrain: str  # one of biped.terrain.TERRAINS, or several joined by "+"
    height: float  # step height, or largest foothold difference [m]
    landing: str  # one of LANDINGS
    feet: str  # one of FEET
    noise: float  # sensor noise scale passed to run_course [-]
    run: float | None = None  # stair / foothold / soft plate length [m]; None: the default
    count: int | None = None  # how many stairs; None: the default
    com_observer: str = "kinematic"  # the stabilizer's CoM (walking.COM_OBSERVERS)
    gap: float | None = None  # level ground between a combination's parts [m]; None: default
    # The landing options and the gait, each None for its default (the landing's: a landing
    # that plans has the stance reference, a touchdown rate and a contact force, off none
    # of them), resolved to its value when the condition is made:
    # LandingParams.stance_reference (only with a landing that plans: never with off)
    stance_reference: bool | None = None
    # LandingParams.touchdown_rate [m/s] (inf: not limited; always inf with off)
    touchdown_rate: float | None = None
    foot_rise_ratio: float | None = None  # GaitParams.foot_rise_ratio [-]
    contact_force: float | None = None  # LandingParams.contact_force [N] (off: None)
    single_support: float | None = None  # GaitParams.single_support_duration [s]

    def __post_init__(self) -> None:
        # The walking package is imported only for a default to resolve (it imports placo).
        set_ = object.__setattr__  # frozen: the defaults resolved once, here
        plans = self.landing != "off"
        unresolved = self.stance_reference is None or self.touchdown_rate is None
        if unresolved or (plans and self.contact_force is None):
            from walking.landing import LandingParams

            # Every landing that plans has the same defaults; off has no landing options.
            default = LandingParams(mode="pi" if plans else "off")
            if self.stance_reference is None:
                set_(self, "stance_reference", default.stance_reference)
            if self.touchdown_rate is None:
                set_(self, "touchdown_rate", float(default.touchdown_rate))
            if plans and self.contact_force is None:
                set_(self, "contact_force", float(default.contact_force))
        if self.foot_rise_ratio is None or self.single_support is None:
            from walking import GaitParams

            gait = GaitParams()
            if self.foot_rise_ratio is None:
                set_(self, "foot_rise_ratio", float(gait.foot_rise_ratio))
            if self.single_support is None:
                set_(self, "single_support", float(gait.single_support_duration))

    def key(self) -> str:
        """A stable text key (floats by ``repr``, so a JSON round trip keeps it).

        It names a run, count, gap, CoM observer, landing option or gait value only where
        it differs from :data:`KEYLESS` (the kinematic CoM, no stance reference, no
        touchdown rate, a 60 N contact force, placo's 0.2 rise ratio, a 0.4 s single
        support: the defaults before the defaults revision), so a condition keeps the key it
        had before they were campaign options or changed their defaults, and older results
        files resume with the conditions they ran.
        """
        key = (
            f"terrain={self.terrain};height_m={float(self.height)!r};landing={self.landing};"
            f"feet={self.feet};noise={float(self.noise)!r}"
        )
        if self.run is not None:
            key += f";run_m={float(self.run)!r}"
        if self.count is not None:
            key += f";stairs_count={int(self.count)}"
        if self.com_observer != "kinematic":
            key += f";com_observer={self.com_observer}"
        if self.gap is not None:
            key += f";gap_m={float(self.gap)!r}"
        if self.stance_reference:
            key += ";stance_reference=true"
        if self.touchdown_rate != KEYLESS["touchdown_rate"]:
            key += f";touchdown_rate_m_per_s={float(self.touchdown_rate)!r}"
        if self.foot_rise_ratio != KEYLESS["foot_rise_ratio"]:
            key += f";foot_rise_ratio={float(self.foot_rise_ratio)!r}"
        if self.contact_force is not None and self.contact_force != KEYLESS["contact_force"]:
            key += f";contact_force_N={float(self.contact_force)!r}"
        if self.single_support != KEYLESS["single_support"]:
            key += f";single_support_s={float(self.single_support)!r}"
        return key

    def fields(self) -> dict[str, object]:
        """The condition as the JSON fields of a results row or summary entry."""
        return {
            "terrain": self.terrain,
            "height_m": float(self.height),
            "landing": self.landing,
            "feet": self.feet,
            "noise": float(self.noise),
            "run_m": None if self.run is None else float(self.run),
            "stairs_count": None if self.count is None else int(self.count),
            "com_observer": self.com_observer,
            "gap_m": None if self.gap is None else float(self.gap),
            "stance_reference": bool(self.stance_reference),
            # null: not limited (JSON has no inf)
            "touchdown_rate_m_per_s": (
                None if math.isinf(self.touchdown_rate) else float(self.touchdown_rate)
            ),
            "foot_rise_ratio": float(self.foot_rise_ratio),
            "contact_force_N": None if self.contact_force is None else float(self.contact_force),
            "single_support_s": float(self.single_support),
        }

    def gait(self) -> GaitParams:
        """The :class:`walking.GaitParams` of the condition's walk.

        Its rise ratio and single support, the gait's defaults otherwise.
        """
        from walking import GaitParams

        return GaitParams.with_options(
            foot_rise_ratio=self.foot_rise_ratio, single_support=self.single_support
        )

    @classmethod
    def from_fields(cls, row: Mapping[str, Any]) -> Condition:
        """The condition of a results row (the inverse of :meth:`fields`).

        A row written before the defaults revision leaves out or nulls the values it ran
        with by default then: they are read as :data:`KEYLESS`'s.
        """
        plans = str(row["landing"]) != "off"
        force = row.get("contact_force_N")
        return cls(
            terrain=str(row["terrain"]),
            height=float(row["height_m"]),
            landing=str(row["landing"]),
            feet=str(row["feet"]),
            noise=float(row["noise"]),
            run=None if row.get("run_m") is None else float(row["run_m"]),
            count=None if row.get("stairs_count") is None else int(row["stairs_count"]),
            com_observer=str(row.get("com_observer") or "kinematic"),
            gap=None if row.get("gap_m") is None else float(row["gap_m"]),
            stance_reference=bool(row.get("stance_reference", KEYLESS["stance_reference"])),
            touchdown_rate=_or(row.get("touchdown_rate_m_per_s"), KEYLESS["touchdown_rate"]),
            foot_rise_ratio=_or(row.get("foot_rise_ratio"), KEYLESS["foot_rise_ratio"]),
            contact_force=(
                (KEYLESS["contact_force"] if force is None else float(force)) if plans else None
            ),
            single_support=_or(row.get("single_support_s"), KEYLESS["single_support"]),
        )


def _or(value: object, default: float) -> float:
    """``value`` as a float, or ``default`` where it is None."""
    return default if value is None else float(value)


def _check_names(name: str, values: Sequence[str], allowed: Iterable[str]) -> tuple[str, ...]:
    allowed = tuple(allowed)
    values = tuple(values)
    if not values:
        raise InvalidParameterError(name, values, "at least one value")
    for value in values:
        if value not in allowed:
            raise InvalidParameterError(name, value, f"one of {', '.join(allowed)}")
    if len(set(values)) != len(values):
        raise InvalidParameterError(name, ",".join(values), "distinct values")
    return values


def _check_levels(name: str, values: Sequence[float]) -> tuple[float, ...]:
    values = tuple(values)
    if not values:
        raise InvalidParameterError(name, values, "at least one value")
    out = []
    for value in values:
        value = check_finite(name, value)
        if value < 0.0:
            raise InvalidParameterError(name, value, ">= 0")
        out.append(value)
    if len(set(out)) != len(out):
        raise InvalidParameterError(name, ",".join(map(repr, out)), "distinct values")
    return tuple(out)


@dataclass(frozen=True)
class CampaignSpec:
    """What a campaign runs: the grid of conditions and the seeds of each.

    Raises:
        InvalidParameterError: On an unknown name, a negative or non-finite level, a
            repeated value, ``episodes < 1`` or ``duration <= 0``; the message names it.
    """

    heights: tuple[float, ...]  # step heights [m]
    episodes: int = 20  # seeds 0 .. episodes-1 per condition
    terrains: tuple[str, ...] = ("random-steps",)
    landings: tuple[str, ...] = ("pi",)
    feet: tuple[str, ...] = ("pcfs",)
    noises: tuple[float, ...] = (0.0,)  # sensor noise levels (see Condition.noise)
    duration: float | None = None  # simulated time per episode [s]; None: run_course's
    run: float | None = None  # stair / foothold / soft plate length [m]; None: each default
    count: int | None = None  # how many stairs; None: the default
    # The stabilizer's CoM sources (walking.COM_OBSERVERS); None: each feet's default
    # (biped.model.DEFAULT_COM_OBSERVERS: zmp on PCFS feet, kinematic on rigid ones).
    com_observers: tuple[str, ...] | None = None
    gap: float | None = None  # level ground between a combination's parts [m]; None: 0.8
    # LandingParams.stance_reference for the landings that plan (every one but off);
    # None: the landing's default (on)
    stance_reference: bool | None = None
    # LandingParams.touchdown_rate for the landings that plan [m/s]; None: the landing's
    # default (walking.landing.DEFAULT_TOUCHDOWN_RATE); inf: not limited
    touchdown_rate: float | None = None
    # GaitParams.foot_rise_ratio of every walk, off's too [-]; None: the gait's default
    foot_rise_ratio: float | None = None
    # LandingParams.contact_force for the landings that plan [N]; None: its default
    contact_force: float | None = None
    # GaitParams.single_support_duration of every walk, off's too [s]; None: its default
    single_support: float | None = None

    def __post_init__(self) -> None:
        from biped.terrain import (
            DEFAULT_RUNS,
            MAX_HEIGHT,
            check_gap,
            check_run,
            check_stairs_count,
            check_terrain_name,
            terrain_parts,
        )

        set_ = object.__setattr__  # frozen: normalise the fields once, here
        for name in self.terrains:  # each one named in its error, combinations too
            check_terrain_name(name)
        set_(self, "terrains", _check_names("terrain", self.terrains, self.terrains))
        parts = {part for name in self.terrains for part in terrain_parts(name)}
        set_(self, "heights", _check_levels("step height [m]", self.heights))
        for height in self.heights:
            check_at_most("step height [m]", height, MAX_HEIGHT)
        set_(self, "landings", _check_names("landing", self.landings, LANDINGS))
        set_(self, "feet", _check_names("feet", self.feet, FEET))
        set_(self, "noises", _check_levels("noise", self.noises))
        if self.com_observers is not None:
            from walking import COM_OBSERVERS

            observers = _check_names("CoM observer", self.com_observers, COM_OBSERVERS)
            set_(self, "com_observers", observers)
        if isinstance(self.episodes, bool) or not isinstance(self.episodes, int):
            raise InvalidParameterError("episodes", self.episodes, "an integer >= 1")
        if self.episodes < 1:
            raise InvalidParameterError("episodes", self.episodes, ">= 1")
        if self.duration is not None:
            from biped.episodes import MAX_DURATION

            duration = check_finite("duration [s]", self.duration)
            if not 0.0 < duration <= MAX_DURATION:
                raise InvalidParameterError("duration [s]", duration, f"in (0, {MAX_DURATION:g}]")
            set_(self, "duration", duration)
        if self.run is not None:
            run = check_run(self.run)
            if not parts & set(DEFAULT_RUNS):
                raise InvalidParameterError(
                    "run [m]", run, f"left out: only {', '.join(DEFAULT_RUNS)} have one"
                )
            set_(self, "run", run)
        if self.count is not None:
            if "stairs" not in parts:
                raise InvalidParameterError(
                    "stairs count", self.count, "left out: only stairs have one"
                )
            set_(self, "count", check_stairs_count(self.count))
        if self.gap is not None:
            gap = check_gap(self.gap)
            if not any(len(terrain_parts(name)) > 1 for name in self.terrains):
                raise InvalidParameterError(
                    "gap [m]", gap, "left out: only combined terrains (a+b) have one"
                )
            set_(self, "gap", gap)
        if self.stance_reference is not None or self.touchdown_rate is not None:
            # The landing options' own checks (a bool, a rate > 0), on a landing that plans
            # (only when given: walking imports placo).
            from walking.landing import LandingParams

            given = LandingParams(
                stance_reference=self.stance_reference, touchdown_rate=self.touchdown_rate
            )
            if self.touchdown_rate is not None:
                set_(self, "touchdown_rate", float(given.touchdown_rate))
        if self.stance_reference and set(self.landings) == {"off"}:
            raise InvalidParameterError(
                "stance_reference", True, "False when every landing is off (off plans no landing)"
            )
        if self.touchdown_rate is not None and set(self.landings) == {"off"}:
            raise InvalidParameterError(
                "touchdown_rate [m/s]", self.touchdown_rate, "left out when every landing is off"
            )
        if self.contact_force is not None:
            from walking.landing import LandingParams

            if set(self.landings) == {"off"}:
                raise InvalidParameterError(
                    "contact_force [N]", self.contact_force, "left out when every landing is off"
                )
            force = float(LandingParams(contact_force=self.contact_force).contact_force)
            set_(self, "contact_force", force)
        if self.foot_rise_ratio is not None:
            # GaitParams' own check; imported only when the option is given (walking
            # imports placo, which a default campaign's spec does without).
            from walking import GaitParams

            ratio = float(GaitParams(foot_rise_ratio=self.foot_rise_ratio).foot_rise_ratio)
            set_(self, "foot_rise_ratio", ratio)
        if self.single_support is not None:
            from walking import GaitParams

            duration = float(
                GaitParams(single_support_duration=self.single_support).single_support_duration
            )
            set_(self, "single_support", duration)

    def conditions(self) -> list[Condition]:
        """The grid, terrain outermost and the CoM observer innermost.

        ``run`` goes to the terrains that have one (:data:`biped.terrain.DEFAULT_RUNS`),
        ``count`` to the stairs, ``gap`` to the combinations, ``stance_reference`` and
        ``touchdown_rate`` and ``contact_force`` to the landings that plan (not ``off``, which
        stays the walk
        without landing control), ``foot_rise_ratio`` and ``single_support`` to every walk;
        without ``com_observers``, each feet's CoM source
        (:func:`biped.model.default_com_observer`).
        """
        from biped.model import default_com_observer
        from biped.terrain import DEFAULT_RUNS, terrain_parts

        grid = itertools.product(self.terrains, self.heights, self.landings, self.feet, self.noises)
        return [
            Condition(
                *cell,
                run=self.run if set(terrain_parts(cell[0])) & set(DEFAULT_RUNS) else None,
                count=self.count if "stairs" in terrain_parts(cell[0]) else None,
                com_observer=observer,
                gap=self.gap if len(terrain_parts(cell[0])) > 1 else None,
                stance_reference=self.stance_reference if cell[2] != "off" else False,
                touchdown_rate=self.touchdown_rate if cell[2] != "off" else None,
                foot_rise_ratio=self.foot_rise_ratio,
                contact_force=self.contact_force if cell[2] != "off" else None,
                single_support=self.single_support,
            )
            for cell in grid
            for observer in (
                (default_com_observer(cell[3]),)
                if self.com_observers is None
                else self.com_observers
            )
        ]

    def tasks(self) -> list[tuple[Condition, int]]:
        """Every (condition, seed) of the campaign."""
        return [(c, seed) for c in self.conditions() for seed in range(self.episodes)]


# --------------------------------------------------------------------------- episodes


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


def _run_one(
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


# --------------------------------------------------------------------------- results file

_ROW_KEYS = ("key", "terrain", "height_m", "landing", "feet", "noise", "seed", "success")


def _parse_rows(data: bytes, path: Path) -> tuple[list[dict[str, Any]], int]:
    """Rows of a results file, and the byte length of its complete lines.

    A last line without its newline (a crash mid-write) is left out; any other line that
    is not a results row raises :class:`BipedError` naming the line.
    """
    complete = data.rfind(b"\n") + 1
    rows = []
    for number, line in enumerate(data[:complete].splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except ValueError:
            raise BipedError(f"{path} line {number} is not JSON; fix or move the file") from None
        if not isinstance(row, dict) or any(k not in row for k in _ROW_KEYS):
            raise BipedError(f"{path} line {number} is not a results row (keys {_ROW_KEYS})")
        rows.append(row)
    return rows, complete


def load_results(path: str | os.PathLike) -> list[dict[str, Any]]:
    """The rows of a ``results.jsonl`` file, first row kept per (condition, seed) key.

    Raises:
        BipedError: A line (but a truncated last one) is not a results row.
    """
    path = Path(path)
    if not path.exists():
        return []
    rows, _ = _parse_rows(path.read_bytes(), path)
    return _dedupe(rows)


def _dedupe(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    seen: set[tuple[str, int]] = set()
    out = []
    for row in rows:
        key = (row["key"], int(row["seed"]))
        if key not in seen:
            seen.add(key)
            out.append(row)
    return out


class _ResultsWriter:
    """Append-only ``results.jsonl``, locked against a second campaign, one fsync a row."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file: IO[bytes] = open(path, "ab+")  # closed in close()
        try:
            import fcntl

            fcntl.flock(self.file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # not POSIX: no lock
            pass
        except OSError:
            self.file.close()
            raise BipedError(f"{path} is being written by another campaign") from None
        try:
            self.file.seek(0)
            rows, complete = _parse_rows(self.file.read(), path)
            self.file.truncate(complete)  # drop a line cut short by a crash
        except BaseException:
            self.file.close()
            raise
        self.rows = _dedupe(rows)
        self.keys = {(r["key"], int(r["seed"])) for r in self.rows}

    def append(self, row: dict[str, Any]) -> bool:
        """Write ``row`` unless its key is already there; True if written."""
        key = (row["key"], int(row["seed"]))
        if key in self.keys:
            return False
        line = json.dumps(row, sort_keys=True, allow_nan=False).encode() + b"\n"
        self.file.write(line)
        self.file.flush()
        os.fsync(self.file.fileno())
        self.keys.add(key)
        self.rows.append(row)
        return True

    def close(self) -> None:
        self.file.close()


# --------------------------------------------------------------------------- statistics


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a success probability from ``successes`` out of ``n``.

    Args:
        successes: Number of successes, ``0 <= successes <= n``.
        n: Number of trials, ``>= 1``.
        z: Normal quantile (1.959964 for 95 %).

    Raises:
        InvalidParameterError: On ``n < 1``, ``successes`` outside ``[0, n]`` or ``z <= 0``.
    """
    if n < 1:
        raise InvalidParameterError("trials n", n, ">= 1")
    if not 0 <= successes <= n:
        raise InvalidParameterError("successes", successes, f"in [0, {n}]")
    z = check_finite("z", z)
    if z <= 0.0:
        raise InvalidParameterError("z", z, "> 0")
    p = successes / n
    z2 = z * z
    denominator = 1.0 + z2 / n
    center = (p + z2 / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n))
    low = 0.0 if successes == 0 else max(0.0, center - half)  # exact at the ends
    high = 1.0 if successes == n else min(1.0, center + half)
    return low, high


def _condition_entry(condition: Condition, rows: list[dict[str, Any]]) -> dict[str, object]:
    n = len(rows)
    successes = sum(bool(r["success"]) for r in rows)
    low, high = wilson_interval(successes, n) if n else (None, None)
    impacts = [
        r["metrics"]["peak_impact_N"]
        for r in rows
        if isinstance(r.get("metrics"), dict)
        and isinstance(r["metrics"].get("peak_impact_N"), int | float)
    ]
    causes: dict[str, int] = {}
    for r in rows:
        if not r["success"]:
            cause = r.get("cause") or r.get("outcome") or "unknown"
            causes[cause] = causes.get(cause, 0) + 1
    return {
        **condition.fields(),
        "episodes": n,
        "successes": successes,
        "success_rate": successes / n if n else None,
        "ci95_low": low,
        "ci95_high": high,
        "median_peak_impact_N": float(statistics.median(impacts)) if impacts else None,
        "failure_causes": dict(sorted(causes.items())),
    }


def summarize(
    rows: Iterable[Mapping[str, Any]], conditions: Sequence[Condition] = ()
) -> list[dict[str, object]]:
    """One summary entry per condition: ``conditions`` in order, then any other in ``rows``.

    Each entry holds the condition fields, ``episodes``, ``successes``, ``success_rate``,
    ``ci95_low``/``ci95_high`` (Wilson, z = :data:`Z95`), ``median_peak_impact_N`` and
    ``failure_causes`` (cause -> count). A condition without rows has ``None`` rates.
    """
    rows = list(rows)  # read twice
    by_key: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_key.setdefault(row["key"], []).append(dict(row))
    return [
        _condition_entry(condition, by_key.get(key, []))
        for key, condition in _ordered_conditions(rows, conditions).items()
    ]


def _ordered_conditions(
    rows: Iterable[Mapping[str, Any]], conditions: Sequence[Condition]
) -> dict[str, Condition]:
    """Key -> condition: ``conditions`` in order, then those only in ``rows``, sorted."""
    found: dict[str, Condition] = {}
    for row in rows:
        found.setdefault(row["key"], Condition.from_fields(row))
    order = list(dict.fromkeys(c.key() for c in conditions))
    named = {c.key(): c for c in conditions}
    extra = sorted(set(found) - set(order), key=lambda k: _sort_key(found[k]))
    return {key: named.get(key) or found[key] for key in order + extra}


def mcnemar_exact_p(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value of two conditions walked on the same seeds.

    Only the discordant seeds count, those one condition crossed and the other did not.
    If both conditions succeed equally often, each of the ``n = only_a + only_b``
    discordant seeds is ``a``'s with probability 1/2, so
    ``p = min(1, 2 P[X <= min(only_a, only_b)])`` with ``X ~ Binomial(n, 1/2)``.

    Args:
        only_a: Seeds that ``a`` crossed and ``b`` did not (an integer >= 0).
        only_b: Seeds that ``b`` crossed and ``a`` did not (an integer >= 0).

    Returns:
        The p-value, in [0, 1] (under 1e-308 it rounds to 0); 1 when no seed is
        discordant.

    Raises:
        InvalidParameterError: On a count that is not an integer >= 0.
    """
    for name, value in (("only_a", only_a), ("only_b", only_b)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
            raise InvalidParameterError(name, value, "an integer >= 0")
    only_a, only_b = int(only_a), int(only_b)
    n = only_a + only_b
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(only_a, only_b) + 1))
    return min(1.0, tail / 2 ** (n - 1))  # exact integers: no overflow for large n


def paired_comparisons(
    rows: Iterable[Mapping[str, Any]], conditions: Sequence[Condition] = ()
) -> list[dict[str, object]]:
    """Each pair of conditions on the same course, over the seeds both walked.

    A seed's terrain depends on the course (:data:`COURSE_FIELDS`) and the seed only, so two
    conditions on one course meet the same ground seed by seed, and which seeds each
    crossed is a paired comparison: an episode's outcome is chaotic, and the seeds that
    two conditions fail on are often different ones, so their success rates alone say
    little about which is better. Every pair on a course is listed, with no correction
    for the number of pairs.

    Args:
        rows: Results rows (``key``, ``seed``, ``success`` and the condition fields); of a
            (key, seed) given twice the first counts, as in the results file.
        conditions: Conditions to take first, in this order (:func:`summarize`'s); those
            only in ``rows`` follow, sorted.

    Returns:
        One entry per pair ``(a, b)``, ``a`` first in that order, with at least one seed
        in common: ``a`` and ``b`` (the condition keys), ``course`` (the course fields),
        ``differs`` (``{field: [a's value, b's value]}``), ``seeds`` (in common), ``both``,
        ``only_a``, ``only_b``, ``neither`` (seeds crossed by both, by ``a`` alone, by
        ``b`` alone, by neither) and ``mcnemar_p`` (:func:`mcnemar_exact_p`).
    """
    rows = list(rows)
    outcomes: dict[str, dict[int, bool]] = {}
    for row in rows:
        outcomes.setdefault(row["key"], {}).setdefault(int(row["seed"]), bool(row["success"]))
    ordered = [(key, c.fields()) for key, c in _ordered_conditions(rows, conditions).items()]
    pairs = []
    for (key_a, a), (key_b, b) in itertools.combinations(ordered, 2):
        if any(a[name] != b[name] for name in COURSE_FIELDS):
            continue
        seen_a, seen_b = outcomes.get(key_a, {}), outcomes.get(key_b, {})
        seeds = sorted(seen_a.keys() & seen_b.keys())
        if not seeds:
            continue
        both = sum(seen_a[s] and seen_b[s] for s in seeds)
        only_a = sum(seen_a[s] and not seen_b[s] for s in seeds)
        only_b = sum(seen_b[s] and not seen_a[s] for s in seeds)
        pairs.append(
            {
                "a": key_a,
                "b": key_b,
                "course": {name: a[name] for name in COURSE_FIELDS},
                "differs": _differs(a, b),
                "seeds": len(seeds),
                "both": both,
                "only_a": only_a,
                "only_b": only_b,
                "neither": len(seeds) - both - only_a - only_b,
                "mcnemar_p": mcnemar_exact_p(only_a, only_b),
            }
        )
    return pairs


#: Condition fields of the landing options, which a landing that plans has and off has not.
_LANDING_OPTION_FIELDS = ("stance_reference", "touchdown_rate_m_per_s", "contact_force_N")


def _differs(a: Mapping[str, Any], b: Mapping[str, Any]) -> dict[str, list]:
    """The fields in which two conditions differ, ``{field: [a's, b's]}``.

    Between a landing that plans and ``off``, the landing alone (off has no landing options).
    """
    one_off = (a["landing"] == "off") != (b["landing"] == "off")
    return {
        name: [a[name], b[name]]
        for name in a
        if a[name] != b[name] and not (one_off and name in _LANDING_OPTION_FIELDS)
    }


def _sort_key(c: Condition) -> tuple:
    run = -1.0 if c.run is None else c.run
    count = -1 if c.count is None else c.count
    gap = -1.0 if c.gap is None else c.gap
    return (
        c.terrain,
        run,
        count,
        gap,
        c.height,
        c.landing,
        c.stance_reference,
        c.touchdown_rate,
        c.foot_rise_ratio,
        -1.0 if c.contact_force is None else c.contact_force,
        c.single_support,
        c.feet,
        c.noise,
        c.com_observer,
    )


def _terrain_label(entry: Mapping[str, Any]) -> str:
    """An entry's or a course's terrain, with its run, count and gap where given."""
    label = entry["terrain"]
    if entry.get("run_m") is not None:
        label += f", run {entry['run_m']:g} m"
    if entry.get("stairs_count") is not None:
        label += f", {entry['stairs_count']} stairs"
    if entry.get("gap_m") is not None:
        label += f", gap {entry['gap_m']:g} m"
    return label


def _label(entry: Mapping[str, Any]) -> str:
    """A summary entry's terrain, with its run, count, gap, observer and gait.

    Each where given; the observer where it is not the feet's default, the rise ratio and
    single support where they are not the gait's. Old entries have no run, count, gap or
    gait fields (their gait is :data:`KEYLESS`'s), and their CoM observer is the kinematic
    one.
    """
    from biped.model import DEFAULT_COM_OBSERVERS
    from walking import GaitParams

    gait = GaitParams()
    label = _terrain_label(entry)
    observer = entry.get("com_observer") or "kinematic"
    if observer != DEFAULT_COM_OBSERVERS.get(entry.get("feet")):
        label += f", {observer} CoM observer"
    ratio = _or(entry.get("foot_rise_ratio"), KEYLESS["foot_rise_ratio"])
    if ratio != gait.foot_rise_ratio:
        label += f", foot rise ratio {ratio:g}"
    single = _or(entry.get("single_support_s"), KEYLESS["single_support"])
    if single != gait.single_support_duration:
        label += f", single support {single:g} s"
    return label


def _landing_label(entry: Mapping[str, Any]) -> str:
    """A summary entry's landing, with the landing options that are not its defaults.

    E.g. ``pi, no stance reference`` or ``pi + touchdown rate 0.2 m/s``. An entry's null
    touchdown rate is not limited; an old entry's null contact force is
    :data:`KEYLESS`'s.
    """
    from walking.landing import LANDING_MODES, LandingParams

    label = entry["landing"]
    if entry["landing"] not in LANDING_MODES:
        return label
    default = LandingParams(mode=entry["landing"])
    if bool(entry.get("stance_reference")) != default.stance_reference:
        label += " + stance reference" if entry.get("stance_reference") else ", no stance reference"
    rate = _or(entry.get("touchdown_rate_m_per_s"), math.inf)
    if rate != default.touchdown_rate:
        label += ", no touchdown rate" if math.isinf(rate) else f" + touchdown rate {rate:g} m/s"
    if default.enabled:
        force = _or(entry.get("contact_force_N"), KEYLESS["contact_force"])
        if force != default.contact_force:
            label += f" + contact force {force:g} N"
    return label


def _markdown_table(entries: Sequence[Mapping[str, Any]]) -> str:
    header = (
        "| terrain | height [cm] | landing | feet | noise | episodes | successes "
        "| success rate | 95 % CI (Wilson) | median peak impact [N] | failure causes |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for e in entries:
        rate = "–" if e["success_rate"] is None else f"{100 * e['success_rate']:.0f} %"
        ci = (
            "–"
            if e["ci95_low"] is None
            else f"{100 * e['ci95_low']:.0f}–{100 * e['ci95_high']:.0f} %"
        )
        impact = "–" if e["median_peak_impact_N"] is None else f"{e['median_peak_impact_N']:.1f}"
        causes = ", ".join(f"{k} {v}" for k, v in e["failure_causes"].items()) or "–"
        lines.append(
            f"| {_label(e)} | {100 * e['height_m']:g} | {_landing_label(e)} | {e['feet']} "
            f"| {e['noise']:g} | {e['episodes']} | {e['successes']} | {rate} | {ci} "
            f"| {impact} | {causes} |"
        )
    return header + "\n".join(lines) + "\n"


def _course_label(course: Mapping[str, Any]) -> str:
    """A course (:data:`COURSE_FIELDS`): its terrain, run, count and gap where given, height."""
    return _terrain_label(course) + f", {100 * course['height_m']:g} cm"


#: What a condition field's None means in the paired table, where it is not the default.
_NONE_SHOWN = {"touchdown_rate_m_per_s": "inf", "contact_force_N": "none"}


def _shown(value: object, name: str = "") -> str:
    """A condition field's value in the paired table: on / off, ``default`` for None.

    A None touchdown rate is ``inf`` (not limited), off's None contact force ``none``.
    """
    if value is None:
        return _NONE_SHOWN.get(name, "default")
    if isinstance(value, bool):
        return "on" if value else "off"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _paired_table(pairs: Sequence[Mapping[str, Any]]) -> str:
    """The paired comparisons as a markdown section (empty without pairs)."""
    if not pairs:
        return ""
    lines = [
        "",
        "Paired over the same seeds (each seed the same terrain for both; McNemar's exact "
        "test on the seeds only one crossed):",
        "",
        "| course | a | b | seeds | both crossed | only a | only b | neither | p |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for pair in pairs:
        course = _course_label(pair["course"])
        differs = pair["differs"].items()
        a = ", ".join(f"{name} {_shown(values[0], name)}" for name, values in differs)
        b = ", ".join(f"{name} {_shown(values[1], name)}" for name, values in differs)
        lines.append(
            f"| {course} | {a} | {b} | {pair['seeds']} | {pair['both']} | {pair['only_a']} "
            f"| {pair['only_b']} | {pair['neither']} | {pair['mcnemar_p']:.3g} |"
        )
    return "\n".join(lines) + "\n"


def _plot(entries: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """Success rate against step height with Wilson bars, a line per landing/feet/noise."""
    from matplotlib.figure import Figure  # no pyplot: no global backend to switch

    terrains = list(dict.fromkeys(_label(e) for e in entries)) or ["(no episodes)"]
    fig = Figure(figsize=(5.6 * len(terrains), 4.2), layout="constrained")
    axes = fig.subplots(1, len(terrains), squeeze=False)[0]
    for ax, terrain in zip(axes, terrains, strict=True):
        lines: dict[tuple, list[Mapping[str, Any]]] = {}
        for e in entries:
            if _label(e) == terrain and e["episodes"]:
                lines.setdefault((_landing_label(e), e["feet"], e["noise"]), []).append(e)
        heights = sorted({100 * e["height_m"] for group in lines.values() for e in group})
        gap = min((b - a for a, b in itertools.pairwise(heights)), default=1.0)
        for i, ((landing, feet, noise), points) in enumerate(lines.items()):
            points = sorted(points, key=lambda e: e["height_m"])
            dodge = 0.04 * gap * (i - 0.5 * (len(lines) - 1))  # keep equal bars apart
            x = [100 * e["height_m"] + dodge for e in points]
            y = [e["success_rate"] for e in points]
            yerr = [
                [max(0.0, e["success_rate"] - e["ci95_low"]) for e in points],
                [max(0.0, e["ci95_high"] - e["success_rate"]) for e in points],
            ]
            ax.errorbar(
                x,
                y,
                yerr=yerr,
                marker="o",
                capsize=3,
                label=f"{landing} / {feet} / noise {noise:g}",
            )
        ax.set_title(terrain)
        ax.set_xlabel("step height [cm]")
        ax.set_ylabel("success rate (95 % Wilson interval)")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        if lines:
            ax.legend(fontsize=8, title="landing / feet / noise", title_fontsize=8)
    fig.savefig(path, dpi=110)
    return path


# --------------------------------------------------------------------------- campaign


@dataclass(frozen=True)
class CampaignProgress:
    """Where a running campaign stands (passed to the progress callback)."""

    written: int  # rows written by this call
    failed_to_run: int  # runner errors so far
    total: int  # episodes this call runs
    successes: int  # successful rows written by this call

    @property
    def done(self) -> int:
        """Episodes finished one way or the other."""
        return self.written + self.failed_to_run

    @property
    def success_rate(self) -> float | None:
        """Successes over rows written (None before the first)."""
        return self.successes / self.written if self.written else None


class _ProgressBar:
    """A one-line progress bar with the running success rate on stderr (tty only)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.shown = False

    def __call__(self, p: CampaignProgress) -> None:
        if not self.enabled or not p.total:
            return
        bar = "#" * int(30 * p.done / p.total)
        rate = "–" if p.success_rate is None else f"{100 * p.success_rate:.0f} %"
        failed = f", {p.failed_to_run} failed to run" if p.failed_to_run else ""
        print(
            f"\rstress [{bar:<30s}] {p.done}/{p.total} success {rate}{failed}   ",
            end="",
            file=sys.stderr,
            flush=True,
        )
        self.shown = True

    def close(self) -> None:
        if self.shown:
            print(file=sys.stderr)
            self.shown = False


@contextlib.contextmanager
def local_cluster(workers: int) -> Iterator[Any]:
    """A dask ``LocalCluster`` of ``workers`` processes, one thread each, as campaigns use.

    The workers run with ``OMP_NUM_THREADS=1`` (and MKL, OpenBLAS); their nannies restart
    a worker that dies. Yields the cluster; closes it on exit.
    """
    import logging

    import dask
    from distributed import LocalCluster

    # The cluster's own clean-up of a "lost" worker (after lost-worker-timeout, 15 s by
    # default) can close a nanny for good when it fires while a later death is being
    # restarted; with every nanny gone a campaign would wait for ever. The nannies do
    # restart dead workers, so put it off past any campaign.
    with dask.config.set({"distributed.deploy.lost-worker-timeout": _LOST_WORKER_TIMEOUT}):
        cluster = _despite_a_slow_event_loop(
            lambda: LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port (the scheduler serves HTTP anyway)
                silence_logs=logging.ERROR,
                env=_WORKER_ENV,
            ),
            f"a local cluster of {workers} workers",
        )
        with cluster:
            yield cluster


def _despite_a_slow_event_loop(make: Callable[[], Any], what: str) -> Any:
    """``make()``, tried again while distributed's event loop misses its start.

    A dask client or local cluster runs its event loop in a thread that distributed
    starts and then waits a fixed 10 s for; on an overloaded machine the thread can
    miss that, and distributed fails with a bare ``AssertionError`` from
    ``LoopRunner._start_unlocked`` (seen once in CI, on 2 cores). That failure is tried
    again, up to ``_LOOP_START_TRIES`` times in all; any other error is passed on.

    Raises:
        BipedError: the loop missed its start on every try; names ``what``.
    """
    for _ in range(_LOOP_START_TRIES):
        try:
            return make()
        except AssertionError as error:
            if not _missed_its_start(error):
                raise
    raise BipedError(
        f"cannot start {what}: dask's event loop did not start within its 10 s, "
        f"{_LOOP_START_TRIES} times (is this machine overloaded?)"
    )


def _missed_its_start(error: AssertionError) -> bool:
    """Whether ``error`` is distributed's event loop missing its start (see above)."""
    import traceback

    frames = traceback.extract_tb(error.__traceback__)
    return bool(frames) and frames[-1].name == "_start_unlocked"


@contextlib.contextmanager
def _client(workers: int | None, scheduler: str | None, n_tasks: int):
    """A dask client: on ``scheduler``, or on a local cluster of ``workers`` processes."""
    from distributed import Client

    if scheduler is not None:
        try:
            client = _despite_a_slow_event_loop(
                lambda: Client(scheduler, timeout="10s"), f"a client of --scheduler {scheduler!r}"
            )
        except (OSError, TimeoutError, ValueError) as error:
            raise BipedError(f"cannot connect to --scheduler {scheduler!r}: {error}") from None
        with client:
            yield client, f"scheduler {scheduler}"
        return
    n = max(1, min(int(workers), n_tasks))
    with local_cluster(n) as cluster, Client(cluster) as client:
        client.register_plugin(_ignore_interrupts_plugin(), name="biped-stress-no-sigint")
        yield client, f"local cluster, {n} worker processes"


def _ignore_interrupts_plugin() -> Any:
    """A worker plugin: local workers ignore Ctrl-C (this process stops them, quietly)."""
    from distributed import WorkerPlugin

    class IgnoreInterrupts(WorkerPlugin):  # pickled by value: distributed stays unimported
        def setup(self, worker: Any) -> None:
            import signal
            import threading

            if threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGINT, signal.SIG_IGN)

    return IgnoreInterrupts()


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def run_campaign(
    spec: CampaignSpec,
    out_dir: str | os.PathLike,
    *,
    resume: bool = False,
    episode_fn: EpisodeFn = run_episode,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[CampaignProgress], None] | None = None,
) -> dict[str, object]:
    """Run the campaign's missing episodes on dask; write results, summary and plot.

    Args:
        spec: The grid and the seeds.
        out_dir: Output folder (created): ``results.jsonl``, ``summary.json``,
            ``summary.md``, ``success_rate.png``.
        resume: Run only the (condition, seed) keys missing from ``results.jsonl``;
            without it an existing non-empty results file is an error.
        episode_fn: ``episode_fn(condition, seed, duration) -> (outcome, cause, metrics)``,
            deterministic; pickled by cloudpickle for the workers.
        workers: Processes of the local cluster (one thread each; default: the CPUs
            available, at most one per episode). Not with ``scheduler``.
        scheduler: Address of an existing dask scheduler (``tcp://host:8786``).
        progress: Called with a :class:`CampaignProgress` after each finished episode.

    Returns:
        The summary (also written to ``summary.json``): ``episodes_total`` (rows in the
        results file), ``episodes_run`` (rows written by this call), ``failed_to_run``
        (runner errors: the episode function raised or its worker kept dying; not
        written, so a resume retries them), ``errors`` (the first few), the paths
        ``results``, ``summary_json``, ``summary_md``, ``plot``, ``executor``,
        ``campaign_wall_time_s``, ``conditions`` (see :func:`summarize`) and ``paired``
        (see :func:`paired_comparisons`).

    Raises:
        InvalidParameterError: ``workers < 1``, or both ``workers`` and ``scheduler``.
        BipedError: The results file exists and is not empty but ``resume`` is False, it
            holds episodes of another ``duration``, another campaign is writing it, or
            the scheduler cannot be reached.
    """
    if workers is not None and scheduler is not None:
        raise InvalidParameterError("workers", workers, "left out when a scheduler is given")
    if workers is not None and (isinstance(workers, bool) or int(workers) != workers):
        raise InvalidParameterError("workers", workers, "an integer >= 1")
    if workers is not None and workers < 1:
        raise InvalidParameterError("workers", workers, ">= 1")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = out / RESULTS_FILE
    if not resume and results.exists() and results.stat().st_size > 0:
        raise BipedError(
            f"{results} already holds results; use --resume to run only the missing "
            "episodes, or another --out"
        )
    started = time.perf_counter()
    writer = _ResultsWriter(results)
    try:
        durations = {r.get("duration_s") for r in writer.rows}
        if durations - {spec.duration}:
            raise BipedError(
                f"{results} holds episodes of duration {sorted(map(str, durations))} s; "
                f"this campaign asks for {spec.duration} (use the same --duration or "
                "another --out)"
            )
        missing = [(c, s) for c, s in spec.tasks() if (c.key(), s) not in writer.keys]
        written = successes = failed = 0
        errors: list[dict[str, object]] = []
        executor = "nothing to run"
        if missing:
            import cloudpickle
            from distributed import as_completed

            fn_blob = cloudpickle.dumps(episode_fn)
            n_workers = _default_workers() if workers is None and scheduler is None else workers
            with _client(n_workers, scheduler, len(missing)) as (client, executor):
                futures = {
                    client.submit(_run_one, fn_blob, c, s, spec.duration, pure=False): (c, s)
                    for c, s in missing
                }
                # Results are fetched as each episode ends (with_results): a finished row
                # is not left on a worker that may die before it is gathered.
                done = as_completed(futures, with_results=True, raise_errors=False)
                for future, row in done:
                    condition, seed = futures.pop(future)
                    if future.status == "finished":
                        error = row.get("error") if "key" not in row else None
                    elif future.status == "error":  # e.g. KilledWorker: it kept dying
                        exception = future.exception()
                        error = f"{type(exception).__name__}: {exception}"
                    else:
                        error = f"episode {future.status}"  # e.g. the scheduler restarted
                    future.release()  # forget it: a lost worker must not recompute it
                    if error is not None:
                        failed += 1
                        if len(errors) < _MAX_ERRORS_LISTED:
                            errors.append({"key": condition.key(), "seed": seed, "error": error})
                    elif writer.append(row):
                        written += 1
                        successes += bool(row["success"])
                    if progress is not None:
                        progress(CampaignProgress(written, failed, len(missing), successes))
        rows = list(writer.rows)
    finally:
        writer.close()
    entries = summarize(rows, spec.conditions())
    pairs = paired_comparisons(rows, spec.conditions())
    summary: dict[str, object] = {
        "out": str(out.resolve()),
        "results": str(results.resolve()),
        "summary_json": str((out / SUMMARY_JSON).resolve()),
        "summary_md": str((out / SUMMARY_MD).resolve()),
        "plot": str((out / PLOT_FILE).resolve()),
        "episodes_total": len(rows),
        "episodes_run": written,
        "failed_to_run": failed,
        "errors": errors,
        "episodes_per_condition": spec.episodes,
        "duration_s": spec.duration,
        "executor": executor,
        "campaign_wall_time_s": time.perf_counter() - started,
        "conditions": entries,
        "paired": pairs,
    }
    summary = json_ready(summary)  # type: ignore[assignment]
    (out / SUMMARY_JSON).write_text(json.dumps(summary, indent=2) + "\n")
    (out / SUMMARY_MD).write_text(_markdown_table(entries) + _paired_table(pairs))
    _plot(entries, out / PLOT_FILE)
    return summary


# --------------------------------------------------------------------------- command line


def _name_list(text: str) -> list[str]:
    items = [item.strip() for item in text.split(",")]
    if any(not item for item in items):
        raise argparse.ArgumentTypeError(f"empty name in {text!r}")
    return items


def _float_list(text: str) -> list[float]:
    out = []
    for item in text.split(","):
        try:
            out.append(float(item))
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {item.strip()!r}") from None
    return out


def add_stress_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``stress`` to the ``biped`` sub-commands (``parser.add_subparsers(...)``)."""
    p = subparsers.add_parser(
        "stress", help="terrain stress-test campaign on dask.distributed (seeded episodes)"
    )
    p.add_argument(
        "--terrain",
        type=_name_list,
        default=["random-steps"],
        help="terrain(s), comma-separated (flat, step-up, step-down, stairs, random-steps, "
        "slope, soft, or several joined by +: step-up+stairs)",
    )
    p.add_argument(
        "--heights",
        type=_float_list,
        default=[0.01, 0.02, 0.04, 0.06],
        help="step heights, comma-separated [m]",
    )
    p.add_argument("--episodes", type=int, default=20, help="seeds 0..N-1 per condition")
    p.add_argument(
        "--landing", type=_name_list, default=["pi"], help=f"comma-separated: {', '.join(LANDINGS)}"
    )
    p.add_argument(
        "--feet", type=_name_list, default=["pcfs"], help=f"comma-separated: {', '.join(FEET)}"
    )
    p.add_argument(
        "--noise", type=_float_list, default=[0.0], help="sensor noise levels, comma-separated"
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=int, help="local worker processes, one thread each (default: CPUs)"
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="existing dask scheduler")
    p.add_argument("--duration", type=float, help="simulated time per episode [s]")
    p.add_argument(
        "--run",
        type=float,
        help="length of each stair, random-steps foothold or soft plate [m] (default: "
        "0.3, 0.25, 0.25)",
    )
    p.add_argument("--count", type=int, help="how many stairs (default: 5)")
    p.add_argument(
        "--gap", type=float, help="level ground between a combined terrain's parts (0.8) [m]"
    )
    p.add_argument(
        "--stance-reference",
        action=argparse.BooleanOptionalAction,
        help="plan the swing's end and the CoM height from the stance foot's command "
        "(LandingParams.stance_reference; default: on), for every landing but off",
    )
    p.add_argument(
        "--touchdown-rate",
        type=float,
        metavar="RATE",
        help="after touchdown the swing foot's planned height comes down at most this fast "
        "(LandingParams.touchdown_rate; default 0.1; inf: as planned), for every landing but "
        "off [m/s]",
    )
    p.add_argument(
        "--foot-rise-ratio",
        type=float,
        metavar="R",
        help="share of the swing the foot spends at its apex, in [0, 1) (GaitParams."
        "foot_rise_ratio; default 0), for every walk",
    )
    p.add_argument(
        "--contact-force",
        type=float,
        metavar="F",
        help="the force a landing foot holds after touchdown, before the weight comes; it has "
        "found the ground at 20 N under it (LandingParams.contact_force; default 50), for "
        "every landing but off [N]",
    )
    p.add_argument(
        "--single-support",
        type=float,
        metavar="T",
        help="duration of a single support (GaitParams.single_support_duration; default "
        "0.4), for every walk [s]",
    )
    p.add_argument(
        "--com-observer",
        type=_name_list,
        help="the stabilizer's CoM, comma-separated: kinematic (leg odometry) or zmp (a LIPM "
        "observer driven by the spring ZMP); default: zmp on pcfs feet, kinematic on rigid",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--resume", action="store_true", help="run only the episodes missing from DIR")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=cmd_stress, episode_fn=run_episode)
    return p


def cmd_stress(args: argparse.Namespace) -> int:
    """Run ``biped stress``; 0, or 1 if some episodes failed to run (rerun with --resume).

    Raises:
        PcfsError: A user mistake (the caller prints it as one line and exits 2).
    """
    spec = CampaignSpec(
        heights=tuple(args.heights),
        episodes=args.episodes,
        terrains=tuple(args.terrain),
        landings=tuple(args.landing),
        feet=tuple(args.feet),
        noises=tuple(args.noise),
        duration=args.duration,
        run=args.run,
        count=args.count,
        gap=args.gap,
        stance_reference=args.stance_reference,
        touchdown_rate=args.touchdown_rate,
        foot_rise_ratio=args.foot_rise_ratio,
        contact_force=args.contact_force,
        single_support=args.single_support,
        com_observers=None if args.com_observer is None else tuple(args.com_observer),
    )
    check_output_dir("--out", args.out)
    bar = _ProgressBar(not args.json)
    try:
        summary = run_campaign(
            spec,
            args.out,
            resume=args.resume,
            episode_fn=args.episode_fn,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=bar,
        )
    except KeyboardInterrupt:
        bar.close()
        print(
            f"biped stress: interrupted; finished episodes are kept in "
            f"{Path(args.out) / RESULTS_FILE}, rerun with --resume",
            file=sys.stderr,
        )
        return 130
    finally:
        bar.close()
    if args.json:
        print(json.dumps(summary))
    else:
        print(Path(summary["summary_md"]).read_text(), end="")
        print(
            f"{summary['episodes_run']} episodes run, {summary['episodes_total']} in "
            f"{summary['results']}"
        )
        print(f"summary: {summary['summary_json']}, plot: {summary['plot']}")
    if summary["failed_to_run"]:
        first = summary["errors"][0]
        print(
            f"biped stress: {summary['failed_to_run']} episodes failed to run (first: "
            f"{first['key']} seed {first['seed']}: {first['error']}); rerun with --resume",
            file=sys.stderr,
        )
        return 1
    return 0


def main_for_tests(argv: Sequence[str], episode_fn: EpisodeFn | None = None) -> int:
    """``biped stress ARGV`` as the ``biped`` command runs it, with an episode function.

    Returns the exit code (2 on a user mistake, printed as one line on stderr).
    """
    parser = UsageParser(prog="biped")
    add_stress_parser(
        parser.add_subparsers(dest="command", required=True, parser_class=UsageParser)
    )
    try:
        args = parser.parse_args(["stress", *argv])
    except SystemExit as exit_:
        return int(exit_.code or 0)
    if episode_fn is not None:
        args.episode_fn = episode_fn
    try:
        return args.func(args)
    except (PcfsError, OSError) as error:
        print(f"biped stress: error: {error}", file=sys.stderr)
        return EXIT_USAGE
