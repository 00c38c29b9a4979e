"""The off-policy loop (TD3, LTD3): an epoch is a rollout of both agents into their replay buffers, then
a fixed number of gradient updates per agent, all in one compiled function.

Per epoch of B envs × T steps per seed: the agents act with exploration noise (uniform random actions
while fewer than `td3.start_steps` env steps per seed are done, counted at the epoch's start); each
agent's buffer takes the epoch's T·B transitions (the receiver's with their episode's z); then, once a
buffer holds `td3.update_after` transitions, `cfg.updates_per_epoch` updates of `td3.batch_size` follow for
each agent, update i of both in one step of one scan (they are independent). The 200-step time limit is
not a terminal: its transitions bootstrap (Spinning Up). The buffers live in the carry (`TrainCarry.extra`),
so a resumed run continues with exactly the buffers it had.
"""

from __future__ import annotations

import contextlib
import math

import jax
import jax.numpy as jnp

from mjx_assist.agents import replay
from mjx_assist.agents.fused import FusedUpdate
from mjx_assist.config import MATMUL_PRECISIONS
from mjx_assist.training.base import TrainCarry, TrainerBase
from mjx_assist.training.rollout import AGENTS

# an update's metrics that are averaged over the updates that ran that step (flag key -> metric keys)
_SOMETIMES = {"pi_step": ("pi_loss",), "info_step": ("info_loss", "info_mse")}


class ExploringActor:
    """Acts with exploration noise (or at random during the start steps); records the observation the step
    reached, the next state of the stored transition."""

    def __init__(self, learner):
        self.learner = learner

    def act(self, params, obs, z, key, explore):
        return self.learner.explore(params, obs, z, key, explore), {}

    def after(self, params, final_obs, z):
        return {"next_obs": final_obs}


class OffPolicyTrainer(TrainerBase):
    """TD3 / LTD3 for both agents."""

    def _actors(self):
        return {a: ExploringActor(self.learners[a]) for a in AGENTS}

    def _init_extra(self, agents):
        """An empty replay buffer per agent and seed (leaves [S, C, ...])."""
        S, cap = self.num_seeds, self.cfg.td3.replay_size
        buffers = {}
        for agent in AGENTS:
            lrn = self.learners[agent]
            one = {"obs": jnp.zeros(lrn.obs_dim), "action": jnp.zeros(lrn.action_dim), "reward": jnp.zeros(()),
                   "next_obs": jnp.zeros(lrn.obs_dim), "terminal": jnp.zeros(()), "z": jnp.zeros(lrn.latent_dim)}
            buf = replay.empty(one, cap)
            buffers[agent] = jax.tree.map(lambda x: jnp.broadcast_to(x, (S,) + x.shape), buf)
        return buffers

    def _epoch(self, carry: TrainCarry):
        cfg = self.cfg
        params = {a: carry.agents[a].params for a in AGENTS}
        explore = carry.epoch * cfg.steps_per_epoch < cfg.td3.start_steps
        with jax.named_scope("rollout"):  # the parts' names: studies/bench_train.py --profile sums per part
            rollout, traj, stats = self.rollout(carry.rollout, params, explore)
        keys = jax.vmap(lambda k: jax.random.split(k, 4))(rollout.key)
        key_next, k_states, k_robot, k_human = (keys[:, i] for i in range(4))

        # a step ends an episode by the time limit or by a true terminal; only the latter stops the bootstrap
        terminal = traj["done"] & ~traj["time_limit"]
        seed_major = jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1), traj)  # [S, T, B, ...]
        flat = lambda x: x.reshape((x.shape[0], x.shape[1] * x.shape[2]) + x.shape[3:])  # [S, T·B, ...]
        buffers = {}
        for agent in AGENTS:
            z = seed_major["z"] if agent == "human" else jnp.zeros(seed_major["z"].shape[:3] + (0,))
            transitions = {"obs": seed_major["obs"][agent], "action": seed_major["action"][agent],
                           "reward": seed_major["reward"], "next_obs": seed_major["next_obs"][agent],
                           "terminal": jnp.swapaxes(terminal, 0, 1).astype(jnp.float32), "z": z}
            with jax.named_scope("replay"):
                buffers[agent] = jax.vmap(replay.add)(carry.extra[agent], jax.tree.map(flat, transitions))
        with jax.named_scope("updates"):
            agents, per_agent = self._updates({a: carry.agents[a] for a in AGENTS}, buffers,
                                              {"human": k_human, "robot": k_robot}, carry.epoch * cfg.updates_per_epoch)
        metrics = {f"train/{agent}/{k}": v for agent, m in per_agent.items() for k, v in m.items()}
        agents, metrics, stopped = self._guard(carry, agents, metrics)
        states = self._pick_states(k_states, seed_major["obs"]["human"])
        rollout = rollout.replace(value_states=states, key=key_next)
        metrics.update(self._episode_metrics(stats))
        metrics["train/random_actions"] = jnp.broadcast_to(explore.astype(jnp.float32), (self.num_seeds,))
        return TrainCarry(agents=agents, rollout=rollout, epoch=carry.epoch + 1, stopped=stopped,
                          extra=buffers), metrics

    def _updates(self, states, buffers, keys, first):
        """cfg.updates_per_epoch updates of every agent and seed ({agent: state and buffer leaves [S, ...]}),
        numbered from `first`; none while the buffers hold fewer than td3.update_after transitions. The
        agents' updates are independent, so one scan makes update i of both in the same step: half the
        sequential steps of a scan per agent, with the same results. The metrics are summed in the scan's carry
        rather than stacked per update (no write per update and metric). Returns the states and {agent: metrics
        [S]}."""
        n, batch = self.cfg.updates_per_epoch, self.cfg.td3.batch_size

        delay, every = self.cfg.td3.policy_delay, self.cfg.td3.info_every
        fused = FusedUpdate(self.learners, AGENTS) if self.cfg.td3.fused_agents else None
        # which agents' updates take an information step (fused: both, if either has a latent)
        informed = {a: (fused.padded if fused else self.learners[a]).latent_dim > 0 for a in AGENTS}

        # first is a multiple of n, so with n a multiple of the delay, update i's actor step is known from i, and
        # with n a multiple of lcm(delay, info_every) its information step too: the scan then steps through
        # `period` updates at a time, each step's actor and information steps at fixed places among them
        static_actor = self.cfg.td3.branchless_delay and n % delay == 0
        static_info = (static_actor and self.cfg.td3.branchless_info and any(informed.values())
                       and n % math.lcm(delay, every) == 0)
        period = math.lcm(delay, every) if static_info else delay if static_actor else 1

        def split(agent, i):
            """Each seed's keys of update i of `agent` [S, 3, 2]: its batch's, its information batch's, its noise's."""
            return jax.vmap(lambda k: jax.random.split(jax.random.fold_in(k, i), 3))(keys[agent])

        def main_draws(i):
            """Update i's batch slots and target smoothing normals (at each agent's own width), {agent: [S, ...]}."""
            out = {}
            for a in AGENTS:
                k = split(a, i)
                width = self.learners[a].action_dim
                out[a] = (jax.vmap(lambda b, kk: replay.sample_slots(b, kk, batch))(buffers[a], k[:, 0]),
                          jax.vmap(lambda kk, w=width: jax.random.normal(kk, (batch, w)))(k[:, 2]))
            return out

        def info_slots(i):
            """Update i's information-batch slots, {agent: [S, N]} (agents that take the step)."""
            return {a: jax.vmap(lambda b, kk: replay.sample_slots(b, kk, batch))(buffers[a], split(a, i)[:, 1])
                    for a in AGENTS if informed[a]}

        def take_main(agent, slots, normal):
            return jax.vmap(lambda b, s, z: {**replay.take(b, s), "target_normal": z})(buffers[agent], slots, normal)

        def take_info(agent, slots):
            return jax.vmap(replay.take)(buffers[agent], slots)

        def one_update(states, i, actor, info_step=None):
            """Update i (first + i overall) of both agents; `actor`, `info_step`: whether it makes the actor's and
            the information step, where its place tells (None: a branch on the count decides)."""
            drawn = main_draws(i)
            batches = {a: take_main(a, *drawn[a]) for a in AGENTS}
            # each agent's information batch (an agent without the step gets its own batch, which it does not read)
            if info_step is False:  # no information step at this place: the batches stand in, unread
                infos = batches
            else:
                info_at = info_slots(i)
                infos = {a: take_info(a, info_at[a]) if informed[a] else batches[a] for a in AGENTS}
            if fused:  # states: both agents' padded and stacked (fused.py)
                return fused(states, {a: fused.pad(batches[a], infos[a]) for a in AGENTS}, first + i, actor,
                             info=info_step)
            out = {}
            for agent in AGENTS:
                lrn = self.learners[agent]
                out[agent] = jax.vmap(lambda s, b, x, lrn=lrn: lrn.update(s, b, x, None, first + i, actor,
                                                                           info_step))(
                    states[agent], batches[agent], infos[agent])
            return {a: out[a][0] for a in AGENTS}, {a: out[a][1] for a in AGENTS}

        def body(carry, j):
            states, sums = carry
            for offset in range(period):  # updates j * period + offset
                actor = offset % delay == 0 if static_actor and period > 1 else None
                states, m = one_update(states, j * period + offset, actor, offset % every == 0 if static_info else None)
                sums = jax.tree.map(jnp.add, sums, m)
            return (states, sums), None

        def summary(sums):  # metrics summed over the n updates [S] -> their means [S]
            out = {k: v / n for k, v in sums.items() if not k.endswith("_step")}
            for flag, names in _SOMETIMES.items():
                if flag in sums:
                    steps = sums[flag]
                    for k in names:
                        out[k] = sums[k] / jnp.maximum(steps, 1.0)
                    out[flag.replace("_step", "_steps")] = steps
            out["updates"] = jnp.full((self.num_seeds,), float(n))
            return out

        precision = MATMUL_PRECISIONS[self.cfg.td3.matmul_precision]

        def run(states):
            # the dots traced inside take td3.matmul_precision (the env's and the actors' keep JAX's setting)
            with jax.default_matmul_precision(precision) if precision else contextlib.nullcontext():
                carried = fused.stack(states) if fused else states
                zero = jax.tree.map(lambda s: jnp.zeros(s.shape, s.dtype), jax.eval_shape(
                    lambda c: one_update(c, 0, True if period > 1 else None)[1], carried))
                (carried, sums), _ = jax.lax.scan(body, (carried, zero), jnp.arange(n // period),
                                                  unroll=max(1, min(self.cfg.td3.update_unroll, n // period)))
                states = fused.unstack(carried) if fused else carried
            return states, {a: summary(m) for a, m in sums.items()}

        def skip(states):
            shapes = jax.eval_shape(run, states)[1]
            return states, jax.tree.map(lambda s: jnp.zeros(s.shape, s.dtype), shapes)

        # the same for every seed and agent (both buffers take every transition)
        ready = buffers["human"].size[0] >= self.cfg.td3.update_after
        return jax.lax.cond(ready, run, skip, states)
