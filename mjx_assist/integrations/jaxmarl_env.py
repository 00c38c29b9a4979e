"""The feeding env behind JaxMARL's MultiAgentEnv interface, for JaxMARL's learners (IPPO, MAPPO, ...).

    from mjx_assist.integrations.jaxmarl_env import FeedingMARL
    env = FeedingMARL("FeedingJacoHuman-v1")                       # agents ["robot", "human"]
    obs, state = jax.vmap(env.reset)(jax.random.split(key, 16))
    acts = {a: jnp.zeros((16, *env.action_space(a).shape)) for a in env.agents}
    obs, state, rewards, dones, infos = jax.jit(jax.vmap(env.step))(jax.random.split(key, 16), state, acts)

Everything is a pure function of its arguments (the state is the native FeedingState), so reset and step jit
and vmap. As JaxMARL's own envs, `step` restarts a finished episode at once: where dones["__all__"] is true it
returns the first observation and state of a new episode drawn from `key` (the native step is deterministic,
so the key is used only there); rewards and dones are those of the finished step. `step_env` is the step
without the restart. Both agents receive the one shared reward; episodes end by the time limit only (200 steps).
infos holds the step's weighted reward terms and counts (`state.metrics`) and `task_success`.

With jaxmarl installed (the `jaxmarl` extra, Python >= 3.11) the class subclasses JaxMARL's MultiAgentEnv and
its spaces are JaxMARL's `Box`; without it, the same protocol on two minimal space classes below, so the
adapter works (and is tested) either way.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp

from mjx_assist.envs import ENV_IDS, FeedingEnv, make_env

try:
    from jaxmarl.environments.multi_agent_env import MultiAgentEnv
    from jaxmarl.environments.spaces import Box

    HAVE_JAXMARL = True
except ImportError:  # the optional extra is not installed
    HAVE_JAXMARL = False

    class Box:
        """JaxMARL's continuous space: uniform samples in [low, high], `contains` as a traced bool."""

        def __init__(self, low, high, shape, dtype=jnp.float32):
            self.low, self.high, self.shape, self.dtype = low, high, shape, dtype

        def sample(self, key):
            return jax.random.uniform(key, self.shape, minval=self.low, maxval=self.high).astype(self.dtype)

        def contains(self, x):
            return jnp.logical_and(jnp.all(x >= self.low), jnp.all(x <= self.high))

    class MultiAgentEnv:
        """The part of JaxMARL's base class that learners use: agents, per-agent spaces."""

        def __init__(self, num_agents: int):
            self.num_agents = num_agents
            self.agents = [f"agent_{i}" for i in range(num_agents)]
            self.observation_spaces, self.action_spaces = {}, {}

        def observation_space(self, agent: str):
            return self.observation_spaces[agent]

        def action_space(self, agent: str):
            return self.action_spaces[agent]


class FeedingMARL(MultiAgentEnv):
    """`FeedingMARL(env)` with a FeedingEnv, a robot name or an Assistive Gym id ("FeedingJacoHuman-v1":
    agents robot and human; "FeedingJaco-v1": the robot alone, the still person gets zeros)."""

    def __init__(self, env: FeedingEnv | str = "FeedingJacoHuman-v1"):
        self.env = make_env(env) if isinstance(env, str) else env
        agents = ["robot", "human"] if self.env.human_active else ["robot"]
        super().__init__(num_agents=len(agents))
        self.agents = agents
        # observations are unbounded; actions are used by the servo within [-1, 1] (the penalty sees them raw)
        self.observation_spaces = {a: Box(-jnp.inf, jnp.inf, (self.env.obs_size[a],)) for a in agents}
        self.action_spaces = {a: Box(-1.0, 1.0, (self.env.action_size[a],)) for a in agents}

    @property
    def name(self) -> str:
        """The Assistive Gym id of the wrapped env."""
        mode = "active" if self.env.human_active else "static"
        return next(i for i, rm in ENV_IDS.items() if rm == (self.env.robot, mode))

    @property
    def agent_classes(self) -> dict:
        return {a: [a] for a in self.agents}

    @partial(jax.jit, static_argnums=0)
    def reset(self, key):
        state = self.env.reset(key)
        return self.get_obs(state), state

    def step(self, key, state, actions, reset_state=None):
        # checked before the jit boundary, so that a direct call fails with our one-line message alone; float32
        # so that weakly typed actions do not compile the step again
        self._native_action(actions)
        actions = {a: jnp.asarray(x, jnp.float32) for a, x in actions.items()}
        return self._step(key, state, actions, reset_state)

    @partial(jax.jit, static_argnums=0)
    def _step(self, key, state, actions, reset_state):
        obs, next_state, rewards, dones, infos = self.step_env(key, state, actions)
        if reset_state is None:
            restart = lambda: self.reset(key)
        else:
            restart = lambda: (self.get_obs(reset_state), reset_state)
        # a real branch under jit; under vmap JAX turns it into a select, as JaxMARL's own step does
        obs, next_state = jax.lax.cond(dones["__all__"], restart, lambda: (obs, next_state))
        return obs, next_state, rewards, dones, infos

    def step_env(self, key, state, actions):
        action = self._native_action(actions)
        state = self.env.step(state, action)
        rewards = {a: state.reward for a in self.agents}
        dones = {a: state.done for a in self.agents} | {"__all__": state.done}
        infos = {**state.metrics, "task_success": state.info["task_success"]}
        return self.get_obs(state), state, rewards, dones, infos

    def get_obs(self, state) -> dict:
        return {a: state.obs[a] for a in self.agents}

    def _native_action(self, actions) -> dict:
        if not isinstance(actions, dict) or set(actions) != set(self.agents):
            got = sorted(actions) if isinstance(actions, dict) else type(actions).__name__
            raise ValueError(f"actions must be a dict keyed by {self.agents}, got {got}")
        out = {a: jnp.asarray(actions[a], jnp.float32) for a in self.agents}
        for a, x in out.items():
            want = (self.env.action_size[a],)
            if x.shape != want:
                raise ValueError(f"{a} action must have shape {want} per env, got {x.shape}")
        if "human" not in out:
            out["human"] = jnp.zeros(self.env.action_size["human"], jnp.float32)
        return out
