"""Runs Gymnasium's env_checker on every registered id (the tests cover two; each robot compiles its own
programs, about two minutes a robot on a 2-core CPU). Output of 2026-12-16: docs/bench/check_env_all_ids.txt."""

import os
import time

os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.expanduser("~/.cache/mjx_assist/jax"))

import gymnasium
from gymnasium.utils.env_checker import check_env

from mjx_assist import ENV_IDS  # importing mjx_assist registers the ids

for name in ENV_IDS:
    t = time.time()
    check_env(gymnasium.make(f"mjx_assist/{name}").unwrapped)
    print(name, "check_env passed", f"{time.time() - t:.0f} s", flush=True)
