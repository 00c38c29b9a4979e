"""Measurements for docs/fidelity.md: joint step response (rad per env step with |a| = 1 held for ten steps,
first step and steady state), to compare with the table of spec section 1.1.

`python -m mjx_assist.studies.fidelity --robot jaco`
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.envs import ROBOTS, make_env

STEPS = 10


def step_response(robot: str, seed: int = 0, sign: float = 1.0) -> dict:
    """For each robot joint (one at a time, in separate envs of one batch) the per-step motion under a = sign."""
    env = make_env(robot)
    n = 7
    keys = jnp.stack([jax.random.PRNGKey(seed)] * n)
    state = jax.vmap(env.reset)(keys)
    # the same start for every joint's env; hold the person's head still (zero action)
    a_r = sign * jnp.eye(n)
    action = {"robot": a_r, "human": jnp.zeros((n, 4))}
    step = jax.jit(jax.vmap(env.step))
    q = [np.asarray(state.data.qpos[:, env.r_qadr])]
    for _ in range(STEPS):
        state = step(state, action)
        q.append(np.asarray(state.data.qpos[:, env.r_qadr]))
    q = np.stack(q)  # [T+1, joint env, joint]
    moved = np.abs(np.diff(q, axis=0))[:, np.arange(n), np.arange(n)]  # [T, joint]
    return {"robot": robot, "first": moved[0].round(4).tolist(), "steady": moved[-1].round(4).tolist()}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", nargs="+", default=list(ROBOTS))
    p.add_argument("--json")
    args = p.parse_args(argv)
    rows = [step_response(r) for r in args.robot]
    for r in rows:
        print(r["robot"], " ".join(f"{a:.3f}->{b:.3f}" for a, b in zip(r["first"], r["steady"])), flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
