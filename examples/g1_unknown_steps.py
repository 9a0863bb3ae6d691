"""Walk the G1 on PCFS feet over steps it cannot see: up 4 cm, then down 4 cm.

The planner believes the ground is flat, or where the feet last felt it. Each swing foot
lands under the paper's PI force control (--landing pi): the ground it finds becomes the
terrain estimate, and the ZMP its toe springs measure drives the CoM observer of the
balance loop (--com-observer zmp; kinematic takes the CoM from the leg odometry alone).

Prints the summary of biped walk (with --json its JSON figures), then writes into --out
(default: g1_unknown_steps/ next to this script) a plot of the predicted, felt and true
ground height at each landing and of each landing's spring force against its reference,
and a short video, rendered after the walk from the poses recorded during it. Progress
bars on stderr follow the walk and the rendering. About 20 s on two cores.

    python examples/g1_unknown_steps.py [--landing pi|pid|compliance|off] [--no-video]
        [--com-observer zmp|kinematic] [--json]
"""

from __future__ import annotations

import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from biped.cli import walk_summary  # noqa: E402
from biped.episodes import WalkResult, run_walk  # noqa: E402
from biped.model import default_com_observer  # noqa: E402
from biped.terrain import make_terrain  # noqa: E402
from biped.video import FrameVideo  # noqa: E402
from pcfs.clitools import (  # noqa: E402
    RunProgress,
    check_output_file,
    flag_message,
    json_ready,
)
from pcfs.errors import PcfsError  # noqa: E402
from walking import COM_OBSERVERS, DcmStabilizer, WalkCommand  # noqa: E402
from walking.landing import LANDING_MODES  # noqa: E402

HERE = Path(__file__).resolve().parent

#: The flag of each parameter a refused value names (pcfs.clitools.flag_message).
FLAGS = {"duration [s]": "--duration"}

#: The course: a 4 cm step up 1.175 m ahead, and back down 0.8 m further on (a combined
#: terrain, as ``biped walk --terrain step-up+step-down --gap 0.8``).
COURSE = make_terrain("step-up+step-down", 0.04, distance=1.175, gap=0.8)

#: A landing on unknown ground, a surprise: the true ground under its toes at least this
#: far from the height the plan predicted [m] (the steps are 40 mm; flat landings are
#: within a millimetre).
SURPRISE = 0.005


def plot_landings(result: WalkResult, path: Path) -> Path:
    """Ground heights (predicted, felt, true) and landing forces, one point per landing.

    The landings on unknown ground (:data:`SURPRISE`) are numbered and drawn in their own
    colour in both panels; the others are grey in the force panel.
    """
    rows = [r for r in result.landing_log if r["x_m"] is not None]
    surprises = [r for r in rows if _surprise(r) is not None]
    colours = plt.cm.tab10(np.arange(len(surprises)) % 10)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 8))
    x = np.linspace(0.0, COURSE.goal_x, 600)
    top.plot(x, [1e3 * COURSE.height_at(v) for v in x], "k-", lw=1.0, label="true ground")
    xs = [r["x_m"] for r in rows]
    top.plot(
        xs, [1e3 * r["predicted_height_m"] for r in rows], "C0s", ms=4, label="planned (predicted)"
    )
    felt = [np.nan if r["felt_height_m"] is None else 1e3 * r["felt_height_m"] for r in rows]
    top.plot(xs, felt, "o", color="0.4", ms=5, mfc="none", label="felt")
    for number, (r, colour) in enumerate(zip(surprises, colours, strict=True), start=1):
        y = 1e3 * (r["predicted_height_m"] if r["felt_height_m"] is None else r["felt_height_m"])
        top.plot(r["x_m"], y, "o", color=colour, ms=7, mfc="none", mew=1.6)
        top.annotate(
            str(number),
            (r["x_m"], y),
            xytext=(7, 5),
            textcoords="offset points",
            color=colour,
            fontweight="bold",
            bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
        )
    top.set_xlabel("foot position x [m]")
    top.set_ylabel("ground height [mm]")
    top.legend(fontsize=8, loc="upper right")
    top.set_title(
        f"G1 on PCFS feet over unknown steps, landing {result.landing}\n"
        f"{len(surprises)} of {len(rows)} landings on unknown ground (numbered, in colour)",
        fontsize=10,
    )
    others = 0
    for r in rows:
        trace = r["trace"]
        if not trace["t"] or r["touchdown_time_s"] is None or _surprise(r) is not None:
            continue
        t = np.asarray(trace["t"]) - r["touchdown_time_s"]
        label = "other landings: F" if others == 0 else None
        bottom.plot(t, trace["force"], color="0.75", lw=0.7, label=label, zorder=1)
        others += 1
    for number, (r, colour) in enumerate(zip(surprises, colours, strict=True), start=1):
        trace = r["trace"]
        if not trace["t"] or r["touchdown_time_s"] is None:
            continue
        t = np.asarray(trace["t"]) - r["touchdown_time_s"]
        error = 1e3 * _surprise(r)
        label = f"{number}: x = {r['x_m']:.2f} m, true ground {error:+.0f} mm vs planned"
        bottom.plot(t, trace["force"], color=colour, lw=1.3, label=label, zorder=3)
        bottom.plot(t, trace["force_ref"], color=colour, lw=0.8, ls="--", zorder=2)
    bottom.plot([], [], "k--", lw=0.8, label="their reference F_r (dashed)")
    bottom.set_xlabel("time from touchdown [s]")
    bottom.set_ylabel("spring force F [N] (filtered, fed back)")
    bottom.set_title(
        "Spring force of each landing (the summary's peak impact is the ground's force)",
        fontsize=10,
    )
    bottom.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _surprise(row: dict) -> float | None:
    """How far the true ground was from the predicted one [m] (None: within SURPRISE)."""
    true = row["true_height_m"] if row["true_height_m"] is not None else row["felt_height_m"]
    if true is None:
        return None
    error = true - row["predicted_height_m"]
    return error if abs(error) >= SURPRISE else None


def main() -> None:
    """Run the demo."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--landing", default="pi", choices=LANDING_MODES, help="landing mode")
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
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--headless", action="store_true", help="never open a window (always)")
    args = parser.parse_args()
    try:  # a bad value or an unwritable --out: one line and exit code 2, before the walk
        plot = check_output_file("--out", args.out / "landings.png")
        video = (
            None
            if args.no_video
            else FrameVideo(args.out / "steps.mp4", fps=8, width=320, height=240)
        )
        stabilizer = DcmStabilizer.with_com_observer(args.com_observer)
    except PcfsError as error:
        parser.error(flag_message(error, FLAGS))
    progress = RunProgress("walking", args.duration, "s", enabled=True)
    try:  # a bad --duration: the bar closed where it was, one line and exit code 2
        result = run_walk(
            WalkCommand(vx=0.2),
            args.duration,
            terrain=COURSE,
            landing=args.landing,
            stabilizer=stabilizer,
            frame_callback=video,
            progress=progress,
        )
    except PcfsError as error:
        progress.close()
        parser.error(flag_message(error, FLAGS))
    progress.finish(result.sim_time_s)  # 100 %: the course is crossed before --duration
    if args.json:  # stdout: the JSON alone; the files' names go to stderr
        print(json.dumps(json_ready(result.metrics())))
    else:
        print("\n".join(walk_summary(result)))
    files = sys.stderr if args.json else sys.stdout
    print(f"plot: {plot_landings(result, plot)}", file=files, flush=True)
    if video is not None:
        print(f"video: {video.write(progress=True)}", file=files)


if __name__ == "__main__":
    main()
