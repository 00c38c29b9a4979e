"""The feeding env on MuJoCo Warp (issue 22): the same env code on `mjx.put_model(impl="warp")`, gated against
the JAX env and the PyBullet twin on CPU, Jaco, batch of BATCH. docs/fidelity.md ("MuJoCo Warp backend")
states the tolerances measured here."""

from __future__ import annotations

import dataclasses
import json
import pathlib
import sys

import pytest

pytest.importorskip("warp")

import jax
import jax.numpy as jnp
import numpy as np
from conftest import BATCH, ROBOT_PARAMS, compiled
from mujoco import mjx

from mjx_assist import make_env
from mjx_assist.config import EnvConfig, TrainConfig
from mjx_assist.envs import physics, reward
from mjx_assist.envs.wrappers import BatchedAutoReset
from mjx_assist.training.checkpoint import read_config

# seed 5 draws a male (env 0) and a female (env 1) person, on different base poses
SEED = 5


@pytest.fixture(scope="module")
def pair():
    return compiled("jaco", impl="jax"), compiled("jaco", impl="warp")


@pytest.fixture(scope="module")
def sync(pair):
    """Warp states holding a JAX state: positions, velocities, the warm start and what the servo reads from the
    step before (inertia, bias, passive and constraint forces: MJX leaves those of the last substep's start),
    with Warp's kinematics at those positions."""
    warp_env = pair[1].env
    p = warp_env.physics

    def one(w, j):
        jd = j.data
        d = w.data.replace(qpos=jd.qpos, qvel=jd.qvel, qacc_warmstart=jd.qacc_warmstart, qfrc_bias=jd.qfrc_bias,
                           qfrc_passive=jd.qfrc_passive, qfrc_constraint=jd.qfrc_constraint)
        d = d.replace(_impl=d._impl.replace(M=jd._impl.M[p._m_rows, p._m_cols]))
        return w.replace(data=mjx.kinematics(warp_env.model(j.info), d), info=j.info)

    return jax.jit(jax.vmap(one))


def _random_actions(seed, steps):
    keys = jax.random.split(jax.random.PRNGKey(seed), steps)
    out = []
    for k in keys:
        kr, kh = jax.random.split(k)
        out.append({"robot": jax.random.uniform(kr, (BATCH, 7), minval=-1, maxval=1),
                    "human": jax.random.uniform(kh, (BATCH, 4), minval=-1, maxval=1)})
    return out


def test_impl_choice_and_bad_input():
    with pytest.raises(ValueError, match=r"^unknown impl 'mujoco'; valid: jax, warp$"):
        make_env("jaco", impl="mujoco")
    with pytest.raises(ValueError, match="needs worlds"):
        make_env("jaco", impl="warp")
    with pytest.raises(ValueError, match="the jax impl takes none"):
        make_env("jaco", worlds=4)
    with pytest.raises(ValueError, match=r"unknown env.impl 'cuda'"):
        TrainConfig(env=EnvConfig(impl="cuda"))
    with pytest.raises(ValueError, match="runs on one device"):
        TrainConfig(env=EnvConfig(impl="warp")).with_run(devices=2, num_envs=4)
    assert EnvConfig().impl == "jax"


def test_capacity_from_the_scene(pair):
    """The contact bound is the candidate pairs of Warp's broadphase times the most contacts each pair's
    collider returns (checked against the colliders' own signatures), and sizes the shared buffer."""
    from mujoco.mjx.third_party.mujoco_warp._src import collision_primitive as prim
    from mujoco.mjx.third_party.mujoco_warp._src import collision_primitive_core as core

    checked = 0
    for (t1, t2), wrapper in prim._PRIMITIVE_COLLISIONS.items():
        func = getattr(core, wrapper.__name__.removesuffix("_wrapper"), None)
        if func is None:  # the mesh colliders (no mesh in these scenes; capacity() rejects them)
            continue
        out = func.func.__annotations__["return"].__args__
        dist = out[1] if out[0] is int else out[0]  # box-box returns its count first
        key = tuple(physics._G(t) for t in sorted((int(t1), int(t2))))
        assert physics._WARP_PAIR_CONTACTS[key] == (1 if dist is float else dist._length_), key
        checked += 1
    assert checked == len(physics._WARP_PAIR_CONTACTS)
    p = pair[1].env.physics
    pairs = np.asarray(p.models["male"]._impl.nxn_geom_pair_filtered)
    assert len(pairs) == 84 and p.ncon >= len(pairs)  # at least one contact per candidate pair
    assert p.naconmax == p.ncon * BATCH and p.data0._impl.contact__geom.shape[0] == p.naconmax
    assert p.data0._impl.efc__force.shape == (p.nefc,)


def test_step_by_step_matches_jax(pair, sync):
    """From the same states (the reset, then along a JAX trajectory of random actions) one Warp step lands where
    one JAX step does. Both run float32 with the scene's 4 solver iterations; their unconverged contact solves
    differ where food particles collide, and the servo feeds that load forward (measured: joints 2e-7 rad
    typical, up to 1.1e-4 at such an event; food 1e-3 m). So every step gets 5e-4 rad (1.7 % of the
    largest step, 0.03 rad) and food 3 mm, and the median step 1e-5 rad."""
    cj, cw = pair
    env = cj.env
    keys = jax.random.split(jax.random.PRNGKey(SEED), BATCH)
    j, w = cj.reset(keys), cw.reset(keys)
    np.testing.assert_array_equal(np.asarray(j.info["female"]), [False, True])
    for name in ("robot", "human"):
        np.testing.assert_allclose(np.asarray(w.obs[name]), np.asarray(j.obs[name]), atol=1e-5)
    # each env's person reaches Warp's per-world model arrays: the mouths (7 cm apart between the genders)
    # sit where the JAX env puts them
    np.testing.assert_allclose(np.asarray(w.data.site_xpos[:, env.site_mouth]),
                               np.asarray(j.data.site_xpos[:, env.site_mouth]), atol=1e-5)
    mouth = np.asarray(w.data.site_xpos[:, env.site_mouth])
    assert abs(mouth[0, 2] - mouth[1, 2]) > 0.03, mouth
    # so does each env's robot base pose (Jaco's bank has one mount; env 1's is moved 5 cm and turned)
    base_pos = j.info["base_pos"].at[1].add(jnp.array([0.05, 0.0, 0.0]))
    base_quat = j.info["base_quat"].at[1].set(jnp.array([np.cos(0.05), 0.0, 0.0, np.sin(0.05)]))
    j = j.replace(info={**j.info, "base_pos": base_pos, "base_quat": base_quat})
    food, joints = env.food_qadr[:, None] + np.arange(3), []
    for t, a in enumerate(_random_actions(6, 8)):
        j1, w1 = cj.step(j, a), cw.step(sync(w, j), a)
        if t == 0:
            np.testing.assert_allclose(np.asarray(w1.data.xpos[:, env.body_base]), np.asarray(base_pos), atol=1e-6)
            np.testing.assert_allclose(np.asarray(w1.data.xquat[:, env.body_base]), np.asarray(base_quat), atol=1e-6)
            np.testing.assert_allclose(np.asarray(w1.data.site_xpos[:, env.site_spoon]),
                                       np.asarray(j1.data.site_xpos[:, env.site_spoon]), atol=1e-4)
        dq = np.abs(np.asarray(w1.data.qpos) - np.asarray(j1.data.qpos))
        joints.append(max(dq[:, env.r_qadr].max(), dq[:, env.h_qadr].max()))
        assert joints[-1] < 5e-4 and dq[:, food].max() < 3e-3, (t, joints[-1], dq[:, food].max())
        np.testing.assert_allclose(np.asarray(w1.reward), np.asarray(j1.reward), atol=1e-4)
        np.testing.assert_allclose(np.asarray(w1.obs["robot"]), np.asarray(j1.obs["robot"]), atol=1e-3)
        assert not np.asarray(w1.metrics["overflow"]).any()
        j, w = j1, w1
    # away from food collisions the two agree to float32 rounding (a wrong inertia or load is off every step)
    assert np.median(joints) < 1e-5, joints


@pytest.mark.parametrize("robot", ROBOT_PARAMS)
def test_episode_statistics_match_jax(robot):
    """20 steps from the same resets, zero and random actions, each engine on its own, every robot: the parity
    suite's tolerances (6 mm of distance per step, 0.02 rad of joint angle), hence the episode sums of the
    distance and EE-speed terms within 20 steps' worth; the same food eaten, spilled and touched; the same
    actions. Robots other than Jaco run with `-m robots`, as the JAX env's parity suite."""
    cj, cw = compiled(robot), compiled(robot, impl="warp")  # Jaco's are the `pair` fixture's (one cache)
    steps = 20
    zero = {"robot": jnp.zeros((BATCH, 7)), "human": jnp.zeros((BATCH, 4))}
    for actions in ([zero] * steps, _random_actions(7, steps)):
        keys = jax.random.split(jax.random.PRNGKey(SEED + 1), BATCH)
        sums = {}
        for name, c in (("jax", cj), ("warp", cw)):
            s, total = c.reset(keys), {}
            for a in actions:
                s = c.step(s, a)
                for k in ("return", *reward.TERMS, "eaten", "spilled", "hit", "overflow"):
                    v = s.reward if k == "return" else s.metrics[k]
                    total[k] = total.get(k, 0.0) + np.asarray(v, np.float64)
            sums[name] = total, np.asarray(s.data.qpos)
        (tj, qj), (tw, qw) = sums["jax"], sums["warp"]
        env = cj.env
        np.testing.assert_allclose(qw[:, env.r_qadr], qj[:, env.r_qadr], atol=0.02)
        np.testing.assert_allclose(tw["distance"], tj["distance"], atol=steps * 6e-3)
        np.testing.assert_allclose(tw["ee_velocity"], tj["ee_velocity"], atol=steps * 0.015 * 0.25)
        np.testing.assert_allclose(tw["action"], tj["action"], rtol=1e-5)
        for k in ("eaten", "spilled", "hit", "food", "food_hit"):
            np.testing.assert_array_equal(tw[k], tj[k], err_msg=k)
        np.testing.assert_allclose(tw["return"], tj["return"], atol=steps * (6e-3 + 0.015 * 0.25) + 0.05)
        assert tw["overflow"].sum() == 0
    assert tj["action"].min() < -0.1  # the random actions were penalised (the sums compared are not all zero)


def test_spoon_on_face_forces_match_jax(pair, sync):
    """The spoon pushed into the face (parity_cases.press_on_face): Warp reads the spoon-on-person force from
    its own constraint rows, nonzero and, from the same states, near the JAX env's; the force terms follow it."""
    pytest.importorskip("pybullet")
    sys.path.insert(0, str(pathlib.Path(__file__).parent / "parity"))
    import parity_cases as cases

    cj, cw = pair
    state, push = cases.press_on_face(cj, cases.start(cj, seed=13), speed=0.0)
    action = {"robot": jnp.asarray(push), "human": jnp.zeros((BATCH, 4))}
    w = cw.reset(jax.random.split(jax.random.PRNGKey(13), BATCH))
    j, f_j, f_w = state, [], []
    for _ in range(4):
        j1, w1 = cj.step(j, action), cw.step(sync(w, j), action)
        f_j.append(np.asarray(j1.obs["human"][:, 22]))
        f_w.append(np.asarray(w1.obs["human"][:, 22]))
        np.testing.assert_allclose(np.asarray(w1.metrics["force"]), -0.01 * np.asarray(w1.info["total_force_on_human"]),
                                   rtol=1e-5, atol=1e-7)
        np.testing.assert_allclose(np.asarray(w1.obs["robot"][:, 24]), f_w[-1])
        j, w = j1, w1
    f_j, f_w = np.array(f_j), np.array(f_w)
    assert (f_w.sum(0) > 1.0).all(), f_w  # every env presses
    # the first step's contact starts cold and 4 Newton iterations leave its force 16 % apart (measured 4.4
    # against 5.2 N); once warm-started (step 4, after a bounce) they agree to 0.5 %
    np.testing.assert_allclose(f_w.sum(0), f_j.sum(0), rtol=0.25)
    np.testing.assert_allclose(f_w[-1], f_j[-1], rtol=0.02, atol=1e-3)


def test_overflow_is_flagged_and_a_larger_batch_refused():
    """The env flags lost contacts or rows (metrics["overflow"]) from Warp's counts: a state at rest is clean, and
    each count past its capacity sets the flag. A batch larger than the worlds the buffer was sized for is
    refused before it runs (past its buffers a CPU run of Warp crashed this suite once, 2026-12-17)."""
    env = make_env("jaco", impl="warp", worlds=1)
    state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), 1))
    assert not np.asarray(state.metrics["overflow"]).any()
    p, i = env.physics, state.data._impl
    assert 0 < int(i.nacon[0]) <= p.naconmax and 0 < int(i.nefc[0]) <= p.njmax  # food resting in the scoop
    assert not np.asarray(p.overflow(state.data)).any()
    for field, count in (("nacon", p.naconmax + 1), ("ncollision", p.naconmax + 1), ("nefc", p.njmax + 1)):
        lost = state.data.replace(_impl=i.replace(**{field: jnp.full_like(getattr(i, field), count)}))
        assert np.asarray(p.overflow(lost)).all(), field
    with pytest.raises(ValueError, match="a batch of 8 envs exceeds the 1 this MuJoCo Warp env was sized for"):
        BatchedAutoReset(env).reset(jax.random.split(jax.random.PRNGKey(0), 8))


def test_auto_reset_keeps_the_shared_buffer(pair):
    """BatchedAutoReset restarts a finished Warp env (one of the batch, the training loop's staggered path)
    while keeping the contact buffer all envs share; the other env steps on."""
    cw = pair[1]
    wrapped = BatchedAutoReset(cw.env, max_resets=1)
    keys = jax.random.split(jax.random.PRNGKey(SEED), BATCH)
    state = cw.reset(keys)
    state = state.replace(info={**state.info, "step": jnp.array([cw.env.episode_steps - 1, 3], jnp.int32)})
    out = jax.jit(wrapped.step)(state, cw.zeros())
    np.testing.assert_array_equal(np.asarray(out.done), [True, False])
    np.testing.assert_array_equal(np.asarray(out.info["step"]), [0, 4])
    fresh = cw.reset(jax.vmap(jax.random.fold_in)(state.info["key"], jnp.full(BATCH, cw.env.episode_steps)))
    np.testing.assert_allclose(np.asarray(out.data.qpos[0]), np.asarray(fresh.data.qpos[0]), atol=1e-6)
    assert out.data._impl.contact__geom.shape == state.data._impl.contact__geom.shape
    # the stepped env carries on from its own state, and the next batched step runs
    again = cw.step(out, cw.zeros())
    assert np.isfinite(np.asarray(again.obs["robot"])).all()


def test_soak_reads_the_shared_contact_buffer_per_env(pair, tmp_path):
    """The soak's penetration count on Warp: each live contact of the shared buffer counts for its own env
    (worldid), slots past nacon for none; and `soak --impl warp` runs, with zero faults on a random-action
    chunk."""
    from mjx_assist.studies import soak

    cw = pair[1]
    state = cw.start(SEED)
    i = state.data._impl
    n = int(i.nacon[0])
    world = np.asarray(i.contact__worldid)[:n]
    assert set(world) == {0, 1}  # food resting in both envs' spoons
    clean = jax.device_get(soak.faults(cw.env, state))
    assert clean["penetrating"].tolist() == [0, 0] and (clean["max_penetration"] < 0.01).all()
    dist = i.contact__dist.at[int(np.flatnonzero(world == 1)[0])].set(-0.05)  # env 1: a contact 5 cm deep
    dist = dist.at[n].set(-0.5)  # a dead slot (past nacon): no env's
    planted = state.replace(data=state.data.replace(_impl=i.replace(contact__dist=dist)))
    f = jax.device_get(soak.faults(cw.env, planted))
    assert f["penetrating"].tolist() == [0, 1]
    assert f["max_penetration"][1] == pytest.approx(0.05) and f["max_penetration"][0] == clean["max_penetration"][0]
    pairs = np.asarray(jax.device_get(soak.deep_pairs(cw.env, planted.data, 0.01)))
    g1, g2 = (int(g) for g in i.contact__geom[int(np.flatnonzero(world == 1)[0])])
    assert pairs.sum() == 1 and pairs[g1, g2] == 1  # the planted slot's pair; the dead slot none
    out = tmp_path / "soak.jsonl"
    soak.main(["--robot", "jaco", "--impl", "warp", "--steps", "200", "--batch", "2", "--chunk", "100",
               "--out", str(out)])
    line = json.loads(out.read_text())
    assert (line["impl"], line["env_steps"], line["nonfinite"], line["outside"], line["penetrating"]) == (
        "warp", 200, 0, 0, 0)
    assert line["deep_pairs"] == {}
    assert 0 < line["max_penetration"] < 0.01


@pytest.mark.parametrize("robot", ROBOT_PARAMS)
@pytest.mark.parametrize("name", ["test_rollout_tracks_twin_and_control_law", "test_spoon_pressed_on_face_forces"])
def test_pybullet_parity_on_warp(name, robot):
    """The PyBullet-twin checks of the physics that the JAX env passes (tests/parity), run on the Warp env of
    every robot (`-m robots` for the others; the suite's other checks read the model or identical states, not
    the stepping)."""
    pytest.importorskip("pybullet")
    sys.path.insert(0, str(pathlib.Path(__file__).parent / "parity"))
    import test_parity

    getattr(test_parity, name)(compiled(robot, impl="warp"))


def test_training_stops_when_the_physics_loses_contacts(tmp_path, monkeypatch):
    """train() on the Warp env stops with an error naming the epochs in which the physics lost contacts
    (here made to report a loss on every step) and writes no checkpoint that evaluation could read."""
    from mjx_assist.training import train

    cfg = TrainConfig.preset("paper", method="ppo-ppo", env=EnvConfig(impl="warp"), num_envs=2, steps_per_env=2,
                             total_steps=8, log_every=1, checkpoint_every=1, run_dir=str(tmp_path / "run"))
    env = make_env("jaco", impl="warp", worlds=2)
    monkeypatch.setattr(env.physics, "overflow", lambda d: jnp.ones((), bool))
    with pytest.raises(RuntimeError, match=r"lost contacts or constraint rows in epochs 1-1 .*sized for 2 envs"):
        train(cfg, env=env)
    checkpoints = tmp_path / "run" / "checkpoints"
    assert not checkpoints.exists() or not any(checkpoints.iterdir())


def test_the_protocol_trains_and_evaluates_on_warp(pair, tmp_path, capsys):
    """python -m mjx_assist.protocol --impl warp, a one-epoch budget: both runs train on Warp envs sized for
    their own batch, the evaluation on one sized for --chunk-envs, and the table names the backend of its runs."""
    from mjx_assist.protocol import __main__ as cli

    out = tmp_path / "out"
    cli.main(["--robots", "jaco", "--methods", "ppo-ppo", "--partner-method", "ppo-ppo", "--seeds", "1",
              "--partners", "1", "--steps", "20", "--preset", "paper", "--num-envs", "2", "--steps-per-env", "10",
              "--episodes", "2", "--chunk-envs", "4", "--impl", "warp", "--run-root", str(tmp_path / "runs"),
              "--out", str(out)])
    err = capsys.readouterr().err
    assert "2 runs: 2 to train, 0 to resume, 0 reused; 40 env steps to do" in err
    assert "jaco: evaluating 3 of 3 results: 3 pairings x 2 episodes (0 cached)" in err  # and the partner's own
    table = json.loads((out / "table.json").read_text())
    assert [(r["impl"], r["env_steps"]) for r in table["runs"]] == [("warp", 20), ("warp", 20)]
    assert all(read_config(tmp_path / "runs" / pathlib.Path(r["dir"]).name).env.impl == "warp" for r in table["runs"])
    (cell,) = table["cells"]
    assert -400 < cell["train"]["mean"] < 400 and -400 < cell["test"]["mean"] < 400  # measured feeding returns
    assert "| caregiver | jaco | ppo-ppo | warp | 1 (base 0) | 20 |" in (out / "table.md").read_text()
    # the evaluations were played on the Warp env: their stored keys carry its fingerprint, not the JAX env's
    from mjx_assist.evaluation.fingerprint import env_fingerprint

    keys = [json.loads(p.read_text())["key"]["env"] for p in (out / "evals").glob("*.json")]
    assert len(keys) == 3 and set(keys) == {env_fingerprint(pair[1].env)} != {env_fingerprint(pair[0].env)}
    # eval.py on a Warp run trained with 2 envs plays 4 episodes at once, on an env sized for them
    from mjx_assist.evaluation.cli import evaluate

    run_dir = tmp_path / "runs" / pathlib.Path(table["runs"][0]["dir"]).name
    summary = evaluate(run_dir, episodes=4)
    assert summary["episodes_per_seed"] == 4 and -400 < summary["mean"]["return"] < 400
    assert (summary["impl"], summary["trained_impl"]) == ("warp", "warp")
    # eval.py --impl jax: the same Warp-trained policies, loaded onto an MJX-JAX env (built, not stepped)
    from mjx_assist.evaluation.runs import LoadedRun

    own, on_jax = LoadedRun(run_dir), LoadedRun(run_dir, impl="jax")
    assert (own.env.impl, on_jax.env.impl, on_jax.cfg.env.impl, on_jax.env.worlds) == ("warp", "jax", "warp", None)
    jax.tree.map(np.testing.assert_array_equal, own.params, on_jax.params)


def test_warp_profile_times_the_envs_physics_in_three_layers(pair, capfd, tmp_path):
    """studies/warp_profile.py: its layer 1 (MuJoCo Warp's own step) and layer 2 (mjx.step, as the env calls it)
    step the same physics from the env's own resets: bit for bit over the first substeps, with the same
    contacts and constraint rows, each timed call of layer 1 from the resets again, and layer 1 is as quiet
    as the env about the solver's iteration limit (its kernels print to the process's stdout, hence capfd);
    the study runs end to end on CPU and refuses --trace there."""
    from mjx_assist.studies import warp_profile

    env = pair[1].env
    data = warp_profile.start_states(env, BATCH)
    raw, one = warp_profile.WarpLayer(env, data), warp_profile.mjx_layer(env, 1)
    for _ in range(2):
        raw.step()
        data = one(data)
        np.testing.assert_array_equal(raw.qpos(), np.asarray(data.qpos))
        assert int(raw.d.nacon.numpy()[0]) == int(np.asarray(data._impl.nacon).ravel()[0]) > 0
        np.testing.assert_array_equal(raw.d.nefc.numpy(), np.asarray(data._impl.nefc).ravel())
    # each timed call of layer 1 starts from the start states, as layer 2's calls do (it used to step on)
    again = raw.run(2)
    after = [(again(), raw.qpos())[1] for _ in range(2)]
    np.testing.assert_array_equal(after[0], after[1])
    np.testing.assert_array_equal(after[0], np.asarray(data.qpos))
    warp_profile.main(["--batch", "2", "--substeps", "5", "--repeats", "1", "--device-trace", str(tmp_path)])
    out = capfd.readouterr().out
    assert "iterations limit" not in out
    rows = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    assert [r["layer"] for r in rows] == list(warp_profile.LAYERS)
    assert all(r["batch"] == 2 and r["physics_steps_per_s"] > 0 for r in rows)
    # five substeps from the resets leave the food in the spoon: both physics layers end with its contacts
    assert rows[0]["contacts_per_env_at_end"] == rows[1]["contacts_per_env_at_end"] > 0
    # on CPU the trace holds the XLA ops of the JAX layers (Warp's own CPU kernels are none of them); the env
    # step runs more of them than the bare substeps
    # on CPU MJX launches Warp's kernels through XLA ("jax" mode): no CUDA graph is captured or held
    assert all(r["warp_captures_per_substep"] == 0 and r["warp_graphs_cached"] == 0 for r in rows[1:])
    traces = {r["layer"]: r["device_trace"] for r in rows}
    assert traces["warp"] == {"events": 0}
    assert 0 < traces["mjx"]["events"] < traces["env"]["events"]
    assert traces["env"]["top"][0]["ms"] > 0 and traces["env"]["span_ms"] > 0
    with pytest.raises(SystemExit):
        warp_profile.main(["--trace"])


def test_repeat_study_compares_two_runs_bit_for_bit(capfd):
    """studies/repeat.py: two runs of the same seed on Warp's CPU device (its kernels run one thread at a
    time, so its atomic counters hand out slots in one order) agree exactly; a difference planted in one env's
    joint or reward at a given step is reported with that env's share, its size and its step."""
    from mjx_assist.studies import repeat

    repeat.main(["--impl", "warp", "--batch", str(BATCH), "--steps", "3"])
    row = json.loads([line for line in capfd.readouterr().out.splitlines() if line.startswith("{")][-1])
    assert (row["impl"], row["batch"], row["steps"], row["identical"]) == ("warp", BATCH, 3, True)
    assert (row["envs_differing"], row["max_abs_dqpos"], row["first_step_differing"]) == (0.0, 0.0, None)

    q, r = np.zeros((4, 2, 3), np.float32), np.zeros((4, 2), np.float32)
    q2 = q.copy()
    q2[2:, 1, 0] = 1e-7  # from step 3 on, env 1
    out = repeat.compare((q, r), (q2, r))
    assert (out["identical"], out["envs_differing"], out["first_step_differing"]) == (False, 0.5, 3)
    assert out["max_abs_dqpos"] == pytest.approx(1e-7) and out["max_abs_dreward"] == 0.0
    # how far apart by step (the 1-based checkpoints within the run and its last) and in return
    assert out["max_dqpos_at"] == {"1": 0.0, "2": 0.0, "4": pytest.approx(1e-7)} and out["mean_dreturn"] == 0.0
    r3 = r.copy()
    r3[:, 0] = 0.5  # env 0's return 2.0 higher, env 1's the same
    assert repeat.compare((q, r), (q, r3))["mean_dreturn"] == pytest.approx(1.0)
    r2 = r.copy()
    r2[0, 0] = np.nan  # a NaN in one run only differs; in both at the same place it does not
    assert repeat.compare((q, r), (q, r2))["first_step_differing"] == 1
    assert repeat.compare((q, r2), (q, r2))["identical"]
    with pytest.raises(SystemExit):
        repeat.main(["--impl", "mujoco"])


def test_warp_graph_modes_launch_the_same_kernels(pair, tmp_path):
    """envs/physics.py WARP_GRAPHS: the env on MuJoCo Warp with its kernels launched one by one ("none") steps
    exactly as with MJX's default (on a CPU, "jax": XLA runs them); a bad mode, the CUDA-only "warp" modes on a CPU,
    and a mode for the jax impl are one-line errors."""
    default = pair[1]
    env = make_env("jaco", impl="warp", worlds=BATCH, warp_graph="none")
    assert env.physics.graph == "none" and default.env.physics.graph is None
    keys = jax.random.split(jax.random.PRNGKey(SEED), BATCH)
    action = _random_actions(SEED, 1)[0]
    ours = jax.jit(jax.vmap(env.step))(jax.jit(jax.vmap(env.reset))(keys), action)
    theirs = default.step(default.reset(keys), action)
    np.testing.assert_array_equal(np.asarray(ours.data.qpos), np.asarray(theirs.data.qpos))
    np.testing.assert_array_equal(np.asarray(ours.reward), np.asarray(theirs.reward))
    with pytest.raises(ValueError,
                       match="unknown warp_graph 'fast'; valid: warp, warp_staged, warp_staged_ex, jax, none"):
        make_env("jaco", impl="warp", worlds=BATCH, warp_graph="fast")
    for mode in ("warp", "warp_staged", "warp_staged_ex"):
        with pytest.raises(ValueError, match=f"warp_graph '{mode}' captures CUDA graphs: it needs a GPU"):
            make_env("jaco", impl="warp", worlds=BATCH, warp_graph=mode)
    with pytest.raises(ValueError, match="the jax impl takes none"):
        make_env("jaco", warp_graph="jax")
    # env.warp_graph: train.py's flag reaches the config and the env; MJX-JAX drops it; a config from before the
    # field reads as MJX's choice; a mode that is not one, or a CUDA-only one on a CPU, stops train() before it
    # writes anything
    from cli_scripts import script

    from mjx_assist.envs import env_for
    from mjx_assist.training import train

    cfg = script("train").parse(["--impl", "warp", "--warp-graph", "none", "--run-dir", str(tmp_path / "r")])[0]
    assert cfg.env.warp_graph == "none" and TrainConfig.from_json(cfg.to_json()).env.warp_graph == "none"
    assert env_for(cfg.env, worlds=BATCH).physics.graph == "none"
    assert env_for(dataclasses.replace(cfg.env, impl="jax")).impl == "jax"
    old = json.loads(cfg.to_json())
    del old["env"]["warp_graph"]
    assert TrainConfig.from_json(json.dumps(old)).env.warp_graph == ""
    with pytest.raises(ValueError, match="env.warp_graph must be '' .MJX's choice. or one of warp, warp_staged"):
        dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, warp_graph="fast"))
    staged = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, warp_graph="warp_staged"))
    with pytest.raises(ValueError, match="warp_graph 'warp_staged' captures CUDA graphs: it needs a GPU"):
        train(staged)
    assert not (tmp_path / "r").exists()


_DETERMINISTIC_RUN = """
import json, sys
import jax, numpy as np
import warp as wp
from mjx_assist.config import EnvConfig
from mjx_assist.envs import env_for
env = env_for(EnvConfig(robot="jaco", impl="warp", warp_deterministic=True), worlds={batch})
actions = np.load(sys.argv[1])
state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey({seed}), {batch}))
step = jax.jit(jax.vmap(env.step))
for robot, human in zip(actions["robot"], actions["human"]):
    state = step(state, {{"robot": robot, "human": human}})
np.savez(sys.argv[2], qpos=np.asarray(state.data.qpos), reward=np.asarray(state.reward))
modes = sorted({{int(m.options["deterministic"]) for m in wp._src.context.user_modules.values()}})
print(json.dumps({{"modes": modes, "physics": env.physics.deterministic}}))
"""


def test_warp_deterministic_kernels_are_the_processs_and_step_as_the_default_on_cpu(pair, tmp_path):
    """env.warp_deterministic: in a fresh process (Warp's modules are the process's), every Warp module, MuJoCo
    Warp's included, is compiled in Warp's RUN_TO_RUN mode, and on a CPU the env steps exactly as with the
    default kernels (Warp takes its deterministic launch path on CUDA devices only, so the mode must leave a
    CPU run alone; what it does on a GPU is measured in docs/benchmarks.md). In this process, which
    has default Warp envs, a deterministic one is a one-line error; the jax impl takes none, and an EnvConfig
    played on MJX-JAX drops it."""
    import subprocess

    from mjx_assist.envs import env_for

    actions = _random_actions(SEED, 3)
    np.savez(tmp_path / "actions.npz", robot=np.stack([a["robot"] for a in actions]),
             human=np.stack([a["human"] for a in actions]))
    script = _DETERMINISTIC_RUN.format(batch=BATCH, seed=SEED)
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path / "actions.npz"), str(tmp_path / "det.npz")],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    info = json.loads([line for line in proc.stdout.splitlines() if line.startswith("{")][-1])
    assert info == {"modes": [1], "physics": True}
    default = pair[1]
    state = default.reset(jax.random.split(jax.random.PRNGKey(SEED), BATCH))
    for a in actions:
        state = default.step(state, a)
    det = np.load(tmp_path / "det.npz")
    np.testing.assert_array_equal(det["qpos"], np.asarray(state.data.qpos))
    np.testing.assert_array_equal(det["reward"], np.asarray(state.reward))

    assert default.env.physics.deterministic is False
    with pytest.raises(ValueError, match="steps MuJoCo Warp with deterministic=False; .* one setting per process"):
        make_env("jaco", impl="warp", worlds=BATCH, warp_deterministic=True)
    with pytest.raises(ValueError, match="the jax impl takes none"):
        make_env("jaco", warp_deterministic=True)
    played_on_jax = env_for(EnvConfig(robot="jaco", impl="jax", warp_deterministic=True))
    assert played_on_jax.impl == "jax" and played_on_jax.warp_deterministic is False
    # train.py's flag reaches the config, which keeps it; a config from before the field read as Warp's default
    from cli_scripts import script

    cfg = script("train").parse(["--impl", "warp", "--warp-deterministic", "--run-dir", str(tmp_path / "r")])[0]
    assert cfg.env.warp_deterministic and TrainConfig.from_json(cfg.to_json()).env.warp_deterministic
    old = json.loads(cfg.to_json())
    del old["env"]["warp_deterministic"]
    assert TrainConfig.from_json(json.dumps(old)).env.warp_deterministic is False


def test_variant_fidelity_pairs_each_scene_with_the_shipped_one(capsys):
    """variant_fidelity plays the shipped scene and a variant from the same resets and action draws. The
    shipped scene paired with itself differs by nothing; with one Newton iteration instead of four the food no
    longer stays on the spoon, and the noisy scripted feeder, which feeds all eight particles in the shipped
    scene (64 of 64 episodes on CPU, docs/fidelity.md), feeds fewer in every episode."""
    from mjx_assist.studies import variant_fidelity

    variant_fidelity.main(["--impl", "warp", "--variant", "iterations_1", "--envs", "2", "--policy", "feeder"])
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert [(r["impl"], r["variant"]) for r in rows] == [("warp", "faithful"), ("warp", "iterations_1")]
    same, cheap = rows
    assert all(d == {"mean": 0.0, "se": 0.0, "max_abs": 0.0} for d in same["diff"].values())
    assert same["same_as_reference"] == {"eaten": 2, "spilled": 2, "hit": 2} and same["mean"]["eaten"] == 8
    assert cheap["same_as_reference"]["eaten"] == 0 and cheap["diff"]["eaten"]["mean"] < 0
    assert cheap["diff"]["eaten"]["max_abs"] <= 8 and cheap["mean"]["overflow"] == 0
    with pytest.raises(SystemExit):
        variant_fidelity.main(["--envs", "1"])
    assert "--envs must be at least 2" in capsys.readouterr().err
