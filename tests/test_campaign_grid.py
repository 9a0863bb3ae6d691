"""biped.campaign.grid: conditions, their keys and fields (old results files resume)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest
from campaign_doubles import (
    DEFAULT_OFF_KEY,
    DEFAULT_PI_KEY,
    LEGACY_ROW,
)

from biped.campaign import (
    CampaignSpec,
    Condition,
)
from biped.campaign.report import _label as condition_label
from biped.campaign.report import _landing_label as landing_label
from pcfs.errors import InvalidParameterError


def test_grid_and_keys():
    spec = CampaignSpec(
        heights=(0.01, 0.02), episodes=3, landings=("pi", "off"), feet=("pcfs", "rigid")
    )
    conditions = spec.conditions()
    assert len(conditions) == 8 and len(spec.tasks()) == 24
    assert len({c.key() for c in conditions}) == 8
    c = conditions[0]
    assert Condition.from_fields(json.loads(json.dumps(c.fields()))).key() == c.key()


def test_run_keys_and_conditions():
    """A campaign without ``run`` keeps the keys of the results files written before runs
    were an option (so they resume), and a row written then reads as the condition it ran
    (the defaults of its time, :data:`biped.campaign.KEYLESS`); a ``run`` goes to the terrains
    that have one."""
    plain = "terrain=random-steps;height_m=0.04;landing=pi;feet=pcfs;noise=0.0"
    old = Condition(
        "random-steps", 0.04, "pi", "pcfs", 0.0, stance_reference=False, touchdown_rate=math.inf
    )
    old = replace(old, foot_rise_ratio=0.2, contact_force=60.0)
    assert old.key() == plain
    assert Condition.from_fields(LEGACY_ROW) == old  # a row written without run_m
    default = Condition("random-steps", 0.04, "pi", "pcfs", 0.0)
    assert default.key() == plain + DEFAULT_PI_KEY
    assert Condition.from_fields(json.loads(json.dumps(default.fields()))) == default
    spec = CampaignSpec(
        heights=(0.04,), terrains=("flat", "random-steps"), run=0.35, com_observers=("kinematic",)
    )
    flat, field = spec.conditions()
    assert flat.run is None and field.run == 0.35
    assert field.key() == plain + ";run_m=0.35" + DEFAULT_PI_KEY
    assert Condition.from_fields(json.loads(json.dumps(field.fields()))) == field
    spec = CampaignSpec(heights=(0.02,), terrains=("stairs", "flat"), run=0.4, count=3)
    stairs, flat = spec.conditions()
    assert (stairs.run, stairs.count, flat.run, flat.count) == (0.4, 3, None, None)
    assert stairs.key().endswith(";run_m=0.4;stairs_count=3;com_observer=zmp" + DEFAULT_PI_KEY)
    assert Condition.from_fields(json.loads(json.dumps(stairs.fields()))) == stairs


def test_combined_terrains_are_conditions():
    """A combination is a terrain of the grid: ``run`` and ``count`` go to it when one of
    its parts has them, and its key names it."""
    spec = CampaignSpec(
        heights=(0.03,), terrains=("step-up+stairs", "step-up+step-down"), run=0.4, count=2
    )
    stairs, steps = spec.conditions()
    assert (stairs.run, stairs.count, steps.run, steps.count) == (0.4, 2, None, None)
    assert stairs.key().startswith("terrain=step-up+stairs;height_m=0.03;")
    assert Condition.from_fields(json.loads(json.dumps(stairs.fields()))) == stairs


def test_gap_and_stance_reference_keys_and_conditions():
    """``gap`` goes to the combinations and ``stance_reference`` (on by default) to the
    landings that plan (``off`` stays the walk without landing control); a condition
    without the stance reference has the key of the results files written before it was
    the default, and a row written before it was an option reads as without it."""
    spec = CampaignSpec(
        heights=(0.04,),
        terrains=("step-up+step-down", "random-steps"),
        landings=("pi", "off"),
        gap=0.5,
        com_observers=("kinematic",),
    )
    combo_pi, combo_off, field_pi, field_off = spec.conditions()
    assert (combo_pi.gap, combo_off.gap, field_pi.gap, field_off.gap) == (0.5, 0.5, None, None)
    assert [c.stance_reference for c in spec.conditions()] == [True, False, True, False]
    plain = "height_m=0.04;landing={};feet=pcfs;noise=0.0"
    assert combo_pi.key() == (
        "terrain=step-up+step-down;" + plain.format("pi") + ";gap_m=0.5" + DEFAULT_PI_KEY
    )
    assert combo_off.key() == (
        "terrain=step-up+step-down;" + plain.format("off") + ";gap_m=0.5" + DEFAULT_OFF_KEY
    )
    assert field_pi.key() == "terrain=random-steps;" + plain.format("pi") + DEFAULT_PI_KEY
    assert field_off.key() == "terrain=random-steps;" + plain.format("off") + DEFAULT_OFF_KEY
    for c in spec.conditions():
        assert Condition.from_fields(json.loads(json.dumps(c.fields()))) == c
    without = CampaignSpec(heights=(0.04,), stance_reference=False).conditions()[0]
    assert without.stance_reference is False and "stance" not in without.key()
    assert Condition.from_fields(json.loads(json.dumps(without.fields()))) == without
    legacy = Condition.from_fields(LEGACY_ROW)  # written before the options
    assert (legacy.gap, legacy.stance_reference) == (None, False)
    assert landing_label(without.fields()) == "pi, no stance reference"
    assert landing_label(field_pi.fields()) == "pi"  # the defaults are not named


def test_touchdown_rate_keys_and_conditions():
    """``touchdown_rate`` goes to the landings that plan (0.1 m/s by default), in the key and
    the fields; inf is no limit (the key of the results files written before it was the
    default, the fields' null); ``off`` has none."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), touchdown_rate=0.2)
    pi, off = spec.conditions()
    assert (pi.touchdown_rate, off.touchdown_rate) == (0.2, math.inf)
    assert ";touchdown_rate_m_per_s=0.2" in pi.key() and "touchdown" not in off.key()
    assert Condition.from_fields(json.loads(json.dumps(pi.fields()))) == pi
    assert landing_label(pi.fields()) == "pi + touchdown rate 0.2 m/s"
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.touchdown_rate == 0.1  # walking.landing.DEFAULT_TOUCHDOWN_RATE
    (unlimited,) = CampaignSpec(heights=(0.04,), touchdown_rate=math.inf).conditions()
    assert unlimited.touchdown_rate == math.inf and "touchdown" not in unlimited.key()
    assert unlimited.fields()["touchdown_rate_m_per_s"] is None
    assert Condition.from_fields(json.loads(json.dumps(unlimited.fields()))) == unlimited
    assert landing_label(unlimited.fields()) == "pi, no touchdown rate"


def test_contact_force_keys_and_conditions():
    """``contact_force`` goes to the landings that plan, in the key and the fields; 60 N (the
    default before the defaults revision) keeps the old key, and an old row's null reads as
    60 N; ``off`` has none."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), contact_force=60)
    pi, off = spec.conditions()
    assert (pi.contact_force, off.contact_force) == (60.0, None)
    assert "contact" not in pi.key() and "contact" not in off.key()
    assert Condition.from_fields(json.loads(json.dumps(pi.fields()))) == pi
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.contact_force == 50.0 and default.key().endswith(";contact_force_N=50.0")
    (given,) = CampaignSpec(heights=(0.04,), contact_force=50.0).conditions()
    assert given == default  # LandingParams' default given is the default
    assert Condition.from_fields(LEGACY_ROW).contact_force == 60.0
    assert landing_label(pi.fields()) == "pi + contact force 60 N"
    assert landing_label(default.fields()) == "pi"


def test_foot_rise_ratio_keys_and_conditions():
    """``foot_rise_ratio`` goes to every walk, ``off``'s too (the same gait on both sides of
    the comparison), in the key and the fields; 0.2 (placo's, the default before the
    defaults revision) keeps the old key, and an old row's null reads as 0.2."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), foot_rise_ratio=0.2)
    pi, off = spec.conditions()
    assert (pi.foot_rise_ratio, off.foot_rise_ratio) == (0.2, 0.2)
    assert "rise" not in pi.key() and "rise" not in off.key()
    assert Condition.from_fields(json.loads(json.dumps(off.fields()))) == off
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.foot_rise_ratio == 0.0 and ";foot_rise_ratio=0.0" in default.key()
    (given,) = CampaignSpec(heights=(0.04,), foot_rise_ratio=0).conditions()
    assert given == default  # the default given is the default
    assert Condition.from_fields(LEGACY_ROW).foot_rise_ratio == 0.2
    assert isinstance(spec.foot_rise_ratio, float)
    assert condition_label(pi.fields()) == "random-steps, foot rise ratio 0.2"


def test_single_support_keys_and_conditions():
    """``single_support`` goes to every walk, ``off``'s too, in the key, the fields and the
    walk's gait; without it (or with the gait's 0.4 s) the old key."""
    spec = CampaignSpec(heights=(0.04,), landings=("pi", "off"), single_support=0.35)
    pi, off = spec.conditions()
    assert (pi.single_support, off.single_support) == (0.35, 0.35)
    assert pi.key().endswith(";single_support_s=0.35") and off.key().endswith("_s=0.35")
    assert Condition.from_fields(json.loads(json.dumps(off.fields()))) == off
    assert off.gait().single_support_duration == 0.35 and off.gait().foot_rise_ratio == 0.0
    (default,) = CampaignSpec(heights=(0.04,)).conditions()
    assert default.single_support == 0.4 and "single" not in default.key()
    assert default.gait().single_support_duration == 0.4  # GaitParams' default
    (given,) = CampaignSpec(heights=(0.04,), single_support=0.4).conditions()
    assert given == default  # the default given keeps the default's key
    assert Condition.from_fields(LEGACY_ROW).single_support == 0.4
    both = Condition("flat", 0.0, "pi", "pcfs", 0.0, foot_rise_ratio=0.0, single_support=0.3)
    assert (both.gait().foot_rise_ratio, both.gait().single_support_duration) == (0.0, 0.3)
    assert condition_label(pi.fields()) == "random-steps, single support 0.35 s"


def test_com_observer_keys_and_conditions():
    """The kinematic CoM keeps the old key; the observer is a grid dimension, innermost."""
    spec = CampaignSpec(heights=(0.04,), com_observers=("kinematic", "zmp"))
    kinematic, zmp = spec.conditions()
    plain = "terrain=random-steps;height_m=0.04;landing=pi;feet=pcfs;noise=0.0"
    assert kinematic.key() == plain + DEFAULT_PI_KEY
    assert zmp.key() == plain + ";com_observer=zmp" + DEFAULT_PI_KEY
    assert Condition.from_fields(json.loads(json.dumps(zmp.fields()))) == zmp
    legacy = Condition.from_fields(LEGACY_ROW)  # written before the option
    assert legacy.com_observer == "kinematic" and legacy.key() == plain
    with pytest.raises(InvalidParameterError, match="CoM observer: 'imu'"):
        CampaignSpec(heights=(0.04,), com_observers=("imu",))
    # Without com_observers, each feet's default: zmp on PCFS feet, kinematic on rigid.
    pcfs, rigid = CampaignSpec(heights=(0.04,), feet=("pcfs", "rigid")).conditions()
    assert (pcfs.com_observer, rigid.com_observer) == ("zmp", "kinematic")
    assert pcfs.key() == zmp.key()
    assert rigid.key() == kinematic.key().replace("feet=pcfs", "feet=rigid")


def test_choices_match_the_walking_stack():
    """The campaign's choices are the landing modes and feet that ``biped walk`` knows."""
    from biped.campaign import FEET, LANDINGS
    from biped.model import FEET as MODEL_FEET
    from walking.landing import LANDING_MODES

    assert set(LANDINGS) == set(LANDING_MODES) and set(FEET) == set(MODEL_FEET)
