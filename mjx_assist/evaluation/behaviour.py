"""The behaviour vector of an episode, accumulated by the evaluation program beside the return (the
protocol's diversity and `eval.py --diversity` read it):
- feeding env: the receiver's joint angles (neck, head x, y, z; radians) at the step the first food
  particle reaches the mouth, or at the episode's last step if none does;
- an env without a head (the tests' probe task): the receiver's mean action over the episode."""

from __future__ import annotations

import itertools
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


def corners(c: float, dim: int) -> np.ndarray:
    """[2^dim, dim]: the corner styles (-c, -c), (-c, c), (c, -c), (c, c) for dim 2."""
    return np.array(list(itertools.product((-c, c), repeat=dim)), np.float32)


def spread(behaviours) -> dict:
    """behaviours [K styles, E episodes, D] -> the diversity (mean pairwise Euclidean distance between the
    styles' mean vectors) and "within" (the mean over styles of the root-mean-square distance of its episodes
    to their mean: the spread that start states alone cause)."""
    b = np.asarray(behaviours, np.float64)
    means = b.mean(1)
    pairs = [np.linalg.norm(means[a] - means[c]) for a, c in itertools.combinations(range(len(means)), 2)]
    within = np.sqrt(((b - means[:, None]) ** 2).sum(-1).mean(1)).mean()
    return {"diversity": float(np.mean(pairs)), "within": float(within)}


def over_seeds(per_seed: list[dict]) -> dict:
    """spread() of each seed -> their mean diversity, its std over seeds (ddof 1; nan for one seed) and the
    mean within-style spread, beside the per-seed values."""
    d = np.array([x["diversity"] for x in per_seed])
    return {"per_seed": per_seed, "diversity": float(d.mean()),
            "diversity_std": float(d.std(ddof=1)) if d.size > 1 else float("nan"),
            "within": float(np.mean([x["within"] for x in per_seed]))}
