"""mjx_assist: Assistive Gym's feeding tasks in MuJoCo MJX, and multi-agent learners for them."""

import ctypes.util
import os

# Offscreen rendering needs the GL backend chosen before mujoco is imported; EGL works headless (GPU or
# Mesa). Only where libEGL exists: elsewhere mujoco fails to import with MUJOCO_GL=egl.
if "MUJOCO_GL" not in os.environ and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"

from mjx_assist.envs import ROBOTS, make_env  # noqa: E402

__all__ = ["ROBOTS", "make_env"]
