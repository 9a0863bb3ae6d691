"""biped.campaign.stats: Wilson intervals, McNemar's exact test, summaries and pairs."""

from __future__ import annotations

import numpy as np
import pytest

from biped.campaign import (
    Z95,
    Condition,
    mcnemar_exact_p,
    paired_comparisons,
    summarize,
    wilson_interval,
)
from pcfs.errors import InvalidParameterError


def test_wilson_interval_hand_value():
    low, high = wilson_interval(8, 10, 1.96)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)


@pytest.mark.parametrize("successes, n", [(0, 1), (0, 20), (7, 20), (19, 20), (20, 20), (3, 7)])
def test_wilson_interval_is_the_score_test_inversion(successes, n):
    # Independent route: the bounds are the p where (phat - p)^2 = z^2 p (1 - p) / n.
    phat, z2 = successes / n, Z95**2
    roots = np.sort(np.roots([1 + z2 / n, -(2 * phat + z2 / n), phat**2]).real)
    low, high = wilson_interval(successes, n)
    assert low == pytest.approx(roots[0], abs=1e-9) and high == pytest.approx(roots[1], abs=1e-9)
    assert 0.0 <= low <= phat <= high <= 1.0


@pytest.mark.parametrize("successes, n", [(0, 0), (3, 2), (-1, 5)])
def test_wilson_interval_rejects_bad_counts(successes, n):
    with pytest.raises(InvalidParameterError):
        wilson_interval(successes, n)


def test_summary_entries():
    c = Condition("random-steps", 0.02, "pi", "pcfs", 0.0)
    rows = [
        {
            "key": c.key(),
            **c.fields(),
            "seed": s,
            "success": s < 8,
            "outcome": "crossed" if s < 8 else "fell",
            "cause": None if s < 8 else "fell",
            "metrics": {"peak_impact_N": float(s)},
        }
        for s in range(10)
    ]
    other = Condition("random-steps", 0.06, "pi", "pcfs", 0.0)
    assert summarize(iter(rows)) == summarize(rows)  # rows are read twice
    (entry, empty) = summarize(rows, [c, other])
    assert entry["episodes"] == 10 and entry["successes"] == 8 and entry["success_rate"] == 0.8
    assert (entry["ci95_low"], entry["ci95_high"]) == wilson_interval(8, 10)
    assert entry["median_peak_impact_N"] == 4.5
    assert entry["failure_causes"] == {"fell": 2}
    assert empty["episodes"] == 0 and empty["success_rate"] is None


@pytest.mark.parametrize(
    "only_a, only_b, p",
    [
        (0, 0, 1.0),  # no discordant seed
        (0, 5, 2 / 32),  # 2 P[X = 0], X ~ B(5, 1/2)
        (1, 9, 2 * (1 + 10) / 1024),  # 2 P[X <= 1], X ~ B(10, 1/2)
        (3, 3, 1.0),  # 2 * 42 / 64 > 1
        (4, 1, 2 * (1 + 5) / 32),
    ],
)
def test_mcnemar_exact_p_hand_values(only_a, only_b, p):
    """Hand values of the doubled binomial tail (the two-sided exact McNemar test)."""
    assert mcnemar_exact_p(only_a, only_b) == pytest.approx(p, abs=1e-15)


def test_mcnemar_exact_p_against_scipy():
    """Against scipy's two-sided exact binomial test at 1/2, an independent computation,
    up to 2000 discordant seeds (past 1024, where 2**n no longer fits a float)."""
    from scipy.stats import binomtest

    for n in range(1, 31):
        for k in range(n + 1):
            expected = binomtest(k, n, 0.5).pvalue
            assert mcnemar_exact_p(k, n - k) == pytest.approx(expected, abs=1e-12)
    for k, n in ((950, 2000), (1000, 2000), (480, 1030)):
        expected = binomtest(k, n, 0.5).pvalue
        assert mcnemar_exact_p(k, n - k) == pytest.approx(expected, rel=1e-9, abs=1e-300)
    assert mcnemar_exact_p(np.int64(4), np.int64(1)) == pytest.approx(12 / 32, abs=1e-15)


@pytest.mark.parametrize(
    "only_a, only_b, name, bad",
    [
        (-1, 2, "only_a", -1),
        (1.5, 2, "only_a", 1.5),
        (True, 2, "only_a", True),
        (2, -3, "only_b", -3),
    ],
)
def test_mcnemar_exact_p_names_the_bad_count(only_a, only_b, name, bad):
    with pytest.raises(InvalidParameterError) as info:
        mcnemar_exact_p(only_a, only_b)
    assert (info.value.name, info.value.value) == (name, bad)
    assert f"invalid {name}: {bad!r} (must be an integer >= 0)" == str(info.value)


def test_paired_comparisons_count_seed_by_seed():
    """Conditions on one course pair up over their common seeds; another course does not.

    pi crosses seeds 0-7, off seeds 2-3 and 8-9 (of 0-9): both 2, only pi 6, only off 2,
    neither 0; p = 2 P[X <= 2], X ~ B(8, 1/2) = 2 * 37 / 256. rigid walked seeds 0-4 only.
    """

    def rows(condition, seeds, crossed):
        return [
            {"key": condition.key(), **condition.fields(), "seed": s, "success": s in crossed}
            for s in seeds
        ]

    pi = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    off = Condition("random-steps", 0.04, "off", "pcfs", 0.0)
    rigid = Condition("random-steps", 0.04, "pi", "rigid", 0.0)
    other = Condition("random-steps", 0.02, "pi", "pcfs", 0.0)
    all_rows = (
        rows(pi, range(10), set(range(8)))
        + rows(off, range(10), {2, 3, 8, 9})
        + rows(rigid, range(5), {0})
        + rows(other, range(10), set(range(10)))
    )
    pairs = paired_comparisons(all_rows, [pi, off, rigid, other])
    assert [(p["a"], p["b"]) for p in pairs] == [
        (pi.key(), off.key()),
        (pi.key(), rigid.key()),
        (off.key(), rigid.key()),
    ]
    first = pairs[0]
    assert first["differs"] == {"landing": ["pi", "off"]}
    assert first["course"]["height_m"] == 0.04 and first["course"]["terrain"] == "random-steps"
    counts = (first["seeds"], first["both"], first["only_a"], first["only_b"], first["neither"])
    assert counts == (10, 2, 6, 2, 0)
    assert first["mcnemar_p"] == pytest.approx(2 * 37 / 256, abs=1e-15)
    second = pairs[1]  # pi against rigid, seeds 0-4: pi crosses all five, rigid seed 0
    assert second["differs"] == {"feet": ["pcfs", "rigid"]}
    counts = (second["seeds"], second["both"], second["only_a"], second["only_b"])
    assert counts == (5, 1, 4, 0) and second["neither"] == 0
    assert second["mcnemar_p"] == pytest.approx(2 / 16, abs=1e-15)
    third = pairs[2]  # off against rigid, seeds 0-4: off crosses 2, 3; rigid 0
    assert third["differs"] == {"landing": ["off", "pi"], "feet": ["pcfs", "rigid"]}
    counts = (third["seeds"], third["both"], third["only_a"], third["only_b"], third["neither"])
    assert counts == (5, 0, 2, 1, 2)
    # Without conditions, the rows' own (sorted) order: off before pi, pcfs before rigid.
    assert [(p["a"], p["b"]) for p in paired_comparisons(all_rows)] == [
        (off.key(), pi.key()),
        (off.key(), rigid.key()),
        (pi.key(), rigid.key()),
    ]
    # A generator works as well as a list.
    assert paired_comparisons(iter(all_rows), [pi, off, rigid, other]) == pairs


def test_paired_comparisons_need_the_same_course_and_common_seeds():
    """A different foothold length is another course (no pair); two conditions on one
    course with no seed in common make no pair; of a (key, seed) given twice the first
    row counts, as in the results file."""

    def row(condition, seed, success):
        return {"key": condition.key(), **condition.fields(), "seed": seed, "success": success}

    pi = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    longer = Condition("random-steps", 0.04, "off", "pcfs", 0.0, run=0.35)
    off = Condition("random-steps", 0.04, "off", "pcfs", 0.0)
    rows = [row(pi, 0, True), row(longer, 0, False), row(off, 1, False)]
    assert paired_comparisons(rows, [pi, longer, off]) == []
    rows += [row(off, 0, False), row(off, 0, True)]  # the second row of (off, 0) is ignored
    ((pair,),) = [paired_comparisons(rows, [pi, longer, off])]
    assert (pair["b"], pair["seeds"], pair["only_a"], pair["only_b"]) == (off.key(), 1, 1, 0)
