"""studies/precision.py: the divergence measure on known arrays, and the study end to end on CPU, where every
matmul precision computes in float32 and so the trajectories agree bit for bit."""

from __future__ import annotations

import json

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


def test_study_runs_and_cpu_precisions_agree(capsys):
    precision.main(["--batch", "2", "--steps", "3", "--repeats", "1", "--precisions", "highest", "bfloat16"])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert [r["precision"] for r in rows] == ["highest", "bfloat16"]
    assert all(r["reference"] == "highest" and r["env_steps_per_s"] > 0 for r in rows)
    assert rows[1]["max_dqpos_at"] == {"1": 0.0, "2": 0.0, "3": 0.0} and rows[1]["mean_dreturn"] == 0.0
    assert rows[0]["mean_return"] == rows[1]["mean_return"]
