"""The placo/Pinocchio view of the G1 on PCFS feet (same URDF as the MuJoCo model).

placo's :class:`HumanoidRobot` needs the frames ``left_foot``, ``right_foot`` and ``trunk``;
:mod:`biped.g1` adds them, and one frame per PCFS contact (``left_toe_fl`` …). The toes are
fixed here at their unloaded positions.
"""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np
import placo
from numpy.typing import NDArray

from biped.errors import FrameNotFoundError
from biped.g1 import JOINT_NAMES, PcfsFootParams, pcfs_urdf
from walking.wbc import set_placo_state as walking_set_placo_state

__all__ = ["PlacoState", "kinematic_urdf", "load_placo_robot", "placo_frame", "set_placo_state"]


def load_placo_robot(params: PcfsFootParams = PcfsFootParams()) -> placo.HumanoidRobot:
    """A new placo ``HumanoidRobot`` of the G1 with PCFS frames (self-collisions off).

    The URDF is handed to placo as text, so that no file is left behind: each process wrote
    one to a temporary folder before and never removed it. It is :func:`kinematic_urdf`'s:
    the kinematics and inertias of :func:`biped.g1.pcfs_urdf`, without its meshes.
    """
    return placo.HumanoidRobot("", placo.Flags.ignore_collisions, kinematic_urdf(params))


@lru_cache(maxsize=4)
def kinematic_urdf(params: PcfsFootParams = PcfsFootParams()) -> str:
    """:func:`biped.g1.pcfs_urdf` without its ``<visual>`` and ``<collision>`` elements.

    The estimator, the standing balance and the walking controller each load a placo robot
    and use its kinematics and inertias only (self-collisions are off, nothing is drawn).
    Pinocchio reads every mesh a URDF names: 1.8 s a robot from the whole URDF, 4 ms
    from this one, with the same links, joints, frames and masses (a test compares the
    two robots' frames and centre of mass).
    """
    return _GEOMETRY.sub("", pcfs_urdf(params))


# A link's visual or collision element, with what it holds (URDF elements do not nest).
_GEOMETRY = re.compile(r"<(visual|collision)\b[^>]*?(?:/>|>.*?</\1\s*>)", re.S)


def placo_frame(robot: placo.HumanoidRobot, name: str) -> NDArray[np.float64]:
    """``T_world_<name>`` (4×4) of a placo robot.

    Raises:
        FrameNotFoundError: the frame does not exist (the message lists those that do).
    """
    names = _FRAME_NAMES.get(id(robot))
    if names is None:
        names = _FRAME_NAMES[id(robot)] = frozenset(robot.frame_names())
    if name not in names:
        raise FrameNotFoundError(name, names)
    return np.asarray(robot.get_T_world_frame(name))


_FRAME_NAMES: dict[int, frozenset[str]] = {}  # frame names by robot (they never change)


def set_placo_state(
    robot: placo.HumanoidRobot,
    p_world_base: NDArray[np.float64],
    quat_world_base_wxyz: NDArray[np.float64],
    joints: dict[str, float],
) -> None:
    """Set the floating base and the G1's joint angles, then update the kinematics.

    The base quaternion is in MuJoCo's order (wxyz) (:func:`walking.wbc.set_placo_state`).
    """
    walking_set_placo_state(robot, p_world_base, quat_world_base_wxyz, joints, JOINT_NAMES)


class PlacoState:
    """Sets a placo robot's state from arrays: what :func:`set_placo_state` does, faster.

    The joints' positions in placo's configuration vector are looked up once, so that a
    state is one write of the vector (not one ``set_joint`` by name a joint, with a dict of
    the angles built for it). The same state, bit for bit.

    Args:
        robot: The placo robot.
        joint_names: The joints, in the order of the angles :meth:`set_state` is given.
    """

    def __init__(self, robot: placo.HumanoidRobot, joint_names: tuple[str, ...]) -> None:
        self.robot = robot
        self._offsets = np.array([robot.get_joint_offset(name) for name in joint_names])

    def set_state(
        self,
        quat_world_base_wxyz: NDArray[np.float64],
        joint_positions: NDArray[np.float64],
        p_world_base: NDArray[np.float64] | None = None,
    ) -> None:
        """Set the floating base and the joint angles, then update the kinematics.

        Args:
            quat_world_base_wxyz: Base orientation, MuJoCo's order (wxyz).
            joint_positions: The angles of ``joint_names`` [rad].
            p_world_base: Base position [m] (default: the origin).
        """
        w, x, y, z = quat_world_base_wxyz
        q = np.asarray(self.robot.state.q).copy()
        q[:3] = 0.0 if p_world_base is None else p_world_base
        q[3:7] = [x, y, z, w]  # Pinocchio: xyzw
        q[self._offsets] = joint_positions
        self.robot.state.q = q
        self.robot.update_kinematics()
