"""Walk the Unitree G1 on PCFS feet over flat ground: the demo to run first.

Walks forward at 0.2 m/s, prints the summary of biped walk, and writes a plot of the
planned and measured ZMP and CoM and a short video (rendered headless with MUJOCO_GL=egl,
after the walk, from the poses recorded during it) into --out (default: g1_walk_flat/ next
to this script). Progress bars on stderr follow the walk and the rendering.

    python examples/g1_walk_flat.py [--duration 10] [--vx 0.2] [--no-video] [--out DIR]
"""

from __future__ import annotations

import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from biped.cli import walk_summary  # noqa: E402
from biped.episodes import run_walk  # noqa: E402
from biped.video import FrameVideo  # noqa: E402
from pcfs.clitools import RunProgress, check_output_file, flag_message  # noqa: E402
from pcfs.errors import PcfsError  # noqa: E402
from walking import WalkCommand  # noqa: E402

HERE = Path(__file__).resolve().parent

#: The flag of each parameter a refused value names (pcfs.clitools.flag_message).
FLAGS = {"duration [s]": "--duration", "vx": "--vx"}


def plot_zmp_com(log: dict[str, np.ndarray], path: Path) -> Path:
    """Planned vs measured ZMP and CoM against time."""
    t = log["t"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, axis in zip(axes, ("x", "y"), strict=True):
        ax.plot(t, log[f"plan_zmp_{axis}"], "k--", lw=0.8, label="planned ZMP")
        ax.plot(t, log[f"zmp_{axis}"], lw=0.8, label="ZMP from the springs")
        ax.plot(t, log[f"cop_{axis}"], lw=0.6, alpha=0.7, label="MuJoCo CoP")
        ax.plot(t, log[f"plan_com_{axis}"], "C3--", lw=1.0, label="planned CoM")
        ax.plot(t, log[f"com_{axis}"], "C3", lw=1.0, label="estimated CoM")
        ax.set_ylabel(f"{axis} [m]")
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].set_xlabel("time [s]")
    fig.suptitle("G1 on PCFS feet, flat ground: ZMP and CoM")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> None:
    """Run the demo."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--vx", type=float, default=0.2, help="forward speed [m/s]")
    parser.add_argument("--out", type=Path, default=HERE / "g1_walk_flat", help="output folder")
    parser.add_argument("--no-video", action="store_true", help="skip the video")
    parser.add_argument("--headless", action="store_true", help="never open a window (always)")
    args = parser.parse_args()
    try:  # a bad value or an unwritable --out: one line and exit code 2, before the walk
        plot = check_output_file("--out", args.out / "zmp_com.png")
        video = (
            None
            if args.no_video
            else FrameVideo(args.out / "walk.mp4", fps=15, width=320, height=240)
        )
        command = WalkCommand(vx=args.vx)
    except PcfsError as error:
        parser.error(flag_message(error, FLAGS))
    progress = RunProgress("walking", args.duration, "s", enabled=True)
    try:  # a bad --duration: the bar closed where it was, one line and exit code 2
        result = run_walk(command, args.duration, frame_callback=video, progress=progress)
    except PcfsError as error:
        progress.close()
        parser.error(flag_message(error, FLAGS))
    progress.finish(result.sim_time_s)
    print("\n".join(walk_summary(result, course=False)))
    print(f"plot: {plot_zmp_com(result.log, plot)}", flush=True)
    if video is not None:
        print(f"video: {video.write(progress=True)}")


if __name__ == "__main__":
    main()
