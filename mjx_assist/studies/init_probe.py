"""How large the initial policy's mean action is under each initialisation, on the task's own inputs.

A freshly initialised Gaussian policy samples around its mean μ(s); if μ is far from zero, every episode
of the first epochs drifts the arm the same way and tips the scoop before anything is learned. This probe
takes the observations of `envs` fresh resets and reports the root mean square of each agent's initial mean
action, over `seeds` initialisations, for the landed init (flax's lecun-normal), Spinning Up's
(PyTorch's nn.Linear) and Spinning Up's with the output layer scaled by ppo.pi_out_scale.

    python -m mjx_assist.studies.init_probe --robot jaco --json docs/bench/init_action_rms_jaco.json
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.agents.methods import METHODS, make_learners
from mjx_assist.config import PPOConfig, TrainConfig
from mjx_assist.envs import ROBOTS, make_env

VARIANTS = {"flax": PPOConfig(init="flax", pi_out_scale=1.0),
            "spinning_up": PPOConfig(init="spinning_up", pi_out_scale=1.0),
            "spinning_up, out x0.01": PPOConfig(init="spinning_up", pi_out_scale=0.01)}


def mean_action_rms(robot: str, method: str, envs: int, seeds: int) -> dict:
    env = make_env(robot)
    obs = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), envs)).obs
    z = jax.random.uniform(jax.random.PRNGKey(1), (envs, 2), minval=-1.0, maxval=1.0)
    out = {}
    for name, ppo in VARIANTS.items():
        learners = make_learners(TrainConfig(method=method, ppo=ppo), env.obs_size, env.action_size)
        rows = []
        for s in range(seeds):
            row = {}
            for agent, lrn in learners.items():
                params = lrn.init(jax.random.fold_in(jax.random.PRNGKey(s), agent == "human")).params
                zz = z[:, :lrn.latent_dim]
                mean, _ = lrn.distribution(params, obs[agent], zz)
                row[agent] = float(jnp.sqrt(jnp.mean(mean**2)))
            rows.append(row)
        out[name] = {a: {"mean": float(np.mean([r[a] for r in rows])), "seeds": [r[a] for r in rows]}
                     for a in learners}
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="jaco", help=f"one of: {', '.join(ROBOTS)}")
    p.add_argument("--method", default="ppo-lppo", help=f"one of: {', '.join(METHODS)}")
    p.add_argument("--envs", type=int, default=256, help="reset observations")
    p.add_argument("--seeds", type=int, default=5, help="initialisations per variant")
    p.add_argument("--json", help="write the result here")
    args = p.parse_args(argv)
    for flag, value, valid in (("robot", args.robot, ROBOTS), ("method", args.method, METHODS)):
        if value not in valid:
            p.error(f"unknown {flag} {value!r}; valid: {', '.join(valid)}")
    if args.envs < 1 or args.seeds < 1:
        p.error("--envs and --seeds must be at least 1")
    result = {"robot": args.robot, "method": args.method, "envs": args.envs,
              "rms_mean_action": mean_action_rms(args.robot, args.method, args.envs, args.seeds)}
    for name, agents in result["rms_mean_action"].items():
        print(f"{name:24s} " + "  ".join(f"{a} {v['mean']:.4f}" for a, v in agents.items()))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
