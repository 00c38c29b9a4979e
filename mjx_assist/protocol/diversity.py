"""How different the receiver's behaviour is across styles (the paper's Figure 3, as a number).

Each corner style z = (±c, ..., ±c) (c = 0.9) plays the same `episodes` start states (one call per corner
with one key). Each episode is summarised by a behaviour vector:
- feeding env: the receiver's joint angles (neck, head x, y, z; radians) at the step the first food
  particle reaches the mouth, or at the episode's last step if none does;
- an env without a head (the tests' probe task): the receiver's mean action over the episode.
The diversity is the mean pairwise Euclidean distance between the corners' mean behaviour vectors; "within"
is the mean over corners of the root-mean-square distance of its episodes to their corner's mean, the
spread that start states alone cause (a diversity well above it is behaviour that z decides)."""

from __future__ import annotations

import itertools
import weakref

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.protocol.crossplay import episode_key
from mjx_assist.protocol.episodes import Episodes, ResultCache, checkpoint_id


def corners(c: float, dim: int) -> np.ndarray:
    """[2^dim, dim]: (-c, -c), (-c, c), (c, -c), (c, c) for dim 2."""
    return np.array(list(itertools.product((-c, c), repeat=dim)), np.float32)


def head_at_arrival(env):
    """extra_sums for make_episodes: the receiver's joint angles at the first food arrival (else at the last
    step), as {"behaviour": [E, 4]} summed over the episode (only one step contributes)."""
    qadr, length = np.asarray(env.h_qadr), env.episode_steps

    @jax.jit
    def extra(state, action):
        total = state.info["eaten_total"].astype(jnp.float32)
        first = (total > 0) & (total == state.metrics["eaten"])  # all eaten so far were eaten now
        never = (state.info["step"] == length) & (total == 0)
        return {"behaviour": state.data.qpos[:, qadr] * (first | never)[:, None]}

    return extra


def mean_receiver_action(env):
    length = env.episode_steps

    @jax.jit
    def extra(state, action):
        return {"behaviour": action["human"] / length}

    return extra


_BEHAVIOUR = weakref.WeakKeyDictionary()  # env -> (name, fn): one function per env, so one compiled evaluation


def behaviour_fn(env):
    """(name, extra_sums) of the behaviour vector for this env (see the module's docstring)."""
    if env not in _BEHAVIOUR:
        if hasattr(env, "h_qadr"):
            _BEHAVIOUR[env] = "head joint angles at the first food arrival (rad)", head_at_arrival(env)
        else:
            _BEHAVIOUR[env] = "receiver's mean action over the episode", mean_receiver_action(env)
    return _BEHAVIOUR[env]


def spread(behaviours) -> dict:
    """behaviours [K corners, E episodes, D] -> between-corner diversity and within-corner spread."""
    b = np.asarray(behaviours, np.float64)
    means = b.mean(1)
    pairs = [np.linalg.norm(means[a] - means[c]) for a, c in itertools.combinations(range(len(means)), 2)]
    within = np.sqrt(((b - means[:, None]) ** 2).sum(-1).mean(1)).mean()
    return {"diversity": float(np.mean(pairs)), "within": float(within)}


def corner_behaviours(episodes: Episodes, run, i: int, styles, num_episodes: int, key, extra) -> np.ndarray:
    """[K, E, D]: the behaviour vectors of caregiver and receiver seed i of a run at each style."""
    return np.stack([episodes(run, i, run, i, key, num_episodes, z=z, extra_sums=extra)["behaviour"]
                     for z in np.asarray(styles)])


def diversity_run(episodes: Episodes, cache: ResultCache, run, corner: float, num_episodes: int,
                  eval_seed: int) -> dict:
    """Per seed of a run with a latent receiver: its corners' behaviour spread; and over seeds."""
    styles = corners(corner, run.learners["human"].latent_dim)
    name, extra = behaviour_fn(run.env)
    per_seed = []
    for i in range(run.num_seeds):
        key = {"kind": "diversity", "run": checkpoint_id(run, i), "corner": corner, "behaviour": name,
               "episodes": num_episodes, "eval_seed": eval_seed, "deterministic": True}
        per_seed.append(cache.get(key, lambda i=i: spread(corner_behaviours(
            episodes, run, i, styles, num_episodes, episode_key(eval_seed, i), extra)), about={"run": str(run.dir)}))
    d = np.array([s["diversity"] for s in per_seed])
    w = np.array([s["within"] for s in per_seed])
    return {"method": run.cfg.method, "behaviour": name, "corners": styles, "episodes_per_corner": num_episodes,
            "per_seed": per_seed, "diversity": float(d.mean()), "diversity_std": float(d.std(ddof=1)) if d.size > 1
            else float("nan"), "within": float(w.mean())}
