"""`train(cfg)`: the jitted training loop of a two-agent method and the Python driver around it.

The hot loop is one jitted function, `Trainer.run(carry, n)`, that runs n epochs in a loop; an epoch is a
`lax.scan` rollout of both agents followed by each agent's update. The driver calls it repeatedly and, on
the host between calls, reports progress, appends metrics to CSV and writes checkpoints. The carry holds
everything a run needs (parameters, optimiser states, env states, latents, keys), so a run resumed from a
checkpoint continues exactly as if it had not stopped.
"""

from __future__ import annotations

import pathlib
import sys
import time
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from mjx_assist import checkpoint as ckpt_lib
from mjx_assist import sharding
from mjx_assist.agents.advantages import gae, normalise, rewards_to_go
from mjx_assist.agents.methods import METHODS, make_learners
from mjx_assist.agents.rollout import AGENTS, RolloutCarry, make_latent_sampler, make_rollout, split_seeds
from mjx_assist.config import TrainConfig
from mjx_assist.envs import make_env
from mjx_assist.envs import reward as reward_lib
from mjx_assist.envs.wrappers import BatchedAutoReset

EPISODE_TERMS = (*reward_lib.TERMS, "eaten", "spilled", "hit")


@struct.dataclass
class TrainCarry:
    agents: dict[str, Any]  # AgentState per agent, leaves [S, ...]
    rollout: RolloutCarry
    epoch: jax.Array  # epochs done
    stopped: jax.Array  # [S] seeds whose update went non-finite once: they no longer update


class Trainer:
    """The compiled pieces of one configuration: `init(seed) -> carry`, `run(carry, n) -> (carry, metrics)`
    with metrics of shape [cfg.run.log_every, S] (the first n rows are this call's epochs)."""

    def __init__(self, cfg: TrainConfig, env=None):
        self.cfg = cfg
        if env is None:
            env = make_env(cfg.env.robot, human=cfg.env.human, robot_angles=cfg.env.robot_angles)
        self.env = env
        self.num_seeds, self.num_envs = cfg.run.num_seeds, cfg.run.num_envs
        # Staggered starts: env i of a seed begins at step i mod L of its first episode, so at most
        # ceil(B / L) episodes of a seed end on any step, and only that many resets and styles are drawn.
        length = self.env.episode_steps
        ends_per_step = -(-self.num_envs // length) if cfg.run.stagger_starts else None
        self.wrapped = BatchedAutoReset(self.env, None if ends_per_step is None else ends_per_step * self.num_seeds)
        self.learners = make_learners(cfg, self.env.obs_size, self.env.action_size)
        method = METHODS[cfg.method]
        self.terms = tuple(k for k in EPISODE_TERMS if k in self._metric_keys())
        self.sample_latents = make_latent_sampler(self.learners["human"], cfg.latent, method.adversarial)
        self.rollout = make_rollout(self.wrapped, self.learners, self.sample_latents, self.num_seeds,
                                    cfg.run.steps_per_env, self.terms, ends_per_step)
        self.mesh = sharding.make_mesh(cfg.run.devices)
        self._reset = jax.jit(jax.vmap(self.env.reset))
        if self.mesh is None:
            self.shardings = None
            self._init_jit = jax.jit(self._init)
            self.run = jax.jit(self._run, donate_argnums=0)
        else:
            n = self.mesh.devices.size
            if self.num_envs % n:
                raise ValueError(f"run.num_envs ({self.num_envs}) must be a multiple of the {n} devices used")
            self.shardings = sharding.carry_shardings(self.mesh, jax.eval_shape(self._init, 0))
            self._init_jit = jax.jit(self._init, out_shardings=self.shardings)
            # metrics replicated: every process (of several hosts) can read them
            self.run = jax.jit(self._run, donate_argnums=0,
                               out_shardings=(self.shardings, sharding.replicated(self.mesh)))

    def _metric_keys(self):
        state = jax.eval_shape(self.env.reset, jax.random.PRNGKey(0))
        return set(state.metrics)

    # ------------------------------------------------------------------------------------------------ init
    def init(self, seed) -> TrainCarry:
        if self.mesh is not None:  # one sharded program: its inputs are the same on every host
            return self._init_jit(seed)
        # The env reset is its own jitted program, the one the tests and benchmarks compile too, so that
        # the persistent compilation cache can serve it; the rest of the carry is built around it.
        env = self._reset(jax.jit(self._env_keys)(seed))
        return self._init_jit(seed, env)

    def _keys(self, seed):
        # seed i of base seed s: fold_in(PRNGKey(s), i), disjoint from every other base seed's
        seed_keys = jax.vmap(lambda i: jax.random.fold_in(jax.random.PRNGKey(seed), i))(jnp.arange(self.num_seeds))
        keys = jax.vmap(lambda k: jax.random.split(k, 5))(seed_keys)
        return tuple(keys[:, i] for i in range(5))

    def _env_keys(self, seed):
        k_env = self._keys(seed)[2]
        return jax.vmap(lambda k: jax.random.split(k, self.num_envs))(k_env).reshape(self.num_seeds * self.num_envs, -1)

    def _init(self, seed, env=None):
        S, B = self.num_seeds, self.num_envs
        k_robot, k_human, _, k_states, k_run = self._keys(seed)
        agents = {
            "robot": jax.vmap(self.learners["robot"].init)(k_robot),
            "human": jax.vmap(self.learners["human"].init)(k_human),
        }
        if env is None:
            env = self.wrapped.reset(self._env_keys(seed))
        start = jnp.zeros(S * B, jnp.int32)
        if self.cfg.run.stagger_starts:
            start = jnp.tile(jnp.arange(B, dtype=jnp.int32) % self.env.episode_steps, S)
            env = env.replace(info={**env.info, "step": start})
        obs_h = split_seeds(env.obs["human"], S)
        states = self._pick_states(k_states, obs_h.reshape(S, B, 1, -1))
        k_z, k_run = jax.vmap(jax.random.split, out_axes=1)(k_run)
        z = self.sample_latents(k_z, agents["human"].params, states, B)
        episode = {k: jnp.zeros((S, B)) for k in ("return", *self.terms)}
        rollout = RolloutCarry(env=env, z=z, value_states=states, episode=episode,
                               counted=split_seeds(start == 0, S), key=k_run)
        return TrainCarry(agents=agents, rollout=rollout, epoch=jnp.zeros((), jnp.int32),
                          stopped=jnp.zeros(S, bool))

    def _pick_states(self, keys, obs):
        """[S, N, o]: N receiver observations drawn from obs [S, T, B, o] of each seed."""
        n = self.cfg.latent.value_states

        def one(key, o):
            o = o.reshape(-1, o.shape[-1])
            return o[jax.random.randint(key, (n,), 0, o.shape[0])]

        return jax.vmap(one)(keys, obs)

    # ----------------------------------------------------------------------------------------------- epoch
    def _epoch(self, carry: TrainCarry):
        params = {a: carry.agents[a].params for a in AGENTS}
        rollout, traj, stats = self.rollout(carry.rollout, params)
        keys = jax.vmap(lambda k: jax.random.split(k, 4))(rollout.key)
        key_next, k_states, k_robot, k_human = (keys[:, i] for i in range(4))

        # the value of the observation after the last step bootstraps episodes cut by the epoch's end
        obs = {a: split_seeds(rollout.env.obs[a], self.num_seeds) for a in AGENTS}
        bootstrap = {
            "robot": jax.vmap(self.learners["robot"].value)(params["robot"], obs["robot"],
                                                              jnp.zeros(rollout.z.shape[:2] + (0,))),
            "human": jax.vmap(self.learners["human"].value)(params["human"], obs["human"], rollout.z),
        }
        seed_major = jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1), traj)  # [S, T, B, ...]
        agents, metrics = {}, {}
        # the receiver first, then the caregiver, on the same rollouts (the order of the paper's loop)
        for agent, key in (("human", k_human), ("robot", k_robot)):
            learner = self.learners[agent]
            update = jax.vmap(lambda st, tr, boot, k, a=agent, lrn=learner: self._update_agent(lrn, a, st, tr, boot, k))
            agents[agent], m = update(carry.agents[agent], seed_major, bootstrap[agent], key)
            metrics.update({f"train/{agent}/{k}": v for k, v in m.items()})
        # NaN guard: a seed whose losses or new parameters are not all finite keeps its last good state and
        # stops updating for good; its loss metrics read NaN from then on, so no mean over seeds hides it
        finite = _all_finite_per_seed((metrics, {a: agents[a].params for a in AGENTS}))
        stopped = carry.stopped | ~finite
        agents = {a: jax.tree.map(lambda new, old: _where_seed(stopped, old, new), agents[a], carry.agents[a])
                  for a in AGENTS}
        metrics = {k: jnp.where(stopped, jnp.nan, v) for k, v in metrics.items()}
        metrics["train/stopped"] = stopped.astype(jnp.float32)
        states = self._pick_states(k_states, seed_major["obs"]["human"])
        rollout = rollout.replace(value_states=states, key=key_next)

        episodes = stats["episodes"]
        metrics["train/episodes"] = episodes
        for k in ("return", "task_success", *self.terms):
            metrics[f"train/episode_{k}"] = jnp.where(episodes > 0, stats[k] / jnp.maximum(episodes, 1.0), jnp.nan)
        return TrainCarry(agents=agents, rollout=rollout, epoch=carry.epoch + 1, stopped=stopped), metrics

    def _update_agent(self, learner, agent, state, traj, bootstrap, key):
        """One seed: traj leaves [T, B, ...]."""
        p = self.cfg.ppo
        z = traj["z"] if agent == "human" else jnp.zeros(traj["z"].shape[:2] + (0,))
        adv = gae(traj["reward"], traj["value"][agent], traj["done"], traj["final_value"][agent], bootstrap,
                  p.gamma, p.lam)
        ret = rewards_to_go(traj["reward"], traj["done"], traj["final_value"][agent], bootstrap, p.gamma)
        # env-major order: an env axis sharded over devices stays sharded in blocks after the merge
        flat = lambda x: jnp.swapaxes(x, 0, 1).reshape((x.shape[0] * x.shape[1],) + x.shape[2:])
        batch = {
            "obs": flat(traj["obs"][agent]),
            "z": flat(z),
            "action": flat(traj["action"][agent]),
            "logp": flat(traj["logp"][agent]),
            "adv": normalise(flat(adv)),
            "ret": flat(ret),
        }
        return learner.update(state, batch, key)

    def _run(self, carry: TrainCarry, n):
        shapes = jax.eval_shape(self._epoch, carry)[1]
        buffer = jax.tree.map(lambda s: jnp.full((self.cfg.run.log_every,) + s.shape, jnp.nan, s.dtype), shapes)

        def body(i, state):
            carry, buffer = state
            carry, metrics = self._epoch(carry)
            buffer = jax.tree.map(lambda b, m: b.at[i].set(m), buffer, metrics)
            return carry, buffer

        return jax.lax.fori_loop(0, n, body, (carry, buffer))


# ------------------------------------------------------------------------------------------------- driver
def train(cfg: TrainConfig, env=None, progress_fn: Callable | None = None, resume: bool = False) -> dict:
    """Run a whole training run; return {"metrics": final epoch's metrics (mean over seeds), "checkpoint":
    path of the last checkpoint, "run_dir": ..., "epochs": ...}.

    cfg.run.run_dir receives config.json, metrics.csv, learning_curve.png and checkpoints/. A run dir that
    already holds a run is never overwritten: pass resume=True (then cfg must equal the stored config,
    except for run.total_steps, which may grow, run.keep_checkpoints and run.devices: a checkpoint restores
    onto any number of devices) or choose another. A resumed run continues from the newest checkpoint that
    reads, naming on stderr each newer one it sets aside (`Checkpoints.restore_readable`).
    progress_fn(env_steps, metrics) is called on the host (process 0 of a multi-host run) after every
    jitted call. `env` replaces the feeding env by any env with its interface
    (reset, step, obs_size, action_size); used by the tests' probe task.
    """
    from mjx_assist import run_log

    run_dir = pathlib.Path(cfg.run.run_dir)
    store = ckpt_lib.Checkpoints(run_dir, keep=cfg.run.keep_checkpoints)
    try:
        if resume:
            stored = ckpt_lib.read_config(run_dir)
            if stored.with_run(total_steps=cfg.run.total_steps, devices=cfg.run.devices,
                               keep_checkpoints=cfg.run.keep_checkpoints) != cfg:
                raise ValueError(f"config differs from the one stored in {run_dir}; resume with the stored config")
            if store.latest_step() is None:
                raise ValueError(f"no checkpoint in {run_dir} to resume from")
        elif store.latest_step() is not None or (run_dir / "config.json").exists():
            raise ValueError(f"{run_dir} already holds a run; resume it (--resume {run_dir}) or choose another run dir")
        sharding.barrier("run dir checked")  # every host has looked before process 0 writes
        primary = sharding.is_primary()

        trainer = Trainer(cfg, env)
        carry = trainer.init(cfg.run.seed)
        if resume:  # from the newest checkpoint that reads; newer, unreadable ones are set aside and named
            carry = store.restore_readable(carry, log=run_log.note if primary else None)[0]
            carry = jax.device_put(carry, trainer.shardings)
        elif primary:
            ckpt_lib.write_config(run_dir, cfg)
        epoch = int(carry.epoch)
        log = run_log.RunLog(run_dir, keep_epochs=epoch) if primary else None
        steps_per_epoch = cfg.steps_per_epoch
        compile_s = None
        estimate = primary and jax.default_backend() == "cpu"
        last = None
        reported = np.flatnonzero(np.asarray(carry.stopped))  # seeds stopped before a resume
        while epoch < cfg.num_epochs:
            n = min(cfg.run.log_every, cfg.num_epochs - epoch)
            t0 = time.perf_counter()
            if compile_s is None:
                compiled = trainer.run.lower(carry, np.int32(n)).compile()
                compile_s = time.perf_counter() - t0
                t0 = time.perf_counter()
            carry, metrics = compiled(carry, np.int32(n))  # a host value: the same on every host
            metrics = jax.device_get(metrics)
            seconds = time.perf_counter() - t0
            rows = {k: np.asarray(v)[:n] for k, v in metrics.items()}
            sps = n * steps_per_epoch * cfg.run.num_seeds / seconds
            if estimate and epoch + n < cfg.num_epochs:  # after the first timed call: the rest's cost on this CPU
                run_log.note(run_log.cpu_estimate(sps, cfg.run.num_seeds,
                                                  (cfg.num_epochs - epoch - n) * steps_per_epoch, steps_per_epoch))
            estimate = False
            if log is not None:
                log.append(epoch, steps_per_epoch, rows, sps)
            last = seed_means({k: v[-1] for k, v in rows.items()})
            stopped = np.flatnonzero(rows["train/stopped"][-1] > 0)
            for s in np.setdiff1d(stopped, reported):
                first = epoch + 1 + int(np.argmax(rows["train/stopped"][:, s] > 0))
                print(f"train: seed {s} stopped updating at epoch {first}: its losses or parameters became "
                      "non-finite (metrics.csv: train/stopped)", file=sys.stderr)
            reported = stopped
            epoch += n
            last.update({"perf/sps": sps, "perf/compile_s": compile_s, "train/stopped_seeds": stopped.tolist()})
            if epoch % cfg.run.checkpoint_every == 0 or epoch == cfg.num_epochs:
                store.save(epoch, carry, cfg)
            if progress_fn is not None and primary:
                progress_fn(epoch * steps_per_epoch, last)
        if log is not None:
            log.close()
            log.plot()
        checkpoint = str(store.path(store.latest_step()))
    finally:
        store.close()
    return {"metrics": last, "checkpoint": checkpoint, "run_dir": str(run_dir), "epochs": epoch}


def _all_finite_per_seed(tree) -> jax.Array:
    """[S]: whether every leaf (leading seed axis) of the tree is finite for each seed."""
    leaves = [jnp.isfinite(x).reshape(x.shape[0], -1).all(1) for x in jax.tree.leaves(tree) if x.size]
    return jnp.stack(leaves).all(0)


def _where_seed(mask, a, b):
    return jnp.where(mask.reshape(mask.shape + (1,) * (a.ndim - 1)), a, b)


def seed_means(row: dict) -> dict:
    """Means over seeds of one epoch's metrics (each [S]). Episode metrics skip the seeds in which no
    episode ended that epoch; every other NaN (a stopped seed's losses) makes its mean NaN."""
    has_episodes = np.asarray(row["train/episodes"]) > 0
    out = {}
    for k, v in row.items():
        v = np.asarray(v, np.float64)
        if k.startswith("train/episode_"):
            v = v[has_episodes]
        out[k] = float(v.mean()) if v.size else float("nan")
    return out
