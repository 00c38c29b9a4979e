"""The population cross-play matrix of one robot: every caregiver seed of every method with every receiver
seed of every method and of the partner population, `episodes` deterministic episodes per pairing.

Pairing (caregiver seed i, any receiver) plays the episodes of key fold_in(PRNGKey(eval_seed), i): the
same start states and style draws for every receiver, so that the training and test columns of a seed
differ by the receiver alone."""

from __future__ import annotations

from dataclasses import dataclass

import jax
import numpy as np

from mjx_assist.protocol.api import LoadedRun
from mjx_assist.protocol.episodes import Episodes, ResultCache, checkpoint_id


@dataclass
class Population:
    """The loaded runs of one robot."""

    robot: str
    caregivers: dict[str, LoadedRun]
    """Method -> its run."""
    partners: LoadedRun
    partner_label: str

    def receivers(self) -> list[tuple[str, LoadedRun]]:
        """(column label, run) of every receiver group: the methods', then the partners'."""
        return [*self.caregivers.items(), (self.partner_label, self.partners)]


def episode_key(eval_seed: int, caregiver_seed: int):
    return jax.random.fold_in(jax.random.PRNGKey(eval_seed), caregiver_seed)


def pairing(episodes: Episodes, cache: ResultCache, caregiver: LoadedRun, i: int, receiver: LoadedRun, j: int,
            num_episodes: int, eval_seed: int) -> dict:
    """{"return": [E], "task_success": [E]} of caregiver seed i with receiver seed j (cached)."""
    key = {"kind": "pairing", "caregiver": checkpoint_id(caregiver, i), "receiver": checkpoint_id(receiver, j),
           "episodes": num_episodes, "eval_seed": eval_seed, "deterministic": True}

    def compute():
        sums = episodes(caregiver, i, receiver, j, episode_key(eval_seed, i), num_episodes)
        return {"return": sums["return"], "task_success": sums["task_success"]}

    return cache.get(key, compute, about={"caregiver_run": str(caregiver.dir), "receiver_run": str(receiver.dir)})


def crossplay_matrix(pop: Population, episodes: Episodes, cache: ResultCache, num_episodes: int,
                     eval_seed: int) -> dict:
    """rows [(method, seed)], cols [(label, seed)], returns [R][C][E], success [R][C][E], mean [R][C]."""
    rows = [(m, i) for m, run in pop.caregivers.items() for i in range(run.num_seeds)]
    cols = [(label, j) for label, run in pop.receivers() for j in range(run.num_seeds)]
    receivers = dict(pop.receivers())
    returns, success = [], []
    for m, i in rows:
        cells = [pairing(episodes, cache, pop.caregivers[m], i, receivers[label], j, num_episodes, eval_seed)
                 for label, j in cols]
        returns.append([c["return"] for c in cells])
        success.append([c["task_success"] for c in cells])
    returns = np.asarray(returns, np.float64)
    return {"robot": pop.robot, "partners": pop.partner_label, "episodes": num_episodes, "eval_seed": eval_seed,
            "rows": [list(r) for r in rows], "cols": [list(c) for c in cols],
            "returns": returns, "task_success": np.asarray(success, np.float64), "mean": returns.mean(-1)}


def columns(matrix: dict, method: str, partner_label: str) -> dict[str, np.ndarray]:
    """Per caregiver seed of `method`: "train" [S] (the mean return with its own receiver, the diagonal of its
    block), "test" [S] (the mean over every partner seed and episode); "*_episodes" the returns behind
    them, [S, E] and [S, P·E]."""
    rows = [k for k, (m, _) in enumerate(matrix["rows"]) if m == method]
    returns = np.asarray(matrix["returns"])
    train = np.stack([returns[r, matrix["cols"].index([method, matrix["rows"][r][1]])] for r in rows])
    partner_cols = [k for k, (label, _) in enumerate(matrix["cols"]) if label == partner_label]
    test = returns[rows][:, partner_cols].reshape(len(rows), -1)
    return {"train": train.mean(-1), "test": test.mean(-1), "train_episodes": train, "test_episodes": test}
