"""Tests of the MuJoCo PCFS feet: the committed models, every scene, masses, the ground."""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pcfs.errors import InvalidParameterError
from pcfs.landing import GroundParams
from pcfs.mujoco_foot import (
    FOOT_KINDS,
    MODELS_DIR,
    DropRig,
    FootModelParams,
    RigGround,
    foot_xml,
    warning_counts,
    write_models,
)

PCFS = Path(__file__).resolve().parents[1] / "pcfs"
SCENES = sorted(MODELS_DIR.glob("scene*.xml"))


def test_committed_models_are_what_the_code_writes(tmp_path):
    written = write_models(tmp_path)
    assert {p.name for p in written} == {p.name for p in MODELS_DIR.glob("*.xml")}
    for path in written:
        assert path.read_text() == (MODELS_DIR / path.name).read_text(), path.name


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.name)
def test_every_scene_steps_without_warnings(scene):
    """Menagerie-style model test: load from the file, start from the keyframe, step 2 s."""
    model = mujoco.MjModel.from_xml_path(str(scene))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("hang").id)
    mujoco.mj_step(model, data, nstep=int(2.0 / model.opt.timestep))
    assert warning_counts(data) == {}
    assert np.all(np.isfinite(data.qpos))


@pytest.mark.parametrize("kind", FOOT_KINDS)
def test_foot_mass_and_contact_sites(kind):
    params = FootModelParams()
    model = mujoco.MjModel.from_xml_string(foot_xml(kind, params))
    sole = model.body("sole").id
    below_spring = sum(
        model.body_mass[b] for b in range(model.nbody) if _descends_from(model, b, sole)
    )
    assert below_spring == pytest.approx(params.sole_mass, abs=1e-9)
    names = ("front", "rear") if kind == "2d" else ("fl", "fr", "rl", "rr")
    for name in names:
        model.site(f"contact_{name}")  # raises KeyError when missing
    model.site("sole")


def _descends_from(model, body, ancestor):
    while body != 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return False


def test_hanging_foot_reads_its_weight():
    for kind in FOOT_KINDS:
        rig = DropRig(kind)
        assert rig.spring_force() == pytest.approx(-FootModelParams().sole_mass * 9.81, rel=1e-3)
        rig.step(400)  # 0.1 s hanging: it stays at rest
        assert rig.spring_force() == pytest.approx(-FootModelParams().sole_mass * 9.81, rel=1e-3)


@pytest.mark.parametrize("mass", [1.0, 2.0])
def test_ground_sinkage_is_force_over_stiffness(mass):
    """Issue 3: the static sinkage under two loads matches force / K_g within 2 %."""
    ground = GroundParams(stiffness=5e4, damping=100.0)
    xml = f"""
    <mujoco>
      <option timestep="0.00025"/>
      <worldbody>
        <body name="ground">
          <joint name="ground" type="slide" axis="0 0 1" stiffness="{ground.stiffness}"
                 damping="{ground.damping}" springref="{0.02 * 9.81 / ground.stiffness}"/>
          <inertial pos="0 0 -0.01" mass="0.02" diaginertia="3e-4 3e-4 3e-4"/>
          <geom type="box" size="0.3 0.3 0.01" pos="0 0 -0.01" solref="0.001 1"
                solimp="0.95 0.99 0.001"/>
        </body>
        <body name="load" pos="0 0 0.02">
          <freejoint/>
          <geom type="box" size="0.05 0.05 0.02" mass="{mass}" solref="0.001 1"
                solimp="0.95 0.99 0.001"/>
        </body>
      </worldbody>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=8000)
    sinkage = -data.qpos[0]
    assert sinkage == pytest.approx(mass * 9.81 / ground.stiffness, rel=0.02)
    assert warning_counts(data) == {}


def test_foot_sinks_into_the_ground_by_its_load():
    """The 3D foot resting with ~20 N: the plate's sinkage is the measured load / K_g."""
    rig = DropRig("3d")
    x2 = rig.spring_top()
    for k in range(400):
        rig.set_spring_top(x2 - 0.104 * min(1.0, k / 200))
        rig.step(40)
    load = rig.ground_reaction()
    assert load > 15.0
    assert rig.ground_sinkage() == pytest.approx(load / 5e4, rel=0.02)


def test_rig_validation():
    with pytest.raises(InvalidParameterError, match="tilt"):
        RigGround(tilt_deg=45.0)
    with pytest.raises(InvalidParameterError, match="foot"):
        DropRig("4d")
    with pytest.raises(InvalidParameterError, match="sole_mass"):
        FootModelParams(sole_mass=0.05)


def test_only_the_drop_rig_imports_mujoco():
    """Architecture: pcfs is numpy/scipy only, except the module that compiles the drop rig."""
    pattern = re.compile(r"^\s*(import|from)\s+(mujoco|placo)\b", re.MULTILINE)
    importers = sorted(
        p.relative_to(PCFS).as_posix() for p in PCFS.rglob("*.py") if pattern.search(p.read_text())
    )
    assert importers == ["mujoco_foot/rig.py"]
