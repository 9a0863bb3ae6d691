"""Running tasks on dask.distributed: a local cluster or an existing scheduler.

The runner drives dask from its own asyncio event loop (``asynchronous=True`` clients and
clusters under :func:`asyncio.run`), so distributed starts no event-loop thread of its own
and there is no start of one to wait for. A local cluster runs one process per worker, one
thread each (``OMP_NUM_THREADS=1`` and the like); its nannies restart a worker that dies,
and dask reruns that worker's tasks elsewhere.

:func:`run_tasks` is the runner for scripts (the benchmarks): ``fn(task)`` for every task,
the results in the order of the tasks, a progress bar on stderr.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import os
import sys
from collections.abc import AsyncIterator, Callable, Coroutine, Iterator, Sequence
from typing import Any, TypeVar

from biped.errors import BipedError
from pcfs.errors import InvalidParameterError

__all__ = [
    "LOST_WORKER_TIMEOUT",
    "TaskNotFinishedError",
    "default_workers",
    "local_cluster",
    "run_tasks",
]

T = TypeVar("T")

#: Environment of the local workers: one thread each, whatever the BLAS.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
#: ``distributed.deploy.lost-worker-timeout`` of a local cluster: after it, the cluster closes
#: the nanny of a worker that died and has not come back. The nannies restart dead workers
#: themselves, and a nanny closed while its worker is being restarted (a second death within
#: the timeout, 15 s by default) is gone for good; with every nanny gone a campaign would wait
#: for ever. So the clean-up is put off past any campaign.
LOST_WORKER_TIMEOUT = "3650 days"
#: How long a client waits to connect to an existing scheduler.
CONNECT_TIMEOUT = "10s"


class TaskNotFinishedError(BipedError):
    """A task that ended neither finished nor failed (e.g. cancelled by a restart)."""


def default_workers() -> int:
    """The CPUs this process may run on (the default number of local workers)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def check_workers(workers: object) -> int:
    """``workers`` as an int >= 1.

    Raises:
        InvalidParameterError: Not an integer >= 1.
    """
    if isinstance(workers, bool) or int(workers) != workers:  # type: ignore[call-overload]
        raise InvalidParameterError("workers", workers, "an integer >= 1")
    if workers < 1:  # type: ignore[operator]
        raise InvalidParameterError("workers", workers, ">= 1")
    return int(workers)  # type: ignore[call-overload]


def run_coroutine(coroutine: Coroutine[Any, Any, T]) -> T:
    """``asyncio.run(coroutine)``, and its value.

    In a thread of its own where this thread already runs an event loop (a notebook's),
    which :func:`asyncio.run` refuses.
    """
    try:
        asyncio.get_running_loop()
    except RuntimeError:  # no loop running here: the usual case
        return asyncio.run(coroutine)
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, coroutine).result()


def _cluster_options(workers: int) -> dict[str, Any]:
    return {
        "n_workers": workers,
        "threads_per_worker": 1,
        "processes": True,
        "dashboard_address": ":0",  # any free port (the scheduler serves HTTP anyway)
        "silence_logs": logging.ERROR,
        "env": WORKER_ENV,
    }


@contextlib.contextmanager
def local_cluster(workers: int) -> Iterator[Any]:
    """A dask ``LocalCluster`` of ``workers`` processes, one thread each, as campaigns use.

    For a cluster shared by several campaigns (pass its ``scheduler_address`` as their
    ``scheduler``). Yields the cluster; closes it on exit.
    """
    import dask
    from distributed import LocalCluster

    with (
        dask.config.set({"distributed.deploy.lost-worker-timeout": LOST_WORKER_TIMEOUT}),
        LocalCluster(**_cluster_options(workers)) as cluster,
    ):
        yield cluster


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


@contextlib.asynccontextmanager
async def dask_client(
    workers: int | None, scheduler: str | None, n_tasks: int
) -> AsyncIterator[tuple[Any, str]]:
    """An asynchronous dask client and a description of where it runs.

    On ``scheduler``, or on a local cluster of ``min(workers, n_tasks)`` processes (at least
    one). To be entered in a running event loop.

    Raises:
        BipedError: The scheduler cannot be reached (the message names ``--scheduler``).
    """
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT, asynchronous=True, set_as_default=False)
        try:
            await client
        except (OSError, TimeoutError, ValueError) as error:
            await client.close()  # not left for the garbage collector, after the loop
            raise BipedError(f"cannot connect to --scheduler {scheduler!r}: {error}") from None
        async with client:
            yield client, f"scheduler {scheduler}"
        return
    n = max(1, min(int(workers or 1), n_tasks))
    with dask.config.set({"distributed.deploy.lost-worker-timeout": LOST_WORKER_TIMEOUT}):
        async with (
            LocalCluster(**_cluster_options(n), asynchronous=True) as cluster,
            Client(cluster, asynchronous=True, set_as_default=False) as client,
        ):
            await client.register_plugin(_ignore_interrupts_plugin(), name="biped-stress-no-sigint")
            yield client, f"local cluster, {n} worker processes"


async def completed(
    client: Any, fn: Callable[..., Any], tasks: Sequence[tuple]
) -> AsyncIterator[tuple[int, object, BaseException | None]]:
    """``fn(*task)`` for every task on ``client``, as each one ends.

    Each result is fetched as its task ends (a finished result is not left on a worker that
    may die before it is gathered), then the task is forgotten (a lost worker must not
    compute it again).

    Yields:
        ``(index, value, error)``: the task's index in ``tasks``, and ``fn``'s value with
        ``error`` None, or None with ``error`` what went wrong: the exception ``fn``
        raised, e.g. ``KilledWorker`` when its worker kept dying, or a
        :class:`BipedError` naming the task's status (e.g. cancelled: the scheduler
        restarted).
    """
    from distributed import as_completed

    futures = {client.submit(fn, *task, pure=False): i for i, task in enumerate(tasks)}
    done = as_completed(futures, with_results=True, raise_errors=False, loop=client.loop)
    async for future, value in done:
        index = futures.pop(future)
        error = None
        if future.status == "error":
            error = await future.exception()
        elif future.status != "finished":
            error = TaskNotFinishedError(f"episode {future.status}")  # e.g. the scheduler restarted
        future.release()
        yield index, (value if error is None else None), error


def run_tasks(
    fn: Callable[[Any], Any], tasks: Sequence[Any], workers: int, *, progress: bool = True
) -> list[Any]:
    """``fn(task)`` for every task, on a local dask cluster of ``workers`` processes.

    ``fn`` travels to the workers by cloudpickle (a function of a script's ``__main__`` by
    value); the local cluster is :func:`dask_client`'s, one thread a worker.

    Args:
        fn: The function of one task; deterministic in its task.
        tasks: The tasks (picklable).
        workers: Worker processes (at most one per task).
        progress: Show a progress bar (done/total, elapsed, ETA) on stderr.

    Returns:
        The results, in the order of ``tasks``.

    Raises:
        Exception: The first task to fail, as soon as it does: what ``fn`` raised, or
            e.g. ``distributed.KilledWorker`` when its worker kept dying.
        InvalidParameterError: ``workers`` is not an integer >= 1.
    """
    workers = check_workers(workers)
    tasks = list(tasks)
    return run_coroutine(_run_tasks(fn, tasks, workers, progress)) if tasks else []


async def _run_tasks(fn: Callable, tasks: list, workers: int, progress: bool) -> list:
    from tqdm import tqdm

    results: list[Any] = [None] * len(tasks)
    bar = tqdm(
        total=len(tasks),
        file=sys.stderr,
        disable=not progress,
        bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} episodes [{elapsed}<{remaining}]",
    )
    with bar:
        async with dask_client(workers, None, len(tasks)) as (client, _):
            async for index, value, error in completed(client, fn, [(t,) for t in tasks]):
                if error is not None:
                    raise error
                results[index] = value
                bar.update()
    return results
