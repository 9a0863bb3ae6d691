"""What the ``biped`` commands share: output files, progress bars, pushes, exit codes."""

from __future__ import annotations

import argparse
import sys

from pcfs.clitools import RunProgress, check_output_file

__all__ = [
    "EXIT_OUTPUT_FAILED",
    "MAX_PUSH",
    "add_push_arguments",
    "check_duration",
    "push_of",
    "report_failures",
    "run_progress",
    "video_callback",
    "write_video",
]

#: Exit code of a run whose results were printed but whose output file was not written.
EXIT_OUTPUT_FAILED = 1


#: The strongest push the command line applies [N]: 1 kN, some three times the G1's
#: weight; held for the default 0.2 s it is an impulse of 200 N s, far past any push the
#: robot can take, so a larger one tells nothing more.
MAX_PUSH = 1000.0


def run_progress(args: argparse.Namespace, label: str, total: float) -> RunProgress:
    """The run's progress bar on stderr: off with --json, or when stderr is no terminal."""
    return RunProgress(label, total, "s", enabled=False if args.json else None)


def check_duration(duration: float) -> float:
    """``--duration``, or raise unless it is > 0 (the episodes bound it above)."""
    from biped.errors import BipedError

    if not duration > 0:
        raise BipedError(f"argument --duration: {duration} (must be > 0)")
    return duration


def push_of(args: argparse.Namespace, duration: float):
    """The push of ``--push`` and its options, within the run (None: no push).

    Raises:
        BipedError: A force outside [0, MAX_PUSH], or a push that does not start and end
            within ``duration`` [s] (it would be silently left out or cut).
    """
    from biped.errors import BipedError
    from biped.sim import DIRECTIONS, Push

    if not 0.0 <= args.push <= MAX_PUSH:
        raise BipedError(f"argument --push: {args.push} (must be in [0, {MAX_PUSH:g}] N)")
    if not args.push:
        return None
    if args.push_direction not in DIRECTIONS:
        raise BipedError(
            f"argument --push-direction: {args.push_direction!r} (must be one of "
            f"{', '.join(DIRECTIONS)})"
        )
    if not 0.0 <= args.push_time < duration:
        raise BipedError(
            f"argument --push-time: {args.push_time} (must be in [0, --duration = {duration:g}) s)"
        )
    if not 0.0 < args.push_duration <= duration - args.push_time:
        raise BipedError(
            f"argument --push-duration: {args.push_duration} (must be in (0, "
            f"{duration - args.push_time:g}] s: after --push-time, within --duration)"
        )
    return Push(args.push, args.push_direction, args.push_time, args.push_duration)


def report_failures(command: str, failures: list[str]) -> int:
    """Print the output files that could not be written; the command's exit code."""
    for failure in failures:
        print(f"biped {command}: error: {failure}", file=sys.stderr)
    return EXIT_OUTPUT_FAILED if failures else 0


def write_video(video, out: dict, progress: bool | None = False) -> list[str]:
    """Render and write a recorded video, if any, and add its path to the result ``out``.

    Args:
        video: A :class:`biped.video.FrameVideo`, or None.
        out: The command's result.
        progress: Show the rendering's progress bar (None: only on a terminal).

    Returns:
        What could not be written (empty: nothing failed).
    """
    if video is None:
        return []
    try:
        written = video.write(progress=progress)
    except Exception as error:  # noqa: BLE001 - imageio and ffmpeg raise various types
        return [f"cannot write the video {video.path}: {error}"]
    if written is not None:
        out["video"] = str(written)
    return []


def video_callback(path: str | None):
    """A frame callback that records a video into ``path`` (None: no callback)."""
    checked = check_output_file("--video", path, (".mp4", ".gif"))
    if checked is None:
        return None
    from biped.video import FrameVideo

    return FrameVideo(checked)


def add_push_arguments(p: argparse.ArgumentParser, start: float, direction: str) -> None:
    """The push options of ``stand`` and ``walk`` (their defaults differ)."""
    p.add_argument(
        "--push",
        type=float,
        default=0.0,
        help=f"push force on the pelvis, in [0, {MAX_PUSH:g}]; 0: no push [N]",
    )
    p.add_argument("--push-direction", default=direction, help="x, -x, y or -y")
    p.add_argument(
        "--push-duration",
        type=float,
        default=0.2,
        help="how long the push lasts, > 0, within --duration [s]",
    )
    p.add_argument(
        "--push-time",
        type=float,
        default=start,
        help="when the push starts, in [0, --duration) [s]",
    )
