"""``biped stress --scheduler`` on a cluster started as a user starts one.

``dask scheduler`` and two ``dask worker`` processes (one thread each, no nanny) on
127.0.0.1, each a separate process; one worker is killed in the middle of the campaign, and
every row is in the results file exactly once.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from campaign_doubles import sleepy_episode
from distributed import Client

from biped.campaign import RESULTS_FILE, main_for_tests

#: The ``dask`` command of this environment.
DASK = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
#: How long a process may take to start, or the campaign to end, on a busy machine [s].
START_S, CAMPAIGN_S = 60.0, 120.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _wait_for_port(port: int, proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + START_S
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"dask scheduler exited with {proc.returncode}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise TimeoutError(f"no scheduler on port {port} after {START_S:g} s")


def _rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.endswith("}")]


@pytest.mark.skipif(DASK is None, reason="the dask command is not installed")
def test_campaign_on_a_scheduler_and_two_workers_survives_a_killed_worker(tmp_path, capsys):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path / "logs"
    logs.mkdir()
    procs: list[subprocess.Popen] = []

    def start(name: str, *args: str) -> subprocess.Popen:
        log = open(logs / f"{name}.log", "wb")  # noqa: SIM115 - closed with the process
        proc = subprocess.Popen(
            [DASK, *args], stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path, env=dict(os.environ)
        )
        log.close()  # the child holds its copy
        procs.append(proc)
        return proc

    out = tmp_path / "out"
    try:
        scheduler_args = ["scheduler", "--host", "127.0.0.1", "--port", str(port)]
        scheduler = start("scheduler", *scheduler_args, "--no-dashboard")
        _wait_for_port(port, scheduler)
        worker_args = ["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"]
        workers = [start(f"worker{i}", *worker_args, "--host", "127.0.0.1") for i in range(2)]
        with Client(address, timeout=f"{START_S:g}s") as client:  # both in before it starts
            client.wait_for_workers(2, timeout=START_S)
        argv = ["--heights", "0.02,0.04", "--seeds", "100000-100009", "--scheduler", address]
        argv += ["--json", "--out", str(out)]
        codes: list[int] = []
        campaign = threading.Thread(
            target=lambda: codes.append(main_for_tests(argv, episode_fn=sleepy_episode))
        )
        campaign.start()
        # Kill the first worker once both have written rows (it dies mid-campaign).
        deadline = time.monotonic() + CAMPAIGN_S
        while time.monotonic() < deadline and campaign.is_alive():
            pids = {r["wall_clock"]["worker"].rsplit(":", 1)[1] for r in _rows(out / RESULTS_FILE)}
            if {str(w.pid) for w in workers} <= pids:
                break
            time.sleep(0.1)
        done_before_kill = len(_rows(out / RESULTS_FILE))
        workers[0].send_signal(signal.SIGKILL)
        workers[0].wait(timeout=START_S)
        campaign.join(timeout=CAMPAIGN_S)
        assert not campaign.is_alive(), "the campaign did not end"
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
        for proc in procs:
            proc.wait(timeout=START_S)
    summary = json.loads(capsys.readouterr().out)
    assert codes == [0] and summary["failed_to_run"] == 0, summary["errors"]
    assert 0 < done_before_kill < 20  # killed while the campaign ran
    lines = (out / RESULTS_FILE).read_text().splitlines()
    keys = [(json.loads(line)["key"], json.loads(line)["seed"]) for line in lines]
    assert len(keys) == len(set(keys)) == 20  # every (condition, seed) once
    assert {seed for _, seed in keys} == set(range(100000, 100010))
    assert summary["episodes_total"] == summary["episodes_run"] == 20
    assert summary["executor"] == f"scheduler {address}"
    # The rows after the kill were all written by the worker that was left.
    late = [json.loads(line)["wall_clock"]["worker"] for line in lines[done_before_kill + 2 :]]
    assert all(worker.endswith(f":{workers[1].pid}") for worker in late)
