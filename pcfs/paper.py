"""Reproduction of the paper's landing figures (``pcfs paper``).

Writes, into one folder: the Fig. 6–9 analogues (PI landing at ``h`` = +4, +2, −2, −4 cm
in the paper's (a)(b)(c) layout), a comparison of the four controllers, stability maps
(continuous PID, sampled PI), a ground sweep of the PI landing, and ``summary.json``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict
from dataclasses import fields as dataclass_fields
from pathlib import Path

import numpy as np

from pcfs import plots
from pcfs.landing import (
    CONTROLLERS,
    DEFAULT_GROUND,
    FootParams,
    GroundParams,
    LandingBatch,
    LandingGains,
    LandingScenario,
    LandingTrace,
    make_controller,
    simulate_landings,
)
from pcfs.stability import GroundGrid, analyze

__all__ = ["PAPER_DEVIATIONS", "PAPER_FORCE_10MS_H2_N", "run_paper"]

#: Ground deviation of the paper's Fig. 5 (spring foot against rigid link) [m].
FIG5_H = 0.01

#: The paper's deviations of the ground, Figs. 6–9 [m].
PAPER_DEVIATIONS = (0.04, 0.02, -0.02, -0.04)
#: The paper's force 10 ms after touchdown for h = +2 cm (Fig. 7(c)) [N].
PAPER_FORCE_10MS_H2_N = 8.2


def run_paper(
    out: Path,
    foot: FootParams = FootParams(),
    gains: LandingGains = LandingGains(),
    ground: GroundParams = DEFAULT_GROUND,
    sweep_size: int = 50,
    progress: Callable[[str], None] = lambda message: None,
) -> dict[str, object]:
    """Run the paper's experiments and write figures and ``summary.json`` into ``out``.

    Args:
        out: Output folder (created).
        foot: Foot parameters.
        gains: Controller gains.
        ground: Ground of the landings.
        sweep_size: Grid size (per axis) of the ground sweep.
        progress: Called with a short message before each stage.

    Returns:
        The summary written to ``summary.json``.
    """
    grid = GroundGrid.log(sweep_size, sweep_size)  # validates sweep_size before any work
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scenario = LandingScenario()
    h = np.array(PAPER_DEVIATIONS)
    x1_static = float(scenario.static_contact_height(foot, ground.stiffness))
    stages = 5
    summary: dict[str, object] = {
        "foot": {"mass_kg": foot.mass, "spring_stiffness_N_m": foot.spring_stiffness},
        "ground": {"K_g_N_m": ground.stiffness, "C_g_N_s_m": ground.damping},
        "gains": {"kp": gains.kp, "ki": gains.ki, "kd": gains.kd, "kc": gains.kc},
        "scenario": {
            "period_s": scenario.period,
            "filter_cutoff_rad_s": scenario.filter_cutoff,
            "start_height_m": scenario.start_height,
            "descent_duration_s": scenario.descent_duration,
            "force_ref_max_N": scenario.force_ref_max,
            "force_ramp_duration_s": scenario.force_ramp_duration,
        },
        "figures": {},
    }
    figures: dict[str, str] = summary["figures"]  # type: ignore[assignment]

    progress(f"[1/{stages}] landing with every controller at h = +4, +2, -2, -4 cm")
    runs = {
        name: simulate_landings(
            make_controller(name, gains, scenario.period),
            scenario,
            foot,
            ground.stiffness,
            ground.damping,
            h=h,
            record=True,
        )
        for name in CONTROLLERS
    }
    landings = {}
    for i, dev in enumerate(PAPER_DEVIATIONS):
        number = 6 + i
        name = f"fig{number}_pi_h{100 * dev:+.0f}cm.png"
        plots.plot_landing(
            runs["pi"],
            out / name,
            f"Fig. {number} analogue: PI landing, h = {100 * dev:+.0f} cm",
            index=i,
            x1_static=x1_static,
        )
        figures[f"fig{number}"] = name
        landings[f"{100 * dev:+.0f}cm"] = runs["pi"].metrics(i)
    summary["pi_landings"] = landings
    f10 = runs["pi"].metrics(1)["force_10ms_after_touchdown_N"]
    summary["force_10ms_after_touchdown_h2cm"] = {"paper_N": PAPER_FORCE_10MS_H2_N, "ours_N": f10}
    plots.plot_controller_comparison(
        runs, out / "controllers.png", "Four landing controllers (1-DOF model)"
    )
    figures["controllers"] = "controllers.png"
    summary["controllers"] = {
        name: {f"{100 * dev:+.0f}cm": batch.metrics(i) for i, dev in enumerate(PAPER_DEVIATIONS)}
        for name, batch in runs.items()
    }

    progress(f"[2/{stages}] stability analysis over a 50x50 ground grid")
    report = analyze(foot, gains, scenario.period, scenario.filter_cutoff)
    summary["analysis"] = report.as_dict()
    kg, cg = report.grid.stiffness, report.grid.damping
    marks = []
    if report.pid_counterexample is not None:
        ce = report.pid_counterexample
        marks = [(ce.stiffness, ce.damping, f"worst: Re s = {ce.max_real_pole:.1f}/s")]
    plots.plot_map(
        kg,
        cg,
        report.pid_max_real_pole,
        out / "stability_pid_continuous.png",
        f"Continuous PID (K_D = {gains.kd:g} m s/N): max Re(pole)",
        "max real part [1/s]",
        level=0.0,
        markers=marks,
    )
    plots.plot_map(
        kg,
        cg,
        report.pi_max_real_pole,
        out / "stability_pi_continuous.png",
        "Continuous PI: max Re(pole) (negative everywhere)",
        "max real part [1/s]",
    )
    plots.plot_map(
        kg,
        cg,
        report.sampled_pi_radius,
        out / "stability_pi_sampled.png",
        f"Sampled PI (T = {1e3 * scenario.period:g} ms, filter, ZOH): spectral radius",
        "spectral radius [-]",
        level=1.0,
    )
    plots.plot_map(
        kg,
        cg,
        report.sampled_pid_radius,
        out / "stability_pid_sampled.png",
        f"Sampled PID (T = {1e3 * scenario.period:g} ms): spectral radius",
        "spectral radius [-]",
        level=1.0,
    )
    figures.update(
        stability_pid_continuous="stability_pid_continuous.png",
        stability_pi_continuous="stability_pi_continuous.png",
        stability_pi_sampled="stability_pi_sampled.png",
        stability_pid_sampled="stability_pid_sampled.png",
    )

    progress(f"[3/{stages}] PI landing (h = +2 cm) swept over {sweep_size}x{sweep_size} grounds")
    gk, gc = grid.mesh()
    sweep = simulate_landings(
        make_controller("pi", gains, scenario.period), scenario, foot, gk, gc, h=0.02
    )
    settling = sweep.settling_time.reshape(gk.shape)
    plots.plot_map(
        grid.stiffness,
        grid.damping,
        settling,
        out / "ground_sweep_settling.png",
        "PI landing, h = +2 cm: settling time after touchdown (blank: not settled)",
        "settling time [s]",
    )
    figures["ground_sweep"] = "ground_sweep_settling.png"
    summary["ground_sweep"] = {
        "shape": list(gk.shape),
        "stable_fraction": float(np.mean(sweep.stable)),
        "settled_fraction": float(np.mean(np.isfinite(sweep.settling_time))),
        "settled_fraction_K_g_ge_1e4": float(
            np.mean(np.isfinite(sweep.settling_time.reshape(gk.shape)[grid.stiffness >= 1e4]))
        ),
    }

    progress(f"[4/{stages}] MuJoCo feet: Fig. 5 (spring vs rigid link), Figs. 6-9, tilts, step")
    summary["mujoco"] = _mujoco_experiments(out, gains, ground, runs["pi"], figures)

    progress(f"[{stages}/{stages}] writing summary.json")
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _mujoco_experiments(
    out: Path,
    gains: LandingGains,
    ground: GroundParams,
    model_runs: LandingBatch,
    figures: dict[str, str],
) -> dict[str, object]:
    """The MuJoCo part of the paper: Fig. 5, Figs. 6–9 next to the model, beyond the paper."""
    from pcfs.drop import run_drop
    from pcfs.mujoco_foot import FootModelParams, RigGround

    params = FootModelParams()
    rig = RigGround(ground)
    result: dict[str, object] = {"timestep_s": 2.5e-4, "foot_params": asdict(params)}

    # Fig. 5: impact of the spring foot against the rigid link, same position control.
    fig5_scenario = LandingScenario(h=FIG5_H)
    fig5 = {
        kind: run_drop(make_controller("position", gains), fig5_scenario, kind, params, rig)
        for kind in ("2d", "rigid")
    }
    window = {}
    for kind, drop in fig5.items():
        tr = drop.trace
        td = drop.touchdown_time_s
        keep = (tr.t >= td - 0.02) & (tr.t <= td + 0.15)
        window[f"{'spring (2D PCFS)' if kind == '2d' else 'rigid link'}"] = (
            tr.t[keep],
            tr.ground_force[keep],
        )
    plots.plot_impact_comparison(
        window,
        out / "fig5_impact_spring_vs_rigid.png",
        f"Fig. 5 analogue (MuJoCo): impact at h = {100 * FIG5_H:+.0f} cm, position control",
    )
    figures["fig5"] = "fig5_impact_spring_vs_rigid.png"
    result["fig5"] = {
        "h_m": FIG5_H,
        "controller": "position",
        "spring_peak_force_N": fig5["2d"].peak_force_N,
        "rigid_peak_force_N": fig5["rigid"].peak_force_N,
        "rigid_over_spring": fig5["rigid"].peak_force_N / fig5["2d"].peak_force_N,
    }

    # Figs. 6–9 from MuJoCo (2D PCFS, the paper's foot) next to the 1-DOF model; the 3D foot.
    for kind in ("2d", "3d"):
        landings = {}
        for i, dev in enumerate(PAPER_DEVIATIONS):
            drop = run_drop(make_controller("pi", gains), LandingScenario(h=dev), kind, params, rig)
            key = f"{100 * dev:+.0f}cm"
            landings[key] = drop.metrics()
            if kind == "2d":
                number = 6 + i
                name = f"fig{number}_mujoco_2d_h{key}.png"
                plots.plot_drop(
                    drop,
                    out / name,
                    f"Fig. {number} analogue, MuJoCo 2D PCFS vs 1-DOF model, h = {key}",
                    model=_member(model_runs, i),
                )
                figures[f"fig{number}_mujoco"] = name
        result[f"landings_{kind}"] = landings

    # Beyond the paper: the 3D foot on tilted ground and on a step edge.
    beyond = {}
    for name, beyond_rig in (
        ("tilt_5deg", RigGround(ground, tilt_deg=5.0)),
        ("tilt_10deg", RigGround(ground, tilt_deg=10.0)),
        ("step_edge_1cm", RigGround(ground, step_height=0.01)),
    ):
        drop = run_drop(
            make_controller("pi", gains), LandingScenario(h=0.01), "3d", params, beyond_rig
        )
        beyond[name] = drop.metrics()
        plots.plot_drop(drop, out / f"beyond_3d_{name}.png", f"MuJoCo 3D PCFS, PI, {name}")
        figures[f"beyond_{name}"] = f"beyond_3d_{name}.png"
    result["beyond_3d"] = beyond
    return result


def _member(batch: LandingBatch, index: int) -> LandingBatch:
    """One landing of a recorded batch, as a batch of one (for plotting)."""
    tr = batch.trace
    pick = slice(index, index + 1)
    trace = LandingTrace(
        t=tr.t,
        sole=tr.sole[:, pick],
        spring_top=tr.spring_top[:, pick],
        spring_top_ref=tr.spring_top_ref[:, pick],
        spring_force=tr.spring_force[:, pick],
        measured_force=tr.measured_force[:, pick],
        ground_force=tr.ground_force[:, pick],
        force_ref=tr.force_ref,
    )
    fields = {
        f.name: getattr(batch, f.name)[pick] for f in dataclass_fields(batch) if f.name != "trace"
    }
    return LandingBatch(**fields, trace=trace)
