"""Figures of the landing experiments (matplotlib, drawn off-screen)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from pcfs.landing.simulate import LandingBatch  # noqa: E402

__all__ = [
    "plot_controller_comparison",
    "plot_drop",
    "plot_impact_comparison",
    "plot_landing",
    "plot_map",
]


def _save(fig: plt.Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_landing(
    batch: LandingBatch, path: Path, title: str, index: int = 0, x1_static: float | None = None
) -> Path:
    """The paper's (a)(b)(c) layout: sole position, spring-top input, force against time."""
    trace = batch.trace
    if trace is None:
        raise ValueError("plot_landing needs a batch simulated with record=True")
    t = trace.t
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
    ax = axes[0]
    ax.plot(t, 1e3 * trace.sole[:, index], label="sole $x_1$")
    ax.axhline(0.0, color="k", lw=0.8, label="actual ground")
    ax.axhline(-1e3 * batch.h[index], color="k", lw=0.8, ls=":", label="predicted ground")
    if x1_static is not None:
        ax.axhline(1e3 * x1_static, color="C3", lw=0.8, ls="--", label="static contact")
    ax.set_ylabel("(a) sole position [mm]")
    ax.legend(fontsize=8, loc="upper right")
    ax = axes[1]
    ax.plot(t, 1e3 * trace.spring_top[:, index], label="input $x_2$")
    ax.plot(t, 1e3 * trace.spring_top_ref[:, index], ls="--", label="reference $x_{2r}$")
    ax.set_ylabel("(b) spring top [mm]")
    ax.legend(fontsize=8, loc="upper right")
    ax = axes[2]
    ax.plot(t, trace.spring_force[:, index], label="spring force $F$")
    ax.plot(t, trace.measured_force[:, index], lw=0.8, alpha=0.8, label="filtered $F$ (fed back)")
    ax.plot(t, trace.ground_force[:, index], lw=0.8, label="ground reaction")
    ax.plot(t, trace.force_ref, ls="--", color="k", label="$F_r$")
    if np.isfinite(batch.touchdown_time[index]):
        for a in axes:
            a.axvline(batch.touchdown_time[index], color="0.6", lw=0.6)
    ax.set_ylabel("(c) force [N]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8, loc="upper right")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_controller_comparison(runs: Mapping[str, LandingBatch], path: Path, title: str) -> Path:
    """Sole position and spring force of several controllers, one column per ``h``."""
    names = list(runs)
    first = runs[names[0]]
    n_h = len(first)
    fig, axes = plt.subplots(2, n_h, figsize=(3.6 * n_h, 5.6), sharex=True, squeeze=False)
    for col in range(n_h):
        for name in names:
            tr = runs[name].trace
            axes[0, col].plot(tr.t, 1e3 * tr.sole[:, col], label=name)
            axes[1, col].plot(tr.t, tr.spring_force[:, col], label=name)
        axes[0, col].axhline(0.0, color="k", lw=0.8)
        axes[1, col].plot(first.trace.t, first.trace.force_ref, "k--", lw=0.8, label="$F_r$")
        axes[0, col].set_title(f"h = {100 * first.h[col]:+.0f} cm")
        axes[1, col].set_xlabel("time [s]")
        axes[1, col].set_ylim(-10.0, 120.0)
    axes[0, 0].set_ylabel("sole position [mm]")
    axes[1, 0].set_ylabel("spring force [N]")
    axes[1, -1].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_map(
    stiffness: NDArray,
    damping: NDArray,
    values: NDArray,
    path: Path,
    title: str,
    label: str,
    level: float | None = None,
    markers: Sequence[tuple[float, float, str]] = (),
) -> Path:
    """Heat map over a ground grid (log axes), with an optional contour at ``level``."""
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    mesh = ax.pcolormesh(stiffness, damping, values.T, shading="nearest")
    fig.colorbar(mesh, ax=ax, label=label)
    if level is not None and np.nanmin(values) < level < np.nanmax(values):
        ax.contour(stiffness, damping, values.T, levels=[level], colors="w", linewidths=1.2)
    for kg, cg, text in markers:
        ax.plot(kg, cg, "r*", ms=10)
        ax.annotate(
            text, (kg, cg), color="r", fontsize=8, xytext=(4, 4), textcoords="offset points"
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("ground stiffness $K_g$ [N/m]")
    ax.set_ylabel("ground damping $C_g$ [N s/m]")
    ax.set_title(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_impact_comparison(
    series: Mapping[str, tuple[NDArray, NDArray]], path: Path, title: str
) -> Path:
    """Ground reaction against time for several feet (the paper's Fig. 5)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for name, (t, force) in series.items():
        ax.plot(t, force, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("ground reaction [N]")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    return _save(fig, path)


def plot_drop(result, path: Path, title: str, model: LandingBatch | None = None) -> Path:
    """A MuJoCo drop test in the (a)(b)(c) layout, with the 1-DOF model dashed if given.

    When the contacts' CoP moves, a (d) panel compares the springs' CoP with MuJoCo's.
    """
    trace = result.trace
    if trace is None:
        raise ValueError("plot_drop needs a drop result recorded with record=True")
    cop = trace.period_cop_true[np.isfinite(trace.period_cop_true[:, 0])]
    has_cop = len(cop) > 0 and float(np.ptp(cop, axis=0).max()) > 1e-4
    rows = 4 if has_cop else 3
    fig, axes = plt.subplots(rows, 1, figsize=(6.4, 2.4 * rows + 0.4), sharex=True)
    t = trace.t
    axes[0].plot(t, 1e3 * trace.sole, label="MuJoCo sole $x_1$")
    axes[1].plot(t, 1e3 * trace.spring_top, label="MuJoCo $x_2$")
    axes[1].plot(t, 1e3 * trace.spring_top_ref, color="k", lw=0.8, ls=":", label="$x_{2r}$")
    axes[2].plot(t, trace.spring_force, label="MuJoCo spring $F$")
    axes[2].plot(t, trace.ground_force, lw=0.6, alpha=0.7, label="MuJoCo ground reaction")
    axes[2].plot(t, trace.force_ref, "k--", lw=0.8, label="$F_r$")
    if model is not None and model.trace is not None:
        mt = model.trace
        axes[0].plot(mt.t, 1e3 * mt.sole[:, 0], ls="--", label="1-DOF model")
        axes[1].plot(mt.t, 1e3 * mt.spring_top[:, 0], ls="--", label="1-DOF model")
        axes[2].plot(mt.t, mt.spring_force[:, 0], ls="--", label="1-DOF model $F$")
    axes[0].axhline(0.0, color="k", lw=0.6)
    axes[0].set_ylabel("(a) sole [mm]")
    axes[1].set_ylabel("(b) spring top [mm]")
    axes[2].set_ylabel("(c) force [N]")
    if has_cop:
        ax = axes[3]
        ax.plot(trace.period_time, 1e3 * trace.period_cop_true[:, 0], label="CoP x, MuJoCo")
        ax.plot(
            trace.period_time,
            1e3 * trace.period_cop_estimate[:, 0],
            ls="--",
            label="CoP x, springs",
        )
        ax.plot(trace.period_time, 1e3 * trace.period_cop_true[:, 1], label="CoP y, MuJoCo")
        ax.plot(
            trace.period_time,
            1e3 * trace.period_cop_estimate[:, 1],
            ls="--",
            label="CoP y, springs",
        )
        ax.set_ylabel("(d) CoP [mm]")
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)
