"""Run a campaign: its missing episodes on dask, then its report.

Every condition of a :class:`~biped.campaign.spec.CampaignSpec` runs for its seeds
(``0 .. episodes-1`` by default) on a dask cluster (a local one started here, or an existing
scheduler); each finished episode is appended at once to ``results.jsonl``, so a crash loses nothing
that finished and ``resume=True`` runs only the missing episodes. The tasks go seed by
seed (every condition of a seed before the next seed), so a campaign stopped early has
about as many seeds of each condition. An episode function that raises is a runner error,
counted in ``failed_to_run`` and not written, so a resume retries it; a worker that dies
has its episodes rerun elsewhere by dask. Each episode runs in a child process of its
worker with a wall-clock limit (:mod:`biped.campaign.sandbox`); one past it is killed and
written as a failed row, cause ``timeout``.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from biped.campaign.cluster import (
    TaskNotFinishedError,
    check_workers,
    completed,
    dask_client,
    default_workers,
    run_coroutine,
)
from biped.campaign.episode import (
    EpisodeFn,
    check_episode_timeout,
    default_episode_timeout,
    run_episode,
    run_one,
)
from biped.campaign.grid import Condition
from biped.campaign.ranges import format_seeds
from biped.campaign.report import PLOT_FILE, SUMMARY_JSON, SUMMARY_MD, write_report
from biped.campaign.spec import CampaignSpec
from biped.campaign.stats import height_ladders, paired_comparisons, summarize
from biped.campaign.store import RESULTS_FILE, ResultsFileError, ResultsWriter
from pcfs.clitools import json_ready
from pcfs.errors import InvalidParameterError

__all__ = ["CampaignProgress", "ProgressBar", "run_campaign"]

#: Runner errors listed in the summary (the count is always complete).
_MAX_ERRORS_LISTED = 20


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


class ProgressBar:
    """A :mod:`tqdm` bar of a campaign on stderr: done/total, success rate, failures, ETA.

    A progress callback of :func:`run_campaign`, drawn from the first finished episode on.
    Shown only when ``enabled`` and stderr is a terminal.
    """

    def __init__(self, enabled: bool) -> None:
        self._disable = None if enabled else True  # None: off when stderr is no terminal
        self._file = sys.stderr
        self._bar: Any = None

    def __call__(self, p: CampaignProgress) -> None:
        """Show ``p``."""
        if self._disable or not p.total:
            return
        rate = "–" if p.success_rate is None else f"{100 * p.success_rate:.0f} %"
        failed = f", {p.failed_to_run} failed to run" if p.failed_to_run else ""
        text = f"success {rate}{failed}"
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(
                total=p.total,
                initial=p.done,  # the clock starts at the first episode's end
                postfix=text,
                file=self._file,
                disable=self._disable,
                desc="stress",
                bar_format="{desc} [{bar:30}] {n_fmt}/{total_fmt}{postfix} [{elapsed}<{remaining}]",
                ascii=" #",
            )
            return
        self._bar.set_postfix_str(text, refresh=False)
        self._bar.update(p.done - self._bar.n)

    def close(self) -> None:
        """End the bar's line (if it was drawn)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def run_campaign(
    spec: CampaignSpec,
    out_dir: str | os.PathLike,
    *,
    resume: bool = False,
    episode_fn: EpisodeFn = run_episode,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[CampaignProgress], None] | None = None,
    episode_timeout: float | None = None,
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
        episode_timeout: Wall-clock limit of each episode [s], > 0; None: each one's
            :func:`~biped.campaign.episode.default_episode_timeout` (20 times its simulated
            time, at least 60 s). Each episode runs in a child process of its worker
            (:mod:`biped.campaign.sandbox`); one past its limit is killed and written as a
            failed row, outcome and cause ``timeout``.

    Returns:
        The summary (also written to ``summary.json``): ``episodes_total`` (rows in the
        results file), ``episodes_run`` (rows written by this call), ``failed_to_run``
        (runner errors: the episode function raised or its worker kept dying; not
        written, so a resume retries them), ``errors`` (the first few), the paths
        ``results``, ``summary_json``, ``summary_md``, ``plot``, ``executor``,
        ``episode_timeout_s`` (None: the default rule), ``campaign_wall_time_s``,
        ``seeds`` (the spec's, as ``--seeds`` takes them: ``0-19``), ``conditions`` (see
        :func:`summarize`), ``ladders`` (success against height per condition family,
        with ``max_height_at_90_m``: see :func:`height_ladders`) and ``paired`` (see
        :func:`paired_comparisons`).

    Raises:
        InvalidParameterError: ``workers < 1``, both ``workers`` and ``scheduler``, or
            ``episode_timeout`` not a number > 0.
        ResultsFileError: The results file exists and is not empty but ``resume`` is
            False, it holds episodes of another ``duration`` or a line that is not a
            row, or another campaign is writing it.
        BipedError: The scheduler cannot be reached.
    """
    if workers is not None and scheduler is not None:
        raise InvalidParameterError("workers", workers, "left out when a scheduler is given")
    if workers is not None:
        check_workers(workers)
    if episode_timeout is not None:
        episode_timeout = check_episode_timeout(episode_timeout)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = out / RESULTS_FILE
    if not resume and results.exists() and results.stat().st_size > 0:
        raise ResultsFileError(
            f"{results} already holds results; use --resume to run only the missing "
            "episodes, or another --out"
        )
    started = time.perf_counter()
    writer = ResultsWriter(results)
    try:
        durations = {r.get("duration_s") for r in writer.rows}
        if durations - {spec.duration}:
            raise ResultsFileError(
                f"{results} holds episodes of duration {sorted(map(str, durations))} s; "
                f"this campaign asks for {spec.duration} (use the same --duration or "
                "another --out)"
            )
        missing = [(c, s) for c, s in spec.tasks() if (c.key(), s) not in writer.keys]
        tally = _Tally()
        if missing:
            import cloudpickle

            n_workers = default_workers() if workers is None and scheduler is None else workers
            limits = {
                c.key(): (
                    default_episode_timeout(c, spec.duration)
                    if episode_timeout is None
                    else episode_timeout
                )
                for c, _ in missing
            }
            run = _run_missing(
                cloudpickle.dumps(episode_fn), spec, missing, limits, writer, tally, progress
            )
            run_coroutine(_on_client(n_workers, scheduler, len(missing), run))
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
        "episodes_run": tally.written,
        "failed_to_run": tally.failed,
        "errors": tally.errors,
        "episodes_per_condition": spec.episodes,
        "seeds": format_seeds(spec.seed_values()),
        "duration_s": spec.duration,
        "episode_timeout_s": episode_timeout,
        "executor": tally.executor,
        "campaign_wall_time_s": time.perf_counter() - started,
        "conditions": entries,
        "ladders": height_ladders(entries),
        "paired": pairs,
    }
    summary = json_ready(summary)  # type: ignore[assignment]
    write_report(out, summary, entries, pairs, summary["ladders"])
    return summary


class _Tally:
    """What this call of :func:`run_campaign` did."""

    def __init__(self) -> None:
        self.written = self.successes = self.failed = 0
        self.errors: list[dict[str, object]] = []
        self.executor = "nothing to run"


async def _on_client(workers: int | None, scheduler: str | None, n_tasks: int, run: Any) -> None:
    """``await run(client, executor)`` on a :func:`dask_client`."""
    async with dask_client(workers, scheduler, n_tasks) as (client, executor):
        await run(client, executor)


def _run_missing(
    fn_blob: bytes,
    spec: CampaignSpec,
    missing: list[tuple[Condition, int]],
    limits: dict[str, float],
    writer: ResultsWriter,
    tally: _Tally,
    progress: Callable[[CampaignProgress], None] | None,
) -> Callable[[Any, str], Any]:
    """The coroutine function that runs ``missing`` on a client, tallying into ``tally``."""

    async def run(client: Any, executor: str) -> None:
        tally.executor = executor
        tasks = [(fn_blob, c, s, spec.duration, limits[c.key()]) for c, s in missing]
        async for index, row, error in completed(client, run_one, tasks):
            condition, seed = missing[index]
            text = None
            if error is not None:  # e.g. KilledWorker: it kept dying
                is_status = isinstance(error, TaskNotFinishedError)
                text = str(error) if is_status else f"{type(error).__name__}: {error}"
            elif "key" not in row:  # type: ignore[operator]
                text = row.get("error")  # type: ignore[union-attr]
            if text is not None:
                tally.failed += 1
                if len(tally.errors) < _MAX_ERRORS_LISTED:
                    tally.errors.append({"key": condition.key(), "seed": seed, "error": text})
            elif writer.append(row):  # type: ignore[arg-type]
                tally.written += 1
                tally.successes += bool(row["success"])  # type: ignore[index]
            if progress is not None:
                progress(
                    CampaignProgress(tally.written, tally.failed, len(missing), tally.successes)
                )

    return run
