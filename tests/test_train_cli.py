"""train.py and eval.py with a tiny budget. On the feeding env, through the scripts: one PPO-family and one
TD3-family method trained and evaluated, cross-play both ways (one eval.py matrix), and a resumed run equal
to an uninterrupted one. In this process, on the probe task (tests/probe_env.py): the other methods through
the same main() functions, and the one-line errors for bad input (one of them through a process too).

The feeding-env runs start as parallel processes (the CPU path spends its time compiling) and share the
tests' JAX compilation cache, so identical programs (the resumed run's) compile once.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from cli_scripts import script
from conftest import compiled
from probe_env import ProbeEnv

from mjx_assist.agents.methods import METHODS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TINY = ("--robot", "jaco", "--preset", "paper", "--num-envs", "2", "--steps-per-env", "10")
# TD3 with a tiny budget: learning starts at once, on small batches
TINY_TD3 = ("--start-steps", "10", "--update-after", "10", "--batch-size", "8", "--replay-size", "100")
# one method of each family on the feeding env; the others' plumbing is the same code, run on the probe task
PPO, TD3 = "ppo-lppo-adv", "td3-ltd3"
TERMS = ("distance", "action", "food", "ee_velocity", "force", "high_force", "food_hit", "food_velocity")


def tiny(method):
    return TINY + (TINY_TD3 if METHODS[method].off_policy else ())


def start(script, *args):
    env = dict(os.environ, PYTHONPATH=ROOT)
    return subprocess.Popen([sys.executable, os.path.join(ROOT, script), *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc, timeout=1500):
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, err[-3000:]
    return out, err


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A PPO and a TD3 run (2 epochs of 20 steps); then, side by side, one eval.py process on the matrix of
    both caregivers with both receivers (one evaluation program), and a copy of the PPO run resumed to 4 epochs
    beside an uninterrupted 4-epoch run. No process reads a run directory another writes (the evaluation
    writes its summary outside the runs), and every program compiles once: the second phase finds the PPO
    training program and the env reset of the first in the compilation cache. The PPO runs keep the paper
    preset's log_every (10, the length of the training program's metric rows), as the protocol's real command
    in test_protocol.py does, whose training program is then this one."""
    from mjx_assist.training.checkpoint import read_config, write_config

    base = tmp_path_factory.mktemp("cli")
    dirs = {m: base / m for m in (PPO, TD3)}
    outputs = {}
    phases = [
        {m: ("train.py", *tiny(m), "--method", m, "--total-steps", "40", "--run-dir", str(d)) for m, d in dirs.items()},
        {"matrix": ("eval.py", "--checkpoint", str(dirs[PPO]), str(dirs[TD3]), "--receiver", str(dirs[TD3]),
                    str(dirs[PPO]), "--episodes", "2", "--z", "0.9", "-0.9", "--json", str(base / "matrix.json"),
                    "--video", str(base / "cross.mp4")),
         "resume": ("train.py", "--resume", str(base / "cut"), "--total-steps", "80"),
         "full": ("train.py", *TINY, "--method", PPO, "--total-steps", "80", "--run-dir", str(base / "full"))},
    ]
    for i, phase in enumerate(phases):
        if i == 1:  # the run to resume: a copy (config.json names its directory)
            shutil.copytree(dirs[PPO], base / "cut")
            write_config(base / "cut", read_config(dirs[PPO]).with_run(run_dir=str(base / "cut")))
        procs = {k: start(*cmd) for k, cmd in phase.items()}
        for k, p in procs.items():
            outputs[k] = finish(p)[0]
    return base, dirs, outputs


# the matrix's pairings, caregiver-major: (caregiver, receiver)
MATRIX = [(PPO, TD3), (PPO, PPO), (TD3, TD3), (TD3, PPO)]


def own_rollout(caregiver_dir, receiver_dir, z=None, episodes=2, seed=0):
    """Mean return and action term (episode sums) of seed 0's deterministic policies over `episodes`
    episodes, rolled out here with
    conftest's compiled env (not eval.py's code): the keys eval.py documents, fold_in(PRNGKey(seed), 0)
    split into reset, z and action keys."""
    from mjx_assist.agents.adversary import uniform_latents
    from mjx_assist.evaluation import LoadedRun

    caregiver = LoadedRun(caregiver_dir)
    receiver = LoadedRun(receiver_dir)
    robot, human = caregiver.learners["robot"], receiver.learners["human"]
    p_r = jax.tree.map(lambda x: x[0], caregiver.params["robot"])
    p_h = jax.tree.map(lambda x: x[0], receiver.params["human"])
    key_reset, key_z, _ = jax.random.split(jax.random.fold_in(jax.random.PRNGKey(seed), 0), 3)
    z = (uniform_latents(key_z, (episodes, human.latent_dim)) if z is None
         else jnp.broadcast_to(jnp.asarray(z, jnp.float32), (episodes, human.latent_dim)))
    act = jax.jit(lambda obs: {"robot": robot.distribution(p_r, obs["robot"], jnp.zeros((episodes, 0)))[0],
                               "human": human.distribution(p_h, obs["human"], z)[0]})
    env = compiled("jaco")
    state = env.reset(jax.random.split(key_reset, episodes))
    total = {"return": 0.0, "action": 0.0}
    for _ in range(env.env.episode_steps):
        state = env.step(state, act(state.obs))
        total = {"return": total["return"] + state.reward, "action": total["action"] + state.metrics["action"]}
    return {k: float(jnp.mean(v)) for k, v in total.items()}


@pytest.mark.parametrize("method", [PPO, TD3])
def test_train_and_eval_on_the_feeding_env(runs, method):
    """Each run's files, and eval.py's summaries and printout of the run's caregiver with both receivers."""
    base, dirs, outputs = runs
    d = dirs[method]
    epochs = 2
    assert sorted(os.listdir(d / "checkpoints")) == ["2"]
    config = json.loads((d / "config.json").read_text())
    assert config["method"] == method and config["env"]["robot"] == "jaco" and config["run"]["num_envs"] == 2
    if METHODS[method].off_policy:
        assert config["td3"]["batch_size"] == 8 and config["td3"]["replay_size"] == 100
    assert (d / "learning_curve.png").stat().st_size > 1000
    rows = (d / "metrics.csv").read_text().splitlines()
    assert rows[0].startswith("epoch,env_steps,seed")
    assert [r.split(",")[:2] for r in rows[1:]] == [[str(e), str(20 * e)] for e in range(1, epochs + 1)]
    pairings = json.loads((base / "matrix.json").read_text())["pairings"]
    assert [(p["method"], p["receiver_method"]) for p in pairings] == MATRIX
    assert [(p["checkpoint"], p["receiver"]) for p in pairings] == [(str(dirs[c]), str(dirs[r])) for c, r in MATRIX]
    for summary in (p for p in pairings if p["method"] == method):
        assert summary["env_steps"] == 20 * epochs and summary["episodes_per_seed"] == 2
        assert len(summary["seed_means"]) == 1 and summary["z"] == [0.9, -0.9]
        mean = summary["mean"]
        # the episode sums add up to the return, as the env's metrics do per step
        assert sum(mean[t] for t in TERMS) == pytest.approx(mean["return"], rel=1e-4)
        assert f"{mean['return']:9.3f}" in outputs["matrix"] and "±" in outputs["matrix"]


def test_eval_returns_match_an_own_rollout_of_the_checkpoints(runs):
    """eval.py's return for each pairing of the matrix is that of the checkpoints' policies rolled out here
    (not eval.py's code); its action term (both agents' actions, the networks' own outputs) is nearer to that
    of its pairing's rollout than to that of the caregiver's other pairing: one program evaluates each pairing
    with the networks it names, and a receiver argument that was ignored would give the other pairing's."""
    base, dirs, _ = runs
    pairings = json.loads((base / "matrix.json").read_text())["pairings"]
    own = [own_rollout(dirs[c], dirs[r], (0.9, -0.9)) for c, r in MATRIX]
    for k, (summary, pair) in enumerate(zip(pairings, MATRIX, strict=True)):
        got, mine, other = summary["mean"], own[k], own[k ^ 1]  # k ^ 1: the same caregiver's other pairing
        # 200 steps of contact dynamics from policy means, which two programs round differently: a food
        # particle hitting the person in one episode and not the other moves a 2-episode mean by 0.5 (1 in 300)
        assert got["return"] == pytest.approx(mine["return"], rel=1e-2), (pair, got["return"], own)
        assert abs(got["action"] - mine["action"]) < abs(got["action"] - other["action"]), (pair, got["action"], own)
    assert pairings[0]["video"] == str(base / "cross.mp4")
    assert (base / "cross.mp4").stat().st_size > 10_000  # 200 rendered frames of the first episode


def test_resume_matches_uninterrupted(runs):
    base, dirs, _ = runs
    cut, full = base / "cut", base / "full"
    assert sorted(os.listdir(cut / "checkpoints")) == ["2", "4"]
    strip = lambda p: [r.split(",")[:3] + r.split(",")[4:] for r in p.read_text().splitlines()]
    a, b = strip(cut / "metrics.csv"), strip(full / "metrics.csv")
    assert len(a) == 5 and a == b  # every metric of all 4 epochs, bit for bit (steps/s aside)
    assert strip(dirs[PPO] / "metrics.csv") == a[:3]  # the original was left alone

    from mjx_assist.evaluation import LoadedRun

    run_a, run_b = LoadedRun(cut), LoadedRun(full)
    assert run_a.meta["epoch"] == run_b.meta["epoch"] == 4
    for x, y in zip(jax.tree.leaves(run_a.params), jax.tree.leaves(run_b.params), strict=True):
        np.testing.assert_array_equal(np.asarray(x), np.asarray(y))
    # and it trained on: epoch 4's policies are not epoch 2's
    before = LoadedRun(dirs[PPO]).params
    assert any(not np.array_equal(np.asarray(x), np.asarray(y))
               for x, y in zip(jax.tree.leaves(before), jax.tree.leaves(run_a.params), strict=True))


# ------------------------------------------------------------------------------- in this process, probe task
@pytest.fixture
def on_probe(monkeypatch):
    """train.py's and eval.py's main() on the probe task instead of the feeding env."""
    import mjx_assist.evaluation.runs
    import mjx_assist.training

    monkeypatch.setattr(mjx_assist.training, "train", functools.partial(mjx_assist.training.train, env=ProbeEnv()))
    monkeypatch.setattr(mjx_assist.evaluation.runs, "env_for", lambda *a, **k: ProbeEnv())
    return script("train"), script("eval")


@pytest.mark.parametrize("method", sorted(set(METHODS) - {PPO, TD3}))
def test_other_methods_through_main_on_the_probe(on_probe, tmp_path, capsys, method):
    train_cli, eval_cli = on_probe
    d = tmp_path / method
    train_cli.main([*tiny(method), "--method", method, "--total-steps", "40", "--run-dir", str(d)])
    out = json.loads(capsys.readouterr().out.splitlines()[0])
    assert out == {"run_dir": str(d), "checkpoint": str(d / "checkpoints" / "2"), "epochs": 2}
    config = json.loads((d / "config.json").read_text())
    assert config["method"] == method and config["run"]["steps_per_env"] == 10
    if METHODS[method].off_policy:
        assert (config["td3"]["start_steps"], config["td3"]["batch_size"]) == (10, 8)
    eval_cli.main(["--checkpoint", str(d), "--episodes", "3"])
    summary = json.loads((d / "eval.json").read_text())
    assert summary["method"] == method and summary["episodes_per_seed"] == 3 and summary["env_steps"] == 40
    # the probe's per-step reward is -|a - 0.5|^2 - effort: the initial policies' near-zero means read about
    # -5 over 10 steps, and 2 epochs move them toward 0.5 (measured: -3.4 for the PPO methods, -1.4 for TD3)
    assert -4.5 < summary["mean"]["return"] < 0.0, summary["mean"]["return"]

    # an existing run is never overwritten
    before = (d / "metrics.csv").read_text()
    with pytest.raises(SystemExit) as stop:
        train_cli.main([*tiny(method), "--method", method, "--total-steps", "40", "--run-dir", str(d)])
    assert stop.value.code == (f"train.py: error: {d} already holds a run; resume it (--resume {d}) or choose "
                               "another run dir")
    assert (d / "metrics.csv").read_text() == before


def test_eval_plays_every_kept_checkpoint_and_the_averaged_actor_on_the_probe(on_probe, tmp_path, capsys, monkeypatch):
    train_cli, eval_cli = on_probe
    d = tmp_path / "avg"
    train_cli.main([*tiny("td3-td3"), "--method", "td3-td3", "--total-steps", "80", "--log-every", "1",
                    "--checkpoint-every", "1", "--average-polyak", "0.9", "--run-dir", str(d)])
    assert json.loads((d / "config.json").read_text())["td3"]["average_polyak"] == 0.9
    capsys.readouterr()
    out = tmp_path / "spread.json"
    eval_cli.main(["--checkpoint", str(d), "--episodes", "2", "--step", "all", "--actor", "average",
                   "--json", str(out)])
    pairings = json.loads(out.read_text())["pairings"]
    # the kept checkpoints (keep 3), each one caregiver of the same program, with the actor that played
    assert [(p["epoch"], p["env_steps"], p["actor"]) for p in pairings] == [(e, 20 * e, "average") for e in (2, 3, 4)]
    assert len({p["mean"]["return"] for p in pairings}) == 3  # three policies, three results
    eval_cli.main(["--checkpoint", str(d), "--episodes", "2", "--step", "3", "--actor", "average"])
    again = json.loads((d / "eval.json").read_text())
    assert again["epoch"] == 3 and again["mean"]["return"] == pairings[1]["mean"]["return"]
    eval_cli.main(["--checkpoint", str(d), "--episodes", "2", "--step", "3"])
    assert json.loads((d / "eval.json").read_text())["actor"] == "online"
    # the snapshot study: every kept checkpoint with both actors, the same numbers as eval.py's
    from mjx_assist.studies import snapshots

    snapshots.main([str(d), "--episodes", "2", "--json", str(tmp_path / "snap.json")])
    snap = json.loads((tmp_path / "snap.json").read_text())
    assert list(snap["actors"]) == ["online", "average"] and snap["actors"]["average"]["epochs"] == [2, 3, 4]
    np.testing.assert_allclose(snap["actors"]["average"]["seed_means"],
                               [[s["return"] for s in p["seed_means"]] for p in pairings], rtol=1e-5)
    assert "average - online:" in capsys.readouterr().out
    assert one_line_error(capsys, "python -m mjx_assist.studies.snapshots", lambda: snapshots.main(
        [str(tmp_path / "none")])) == f"{tmp_path / 'none'} is not a run directory (no config.json)"
    monkeypatch.setattr(sys, "argv", ["eval.py"])
    capsys.readouterr()
    assert one_line_error(capsys, "eval.py", lambda: eval_cli.main(["--checkpoint", str(d), "--step", "1"])) == (
        f"{d} has no checkpoint 1 (it has 2, 3, 4)")
    assert one_line_error(capsys, "eval.py", lambda: eval_cli.main(["--checkpoint", str(d), "--step", "last"])) == (
        "--step takes checkpoint epochs or 'all', got last")


def test_snapshot_spread_and_the_paired_comparison_of_the_actors():
    from mjx_assist.studies.snapshots import compare, spread

    # two checkpoints x two seeds: each seed varies by 2 between its checkpoints, the seeds' means by 1
    s = spread([[1.0, 2.0], [3.0, 4.0]])
    assert s["mean"] == 2.5 and s["between_checkpoints"] == pytest.approx(np.sqrt(2.0))
    assert s["between_seeds"] == pytest.approx(np.sqrt(0.5)) and (s["checkpoints"], s["seeds"]) == (2, 2)
    online = np.array([[10.0, 20.0], [30.0, 40.0]])
    c = compare(online, online + [[1.0, 0.0], [3.0, 2.0]])
    # per seed over its checkpoints: differences 2 and 1, so t = 1.5 / (0.707 / sqrt 2) = 3 with 1 dof
    assert c["difference"] == 1.5 and c["per_checkpoint"] == [0.5, 2.5]
    assert c["t"] == pytest.approx(3.0) and c["p"] == pytest.approx(1 - 2 * np.arctan(3.0) / np.pi)
    with pytest.raises(ValueError, match=r"^the two actors' tables differ in shape: online \(2, 2\), average \(1, 2\)$"):
        compare(online, online[:1])


BAD_INPUT = [
    ("train", ("--robot", "kuka"), "unknown robot 'kuka'; valid: pr2, jaco, baxter, sawyer"),
    ("train", ("--method", "sac"),
     "unknown method 'sac'; valid: ppo-ppo, ppo-lppo, ppo-lppo-adv, td3-td3, td3-ltd3, td3-ltd3-adv"),
    ("train", ("--method", "ppo-ppo", "--batch-size", "8"), "--batch-size applies to the TD3 methods, not ppo-ppo"),
    ("train", ("--method", "td3-td3", "--replay-size", "10"), "an epoch's 8192 transitions exceed td3.replay_size (10)"),
    ("train", ("--method", "td3-td3", "--polyak", "1.5"), "td3.polyak must be in [0, 1], got 1.5"),
    ("train", ("--preset", "slow"), "unknown preset 'slow'; valid: fast, paper"),
    ("train", ("--robot-angles", "polar"), "unknown robot-angles 'polar'; valid: wrapped, sincos"),
    ("train", ("--num-envs", "0"), "run.num_envs must be an integer of at least 1, got 0"),
    ("train", ("--preset", "paper", "--checkpoint-every", "2"),
     "run.checkpoint_every (2) must be a multiple of run.log_every (10)"),
    ("train", ("--resume", "/nonexistent/run"), "/nonexistent/run is not a run directory (no config.json)"),
    ("eval", ("--checkpoint", "/nonexistent/run"), "no run directory /nonexistent/run"),
    ("eval", ("--checkpoint", "/nonexistent/run", "--episodes", "0"), "--episodes must be at least 1"),
    ("eval", ("--checkpoint", "/nonexistent/a", "--receiver", "/nonexistent/b", "/nonexistent/c"),
     "--json is needed with several checkpoints or receivers (no run directory owns the matrix)"),
    ("train", ("--warp-deterministic",), "--warp-deterministic is MuJoCo Warp's setting: it needs --impl warp"),
    ("train", ("--warp-graph", "none"), "--warp-graph is MuJoCo Warp's setting: it needs --impl warp"),
    ("train", ("--impl", "warp", "--warp-graph", "fast"),
     "env.warp_graph must be '' (MJX's choice) or one of warp, warp_staged, warp_staged_ex, jax, none, got 'fast'"),
    ("train", ("--coordinator", "localhost:1"), "--coordinator needs --num-processes and --process-id"),
    ("train", ("--coordinator", "localhost:1", "--num-processes", "2", "--process-id", "2"),
     "--process-id must be in [0, 2)"),
]


def one_line_error(capsys, name, call):
    """Runs call(), which must stop with argparse's exit status 2; returns stderr's error line, checking that
    it is the last line and that no traceback came before it."""
    with pytest.raises(SystemExit) as stop:
        call()
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith(f"{name}: error: "), err
    return last.removeprefix(f"{name}: error: ")


@pytest.mark.parametrize("name, args, message", BAD_INPUT)
def test_bad_input_gives_one_line_error(capsys, monkeypatch, name, args, message):
    cli = script(name)
    monkeypatch.setattr(sys, "argv", [f"{name}.py"])  # argparse names the program after argv[0]
    assert one_line_error(capsys, f"{name}.py", lambda: cli.main(list(args))) == message


def test_bad_input_through_the_process():
    """The same error from a process: exit status 2, the usage and one error line, no traceback."""
    p = start("train.py", "--robot", "kuka")
    _, err = p.communicate(timeout=300)
    assert p.returncode == 2, err[-2000:]
    assert err.splitlines()[0].startswith("usage: train.py") and "Traceback" not in err
    assert err.splitlines()[-1] == "train.py: error: unknown robot 'kuka'; valid: pr2, jaco, baxter, sawyer"


def test_distributed_without_a_cluster_gives_one_line_error():
    p = start("train.py", "--distributed", "--total-steps", "100")
    _, err = p.communicate(timeout=300)
    assert p.returncode == 1, err[-2000:]
    assert err.splitlines()[-1] == "train.py: error: cannot join a multi-host run: coordinator_address should be defined."
    assert "Traceback" not in err


def test_eval_names_a_corrupt_or_truncated_checkpoint(runs, tmp_path, capsys, monkeypatch):
    """eval.py stops with one line naming the checkpoint it cannot read, rather than evaluating an older one."""
    _, dirs, _ = runs
    eval_cli = script("eval")
    monkeypatch.setattr(sys, "argv", ["eval.py"])
    broken = tmp_path / "broken"
    (broken / "checkpoints" / "2").mkdir(parents=True)
    (broken / "config.json").write_text((dirs[PPO] / "config.json").read_text())
    (broken / "checkpoints" / "2" / "policies").write_text("not a checkpoint")
    line = one_line_error(capsys, "eval.py", lambda: eval_cli.main(["--checkpoint", str(broken)]))
    assert line.startswith(f"cannot read checkpoint {broken}/checkpoints/2: "), line

    # the resumed run has checkpoints 2 and 4: its newest is cut short, and the line says how to go back to 2
    base, _, _ = runs
    cut = tmp_path / "cut"
    shutil.copytree(base / "cut", cut)
    assert sorted(os.listdir(cut / "checkpoints")) == ["2", "4"]
    files = [f for f in (cut / "checkpoints" / "4" / "policies").rglob("*") if f.is_file() and f.parent.name == "d"]
    biggest = max(files, key=lambda f: f.stat().st_size)
    os.truncate(biggest, biggest.stat().st_size // 2)
    line = one_line_error(capsys, "eval.py", lambda: eval_cli.main(["--checkpoint", str(cut), "--episodes", "2"]))
    assert line.startswith(f"cannot read checkpoint {cut}/checkpoints/4: "), line
    assert line.endswith(f"(train.py --resume {cut} sets it aside and trains again from the newest readable "
                         "checkpoint)")
