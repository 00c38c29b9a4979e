"""The paper's statistics (mean ± std over seeds, unpaired t-tests at p < 0.05), paired t-tests for matched
columns, rliable's interquartile mean with stratified-bootstrap confidence intervals (Agarwal et al.,
NeurIPS 2021), and the Jonckheere–Terpstra test of an ordering of several methods (exact permutation
p-values, stratified over robots).

rliable itself is not used: it needs arch < 8, whose 7.x releases fail to import with pandas 3 (installed
here), so the IQM and the stratified percentile bootstrap are written out with numpy, as rliable defines
them: IQM = the mean of the middle 50 % of all runs' scores pooled over tasks (scipy.stats.trim_mean with
0.25 cut at each end); each bootstrap resample draws, for every task separately, as many runs as it has,
with replacement; the interval is the percentiles of the resampled statistic."""

from __future__ import annotations

import itertools
import math

import numpy as np
import scipy.stats

ALPHA = 0.05  # the paper marks differences at p < 0.05


def mean_std(x) -> dict:
    """Mean and sample standard deviation (ddof 1; NaN for a single value) of seed-level scores."""
    x = np.asarray(x, np.float64)
    return {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else float("nan"), "n": int(x.size)}


def ttest(a, b) -> dict:
    """Unpaired two-sample t-test (Student's, as scipy.stats.ttest_ind by default). Two samples without any
    spread have no t statistic: equal ones read p = 1, different ones p = 0."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if a.size < 2 or b.size < 2:
        return {"t": float("nan"), "p": float("nan"), "significant": False}
    if np.ptp(a) == 0 and np.ptp(b) == 0:
        same = bool(a[0] == b[0])
        return {"t": 0.0 if same else float("inf") * np.sign(a[0] - b[0]), "p": 1.0 if same else 0.0,
                "significant": not same}
    t, p = scipy.stats.ttest_ind(a, b)
    return {"t": float(t), "p": float(p), "significant": bool(p < ALPHA)}


def paired_ttest(a, b) -> dict:
    """Paired t-test (scipy.stats.ttest_rel) of matched scores, e.g. the training and test columns of the
    same caregiver seeds on the same start states. No spread in the differences: equal samples read
    p = 1, a constant non-zero difference p = 0."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if a.shape != b.shape:
        raise ValueError(f"a paired test needs matched samples, got {a.shape} and {b.shape}")
    if a.size < 2:
        return {"t": float("nan"), "p": float("nan"), "significant": False, "paired": True}
    diff = a - b
    if np.ptp(diff) == 0:
        same = bool(diff[0] == 0)
        return {"t": 0.0 if same else float("inf") * np.sign(diff[0]), "p": 1.0 if same else 0.0,
                "significant": not same, "paired": True}
    t, p = scipy.stats.ttest_rel(a, b)
    return {"t": float(t), "p": float(p), "significant": bool(p < ALPHA), "paired": True}


def iqm(scores, axis=None):
    """Interquartile mean: the mean of the middle 50 % of the scores (pooled over every axis by default)."""
    scores = np.asarray(scores, np.float64)
    if axis is None:
        return float(scipy.stats.trim_mean(scores.ravel(), 0.25))
    return scipy.stats.trim_mean(scores, 0.25, axis=axis)


def stratified_bootstrap(scores, reps: int = 50_000, seed: int = 0) -> np.ndarray:
    """[reps, runs, tasks] resamples of scores [runs, tasks]: runs drawn with replacement within each task."""
    scores = np.asarray(scores, np.float64)
    if scores.ndim == 1:
        scores = scores[:, None]
    runs, tasks = scores.shape
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, runs, size=(reps, runs, tasks))
    return scores[idx, np.arange(tasks)]


def iqm_ci(scores, reps: int = 50_000, size: float = 0.95, seed: int = 0) -> dict:
    """IQM of scores [runs, tasks] (or [runs]) and its stratified-bootstrap percentile interval."""
    scores = np.asarray(scores, np.float64)
    boot = stratified_bootstrap(scores, reps, seed)
    values = iqm(boot.reshape(reps, -1), axis=1)
    lo, hi = np.percentile(values, [100 * (1 - size) / 2, 100 * (1 + size) / 2])
    return {"iqm": iqm(scores), "ci": [float(lo), float(hi)], "ci_size": size, "reps": reps,
            "runs": int(scores.shape[0]), "tasks": int(scores.shape[1]) if scores.ndim > 1 else 1}


EXACT_LIMIT = 1_000_000  # assignments of the pooled scores to groups enumerated exactly (3 x 5 seeds: 756 756)


def _twice_j(labels, values) -> np.ndarray:
    """2 x the Jonckheere-Terpstra statistic of each row of group labels [M, N] over values [N]: for every
    pair from an earlier and a later group, 2 if the later value is larger, 1 if equal (integers, exact)."""
    v = np.asarray(values, np.float64)
    c2 = 2 * (v[:, None] < v[None, :]) + (v[:, None] == v[None, :])
    out = np.zeros(labels.shape[0], np.int64)
    for a, b in zip(*np.nonzero(c2)):
        out += c2[a, b] * (labels[:, a] < labels[:, b])
    return out


def _assignments(sizes) -> np.ndarray:
    """Every way to give N = sum(sizes) positions the group labels 0.. with these group sizes: [M, N]."""
    n_all = sum(sizes)
    rows = np.full((1, n_all), len(sizes) - 1, np.int8)  # what no earlier group takes is the last group's
    free = np.arange(n_all)[None]  # [M, F]: the positions each row has not given out yet
    for g, n in enumerate(sizes[:-1]):
        f = free.shape[1]
        comb = np.array(list(itertools.combinations(range(f), n)), np.int64).reshape(-1, n)  # [C, n]
        rest = np.array([[i for i in range(f) if i not in c] for c in comb], np.int64).reshape(len(comb), f - n)
        m, c = rows.shape[0], comb.shape[0]
        rows = np.repeat(rows, c, axis=0)
        np.put_along_axis(rows, free[:, comb].reshape(m * c, n), g, axis=1)
        free = free[:, rest].reshape(m * c, f - n)
    return rows


def _count(sizes) -> int:
    return math.factorial(sum(sizes)) // math.prod(math.factorial(n) for n in sizes)


def trend_test(strata, reps: int = 100_000, seed: int = 0) -> dict:
    """One-sided Jonckheere-Terpstra test that scores rise along an order of groups: strata is a list (e.g.
    robots) of lists of groups in the hypothesised increasing order (e.g. seed means of plain, latent,
    latent + adversarial). J sums over strata, and the null hypothesis is that within each stratum the
    scores are exchangeable between the groups; p = P(J >= J observed). Exact (the null distribution of
    each stratum enumerated, convolved over strata) when every stratum has at most EXACT_LIMIT assignments,
    else by `reps` random permutations within each stratum (p = (1 + hits) / (1 + reps)). With two groups
    it is the one-sided Mann-Whitney test; 3 seeds per group cannot reach p < 0.05 with two groups (the
    least p is 1/20), with three they can (1/1680)."""
    strata = [[np.asarray(g, np.float64).ravel() for g in groups] for groups in strata]
    if not strata or any(len(groups) < 2 or any(g.size == 0 for g in groups) for groups in strata):
        raise ValueError("a trend test needs, in every stratum, at least two non-empty groups")
    sizes = [[g.size for g in groups] for groups in strata]
    values = [np.concatenate(groups) for groups in strata]
    labels = [np.repeat(np.arange(len(n)), n)[None] for n in sizes]
    observed = sum(int(_twice_j(lab, v)[0]) for lab, v in zip(labels, values))
    j_max = sum(sum(a * b for a, b in itertools.combinations(n, 2)) for n in sizes)
    exact = all(_count(n) <= EXACT_LIMIT for n in sizes)
    if exact:
        dist = np.ones(1)
        for n, v in zip(sizes, values):
            counts = np.bincount(_twice_j(_assignments(n), v), minlength=2 * j_max + 1)
            dist = np.convolve(dist, counts / counts.sum())
        p = float(dist[observed:].sum())
    else:
        rng = np.random.default_rng(seed)
        total = np.zeros(reps, np.int64)
        for lab, v in zip(labels, values):
            perms = np.argsort(rng.random((reps, v.size)), axis=1)  # a uniform permutation of the labels per row
            total += _twice_j(lab[0][perms], v)
        p = float((1 + np.sum(total >= observed)) / (1 + reps))
    p = min(p, 1.0)
    return {"J": observed / 2, "J_max": j_max, "p": p, "exact": exact, "groups": sizes,
            "significant": bool(p < ALPHA)}
