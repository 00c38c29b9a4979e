"""Offscreen rendering of feeding states with `mujoco.Renderer` (EGL or OSMesa; MUJOCO_GL picks), and
writing frames as MP4 (the `video` extra: imageio with ffmpeg) or PNG. Depends on mujoco only, so that the
env (`FeedingEnv.render`), the Gymnasium adapter and the studies all use it without an import circle.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np


class StateRenderer:
    """Draws single (unbatched) FeedingStates of one env; keeps a GL context per gender."""

    def __init__(self, env, width: int = 640, height: int = 480):
        self.env = env
        self.width, self.height = width, height
        self._models = {g: _copy(m) for g, m in env.mj_model.items()}
        self._data = {g: mujoco.MjData(m) for g, m in self._models.items()}
        self._renderers = {}
        self.camera = mujoco.MjvCamera()
        self.camera.lookat[:] = (-0.12, -0.42, 1.08)
        self.camera.distance = 1.25
        self.camera.azimuth = 120.0
        self.camera.elevation = -22.0

    def __call__(self, state) -> np.ndarray:
        gender = "female" if bool(state.info["female"]) else "male"
        m, d = self._models[gender], self._data[gender]
        base = m.body("robot_base").id
        m.body_pos[base] = np.asarray(state.info["base_pos"])
        m.body_quat[base] = np.asarray(state.info["base_quat"])
        d.qpos[:] = np.asarray(state.data.qpos)
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        if gender not in self._renderers:
            self._renderers[gender] = mujoco.Renderer(m, self.height, self.width)
        r = self._renderers[gender]
        r.update_scene(d, camera=self.camera)
        return r.render().copy()

    def close(self):
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()


def _copy(m: mujoco.MjModel) -> mujoco.MjModel:
    # a private model: the renderer sets the base pose on it
    return copy.copy(m)


def write_video(frames, path, fps: int = 10):
    try:
        import imageio.v2 as imageio
    except ImportError as e:  # pragma: no cover - depends on the optional extra
        raise SystemExit("writing MP4 needs the video extra: pip install 'mjx_assist[video]'") from e
    imageio.mimsave(str(path), frames, fps=fps, macro_block_size=1)


def write_png(frame, path):
    import imageio.v2 as imageio

    imageio.imwrite(str(path), frame)
