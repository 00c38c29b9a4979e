"""The behaviour vector of an episode, accumulated by the evaluation program beside the return (the
protocol's diversity measure reads it):
- feeding env: the receiver's joint angles (neck, head x, y, z; radians) at the step the first food
  particle reaches the mouth, or at the episode's last step if none does;
- an env without a head (the tests' probe task): the receiver's mean action over the episode."""

from __future__ import annotations

import weakref

import jax.numpy as jnp
import numpy as np


def head_at_arrival(env):
    """fn(state, action) -> {"behaviour": [B, 4]}, summed over the episode (only one step contributes)."""
    qadr, length = np.asarray(env.h_qadr), env.episode_steps

    def extra(state, action):
        total = state.info["eaten_total"].astype(jnp.float32)
        first = (total > 0) & (total == state.metrics["eaten"])  # all eaten so far were eaten now
        never = (state.info["step"] == length) & (total == 0)
        return {"behaviour": state.data.qpos[:, qadr] * (first | never)[:, None]}

    return extra


def mean_receiver_action(env):
    length = env.episode_steps

    def extra(state, action):
        return {"behaviour": action["human"] / length}

    return extra


_BEHAVIOUR = weakref.WeakKeyDictionary()  # env -> (name, fn): one function per env, so one compiled program


def behaviour_fn(env):
    """(name, fn) of the behaviour vector for this env (see the module's docstring)."""
    if env not in _BEHAVIOUR:
        if hasattr(env, "h_qadr"):
            _BEHAVIOUR[env] = "head joint angles at the first food arrival (rad)", head_at_arrival(env)
        else:
            _BEHAVIOUR[env] = "receiver's mean action over the episode", mean_receiver_action(env)
    return _BEHAVIOUR[env]
