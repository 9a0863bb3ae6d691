"""The ``pcfs`` command line: ``analyze``, ``land``, ``drop``, ``paper``.

Every command prints a human summary, or with ``--json`` one JSON object on stdout.
A user mistake (bad value, unknown controller) prints one line on stderr and exits 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pcfs.clitools import (
    EXIT_USAGE,
    UsageParser,
    check_output_dir,
    check_output_file,
    flag_message,
    json_ready,
)
from pcfs.errors import InvalidParameterError, PcfsError
from pcfs.landing import (
    CONTROLLERS,
    DEFAULT_GAINS,
    DEFAULT_GROUND,
    DEFAULT_PERIOD,
    FootParams,
    GroundParams,
    LandingGains,
    LandingScenario,
    make_controller,
    simulate_landings,
)
from pcfs.landing.scenario import MAX_PERIOD

__all__ = ["main"]

#: The finest ground grid ``analyze`` maps, points per axis: 500 x 500 grounds, finer
#: than the 6.4 in map drawn at 110 dpi (about 700 px wide) can show.
MAX_GRID = 500
#: The finest ground sweep ``paper`` runs, points per axis: 200 x 200 landings of 3 s.
MAX_SWEEP = 200
#: The longest command delay ``analyze`` takes [control periods]: each period of delay is
#: a state of the sampled loop; 50 periods is half a second at the paper's 10 ms.
MAX_ANALYZE_DELAY = 50

#: The flag that sets each parameter the library may refuse (its error's ``name``), so
#: that an error names the flag (:func:`pcfs.clitools.flag_message`).
FLAGS = {
    "h [m]": "--h",
    "gain kp [m/N]": "--kp",
    "gain ki [m/(N s)]": "--ki",
    "gain kd [m s/N]": "--kd",
    "compliance stiffness kc [N/m]": "--kc",
    "foot mass [kg]": "--mass",
    "foot spring stiffness K_f [N/m]": "--foot-stiffness",
    "ground stiffness K_g [N/m]": "--ground-stiffness",
    "ground damping C_g [N s/m]": "--ground-damping",
    "control period T [s]": "--period",
    "filter cut-off [rad/s]": "--cutoff",
    "delay [periods]": "--delay",
    "noise std [N]": "--noise",
    "noise seed": "--seed",
    "duration [s]": "--duration",
}
#: The flag of the ground grid's size, per command.
_GRID_FLAGS = {"analyze": "--grid", "paper": "--sweep"}


def _check_at_most(flag: str, value: float, limit: float, unit: str = "") -> None:
    """Raise unless ``value`` is at most ``limit`` (the flag's upper bound)."""
    if value > limit:
        raise InvalidParameterError(flag, value, f"<= {limit:g}{unit}")


def _emit(result: dict[str, object], as_json: bool, lines: Sequence[str]) -> None:
    if as_json:
        print(json.dumps(json_ready(result)))
    else:
        print("\n".join(lines))


def _gain_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("controller gains")
    g.add_argument("--kp", type=float, default=DEFAULT_GAINS.kp, help="K_P [m/N]")
    g.add_argument("--ki", type=float, default=DEFAULT_GAINS.ki, help="K_I [m/(N s)]")
    g.add_argument("--kd", type=float, default=DEFAULT_GAINS.kd, help="K_D, PID only [m s/N]")
    g.add_argument(
        "--kc",
        type=float,
        default=DEFAULT_GAINS.kc,
        help="compliance stiffness K_c, compliance only [N/m]",
    )


def _landing_arguments(parser: argparse.ArgumentParser, h: float) -> None:
    """The unknown ground (``--h``) and the landing controller of one landing."""
    parser.add_argument(
        "--h",
        type=float,
        default=h,
        help="actual minus predicted ground level, > 0: early touchdown; in (-0.1, 0.1]: the "
        "sole starts 0.10 m above the ground, and a larger h would land it before landing "
        "control starts [m]",
    )
    parser.add_argument(
        "--controller",
        choices=sorted(CONTROLLERS),
        default="pi",
        help="landing controller: " + ", ".join(sorted(CONTROLLERS)),
    )


def _foot_arguments(parser: argparse.ArgumentParser) -> None:
    f = parser.add_argument_group("foot")
    f.add_argument("--mass", type=float, default=FootParams.mass, help="sole mass m [kg]")
    f.add_argument(
        "--foot-stiffness",
        type=float,
        default=FootParams.spring_stiffness,
        help="foot spring stiffness K_f [N/m]",
    )


def _gains(args: argparse.Namespace) -> LandingGains:
    return LandingGains(kp=args.kp, ki=args.ki, kd=args.kd, kc=args.kc)


def _foot(args: argparse.Namespace) -> FootParams:
    return FootParams(mass=args.mass, spring_stiffness=args.foot_stiffness)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from pcfs.stability import GroundGrid, analyze

    check_output_file("--plot", args.plot)
    _check_at_most("--grid", args.grid, MAX_GRID)
    _check_at_most("--period", args.period, MAX_PERIOD, " s")
    _check_at_most("--delay", args.delay, MAX_ANALYZE_DELAY, " periods")
    report = analyze(
        _foot(args),
        _gains(args),
        period=args.period,
        cutoff=args.cutoff,
        delay=args.delay,
        grid=GroundGrid.log(args.grid, args.grid),
    )
    result = report.as_dict()
    ce = result["pid_counterexample"]
    lines = [
        f"PI  (K_P={args.kp:g} m/N, K_I={args.ki:g} m/(N s)), continuous, "
        f"{args.grid}x{args.grid} grounds:",
        f"  robust: {result['pi_robust']}   "
        f"worst real pole: {result['pi_worst_real_pole']:.3g} 1/s",
        f"PID (K_D={args.kd:g} m s/N), continuous: unstable on "
        f"{100 * result['pid_unstable_fraction']:.1f} % of the grid",
        "  destabilising ground: "
        + (
            "none found"
            if ce is None
            else f"K_g={ce['K_g']:.4g} N/m, C_g={ce['C_g']:.4g} N s/m, "
            f"Re(pole)={ce['max_real_pole']:.3g} 1/s"
        ),
        f"Sampled PI (T={args.period * 1e3:g} ms, filter {args.cutoff:g} rad/s, "
        f"delay {args.delay}):",
        f"  max spectral radius {result['sampled_max_spectral_radius']:.6f}, "
        f"stable on {100 * result['sampled_stable_fraction']:.1f} % of the grid",
        f"Sampled PID: max spectral radius {result['sampled_pid_max_spectral_radius']:.6f}, "
        f"stable on {100 * result['sampled_pid_stable_fraction']:.1f} %",
    ]
    if args.plot:
        from pcfs import plots

        plots.plot_map(
            report.grid.stiffness,
            report.grid.damping,
            report.sampled_pi_radius,
            Path(args.plot),
            f"Sampled PI, T = {1e3 * args.period:g} ms: spectral radius",
            "spectral radius [-]",
            level=1.0,
        )
        result["plot"] = str(args.plot)
        lines.append(f"plot: {args.plot}")
    _emit(result, args.json, lines)
    return 0


#: Rows of the human summary of a landing: key, unit, scale from SI.
_LANDING_ROWS = (
    ("touchdown_time_s", "s", 1.0),
    ("peak_force_N", "N", 1.0),
    ("force_10ms_after_touchdown_N", "N", 1.0),
    ("final_position_error_m", "mm", 1e3),
    ("final_force_error_N", "N", 1.0),
    ("settling_time_s", "s", 1.0),
)


def _metric_lines(
    result: dict[str, object], rows: Sequence[tuple[str, str, float]], width: int
) -> list[str]:
    """One ``key value unit`` line per row (``-`` for a missing value)."""
    lines = []
    for key, unit, scale in rows:
        value = result[key]
        lines.append(f"{key:{width}s} " + ("-" if value is None else f"{scale * value:.4g} {unit}"))
    return lines


def _scenario(args: argparse.Namespace, **extra: float) -> LandingScenario:
    """The landing scenario of the ``land`` and ``drop`` options."""
    return LandingScenario(
        h=args.h,
        period=args.period,
        delay_periods=args.delay,
        noise_std=args.noise,
        seed=args.seed,
        duration=args.duration,
        **extra,
    )


def _cmd_land(args: argparse.Namespace) -> int:
    check_output_file("--plot", args.plot)
    foot = _foot(args)
    ground = GroundParams(args.ground_stiffness, args.ground_damping)
    scenario = _scenario(args, filter_cutoff=args.cutoff)
    controller = make_controller(args.controller, _gains(args), args.period)
    # An unstable loop (gains far past the stable ones) overflows; its figures say so
    # (stable: False), without numpy's warnings.
    with np.errstate(over="ignore", invalid="ignore"):
        batch = simulate_landings(
            controller, scenario, foot, ground.stiffness, ground.damping, record=bool(args.plot)
        )
    result: dict[str, object] = {
        "controller": args.controller,
        "h_m": args.h,
        "ground": {"K_g_N_m": ground.stiffness, "C_g_N_s_m": ground.damping},
        **batch.metrics(),
    }

    lines = [
        f"{args.controller} landing, h = {100 * args.h:+g} cm, "
        f"ground K_g = {ground.stiffness:g} N/m,"
        f" C_g = {ground.damping:g} N s/m",
        *_metric_lines(result, _LANDING_ROWS, 32),
        f"{'stable':32s} {result['stable']}",
    ]
    if args.plot:
        from pcfs import plots

        plots.plot_landing(
            batch,
            Path(args.plot),
            f"{args.controller} landing, h = {100 * args.h:+g} cm",
            x1_static=float(scenario.static_contact_height(foot, ground.stiffness)),
        )
        result["plot"] = str(args.plot)
        lines.append(f"plot: {args.plot}")
    _emit(result, args.json, lines)
    return 0


def _cmd_drop(args: argparse.Namespace) -> int:
    from pcfs.drop import landing_foot, run_drop
    from pcfs.mujoco_foot import FootModelParams, RigGround

    check_output_file("--plot", args.plot)
    params = FootModelParams()
    rig = RigGround(
        GroundParams(args.ground_stiffness, args.ground_damping),
        tilt_deg=args.tilt_deg,
        step_height=args.step_height,
    )
    scenario = _scenario(args)
    controller = make_controller(args.controller, _gains(args), args.period)
    result = run_drop(controller, scenario, args.foot, params, rig, record=bool(args.plot))
    out: dict[str, object] = {
        "controller": args.controller,
        "h_m": args.h,
        "tilt_deg": args.tilt_deg,
        "step_height_m": args.step_height,
        "ground": {"K_g_N_m": rig.ground.stiffness, "C_g_N_s_m": rig.ground.damping},
        **result.metrics(),
    }

    lines = [
        f"{args.foot} foot, {args.controller} landing, h = {100 * args.h:+g} cm, "
        f"tilt {args.tilt_deg:g} deg, step {1e3 * args.step_height:g} mm",
        *_metric_lines(out, (*_LANDING_ROWS, ("zmp_error_rms_m", "mm", 1e3)), 34),
        f"{'all_contacts_loaded':34s} {out['all_contacts_loaded']}",
        f"{'bounced_off':34s} {out['bounced_off']}",
        f"{'stable':34s} {out['stable']}",
    ]
    if args.plot:
        from pcfs import plots

        model = simulate_landings(
            make_controller(args.controller, _gains(args), args.period),
            scenario,
            landing_foot(params),
            args.ground_stiffness,
            args.ground_damping,
            record=True,
        )
        plots.plot_drop(
            result,
            Path(args.plot),
            f"MuJoCo {args.foot} foot, {args.controller}, h = {100 * args.h:+g} cm",
            model=model if args.tilt_deg == 0 and args.step_height == 0 else None,
        )
        out["plot"] = str(args.plot)
        lines.append(f"plot: {args.plot}")
    _emit(out, args.json, lines)
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    from pcfs.paper import run_paper

    def progress(message: str) -> None:
        if not args.json:
            print(message, file=sys.stderr, flush=True)

    out = check_output_dir("--out", args.out)
    _check_at_most("--sweep", args.sweep, MAX_SWEEP)
    summary = run_paper(
        out,
        _foot(args),
        _gains(args),
        GroundParams(args.ground_stiffness, args.ground_damping),
        sweep_size=args.sweep,
        progress=progress,
    )
    summary["out"] = str(Path(args.out).resolve())
    f10 = summary["force_10ms_after_touchdown_h2cm"]
    lines = [f"wrote {len(summary['figures'])} figures and summary.json to {summary['out']}"]
    for key, metrics in summary["pi_landings"].items():
        lines.append(
            f"  PI h={key:>5s}: peak {metrics['peak_force_N']:.1f} N, final position error "
            f"{1e3 * metrics['final_position_error_m']:.3f} mm, force error "
            f"{metrics['final_force_error_N']:.3f} N, settled "
            + (
                "never"
                if metrics["settling_time_s"] is None
                else f"{metrics['settling_time_s']:.2f} s after touchdown"
            )
        )
    lines.append(
        f"  force 10 ms after touchdown at h=+2 cm: ours {f10['ours_N']:.2f} N, "
        f"paper {f10['paper_N']} N"
    )
    _emit(summary, args.json, lines)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``pcfs`` argument parser."""
    parser = UsageParser(
        prog="pcfs",
        description="The pcfs command line: analyze, land, drop and paper, on the paper's "
        "PCFS foot.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=UsageParser)

    p = sub.add_parser("analyze", help="stability of the PI/PID landing loops over grounds")
    _gain_arguments(p)
    _foot_arguments(p)
    p.add_argument(
        "--period", type=float, default=DEFAULT_PERIOD, help="control period T, at most 0.1 [s]"
    )
    p.add_argument("--cutoff", type=float, default=100.0, help="force filter cut-off [rad/s]")
    p.add_argument("--delay", type=int, default=0, help="command delay [control periods]")
    p.add_argument(
        "--grid",
        type=int,
        default=50,
        help=f"grid points per axis, in [1, {MAX_GRID}] (>= 50 advised)",
    )
    p.add_argument(
        "--plot", metavar="PNG", help="write the sampled spectral-radius map (default: none)"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("land", help="simulate one landing of the 1-DOF model")
    _landing_arguments(p, h=0.02)
    _gain_arguments(p)
    _foot_arguments(p)
    p.add_argument(
        "--ground-stiffness", type=float, default=DEFAULT_GROUND.stiffness, help="K_g [N/m]"
    )
    p.add_argument(
        "--ground-damping", type=float, default=DEFAULT_GROUND.damping, help="C_g [N s/m]"
    )
    p.add_argument(
        "--period", type=float, default=DEFAULT_PERIOD, help="control period T, at most 0.1 [s]"
    )
    p.add_argument("--cutoff", type=float, default=100.0, help="force filter cut-off [rad/s]")
    p.add_argument("--delay", type=int, default=0, help="command delay [control periods]")
    p.add_argument("--noise", type=float, default=0.0, help="force-sensor noise std [N]")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    p.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    p.add_argument("--plot", metavar="PNG", help="write the (a)(b)(c) figure (default: none)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_land)

    p = sub.add_parser("drop", help="drop a MuJoCo PCFS foot under a landing controller")
    p.add_argument(
        "--foot",
        choices=("2d", "3d", "rigid"),
        default="3d",
        help="MuJoCo foot: 2d (the paper's two-arm foot), 3d (four sprung toes, the biped's) or "
        "rigid (no foot spring)",
    )
    _landing_arguments(p, h=0.01)
    _gain_arguments(p)
    p.add_argument(
        "--ground-stiffness", type=float, default=DEFAULT_GROUND.stiffness, help="K_g [N/m]"
    )
    p.add_argument(
        "--ground-damping", type=float, default=DEFAULT_GROUND.damping, help="C_g [N s/m]"
    )
    p.add_argument("--tilt-deg", type=float, default=0.0, help="ground tilt about y [deg]")
    p.add_argument(
        "--step-height",
        type=float,
        default=0.0,
        help="raise the ground's front half (x > 0) by this much [m]",
    )
    p.add_argument(
        "--period",
        type=float,
        default=DEFAULT_PERIOD,
        help="control period T, at most 0.1, a multiple of the 0.25 ms physics step [s]",
    )
    p.add_argument("--delay", type=int, default=0, help="command delay [control periods]")
    p.add_argument("--noise", type=float, default=0.0, help="force-sensor noise std [N]")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    p.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    p.add_argument(
        "--plot", metavar="PNG", help="write the figure, with the 1-DOF model (default: none)"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_drop)

    p = sub.add_parser("paper", help="reproduce the paper's figures into a folder")
    p.add_argument("--out", required=True, help="output folder (required)")
    _gain_arguments(p)
    _foot_arguments(p)
    p.add_argument(
        "--ground-stiffness", type=float, default=DEFAULT_GROUND.stiffness, help="K_g [N/m]"
    )
    p.add_argument(
        "--ground-damping", type=float, default=DEFAULT_GROUND.damping, help="C_g [N s/m]"
    )
    p.add_argument(
        "--sweep",
        type=int,
        default=50,
        help=f"ground-sweep grid points per axis, in [1, {MAX_SWEEP}]",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=_cmd_paper)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``pcfs`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except PcfsError as error:
        grid = _GRID_FLAGS.get(args.command)
        flags = {**FLAGS, **({"n_stiffness": grid, "n_damping": grid} if grid else {})}
        print(f"pcfs {args.command}: error: {flag_message(error, flags)}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as error:
        print(f"pcfs {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
