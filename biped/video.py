"""Short headless videos of a simulation (MuJoCo's renderer, written with imageio).

Rendering needs an OpenGL back-end; without a display set ``MUJOCO_GL=egl`` *before*
mujoco is imported (the ``biped`` command line does it).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from biped.errors import BipedError

__all__ = ["FrameVideo", "VideoRecorder"]


class VideoRecorder:
    """Renders frames at ``fps`` of simulated time and writes them to an MP4/GIF file.

    Args:
        model: The MuJoCo model.
        path: Output file (``.mp4`` or ``.gif``).
        fps: Frames per simulated second.
        width, height: Frame size [px].
        track_body: Body the camera follows.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        path: Path,
        fps: int = 20,
        width: int = 480,
        height: int = 360,
        track_body: str = "pelvis",
    ) -> None:
        self.path = Path(path)
        if self.path.suffix.lower() not in (".mp4", ".gif"):
            raise BipedError(f"video file must end in .mp4 or .gif: {self.path}")
        self.fps = fps
        try:
            self.renderer = mujoco.Renderer(model, height, width)
        except Exception as error:  # noqa: BLE001 - GL back-ends raise various types
            raise BipedError(
                f"cannot render ({error}); set MUJOCO_GL=egl for headless use"
            ) from None
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = model.body(track_body).id
        self.camera.distance, self.camera.elevation, self.camera.azimuth = 2.8, -15.0, 150.0
        self.frames: list[np.ndarray] = []
        self._next = 0.0

    def __call__(self, data: mujoco.MjData) -> None:
        """Render a frame if one is due."""
        if data.time + 1e-9 >= self._next:
            self.renderer.update_scene(data, self.camera)
            self.frames.append(self.renderer.render().copy())
            self._next += 1.0 / self.fps

    def write(self) -> Path:
        """Write the collected frames; returns the path."""
        import imageio.v2 as imageio

        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.suffix.lower() == ".gif":
            imageio.mimsave(self.path, self.frames, duration=1.0 / self.fps)
        else:
            imageio.mimsave(self.path, self.frames, fps=self.fps, macro_block_size=8)
        return self.path


class FrameVideo:
    """A ``frame_callback`` for the episodes that records a video of the simulation.

    The :class:`VideoRecorder` is opened on the first frame, when the model is known.

    Args:
        path: Output file (``.mp4`` or ``.gif``).
        **options: Passed on to :class:`VideoRecorder` (``fps``, ``width``, ``height``).
    """

    def __init__(self, path: Path, **options: int) -> None:
        self.path = Path(path)
        self.options = options
        self.recorder: VideoRecorder | None = None

    def __call__(self, sim) -> None:
        """Record a frame of ``sim`` (a :class:`biped.sim.BipedSim`) if one is due."""
        if self.recorder is None:
            self.recorder = VideoRecorder(sim.model, self.path, **self.options)
        self.recorder(sim.data)

    def write(self) -> Path | None:
        """Write the frames; returns the path (None: no frame was ever recorded)."""
        return None if self.recorder is None else self.recorder.write()
