"""The rollout both training loops share: both agents act in a batch of envs for a fixed number of steps.

What an agent does at a step is its `Actor`'s: the on-policy loop samples the Gaussian policy and records
log-probabilities and values, the off-policy loop adds exploration noise and records the observation that
the step reached (the replay buffer's next state).

Shapes: S seeds × B envs per seed. The env batch is flat, [S·B], so that the auto-reset branch stays a real
branch (a vmap over seeds would turn it into a select that resets every step); the learners' parameters
carry a leading seed axis and are applied per seed. The receiver's latent z ([S, B, d]; d = 0 for plain
PPO) lives here, not in the env, and is redrawn where an episode ends.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import jax
import jax.numpy as jnp
from flax import struct

from mjx_assist.agents.adversary import adversarial_latents, uniform_latents
from mjx_assist.envs import reward as reward_lib
from mjx_assist.envs.wrappers import first_set

AGENTS = ("robot", "human")
EPISODE_TERMS = (*reward_lib.TERMS, "eaten", "spilled", "hit")


class Actor(Protocol):
    """How one agent acts in the rollout (one seed: params unbatched, obs [B, o], z [B, d])."""

    def act(self, params, obs, z, key, explore) -> tuple[jax.Array, dict]:
        """(actions [B, a], what to record of this step, e.g. {"logp": [B], "value": [B]})."""

    def after(self, params, final_obs, z) -> dict:
        """What to record of the observation the step reached, before any reset replaced it."""


@struct.dataclass
class RolloutCarry:
    env: Any  # env state, leaves [S·B, ...]
    z: jax.Array  # [S, B, d] the receiver's style for the current episodes
    value_states: jax.Array  # [S, N, o_human] recent receiver states, for the adversary
    episode: dict[str, jax.Array]  # running sums of the current episodes, [S, B]
    counted: jax.Array  # [S, B] the current episode started at a reset (a staggered first one does not)
    key: jax.Array  # [S] one key per seed


def split_seeds(x, num_seeds: int):
    return x.reshape((num_seeds, x.shape[0] // num_seeds) + x.shape[1:])


def flat(x):
    # explicit sizes: -1 cannot be inferred for the empty latent of plain PPO
    return x.reshape((x.shape[0] * x.shape[1],) + x.shape[2:])


def per_seed(fn):
    """Apply fn(params, *args) with params and args carrying a leading seed axis."""
    return jax.vmap(fn)


def make_latent_sampler(human, latent_cfg, adversarial: bool) -> Callable:
    """sample(key [S], params [S], value_states [S, N, o], num) -> z [S, num, d]."""
    d = human.latent_dim

    def one_seed(key, params, states, num):
        if not d:
            return jnp.zeros((num, 0))
        if not adversarial:
            return uniform_latents(key, (num, d))
        value_fn = lambda s, z: human.value(params, s, z)
        return adversarial_latents(key, value_fn, states, num, d, latent_cfg.candidates, latent_cfg.epsilon)

    def sample(keys, params, states, num):
        return jax.vmap(lambda k, p, s: one_seed(k, p, s, num))(keys, params, states)

    return sample


def redraw_latents(sample_latents: Callable, keys, params, states, z, done, max_new: int | None):
    """z [S, B, d] with a new style for every env whose episode ended (done [S, B]). With staggered starts
    only a few episodes of a seed end on a step, and styles are drawn `max_new` at a time (repeated while
    ended envs are left), since the adversary's search costs M × N receiver values per style; None draws
    one for every env."""
    num_envs = done.shape[1]
    if max_new is None or max_new >= num_envs or not z.shape[-1]:
        return jnp.where(done[..., None], sample_latents(keys, params, states, num_envs), z)

    def body(carry):
        i, z, left = carry
        idx = jax.vmap(lambda d: first_set(d, max_new))(left)
        new = sample_latents(jax.vmap(jax.random.fold_in, (0, None))(keys, i), params, states, max_new)
        z = jax.vmap(lambda zz, j, n: zz.at[j].set(n, mode="drop", unique_indices=True))(z, idx, new)
        left = jax.vmap(lambda lf, j: lf.at[j].set(False, mode="drop", unique_indices=True))(left, idx)
        return i + 1, z, left

    return jax.lax.while_loop(lambda c: jnp.any(c[2]), body, (jnp.int32(0), z, done))[1]


def make_rollout(wrapped_env, actors: dict[str, Actor], sample_latents: Callable, num_seeds: int, steps: int,
                 episode_keys: tuple[str, ...], max_new_episodes: int | None = None):
    """rollout(carry, params, explore=None) -> (carry, trajectory, epoch stats).

    trajectory (leaves [T, S, B, ...]): obs and action per agent, z (the receiver's; the caregiver sees an
    empty one), reward, done, time_limit (the step reached the episode's length), and what each actor records, as {key: {agent: ...}}. Epoch stats [S]: the
    number of episodes that ended and the sums of their returns, reward terms and task success, over the
    episodes that started at a reset (`carry.counted`). `explore` is passed to the actors (the off-policy
    loop's random-action phase). `max_new_episodes`: the most episodes of a seed that can end on one step (None: any number)."""

    def step(state, _):
        c, params, explore, stats = state
        keys = jax.vmap(lambda k: jax.random.split(k, 4))(c.key)
        key_next, key_r, key_h, key_z = (keys[:, i] for i in range(4))
        obs = {a: split_seeds(c.env.obs[a], num_seeds) for a in AGENTS}
        z_of = {"robot": jnp.zeros(c.z.shape[:2] + (0,)), "human": c.z}
        act, record = {}, {}
        for agent, key in (("robot", key_r), ("human", key_h)):
            a, rec = per_seed(lambda p, o, z, k, actor=actors[agent]: actor.act(p, o, z, k, explore))(
                params[agent], obs[agent], z_of[agent], key)
            act[agent] = a
            for k, v in rec.items():
                record.setdefault(k, {})[agent] = v

        env, stepped = wrapped_env.step_with_final(c.env, {a: flat(act[a]) for a in AGENTS})
        final = {a: split_seeds(stepped.obs[a], num_seeds) for a in AGENTS}
        for agent in AGENTS:
            for k, v in per_seed(actors[agent].after)(params[agent], final[agent], z_of[agent]).items():
                record.setdefault(k, {})[agent] = v
        reward = split_seeds(stepped.reward, num_seeds)
        done = split_seeds(stepped.done, num_seeds)
        # whether the step reached the time limit (then an ending episode was cut, not terminated)
        time_limit = split_seeds(stepped.info["step"] >= wrapped_env.episode_steps, num_seeds)

        # a new style for each episode that starts; the adversary's search only runs on such steps
        z = jax.lax.cond(
            jnp.any(done),
            lambda: redraw_latents(sample_latents, key_z, params["human"], c.value_states, c.z, done,
                                   max_new_episodes),
            lambda: c.z,
        )

        running = {"return": c.episode["return"] + reward}
        for k in episode_keys:
            running[k] = c.episode[k] + split_seeds(stepped.metrics[k], num_seeds)
        success = split_seeds(stepped.info["task_success"], num_seeds)
        ended = (done & c.counted).astype(jnp.float32)
        stats = {
            # any env of the seed whose physics lost contacts this epoch (MuJoCo Warp's buffers too small)
            "overflow": jnp.maximum(stats["overflow"], split_seeds(stepped.metrics["overflow"], num_seeds).max(1))
            if "overflow" in stepped.metrics else stats["overflow"],
            "episodes": stats["episodes"] + ended.sum(1),
            "task_success": stats["task_success"] + (success * ended).sum(1),
            **{k: stats[k] + (running[k] * ended).sum(1) for k in running},
        }
        episode = {k: jnp.where(done, 0.0, v) for k, v in running.items()}

        traj = {"obs": obs, "z": c.z, "action": act, "reward": reward, "done": done, "time_limit": time_limit,
                **record}
        c = c.replace(env=env, z=z, episode=episode, counted=c.counted | done, key=key_next)
        return (c, params, explore, stats), traj

    def rollout(c: RolloutCarry, params, explore=None):
        zeros = jnp.zeros(num_seeds)
        stats = {k: zeros for k in ("overflow", "episodes", "task_success", "return", *episode_keys)}
        explore = jnp.bool_(False) if explore is None else explore
        (c, _, _, stats), traj = jax.lax.scan(step, (c, params, explore, stats), None, length=steps)
        return c, traj, stats

    return rollout
