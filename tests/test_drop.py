"""Drop tests of the MuJoCo PCFS feet: the issue's numbers and the match with the model."""

from __future__ import annotations

import numpy as np
import pytest

from pcfs.drop import landing_foot, run_drop
from pcfs.errors import PcfsError
from pcfs.landing import (
    DEFAULT_GROUND,
    LandingScenario,
    PIController,
    PositionController,
    simulate_landings,
)
from pcfs.mujoco_foot import FootModelParams, RigGround

PAPER_H = (0.04, 0.02, -0.02, -0.04)


def test_rigid_link_impact_is_three_times_the_spring_foot():
    """Issue 3 / paper Fig. 5: at h = 1 cm the rigid link's peak is >= 3x the spring foot's."""
    scenario = LandingScenario(h=0.01, duration=1.2)
    spring = run_drop(PositionController(), scenario, "2d", record=False)
    rigid = run_drop(PositionController(), scenario, "rigid", record=False)
    assert rigid.peak_force_N >= 3.0 * spring.peak_force_N


@pytest.mark.parametrize("kind", ["2d", "3d"])
@pytest.mark.parametrize("h", PAPER_H)
def test_mujoco_foot_converges_to_the_actual_ground(kind, h):
    """Issue 3: within 1 mm of the contact position and 0.5 N of F_r, no warnings."""
    drop = run_drop(PIController(), LandingScenario(h=h), kind, record=False)
    assert drop.warnings == {}
    assert drop.touchdown_time_s is not None
    assert drop.final_position_error_m <= 1e-3
    assert drop.final_force_error_N <= 0.5
    assert drop.stable and drop.converged
    assert all(drop.contacts_loaded)


def test_mujoco_2d_foot_follows_the_1dof_model():
    """The 2D PCFS in MuJoCo and the 1-DOF model under the same controller: same
    touchdown (within 2 control periods) and the same spring force once settled."""
    params = FootModelParams()
    scenario = LandingScenario(h=0.02)
    drop = run_drop(PIController(), scenario, "2d", params)
    model = simulate_landings(
        PIController(),
        scenario,
        landing_foot(params),
        DEFAULT_GROUND.stiffness,
        DEFAULT_GROUND.damping,
        record=True,
    )
    assert drop.touchdown_time_s == pytest.approx(model.touchdown_time[0], abs=0.02)
    t = drop.trace.t
    mt = model.trace
    late = t > 1.5
    model_force = np.interp(t[late], mt.t, mt.spring_force[:, 0])
    np.testing.assert_allclose(drop.trace.spring_force[late], model_force, atol=0.1)


@pytest.mark.parametrize(
    "rig",
    [RigGround(tilt_deg=5.0), RigGround(tilt_deg=10.0), RigGround(step_height=0.01)],
    ids=["tilt5", "tilt10", "step"],
)
@pytest.mark.parametrize("h", [0.01, 0.04])
def test_3d_foot_on_tilted_ground_and_step_edge(rig, h):
    """Issue 3, beyond the paper: all touching toes loaded, no bounce-off, force converged,
    and the ZMP from the springs within 3 mm RMS of MuJoCo's during the landing."""
    drop = run_drop(PIController(), LandingScenario(h=h), "3d", rig=rig, record=False)
    assert drop.warnings == {}
    assert all(drop.contacts_loaded)
    assert drop.longest_flight_after_touchdown_s <= 0.010
    assert drop.converged and drop.final_force_error_N <= 0.5
    assert drop.zmp_error_rms_m <= 3e-3


def test_drop_is_deterministic_with_noise():
    scenario = LandingScenario(h=0.02, noise_std=1.0, seed=5, duration=2.0)
    a = run_drop(PIController(), scenario, "3d", record=False).metrics()
    b = run_drop(PIController(), scenario, "3d", record=False).metrics()
    assert a == b


def test_bad_period_is_an_error():
    with pytest.raises(PcfsError, match="multiple"):
        run_drop(PIController(period=0.0101), LandingScenario(period=0.0101), "3d")
