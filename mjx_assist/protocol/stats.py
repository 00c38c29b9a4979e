"""The paper's statistics (mean ± std over seeds, unpaired t-tests at p < 0.05), paired t-tests for matched
columns, and rliable's interquartile
mean with stratified-bootstrap confidence intervals (Agarwal et al., NeurIPS 2021).

rliable itself is not used: it needs arch < 8, whose 7.x releases fail to import with pandas 3 (installed
here), so the IQM and the stratified percentile bootstrap are written out with numpy, as rliable defines
them: IQM = the mean of the middle 50 % of all runs' scores pooled over tasks (scipy.stats.trim_mean with
0.25 cut at each end); each bootstrap resample draws, for every task separately, as many runs as it has,
with replacement; the interval is the percentiles of the resampled statistic."""

from __future__ import annotations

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
