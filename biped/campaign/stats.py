"""Statistics of a campaign's rows: success rates and paired comparisons (scipy.stats).

Per condition, the success rate with its Wilson score interval, the median peak impact and
the failure causes (:func:`summarize`); per pair of conditions on the same course, seed by
seed, McNemar's exact test on the seeds only one of them crossed
(:func:`paired_comparisons`).
"""

from __future__ import annotations

import itertools
import numbers
import statistics
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from biped.campaign.grid import COURSE_FIELDS, Condition, sort_key
from pcfs.errors import InvalidParameterError, check_finite

__all__ = [
    "LADDER_THRESHOLD",
    "Z95",
    "height_ladders",
    "mcnemar_exact_p",
    "paired_comparisons",
    "summarize",
    "wilson_interval",
]

#: z of a two-sided 95 % normal interval [-].
Z95 = 1.959964
#: The success rate a height ladder's ``max_height_at_90_m`` asks for [-].
LADDER_THRESHOLD = 0.9
#: The fields of a summary entry that are not a condition family's: its height and figures.
_NOT_FAMILY_FIELDS = frozenset(
    {"height_m", "episodes", "successes", "success_rate", "ci95_low", "ci95_high"}
    | {"median_peak_impact_N", "failure_causes"}
)
#: The summary fields of a ladder's heights.
_LADDER_POINT_FIELDS = (
    *("height_m", "episodes", "successes", "success_rate", "ci95_low", "ci95_high"),
    "median_peak_impact_N",
)


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a success probability from ``successes`` out of ``n``.

    :func:`scipy.stats.binomtest`'s ``proportion_ci(method="wilson")`` at the two-sided
    confidence level of ``z``; exactly 0 (1) at the lower (upper) end when no (every) trial
    succeeded.

    Args:
        successes: Number of successes, ``0 <= successes <= n``.
        n: Number of trials, ``>= 1``.
        z: Normal quantile (1.959964 for 95 %) [-].

    Raises:
        InvalidParameterError: On ``n < 1``, ``successes`` outside ``[0, n]`` or ``z <= 0``.
    """
    from scipy.stats import binomtest, norm

    if n < 1:
        raise InvalidParameterError("trials n", n, ">= 1")
    if not 0 <= successes <= n:
        raise InvalidParameterError("successes", successes, f"in [0, {n}]")
    z = check_finite("z", z)
    if z <= 0.0:
        raise InvalidParameterError("z", z, "> 0")
    confidence = 1.0 - 2.0 * float(norm.sf(z))  # the two-sided level whose quantile is z
    interval = binomtest(int(successes), int(n)).proportion_ci(confidence, method="wilson")
    return max(0.0, float(interval.low)), min(1.0, float(interval.high))


def _condition_entry(condition: Condition, rows: list[dict[str, Any]]) -> dict[str, object]:
    n = len(rows)
    successes = sum(bool(r["success"]) for r in rows)
    low, high = wilson_interval(successes, n) if n else (None, None)
    impacts = [
        r["metrics"]["peak_impact_N"]
        for r in rows
        if isinstance(r.get("metrics"), dict)
        and isinstance(r["metrics"].get("peak_impact_N"), int | float)
    ]
    causes: dict[str, int] = {}
    for r in rows:
        if not r["success"]:
            cause = r.get("cause") or r.get("outcome") or "unknown"
            causes[cause] = causes.get(cause, 0) + 1
    return {
        **condition.fields(),
        "episodes": n,
        "successes": successes,
        "success_rate": successes / n if n else None,
        "ci95_low": low,
        "ci95_high": high,
        "median_peak_impact_N": float(statistics.median(impacts)) if impacts else None,
        "failure_causes": dict(sorted(causes.items())),
    }


def summarize(
    rows: Iterable[Mapping[str, Any]], conditions: Sequence[Condition] = ()
) -> list[dict[str, object]]:
    """One summary entry per condition: ``conditions`` in order, then any other in ``rows``.

    Each entry holds the condition fields, ``episodes``, ``successes``, ``success_rate``,
    ``ci95_low``/``ci95_high`` (Wilson, z = :data:`Z95`), ``median_peak_impact_N`` and
    ``failure_causes`` (cause -> count). A condition without rows has ``None`` rates.
    """
    rows = list(rows)  # read twice
    by_key: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_key.setdefault(row["key"], []).append(dict(row))
    return [
        _condition_entry(condition, by_key.get(key, []))
        for key, condition in _ordered_conditions(rows, conditions).items()
    ]


def _ordered_conditions(
    rows: Iterable[Mapping[str, Any]], conditions: Sequence[Condition]
) -> dict[str, Condition]:
    """Key -> condition: ``conditions`` in order, then those only in ``rows``, sorted."""
    found: dict[str, Condition] = {}
    for row in rows:
        found.setdefault(row["key"], Condition.from_fields(row))
    order = list(dict.fromkeys(c.key() for c in conditions))
    named = {c.key(): c for c in conditions}
    extra = sorted(set(found) - set(order), key=lambda k: sort_key(found[k]))
    return {key: named.get(key) or found[key] for key in order + extra}


def mcnemar_exact_p(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value of two conditions walked on the same seeds.

    Only the discordant seeds count, those one condition crossed and the other did not.
    If both conditions succeed equally often, each of the ``n = only_a + only_b``
    discordant seeds is ``a``'s with probability 1/2: the p-value is
    :func:`scipy.stats.binomtest`'s two-sided one of ``only_a`` out of ``n`` at 1/2.

    Args:
        only_a: Seeds that ``a`` crossed and ``b`` did not (an integer >= 0).
        only_b: Seeds that ``b`` crossed and ``a`` did not (an integer >= 0).

    Returns:
        The p-value, in [0, 1]; 1 when no seed is discordant.

    Raises:
        InvalidParameterError: On a count that is not an integer >= 0.
    """
    from scipy.stats import binomtest

    for name, value in (("only_a", only_a), ("only_b", only_b)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
            raise InvalidParameterError(name, value, "an integer >= 0")
    only_a, only_b = int(only_a), int(only_b)
    n = only_a + only_b
    if n == 0:
        return 1.0
    return float(binomtest(only_a, n, 0.5).pvalue)


def paired_comparisons(
    rows: Iterable[Mapping[str, Any]], conditions: Sequence[Condition] = ()
) -> list[dict[str, object]]:
    """Each pair of conditions on the same course, over the seeds both walked.

    A seed's terrain depends on the course (:data:`COURSE_FIELDS`) and the seed only, so two
    conditions on one course meet the same ground seed by seed, and which seeds each
    crossed is a paired comparison: an episode's outcome is chaotic, and the seeds that
    two conditions fail on are often different ones, so their success rates alone say
    little about which is better. Every pair on a course is listed, with no correction
    for the number of pairs.

    Args:
        rows: Results rows (``key``, ``seed``, ``success`` and the condition fields); of a
            (key, seed) given twice the first counts, as in the results file.
        conditions: Conditions to take first, in this order (:func:`summarize`'s); those
            only in ``rows`` follow, sorted.

    Returns:
        One entry per pair ``(a, b)``, ``a`` first in that order, with at least one seed
        in common: ``a`` and ``b`` (the condition keys), ``course`` (the course fields),
        ``differs`` (``{field: [a's value, b's value]}``), ``seeds`` (in common), ``both``,
        ``only_a``, ``only_b``, ``neither`` (seeds crossed by both, by ``a`` alone, by
        ``b`` alone, by neither) and ``mcnemar_p`` (:func:`mcnemar_exact_p`).
    """
    rows = list(rows)
    outcomes: dict[str, dict[int, bool]] = {}
    for row in rows:
        outcomes.setdefault(row["key"], {}).setdefault(int(row["seed"]), bool(row["success"]))
    ordered = [(key, c.fields()) for key, c in _ordered_conditions(rows, conditions).items()]
    pairs = []
    for (key_a, a), (key_b, b) in itertools.combinations(ordered, 2):
        if any(a[name] != b[name] for name in COURSE_FIELDS):
            continue
        seen_a, seen_b = outcomes.get(key_a, {}), outcomes.get(key_b, {})
        seeds = sorted(seen_a.keys() & seen_b.keys())
        if not seeds:
            continue
        both = sum(seen_a[s] and seen_b[s] for s in seeds)
        only_a = sum(seen_a[s] and not seen_b[s] for s in seeds)
        only_b = sum(seen_b[s] and not seen_a[s] for s in seeds)
        pairs.append(
            {
                "a": key_a,
                "b": key_b,
                "course": {name: a[name] for name in COURSE_FIELDS},
                "differs": _differs(a, b),
                "seeds": len(seeds),
                "both": both,
                "only_a": only_a,
                "only_b": only_b,
                "neither": len(seeds) - both - only_a - only_b,
                "mcnemar_p": mcnemar_exact_p(only_a, only_b),
            }
        )
    return pairs


#: Condition fields of the landing options, which a landing that plans has and off has not.
_LANDING_OPTION_FIELDS = ("stance_reference", "touchdown_rate_m_per_s", "contact_force_N")


def _differs(a: Mapping[str, Any], b: Mapping[str, Any]) -> dict[str, list]:
    """The fields in which two conditions differ, ``{field: [a's, b's]}``.

    Between a landing that plans and ``off``, the landing alone (off has no landing options).
    """
    one_off = (a["landing"] == "off") != (b["landing"] == "off")
    return {
        name: [a[name], b[name]]
        for name in a
        if a[name] != b[name] and not (one_off and name in _LANDING_OPTION_FIELDS)
    }


def height_ladders(
    entries: Iterable[Mapping[str, Any]], threshold: float = LADDER_THRESHOLD
) -> list[dict[str, object]]:
    """Per condition family, success against step height and the largest height it handles.

    A family is the conditions equal in every field but ``height_m`` (terrain and its
    course options, landing, feet, noise, CoM observer, gait). Of its heights with
    episodes, ``max_height_at_90_m`` is the largest whose success rate (the point
    estimate, successes / episodes) is at least ``threshold``, whatever the heights below
    it did; ``first_height_below_90_m``, the smallest whose rate is below it, says whether
    a lower height failed (None: none did). Either is None where no height qualifies.

    Args:
        entries: Summary entries (:func:`summarize`'s), in order: the families are listed
            in the order of their first entry.
        threshold: The success rate asked for, in (0, 1] [-].

    Returns:
        One entry per family: its fields (the condition fields but ``height_m``),
        ``threshold``, ``max_height_at_90_m``, ``first_height_below_90_m`` and ``heights``
        (ascending: ``height_m``, ``episodes``, ``successes``, ``success_rate``,
        ``ci95_low``, ``ci95_high`` (Wilson 95 %), ``median_peak_impact_N``).

    Raises:
        InvalidParameterError: ``threshold`` outside (0, 1].
    """
    threshold = check_finite("threshold", threshold)
    if not 0.0 < threshold <= 1.0:
        raise InvalidParameterError("threshold", threshold, "in (0, 1]")
    families: dict[tuple, dict[str, Any]] = {}
    points: dict[tuple, list[dict[str, Any]]] = {}
    for entry in entries:
        if not entry.get("episodes"):
            continue
        family = {k: v for k, v in entry.items() if k not in _NOT_FAMILY_FIELDS}
        key = tuple(sorted((k, repr(v)) for k, v in family.items()))
        families.setdefault(key, family)
        points.setdefault(key, []).append({name: entry[name] for name in _LADDER_POINT_FIELDS})
    ladders = []
    for key, family in families.items():
        heights = sorted(points[key], key=lambda p: p["height_m"])
        passed = [p["height_m"] for p in heights if p["success_rate"] >= threshold]
        failed = [p["height_m"] for p in heights if p["success_rate"] < threshold]
        ladders.append(
            {
                **family,
                "threshold": threshold,
                "max_height_at_90_m": max(passed) if passed else None,
                "first_height_below_90_m": min(failed) if failed else None,
                "heights": heights,
            }
        )
    return ladders
