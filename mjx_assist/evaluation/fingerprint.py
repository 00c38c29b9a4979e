"""What a stored evaluation was computed with, beside the policies: the env (its compiled scenes, reward
weights, modes and initial-state bank) and the code that plays an episode. A cached result whose env or code
fingerprint differs from the current one is computed again, never served."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import pathlib

import numpy as np

_PACKAGE = pathlib.Path(__file__).resolve().parents[1]
# the code an episode's numbers depend on: the env, the learners' networks, this engine (not eval.py's
# command line, which only chooses what the engine plays)
_CODE_DIRS = ("envs", "agents", "evaluation")
_NOT_PLAYED = ("evaluation/cli.py",)


def env_fingerprint(env) -> str:
    """A hash of what the env computes: for the feeding env its MuJoCo models (binary), reward weights,
    person mode, angle form and bank; for another env its class and any `fingerprint` it declares."""
    h = hashlib.sha1(f"{type(env).__module__}.{type(env).__qualname__}".encode())
    models = getattr(env, "mj_model", None) or {}
    for name in sorted(models):
        import mujoco

        buf = np.empty(mujoco.mj_sizeModel(models[name]), np.uint8)
        mujoco.mj_saveModel(models[name], None, buf)
        h.update(name.encode() + buf.tobytes())
    weights = getattr(env, "weights", None)
    if dataclasses.is_dataclass(weights):
        h.update(json.dumps(dataclasses.asdict(weights), sort_keys=True).encode())
    for attr in ("human_active", "robot_angles", "episode_steps", "fingerprint"):
        h.update(f"{attr}={getattr(env, attr, None)!r}".encode())
    if getattr(env, "impl", "jax") != "jax":  # the JAX env's fingerprints stay those computed before Warp came
        h.update(f"impl={env.impl}".encode())
    if getattr(env, "warp_deterministic", False):
        h.update(b"warp_deterministic")
    for name, array in sorted((getattr(env, "bank", None) or {}).items()):
        h.update(name.encode() + np.ascontiguousarray(np.asarray(array)).tobytes())
    return h.hexdigest()[:20]


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A hash of the source of the env, the learners and the evaluation engine."""
    h = hashlib.sha1()
    for d in _CODE_DIRS:
        for path in sorted((_PACKAGE / d).rglob("*.py")):
            if str(path.relative_to(_PACKAGE)) in _NOT_PLAYED:
                continue
            h.update(str(path.relative_to(_PACKAGE)).encode() + path.read_bytes())
    return h.hexdigest()[:20]
