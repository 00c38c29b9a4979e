"""Worst-case-z audit: the actual mean return of a caregiver with its own latent-conditioned receiver for
each style z of a grid over [-1, 1]^d, and whether adversarial style sampling raised the worst case over
uniform sampling (the adversary's purpose: max over policies of min over z of the return).

Each z of the grid plays `episodes` episodes (their own start states) in one batched call per seed."""

from __future__ import annotations

import itertools

import numpy as np

from mjx_assist.protocol.api import METHODS
from mjx_assist.protocol.crossplay import episode_key
from mjx_assist.protocol.episodes import Episodes, ResultCache, checkpoint_id
from mjx_assist.protocol.stats import mean_std, ttest


def z_grid(points: int, dim: int, lo: float = -1.0, hi: float = 1.0) -> np.ndarray:
    """[points^dim, dim]: every combination of `points` evenly spaced values, the last dimension fastest."""
    axis = np.linspace(lo, hi, points)
    return np.array(list(itertools.product(axis, repeat=dim)), np.float32).reshape(-1, dim)


def grid_returns(episodes: Episodes, caregiver, i: int, receiver, j: int, grid, num_episodes: int, key) -> np.ndarray:
    """[G]: mean return of caregiver seed i with receiver seed j for each z of grid [G, d]."""
    grid = np.asarray(grid, np.float32)
    z = np.repeat(grid, num_episodes, axis=0)
    sums = episodes(caregiver, i, receiver, j, key, len(z), z=z)
    return sums["return"].reshape(len(grid), num_episodes).mean(1)


def worst(grid, values) -> dict:
    k = int(np.argmin(values))
    return {"z": [float(v) for v in np.asarray(grid)[k]], "return": float(np.asarray(values)[k])}


def audit_run(episodes: Episodes, cache: ResultCache, run, points: int, num_episodes: int, eval_seed: int) -> dict:
    """The grid of one run with a latent receiver: values [S, G] per seed (its own receiver), the surface
    of their mean over seeds and its worst z, and each seed's own worst case."""
    grid = z_grid(points, run.learners["human"].latent_dim)
    values = []
    for i in range(run.num_seeds):
        key = {"kind": "zgrid", "run": checkpoint_id(run, i), "points": points, "episodes": num_episodes,
               "eval_seed": eval_seed, "deterministic": True}
        result = cache.get(key, lambda i=i: {"return": grid_returns(episodes, run, i, run, i, grid, num_episodes,
                                                                    episode_key(eval_seed, i))},
                           about={"run": str(run.dir)})
        values.append(result["return"])
    values = np.asarray(values, np.float64)
    surface = values.mean(0)
    per_seed = [worst(grid, v) for v in values]
    return {"method": run.cfg.method, "grid": grid, "points": points, "episodes_per_z": num_episodes,
            "values": values, "mean": surface, "worst": worst(grid, surface), "worst_per_seed": per_seed,
            "worst_case": mean_std([w["return"] for w in per_seed])}


def uniform_counterpart(method: str) -> str | None:
    """The method that differs from an adversarial one only by drawing z uniformly (ppo-lppo for
    ppo-lppo-adv), or None."""
    m = METHODS[method]
    if not m.adversarial:
        return None
    for name, other in METHODS.items():
        if (other.robot, other.human, other.adversarial) == (m.robot, m.human, False):
            return name
    return None


def compare(audits: dict[str, dict]) -> list[dict]:
    """For each adversarial method audited alongside its uniform counterpart: did it raise the worst case?
    The seeds' own worst-case returns are compared (mean, unpaired t-test), and the worst z of the mean
    surfaces."""
    out = []
    for method, a in audits.items():
        base = uniform_counterpart(method)
        if base not in audits:
            continue
        b = audits[base]
        wa = [w["return"] for w in a["worst_per_seed"]]
        wb = [w["return"] for w in b["worst_per_seed"]]
        out.append({"adversarial": method, "uniform": base,
                    "worst_case": {method: a["worst_case"], base: b["worst_case"]},
                    "raised": bool(np.mean(wa) > np.mean(wb)), "ttest": ttest(wa, wb),
                    "surface_worst": {method: a["worst"], base: b["worst"]}})
    return out
