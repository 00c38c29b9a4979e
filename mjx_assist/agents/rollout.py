"""The shared on-policy rollout: both agents act in a batch of envs for a fixed number of steps.

Shapes: S seeds × B envs per seed. The env batch is flat, [S·B], so that the auto-reset branch stays a real
branch (a vmap over seeds would turn it into a select that resets every step); the learners' parameters
carry a leading seed axis and are applied per seed. The receiver's latent z ([S, B, d]; d = 0 for plain
PPO) lives here, not in the env, and is redrawn where an episode ends.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
from flax import struct

from mjx_assist.agents.adversary import adversarial_latents, uniform_latents

AGENTS = ("robot", "human")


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
        idx = jax.vmap(lambda d: jnp.nonzero(d, size=max_new, fill_value=num_envs)[0])(left)
        new = sample_latents(jax.vmap(jax.random.fold_in, (0, None))(keys, i), params, states, max_new)
        z = jax.vmap(lambda zz, j, n: zz.at[j].set(n, mode="drop"))(z, idx, new)
        left = jax.vmap(lambda lf, j: lf.at[j].set(False, mode="drop"))(left, idx)
        return i + 1, z, left

    return jax.lax.while_loop(lambda c: jnp.any(c[2]), body, (jnp.int32(0), z, done))[1]


def make_rollout(wrapped_env, learners: dict, sample_latents: Callable, num_seeds: int, steps: int,
                 episode_keys: tuple[str, ...], max_new_episodes: int | None = None):
    """rollout(carry, params) -> (carry, trajectory, epoch stats).

    trajectory (leaves [T, S, B, ...]): obs, z, action, logp, value, final_value per agent (z is the
    receiver's for both; the caregiver sees an empty one), reward, done. Epoch stats [S]: the number of
    episodes that ended and the sums of their returns, reward terms and task success, over the episodes
    that started at a reset (`carry.counted`). `max_new_episodes`: the most episodes of a seed that can end
    on one step (None: any number)."""
    robot, human = learners["robot"], learners["human"]

    def step(state, _):
        c, params, stats = state
        keys = jax.vmap(lambda k: jax.random.split(k, 4))(c.key)
        key_next, key_r, key_h, key_z = (keys[:, i] for i in range(4))
        obs = {a: split_seeds(c.env.obs[a], num_seeds) for a in AGENTS}
        no_z = jnp.zeros(c.z.shape[:2] + (0,))
        act_r, logp_r = per_seed(lambda p, o, z, k: robot.sample(p, o, z, k))(params["robot"], obs["robot"], no_z, key_r)
        act_h, logp_h = per_seed(lambda p, o, z, k: human.sample(p, o, z, k))(params["human"], obs["human"], c.z, key_h)
        value_r = per_seed(robot.value)(params["robot"], obs["robot"], no_z)
        value_h = per_seed(human.value)(params["human"], obs["human"], c.z)

        env, stepped = wrapped_env.step_with_final(c.env, {"robot": flat(act_r), "human": flat(act_h)})
        final = {a: split_seeds(stepped.obs[a], num_seeds) for a in AGENTS}
        final_r = per_seed(robot.value)(params["robot"], final["robot"], no_z)
        final_h = per_seed(human.value)(params["human"], final["human"], c.z)
        reward = split_seeds(stepped.reward, num_seeds)
        done = split_seeds(stepped.done, num_seeds)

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
            "episodes": stats["episodes"] + ended.sum(1),
            "task_success": stats["task_success"] + (success * ended).sum(1),
            **{k: stats[k] + (running[k] * ended).sum(1) for k in running},
        }
        episode = {k: jnp.where(done, 0.0, v) for k, v in running.items()}

        traj = {
            "obs": obs, "z": c.z,
            "action": {"robot": act_r, "human": act_h},
            "logp": {"robot": logp_r, "human": logp_h},
            "value": {"robot": value_r, "human": value_h},
            "final_value": {"robot": final_r, "human": final_h},
            "reward": reward, "done": done,
        }
        c = c.replace(env=env, z=z, episode=episode, counted=c.counted | done, key=key_next)
        return (c, params, stats), traj

    def rollout(c: RolloutCarry, params):
        zeros = jnp.zeros(num_seeds)
        stats = {k: zeros for k in ("episodes", "task_success", "return", *episode_keys)}
        (c, _, stats), traj = jax.lax.scan(step, (c, params, stats), None, length=steps)
        return c, traj, stats

    return rollout
