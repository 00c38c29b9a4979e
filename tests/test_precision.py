"""studies/precision.py: the divergence measure on known arrays, the comparison with the reference on planted
trajectories, and the study end to end on the real env (CPU)."""

from __future__ import annotations

import json

import jax.numpy as jnp
import numpy as np
import pytest

from mjx_assist.studies import precision


def test_divergence_reads_the_gap_at_each_checkpoint():
    ref_q, ref_r = np.zeros((6, 3, 2)), np.zeros((6, 3))
    q, r = ref_q.copy(), ref_r.copy()
    q[1, 2, 0] = 0.5  # step 2, env 2
    q[5, 0, 1] = -0.25  # step 6 (the last)
    r[:, 1] = 1.0  # env 1 earns 6 more in all
    d = precision.divergence(q, r, ref_q, ref_r)
    assert d["max_dqpos_at"] == {"1": 0.0, "2": 0.5, "5": 0.0, "6": 0.25}
    assert d["mean_dreturn"] == pytest.approx(2.0)


def test_each_precision_is_compared_with_the_first(monkeypatch):
    offsets = {"highest": 0.0, "default": 0.125}  # a planted difference in the second trajectory

    def planted(env, batch, steps, prec):
        return lambda key: (jnp.full((steps, batch, 3), offsets[prec]), jnp.full((steps, batch), offsets[prec]))

    monkeypatch.setattr(precision, "compiled_trajectory", planted)
    rows = precision.measure(None, 4, 2, 1, ["highest", "default"])
    assert [(r["precision"], r["reference"]) for r in rows] == [("highest", "highest"), ("default", "highest")]
    assert rows[0]["max_dqpos_at"] == {"1": 0.0, "2": 0.0} and rows[0]["mean_dreturn"] == 0.0
    assert rows[1]["max_dqpos_at"] == {"1": 0.125, "2": 0.125} and rows[1]["mean_dreturn"] == pytest.approx(0.25)
    assert rows[1]["mean_return"] == pytest.approx(0.25)


def test_study_runs_on_the_env(capsys):
    precision.main(["--batch", "2", "--steps", "3", "--repeats", "1", "--precisions", "highest"])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert len(rows) == 1 and rows[0]["precision"] == rows[0]["reference"] == "highest"
    assert rows[0]["max_dqpos_at"] == {"1": 0.0, "2": 0.0, "3": 0.0} and rows[0]["env_steps_per_s"] > 0
    assert np.isfinite(rows[0]["mean_return"])
