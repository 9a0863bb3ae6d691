"""Land the paper's PCFS foot on ground 2 cm higher than predicted, with each controller.

Prints the landing figures of the PI force controller and of the three baselines, and
writes a plot of the PI landing next to this script (``pcfs_landing.png``), or into
``--out``. Run ``python examples/pcfs_landing.py --help``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pcfs.clitools import check_output_file, flag_message
from pcfs.errors import PcfsError
from pcfs.landing import CONTROLLERS, LandingScenario, make_controller, simulate_landings
from pcfs.plots import plot_landing

HERE = Path(__file__).resolve().parent

#: The flag of each parameter a refused value names (pcfs.clitools.flag_message).
FLAGS = {"h [m]": "--h"}


def main() -> None:
    """Run the example."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    parser.add_argument("--h", type=float, default=0.02, help="actual minus predicted ground [m]")
    parser.add_argument("--out", type=Path, default=HERE / "pcfs_landing.png", help="plot file")
    parser.add_argument(
        "--headless", action="store_true", help="no window (the plot is always written to a file)"
    )
    args = parser.parse_args()
    try:  # a bad value or an unwritable --out: one line and exit code 2
        check_output_file("--out", args.out)
        scenario = LandingScenario(h=args.h)
    except PcfsError as error:
        parser.error(flag_message(error, FLAGS))
    for name in CONTROLLERS:
        batch = simulate_landings(make_controller(name), scenario, record=(name == "pi"))
        m = batch.metrics()
        touchdown = "never" if m["touchdown_time_s"] is None else f"{m['touchdown_time_s']:.3f} s"
        print(
            f"{name:10s} touchdown {touchdown:>8s}  peak {m['peak_force_N']:7.1f} N  "
            f"final force error {m['final_force_error_N']:7.2f} N  "
            f"final position error {1e3 * m['final_position_error_m']:6.2f} mm"
        )
        if name == "pi":
            plot_landing(batch, args.out, f"PI landing, h = {100 * args.h:+g} cm")
    print(f"plot: {args.out}")
    if not args.headless:
        print("(open the PNG to look at it; this example never opens a window)")


if __name__ == "__main__":
    main()
