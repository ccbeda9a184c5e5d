"""Offscreen video and the interactive viewer, as ``frame_hook``s of :func:`simulate`.

Offscreen rendering needs an OpenGL backend chosen *before* ``mujoco`` is first
imported: ``MUJOCO_GL=egl`` (Mesa EGL, present on the project's machines) or
``MUJOCO_GL=osmesa`` (after ``apt-get install libosmesa6``). :func:`prepare_offscreen`
sets ``egl`` if nothing imported mujoco yet and the variable is unset. Shadows and
reflections are off (about 18 ms a frame instead of ~100 ms on a laptop-class CPU).
MP4 output uses ``imageio`` with ``imageio-ffmpeg`` (bundles ffmpeg with x264).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

__all__ = ["VideoRecorder", "ViewerHook", "display_available", "prepare_offscreen"]


def prepare_offscreen(backend: str = "egl") -> str:
    """Select the offscreen GL backend (if still possible); returns the one in effect."""
    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", backend)
    return os.environ.get("MUJOCO_GL", "(default)")


def display_available() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class VideoRecorder:
    """Renders a tracking camera every ``1 / fps`` s of simulated time into an MP4."""

    def __init__(self, model, path: str | Path, *, fps: int = 30, width: int = 640, height: int = 480,
                 start_time: float | None = None) -> None:
        import imageio.v2 as imageio
        import mujoco

        self._mujoco = mujoco
        self.path = Path(path)
        self.fps = fps
        self.period = 1.0 / fps
        self.start_time = start_time
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        scene = self.renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = 1.3
        self.camera.azimuth = 135.0
        self.camera.elevation = -18.0
        self.option = mujoco.MjvOption()
        for group in range(6):
            self.option.geomgroup[group] = 1
        self.writer = imageio.get_writer(str(self.path), fps=fps, codec="libx264", quality=7,
                                         macro_block_size=8)
        self._next = None
        self.frames = 0

    def __call__(self, model, data, t: float) -> None:
        if self.start_time is not None and t < self.start_time:
            return
        if self._next is not None and t < self._next:
            return
        self._next = t + self.period if self._next is None else self._next + self.period
        self.camera.lookat[:] = (data.qpos[0], data.qpos[1], 0.2)
        self.renderer.update_scene(data, camera=self.camera, scene_option=self.option)
        self.writer.append_data(self.renderer.render())
        self.frames += 1

    def close(self) -> Path:
        self.writer.close()
        self.renderer.close()
        return self.path


class ViewerHook:
    """Passive MuJoCo viewer, synced at ~60 Hz and paced to real time."""

    def __init__(self, model, data) -> None:
        import mujoco.viewer

        self.handle = mujoco.viewer.launch_passive(model, data)
        self._wall0 = time.perf_counter()
        self._t0: float | None = None
        self._next_sync = 0.0

    def __call__(self, model, data, t: float) -> None:
        if self._t0 is None:
            self._t0 = t
        if t < self._next_sync:
            return
        self._next_sync = t + 1.0 / 60.0
        if not self.handle.is_running():
            return
        self.handle.sync()
        ahead = (t - self._t0) - (time.perf_counter() - self._wall0)
        if ahead > 0:
            time.sleep(ahead)

    def close(self) -> None:
        self.handle.close()
