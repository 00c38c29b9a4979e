"""Offscreen rendering of feeding states with `mujoco.Renderer` (EGL or OSMesa; MUJOCO_GL picks).

`python -m mjx_assist.render --robot all --stills docs/images` writes one still per robot;
`--video out.mp4` also renders a rollout (needs the `video` extra: imageio with ffmpeg).
"""

from __future__ import annotations

import argparse
import copy
import pathlib

import jax
import mujoco
import numpy as np

from mjx_assist.envs import ROBOTS, make_env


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


def rollout_frames(env, key, steps: int, renderer: StateRenderer, policy=None) -> list[np.ndarray]:
    """Frames of one episode's first `steps` steps under `policy(obs, key) -> action` (default: zeros)."""
    reset, step = jax.jit(env.reset), jax.jit(env.step)
    state = reset(key)
    frames = [renderer(state)]
    for t in range(steps):
        if policy is None:
            action = {"robot": np.zeros(7, np.float32), "human": np.zeros(4, np.float32)}
        else:
            action = policy(state.obs, jax.random.fold_in(key, t))
        state = step(state, action)
        frames.append(renderer(state))
    return frames


def write_video(frames, path, fps: int = 10):
    try:
        import imageio.v2 as imageio
    except ImportError as e:  # pragma: no cover - depends on the optional extra
        raise SystemExit("writing MP4 needs the video extra: pip install 'mjx_assist[video]'") from e
    imageio.mimsave(str(path), frames, fps=fps, macro_block_size=1)


def write_png(frame, path):
    import imageio.v2 as imageio

    imageio.imwrite(str(path), frame)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", nargs="+", default=["all"])
    p.add_argument("--stills", default="docs/images", help="folder for one still per robot")
    p.add_argument("--video", help="MP4 path of a rollout of the first robot")
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    robots = list(ROBOTS) if args.robot == ["all"] else args.robot
    for r in robots:
        if r not in ROBOTS:
            p.error(f"unknown robot {r!r}; valid robots: {', '.join(ROBOTS)}")
    out = pathlib.Path(args.stills)
    out.mkdir(parents=True, exist_ok=True)
    for i, robot in enumerate(robots):
        env = make_env(robot)
        renderer = StateRenderer(env)
        key = jax.random.PRNGKey(args.seed)
        state = jax.jit(env.reset)(key)
        write_png(renderer(state), out / f"still_{robot}.png")
        print(f"wrote {out / f'still_{robot}.png'}")
        if args.video and i == 0:
            write_video(rollout_frames(env, key, args.steps, renderer), args.video)
            print(f"wrote {args.video}")
        renderer.close()


if __name__ == "__main__":
    main()
