"""Gymnasium envs over the jitted feeding env: `FeedingGymEnv` (one scene) and `FeedingVectorEnv` (a vmapped batch).

    import gymnasium, mjx_assist
    env = gymnasium.make("mjx_assist/FeedingJaco-v1")            # robot only, still person: Box spaces
    env = gymnasium.make("mjx_assist/FeedingJacoHuman-v1")       # both agents: Dict spaces keyed robot/human
    envs = gymnasium.make_vec("mjx_assist/FeedingJaco-v1", num_envs=64)

Seeds map to JAX keys the way a user of the native env would write them:
- `reset(seed=s)` starts the episode from `env.reset(jax.random.PRNGKey(s))` (single env) or
  `jax.vmap(env.reset)(jax.random.split(jax.random.PRNGKey(s), num_envs))` (vector env);
- the n-th later `reset()` without a seed uses `jax.random.fold_in(jax.random.PRNGKey(s), n)` in place of
  `PRNGKey(s)`; never seeded, `s` is drawn from `self.np_random` (which Gymnasium seeds from the OS).
Every step is one `env.step` on float32 actions; Box(-1, 1) is the range the servo uses (it clips there), while
the action penalty sees the raw action, as upstream. Episodes last exactly 200 steps and never terminate early:
`terminated` is always False and `truncated` True at step 200. `info` holds the step's weighted reward terms
and counts (`state.metrics`) and `task_success`.

Every wrapper of one robot and person mode shares one FeedingEnv and its jitted functions (`jitted_env`), so
more instances, and check_env's repeated resets, compile nothing new.
"""

from __future__ import annotations

import functools
import types
from collections.abc import Mapping
from typing import ClassVar

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from mjx_assist.envs import EPISODE_STEPS, make_env, resolve_env

RENDER_FPS = 10  # one env step is 0.1 s


@functools.cache
def jitted_env(robot: str, human: str) -> types.SimpleNamespace:
    """The shared FeedingEnv of a robot and person mode with `reset`/`step` jitted, and `vreset`/`vstep`
    jitted over a vmapped batch (each compiles on first use, once per batch size)."""
    env = make_env(robot, human=human)
    return types.SimpleNamespace(
        env=env,
        reset=jax.jit(env.reset),
        step=jax.jit(env.step),
        vreset=jax.jit(jax.vmap(env.reset)),
        vstep=jax.jit(jax.vmap(env.step)),
    )


def agent_names(env) -> tuple[str, ...]:
    """The agents that act: both with an active person, the robot alone with a still one."""
    return ("robot", "human") if env.human_active else ("robot",)


def _single_spaces(env):
    agents = agent_names(env)
    obs = {a: spaces.Box(-np.inf, np.inf, (env.obs_size[a],), np.float32) for a in agents}
    act = {a: spaces.Box(-1.0, 1.0, (env.action_size[a],), np.float32) for a in agents}
    if len(agents) == 1:
        return obs["robot"], act["robot"]
    return spaces.Dict(obs), spaces.Dict(act)


def _seed_key(seed: int) -> jax.Array:
    if not 0 <= seed < 2**63:
        raise ValueError(f"seed must be an integer in [0, 2**63), got {seed}")
    return jax.random.PRNGKey(seed)


class _Wrapper:
    """What the single and the vector env share: the id, the compiled env, seeding and action checks."""

    def _setup(self, env_id: str, render_mode: str | None, width: int, height: int):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        robot, human = resolve_env(env_id)
        self.env_id = env_id
        self._fns = jitted_env(robot, human)
        self.env = self._fns.env
        self.agents = agent_names(self.env)
        self.render_mode = render_mode
        self._size = (width, height)
        self._renderer = None
        self._state = None
        self._seed = None
        self._episodes = 0

    def _episode_key(self, seed: int | None) -> jax.Array:
        """PRNGKey(seed) for a seeded reset, then fold_in(PRNGKey(seed), n) for the n-th unseeded one."""
        if seed is None and self._seed is None:
            seed = int(self.np_random.integers(2**31))
        if seed is not None:
            key = _seed_key(seed)
            self._seed, self._episodes = seed, 0
            return key
        self._episodes += 1
        return jax.random.fold_in(jax.random.PRNGKey(self._seed), self._episodes)

    def _pack(self, action, batch: tuple[int, ...] = ()) -> dict:
        """The native action dict {"robot", "human"} as float32, checked against the expected shapes; a
        robot-only env takes the robot's array and gives the still person zeros."""
        want = {a: batch + (self.env.action_size[a],) for a in self.agents}
        if len(self.agents) == 1:
            a = np.asarray(action, np.float32)
            if a.shape != want["robot"]:
                raise ValueError(f"{self.env_id} action must have shape {want['robot']}, got {a.shape}")
            return {"robot": a, "human": np.zeros(batch + (self.env.action_size["human"],), np.float32)}
        expected = "{" + ", ".join(f'"{k}": shape {v}' for k, v in want.items()) + "}"
        if not isinstance(action, Mapping) or set(action) != set(self.agents):
            raise ValueError(f"{self.env_id} action must be a dict {expected}, got {type(action).__name__}"
                             + (f" with keys {sorted(action)}" if isinstance(action, Mapping) else ""))
        out = {k: np.asarray(action[k], np.float32) for k in self.agents}
        for k, a in out.items():
            if a.shape != want[k]:
                raise ValueError(f"{self.env_id} action must be a dict {expected}, got {k!r} of shape {a.shape}")
        return out

    def _obs(self, obs: dict):
        obs = {k: np.array(obs[k], np.float32) for k in self.agents}
        return obs["robot"] if len(self.agents) == 1 else obs

    def _host(self, state):
        """One device-to-host copy of what a step returns."""
        return jax.device_get((state.obs, state.reward, state.done, state.metrics, state.info["task_success"]))

    def _frame(self, state) -> np.ndarray:
        from mjx_assist.envs.render import StateRenderer

        # our own renderer (the env's is shared by every wrapper of its mode) so that close() frees its GL context
        if self._renderer is None:
            self._renderer = StateRenderer(self.env, *self._size)
        return self._renderer(state)

    def _close_renderer(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class FeedingGymEnv(_Wrapper, gym.Env):
    """One feeding scene as a Gymnasium env. `env_id` is an Assistive Gym id ("FeedingJaco-v1": the robot
    acts and observes, Box spaces; "FeedingJacoHuman-v1": both agents, Dict spaces keyed "robot"/"human" and
    one action dict per step, one shared reward). See the module docstring for seeds, actions and info."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(self, env_id: str = "FeedingJacoHuman-v1", render_mode: str | None = None,
                 width: int = 640, height: int = 480):
        self._setup(env_id, render_mode, width, height)
        self.observation_space, self.action_space = _single_spaces(self.env)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._state = self._fns.reset(self._episode_key(seed))
        return self._obs(jax.device_get(self._state.obs)), {}

    def step(self, action):
        self._state = self._fns.step(self._state, self._pack(action))
        obs, reward, done, metrics, success = self._host(self._state)
        info = {k: float(v) for k, v in metrics.items()}
        info["task_success"] = float(success)
        return self._obs(obs), float(reward), False, bool(done), info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() needs render_mode='rgb_array' at construction")
            return None
        return None if self._state is None else self._frame(self._state)

    def close(self):
        self._close_renderer()


class FeedingVectorEnv(_Wrapper, VectorEnv):
    """`num_envs` feeding scenes stepped as one jitted, vmapped batch, with Gymnasium's default next-step
    autoreset (`metadata["autoreset_mode"]`): the step on which episodes end returns their last observation
    with truncated=True; the next `step` restarts them (ignoring their actions) and returns the first
    observation with reward 0. A restart draws its key from the finished state, fold_in(info["key"],
    info["step"]), as `mjx_assist.envs.wrappers.BatchedAutoReset` does. Spaces, seeds and info as
    `FeedingGymEnv`, batched (info: one array per key, with Gymnasium's "_key" masks)."""

    metadata: ClassVar[dict] = {
        "render_modes": ["rgb_array"], "render_fps": RENDER_FPS, "autoreset_mode": AutoresetMode.NEXT_STEP
    }

    def __init__(self, env_id: str = "FeedingJacoHuman-v1", num_envs: int = 1, render_mode: str | None = None,
                 width: int = 640, height: int = 480, max_episode_steps: int | None = None):
        if max_episode_steps not in (None, EPISODE_STEPS):  # make_vec passes the registered TimeLimit on
            raise ValueError(f"episodes last exactly {EPISODE_STEPS} steps, got max_episode_steps={max_episode_steps}")
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        self._setup(env_id, render_mode, width, height)
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = _single_spaces(self.env)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._restart = np.zeros(num_envs, bool)

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        if isinstance(seed, (list, tuple)):  # one seed per env: env i starts from PRNGKey(seed[i])
            if len(seed) != self.num_envs:
                raise ValueError(f"reset needs {self.num_envs} seeds, got {len(seed)}")
            super().reset(seed=seed[0])
            self._seed = None
            keys = jnp.stack([_seed_key(s) for s in seed])
        else:
            super().reset(seed=seed)
            keys = jax.random.split(self._episode_key(seed), self.num_envs)
        self._state = self._fns.vreset(keys)
        self._restart[:] = False
        return self._obs(jax.device_get(self._state.obs)), {}

    def step(self, actions):
        action = self._pack(actions, (self.num_envs,))
        if self._restart.any():
            keys = jax.vmap(jax.random.fold_in)(self._state.info["key"], self._state.info["step"])
            fresh = self._fns.vreset(keys)
            if self._restart.all():
                self._state = fresh
            else:
                self._state = _select(jnp.asarray(self._restart), fresh, self._fns.vstep(self._state, action))
        else:
            self._state = self._fns.vstep(self._state, action)
        obs, reward, done, metrics, success = self._host(self._state)
        self._restart = np.array(done, bool)
        info = {**metrics, "task_success": success}
        for k in list(info):
            info[k], info[f"_{k}"] = np.asarray(info[k]), np.ones(self.num_envs, bool)
        return (self._obs(obs), np.asarray(reward, np.float32), np.zeros(self.num_envs, bool), self._restart.copy(),
                info)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() needs render_mode='rgb_array' at construction")
            return None
        if self._state is None:
            return None
        return tuple(self._frame(jax.tree.map(lambda x, i=i: x[i], self._state)) for i in range(self.num_envs))

    def close_extras(self, **kwargs):
        self._close_renderer()


@jax.jit
def _select(mask, fresh, stepped):
    """Per env: the fresh state where `mask`, else the stepped one."""
    return jax.tree.map(lambda f, s: jnp.where(mask.reshape(mask.shape + (1,) * (f.ndim - 1)), f, s), fresh, stepped)
