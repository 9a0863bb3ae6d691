"""biped.campaign.report: the summary's tables and labels."""

from __future__ import annotations

import math

from biped.campaign import (
    Condition,
    paired_comparisons,
)


def test_paired_comparisons_name_the_landing_options_between_landings_that_plan():
    """Between two landings that plan, a landing option that differs is named (the table
    shows a touchdown rate that is not limited as inf); between pi and off, off has no
    landing options, so the landing alone is."""
    from biped.campaign.report import _paired_table

    def rows(condition):
        return [{"key": condition.key(), **condition.fields(), "seed": 0, "success": True}]

    pi = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    unlimited = Condition("random-steps", 0.04, "pi", "pcfs", 0.0, touchdown_rate=math.inf)
    off = Condition("random-steps", 0.04, "off", "pcfs", 0.0)
    pairs = paired_comparisons(rows(pi) + rows(unlimited) + rows(off), [pi, unlimited, off])
    assert [p["differs"] for p in pairs] == [
        {"touchdown_rate_m_per_s": [0.1, None]},
        {"landing": ["pi", "off"]},
        {"landing": ["pi", "off"]},
    ]
    table = _paired_table(pairs[:1])
    assert "| touchdown_rate_m_per_s 0.1 | touchdown_rate_m_per_s inf | 1 | 1 |" in table
