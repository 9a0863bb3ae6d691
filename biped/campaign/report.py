"""The report of a campaign: ``summary.json``, ``summary.md`` and ``success_rate.png``.

``summary.md`` holds a table of the conditions (success rate, Wilson interval, median peak
impact, failure causes), one of the height ladders (the largest height each condition
family crosses at least 90 % of the time) and one of the paired comparisons;
``success_rate.png`` plots the success rate against the step height with its Wilson
interval, a line per landing, feet and noise.
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from biped.campaign.grid import KEYLESS, or_default

__all__ = ["PLOT_FILE", "SUMMARY_JSON", "SUMMARY_MD", "write_report"]

#: The files of the report in a campaign's output folder.
SUMMARY_JSON = "summary.json"
SUMMARY_MD = "summary.md"
PLOT_FILE = "success_rate.png"


def _terrain_label(entry: Mapping[str, Any]) -> str:
    """An entry's or a course's terrain, with its run, count, gap and distance where given."""
    label = entry["terrain"]
    if entry.get("run_m") is not None:
        label += f", run {entry['run_m']:g} m"
    if entry.get("stairs_count") is not None:
        label += f", {entry['stairs_count']} stairs"
    if entry.get("gap_m") is not None:
        label += f", gap {entry['gap_m']:g} m"
    if entry.get("distance_m") is not None:
        label += f", from {entry['distance_m']:g} m"
    return label


def _label(entry: Mapping[str, Any]) -> str:
    """A summary entry's terrain, with its run, count, gap, observer and gait.

    Each where given; the observer where it is not the feet's default, the rise ratio and
    single support where they are not the gait's. Old entries have no run, count, gap or
    gait fields (their gait is :data:`KEYLESS`'s), and their CoM observer is the kinematic
    one.
    """
    from biped.model import DEFAULT_COM_OBSERVERS
    from walking import GaitParams

    gait = GaitParams()
    label = _terrain_label(entry)
    observer = entry.get("com_observer") or "kinematic"
    if observer != DEFAULT_COM_OBSERVERS.get(entry.get("feet")):
        label += f", {observer} CoM observer"
    ratio = or_default(entry.get("foot_rise_ratio"), KEYLESS["foot_rise_ratio"])
    if ratio != gait.foot_rise_ratio:
        label += f", foot rise ratio {ratio:g}"
    single = or_default(entry.get("single_support_s"), KEYLESS["single_support"])
    if single != gait.single_support_duration:
        label += f", single support {single:g} s"
    return label


def _landing_label(entry: Mapping[str, Any]) -> str:
    """A summary entry's landing, with the landing options that are not its defaults.

    E.g. ``pi, no stance reference`` or ``pi + touchdown rate 0.2 m/s``. An entry's null
    touchdown rate is not limited; an old entry's null contact force is
    :data:`KEYLESS`'s.
    """
    from walking.landing import LANDING_MODES, LandingParams

    label = entry["landing"]
    if entry["landing"] not in LANDING_MODES:
        return label
    default = LandingParams(mode=entry["landing"])
    if bool(entry.get("stance_reference")) != default.stance_reference:
        label += " + stance reference" if entry.get("stance_reference") else ", no stance reference"
    rate = or_default(entry.get("touchdown_rate_m_per_s"), math.inf)
    if rate != default.touchdown_rate:
        label += ", no touchdown rate" if math.isinf(rate) else f" + touchdown rate {rate:g} m/s"
    if default.enabled:
        force = or_default(entry.get("contact_force_N"), KEYLESS["contact_force"])
        if force != default.contact_force:
            label += f" + contact force {force:g} N"
    return label


def _markdown_table(entries: Sequence[Mapping[str, Any]]) -> str:
    header = (
        "| terrain | height [cm] | landing | feet | noise | episodes | successes "
        "| success rate | 95 % CI (Wilson) | median peak impact [N] | failure causes |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for e in entries:
        rate = "–" if e["success_rate"] is None else f"{100 * e['success_rate']:.0f} %"
        ci = (
            "–"
            if e["ci95_low"] is None
            else f"{100 * e['ci95_low']:.0f}–{100 * e['ci95_high']:.0f} %"
        )
        impact = "–" if e["median_peak_impact_N"] is None else f"{e['median_peak_impact_N']:.1f}"
        causes = ", ".join(f"{k} {v}" for k, v in e["failure_causes"].items()) or "–"
        lines.append(
            f"| {_label(e)} | {100 * e['height_m']:g} | {_landing_label(e)} | {e['feet']} "
            f"| {e['noise']:g} | {e['episodes']} | {e['successes']} | {rate} | {ci} "
            f"| {impact} | {causes} |"
        )
    return header + "\n".join(lines) + "\n"


def _course_label(course: Mapping[str, Any]) -> str:
    """A course (:data:`COURSE_FIELDS`): its terrain, run, count and gap where given, height."""
    return _terrain_label(course) + f", {100 * course['height_m']:g} cm"


#: What a condition field's None means in the paired table, where it is not the default.
_NONE_SHOWN = {"touchdown_rate_m_per_s": "inf", "contact_force_N": "none"}


def _shown(value: object, name: str = "") -> str:
    """A condition field's value in the paired table: on / off, ``default`` for None.

    A None touchdown rate is ``inf`` (not limited), off's None contact force ``none``.
    """
    if value is None:
        return _NONE_SHOWN.get(name, "default")
    if isinstance(value, bool):
        return "on" if value else "off"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _paired_table(pairs: Sequence[Mapping[str, Any]]) -> str:
    """The paired comparisons as a markdown section (empty without pairs)."""
    if not pairs:
        return ""
    lines = [
        "",
        "Paired over the same seeds (each seed the same terrain for both; McNemar's exact "
        "test on the seeds only one crossed):",
        "",
        "| course | a | b | seeds | both crossed | only a | only b | neither | p |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for pair in pairs:
        course = _course_label(pair["course"])
        differs = pair["differs"].items()
        a = ", ".join(f"{name} {_shown(values[0], name)}" for name, values in differs)
        b = ", ".join(f"{name} {_shown(values[1], name)}" for name, values in differs)
        lines.append(
            f"| {course} | {a} | {b} | {pair['seeds']} | {pair['both']} | {pair['only_a']} "
            f"| {pair['only_b']} | {pair['neither']} | {pair['mcnemar_p']:.3g} |"
        )
    return "\n".join(lines) + "\n"


def _cm(height: float | None) -> str:
    return "–" if height is None else f"{100 * height:g}"


def _line_key(entry: Mapping[str, Any]) -> tuple:
    """A plot's panel and line of a summary entry or ladder: its condition family."""
    return (_label(entry), _landing_label(entry), entry["feet"], entry["noise"])


def _ladder_table(ladders: Sequence[Mapping[str, Any]]) -> str:
    """The height ladders with two heights or more, as a markdown section (or nothing)."""
    ladders = [lad for lad in ladders if len(lad["heights"]) > 1]
    if not ladders:
        return ""
    lines = [
        "",
        "Height ladder, per condition family: the largest height whose success rate is at "
        "least 90 % (heights above a lower one below 90 % count too; the first such height "
        "is beside it), and successes / episodes (95 % Wilson interval) by height [cm]:",
        "",
        "| terrain | landing | feet | noise | max height at 90 % [cm] | first height below "
        "90 % [cm] | by height |",
        "|---|---|---|---|---|---|---|",
    ]
    for lad in ladders:
        by_height = "; ".join(
            f"{_cm(p['height_m'])}: {p['successes']}/{p['episodes']} "
            f"({100 * p['ci95_low']:.0f}–{100 * p['ci95_high']:.0f} %)"
            for p in lad["heights"]
        )
        lines.append(
            f"| {_label(lad)} | {_landing_label(lad)} | {lad['feet']} | {lad['noise']:g} "
            f"| {_cm(lad['max_height_at_90_m'])} | {_cm(lad['first_height_below_90_m'])} "
            f"| {by_height} |"
        )
    return "\n".join(lines) + "\n"


def _plot(
    entries: Sequence[Mapping[str, Any]],
    path: Path,
    ladders: Sequence[Mapping[str, Any]] = (),
) -> Path:
    """Success rate against step height with Wilson bars, a line per condition family.

    A panel per terrain (with its course and gait options), a line per landing, feet and
    noise; the legend gives each line's ``max_height_at_90_m``, a dashed line marks 90 %.
    """
    from matplotlib.figure import Figure  # no pyplot: no global backend to switch

    terrains = list(dict.fromkeys(_label(e) for e in entries)) or ["(no episodes)"]
    fig = Figure(figsize=(5.6 * len(terrains), 4.2), layout="constrained")
    axes = fig.subplots(1, len(terrains), squeeze=False)[0]
    for ax, terrain in zip(axes, terrains, strict=True):
        lines: dict[tuple, list[Mapping[str, Any]]] = {}
        for e in entries:
            if _label(e) == terrain and e["episodes"]:
                lines.setdefault((_landing_label(e), e["feet"], e["noise"]), []).append(e)
        heights = sorted({100 * e["height_m"] for group in lines.values() for e in group})
        gap = min((b - a for a, b in itertools.pairwise(heights)), default=1.0)
        best = {_line_key(lad): lad["max_height_at_90_m"] for lad in ladders}
        for i, ((landing, feet, noise), points) in enumerate(lines.items()):
            points = sorted(points, key=lambda e: e["height_m"])
            dodge = 0.04 * gap * (i - 0.5 * (len(lines) - 1))  # keep equal bars apart
            label = f"{landing} / {feet} / noise {noise:g}"
            key = (terrain, landing, feet, noise)
            if len(points) > 1 and key in best:
                height = best[key]
                label += (
                    " (below 90 % throughout)"
                    if height is None
                    else f" (max height at 90 %: {_cm(height)} cm)"
                )
            x = [100 * e["height_m"] + dodge for e in points]
            y = [e["success_rate"] for e in points]
            yerr = [
                [max(0.0, e["success_rate"] - e["ci95_low"]) for e in points],
                [max(0.0, e["ci95_high"] - e["success_rate"]) for e in points],
            ]
            ax.errorbar(
                x,
                y,
                yerr=yerr,
                marker="o",
                capsize=3,
                label=label,
            )
        if lines:
            ax.axhline(0.9, color="0.5", linestyle="--", linewidth=0.8)
        ax.set_title(terrain)
        ax.set_xlabel("step height [cm]")
        ax.set_ylabel("success rate (95 % Wilson interval)")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        if lines:
            ax.legend(fontsize=8, title="landing / feet / noise", title_fontsize=8)
    fig.savefig(path, dpi=110)
    return path


def write_report(
    out: Path,
    summary: Mapping[str, Any],
    entries: Sequence[Mapping[str, Any]],
    pairs: Sequence[Mapping[str, Any]],
    ladders: Sequence[Mapping[str, Any]] = (),
) -> None:
    """Write ``summary.json`` (``summary``), ``summary.md`` and the plot into ``out``.

    Args:
        out: The campaign's output folder.
        summary: The campaign's JSON-ready summary.
        entries: Its per-condition entries (:func:`biped.campaign.summarize`).
        pairs: Its paired comparisons (:func:`biped.campaign.paired_comparisons`).
        ladders: Its height ladders (:func:`biped.campaign.stats.height_ladders`).
    """
    (out / SUMMARY_JSON).write_text(json.dumps(summary, indent=2) + "\n")
    table = _markdown_table(entries) + _ladder_table(ladders) + _paired_table(pairs)
    (out / SUMMARY_MD).write_text(table)
    _plot(entries, out / PLOT_FILE, ladders)
