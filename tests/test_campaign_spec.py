"""biped.campaign.spec: the campaign's grid refuses bad values, naming them."""

from __future__ import annotations

import pytest

from biped.campaign import (
    CampaignSpec,
)
from pcfs.errors import InvalidParameterError


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"single_support": 0.0}, "single_support_duration: 0.0 (must be > 0)"),
        ({"single_support": float("inf")}, "single_support_duration: inf"),
        ({"foot_rise_ratio": 1.0}, "foot_rise_ratio: 1.0 (must be in [0, 1))"),
        ({"foot_rise_ratio": "0.1"}, "foot_rise_ratio: '0.1'"),
        ({"touchdown_rate": 0.0}, "touchdown_rate [m/s]: 0.0 (must be > 0 (inf: not limited))"),
        ({"touchdown_rate": float("nan")}, "touchdown_rate [m/s]: nan"),
        ({"touchdown_rate": 0.1, "landings": ("off",)}, "touchdown_rate [m/s]: 0.1"),
        ({"contact_force": 0.0}, "contact_force: 0.0 (must be > 0)"),
        ({"contact_force": 15.0}, "contact_force [N]: 15.0 (must be > converge_tolerance (20 N))"),
        (
            {"contact_force": 50.0, "landings": ("off",)},
            "contact_force [N]: 50.0 (must be left out",
        ),
        ({"gap": 0.5}, "gap [m]: 0.5 (must be left out: only combined terrains"),
        ({"gap": -1.0, "terrains": ("step-up+stairs",)}, "gap [m]: -1.0 (must be in [0, 10])"),
        ({"gap": float("nan"), "terrains": ("step-up+stairs",)}, "gap [m]: nan"),
        ({"stance_reference": True, "landings": ("off",)}, "stance_reference: True"),
        ({"stance_reference": 1}, "stance_reference: 1"),
    ],
)
def test_gap_and_stance_reference_refused(kwargs, fragment):
    with pytest.raises(InvalidParameterError) as info:
        CampaignSpec(heights=(0.04,), **kwargs)
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"heights": (0.01, -0.02)}, "-0.02"),
        ({"heights": (float("nan"),)}, "nan"),
        ({"heights": ()}, "step height"),
        ({"heights": (0.01,), "episodes": 0}, "episodes"),
        ({"heights": (0.01,), "landings": ("pi", "magic")}, "magic"),
        ({"heights": (0.01,), "feet": ("wheels",)}, "wheels"),
        ({"heights": (0.01,), "terrains": ("lava",)}, "lava"),
        ({"heights": (0.01, 0.01)}, "distinct"),
        ({"heights": (0.01,), "duration": 0.0}, "duration"),
        ({"heights": (0.01,), "duration": 1e5}, r"100000.0 \(must be in \(0, 3600\]\)"),
        ({"heights": (0.01, 1.5)}, "1.5"),
        ({"heights": (0.01,), "run": 0.01}, "0.01"),
        ({"heights": (0.01,), "run": float("inf")}, "inf"),
        ({"heights": (0.01,), "terrains": ("flat", "step-up"), "run": 0.3}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("random-steps",), "count": 3}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("stairs",), "count": 0}, "stairs count: 0"),
        ({"heights": (0.01,), "terrains": ("step-up+lava",)}, "'lava'"),
        ({"heights": (0.01,), "terrains": ("step-up+step-down",), "run": 0.3}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("step-up+slope",), "count": 2}, "only stairs"),
        ({"heights": (0.01,), "terrains": ("step-up+stairs",) * 2}, "distinct"),
    ],
)
def test_spec_names_the_bad_value(kwargs, fragment):
    with pytest.raises(InvalidParameterError, match=fragment):
        CampaignSpec(**kwargs)
