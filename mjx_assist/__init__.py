"""mjx_assist: Assistive Gym's feeding tasks in MuJoCo MJX, and multi-agent learners for them."""

import ctypes.util
import importlib.util
import os

# Offscreen rendering needs the GL backend chosen before mujoco is imported; EGL works headless (GPU or
# Mesa). Only where libEGL exists: elsewhere mujoco fails to import with MUJOCO_GL=egl.
if "MUJOCO_GL" not in os.environ and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"

from mjx_assist import quiet_import

quiet_import.import_mjx()  # before anything else imports it: without mujoco-mjx's "Failed to import warp" lines

from mjx_assist.envs import ENV_IDS, ROBOTS, make_env

# Gymnasium ids (mjx_assist/FeedingJaco-v1, ...) exist once the package is imported, where gymnasium is installed
# (the `gym` extra); registering builds nothing.
if importlib.util.find_spec("gymnasium") is not None:
    from mjx_assist.integrations.gym_registration import register_envs as _register_gym_envs

    _register_gym_envs()

__all__ = ["ENV_IDS", "ROBOTS", "TrainConfig", "make_env", "train"]


def __getattr__(name):
    # the learners (orbax, optax, flax) load only when asked for
    if name == "train":
        from mjx_assist.training import train

        return train
    if name == "TrainConfig":
        from mjx_assist.config import TrainConfig

        return TrainConfig
    raise AttributeError(f"module 'mjx_assist' has no attribute {name!r}")
