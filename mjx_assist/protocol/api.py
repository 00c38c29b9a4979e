"""The parts of mjx_assist that the protocol uses, imported in this one place: when a module moves (the
checkpoint store, the renderer), only this file changes."""

from __future__ import annotations

from mjx_assist import ROBOTS, make_env
from mjx_assist.envs import env_for
from mjx_assist.agents.methods import METHODS, Method
from mjx_assist.config import KERNEL_FIELDS, PRESETS, EnvConfig, TrainConfig, kernel_args
from mjx_assist.envs.physics import IMPLS
from mjx_assist.evaluation import Engine, LoadedRun
from mjx_assist.evaluation.engine import CHUNK_ENVS
from mjx_assist.evaluation.runs import ACTORS
from mjx_assist.training import train
from mjx_assist.training.checkpoint import CheckpointError, Checkpoints, read_config


def latest_epoch(run_dir) -> int | None:
    """Epoch of the newest complete checkpoint of a run dir, None if it has none."""
    store = Checkpoints(run_dir)
    try:
        return store.latest_step()
    finally:
        store.close()


def state_renderer(env, width: int, height: int):
    from mjx_assist.envs.render import StateRenderer  # needs a GL context: only with --figures

    return StateRenderer(env, width, height)


def write_video(frames, path, fps: int = 10):
    from mjx_assist.envs.render import write_video as write

    write(frames, path, fps=fps)


__all__ = ["ACTORS", "CHUNK_ENVS", "IMPLS", "KERNEL_FIELDS", "METHODS", "PRESETS", "ROBOTS", "CheckpointError",
           "Engine", "EnvConfig", "LoadedRun", "Method", "TrainConfig", "env_for", "kernel_args", "latest_epoch",
           "make_env", "read_config", "state_renderer", "train", "write_video"]
