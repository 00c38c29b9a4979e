"""How different the receiver's behaviour is across styles (the paper's Figure 3, as a number).

Each corner style z = (±c, ..., ±c) (c = 0.9) plays the same `episodes` start states (those of the seed's
table pairings). Each episode is summarised by the evaluation's behaviour vector (mjx_assist.evaluation.
behaviour: the head's joint angles at the first food arrival, or the probe's mean receiver action). The
diversity is the mean pairwise Euclidean distance between the corners' mean behaviour vectors; "within" is
the mean over corners of the root-mean-square distance of its episodes to their corner's mean, the spread
that start states alone cause (a diversity well above it is behaviour that z decides)."""

from __future__ import annotations

from mjx_assist.evaluation.behaviour import corners, over_seeds, spread
from mjx_assist.protocol.cache import Request, style_requests

__all__ = ["assemble", "corners", "requests", "spread"]


def requests(run, corner: float, num_episodes: int, eval_seed: int, behaviour: str) -> list[Request]:
    """One request per seed of a run with a latent receiver: one pairing per corner style."""
    key = {"kind": "diversity", "corner": corner, "behaviour": behaviour, "episodes": num_episodes,
           "deterministic": True}
    return style_requests(run, corners(corner, run.learners["human"].latent_dim), key,
                          lambda outs: spread([o["behaviour"] for o in outs]), eval_seed)


def assemble(run, results: list[dict], corner: float, num_episodes: int, behaviour: str) -> dict:
    """Per seed: its corners' behaviour spread; and over seeds."""
    return {"method": run.cfg.method, "behaviour": behaviour,
            "corners": corners(corner, run.learners["human"].latent_dim), "episodes_per_corner": num_episodes,
            **over_seeds(results)}
