"""Worst-case-z audit: the actual mean return of a caregiver with its own latent-conditioned receiver for
each style z of a grid over [-1, 1]^d, and whether adversarial style sampling raised the worst case over
uniform sampling (the adversary's purpose: max over policies of min over z of the return).

Every z of a seed's grid plays the same start states, those of the seed's table pairings
(episode_key(eval_seed, i)): the surface differs between its points by the style alone."""

from __future__ import annotations

import itertools
import math

import numpy as np

from mjx_assist.protocol.api import METHODS
from mjx_assist.protocol.cache import Request, style_requests
from mjx_assist.protocol.stats import ALPHA, mean_std, ttest


def z_grid(points: int, dim: int, lo: float = -1.0, hi: float = 1.0) -> np.ndarray:
    """[points^dim, dim]: every combination of `points` evenly spaced values, the last dimension fastest."""
    axis = np.linspace(lo, hi, points)
    return np.array(list(itertools.product(axis, repeat=dim)), np.float32).reshape(-1, dim)


def requests(run, points: int, num_episodes: int, eval_seed: int) -> list[Request]:
    """One request per seed of a run with a latent receiver: its grid, one pairing per z."""
    key = {"kind": "zgrid", "points": points, "episodes": num_episodes, "deterministic": True,
           "start_states": "shared"}
    return style_requests(run, z_grid(points, run.learners["human"].latent_dim), key, _grid, eval_seed)


def _grid(outs):
    returns = np.stack([o["return"] for o in outs])  # [G, E]
    return {"return": returns.mean(1), "episodes": returns}


def worst(grid, values) -> dict:
    k = int(np.argmin(values))
    return {"z": [float(v) for v in np.asarray(grid)[k]], "return": float(np.asarray(values)[k])}


def assemble(run, results: list[dict], points: int, num_episodes: int) -> dict:
    """values [S, G] per seed (its own receiver), the surface of their mean over seeds and its worst z, and
    each seed's own worst case."""
    grid = z_grid(points, run.learners["human"].latent_dim)
    values = np.asarray([r["return"] for r in results], np.float64)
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
    The seeds' own worst-case returns are compared (means, unpaired t-test: the runs' seeds are independent),
    and the verdict says whether the difference is significant."""
    out = []
    for method, a in audits.items():
        base = uniform_counterpart(method)
        if base not in audits:
            continue
        b = audits[base]
        wa = [w["return"] for w in a["worst_per_seed"]]
        wb = [w["return"] for w in b["worst_per_seed"]]
        test = ttest(wa, wb)
        raised = bool(np.mean(wa) > np.mean(wb))
        p = test["p"]
        said = "raised" if raised else "did not raise"
        verdict = (f"{said} the worst case (p: n/a)" if math.isnan(p) else
                   f"{said} the worst case ({np.mean(wa):.1f} vs {np.mean(wb):.1f}; p = {p:.3g}, "
                   f"{'significant' if test['significant'] else 'not significant'} at {ALPHA})")
        out.append({"adversarial": method, "uniform": base,
                    "worst_case": {method: a["worst_case"], base: b["worst_case"]},
                    "raised": raised, "ttest": test, "verdict": verdict,
                    "surface_worst": {method: a["worst"], base: b["worst"]}})
    return out
