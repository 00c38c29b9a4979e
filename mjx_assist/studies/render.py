"""Stills and a rollout video of the feeding scenes (the renderer itself: mjx_assist/envs/render.py).

`python -m mjx_assist.studies.render --robot all --stills docs/images` writes one still per robot;
`--video out.mp4` also renders a rollout (needs the `video` extra: imageio with ffmpeg).
"""

from __future__ import annotations

import argparse
import pathlib

import jax
import numpy as np

from mjx_assist.envs import ROBOTS, make_env
from mjx_assist.envs.render import StateRenderer, write_png, write_video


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
