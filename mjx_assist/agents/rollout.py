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


def make_rollout(wrapped_env, learners: dict, sample_latents: Callable, num_seeds: int, steps: int,
                 episode_keys: tuple[str, ...]):
    """rollout(carry, params) -> (carry, trajectory, epoch stats).

    trajectory (leaves [T, S, B, ...]): obs, z, action, logp, value, final_value per agent (z is the
    receiver's for both; the caregiver sees an empty one), reward, done. Epoch stats [S]: the number of
    episodes that ended and the sums of their returns, reward terms and task success."""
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
            lambda: jnp.where(done[..., None], sample_latents(key_z, params["human"], c.value_states, done.shape[1]), c.z),
            lambda: c.z,
        )

        running = {"return": c.episode["return"] + reward}
        for k in episode_keys:
            running[k] = c.episode[k] + split_seeds(stepped.metrics[k], num_seeds)
        success = split_seeds(stepped.info["task_success"], num_seeds)
        ended = done.astype(jnp.float32)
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
        c = c.replace(env=env, z=z, episode=episode, key=key_next)
        return (c, params, stats), traj

    def rollout(c: RolloutCarry, params):
        zeros = jnp.zeros(num_seeds)
        stats = {k: zeros for k in ("episodes", "task_success", "return", *episode_keys)}
        (c, _, stats), traj = jax.lax.scan(step, (c, params, stats), None, length=steps)
        return c, traj, stats

    return rollout
