"""A trained run's config, learners and policy parameters, reloaded from its newest checkpoint."""

from __future__ import annotations

import dataclasses
import hashlib
import pathlib

import jax
import numpy as np

from mjx_assist.agents.methods import make_learners
from mjx_assist.envs import env_for
from mjx_assist.training import checkpoint as ckpt_lib


ACTORS = ("online", "average")


class LoadedRun:
    """A run's config, learners and policy parameters (leading seed axis) from its latest checkpoint (or
    checkpoint `step`). actor="average": a TD3 run's slow average of its actor (`td3.average_polyak`) acts
    in place of the online actor."""

    def __init__(self, run_dir, env=None, impl: str | None = None, actor: str = "online", step: int | None = None):
        self.dir = pathlib.Path(run_dir)
        if not self.dir.is_dir():
            raise ckpt_lib.CheckpointError(f"no run directory {run_dir}")
        self.cfg = ckpt_lib.read_config(self.dir)
        if actor not in ACTORS:
            raise ValueError(f"unknown actor {actor!r}; valid: {', '.join(ACTORS)}")
        if actor == "average" and not self.cfg.td3.average_polyak > 0:
            raise ValueError(f"{run_dir} kept no average of its actor (td3.average_polyak is 0; train.py "
                             "--average-polyak keeps one)")
        self.actor = actor
        # impl: play the policies on another physics backend than they were trained on (the same scene and
        # observation either way: a check that what was learnt on one carries over to the other)
        e = self.cfg.env if impl is None else dataclasses.replace(self.cfg.env, impl=impl)
        self.env_cfg = e
        # a shared env serves only a run that observes as it does (the checkpoint holds both agents' inputs);
        # an env that names no robot (the tests' probe task) is the caller's choice
        wanted = (e.robot, e.robot_angles, e.impl)
        if env is None or tuple(getattr(env, k, w) for k, w in zip(("robot", "robot_angles", "impl"), wanted)) != wanted:
            # under Warp, the training batch sizes the contact buffer; the engine's chunks stay within it
            env = env_for(e, self.cfg.run.num_envs * self.cfg.run.num_seeds if e.impl == "warp" else None)
        self.env = env
        self.learners = make_learners(self.cfg, self.env.obs_size, self.env.action_size)
        like = jax.eval_shape(self._init_policies)
        store = ckpt_lib.Checkpoints(self.dir)
        try:
            if step is not None and step not in store.steps():
                raise ckpt_lib.CheckpointError(f"{run_dir} has no checkpoint {step} (it has "
                                               f"{', '.join(map(str, store.steps())) or 'none'})")
            self.params, self.meta = store.restore_policies(like, step)
        except ckpt_lib.CheckpointError as e:
            # no silent fallback: results must belong to the checkpoint they are reported for
            if str(e).startswith("cannot read") and len(store.steps()) > 1:
                e = ckpt_lib.CheckpointError(f"{e} (train.py --resume {run_dir} sets it aside and trains again "
                                             "from the newest readable checkpoint)")
            raise e from None
        finally:
            store.close()
        if actor == "average":  # what acts is "pi"; the online actor is kept under its own name
            self.params = {a: {**p, "pi": p["pi_average"], "pi_average": p["pi"]} for a, p in self.params.items()}

    def _init_policies(self):
        keys = jax.random.split(jax.random.PRNGKey(0), self.cfg.run.num_seeds)
        # what the policies-only checkpoints hold (`policy_params`: a TD3 method's actors, not its critics)
        return {a: lrn.policy_params(jax.vmap(lrn.init)(keys)) for a, lrn in self.learners.items()}

    @property
    def num_seeds(self):
        return self.cfg.run.num_seeds


def seed_params(run, agent: str, seed: int):
    return jax.tree.map(lambda x: x[seed], run.params[agent])


def checkpoint_id(run, seed: int) -> dict:
    """What identifies the policies of one seed of a run: a hash of their parameters, with the run's
    config (less where it lives and how it was sharded) and checkpoint epoch for the reader. A run that is
    moved or renamed keeps its results; one trained anew differently does not."""
    cfg = run.cfg.with_run(run_dir="", devices=1, keep_checkpoints=1)
    digest = hashlib.sha1()
    for agent in sorted(run.params):
        for leaf in jax.tree.leaves(seed_params(run, agent, seed)):
            digest.update(np.ascontiguousarray(np.asarray(leaf)).tobytes())
    return {"params": digest.hexdigest()[:20], "config": hashlib.sha1(cfg.to_json().encode()).hexdigest()[:16],
            "method": run.cfg.method, "seed": seed, "epoch": int(run.meta["epoch"]),
            "env_steps": int(run.meta["env_steps"])}
