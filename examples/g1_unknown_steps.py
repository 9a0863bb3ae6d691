"""Walk the G1 on PCFS feet over steps it cannot see: up 4 cm, then down 4 cm.

The planner believes the ground is flat, or where the feet last felt it. Each swing foot
lands under the paper's PI force control (``--landing pi``): the ground it finds becomes
the terrain estimate, and the ZMP its toe springs measure drives the CoM observer of the
balance loop (``--com-observer zmp``; ``kinematic`` takes the CoM from the leg odometry
alone). Prints a summary, writes a plot of the predicted, felt and true
ground height at each landing and of each landing's force against its reference, and a
short video, into ``--out`` (default: ``g1_unknown_steps/`` next to this script).

    python examples/g1_unknown_steps.py [--landing pi|pid|compliance|off] [--no-video]
        [--com-observer zmp|kinematic]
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

from biped.episodes import WalkResult, run_walk  # noqa: E402
from biped.model import default_com_observer  # noqa: E402
from biped.terrain import make_terrain  # noqa: E402
from biped.video import FrameVideo  # noqa: E402
from pcfs.clitools import check_output_file  # noqa: E402
from pcfs.errors import PcfsError  # noqa: E402
from walking import COM_OBSERVERS, DcmStabilizer, WalkCommand  # noqa: E402
from walking.landing import LANDING_MODES  # noqa: E402

HERE = Path(__file__).resolve().parent

#: The course: a 4 cm step up 1.175 m ahead, and back down 0.8 m further on (a combined
#: terrain, as ``biped walk --terrain step-up+step-down --gap 0.8``).
COURSE = make_terrain("step-up+step-down", 0.04, distance=1.175, gap=0.8)


def plot_landings(result: WalkResult, path: Path) -> Path:
    """Ground heights (predicted, felt, true) and landing forces, one point per landing."""
    rows = [r for r in result.landing_log if r["x_m"] is not None]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7))
    x = np.linspace(0.0, COURSE.goal_x, 600)
    top.plot(x, [COURSE.height_at(v) for v in x], "k-", lw=1.0, label="true ground")
    xs = [r["x_m"] for r in rows]
    top.plot(xs, [r["predicted_height_m"] for r in rows], "C0s", ms=4, label="planned (predicted)")
    top.plot(xs, [r["felt_height_m"] for r in rows], "C3o", ms=4, mfc="none", label="felt")
    top.set_xlabel("foot position x [m]")
    top.set_ylabel("ground height [m]")
    top.legend(fontsize=8)
    top.set_title(f"G1 on PCFS feet, unknown steps, landing {result.landing}")
    for i, r in enumerate(rows):
        trace = r["trace"]
        if not trace["t"] or r["touchdown_time_s"] is None:
            continue
        t = np.asarray(trace["t"]) - r["touchdown_time_s"]
        color = plt.cm.viridis(i / max(1, len(rows) - 1))
        bottom.plot(t, trace["force"], color=color, lw=0.8)
        bottom.plot(t, trace["force_ref"], color=color, lw=0.6, ls="--")
    bottom.set_xlabel("time from touchdown [s]")
    bottom.set_ylabel("foot force F (solid), F_r (dashed) [N]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> None:
    """Run the demo."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--landing", default="pi", choices=LANDING_MODES)
    parser.add_argument("--duration", type=float, default=30.0, help="time limit [s]")
    parser.add_argument("--out", type=Path, default=HERE / "g1_unknown_steps", help="folder")
    parser.add_argument("--no-video", action="store_true", help="skip the video")
    parser.add_argument(
        "--com-observer",
        default=default_com_observer("pcfs"),
        choices=tuple(COM_OBSERVERS),
        help="the stabilizer's CoM: the spring-ZMP observer (the PCFS feet's default), or "
        "leg kinematics",
    )
    parser.add_argument("--headless", action="store_true", help="never open a window (default)")
    args = parser.parse_args()
    try:  # a bad value or an unwritable --out: one line and exit code 2, before the walk
        plot = check_output_file("--out", args.out / "landings.png")
        video = (
            None
            if args.no_video
            else FrameVideo(args.out / "steps.mp4", fps=10, width=320, height=240)
        )
        result = run_walk(
            WalkCommand(vx=0.2),
            args.duration,
            terrain=COURSE,
            landing=args.landing,
            stabilizer=DcmStabilizer.with_com_observer(args.com_observer),
            frame_callback=video,
        )
    except PcfsError as error:
        parser.error(str(error))
    for key, value in result.metrics().items():
        print(f"{key:28s} {value}")
    print(f"plot: {plot_landings(result, plot)}")
    if video is not None:
        print(f"video: {video.write()}")


if __name__ == "__main__":
    main()
