"""Moving states between the MJX env and its PyBullet twins."""

from __future__ import annotations

import jax
import numpy as np
from mujoco import mjx

from mjx_assist.parity.twin import Twin


class Twins:
    """One twin per gender of a robot's scene, made on first use (a batch mixes both genders)."""

    def __init__(self, robot: str):
        self.robot = robot
        self._twins: dict[str, Twin] = {}

    def __getitem__(self, gender: str) -> Twin:
        if gender not in self._twins:
            self._twins[gender] = Twin(self.robot, gender)
        return self._twins[gender]

    def close(self):
        for t in self._twins.values():
            t.close()
        self._twins.clear()


def unbatch(state, b: int):
    """Environment b of a batched FeedingState, as numpy arrays (MuJoCo Warp's buffers that all envs share
    stay whole: mjx.Data's indexing knows them)."""

    def pick(x):
        if isinstance(x, mjx.Data):
            return jax.tree.map(np.asarray, x[b])
        return np.asarray(x[b])

    return jax.tree.map(pick, state, is_leaf=lambda x: isinstance(x, mjx.Data))


def load_into_twin(twins: Twins, state) -> Twin:
    """Copy one (unbatched) MJX FeedingState into the twin of its gender and return that twin."""
    info = state.info
    twin = twins["female" if bool(info["female"]) else "male"]
    twin.set_state(
        state.data.qpos, state.data.qvel, info["base_pos"], info["base_quat"], info["human_lo"], info["human_hi"]
    )
    return twin
