"""Does PPO keep a good caregiver once it has one? Training started from the feeder's clone, beside a fresh start.

The clone probe shows that a network of the caregiver policy's size, fitted to the scripted feeder, feeds
from the wrapped observation. Whether the learners' gap to the paper is one of finding such a policy or of
keeping it is told by starting the training from it: this probe fits the clone (`clone_probe.fit` on
`demos` feeder episodes), writes it into the caregiver's policy mean of a fresh training carry (log-std,
value function, receiver and optimiser states as initialised), and runs `epochs` epochs of the chosen
method; the same carry without the clone runs beside it as the control. Every other setting is the preset's.

    python -m mjx_assist.studies.warm_start_probe --robot jaco --method ppo-ppo --epochs 12 --json out.json

With the paper preset (20 envs x 200 steps) every epoch ends each env's episode once, so each row is the
mean of 20 whole episodes. On the 2-core CPU machine the default run (two starts of 12 epochs) takes
about nine minutes.
"""

from __future__ import annotations

import argparse
import json

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.agents.methods import METHODS
from mjx_assist.config import PRESETS, EnvConfig, TrainConfig
from mjx_assist.envs import ROBOTS, make_env
from mjx_assist.studies.clone_probe import add_clone_args, collect, fit
from mjx_assist.training import Trainer

COLUMNS = ("return", "eaten", "spilled", "task_success", "distance")


def with_clone(carry, clone_params):
    """The carry with the caregiver's policy mean (every seed) replaced by the clone's MLP."""
    robot = carry.agents["robot"]
    pi = robot.params["pi"]
    seeds = jax.tree.leaves(pi)[0].shape[0]
    mlp = jax.tree.map(lambda x: jnp.broadcast_to(x, (seeds,) + x.shape), clone_params["params"])
    shapes = lambda tree: jax.tree.map(lambda x: x.shape, tree)
    if shapes(mlp) != shapes(pi["params"]["MLP_0"]):
        raise ValueError("the clone's network does not match the caregiver's policy network")
    pi = {"params": {**pi["params"], "MLP_0": mlp}}
    agents = dict(carry.agents, robot=robot.replace(params={**robot.params, "pi": pi}))
    return carry.replace(agents=agents)


def probe(robot: str, method: str, preset: str, epochs: int, demos: int, noise: float, seed: int,
          fit_steps: int, report=print) -> dict:
    env = make_env(robot)
    k_demo, k_fit = jax.random.split(jax.random.PRNGKey(seed + 1000))  # not the training's keys
    obs, actions = collect(env, demos, k_demo, noise)
    _, clone = fit(obs.reshape(-1, obs.shape[-1]), actions.reshape(-1, actions.shape[-1]), k_fit, steps=fit_steps)
    base = TrainConfig.preset(preset, method=method, env=EnvConfig(robot=robot), seed=seed)
    cfg = base.with_run(total_steps=epochs * base.run.num_envs * base.run.steps_per_env)
    trainer = Trainer(cfg, env=env)
    fresh = trainer.init(seed)
    # a copy: the jitted run donates its carry, and the two starts share every leaf but the clone's
    starts = {"clone": with_clone(jax.tree.map(jnp.copy, fresh), clone), "fresh": fresh}
    curves = {}
    for name, carry in starts.items():
        rows = []
        for epoch in range(epochs):
            carry, metrics = trainer.run(carry, 1)
            m = jax.device_get(metrics)
            rows.append({k: float(np.nanmean(m[f"train/episode_{k}"][0])) for k in COLUMNS})
            report(f"{name} epoch {epoch + 1:3d}: " + "  ".join(f"{k} {v:8.2f}" for k, v in rows[-1].items()))
        curves[name] = rows
    return {"robot": robot, "method": method, "preset": preset, "epochs": epochs, "demos": demos, "noise": noise,
            "seed": seed, "fit_steps": fit_steps, "steps_per_epoch": cfg.run.num_envs * cfg.run.steps_per_env,
            "curves": curves}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_clone_args(p, "feeder episodes the clone is fitted to")
    p.add_argument("--method", default="ppo-ppo", help=f"one of: {', '.join(METHODS)}")
    p.add_argument("--preset", default="paper", help=f"one of: {', '.join(PRESETS)}")
    p.add_argument("--epochs", type=int, default=12)
    args = p.parse_args(argv)
    for flag, value, valid in (("robot", args.robot, ROBOTS), ("method", args.method, METHODS),
                               ("preset", args.preset, PRESETS)):
        if value not in valid:
            p.error(f"unknown {flag} {value!r}; valid: {', '.join(valid)}")
    if args.epochs < 1 or args.demos < 1 or args.fit_steps < 1 or args.noise < 0:
        p.error("--epochs, --demos and --fit-steps must be at least 1, --noise at least 0")
    out = probe(args.robot, args.method, args.preset, args.epochs, args.demos, args.noise, args.seed, args.fit_steps)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
