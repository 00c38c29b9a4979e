"""Shared, compiled-once env functions: the CPU MJX path compiles slowly, so every test reuses these."""

from __future__ import annotations

import os

# A persistent compilation cache outside the checkout, so that a fresh clone (CI) reuses what earlier runs
# on this machine compiled; set JAX_COMPILATION_CACHE_DIR to use another place.
_CACHE_HOME = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(_CACHE_HOME, "mjx_assist", "jax"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "2")

import jax
import jax.numpy as jnp
import pytest

from mjx_assist import ROBOTS, make_env

BATCH = 2


class Compiled:
    """An env with jitted, vmapped reset and step (batch of BATCH); impl="warp" sizes MuJoCo Warp's
    contact buffer for that batch."""

    def __init__(self, robot, human="active", impl="jax"):
        self.env = make_env(robot, human=human, impl=impl, worlds=BATCH if impl == "warp" else None)
        self.reset = jax.jit(jax.vmap(self.env.reset))
        self.step = jax.jit(jax.vmap(self.env.step))

    def zeros(self, batch=BATCH):
        return {"robot": jnp.zeros((batch, 7)), "human": jnp.zeros((batch, 4))}

    def start(self, seed=0, batch=BATCH):
        return self.reset(jax.random.split(jax.random.PRNGKey(seed), batch))


_cache: dict = {}


def compiled(robot, human="active", impl="jax") -> Compiled:
    if (robot, human, impl) not in _cache:
        _cache[(robot, human, impl)] = Compiled(robot, human, impl)
    return _cache[(robot, human, impl)]


# Jaco by default; the other robots differ only in their scene and run with `-m robots` (pyproject.toml
# deselects them otherwise: each robot compiles its own reset and step).
DEFAULT_ROBOT = "jaco"
ROBOT_PARAMS = [pytest.param(r, marks=() if r == DEFAULT_ROBOT else pytest.mark.robots) for r in sorted(ROBOTS)]


@pytest.fixture(scope="session", params=ROBOT_PARAMS)
def robot_env(request) -> Compiled:
    return compiled(request.param)


@pytest.fixture(scope="session")
def jaco() -> Compiled:
    return compiled("jaco")
