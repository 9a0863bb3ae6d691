"""Short headless videos of a simulation (MuJoCo's renderer, written with imageio).

During a run a :class:`VideoRecorder` only copies the robot's pose at each frame time; the
frames are rendered after the run, in :meth:`VideoRecorder.write`, from a copy of the model
and a scratch ``MjData``. The simulation's own state is never touched, and the walk's
wall time (its real-time factor) leaves the rendering out.

Rendering needs an OpenGL back-end; without a display set ``MUJOCO_GL=egl`` *before*
mujoco is imported (the ``biped`` command line does it). Software EGL is slow, so the
frames are rendered light by default: no shadows, no reflections, no multisampling.
"""

from __future__ import annotations

import copy
from pathlib import Path

import mujoco
import numpy as np
from tqdm import tqdm

from biped.errors import BipedError

__all__ = ["FrameVideo", "VideoRecorder", "check_rendering"]


class VideoRecorder:
    """Records poses at ``fps`` of simulated time; renders and writes them as MP4/GIF.

    Args:
        model: The MuJoCo model (rendered from a copy, whose visual settings are changed).
        path: Output file (``.mp4`` or ``.gif``).
        fps: Frames per simulated second [1/s].
        width, height: Frame size [px].
        track_body: Body the camera follows.
        light: Render without shadows, reflections or multisampling (several times
            faster with software EGL).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        path: Path,
        fps: int = 20,
        width: int = 480,
        height: int = 360,
        track_body: str = "pelvis",
        light: bool = True,
    ) -> None:
        self.path = _check_video_path(path)
        self.model = model
        self.fps = fps
        self.width, self.height = width, height
        self.track_body = track_body
        self.light = light
        self.poses: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # qpos, mocap pos, quat
        self._next = 0.0

    def __call__(self, data: mujoco.MjData) -> None:
        """Record the pose in ``data`` if a frame is due (``data`` is only read)."""
        if data.time + 1e-9 >= self._next:
            self.poses.append((data.qpos.copy(), data.mocap_pos.copy(), data.mocap_quat.copy()))
            self._next += 1.0 / self.fps

    def render(self, progress: bool | None = False) -> list[np.ndarray]:
        """Render the recorded poses.

        Args:
            progress: Show a progress bar on stderr (None: only on a terminal).

        Returns:
            One ``height x width x 3`` RGB image per recorded pose.
        """
        model, renderer = self._open()
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        camera.trackbodyid = model.body(self.track_body).id
        camera.distance, camera.elevation, camera.azimuth = 2.8, -15.0, 150.0
        scratch = mujoco.MjData(model)
        frames = []
        disable = (not progress) if progress is not None else None
        for qpos, mocap_pos, mocap_quat in tqdm(
            self.poses, desc="rendering", unit="frame", disable=disable, leave=True
        ):
            scratch.qpos[:], scratch.mocap_pos[:], scratch.mocap_quat[:] = (
                qpos,
                mocap_pos,
                mocap_quat,
            )
            mujoco.mj_forward(model, scratch)
            renderer.update_scene(scratch, camera)
            frames.append(renderer.render().copy())
        renderer.close()
        return frames

    def _open(self) -> tuple[mujoco.MjModel, mujoco.Renderer]:
        """A copy of the model set up for rendering, and a renderer of it."""
        model = copy.deepcopy(self.model)
        if self.light:
            model.vis.quality.offsamples = 0
            model.vis.quality.shadowsize = 0
        model.vis.global_.offwidth = max(self.width, model.vis.global_.offwidth)
        model.vis.global_.offheight = max(self.height, model.vis.global_.offheight)
        try:
            renderer = mujoco.Renderer(model, self.height, self.width)
        except Exception as error:  # noqa: BLE001 - GL back-ends raise various types
            raise BipedError(
                f"cannot render ({error}); set MUJOCO_GL=egl for headless use"
            ) from None
        if self.light:
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        return model, renderer

    def write(self, progress: bool | None = False) -> Path:
        """Render the recorded poses and write the video; returns its path.

        Args:
            progress: Show a progress bar of the rendering on stderr (None: only on a
                terminal).
        """
        import imageio.v2 as imageio

        frames = self.render(progress)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.suffix.lower() == ".gif":
            imageio.mimsave(self.path, frames, duration=1.0 / self.fps)
        else:
            imageio.mimsave(self.path, frames, fps=self.fps, macro_block_size=8)
        return self.path


class FrameVideo:
    """A ``frame_callback`` for the episodes that records a video of the simulation.

    The :class:`VideoRecorder` is opened on the first frame, when the model is known; an
    OpenGL back-end is looked for at once, before the run.

    Args:
        path: Output file (``.mp4`` or ``.gif``).
        **options: Passed on to :class:`VideoRecorder` (``fps``, ``width``, ``height``,
            ``light``).
    """

    def __init__(self, path: Path, **options: int) -> None:
        self.path = _check_video_path(path)
        check_rendering()
        self.options = options
        self.recorder: VideoRecorder | None = None

    def __call__(self, sim) -> None:
        """Record the pose of ``sim`` (a :class:`biped.sim.BipedSim`) if a frame is due."""
        if self.recorder is None:
            self.recorder = VideoRecorder(sim.model, self.path, **self.options)
        self.recorder(sim.data)

    def write(self, progress: bool | None = False) -> Path | None:
        """Render and write the frames; returns the path (None: no frame was recorded).

        Args:
            progress: Show a progress bar of the rendering on stderr (None: only on a
                terminal).
        """
        return None if self.recorder is None else self.recorder.write(progress)


def check_rendering() -> None:
    """Raise :class:`BipedError` now, before a long run, if frames cannot be rendered."""
    try:
        context = mujoco.GLContext(16, 16)
        context.make_current()
        context.free()
    except Exception as error:  # noqa: BLE001 - GL back-ends raise various types
        raise BipedError(f"cannot render ({error}); set MUJOCO_GL=egl for headless use") from None


def _check_video_path(path: Path) -> Path:
    """``path`` as a Path, or raise :class:`BipedError` unless it ends in .mp4 or .gif."""
    path = Path(path)
    if path.suffix.lower() not in (".mp4", ".gif"):
        raise BipedError(f"video file must end in .mp4 or .gif: {path}")
    return path
