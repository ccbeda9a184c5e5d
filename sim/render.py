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

__all__ = ["VideoRecorder", "ViewerHook", "display_available", "filmstrip_from_log", "main", "prepare_offscreen"]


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


def filmstrip_from_log(log: dict, path: str | Path, *, frames: int = 6, width: int = 360, height: int = 270) -> Path:
    """One PNG of ``frames`` key frames (side view following the base), evenly spaced over
    the gait phase of ``log``, side by side; the pose of every frame is the logged one
    (base position and orientation, leg joints), shown on the run's terrain."""
    import imageio.v2 as imageio
    import mujoco
    import numpy as np

    from .models import build_sim_model
    from .terrain import Terrain

    terrain = Terrain.parse(str(log["terrain"])) if "terrain" in log else Terrain()
    sim = build_sim_model(str(log["robot"]), terrain=terrain)
    data = mujoco.MjData(sim.model)
    gait = np.flatnonzero(log["phase"] == 2)
    picks = gait[np.linspace(0, gait.size - 1, frames).round().astype(int)] if gait.size else [len(log["t"]) - 1]
    renderer = mujoco.Renderer(sim.model, height=height, width=width)
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance, camera.azimuth, camera.elevation = 1.6, 90.0, -12.0
    option = mujoco.MjvOption()
    for group in range(6):
        option.geomgroup[group] = 1
    images = []
    for i in picks:
        data.qpos[:] = sim.qpos_for(base_position=log["base_position_w"][i], base_quat_wxyz=log["base_quat_wxyz"][i],
                                    q_legs=log["q_legs"][i])
        mujoco.mj_forward(sim.model, data)
        camera.lookat[:] = (data.qpos[0], data.qpos[1], data.qpos[2] - 0.1)
        renderer.update_scene(data, camera=camera, scene_option=option)
        images.append(renderer.render().copy())
    renderer.close()
    path = Path(path)
    imageio.imwrite(str(path), np.concatenate(images, axis=1))
    return path


def main(argv=None) -> int:
    """``python -m mpcgen.sim.render LOG.npz OUT.png [FRAMES]``: a filmstrip of a saved log."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) not in (2, 3):
        print("usage: python -m mpcgen.sim.render LOG.npz OUT.png [FRAMES]", file=sys.stderr)
        return 2
    prepare_offscreen()
    from .simulate import load_log

    out = filmstrip_from_log(load_log(args[0]), args[1], frames=int(args[2]) if len(args) == 3 else 6)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
