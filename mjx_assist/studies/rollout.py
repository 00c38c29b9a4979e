"""Whole episodes of a batch of envs in one jitted scan, with per-term sums.

`python -m mjx_assist.studies.rollout --robot jaco --envs 8 --policy random` prints the mean episode return and
the sum of each reward term, the numbers the spec gives for upstream under uniform random actions;
`--policy feeder` runs the scripted caregiver of `feeder.py`.
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.envs import EPISODE_STEPS, ROBOTS, make_env
from mjx_assist.envs import reward as reward_lib

POLICIES = ("random", "zero", "feeder")


def scripted_policy(name: str, env=None, noise: float = 0.0):
    """random / zero: both agents; feeder: the scripted caregiver of `feeder.py` (needs `env`; `noise`: std of
    Gaussian noise on its actions), still person."""
    if name not in POLICIES:
        raise ValueError(f"unknown policy {name!r}; valid: {', '.join(POLICIES)}")
    if name == "feeder":
        if env is None:
            raise ValueError("the feeder policy needs the env it acts in")
        from mjx_assist.studies.feeder import make_feeder

        return make_feeder(env, noise=noise)

    def act(obs, key):
        batch = obs["robot"].shape[0]
        if name == "zero":
            return {"robot": jnp.zeros((batch, 7)), "human": jnp.zeros((batch, 4))}
        kr, kh = jax.random.split(key)
        return {
            "robot": jax.random.uniform(kr, (batch, 7), minval=-1, maxval=1),
            "human": jax.random.uniform(kh, (batch, 4), minval=-1, maxval=1),
        }

    return act


def make_episodes(env, num_envs: int, policy):
    """A jitted function key -> per-env episode sums: return, each term, counts, task success."""

    def run(key):
        key_reset, key_act = jax.random.split(key)
        state = jax.vmap(env.reset)(jax.random.split(key_reset, num_envs))

        def body(state, key):
            state = jax.vmap(env.step)(state, policy(state.obs, key))
            return state, (state.reward, state.metrics)

        state, (rewards, metrics) = jax.lax.scan(body, state, jax.random.split(key_act, EPISODE_STEPS))
        out = {"return": rewards.sum(0), **{k: v.sum(0) for k, v in metrics.items()}}
        out["task_success"] = state.info["task_success"]
        return out

    return jax.jit(run)


def summarise(sums: dict) -> dict:
    return {k: (float(np.mean(v)), float(np.std(v))) for k, v in sums.items()}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", choices=list(ROBOTS))
    p.add_argument("--envs", type=int, default=8)
    p.add_argument("--policy", default="random", choices=POLICIES)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--noise", type=float, default=0.0, help="feeder only: std of Gaussian noise on its actions")
    p.add_argument("--json", help="write the summary here")
    args = p.parse_args(argv)
    if args.envs < 1:
        p.error("--envs must be at least 1")
    if args.noise < 0 or (args.noise > 0 and args.policy != "feeder"):
        p.error("--noise must be at least 0, and only the feeder takes it")
    env = make_env(args.robot)
    sums = make_episodes(env, args.envs, scripted_policy(args.policy, env, args.noise))(jax.random.PRNGKey(args.seed))
    summary = summarise(jax.device_get(sums))
    noise = f" + N(0, {args.noise:g}²)" if args.noise else ""
    print(f"{args.robot}, {args.envs} episodes, {args.policy}{noise} actions:")
    for k in ("return", *reward_lib.TERMS, "eaten", "spilled", "hit", "task_success"):
        mean, std = summary[k]
        print(f"  {k:14s} {mean:9.3f} ± {std:.3f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"robot": args.robot, "policy": args.policy, "noise": args.noise, "envs": args.envs,
                       "summary": summary}, f, indent=1)


if __name__ == "__main__":
    main()
