"""The cross-play protocol (mjx_assist.protocol) on the probe task: outputs, resuming, the statistics on data
with known answers, the z audit and the diversity measure on receivers whose behaviour is set by hand, and
the command line's one-line errors."""

from __future__ import annotations

import itertools
import dataclasses
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tarfile
import types

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.stats
from flax import struct
from cli_scripts import script
from probe_env import LENGTH, ProbeEnv

from mjx_assist.config import TrainConfig
from mjx_assist.evaluation import Engine, LoadedRun, Pairing
from mjx_assist.evaluation.behaviour import behaviour_fn, head_at_arrival
from mjx_assist.protocol import ProtocolSpec, audit, diversity, run_protocol, stats
from mjx_assist.protocol import __main__ as cli
from mjx_assist.protocol.cache import Evaluator, ResultCache
from mjx_assist.studies.stepwise_eval import Stepwise
from mjx_assist.training.checkpoint import Checkpoints, read_config, write_config

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EPOCHS = 4
BASE = TrainConfig.preset("fast", num_envs=8, steps_per_env=10, log_every=2, checkpoint_every=2)
STEPS = 8 * 10 * EPOCHS
EPISODES = 3
LATENT = ("ppo-lppo", "ppo-lppo-adv")


def spec_for(root, **kw):
    kw = {"robots": ("jaco",), "seeds": 2, "partners": 2, "steps": STEPS, "run_root": str(root),
          "methods": ("ppo-ppo", "ppo-lppo", "ppo-lppo-adv"), "partner_method": "ppo-ppo",
          "episodes": EPISODES, "z_grid": 3, "bootstrap_reps": 2000, "matrix": "full", **kw}
    return ProtocolSpec(**kw)


class Trainer:
    """train() that records what it was asked to do; `stop_first` interrupts the first run after its first
    checkpoint, like Ctrl-C."""

    def __init__(self, stop_first=False):
        self.calls, self.stop_first = [], stop_first

    def __call__(self, cfg, env=None, progress_fn=None, resume=False):
        from mjx_assist.training import train

        self.calls.append((os.path.basename(cfg.run.run_dir), resume))
        if self.stop_first and len(self.calls) == 1:
            def progress_fn(steps, metrics):
                raise Interrupt
        return train(cfg, env=env, progress_fn=progress_fn, resume=resume)


class Interrupt(Exception):
    pass


def protocol(spec, trainer=None, **kw):
    logs, evaluated = [], []
    result = run_protocol(spec, BASE, lambda robot: ProbeEnv(), train_fn=trainer or Trainer(), log=logs.append,
                          on_evaluated=kw.pop("on_evaluated", evaluated.append), **kw)
    return types.SimpleNamespace(result=result, logs="\n".join(logs), evaluated=evaluated)


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    root = tmp_path_factory.mktemp("protocol")
    trainer = Trainer()
    out = protocol(spec_for(root), trainer)
    out.root, out.trainer, out.out = root, trainer, root / "protocol"
    return out


def read(path):
    return json.loads(path.read_text())


def run_dir(root, method, seed=0, n=2):
    return root / f"jaco-{method}-s{seed}x{n}-{STEPS}"


# ------------------------------------------------------------------------------------------------ end to end
def test_trains_each_method_and_a_disjoint_partner_population(first):
    names = [name for name, _ in first.trainer.calls]
    assert names == [run_dir(first.root, m).name for m in ("ppo-ppo", *LATENT)] + [
        run_dir(first.root, "ppo-ppo", 1000).name]
    assert not any(resume for _, resume in first.trainer.calls)
    partner = read_config(run_dir(first.root, "ppo-ppo", 1000))
    assert (partner.method, partner.run.seed, partner.run.num_seeds) == ("ppo-ppo", 1000, 2)
    # said up front: 4 runs x 2 seeds x 4 epochs x 80 steps
    assert "4 runs: 4 to train, 0 to resume, 0 reused; 2,560 env steps to do" in first.logs
    assert "(full matrix): 48 caregiver-receiver pairings and 2 partners' own pairs x 3 episodes" in first.logs
    # one batch: 48 pairings, the 2 partners' own, 2 x 2 grids of 9 styles, 2 x 2 seeds of 4 corners
    assert "jaco: evaluating 58 of 58 results: 102 pairings x 3 episodes (0 cached)" in first.logs


def test_matrix_cells_are_the_pairings_they_name(first):
    """Cells checked against episodes played here by the per-pairing loop (studies.stepwise_eval): row =
    caregiver seed, column = receiver seed, the training column on each method's diagonal, the test column
    over the partners."""
    m = read(first.out / "crossplay.json")["matrices"]["jaco"]
    assert m["partners"] == "partners: ppo-ppo"
    assert m["rows"] == [[meth, i] for meth in ("ppo-ppo", *LATENT) for i in range(2)]
    assert m["cols"] == m["rows"] + [["partners: ppo-ppo", j] for j in range(2)]
    returns = np.array(m["returns"])
    assert returns.shape == (6, 8, EPISODES)
    env = ProbeEnv()
    care = LoadedRun(run_dir(first.root, "ppo-lppo-adv"), env=env)
    partner = LoadedRun(run_dir(first.root, "ppo-ppo", 1000), env=env)
    loop = Stepwise(env, EPISODES)

    def episodes(receiver, i, j):
        key = jax.random.fold_in(jax.random.PRNGKey(0), i)  # the documented key of caregiver seed i
        return loop.play(Pairing(care, i, receiver, j, key))["return"]

    own = episodes(care, 1, 1)
    with_partner = episodes(partner, 1, 0)
    np.testing.assert_allclose(returns[5, 5], own, rtol=1e-5)
    np.testing.assert_allclose(returns[5, 6], with_partner, rtol=1e-5)
    assert not np.allclose(own, with_partner)  # the receiver matters

    table = read(first.out / "table.json")
    cell = next(c for c in table["cells"] if c["method"] == "ppo-lppo-adv")
    assert cell["train"]["seeds"][1] == pytest.approx(own.mean(), rel=1e-5)
    assert cell["test"]["seeds"][1] == pytest.approx(returns[5, 6:].mean(), rel=1e-5)
    assert cell["train"]["mean"] == pytest.approx(np.mean([returns[4, 4].mean(), own.mean()]), rel=1e-5)


def test_the_partner_population_is_tabulated_with_itself(first):
    """Each partner seed's own pair (its caregiver with its receiver, on the start states of its seed's key) is
    evaluated beside the table, with what the table's caregivers score with its receiver: table.json's
    partner_pairs against episodes played here by the per-pairing loop and the matrix's partner columns."""
    table = read(first.out / "table.json")
    pairs = table["partner_pairs"]["jaco"]
    env = ProbeEnv()
    partner = LoadedRun(run_dir(first.root, "ppo-ppo", 1000), env=env)
    loop = Stepwise(env, EPISODES)
    for j in range(2):
        own = loop.play(Pairing(partner, j, partner, j, jax.random.fold_in(jax.random.PRNGKey(0), j)))
        assert pairs["own"][j] == pytest.approx(float(np.mean(own["return"])), rel=1e-5)
        assert pairs["own_task_success"][j] == pytest.approx(float(np.mean(own["task_success"])))
    m = read(first.out / "crossplay.json")["matrices"]["jaco"]
    means = np.array(m["mean"], np.float64)  # the full matrix: every caregiver row with both partners
    np.testing.assert_allclose(pairs["with_caregivers"], means[:, 6:].mean(0), rtol=1e-6)
    md = (first.out / "table.md").read_text()
    assert "## The partner population" in md and f"| jaco | 1 | {pairs['own'][1]:.1f} |" in md


def test_table_statistics_come_from_the_matrix(first):
    table = read(first.out / "table.json")
    m = read(first.out / "crossplay.json")["matrices"]["jaco"]
    mean = np.array(m["returns"]).mean(-1)
    assert table["partners"] == "partners: ppo-ppo"
    by = {c["method"]: c for c in table["cells"]}
    train = {meth: mean[[2 * k, 2 * k + 1], [2 * k, 2 * k + 1]] for k, meth in enumerate(("ppo-ppo", *LATENT))}
    test = {meth: mean[[2 * k, 2 * k + 1], 6:].mean(1) for k, meth in enumerate(("ppo-ppo", *LATENT))}
    for meth, cell in by.items():
        assert cell["train"]["std"] == pytest.approx(np.std(train[meth], ddof=1), rel=1e-5)
        # paired: the same caregiver seeds on the same start states
        assert cell["train_vs_test"]["p"] == pytest.approx(scipy.stats.ttest_rel(train[meth], test[meth]).pvalue)
        k = ("ppo-ppo", *LATENT).index(meth)
        returns = np.array(m["returns"], np.float64)
        own_episodes = np.stack([returns[2 * k, 2 * k], returns[2 * k + 1, 2 * k + 1]])  # [seeds, E]
        assert cell["train"]["std_episodes"] == pytest.approx(np.std(own_episodes), rel=1e-5)
        ci = table["iqm"][meth]["test"]["all_robots"]
        assert ci["ci"][0] <= ci["iqm"] <= ci["ci"][1]
        assert ci["iqm"] == pytest.approx(test[meth].mean(), rel=1e-5)  # the IQM of two values is their mean
    assert "vs_baseline" not in by["ppo-ppo"]
    assert by["ppo-lppo"]["vs_baseline"]["method"] == "ppo-ppo"
    assert by["ppo-lppo"]["vs_baseline"]["test"]["p"] == pytest.approx(
        scipy.stats.ttest_ind(test["ppo-lppo"], test["ppo-ppo"]).pvalue)
    # the paper's ordering: the test column's seed means of plain < latent < latent + adversarial
    (order,) = table["ordering"]
    assert (order["family"], order["order"], order["column"]) == ("ppo", ["ppo-ppo", *LATENT], "test")
    expected = stats.trend_test([[test[meth] for meth in ("ppo-ppo", *LATENT)]])
    assert order["robots"]["jaco"]["p"] == pytest.approx(expected["p"]) and "all_robots" not in order
    j = sum((a < b) + 0.5 * (a == b) for i, j_ in itertools.combinations(range(3), 2)
            for a in test[("ppo-ppo", *LATENT)[i]] for b in test[("ppo-ppo", *LATENT)[j_]])
    assert order["robots"]["jaco"]["J"] == pytest.approx(j) and order["robots"]["jaco"]["J_max"] == 12
    md = (first.out / "table.md").read_text()
    assert "**partners: ppo-ppo**" in md and "| ppo-lppo-adv | " in md
    assert f"| ppo | ppo-ppo < ppo-lppo < ppo-lppo-adv | jaco | {j:g} / 12 |" in md
    value = by["ppo-ppo"]["train"]
    assert (f"{value['mean']:.1f} ± {value['std_episodes']:.1f} [± {value['std']:.1f}]"
            in md.split("| ppo-ppo | ")[1].splitlines()[0])


def test_audit_diversity_and_figure_files(first):
    for name in ("audit.json", "diversity.json", "plan.json", "crossplay.json", "table.json"):
        assert read(first.out / name)["partners"] == "partners: ppo-ppo", name  # every output names them
    a = read(first.out / "audit.json")
    runs = a["robots"]["jaco"]["runs"]
    assert sorted(runs) == sorted(LATENT)
    values = np.array(runs["ppo-lppo-adv"]["values"])
    assert values.shape == (2, 9)
    grid = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=2)), np.float32)  # the last axis fastest
    np.testing.assert_array_equal(runs["ppo-lppo-adv"]["grid"], grid)
    # seed 1's row, played here by the per-pairing loop: each z of the grid for 3 episodes, all on the start
    # states of the documented key of caregiver seed 1
    care = LoadedRun(run_dir(first.root, "ppo-lppo-adv"), env=ProbeEnv())
    loop, key = Stepwise(care.env, EPISODES), jax.random.fold_in(jax.random.PRNGKey(0), 1)
    np.testing.assert_allclose(values[1], [loop.play(Pairing(care, 1, care, 1, key, z))["return"].mean()
                                           for z in grid], rtol=1e-5)
    assert np.ptp(values[1]) > 0.1  # the style matters to this receiver
    worst = runs["ppo-lppo-adv"]["worst_per_seed"][1]
    assert worst["return"] == pytest.approx(values[1].min()) and worst["z"] == grid[values[1].argmin()].tolist()
    comparison = a["robots"]["jaco"]["comparisons"][0]
    assert (comparison["adversarial"], comparison["uniform"]) == ("ppo-lppo-adv", "ppo-lppo")
    table = read(first.out / "table.json")
    assert set(table["diversity"]["jaco"]) == set(LATENT)
    assert all(d["diversity"] > 0 and math.isfinite(d["within"]) for d in table["diversity"]["jaco"].values())
    for name in ("crossplay_jaco.png", "zaudit_jaco_ppo-lppo.png", "zaudit_jaco_ppo-lppo-adv.png"):
        import matplotlib.image

        img = matplotlib.image.imread(first.out / name)
        assert img.ndim == 3 and img.shape[0] > 200 and img[..., :3].std() > 0.05, name  # a picture, not blank
    assert not list(first.out.rglob(".*tmp*"))  # no temporary file left behind


# --------------------------------------------------------------------------------------------------- resuming
def test_a_second_call_trains_and_evaluates_nothing(first):
    evals = sorted((first.out / "evals").glob("*.json"))
    # pairings, the partners' own pairs, z grids, corner styles
    assert len(evals) == len(first.evaluated) == 48 + 2 + 2 * 2 + 2 * 2
    assert all(read(p)["key"]["env"] and read(p)["key"]["code"] for p in evals)  # the env and code they used
    mtimes = [p.stat().st_mtime_ns for p in evals]
    trainer = Trainer()
    again = protocol(spec_for(first.root), trainer)
    assert trainer.calls == [] and again.evaluated == []
    assert "4 runs: 0 to train, 0 to resume, 4 reused; 0 env steps to do" in again.logs
    assert [p.stat().st_mtime_ns for p in evals] == mtimes
    assert json.dumps(again.result["table"]["cells"]) == json.dumps(read(first.out / "table.json")["cells"])


def test_an_interrupted_evaluation_resumes_where_it_stopped(first, tmp_path):
    # an output dir that misses 8 evaluations; the protocol is interrupted after computing 3 of them
    shutil.copytree(first.out, tmp_path / "out")
    missing = sorted((tmp_path / "out" / "evals").glob("*.json"))[::7][:8]
    for path in missing:
        path.unlink()
    spec = spec_for(first.root, out_dir=str(tmp_path / "out"))
    done = []

    def stop_after_three(path):
        done.append(path)
        if len(done) == 3:
            raise Interrupt

    with pytest.raises(Interrupt):
        protocol(spec, on_evaluated=stop_after_three)
    trainer = Trainer()
    rest = protocol(spec, trainer)
    assert trainer.calls == []
    assert len(rest.evaluated) == 5 and set(done + rest.evaluated) == set(missing)
    # the same numbers as the uninterrupted protocol (same seeds, same episodes)
    assert read(tmp_path / "out" / "table.json")["cells"] == read(first.out / "table.json")["cells"]


def test_finished_runs_carried_as_their_last_policies_are_reused(first, tmp_path):
    """What a GPU lease brings back of a finished run (config, metrics and the last checkpoint without its
    training state) is a done run: nothing is trained, and a fresh output dir gets the same table."""
    for src in first.root.glob("jaco-*"):
        last = Checkpoints(src).latest_step()
        dst = tmp_path / "runs" / src.name
        shutil.copytree(src / "checkpoints" / str(last), dst / "checkpoints" / str(last),
                        ignore=shutil.ignore_patterns("carry"))
        for name in ("config.json", "metrics.csv"):
            shutil.copy(src / name, dst / name)
        assert not Checkpoints(dst).is_full(last) and Checkpoints(dst).steps() == [last]
    trainer = Trainer()
    out = protocol(spec_for(tmp_path / "runs", out_dir=str(tmp_path / "out")), trainer)
    assert trainer.calls == []
    assert "4 runs: 0 to train, 0 to resume, 4 reused; 0 env steps to do" in out.logs
    assert len(out.evaluated) == 58  # computed anew, not read from the first output dir
    assert read(tmp_path / "out" / "table.json")["cells"] == read(first.out / "table.json")["cells"]


def test_z_grid_0_evaluates_the_table_columns_alone(first, tmp_path):
    """--z-grid 0 (a CPU's budget): only the cross-play pairings are evaluated, with the very numbers of the full
    protocol; no audit or diversity is computed, written or tabulated, and table.md says so."""
    out = protocol(spec_for(first.root, out_dir=str(tmp_path / "out"), z_grid=0))
    assert len(out.evaluated) == 50 and all(pathlib.Path(p).name.startswith("pairing-") for p in out.evaluated)
    assert not (tmp_path / "out" / "audit.json").exists() and not (tmp_path / "out" / "diversity.json").exists()
    table, full = read(tmp_path / "out" / "table.json"), read(first.out / "table.json")
    assert table["cells"] == full["cells"] and table["ordering"] == full["ordering"]
    assert table["z_audit"] is False and full["z_audit"] is True and table["audit"] == table["diversity"] == {}
    md = (tmp_path / "out" / "table.md").read_text()
    assert "not evaluated (`--z-grid 0`)" in md and "Worst-case style" not in md and "Diversity" not in md
    assert "Worst-case style" in (first.out / "table.md").read_text()


def test_an_interrupted_training_resumes_and_dirs_are_reused(tmp_path):
    spec = spec_for(tmp_path, methods=("ppo-ppo",))
    with pytest.raises(Interrupt):
        protocol(spec, Trainer(stop_first=True))
    own, partner = run_dir(tmp_path, "ppo-ppo"), run_dir(tmp_path, "ppo-ppo", 1000)
    assert Checkpoints(own).latest_step() == 2
    # a run dir that train() left without a checkpoint is moved aside, never overwritten
    write_config(partner, read_config(own).with_run(seed=1000, run_dir=str(partner)))
    trainer = Trainer()
    out = protocol(spec, trainer)
    assert trainer.calls == [(own.name, True), (partner.name, False)]
    assert "2 runs: 1 to train, 1 to resume, 0 reused" in out.logs
    assert (tmp_path / (partner.name + ".no-checkpoint") / "config.json").is_file()
    assert Checkpoints(own).latest_step() == Checkpoints(partner).latest_step() == EPOCHS
    # a finished run under another name with the same config is found and reused
    os.replace(partner, tmp_path / "my-partners")
    trainer = Trainer()
    out = protocol(spec, trainer)
    assert trainer.calls == [] and out.evaluated == []  # same checkpoints: the cached results serve
    assert "my-partners" in out.logs


def test_figures_flag_writes_corner_videos_and_stills(first, tmp_path):
    imageio = pytest.importorskip("imageio.v2", reason="MP4s need the video extra")

    def renderer(state):  # a stand-in for StateRenderer: the frame's shade is the step
        return np.full((24, 32, 3), int(state.info["step"]) * 20, np.uint8)

    out = protocol(spec_for(first.root), figures_on=True, renderer=renderer)
    assert out.evaluated == []
    for m in LATENT:
        mp4 = first.out / "figures" / f"corners_jaco_{m}.mp4"
        frames = imageio.mimread(mp4)
        assert len(frames) == LENGTH and frames[0].shape[:2] == (48, 64)  # 2 x 2 panels of 24 x 32
        assert abs(float(frames[-1].mean()) - 200) < 8 and abs(float(frames[0].mean()) - 20) < 8
        assert (first.out / "figures" / f"corners_jaco_{m}.png").stat().st_size > 5000


# ---------------------------------------------------------------------------------------------------- stats
def test_ttest_known_answers():
    same = stats.ttest([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0])
    assert same["p"] == pytest.approx(1.0) and not same["significant"]
    # [1, 2, 3] vs [4, 5, 6]: pooled variance 1, t = -3 / sqrt(2/3) = -3.674 with 4 dof, p = 0.0213
    apart = stats.ttest([1.0, 2.0, 3.0], [4.0, 5.0, 6.0])
    assert apart["t"] == pytest.approx(-3.6742, abs=1e-4) and apart["p"] == pytest.approx(0.02131, abs=1e-4)
    assert apart["significant"]
    assert stats.ttest([100.0, 101.0, 99.0], [0.0, 1.0, -1.0])["p"] < 1e-4
    assert stats.ttest([5.0, 5.0], [5.0, 5.0])["p"] == 1.0  # no spread, no difference
    assert stats.ttest([5.0, 5.0], [6.0, 6.0])["significant"]
    assert math.isnan(stats.ttest([1.0], [2.0, 3.0])["p"])


def test_trend_test_known_answers(monkeypatch):
    """Jonckheere-Terpstra, one-sided for a rising order: exact p-values that can be counted by hand."""
    rising = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]
    up = stats.trend_test([rising])
    # every one of the 27 cross-group pairs rises, and only 1 of the 9! / (3! 3! 3!) = 1 680 assignments does so
    assert (up["J"], up["J_max"], up["exact"], up["significant"]) == (27, 27, True, True)
    assert up["p"] == pytest.approx(1 / 1680, rel=1e-12)
    assert stats.trend_test([rising[::-1]])["p"] == pytest.approx(1.0)
    # two groups: the one-sided Mann-Whitney test, whose least p with 3 seeds each is 1 / 20
    x, y = [1.0, 2.5, 4.0, 3.3], [3.0, 5.0, 6.1]
    assert stats.trend_test([[x, y]])["p"] == pytest.approx(
        scipy.stats.mannwhitneyu(x, y, alternative="less", method="exact").pvalue, rel=1e-12)
    assert stats.trend_test([[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]])["p"] == pytest.approx(0.05)
    # strata (robots) add their J and are permuted separately: two perfect robots, (1 / 1680)^2
    both = stats.trend_test([rising, rising])
    assert (both["J"], both["J_max"]) == (54, 54) and both["p"] == pytest.approx(1 / 1680 ** 2, rel=1e-9)
    # ties count one half: (1, 1, 2) against (1, 2, 2) has 4 rising pairs and 4 ties
    assert stats.trend_test([[[1.0, 1.0, 2.0], [1.0, 2.0, 2.0]]])["J"] == 6.0
    # unequal groups (5, 4, 3 seeds), then the Monte Carlo path on the same scores agrees with the exact one
    rng = np.random.default_rng(3)
    groups = [rng.normal(size=n) + 0.8 * k for k, n in enumerate((5, 4, 3))]
    exact = stats.trend_test([groups])
    monkeypatch.setattr(stats, "EXACT_LIMIT", 10)
    sampled = stats.trend_test([groups], reps=100_000, seed=1)
    assert exact["exact"] and not sampled["exact"] and sampled["J"] == exact["J"]
    assert abs(sampled["p"] - exact["p"]) < 4 * math.sqrt(exact["p"] * (1 - exact["p"]) / 100_000) + 1e-5
    with pytest.raises(ValueError, match="at least two non-empty groups"):
        stats.trend_test([[[1.0, 2.0]]])
    # the families and their order, whatever order the methods are asked in; a family of one has no test
    from mjx_assist.protocol.report import paper_orders

    assert paper_orders(["td3-ltd3-adv", "ppo-lppo-adv", "td3-td3", "td3-ltd3", "ppo-ppo"]) == [
        ("td3", ["td3-td3", "td3-ltd3", "td3-ltd3-adv"]), ("ppo", ["ppo-ppo", "ppo-lppo-adv"])]
    assert paper_orders(["ppo-lppo-adv", "td3-td3"]) == []


def test_iqm_known_values():
    assert stats.iqm(np.arange(1.0, 9.0)) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    assert stats.iqm([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 1000.0]) == pytest.approx(4.5)  # an outlier is cut
    assert stats.iqm(np.array([[1.0, 5.0], [2.0, 6.0], [3.0, 7.0], [4.0, 8.0]])) == pytest.approx(4.5)  # pooled


def test_bootstrap_interval_covers_the_true_iqm_and_narrows_with_more_runs():
    rng = np.random.default_rng(0)
    widths = {}
    for runs in (10, 200):
        cover, width = [], []
        for _ in range(30):
            scores = rng.normal(5.0, 1.0, (runs, 3))  # a symmetric distribution: its IQM is its mean, 5
            ci = stats.iqm_ci(scores, reps=1000, seed=int(rng.integers(1 << 30)))["ci"]
            cover.append(ci[0] <= 5.0 <= ci[1])
            width.append(ci[1] - ci[0])
        assert np.mean(cover) >= 0.8, (runs, np.mean(cover))
        widths[runs] = np.mean(width)
    assert widths[200] < 0.4 * widths[10]  # about sqrt(10 / 200) = 0.22
    # stratified: each task keeps its number of runs, so two constant tasks give a constant IQM
    scores = np.stack([np.zeros(6), np.full(6, 100.0)], axis=1)
    ci = stats.iqm_ci(scores, reps=2000)
    assert ci["iqm"] == 50.0 and ci["ci"] == [50.0, 50.0]


# ------------------------------------------------------------------------------------ z audit and diversity
class Caregiver:
    """A caregiver that always acts 0.5: the probe's distance term is then 0."""

    latent_dim = 0

    def distribution(self, params, obs, z):
        return jnp.full((obs.shape[0], 2), 0.5) + 0 * params["unused"], jnp.zeros((obs.shape[0], 2))


class Receiver:
    """A receiver whose mean action is w (z - c): the probe charges 0.05 |a|^2 per step, so an episode's
    return is -0.5 w^2 |z - c|^2, worst at the z farthest from c."""

    latent_dim = 2

    def distribution(self, params, obs, z):
        mean = params["w"] * (z - params["c"])
        return mean, jnp.zeros_like(mean)


def fake_run(tmp_path, method, w, c):
    """An object with LoadedRun's interface whose policies are Caregiver and Receiver (one entry per seed)."""
    cfg = TrainConfig.preset("fast", method=method, num_seeds=len(w), run_dir=str(tmp_path / method))
    return types.SimpleNamespace(
        cfg=cfg, dir=tmp_path / method, meta={"epoch": 1, "env_steps": 1}, env=ProbeEnv(), num_seeds=len(w),
        learners={"robot": Caregiver(), "human": Receiver()},
        params={"robot": {"unused": jnp.zeros(len(w))},
                "human": {"w": jnp.asarray(w, jnp.float32), "c": jnp.asarray(c, jnp.float32)}})


def audit_run(cache, run, points, num_episodes, eval_seed=0):
    results = Evaluator(Engine(run.env, num_episodes), cache).resolve(
        audit.requests(run, points, num_episodes, eval_seed))
    return audit.assemble(run, results, points, num_episodes)


def diversity_run(cache, run, corner, num_episodes, eval_seed=0):
    name, fn = behaviour_fn(run.env)
    results = Evaluator(Engine(run.env, num_episodes, behaviour=fn), cache).resolve(
        diversity.requests(run, corner, num_episodes, eval_seed, name))
    return diversity.assemble(run, results, corner, num_episodes, name)


def test_z_audit_finds_the_known_worst_style(tmp_path):
    c = np.array([[0.25, -0.5], [-0.5, 0.25]])
    uniform = fake_run(tmp_path, "ppo-lppo", [2.0, 2.0], c)
    cache = ResultCache(tmp_path / "out")
    result = audit_run(cache, uniform, points=9, num_episodes=2)
    grid = np.array(result["grid"])
    assert grid.shape == (81, 2) and grid.min() == -1.0 and grid.max() == 1.0
    expected = -0.05 * 2.0 ** 2 * ((grid[None] - c[:, None]) ** 2).sum(-1) * LENGTH  # [seeds, G]
    np.testing.assert_allclose(result["values"], expected, rtol=1e-5, atol=1e-5)
    assert [w["z"] for w in result["worst_per_seed"]] == [[-1.0, 1.0], [1.0, -1.0]]
    assert result["worst"]["z"] == [1.0, 1.0]  # farthest from the seeds' mean c, (-0.125, -0.125)
    assert result["worst"]["return"] == pytest.approx(-2.0 * (0.75 ** 2 + 1.5 ** 2), rel=1e-5)  # both seeds
    # a flatter receiver (w = 1) has a higher worst case: the adversarial method "raised" it
    adversarial = fake_run(tmp_path, "ppo-lppo-adv", [1.0, 1.0], c)
    flat = audit_run(cache, adversarial, points=9, num_episodes=2)
    (comparison,) = audit.compare({"ppo-lppo": result, "ppo-lppo-adv": flat})
    assert comparison["raised"] and comparison["ttest"]["significant"]
    # each seed's worst: -0.5 w^2 (1.25^2 + 1.5^2), equal over seeds (no spread: p = 0)
    assert comparison["verdict"] == "raised the worst case (-1.9 vs -7.6; p = 0, significant at 0.05)"
    (comparison,) = audit.compare({"ppo-lppo": flat, "ppo-lppo-adv": result})
    assert not comparison["raised"]


def test_diversity_of_a_known_receiver(tmp_path):
    # mean action w z: the corners (±0.9)^2 give actions on a square of side 1.8 w; no start-state effect
    w = 0.5
    run = fake_run(tmp_path, "ppo-lppo", [w, 0.0], np.zeros((2, 2)))
    result = diversity_run(ResultCache(tmp_path / "out"), run, 0.9, 3)
    side = 1.8 * w
    assert result["per_seed"][0]["diversity"] == pytest.approx((4 * side + 2 * side * math.sqrt(2)) / 6, rel=1e-5)
    assert result["per_seed"][0]["within"] == pytest.approx(0.0, abs=1e-6)
    assert result["per_seed"][1]["diversity"] == pytest.approx(0.0, abs=1e-6)  # a receiver blind to z


def test_eval_diversity_is_the_protocols_measure(tmp_path, monkeypatch):
    """eval.py --diversity: each caregiver with its own receiver at the corner styles, in the program of its
    table pairings; the spread is the known one, on the protocol's start states; no latent receiver: an error."""
    from mjx_assist.evaluation import cli as eval_cli

    w = 0.5
    runs = {"lppo": fake_run(tmp_path, "ppo-lppo", [w, 0.0], np.zeros((2, 2)))}
    monkeypatch.setattr(eval_cli, "LoadedRun", lambda d, env=None, **kw: runs[str(d)])
    (summary,) = eval_cli.evaluate_matrix(["lppo"], episodes=3, diversity=0.9)
    d, side = summary["diversity"], 1.8 * w
    np.testing.assert_allclose(d["styles"], [[-0.9, -0.9], [-0.9, 0.9], [0.9, -0.9], [0.9, 0.9]], rtol=1e-6)
    assert d["per_seed"][0]["diversity"] == pytest.approx((4 * side + 2 * side * math.sqrt(2)) / 6, rel=1e-5)
    assert d["per_seed"][1]["diversity"] == pytest.approx(0.0, abs=1e-6)  # a receiver blind to z
    assert d["diversity"] == pytest.approx(d["per_seed"][0]["diversity"] / 2, rel=1e-6)
    protocol = diversity_run(ResultCache(tmp_path / "out"), runs["lppo"], 0.9, 3)
    assert d["per_seed"] == protocol["per_seed"]
    # the table pairing's own numbers: the receiver at styles drawn per episode, unchanged by --diversity
    (plain,) = eval_cli.evaluate_matrix(["lppo"], episodes=3)
    assert "diversity" not in plain and plain["mean"] == summary["mean"]
    runs["ppo"] = types.SimpleNamespace(**{**vars(runs["lppo"]), "learners": {"robot": Caregiver(),
                                                                                "human": Caregiver()}})
    with pytest.raises(ValueError, match="--diversity needs a latent receiver"):
        eval_cli.evaluate_matrix(["ppo"], episodes=3, diversity=0.9)


@struct.dataclass
class Data:
    qpos: jax.Array


@struct.dataclass
class State:
    data: Data
    info: dict
    metrics: dict


def test_head_pose_at_the_first_food_arrival():
    """Episode 0 eats its first particle at step 2 (two more at step 3): its pose of step 2 counts. Episode 1
    eats nothing: its pose of the last step counts."""
    env = types.SimpleNamespace(h_qadr=np.array([1, 2]), episode_steps=3)
    extra = head_at_arrival(env)
    eaten_total, eaten = [[0, 0], [1, 0], [3, 0]], [[0, 0], [1, 0], [2, 0]]
    total = 0
    for t in range(3):
        qpos = jnp.array([[0.0, 10 * t + 1, 10 * t + 2], [0.0, -10 * t - 1, -10 * t - 2]])
        state = State(Data(qpos), {"eaten_total": jnp.array(eaten_total[t]), "step": jnp.full(2, t + 1)},
                      {"eaten": jnp.array(eaten[t], jnp.float32)})
        total = total + np.asarray(extra(state, None)["behaviour"])
    np.testing.assert_allclose(total, [[11.0, 12.0], [-21.0, -22.0]])


# -------------------------------------------------------------------------------------------- bad arguments
@pytest.mark.parametrize("args, message", [
    (["--robots", "kuka"], "unknown robot 'kuka'; valid: pr2, jaco, baxter, sawyer"),
    (["--methods", "ppo-ppo", "sac-sac"], "unknown method 'sac-sac'"),
    (["--partner-method", "sac-sac"], "unknown partner method 'sac-sac'"),
    (["--preset", "slow"], "unknown preset 'slow'; valid: fast, paper"),
    (["--steps", "0"], "steps must be an integer of at least 1, got 0"),
    (["--seeds", "0"], "seeds must be an integer of at least 1, got 0"),
    (["--partners", "0"], "partners must be an integer of at least 1, got 0"),
    (["--partner-seed", "3", "--seed", "3"], "the partner population needs its own base seed"),
    (["--episodes", "0"], "episodes must be an integer of at least 1"),
    (["--z-grid", "1"], "the z grid needs at least 2 points per dimension (0: no z audit), got 1"),
    (["--partner-steps", "0"], "partner steps must be an integer of at least 1, got 0"),
    (["--impl", "cuda"], "unknown impl 'cuda'; valid: jax, warp"),
    (["--actor", "best"], "unknown actor 'best'; valid: online, average"),
    (["--actor", "average", "--average-polyak", "1"], "the average's polyak must be in (0, 1), got 1.0"),
])
def test_bad_arguments_give_one_line_errors(args, message, capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        cli.main([*args, "--run-root", str(tmp_path), "--dry-run"])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert message in err[-1] and err[-1].startswith("python -m mjx_assist.protocol: error: ")


def test_a_run_root_that_is_a_file_or_holds_another_run(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    with pytest.raises(SystemExit):
        cli.main(["--run-root", str(tmp_path / "file"), "--dry-run"])
    assert "the run root " + str(tmp_path / "file") + " is not a directory" in capsys.readouterr().err
    # the run's own directory holds a run of another config: never reused, never overwritten
    other = TrainConfig.preset("fast", method="ppo-ppo", num_envs=64, num_seeds=5)
    write_config(tmp_path / "jaco-ppo-ppo-s0x5-6000000", other)
    with pytest.raises(SystemExit):
        cli.main(["--robots", "jaco", "--methods", "ppo-ppo", "--partner-method", "ppo-ppo", "--run-root", str(tmp_path),
              "--dry-run"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "holds a different run (run.num_envs: 64 there, 2048 wanted" in err


def test_dry_run_says_what_it_would_do(tmp_path, capsys):
    cli.main(["--robots", "jaco", "pr2", "--run-root", str(tmp_path), "--dry-run"])
    out = capsys.readouterr().out
    # per robot, 5 seeds each: three PPO runs of 118 epochs x 51,200 (6M), td3-td3 and td3-ltd3 of 245 x 8,192
    # (2M), td3-ltd3-adv of 733 x 8,192 (6M), and the td3-td3 partners (2M)
    per_robot = 5 * (3 * 118 * 51_200 + 3 * 245 * 8192 + 733 * 8192)
    assert f"14 runs: 14 to train, 0 to resume, 0 reused; {2 * per_robot:,} env steps to do" in out
    assert "jaco-td3-td3-s1000x5-2000000" in out and "jaco-td3-ltd3-adv-s0x5-6000000" in out
    # per robot, 30 caregiver seeds with their own receiver and 5 partners (the table's cells)
    assert "(table matrix): 360 caregiver-receiver pairings and 10 partners' own pairs x 10 episodes" in out
    assert not list(tmp_path.iterdir())  # nothing written


def test_impl_warp_plans_its_own_runs_beside_the_jax_ones(tmp_path, capsys):
    """--impl warp: every run's config names the Warp backend and its dir says so; a JAX run of the same
    method and budget in the run root is neither reused nor touched (the backends differ at fp level)."""
    from mjx_assist.protocol.plan import plan_runs, wanted_runs

    _, jax_spec, jax_base, _ = cli.parse(["--robots", "jaco", "--methods", "ppo-ppo", "--seeds", "3",
                                         "--run-root", str(tmp_path)])
    write_config(tmp_path / "jaco-ppo-ppo-s0x3-6000000", wanted_runs(jax_spec, jax_base)[0][1])
    _, spec, base, _ = cli.parse(["--robots", "jaco", "--methods", "ppo-ppo", "--seeds", "3", "--impl", "warp",
                                  "--run-root", str(tmp_path)])
    plan = plan_runs(spec, base)
    assert [r.dir.name for r in plan] == ["jaco-ppo-ppo-s0x3-6000000-warp", "jaco-td3-td3-s1000x5-2000000-warp"]
    assert all(r.cfg.env.impl == "warp" and r.status == "train" for r in plan)
    assert [r.status for r in plan_runs(jax_spec, jax_base)] == ["train", "train"]  # the JAX run: no checkpoint
    cli.main(["--robots", "jaco", "--methods", "ppo-ppo", "--seeds", "3", "--impl", "warp", "--run-root",
              str(tmp_path), "--dry-run"])
    assert "2 runs: 2 to train" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["jaco-ppo-ppo-s0x3-6000000"]


def test_an_env_trains_a_run_only_where_it_fits_it():
    """The protocol hands its per-robot env to a run's training only where that env can step the run: same
    backend, and under MuJoCo Warp buffers sized for the run's batch; otherwise train() builds the run's own."""
    from types import SimpleNamespace

    from mjx_assist.config import EnvConfig
    from mjx_assist.protocol.pipeline import serving

    jax_cfg = TrainConfig.preset("fast", method="ppo-ppo", num_envs=8, num_seeds=2)
    warp_cfg = TrainConfig.preset("fast", method="ppo-ppo", env=EnvConfig(impl="warp"), num_envs=8, num_seeds=2)
    jax_env, probe = SimpleNamespace(impl="jax", worlds=None), ProbeEnv()
    eval_env, sized = SimpleNamespace(impl="warp", worlds=16_384), SimpleNamespace(impl="warp", worlds=16)
    assert serving(jax_env, jax_cfg) is jax_env and serving(probe, warp_cfg) is probe
    assert serving(jax_env, warp_cfg) is None and serving(sized, jax_cfg) is None
    assert serving(eval_env, warp_cfg) is None and serving(sized, warp_cfg) is sized
    assert serving(None, warp_cfg) is None


def test_the_command_line_entry_point(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mjx_assist.protocol", "--seeds", "0", "--run-root", str(tmp_path)],
                       cwd=ROOT, env=dict(os.environ, PYTHONPATH=ROOT), capture_output=True, text=True, timeout=300,
                       check=False)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines()[-1].endswith("seeds must be an integer of at least 1, got 0")


# ------------------------------------------------------------------------------------- the real command line
def test_the_real_command_trains_evaluates_writes_and_resumes_on_the_feeding_env(tmp_path):
    """python -m mjx_assist.protocol as a user runs it, on Jaco with a two-epoch budget of 2 envs: it
    trains the method and its partners, evaluates (table cells, z audit, corners) in one program, writes
    every output; run again, it trains and evaluates nothing and writes the same table."""
    # test_train_cli's PPO run (2 epochs of 2 envs x 10 steps): its training program is in the cache
    cmd = [sys.executable, "-m", "mjx_assist.protocol", "--robots", "jaco", "--methods", "ppo-lppo-adv",
           "--partner-method", "ppo-lppo-adv", "--seeds", "1", "--partners", "1", "--steps", "40",
           "--preset", "paper", "--num-envs", "2", "--steps-per-env", "10", "--episodes", "2", "--z-grid", "2",
           "--run-root", str(tmp_path / "runs"), "--out", str(tmp_path / "out")]
    env = dict(os.environ, PYTHONPATH=ROOT)
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3000, check=False)
    assert r.returncode == 0, r.stderr[-3000:]
    out = tmp_path / "out"
    assert "2 runs: 2 to train, 0 to resume, 0 reused; 80 env steps to do" in r.stderr
    # 1 caregiver seed with its own receiver and 1 partner, the partner's own pair, 4 z of the grid, 4 corners:
    # one batch
    assert "jaco: evaluating 5 of 5 results: 11 pairings x 2 episodes (0 cached)" in r.stderr
    for name in ("table.md", "table.json", "crossplay.json", "audit.json", "diversity.json", "plan.json",
                 "crossplay_jaco.png", "zaudit_jaco_ppo-lppo-adv.png"):
        assert (out / name).is_file() and (out / name).stat().st_size > 100, name
    table, matrix = read(out / "table.json"), read(out / "crossplay.json")["matrices"]["jaco"]
    returns = np.array(matrix["returns"], np.float64)  # [1 row, 2 cols (own, partner), 2 episodes]
    assert returns.shape == (1, 2, 2) and np.isfinite(returns).all()
    (cell,) = table["cells"]
    assert cell["train"]["mean"] == pytest.approx(returns[0, 0].mean(), rel=1e-6)
    assert cell["test"]["mean"] == pytest.approx(returns[0, 1].mean(), rel=1e-6)
    assert -400 < cell["train"]["mean"] < 400  # a feeding episode's return, not a placeholder
    assert all(run["env_steps"] == 40 for run in table["runs"])  # read from the checkpoints
    audit_values = np.array(read(out / "audit.json")["robots"]["jaco"]["runs"]["ppo-lppo-adv"]["values"])
    assert audit_values.shape == (1, 4) and np.isfinite(audit_values).all()
    behaviour = read(out / "diversity.json")["robots"]["jaco"]["ppo-lppo-adv"]
    assert behaviour["behaviour"].startswith("head joint angles") and math.isfinite(behaviour["diversity"])
    md = (out / "table.md").read_text()
    assert f"{cell['train']['mean']:.1f} ± {cell['train']['std_episodes']:.1f}" in md
    evals = sorted((out / "evals").glob("*.json"))
    mtimes = [p.stat().st_mtime_ns for p in evals]
    again = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3000, check=False)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "2 runs: 0 to train, 0 to resume, 2 reused; 0 env steps to do" in again.stderr
    assert "protocol: 0 evaluations computed, 5 reused" in again.stderr
    assert [p.stat().st_mtime_ns for p in evals] == mtimes
    assert read(out / "table.json")["cells"] == table["cells"]


def test_the_td3_ab_arms_are_the_protocols_td3_runs(tmp_path):
    """scripts/gpu_td3_ab.sh trains its preset, ltd3 and ltd3adv arms with train.py; the Jaco protocol
    (gpu_protocol_jaco.sh: --seeds 3) must find them as its TD3 runs, and so the ratio8 arm (the preset spelled
    out, J: the stored config of the A/B of 2026-12-21 that made it the preset), and the other arms as none of
    its runs: wide64fuse, ltd3w64fuse and ltd3advw64fuse were the fast preset's settings on 2026-12-25 only."""
    import re

    from mjx_assist.protocol.plan import same_run, wanted_runs

    text = open(os.path.join(ROOT, "scripts", "gpu_td3_ab.sh")).read()
    p_ = re.search(r'^P="([^"]*)"', text, re.M).group(1)
    j = re.search(r'^J="([^"]*)"', text, re.M).group(1).replace("$P", p_)
    arms = {name: flags.replace("$J", j).replace("$P", p_).split()
            for name, flags in re.findall(r'^\s+\[(\w+)\]="([^"]*)"', text, re.M)}
    assert set(arms) == {"preset", "ratio8", "ratio128", "ratio16", "tau05", "wide4k", "b4k", "wide", "wide64",
                         "wide128", "wide64bf", "wide64bfc", "wide64warp", "wide64warpdet", "wide64b8k", "wide64b16k",
                         "wide64b16kstack", "wide128tau", "wide64e8k", "wide64e8kfuse", "wide64e16k",
                         "wide64e16kfuse", "ltd3e16kfuse", "ltd3adve16kfuse", "ltd3e8kfuse", "ltd3adve8kfuse",
                         "wide64fuse", "ltd3w64fuse", "ltd3advw64fuse", "wide96fuse", "wide80fuse", "wide64fuse2",
                         "ltd3w64fuse2", "w64fuse5", "ratio8x5", "widefuse5", "ltd3", "ltd3info",
                         "ltd3adv", "ppowarp"}
    train_cli = script("train")
    _, pspec, base, _ = cli.parse(["--robots", "jaco", "--methods", "td3-td3", "td3-ltd3", "td3-ltd3-adv",
                                   "--seeds", "3", "--partners", "5", "--run-root", str(tmp_path)])
    wanted = wanted_runs(pspec, base)
    found, cfgs = {}, {}
    for name, flags in arms.items():
        cfgs[name] = cfg = train_cli.parse([*flags, "--run-dir", str(tmp_path / name)])[0]
        found[name] = [i for i, (_, w) in enumerate(wanted) if same_run(cfg, w)]
    # the layout of 2026-12-25 (4 096 envs x 2 steps, 128 fused updates of batch 4 096): its three rows' arms,
    # which are the protocol's runs of that day's preset (docs/bench/protocol/jaco_20261225), no longer its runs
    for arm in ("wide64fuse", "ltd3w64fuse", "ltd3advw64fuse"):
        c = cfgs[arm]
        assert (c.run.num_envs, c.run.steps_per_env, c.updates_per_epoch, c.td3.batch_size) == (4096, 2, 128, 4096)
        assert c.td3.fused_agents, arm
    # next17's A/B: five seeds of base 2000 in that layout and in the fast preset (ratio8's run), all else equal
    for five, three in (("w64fuse5", "wide64fuse"), ("ratio8x5", "ratio8")):
        f, t = cfgs[five], cfgs[three]
        assert (f.run.num_seeds, f.run.seed) == (5, 2000)
        same = dataclasses.replace(f.run, num_seeds=3, seed=0, run_dir=t.run.run_dir,
                                   full_checkpoint_every=t.run.full_checkpoint_every)
        assert dataclasses.replace(f, run=same) == t
    # next18's: the same five seeds in `wide`'s layout, its updates fused (the same updates to float rounding)
    f, t = cfgs["widefuse5"], cfgs["wide"]
    assert (f.run.num_seeds, f.run.seed, f.td3.fused_agents, t.td3.fused_agents) == (5, 2000, True, False)
    same = dataclasses.replace(f.run, num_seeds=3, seed=0, run_dir=t.run.run_dir)
    assert dataclasses.replace(f, run=same, td3=dataclasses.replace(f.td3, fused_agents=False)) == t
    # the arms below compare with the fast preset, which ratio8 spells out
    b4k, preset = cfgs["b4k"], cfgs["ratio8"]  # the same draws per transition as the preset in 1/4 the steps
    assert (preset.run.num_envs, preset.run.steps_per_env, preset.updates_per_epoch) == (1024, 8, 1024)
    assert not preset.td3.fused_agents
    assert (b4k.td3.batch_size, b4k.updates_per_epoch) == (4096, 256)
    assert b4k.td3.batch_size * b4k.updates_per_epoch == preset.td3.batch_size * preset.updates_per_epoch
    # the wide arms: the preset's transitions per epoch in 2 steps of 4x the envs, at ~128, 64 and 32 draws each
    for name, draws in (("wide", 128), ("wide64", 64), ("wide128", 32)):
        w = cfgs[name]
        assert (w.run.num_envs, w.run.steps_per_env, w.steps_per_epoch) == (4096, 2, preset.steps_per_epoch)
        assert w.td3.batch_size * w.updates_per_epoch == draws * w.steps_per_epoch
    # wide64's variants: the same run but for the updates' precision or the physics backend
    for name, field, value in (("wide64bf", "matmul_precision", "bf16"), ("wide64bfc", "compute_dtype", "bfloat16")):
        v = cfgs[name]
        assert getattr(v.td3, field) == value and dataclasses.replace(v, run=cfgs["wide64"].run) == dataclasses.replace(
            cfgs["wide64"], td3=v.td3)
        assert dataclasses.replace(v.td3, **{field: getattr(cfgs["wide64"].td3, field)}) == cfgs["wide64"].td3
    # wide64's draws per transition in 1/2 and 1/4 of its updates at 2x and 4x the batch, the targets moving as
    # far per epoch (τ per actor step times actor steps) and nothing else changed
    w64 = cfgs["wide64"]
    for name, batch in (("wide64b8k", 8192), ("wide64b16k", 16384)):
        b = cfgs[name]
        assert b.td3.batch_size == batch and b.td3.batch_size * b.updates_per_epoch == 64 * b.steps_per_epoch
        moved = [(1 - c.td3.polyak) * c.updates_per_epoch / c.td3.policy_delay for c in (b, w64)]
        assert abs(moved[0] - moved[1]) < 1e-9 * moved[1]
        same_td3 = dataclasses.replace(b.td3, batch_size=4096, update_ratio=w64.td3.update_ratio, polyak=w64.td3.polyak)
        assert same_td3 == w64.td3
        assert dataclasses.replace(b, td3=w64.td3, run=dataclasses.replace(b.run, run_dir=w64.run.run_dir)) == w64
    # wide64e8k: wide64's transitions and updates per epoch from twice the envs for one step, nothing else changed
    e8k = cfgs["wide64e8k"]
    assert (e8k.run.num_envs, e8k.run.steps_per_env) == (8192, 1) and e8k.steps_per_epoch == w64.steps_per_epoch
    assert e8k.updates_per_epoch == w64.updates_per_epoch and e8k.td3 == w64.td3
    assert dataclasses.replace(e8k, run=w64.run) == w64
    # wide64e16k: wide64e8k's draws per transition over twice the envs (so twice the transitions and updates)
    e16k = cfgs["wide64e16k"]
    assert (e16k.run.num_envs, e16k.run.steps_per_env) == (16384, 1) and e16k.td3 == e8k.td3
    assert e16k.updates_per_epoch == 2 * e8k.updates_per_epoch and dataclasses.replace(e16k, run=e8k.run) == e8k
    fuse = cfgs["wide64e8kfuse"]  # wide64e8k with both agents' updates in one program (the same updates)
    assert fuse.td3 == dataclasses.replace(e8k.td3, fused_agents=True) and not e8k.td3.fused_agents
    assert dataclasses.replace(fuse, td3=e8k.td3, run=e8k.run) == e8k
    w64fuse = cfgs["wide64fuse"]  # wide64 itself fused (the 2 M rows need its 490 steps an env)
    assert w64fuse.td3 == dataclasses.replace(w64.td3, fused_agents=True)
    assert dataclasses.replace(w64fuse, td3=w64.td3, run=w64.run) == w64
    fuse16 = cfgs["wide64e16kfuse"]
    assert fuse16.td3 == fuse.td3 and dataclasses.replace(fuse16, td3=e16k.td3, run=e16k.run) == e16k
    # at 3 x 16 384 envs a full checkpoint is ~8 GB: the candidate arms write only their final one in full
    # (and so do the 8 192-env rows: about 4 GB in each of three runs at once)
    assert all(cfgs[n].run.full_checkpoint_every > cfgs[n].num_epochs
               for n in ("wide64e16kfuse", "ltd3e16kfuse", "ltd3adve16kfuse", "wide64e8kfuse", "ltd3e8kfuse",
                         "ltd3adve8kfuse", "wide64fuse", "ltd3w64fuse", "ltd3advw64fuse", "wide96fuse",
                         "wide80fuse", "wide64fuse2", "ltd3w64fuse2"))
    # the LTD3 rows in wide64e16kfuse's, wide64e8kfuse's and wide64fuse's settings: the protocol's TD3-LTD3 and
    # TD3-LTD3-adv runs (their budgets, 2 M and 6 M) but for those settings and an actor's average as slow in env
    # steps as the preset's
    for name, row, base in (("ltd3e16kfuse", "ltd3", fuse16), ("ltd3adve16kfuse", "ltd3adv", fuse16),
                            ("ltd3e8kfuse", "ltd3", fuse), ("ltd3adve8kfuse", "ltd3adv", fuse),
                            ("ltd3w64fuse", "ltd3", w64fuse), ("ltd3advw64fuse", "ltd3adv", w64fuse)):
        c, r = cfgs[name], cfgs[row]
        assert c.td3 == dataclasses.replace(base.td3, average_polyak=c.td3.average_polyak) and c.method == r.method
        assert (c.run.num_envs, c.run.steps_per_env) == (base.run.num_envs, base.run.steps_per_env), name
        assert dataclasses.replace(c.run, num_envs=r.run.num_envs, steps_per_env=r.run.steps_per_env,
                                   run_dir=r.run.run_dir, full_checkpoint_every=r.run.full_checkpoint_every) == r.run
        per_env_step = [x.updates_per_epoch / x.td3.policy_delay / x.steps_per_epoch for x in (c, preset)]
        lifetime = [1 / (1 - 0.9998) / per_env_step[1], 1 / (1 - c.td3.average_polyak) / per_env_step[0]]
        assert abs(lifetime[1] / lifetime[0] - 1) < 0.01, name
    # wide96fuse and wide80fuse: wide64fuse with 3/4 and 5/8 of its updates per epoch, nothing else changed
    for name, updates in (("wide96fuse", 96), ("wide80fuse", 80)):
        c = cfgs[name]
        assert c.updates_per_epoch == updates and w64fuse.updates_per_epoch == 128, name
        assert dataclasses.replace(c.td3, update_ratio=w64fuse.td3.update_ratio) == w64fuse.td3
        assert dataclasses.replace(c, td3=w64fuse.td3, run=w64fuse.run) == w64fuse
    # wide64fuse2 and ltd3w64fuse2: two more seeds of wide64fuse and ltd3w64fuse, none of theirs (another base seed)
    for name in ("wide64fuse", "ltd3w64fuse"):
        c, more = cfgs[name], cfgs[name + "2"]
        assert (c.run.seed, c.run.num_seeds, more.run.seed, more.run.num_seeds) == (0, 3, 1, 2), name
        assert dataclasses.replace(more, run=dataclasses.replace(c.run, run_dir=more.run.run_dir, seed=1,
                                                                 num_seeds=2)) == more, name
    # wide128tau: wide128 with its targets moving as far per epoch as wide64's, nothing else changed
    tau, w128 = cfgs["wide128tau"], cfgs["wide128"]
    moved = [(1 - c.td3.polyak) * c.updates_per_epoch / c.td3.policy_delay for c in (tau, w64)]
    assert abs(moved[0] - moved[1]) < 1e-9 * moved[1] and tau.updates_per_epoch == w64.updates_per_epoch // 2
    assert dataclasses.replace(tau, td3=w128.td3, run=w128.run) == w128 and tau.td3.polyak != w128.td3.polyak
    stack = cfgs["wide64b16kstack"]
    assert stack.td3 == dataclasses.replace(cfgs["wide64b16k"].td3, stacked_critics=True)
    assert not w64.td3.stacked_critics
    assert dataclasses.replace(stack, td3=cfgs["wide64b16k"].td3, run=cfgs["wide64b16k"].run) == cfgs["wide64b16k"]
    w64warp = cfgs["wide64warp"]
    assert w64warp.env.impl == "warp" and dataclasses.replace(w64warp, env=cfgs["wide64"].env,
                                                              run=cfgs["wide64"].run) == cfgs["wide64"]
    det = cfgs["wide64warpdet"]
    assert det.env == dataclasses.replace(w64warp.env, warp_deterministic=True) and not w64warp.env.warp_deterministic
    assert dataclasses.replace(det, env=w64warp.env, run=w64warp.run) == w64warp
    # ltd3info: the 2026-12-21 preset's TD3-LTD3 but for the information step's pace, half the actor's as in the
    # LTD3 reference code
    info = cfgs["ltd3info"].td3
    ltd3 = train_cli.parse([*j.split(), "--method", "td3-ltd3", "--run-dir", str(tmp_path / "x")])[0].td3
    assert dataclasses.replace(info, info_lr=ltd3.info_lr, info_every=ltd3.info_every) == ltd3
    assert (info.info_lr / info.info_every) / (info.pi_lr / info.policy_delay) == 0.5
    # ppowarp is the protocol's PPO-LPPO-adv run but for the physics backend (its Warp-vs-JAX comparison)
    _, ppo_spec, ppo_base, _ = cli.parse(["--robots", "jaco", "--methods", "ppo-lppo-adv", "--seeds", "3",
                                          "--run-root", str(tmp_path)])
    warp = cfgs["ppowarp"]
    as_jax = dataclasses.replace(warp, env=dataclasses.replace(warp.env, impl="jax"))
    assert warp.env.impl == "warp" and same_run(as_jax, wanted_runs(ppo_spec, ppo_base)[0][1])
    assert found == {"preset": [0], "ltd3": [1], "ltd3adv": [2], "ratio8": [0], "ratio128": [], "ratio16": [],
                     "tau05": [], "wide4k": [], "b4k": [], "wide": [], "wide64": [], "wide128": [], "wide64bf": [],
                     "wide64bfc": [], "wide64warp": [], "wide64warpdet": [], "wide64b8k": [], "wide64b16k": [],
                     "wide64b16kstack": [], "wide128tau": [], "wide64e8k": [], "wide64e8kfuse": [], "wide64e16k": [],
                     "wide64e16kfuse": [], "ltd3e16kfuse": [], "ltd3adve16kfuse": [], "ltd3e8kfuse": [],
                     "ltd3adve8kfuse": [], "wide64fuse": [], "ltd3w64fuse": [], "ltd3advw64fuse": [],
                     "wide96fuse": [], "wide80fuse": [], "wide64fuse2": [], "ltd3w64fuse2": [], "w64fuse5": [],
                     "widefuse5": [], "ratio8x5": [], "ltd3info": [], "ppowarp": []}
    ab = pathlib.Path(ROOT, "docs", "bench", "td3_ab_jaco_20261221")
    stored = {arm: TrainConfig.from_json((ab / arm / "config.json").read_text()) for arm in ("ratio8", "landed")}
    # that A/B's winner, the ratio8 arm, is the protocol's run again (the fast preset since 2026-12-25 evening)
    assert same_run(stored["ratio8"], cfgs["ratio8"]) and not same_run(stored["landed"], cfgs["ratio8"])
    assert same_run(stored["ratio8"], wanted[0][1]) and not same_run(stored["landed"], wanted[0][1])


def test_a_td3_run_that_kept_its_actors_average_is_the_protocols_run(tmp_path):
    """The slow average of a TD3 actor never acts in training (tests/test_td3.py: the online actor comes out
    bit-identical), so a run that kept one is the protocol's run of its method, planned with the average it
    kept: the runs of docs/bench/jaco_td3_avg_20261222 (JOB=avgab of gpu_combo.sh) are the Jaco protocol's
    TD3-LTD3 and TD3-LTD3-adv rows. A run without the average never stands in for one wanted with it."""
    from mjx_assist.protocol.plan import plan_runs, same_run, wanted_runs

    _, spec, base, _ = cli.parse(["--robots", "jaco", "--methods", "td3-ltd3", "td3-ltd3-adv", "--seeds", "3",
                                  "--run-root", str(tmp_path / "runs")])
    wanted = dict((w.method, w) for _, w in wanted_runs(spec, base)[:2])
    bench = pathlib.Path(ROOT, "docs", "bench", "jaco_td3_avg_20261222")
    stored = {m: TrainConfig.from_json((bench / m / "config.json").read_text()) for m in wanted}
    assert all(s.td3.average_polyak == 0.9998 and w.td3.average_polyak == 0
               for s, w in zip(stored.values(), wanted.values()))
    assert same_run(stored["td3-ltd3"], wanted["td3-ltd3"]) and same_run(stored["td3-ltd3-adv"], wanted["td3-ltd3-adv"])
    assert not same_run(stored["td3-ltd3"], wanted["td3-ltd3-adv"])
    with_average = lambda cfg, a: dataclasses.replace(cfg, td3=dataclasses.replace(cfg.td3, average_polyak=a))
    assert not same_run(wanted["td3-ltd3"], with_average(wanted["td3-ltd3"], 0.9998))  # no average to play
    assert not same_run(with_average(stored["td3-ltd3"], 0.99), with_average(wanted["td3-ltd3"], 0.9998))
    # as a lease brings it back (its last policies, under its own name), it is the protocol's done run and keeps
    # its average; the run without one is still to train
    policies = pathlib.Path(ROOT, "docs", "bench", "protocol", "jaco", "policies")
    with tarfile.open(policies / "pol-jaco-td3-ltd3-avg-s0x3-2000000.tgz") as tar:
        tar.extractall(tmp_path, filter="data")
    plan = {r.method: r for r in plan_runs(spec, base)}
    assert plan["td3-ltd3"].status == "done" and plan["td3-ltd3"].dir.name == "jaco-td3-ltd3-avg-s0x3-2000000"
    assert plan["td3-ltd3"].cfg.td3.average_polyak == 0.9998
    assert plan["td3-ltd3-adv"].status == "train" and plan["td3-ltd3-adv"].cfg.td3.average_polyak == 0


def test_the_committed_tables_runs_are_the_protocols_runs_of_their_preset(tmp_path):
    """The committed Jaco table of 2026-12-22 (docs/bench/protocol/jaco: its seven runs' last policies, the TD3
    caregivers with their actors' averages) is found done by the six-method command that made it, in the fast
    preset. The runs of 2026-12-25 (docs/bench/protocol/jaco_20261225/runs: their configs), trained in that
    day's preset (4 096 envs x 2 steps, 128 fused updates) under the same names, are another preset's: the
    command stops with a one-line error on them rather than tabulate or overwrite them. A change to the preset,
    the plan or the run names that would retrain the first or take the second fails here."""
    from mjx_assist.protocol.plan import plan_runs

    bench = pathlib.Path(ROOT, "docs", "bench", "protocol")
    methods = ["ppo-ppo", "ppo-lppo", "ppo-lppo-adv", "td3-td3", "td3-ltd3", "td3-ltd3-adv"]
    names = ["jaco-ppo-ppo-s0x3-6000000", "jaco-ppo-lppo-s0x3-6000000", "jaco-ppo-lppo-adv-s0x3-6000000",
             "jaco-td3-td3-avg-s0x3-2000000", "jaco-td3-ltd3-avg-s0x3-2000000",
             "jaco-td3-ltd3-adv-avg-s0x3-6000000", "jaco-td3-td3-s1000x5-2000000"]
    archives = sorted((bench / "jaco" / "policies").glob("pol-*.tgz"))
    assert sorted(a.name[4:-4] for a in archives) == sorted(names)
    for day in ("2026-12-22", "2026-12-25"):
        root = tmp_path / day / "runs"
        for archive in archives:
            with tarfile.open(archive) as tar:
                tar.extractall(root.parent, filter="data")
        _, spec, base, _ = cli.parse(["--robots", "jaco", "--methods", *methods, "--seeds", "3", "--partners", "5",
                                      "--actor", "average", "--run-root", str(root)])
        if day == "2026-12-22":
            assert [(r.status, r.dir.name) for r in plan_runs(spec, base)] == [("done", n) for n in names]
            continue
        for name in names[3:]:  # the TD3 runs as that day left them: its configs over the checkpoints
            shutil.copy(bench / "jaco_20261225" / "runs" / name / "config.json", root / name / "config.json")
        with pytest.raises(ValueError, match="jaco-td3-td3-avg-s0x3-2000000 holds a different run"):
            plan_runs(spec, base)



def test_actor_average_trains_td3_runs_with_the_average_and_tabulates_it(tmp_path):
    """--actor average: the TD3 caregivers' runs keep the slow average of their actors (named ...-avg-...), the
    partners do not, and the table's cells are the averaged actors' returns: those of the engine on the same
    pairings with LoadedRun(actor="average"), not the online actors'. The online table from the same runs and
    cache reuses only what does not depend on the actor."""
    from mjx_assist.evaluation import episode_key

    td3 = {"hidden": (32, 32), "batch_size": 32, "update_ratio": 0.25, "replay_size": 2000, "start_steps": 80,
           "update_after": 80}
    base = lambda method: TrainConfig.preset("fast", method=method, num_envs=8, steps_per_env=10, log_every=2,
                                             checkpoint_every=2, td3=td3)
    spec = spec_for(tmp_path, methods=("ppo-ppo", "td3-td3"), partner_method="td3-td3", matrix="table",
                    actor="average", average_polyak=0.9)
    logs = []
    result = run_protocol(spec, base, lambda robot: ProbeEnv(), log=logs.append)
    care, partners = tmp_path / f"jaco-td3-td3-avg-s0x2-{STEPS}", run_dir(tmp_path, "td3-td3", 1000)
    assert read_config(care).td3.average_polyak == 0.9 and read_config(partners).td3.average_polyak == 0
    table = read(tmp_path / "protocol" / "table.json")
    assert table["td3_actor"] == {"actor": "average", "average_polyak": 0.9}
    assert "play the slow average of their actors' iterates (td3.average_polyak = 0.9)" in (
        tmp_path / "protocol" / "table.md").read_text()
    env = ProbeEnv()
    seeds = {}
    for actor in ("average", "online"):
        run = LoadedRun(care, env=env, actor=actor)
        outs = Engine(env, EPISODES).run([Pairing(run, i, run, i, episode_key(0, i)) for i in range(2)])
        seeds[actor] = [float(np.mean(o["return"])) for o in outs]
    cell = lambda table, method: next(c for c in table["cells"] if c["method"] == method)
    np.testing.assert_allclose(cell(result["table"], "td3-td3")["train"]["seeds"], seeds["average"], rtol=1e-5)
    assert not np.allclose(seeds["average"], seeds["online"])  # the actor played matters here
    # then the online table from the same runs and the same cache (JOB=table of gpu_combo.sh): nothing trains,
    # the PPO row's cells (3 a seed: its own receiver and 2 partners) come from the cache, and the TD3
    # caregivers are played anew with their online actors, not served the averaged actors' results
    trainer = Trainer()
    online = run_protocol(dataclasses.replace(spec, actor="online"), base, lambda robot: ProbeEnv(),
                          train_fn=trainer, log=logs.append)
    # (and the 2 partners' own pairs, online actors in both passes)
    assert trainer.calls == [] and online["reused"] == 2 * 3 + 2 and online["evaluated"] == 2 * 3
    assert online["table"]["td3_actor"] == {"actor": "online", "average_polyak": None}
    np.testing.assert_allclose(cell(online["table"], "td3-td3")["train"]["seeds"], seeds["online"], rtol=1e-5)
    assert cell(online["table"], "ppo-ppo") == cell(result["table"], "ppo-ppo")
