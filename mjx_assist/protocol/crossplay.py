"""The cross-play matrix of one robot: caregiver seeds (rows) with receiver seeds (columns), `episodes`
deterministic episodes per pairing. By default only the pairings the table reads are evaluated (each
caregiver seed with its own receiver and with every partner); `matrix="full"` adds every method's receivers
(the population heatmap). Cells not evaluated are NaN.

Every pairing of caregiver seed i plays the episodes of episode_key(eval_seed, i): the same start states
for every receiver, so that the training and test columns of a seed differ by the receiver alone (and are
compared paired)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjx_assist.evaluation import LoadedRun, Pairing, checkpoint_id, episode_key
from mjx_assist.protocol.cache import Request

MATRICES = ("table", "full")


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


def layout(pop: Population, matrix: str = "table"):
    """rows [(method, i)], cols [(label, j)], and the (row, col) cells to evaluate."""
    if matrix not in MATRICES:
        raise ValueError(f"unknown matrix {matrix!r}; valid: {', '.join(MATRICES)}")
    rows = [(m, i) for m, run in pop.caregivers.items() for i in range(run.num_seeds)]
    cols = [(label, j) for label, run in pop.receivers() for j in range(run.num_seeds)]
    cells = [(r, c) for r, (m, i) in enumerate(rows) for c, (label, j) in enumerate(cols)
             if matrix == "full" or label == pop.partner_label or (label, j) == (m, i)]
    return rows, cols, cells


def requests(pop: Population, num_episodes: int, eval_seed: int, matrix: str = "table") -> list[Request]:
    """One request per cell (caregiver seed i, receiver seed j)."""
    rows, cols, cells = layout(pop, matrix)
    receivers = dict(pop.receivers())
    out = []
    for r, c in cells:
        (m, i), (label, j) = rows[r], cols[c]
        care, recv = pop.caregivers[m], receivers[label]
        key = {"kind": "pairing", "caregiver": checkpoint_id(care, i), "receiver": checkpoint_id(recv, j),
               "episodes": num_episodes, "eval_seed": eval_seed, "deterministic": True}
        out.append(Request(key, [Pairing(care, i, recv, j, episode_key(eval_seed, i))], _cell,
                           about={"caregiver_run": str(care.dir), "receiver_run": str(recv.dir)}))
    return out


def partner_requests(pop: Population, num_episodes: int, eval_seed: int) -> list[Request]:
    """One request per partner seed j: its caregiver with its own receiver, the pair it was trained as, on the
    start states of episode_key(eval_seed, j). How well the population cooperates with itself: a partner that
    does not feed with its own caregiver lowers every test column."""
    run = pop.partners
    out = []
    for j in range(run.num_seeds):
        key = {"kind": "pairing", "caregiver": checkpoint_id(run, j), "receiver": checkpoint_id(run, j),
               "episodes": num_episodes, "eval_seed": eval_seed, "deterministic": True}
        out.append(Request(key, [Pairing(run, j, run, j, episode_key(eval_seed, j))], _cell,
                           about={"caregiver_run": str(run.dir), "receiver_run": str(run.dir)}))
    return out


def partner_summary(pop: Population, results: list[dict], matrix: dict) -> dict:
    """Per partner seed (results in the order of `partner_requests`): its own pair's mean return and task
    success, and the mean return of the matrix's caregivers (every seed of every method) with its receiver."""
    cols = [k for k, (label, _) in enumerate(matrix["cols"]) if label == pop.partner_label]
    means = np.asarray(matrix["mean"], np.float64)
    return {"own": [float(np.mean(r["return"])) for r in results],
            "own_task_success": [float(np.mean(r["task_success"])) for r in results],
            "with_caregivers": [float(np.nanmean(means[:, k])) for k in cols]}


def _cell(outs):
    (out,) = outs
    return {"return": out["return"], "task_success": out["task_success"]}


def assemble(pop: Population, results: list[dict], num_episodes: int, eval_seed: int, matrix: str = "table") -> dict:
    """The matrix from the cells' results (in the order of `requests`): returns [R][C][E], task_success
    [R][C][E], mean [R][C]; NaN where a cell is not evaluated."""
    rows, cols, cells = layout(pop, matrix)
    returns = np.full((len(rows), len(cols), num_episodes), np.nan)
    success = np.full_like(returns, np.nan)
    for (r, c), result in zip(cells, results):
        returns[r, c], success[r, c] = result["return"], result["task_success"]
    return {"robot": pop.robot, "partners": pop.partner_label, "episodes": num_episodes, "eval_seed": eval_seed,
            "matrix": matrix, "rows": [list(r) for r in rows], "cols": [list(c) for c in cols],
            "returns": returns, "task_success": success, "mean": returns.mean(-1)}


def columns(matrix: dict, method: str, partner_label: str) -> dict[str, np.ndarray]:
    """Per caregiver seed of `method`: "train" [S] (the mean return with its own receiver, the diagonal of its
    block), "test" [S] (the mean over every partner seed and episode); "*_episodes" the returns behind
    them, [S, E] and [S, P·E]."""
    rows = [k for k, (m, _) in enumerate(matrix["rows"]) if m == method]
    returns = np.asarray(matrix["returns"], np.float64)
    train = np.stack([returns[r, matrix["cols"].index([method, matrix["rows"][r][1]])] for r in rows])
    partner_cols = [k for k, (label, _) in enumerate(matrix["cols"]) if label == partner_label]
    test = returns[rows][:, partner_cols].reshape(len(rows), -1)
    return {"train": train.mean(-1), "test": test.mean(-1), "train_episodes": train, "test_episodes": test}
