"""The felt ground (:mod:`walking.felt_ground`): toes felt, re-felt, forgotten, re-landed.

The numbers are hand-made toe loads and odometry heights of one foot (the right); each
test's docstring derives its expected heights, and the seeds it names are the episodes
whose misses each rule was written against (the campaign's 4 cm ``random-steps``
fields: ``biped walk --terrain random-steps --height 0.04 --seed N``). Heights in
metres, compared to 1e-12 m: the expected values are sums and load-weighted means of a
few millimetres, exact to rounding.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pcfs.errors import InvalidParameterError
from walking.felt_ground import FeltGround, _foot_offset, _weighted_height, loaded_toes
from walking.landing import LandingParams


def _ground(params: LandingParams = LandingParams()) -> FeltGround:
    """A felt ground of two four-toed feet, 5 ms control period, nothing felt yet."""
    return FeltGround(params, 0.005, ("left", "right"), 4)


def _stance_estimate(forces, z):
    """A stand-in estimate of the right foot: toe loads [N], contact heights [m]."""
    contacts = np.zeros((4, 3))
    contacts[:, 2] = z
    forces = np.asarray(forces, dtype=float)
    foot = SimpleNamespace(forces=forces, load=float(forces.sum()))
    return SimpleNamespace(feet={"right": foot}, contacts={"right": contacts})


@pytest.fixture
def ground() -> FeltGround:
    """Each test's own felt ground (default landing parameters)."""
    return _ground()


def test_foot_offset_by_hand():
    """Offsets of four toes +9, +9.5, -3 and -1 mm, the last offset -2.5 mm, tolerance
    3 mm: the lowest group is the toes within 3 mm of the lowest (-3 mm), that is -3 and
    -1 mm; of those, the nearest to -2.5 mm is -3 mm (0.5 mm away, against 1.5 mm). With
    the last at 0 mm it is -1 mm. A lone toe 5 mm above the last with ``keep_last``: no
    two toes agree and all are above the last by more than 3 mm, so the last is kept;
    without it, the toe's own offset."""
    offsets = np.array([0.009, 0.0095, -0.003, -0.001])
    assert _foot_offset(offsets, -0.0025, 0.003) == -0.003
    assert _foot_offset(offsets, 0.0, 0.003) == -0.001
    lone = np.array([0.005])
    assert _foot_offset(lone, 0.0, 0.003, keep_last=True) == 0.0
    assert _foot_offset(lone, 0.0, 0.003) == 0.005
    # Two toes that agree (1 mm apart) 5 mm above the last: they are not all alone, so
    # the lowest group's nearest (+5 mm) is kept, not the last.
    pair = np.array([0.005, 0.006])
    assert _foot_offset(pair, 0.0, 0.003, keep_last=True) == 0.005


def test_weighted_height_by_hand():
    """Heights 10, 20 and 40 mm under loads 100, 300 and 0 N, the third masked out:
    (100 * 10 + 300 * 20) / 400 = 17.5 mm. A NaN height drops out as the mask does; under
    two toes there is no height. A zero load counts with a weight of 1e-6 N."""
    heights = np.array([0.010, 0.020, 0.040, np.nan])
    forces = np.array([100.0, 300.0, 0.0, 50.0])
    mask = np.array([True, True, False, True])
    assert _weighted_height(heights, forces, mask) == pytest.approx(0.0175, abs=1e-12)
    assert _weighted_height(heights, forces, np.array([True, False, False, True])) is None
    zero = np.array([0.0, 0.0, 1.0, 0.0])
    both = np.array([True, True, False, False])
    assert _weighted_height(heights, zero, both) == pytest.approx(0.015, abs=1e-12)


def test_start_feels_every_toe_where_it_stands(ground):
    """Standing: each toe is felt at its odometry height, each foot's felt height is the
    load-weighted mean of its toes over 10 N (source: (100 * 0.010 + 300 * 0.020) / 400
    = 0.0175 m for the right foot), and the toes' mean where under two bear (left foot,
    one toe over 10 N: (0 + 0.004 + 0.008 + 0.012) / 4 = 0.006 m)."""
    right = _stance_estimate([100.0, 300.0, 5.0, 0.0], [0.010, 0.020, 0.030, 0.040])
    left = _stance_estimate([50.0, 0.0, 0.0, 0.0], [0.0, 0.004, 0.008, 0.012])
    estimate = SimpleNamespace(
        feet={"left": left.feet["right"], "right": right.feet["right"]},
        contacts={"left": left.contacts["right"], "right": right.contacts["right"]},
    )
    heights = ground.start(estimate)
    assert heights["right"] == pytest.approx(0.0175, abs=1e-12)
    assert heights["left"] == pytest.approx(0.006, abs=1e-12)
    assert ground.felt == heights
    np.testing.assert_array_equal(ground.felt_toes["right"], [0.010, 0.020, 0.030, 0.040])
    np.testing.assert_array_equal(loaded_toes(estimate, "right"), [True, True, False, False])


def test_a_landing_is_felt_where_the_two_loads_are_closest(ground):
    """In double support the landing foot's bearing toes are felt at their odometry
    height plus the stance foot's correction (-6 mm): 0.036 - 0.006 = 0.030 m; a later
    snapshot with the loads further apart (|300 - 500| = 200 N against 100 N) leaves the
    candidate, one with them closer (0 N) replaces it. The landed foot's felt height is
    the candidate's load-weighted mean, and as it becomes a support foot its toes are
    the candidate's, its offset the correction they were felt with."""

    def snapshot(z, land_load, stance_load):
        forces = np.full(4, land_load / 4)
        return SimpleNamespace(
            feet={
                "right": SimpleNamespace(forces=forces, load=land_load),
                "left": SimpleNamespace(forces=np.full(4, stance_load / 4), load=stance_load),
            },
            contacts={"right": np.column_stack([np.zeros((4, 2)), np.full(4, z)])},
            load=lambda side: {"right": land_load, "left": stance_load}[side],
        )

    ground.feel_landing(snapshot(0.036, 200.0, 300.0), "right", "left", -0.006)
    np.testing.assert_allclose(ground.candidate, [0.030] * 4, atol=1e-12)
    assert ground.candidate_imbalance == 100.0
    ground.feel_landing(snapshot(0.040, 300.0, 500.0), "right", "left", -0.006)
    np.testing.assert_allclose(ground.candidate, [0.030] * 4, atol=1e-12)
    ground.feel_landing(snapshot(0.037, 400.0, 400.0), "right", "left", -0.007)
    np.testing.assert_allclose(ground.candidate, [0.030] * 4, atol=1e-12)
    assert ground.candidate_height() == pytest.approx(0.030, abs=1e-12)
    height, toes = ground.landed(snapshot(0.037, 400.0, 400.0), "right")
    assert height == pytest.approx(0.030, abs=1e-12)
    ground.stand_on_landing("right", height)
    assert ground.toe_offset["right"] == -0.007
    np.testing.assert_array_equal(ground.felt_toes["right"], toes)
    ground.clear_candidate()
    assert ground.candidate is None and ground.candidate_height() is None


def test_toes_that_bear_after_landing_are_felt_through_the_felt_ones(ground):
    """A foot landed on its rear toes (felt 0.024 m, odometry 0.030 m: correction -6 mm)
    rolls onto its front toes (odometry 0.050 m): they are felt at 0.044 m, and the foot's
    felt height becomes the load-weighted mean of its four toes."""
    ground.felt_toes["right"] = np.array([np.nan, np.nan, 0.024, 0.024])
    forces = [100.0, 100.0, 300.0, 300.0]
    ground.feel_support_toes(_stance_estimate(forces, [0.050, 0.050, 0.030, 0.030]), "right")
    np.testing.assert_allclose(ground.felt_toes["right"], [0.044, 0.044, 0.024, 0.024], atol=1e-12)
    expected = (2 * 100.0 * 0.044 + 2 * 300.0 * 0.024) / 800.0
    assert ground.felt["right"] == pytest.approx(expected, abs=1e-12)


def test_odometry_correction_is_the_load_weighted_felt_minus_estimated_height(ground):
    """Toes felt at 0.024 m, estimated at 0.030 m (100 N) and 0.026 m (300 N): the
    correction is (100 * -6 mm + 300 * -2 mm) / 400 N = -3 mm. A loaded toe not yet felt
    (0.040 m) and an unloaded one do not count; with no loaded toe felt there is none."""
    ground.felt_toes["right"] = np.array([0.024, 0.024, np.nan, 0.024])
    estimate = _stance_estimate([100.0, 300.0, 200.0, 0.0], [0.030, 0.026, 0.040, 0.010])
    assert ground.odometry_correction(estimate, "right") == pytest.approx(-0.003, abs=1e-12)
    ground.felt_toes["right"] = np.full(4, np.nan)
    assert ground.odometry_correction(estimate, "right") is None


def test_a_support_toe_that_stops_bearing_is_felt_anew(ground):
    """Front toes felt on a step's top (0.048 m) slip to the lower level: unloaded (under
    refeel_force) for longer than refeel_delay (the default 20 ms: five 5 ms periods)
    they are forgotten; bearing again they are felt through the rear toes (felt 0.024 m,
    odometry 0.030 m: correction -6 mm), so the felt ground does not keep the top they
    slipped off."""
    assert ground.params.refeel_delay == pytest.approx(0.02)
    ground.felt_toes["right"] = np.array([0.048, 0.048, 0.024, 0.024])
    slipping = _stance_estimate([0.0, 0.0, 150.0, 150.0], [0.05, 0.05, 0.03, 0.03])
    for _ in range(5):
        ground.feel_support_toes(slipping, "right")
    assert np.isnan(ground.felt_toes["right"][:2]).all()
    ground.feel_support_toes(_stance_estimate([100.0] * 4, [0.030] * 4), "right")
    np.testing.assert_allclose(ground.felt_toes["right"], [0.024] * 4, atol=1e-12)
    assert ground.felt["right"] == pytest.approx(0.024, abs=1e-12)


def test_a_bouncing_foot_keeps_its_felt_toes_for_refeel_delay(ground):
    """With the default refeel_delay of 20 ms (four 5 ms periods) a foot felt at 0.040 m
    that bounces (no toe bearing for four periods) keeps its felt toes; bearing again with
    the odometry 5 mm high (0.045 m) its offset takes the drift: the odometry correction is
    -5 mm and no toe is re-felt. A fifth period off forgets them, as one period does with a
    delay of 0."""
    bouncy = ground
    assert bouncy.dt == 0.005
    assert bouncy.params.refeel_delay == pytest.approx(0.02)
    for periods, kept in ((4, True), (5, False)):
        bouncy.felt_toes["right"] = np.full(4, 0.040)
        bouncy.toe_offset["right"] = 0.0
        # No toe unloaded, and nowhere it bore before (a re-landing: the next test).
        bouncy.reset_toe_memory("right")
        for _ in range(periods):
            bouncy.feel_support_toes(_stance_estimate([0.0] * 4, [0.050] * 4), "right")
        assert np.isfinite(bouncy.felt_toes["right"]).all() == kept
        bearing = _stance_estimate([100.0] * 4, [0.045] * 4)
        bouncy.feel_support_toes(bearing, "right")
        if kept:
            np.testing.assert_allclose(bouncy.felt_toes["right"], [0.040] * 4, atol=1e-12)
            assert bouncy.odometry_correction(bearing, "right") == pytest.approx(-0.005)
        else:
            assert np.isnan(bouncy.felt_toes["right"]).all()
            assert bouncy.odometry_correction(bearing, "right") is None
    at_once = _ground(LandingParams(refeel_delay=0.0))
    at_once.felt_toes["right"] = np.full(4, 0.040)
    at_once.feel_support_toes(_stance_estimate([0.0] * 4, [0.050] * 4), "right")
    assert np.isnan(at_once.felt_toes["right"]).all()
    with pytest.raises(InvalidParameterError, match="refeel_delay"):
        LandingParams(refeel_delay=-0.01)


def _fly(w):
    """The right stance foot of ``w``, felt at 0.040 m on four toes (odometry 0.040 m),
    bounces clear: five 5 ms periods with no toe bearing forget every felt toe
    (refeel_delay 20 ms)."""
    w.felt_toes["right"] = np.full(4, 0.040)
    w.toe_offset["right"] = 0.0
    w.reset_toe_memory("right")
    w.feel_support_toes(_stance_estimate([100.0] * 4, [0.040] * 4), "right")
    for _ in range(5):
        w.feel_support_toes(_stance_estimate([0.0] * 4, [0.050] * 4), "right")
    assert np.isnan(w.felt_toes["right"]).all()


def _bounce_clear(w, z_back, xy_shift=(0.0, 0.0)):
    """The right stance foot of ``w`` bounces clear (:func:`_fly`) and comes down with its
    toes at ``z_back`` in the odometry [m], moved by ``xy_shift`` [m]; returns the
    estimate it came down with."""
    _fly(w)
    back = _stance_estimate([100.0] * 4, np.broadcast_to(z_back, 4))
    back.contacts["right"][:, :2] += xy_shift
    w.feel_support_toes(back, "right")
    return back


def test_a_stance_foot_that_bounced_clear_takes_its_felt_toes_back_where_it_relands(ground):
    """A stance foot felt at 0.040 m bounces clear of the ground and all its felt toes are
    forgotten: with none left nothing could be felt again. It comes down where it stood,
    the odometry 3 mm high after the flight (0.043 m; or 10 mm, or 14 mm as through the
    flights of seeds 148 and 190 of the 4 cm fields with the stance reference: four toes
    that agree, within reland_pair_drift, 20 mm, and reland_pair_tolerance, 25 mm, in x
    and y): each toe takes its felt height back (0.040 m), so the foot's offset measures
    the flight's drift (-3, -10, -14 mm) and the odometry correction cancels it. Come
    down 25 mm lower or 30 mm aside, or with reland_tolerance 0, nothing is taken back.
    """
    p = ground.params
    assert p.reland_pair_tolerance == pytest.approx(0.025)
    assert p.reland_pair_drift == pytest.approx(0.020)
    for drift in (0.003, 0.010, 0.014):
        back = _bounce_clear(ground, 0.040 + drift)
        np.testing.assert_allclose(ground.felt_toes["right"], [0.040] * 4, atol=1e-12)
        assert ground.toe_offset["right"] == pytest.approx(-drift, abs=1e-12)
        assert ground.odometry_correction(back, "right") == pytest.approx(-drift, abs=1e-12)
    for z_back, xy_shift in ((0.015, (0.0, 0.0)), (0.040, (0.030, 0.0)), (0.040, (0.0, -0.030))):
        back = _bounce_clear(ground, z_back, xy_shift)
        assert np.isnan(ground.felt_toes["right"]).all(), (z_back, xy_shift)
        assert ground.odometry_correction(back, "right") is None
    never = _ground(LandingParams(reland_tolerance=0.0))
    _bounce_clear(never, 0.043)
    assert np.isnan(never.felt_toes["right"]).all()
    with pytest.raises(InvalidParameterError, match="reland_tolerance"):
        LandingParams(reland_tolerance=-0.001)
    with pytest.raises(InvalidParameterError, match="reland_drift"):
        LandingParams(reland_drift=-0.001)


def test_a_relanded_foot_takes_the_drift_its_most_toes_agree_on(ground):
    """After the flight three toes come down 8 mm high in the odometry (its drift) and the
    fourth 6 mm low: it slipped off an edge, 14 mm below where it bore. Each change is
    within reland_drift (12 mm), but the drift is common to the toes that came down where
    they bore: the three that agree within slip_tolerance (3 mm) take their felt heights
    back (0.040 m), and the fourth is felt anew through them at 0.034 - 0.008 = 0.026 m,
    the lower level. Two toes against two: the pair with the smaller change wins (-4 mm
    against +8 mm), the other pair is felt anew at 0.048 + 0.004 = 0.052 m.
    """
    back = _bounce_clear(ground, [0.048, 0.048, 0.048, 0.034])
    np.testing.assert_allclose(ground.felt_toes["right"], [0.040, 0.040, 0.040, 0.026], atol=1e-12)
    assert ground.odometry_correction(back, "right") == pytest.approx(-0.008, abs=1e-12)
    _bounce_clear(ground, [0.048, 0.048, 0.036, 0.036])
    np.testing.assert_allclose(ground.felt_toes["right"], [0.052, 0.052, 0.040, 0.040], atol=1e-12)


def test_a_lone_toe_relands_within_12_mm_and_toes_that_agree_within_the_pair_bounds(ground):
    """Seeds 190 and 165 of the 4 cm fields with the stance reference, in numbers. A stance
    foot felt at 0.040 m on four toes bounces clear; its two front toes come down together
    14 mm low in the odometry (its drift through the flight):
    beyond reland_drift (12 mm) but within reland_pair_drift (20 mm) for two toes that
    agree, so both take their felt heights back and the foot's offset is the drift (+14
    mm). The same foot with only its rear-left toe down, 14.5 mm low (it slid down a
    riser), takes nothing back: a lone toe that far from where it bore has moved (taken
    back, it would have been felt 14.5 mm high). 10 mm low, a lone toe is taken back.
    Two toes 20 mm aside in x (the drift of a flight whose held foot bounced, seed 4),
    within reland_pair_tolerance (25 mm), are taken back; a lone one is not."""
    p = ground.params
    assert (p.reland_drift, p.reland_pair_drift) == pytest.approx((0.012, 0.020))
    assert (p.reland_tolerance, p.reland_pair_tolerance) == pytest.approx((0.012, 0.025))
    cases = [  # (loads, toe heights after the flight, xy shift, toes taken back)
        ([100.0, 100.0, 0.0, 0.0], 0.026, (0.0, 0.0), [True, True, False, False]),
        ([0.0, 0.0, 100.0, 0.0], 0.0255, (0.0, 0.0), [False] * 4),
        ([0.0, 0.0, 100.0, 0.0], 0.030, (0.0, 0.0), [False, False, True, False]),
        ([100.0, 100.0, 0.0, 0.0], 0.040, (-0.020, 0.0), [True, True, False, False]),
        ([100.0, 0.0, 0.0, 0.0], 0.040, (-0.020, 0.0), [False] * 4),
    ]
    for loads, z_back, xy_shift, taken in cases:
        _fly(ground)
        back = _stance_estimate(loads, [z_back] * 4)
        back.contacts["right"][:, :2] += xy_shift
        ground.feel_support_toes(back, "right")
        np.testing.assert_array_equal(np.isfinite(ground.felt_toes["right"]), taken)
        if any(taken):
            np.testing.assert_allclose(ground.felt_toes["right"][taken], 0.040, atol=1e-12)
            assert ground.toe_offset["right"] == pytest.approx(0.040 - z_back, abs=1e-12)
    with pytest.raises(InvalidParameterError, match="reland_pair_drift"):
        LandingParams(reland_pair_drift=-0.001)
    with pytest.raises(InvalidParameterError, match="reland_pair_tolerance"):
        LandingParams(reland_pair_tolerance=-0.001)


def test_a_landing_foot_that_bounces_off_forgets_the_toes_it_felt(ground):
    """A landing foot felt in double support on its front-left toe (0.0 m, the lower level)
    and its rear-right toe on a step's corner (0.038 m) bounces off: with no toe bearing
    (under refeel_force) for four 5 ms periods its felt toes are kept (refeel_delay 20 ms,
    as a support foot's); a fifth forgets both, and with under two toes left the whole
    candidate goes, so that the next snapshot with two bearing toes is taken whatever its
    load imbalance. Of three felt toes, one that stops bearing goes alone."""
    candidate = np.array([0.0, np.nan, np.nan, 0.038])
    ground.candidate, ground.candidate_imbalance = candidate.copy(), 10.0
    ground._candidate_unloaded = np.zeros(4)
    off = _stance_estimate([0.0] * 4, [0.05] * 4)
    for _ in range(4):
        ground.forget_candidate_toes(off, "right")
    np.testing.assert_array_equal(ground.candidate, candidate)
    ground.forget_candidate_toes(off, "right")
    assert ground.candidate is None and ground.candidate_imbalance == np.inf
    ground.candidate, ground.candidate_imbalance = np.array([0.0, 0.0, np.nan, 0.038]), 10.0
    ground._candidate_unloaded = np.zeros(4)
    for _ in range(5):
        ground.forget_candidate_toes(_stance_estimate([100.0, 100.0, 0.0, 0.0], [0.0] * 4), "right")
    np.testing.assert_array_equal(ground.candidate, [0.0, 0.0, np.nan, np.nan])
    assert ground.candidate_imbalance == 10.0


def test_a_support_toe_that_slides_while_bearing_is_felt_anew(ground):
    """A foot straddles a step's edge: front toes felt on the top (0.040 m), rear toes on
    the lower level (0.000 m), the odometry 2 mm high (offset felt - z = -2 mm). The front
    left toe slides 12 mm down the riser, still bearing: its offset (+10 mm) is 12 mm
    from the foot's (the -2 mm that its other three toes agree on), beyond slip_tolerance,
    so it is felt anew at 0.030 - 0.002 = 0.028 m; the others keep theirs. A drift common
    to all toes (1 mm) re-feels none. Of two toes that disagree, the one nearer the last
    offset is kept; so it is of a pair sliding together against the other pair (a median
    of four would fall between them, 6 mm from each, and re-feel all four). Of three
    toes, a pair that slid down together (front toes off a foothold's front edge) is felt
    anew against the third that stood still (``_foot_offset``: the lowest offset)."""
    tol = ground.params.slip_tolerance
    assert tol < 0.012
    ground.toe_offset["right"] = -0.002
    ground.felt_toes["right"] = np.array([0.040, 0.040, 0.000, 0.000])
    forces = [100.0, 100.0, 200.0, 200.0]
    ground.feel_support_toes(_stance_estimate(forces, [0.030, 0.042, 0.002, 0.002]), "right")
    np.testing.assert_allclose(ground.felt_toes["right"], [0.028, 0.040, 0.0, 0.0], atol=1e-12)
    expected = (100.0 * 0.028 + 100.0 * 0.040) / 600.0
    assert ground.felt["right"] == pytest.approx(expected, abs=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(-0.002, abs=1e-12)
    # A drift of the odometry moves every toe alike: nothing is re-felt.
    ground.feel_support_toes(_stance_estimate(forces, [0.031, 0.043, 0.003, 0.003]), "right")
    np.testing.assert_allclose(ground.felt_toes["right"], [0.028, 0.040, 0.0, 0.0], atol=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(-0.003, abs=1e-12)
    # Two toes bear: the front right one slid 12 mm, the rear left one stood still.
    ground.felt_toes["right"] = np.array([np.nan, 0.040, 0.000, np.nan])
    two = _stance_estimate([0.0, 100.0, 200.0, 0.0], [0.0, 0.031, 0.003, 0.0])
    ground.feel_support_toes(two, "right")
    np.testing.assert_allclose(ground.felt_toes["right"][1:3], [0.028, 0.0], atol=1e-12)
    # The two front toes slide 12 mm down together; the heels stand still (offset -3 mm).
    ground.felt_toes["right"] = np.array([0.040, 0.040, 0.000, 0.000])
    pair = _stance_estimate(forces, [0.031, 0.031, 0.003, 0.003])
    ground.feel_support_toes(pair, "right")
    np.testing.assert_allclose(ground.felt_toes["right"], [0.028, 0.028, 0.0, 0.0], atol=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(-0.003, abs=1e-12)
    # Three bear, and the front pair slid 12 mm down together (offsets +9 mm against the
    # heel's -3 mm): the heel stood still, and the pair is felt anew at 0.031 - 0.003 =
    # 0.028 m. (The offset most toes agree on, the rule before, kept the pair's and
    # re-felt the heel 12 mm high, at 0.012 m: seed 128 of the 4 cm fields with the stance
    # reference, before its 24th landing, felt 7 mm high to the course's end.)
    ground.felt_toes["right"] = np.array([0.040, 0.040, 0.000, np.nan])
    three = _stance_estimate([100.0, 100.0, 200.0, 0.0], [0.031, 0.031, 0.003, 0.0])
    ground.feel_support_toes(three, "right")
    np.testing.assert_allclose(ground.felt_toes["right"][:3], [0.028, 0.028, 0.000], atol=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(-0.003, abs=1e-12)


def test_a_toe_rolling_over_a_corner_does_not_carry_the_foot_offset(ground):
    """Seed 42 of the 4 cm fields, its 13th landing, in numbers: a foot stands on one level
    (every toe felt at 0.020 m, the odometry 4 mm low: offset +4 mm). Its front-left toe,
    bearing most of the load, rolls over a corner; the estimator's base follows it, so in
    the odometry that toe stays put (offset +4 mm, the last one) and the three that stand
    still rise 3.5 mm together (offsets +0.5 mm). Three toes agree: their offset is the
    foot's, and the rolling toe is felt anew at 0.016 + 0.0005 = 0.0165 m. (The nearest
    offset alone kept +4 mm and re-felt the three at 0.0235 m, 3.5 mm above their ground.)
    """
    ground.toe_offset["right"] = 0.004
    ground.felt_toes["right"] = np.full(4, 0.020)
    rolled = _stance_estimate([200.0, 40.0, 60.0, 60.0], [0.016, 0.0195, 0.0195, 0.0195])
    ground.feel_support_toes(rolled, "right")
    np.testing.assert_allclose(ground.felt_toes["right"], [0.0165, 0.020, 0.020, 0.020], atol=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(0.0005, abs=1e-12)


def test_of_two_toes_that_disagree_the_one_that_slid_down_is_felt_anew(ground):
    """Seed 19 of the 4 cm fields with the stance reference, before its 57th landing, in
    numbers: a left stance foot bears on toe 1, on a foothold's corner (felt 0.1240 m), and
    toe 2 on the level below (felt 0.1123 m). Toe 1 slides down off the corner with most of
    the load; the odometry follows it, so toe 1 keeps the last offset (+15.1 mm) and toe 2,
    standing still, appears to rise: its offset falls to +11.4 mm. Neither agrees with the
    other; a bearing toe slides down, never up, so the lower offset is the foot's: toe 2
    keeps its height and toe 1 is felt anew at 0.1089 + 0.0114 = 0.1203 m, 3.7 mm down.
    (The offset nearest the last, the rule before, re-felt toe 2 at 0.1009 + 0.0151 =
    0.1160 m, 3.7 mm high, and every later landing was measured against it: 3.1 mm on the
    field.)"""
    ground.reset_toe_memory("right")
    ground.toe_offset["right"] = 0.0151
    ground.felt_toes["right"] = np.array([np.nan, 0.1240, 0.1123, np.nan])
    sliding = _stance_estimate([0.0, 159.0, 109.0, 0.0], [0.0, 0.1089, 0.1009, 0.0])
    ground.feel_support_toes(sliding, "right")
    np.testing.assert_allclose(ground.felt_toes["right"][1:3], [0.1203, 0.1123], atol=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(0.0114, abs=1e-12)


def test_a_lone_toe_that_slid_does_not_carry_the_foot_offset(ground):
    """Seed 28 of the 4 cm fields with the stance reference, its 49th landing, in numbers:
    the right foot's landing was felt on toes 0 and 3 (0.13075 and 0.12738 m) with the
    stance foot's offset, +12.6 mm. By the support's start toe 0 bears no more, and toe 3,
    the lone bearing felt toe, has slid 13.1 mm down a riser; toes 1 and 2 bear newly.
    No two toes agree and toe 3's offset (+25.7 mm) is 13.1 mm above the last: the last is
    kept, toe 3 is felt anew at 0.10168 + 0.0126 = 0.11428 m, and toes 1 and 2 at their
    height plus 12.6 mm. (Taking toe 3's offset felt every later toe 13.1 mm high, for the
    rest of the course.) A lone toe within slip_tolerance of the last moves the offset
    with the drift, and so does one below it (a bearing toe does not rise: the odometry
    moved); a lone toe that re-landed after a flight takes its own offset, the flight's
    drift (10 mm here), as before."""
    ground.reset_toe_memory("right")
    ground.toe_offset["right"] = 0.0126
    ground.felt_toes["right"] = np.array([0.13075, np.nan, np.nan, 0.12738])
    slid = _stance_estimate([0.0, 100.0, 100.0, 200.0], [0.1180, 0.1182, 0.0845, 0.10168])
    ground.feel_support_toes(slid, "right")
    np.testing.assert_allclose(
        ground.felt_toes["right"], [0.13075, 0.1308, 0.0971, 0.11428], atol=1e-12
    )
    assert ground.toe_offset["right"] == pytest.approx(0.0126, abs=1e-12)
    # The same toe 2 mm off the last offset (drift, within slip_tolerance) sets it.
    ground.reset_toe_memory("right")
    ground.toe_offset["right"] = 0.0126
    ground.felt_toes["right"] = np.array([0.13075, np.nan, np.nan, 0.12738])
    drifted = _stance_estimate([0.0, 0.0, 0.0, 200.0], [0.1180, 0.1182, 0.0845, 0.11278])
    ground.feel_support_toes(drifted, "right")
    assert ground.toe_offset["right"] == pytest.approx(0.0146, abs=1e-12)
    np.testing.assert_allclose(ground.felt_toes["right"][[0, 3]], [0.13075, 0.12738], atol=1e-12)
    # A lone toe 4 mm below the last offset (the odometry followed a toe that slid off a
    # corner and unloaded): it stood still, and its offset is the foot's.
    ground.reset_toe_memory("right")
    ground.toe_offset["right"] = 0.0151
    ground.felt_toes["right"] = np.array([np.nan, np.nan, 0.1123, np.nan])
    ground.feel_support_toes(
        _stance_estimate([0.0, 0.0, 116.0, 0.0], [0.0, 0.0, 0.1013, 0.0]), "right"
    )
    assert ground.toe_offset["right"] == pytest.approx(0.0110, abs=1e-12)
    assert ground.felt_toes["right"][2] == pytest.approx(0.1123, abs=1e-12)
    # A lone toe that re-landed 10 mm high in the odometry after a flight: its offset.
    _fly(ground)
    ground.feel_support_toes(_stance_estimate([100.0, 0.0, 0.0, 0.0], [0.050] * 4), "right")
    assert ground.felt_toes["right"][0] == pytest.approx(0.040, abs=1e-12)
    assert ground.toe_offset["right"] == pytest.approx(-0.010, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    offsets=st.lists(st.floats(-0.02, 0.02, allow_nan=False), min_size=1, max_size=4),
    last=st.floats(-0.02, 0.02, allow_nan=False),
    drift=st.floats(-0.01, 0.01, allow_nan=False),
)
def test_the_foot_offset_is_a_toe_offset_that_moves_with_the_drift(offsets, last, drift):
    """Invariants of ``_foot_offset``: the result is one of the toes' offsets, within the
    tolerance of the lowest (a bearing toe slides down, so the toes that stood still have
    the lowest offsets), and of those the one nearest the last offset; a drift common to
    every toe and to the last offset moves it by that drift (up to rounding, where two
    toes tie). With ``keep_last`` it is the same, except that where no two toes agree and
    all are more than the tolerance above the last offset it is the last offset."""
    tol = 0.003
    o = np.array(offsets)
    result = _foot_offset(o, last, tol)
    assert result in o
    assert result <= o.min() + tol
    lowest = o[o <= o.min() + tol]
    assert abs(result - last) == pytest.approx(np.min(np.abs(lowest - last)), abs=1e-15)

    def agree(x: float) -> int:
        return int(np.sum(np.abs(o - x) <= tol))

    # keep_last: the last offset where no two toes agree and all are above it.
    kept = _foot_offset(o, last, tol, keep_last=True)
    alone = max(agree(x) for x in o) == 1 and np.min(o - last) > tol
    assert kept == (last if alone else result)
    if np.ptp(o) <= tol:
        assert abs(result - last) == pytest.approx(np.min(np.abs(o - last)), abs=1e-15)
    # Toes whose agreement counts change under rounding are left out of the drift check.
    margins = np.abs(np.abs(o[:, None] - o[None, :]) - tol)
    gaps = np.abs(np.abs(o - last)[:, None] - np.abs(o - last)[None, :])
    np.fill_diagonal(gaps, np.inf)
    if margins.min() > 1e-9 and gaps.min() > 1e-9:
        shifted = _foot_offset(o + drift, last + drift, tol)
        assert shifted == pytest.approx(result + drift, abs=1e-12)
