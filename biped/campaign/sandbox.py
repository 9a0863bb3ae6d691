"""Episodes in a child process with a wall-clock deadline (``--episode-timeout``).

A thread cannot be stopped in the middle of MuJoCo's C code, and a dask worker that is
busy with a hung episode holds its slot for ever. So each worker thread runs its episodes
in a child process of its own (:class:`EpisodeProcess`, started with :mod:`subprocess`:
a dask worker under a nanny is a daemonic process, which :mod:`multiprocessing` forbids
children). The child is started once and serves one episode after the other (its imports
and caches kept, as the worker's would be); the worker waits for each answer until the
episode's deadline. Past it, the child is killed (SIGKILL) and the episode is a failed
row with cause ``timeout``; the next episode starts a fresh child, and the worker is free
at once. A child that dies in an episode (a segfault, the OOM killer, ``os._exit``) is
replaced and the episode tried again, :data:`EPISODE_ATTEMPTS` times in all, as dask
retries a task whose worker died; after that it is a runner error (not written, so a
resume retries it). A child whose worker has died exits by itself.

Messages on the pipes are length-prefixed: the task by cloudpickle to the child's stdin,
the row as JSON from a duplicate of its stdout (whatever an episode prints goes to
stderr).
"""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from typing import IO, Any

from biped.errors import BipedError

__all__ = [
    "EPISODE_ATTEMPTS",
    "EpisodeProcess",
    "EpisodeProcessDiedError",
    "EpisodeTimeoutError",
    "run_in_child",
]

#: How many times an episode is tried in a fresh child when its child dies.
EPISODE_ATTEMPTS = 3
#: How often a child looks whether its worker still lives [s].
_PARENT_POLL_S = 0.5
_HEADER = 8  # bytes of a message's length, big-endian


class EpisodeTimeoutError(BipedError):
    """An episode still running at its deadline (its child was killed)."""


class EpisodeProcessDiedError(BipedError):
    """The child died before it answered (its exit code in the message)."""


def _send(stream: IO[bytes], data: bytes) -> None:
    stream.write(len(data).to_bytes(_HEADER, "big") + data)
    stream.flush()


def _read_exactly(stream: IO[bytes], n: int) -> bytes | None:
    """``n`` bytes of ``stream``, or None at its end."""
    chunks, left = [], n
    while left:
        chunk = stream.read(left)
        if not chunk:
            return None
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


class EpisodeProcess:
    """A child process that runs episodes one at a time, each within a deadline."""

    def __init__(self) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "biped.campaign.sandbox", str(os.getpid())],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            close_fds=True,
        )

    def alive(self) -> bool:
        """Whether the child still runs."""
        return self.proc.poll() is None

    def run(self, task: bytes, timeout: float) -> dict[str, Any]:
        """Send ``task``, return the child's row within ``timeout`` [s].

        Raises:
            EpisodeTimeoutError: No answer within ``timeout``; the child is killed.
            EpisodeProcessDiedError: The child ended before it answered.
        """
        stdin, stdout = self.proc.stdin, self.proc.stdout
        if stdin is None or stdout is None:  # not with PIPE: for the type checker
            raise EpisodeProcessDiedError("the child has no pipes")
        try:
            _send(stdin, task)
        except OSError:  # BrokenPipeError: it died between two episodes
            raise self._died() from None
        deadline = time.monotonic() + timeout
        fd = stdout.fileno()
        buffer = bytearray()
        while True:
            if len(buffer) >= _HEADER:
                size = _HEADER + int.from_bytes(buffer[:_HEADER], "big")
                if len(buffer) >= size:
                    return json.loads(bytes(buffer[_HEADER:size]))
            left = deadline - time.monotonic()
            if left <= 0:
                self.kill()
                raise EpisodeTimeoutError(f"still running after {timeout:g} s")
            readable, _, _ = select.select([fd], [], [], left)
            if not readable:
                continue
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                raise self._died()
            buffer += chunk

    def _died(self) -> EpisodeProcessDiedError:
        code = self.proc.wait()
        return EpisodeProcessDiedError(f"exit code {code}")

    def kill(self) -> None:
        """Kill the child (SIGKILL) and reap it."""
        if self.alive():
            self.proc.kill()
        self.proc.wait()
        for stream in (self.proc.stdin, self.proc.stdout):
            if stream is not None:
                try:
                    stream.close()
                except OSError:
                    pass


_LOCAL = threading.local()  # each worker thread its own child


def run_in_child(task: bytes, timeout: float) -> dict[str, Any]:
    """The row of a task, run by this thread's child within ``timeout`` [s].

    ``task`` is ``(fn_blob, condition, seed, duration)`` by cloudpickle.

    Raises:
        EpisodeTimeoutError: Past the deadline (the child is killed, the next call starts
            a fresh one).
        EpisodeProcessDiedError: The child died in each of :data:`EPISODE_ATTEMPTS` tries.
    """
    for attempt in range(1, EPISODE_ATTEMPTS + 1):
        child = getattr(_LOCAL, "child", None)
        if child is None or not child.alive():
            child = _LOCAL.child = EpisodeProcess()
        try:
            return child.run(task, timeout)
        except EpisodeTimeoutError:
            _LOCAL.child = None
            raise
        except EpisodeProcessDiedError as error:
            child.kill()
            _LOCAL.child = None
            if attempt == EPISODE_ATTEMPTS:
                raise EpisodeProcessDiedError(
                    f"the episode's process died {EPISODE_ATTEMPTS} times (last: {error})"
                ) from None
    raise AssertionError("unreachable")  # pragma: no cover


def _watch_parent(parent: int) -> None:
    """Exit this child once its worker is gone (it was reparented)."""
    while True:
        time.sleep(_PARENT_POLL_S)
        if os.getppid() != parent:
            os._exit(70)


def _serve(parent: int) -> None:
    """The child's loop: a task from stdin, its row to stdout, until stdin ends."""
    import cloudpickle

    from biped.campaign.episode import episode_row

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the worker's Ctrl-C is not the child's
    answers = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)  # an episode's prints go to stderr, not into the answers
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    requests = sys.stdin.buffer
    while True:
        header = _read_exactly(requests, _HEADER)
        if header is None:
            return
        body = _read_exactly(requests, int.from_bytes(header, "big"))
        if body is None:
            return
        fn_blob, condition, seed, duration = cloudpickle.loads(body)
        row = episode_row(fn_blob, condition, seed, duration)
        _send(answers, json.dumps(row, allow_nan=False).encode())


if __name__ == "__main__":
    _serve(int(sys.argv[1]))
