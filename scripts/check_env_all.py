"""Runs gymnasium's env_checker on every registered id (the tests cover two; each id compiles its own robot, about
two minutes a robot on a 2-core CPU). Output of 2026-12-16: docs/bench/check_env_all_ids.txt."""
import os, time
os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.expanduser("~/.cache/mjx_assist/jax"))
import gymnasium
import mjx_assist
from mjx_assist import ENV_IDS
from gymnasium.utils.env_checker import check_env
for name in ENV_IDS:
    t = time.time()
    env = gymnasium.make(f"mjx_assist/{name}")
    check_env(env.unwrapped)
    print(name, "check_env passed", f"{time.time() - t:.0f} s", flush=True)
