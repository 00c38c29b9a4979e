"""Deterministic evaluation episodes of one caregiver seed with one receiver seed, and the cache of their
results keyed by the checkpoints they used (an interrupted protocol computes nothing twice)."""

from __future__ import annotations

import hashlib
import json
import pathlib

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.protocol.api import METHODS, LoadedRun, make_episodes
from mjx_assist.protocol.files import jsonable, read_json, write_json


def seed_params(run: LoadedRun, agent: str, seed: int):
    return jax.tree.map(lambda x: x[seed], run.params[agent])


class Episodes:
    """Runs `make_episodes` for pairings. Its function (three jitted programs) is built once per kind of
    caregiver and receiver network, env, episode count and extra sums, and serves every run with those
    networks: the parameters are arguments, so twelve run pairings of a robot compile two functions."""

    def __init__(self):
        self._fns = {}

    def __call__(self, caregiver: LoadedRun, i: int, receiver: LoadedRun, j: int, key, num_episodes: int,
                 z=None, extra_sums=None) -> dict[str, np.ndarray]:
        """Per-episode sums (numpy, leading axis the episodes) of caregiver seed i with receiver seed j,
        mean actions. z: None (each episode draws z ~ U(-1, 1)^d), [d], or [num_episodes, d]."""
        if caregiver.cfg.env.robot != receiver.cfg.env.robot:
            raise ValueError(f"receiver run {receiver.dir} was trained with {receiver.cfg.env.robot}, "
                             f"the caregiver {caregiver.dir} with {caregiver.cfg.env.robot}")
        ident = (_networks(caregiver, "robot"), _networks(receiver, "human"), id(caregiver.env), num_episodes,
                 extra_sums)
        if ident not in self._fns:
            self._fns[ident] = make_episodes(caregiver.env, caregiver.learners["robot"], receiver.learners["human"],
                                             num_episodes, deterministic=True, extra_sums=extra_sums)
        d = receiver.learners["human"].latent_dim
        z_fixed = jnp.full((d,), jnp.nan) if z is None else jnp.asarray(z, jnp.float32)
        sums, _ = self._fns[ident](seed_params(caregiver, "robot", i), seed_params(receiver, "human", j), key, z_fixed)
        return {k: np.asarray(v) for k, v in jax.device_get(sums).items()}


def _networks(run: LoadedRun, agent: str):
    """What decides an agent's networks: its learner and the config parts that size them (conservatively,
    all of PPO's and, for a latent learner, all of the latent settings)."""
    method = METHODS[run.cfg.method]
    learner = method.robot if agent == "robot" else method.human
    latent = run.cfg.latent if run.learners[agent].latent_dim else None
    return learner, run.cfg.ppo, latent, run.env.obs_size[agent], run.env.action_size[agent]


def checkpoint_id(run: LoadedRun, seed: int) -> dict:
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


class ResultCache:
    """One small JSON per finished evaluation under OUT/evals/, named by a hash of its key (which the file
    repeats, and which must match for the file to be used)."""

    def __init__(self, out_dir, on_evaluated=None):
        self.dir = pathlib.Path(out_dir) / "evals"
        self.on_evaluated = on_evaluated
        self.computed = 0
        self.reused = 0

    def path(self, key: dict) -> pathlib.Path:
        text = json.dumps(jsonable(key), sort_keys=True)
        return self.dir / f"{key['kind']}-{hashlib.sha1(text.encode()).hexdigest()[:20]}.json"

    def get(self, key: dict, compute, about: dict | None = None) -> dict:
        """The cached result of `key`, or compute() -> JSON-able dict, stored (with `about`, provenance that
        is not part of the key) before it is returned."""
        path = self.path(key)
        if path.is_file():
            try:
                stored = read_json(path)
            except (OSError, ValueError):
                stored = None  # unreadable: computed again
            if stored is not None and stored.get("key") == jsonable(key):
                self.reused += 1
                return stored["result"]
        result = jsonable(compute())
        write_json(path, {"key": key, "about": about or {}, "result": result})
        self.computed += 1
        if self.on_evaluated is not None:
            self.on_evaluated(path)
        return result
