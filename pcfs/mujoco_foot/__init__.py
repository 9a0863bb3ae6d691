"""MuJoCo models of the PCFS foot and its drop-test rig.

* :mod:`pcfs.mujoco_foot.mjcf` — the feet's parameters and the MJCF writers (the committed
  models under ``models/pcfs_foot`` are what :func:`write_models` writes);
* :mod:`pcfs.mujoco_foot.rig` — :class:`DropRig`, a foot compiled in its drop scene with
  its sensing, and :func:`warning_counts` (the only ``pcfs`` module importing mujoco).
"""

from pcfs.mujoco_foot.mjcf import (
    FOOT_KINDS,
    MODELS_DIR,
    TIMESTEP,
    FootModelParams,
    RigGround,
    foot_xml,
    scene_xml,
    write_models,
)
from pcfs.mujoco_foot.rig import DropRig, warning_counts

__all__ = [
    "FOOT_KINDS",
    "MODELS_DIR",
    "TIMESTEP",
    "DropRig",
    "FootModelParams",
    "RigGround",
    "foot_xml",
    "scene_xml",
    "warning_counts",
    "write_models",
]
