"""Per-robot task constants from the spec (sections 3.1 and 3.3); everything geometric lives in the MJCF."""

from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class RobotSpec:
    name: str
    # World orientation (rpy) of the end-effector link at the initial configuration.
    ee_rpy: tuple[float, float, float]
    # Observation frame ("robot frame") in the URDF base link frame: Sawyer's PyBullet base is its
    # inertial frame, 10 cm behind and 7 cm above `base`.
    obs_frame_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # Free-standing robots: PyBullet base-pose search (position of the obs frame, yaw); None = fixed mount.
    base_offset: tuple[float, float, float] | None = None
    # Fixed mount pose (world) of the base link for wheelchair-mounted robots.
    mount_pos: tuple[float, float, float] | None = None
    mount_yaw: float = 0.0
    # Upstream solves Baxter's IK over half its joint ranges.
    ik_range_scale: float = 1.0
    # IK acceptance error (m and quaternion distance); Jaco's init is stricter than the base search.
    ik_tol: float = 0.03


ROBOTS: dict[str, RobotSpec] = {
    "pr2": RobotSpec("pr2", (math.pi / 2, 0.0, 0.0), base_offset=(0.1, 0.2, 0.0)),
    "jaco": RobotSpec(
        "jaco",
        (math.pi / 2, 0.0, math.pi / 2),
        mount_pos=(-0.35, -0.30, 0.36),
        mount_yaw=-math.pi / 2,
        ik_tol=0.01,
    ),
    "baxter": RobotSpec(
        "baxter", (math.pi / 2, 0.0, math.pi / 2), base_offset=(0.0, 0.2, 0.925), ik_range_scale=0.5
    ),
    "sawyer": RobotSpec(
        "sawyer",
        (math.pi / 2, 0.0, math.pi / 2),
        obs_frame_offset=(-0.1, 0.0, 0.07),
        base_offset=(-0.1, 0.2, 0.975),
    ),
}

ROBOT_JOINTS = tuple(f"robot_joint_{i}" for i in range(1, 8))
HUMAN_JOINTS = ("human_neck", "human_head_x", "human_head_y", "human_head_z")
NUM_FOOD = 8


def robot_spec(name: str) -> RobotSpec:
    if name not in ROBOTS:
        raise ValueError(f"unknown robot {name!r}; valid robots: {', '.join(ROBOTS)}")
    return ROBOTS[name]


def rpy_to_matrix(rpy) -> np.ndarray:
    """Fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll), as PyBullet and URDF use it."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
