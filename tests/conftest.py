"""Shared, compiled-once env functions: the CPU MJX path compiles slowly, so every test reuses these."""

from __future__ import annotations

import os

# A persistent compilation cache outside the checkout, so that a fresh clone (CI) reuses what earlier runs
# on this machine compiled; set JAX_COMPILATION_CACHE_DIR to use another place.
_CACHE_HOME = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(_CACHE_HOME, "mjx_assist", "jax"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "2")
# The suite's time is XLA compiling MJX programs on the CPU. Two settings make that cheaper at the same run time
# for the tests' tiny batches (Jaco's batch-2 reset and step alone on 2 cores, 2026-12-17, two runs each):
# LLVM's level 1 instead of 3 (step 42 s instead of 53 s; level 0 runs 3x slower), and XLA's older fusion
# emitters instead of the MLIR ones (reset 35-42 s -> 23-25 s, step 61-64 s -> 31-41 s, 20 steps 0.6 s ->
# 0.4-0.6 s). Subprocesses (train.py, eval.py, the protocol) inherit them; a flag the caller sets wins.
_TEST_XLA_FLAGS = {"xla_backend_optimization_level": "1", "xla_cpu_use_fusion_emitters": "false"}
for _name, _value in _TEST_XLA_FLAGS.items():
    if _name not in os.environ.get("XLA_FLAGS", ""):
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + f" --{_name}={_value}").strip()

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


# Files by their cold-cache time, slowest first (measured 2026-12-17, 2 cores): with `-n 2 --dist loadfile
# --no-loadscope-reorder` (the README's command) the two workers start on the longest files and the short
# ones fill in after, so neither worker is left with a long file at the end.
_SLOWEST_FIRST = ("test_train_cli.py", "test_integrations.py", "test_protocol.py", "test_training.py", "test_td3.py",
                  "test_sharding.py", "test_env.py", "test_warp.py", "test_cli.py", "test_parity.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(_SLOWEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: a file's tests stay in order
