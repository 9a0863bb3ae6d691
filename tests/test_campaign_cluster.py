"""biped.campaign.cluster: the one runner on dask (run_tasks), and its event loop."""

from __future__ import annotations

import pytest
from campaign_doubles import fails_on_two, fake_episode, slower_first

from biped.campaign import CampaignSpec, run_campaign, run_tasks
from pcfs.errors import InvalidParameterError


def test_run_tasks_returns_results_in_task_order(capsys):
    """The benchmarks' runner: results come back in the order of the tasks, not of
    completion (here the reverse of it), with a progress bar of the finished tasks."""
    assert run_tasks(slower_first, [0, 1, 2], 2) == [0, 1, 2]
    assert "3/3 episodes" in capsys.readouterr().err


def test_run_tasks_raises_the_first_failure(capsys):
    """A task that raises stops the run with its own exception (as a process pool's
    ``future.result()`` did); without tasks, no cluster and an empty list."""
    with pytest.raises(InvalidParameterError, match="invalid thing: 2"):
        run_tasks(fails_on_two, [0, 1, 2, 3], 2, progress=False)
    assert run_tasks(fails_on_two, [], 2) == []
    with pytest.raises(InvalidParameterError, match="workers: 0"):
        run_tasks(fails_on_two, [1], 0)
    assert capsys.readouterr().err == ""  # progress=False: no bar


def never_starting_loop_threads(monkeypatch):
    """distributed's own event-loop thread misses its start, every time.

    distributed starts that thread for a synchronous client or cluster and waits a fixed
    10 s for it; on an overloaded machine it can miss that and fail with a bare
    ``AssertionError`` from ``LoopRunner._start_unlocked`` (the failure the campaign once
    retried). The stand-in fails so at once whenever a thread would be started (no loop
    yet); a loop runner on a running loop (``asynchronous=True``) starts as usual.
    """
    from distributed.utils import LoopRunner

    real = LoopRunner._start_unlocked
    threads = []

    def _start_unlocked(self):
        if self._loop is None:  # would start the thread and wait 10 s for it
            threads.append(self)
            raise AssertionError
        return real(self)

    monkeypatch.setattr(LoopRunner, "_start_unlocked", _start_unlocked)
    return threads


def test_a_campaign_waits_for_no_event_loop_thread(tmp_path, scheduler, monkeypatch):
    """Why the retry of a slow event-loop start is gone: a campaign drives dask from its own
    event loop (asynchronous clients and clusters), so distributed starts no thread to miss
    its start. A synchronous client meets the stand-in's failure; the campaign on the same
    scheduler, on a local cluster and run_tasks run everything, as without it."""
    from distributed import Client

    spec = CampaignSpec(heights=(0.02,), episodes=3)
    reference = run_campaign(spec, tmp_path / "ref", episode_fn=fake_episode, scheduler=scheduler)
    threads = never_starting_loop_threads(monkeypatch)
    with pytest.raises(AssertionError):
        Client(scheduler)  # the stand-in does fail a synchronous start
    assert len(threads) == 1
    on_scheduler = run_campaign(
        spec, tmp_path / "scheduler", episode_fn=fake_episode, scheduler=scheduler
    )
    local = run_campaign(spec, tmp_path / "local", episode_fn=fake_episode, workers=1)
    assert run_tasks(slower_first, [2, 1], 1, progress=False) == [2, 1]
    assert len(threads) == 1  # no campaign started a loop thread
    for summary in (on_scheduler, local):
        assert summary["episodes_run"] == 3 and summary["failed_to_run"] == 0
        assert summary["conditions"] == reference["conditions"]
    assert local["executor"] == "local cluster, 1 worker processes"


def test_run_tasks_inside_a_running_event_loop():
    """Called where an event loop already runs (a notebook's cell), the runner runs its own
    loop in a thread of its own instead of failing as asyncio.run would."""
    import asyncio

    async def cell():
        return run_tasks(slower_first, [2], 1, progress=False)

    assert asyncio.run(cell()) == [2]
