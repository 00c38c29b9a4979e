"""The fused evaluation engine (mjx_assist.evaluation) against the plain per-pairing loop it replaced, on
the probe task: the same start states and styles give the same sums, whatever the mix of networks in the
batch, the chunking, fixed or drawn styles, stochastic actions."""

from __future__ import annotations

import dataclasses
import types

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from probe_env import ProbeEnv

from mjx_assist.agents.methods import make_learners
from mjx_assist.config import PPOConfig, TrainConfig
from mjx_assist.evaluation import Engine, Pairing, episode_key
from mjx_assist.evaluation.behaviour import behaviour_fn
from mjx_assist.evaluation.fingerprint import code_version, env_fingerprint
from mjx_assist.studies.episode_phases import phases
from mjx_assist.studies.stepwise_eval import Stepwise

ENV = ProbeEnv()
EPISODES = 3


def init_run(method, seeds, seed=0, name=None):
    """A run object with LoadedRun's interface whose policies are freshly initialised (output layer at full
    scale, so that actions differ between seeds and styles)."""
    cfg = TrainConfig.preset("fast", method=method, num_seeds=seeds, run_dir=name or method,
                             ppo=PPOConfig(pi_out_scale=1.0))
    learners = make_learners(cfg, ENV.obs_size, ENV.action_size)
    keys = jax.random.split(jax.random.PRNGKey(seed), seeds)
    params = {a: jax.vmap(lrn.init)(keys).params for a, lrn in learners.items()}
    return types.SimpleNamespace(cfg=cfg, dir=name or method, meta={"epoch": 1, "env_steps": 1}, env=ENV,
                                 num_seeds=seeds, learners=learners, params=params)


@pytest.fixture(scope="module")
def runs():
    return {m: init_run(m, 2, seed=k) for k, m in enumerate(("ppo-ppo", "ppo-lppo", "td3-td3", "td3-ltd3"))}


def mixed_pairings(runs):
    """PPO and TD3 caregivers with PPO, LPPO, TD3 and LTD3 receivers, drawn and fixed styles."""
    out = []
    for ci, care in enumerate(("ppo-ppo", "td3-td3", "ppo-lppo")):
        for recv in ("ppo-ppo", "ppo-lppo", "td3-td3", "td3-ltd3"):
            for i in range(2):
                z = np.array([0.9, -0.9]) if recv in ("ppo-lppo", "td3-ltd3") and i == 1 else None
                out.append(Pairing(runs[care], i, runs[recv], 1 - i, episode_key(7, 10 * ci + i), z))
    return out


def assert_same(a, b):
    assert set(a) - {"states"} == set(b)
    for k in b:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-5, atol=1e-6, err_msg=k)


def test_engine_equals_the_per_pairing_loop_for_a_mix_of_networks(runs):
    pairings = mixed_pairings(runs)
    _, behaviour = behaviour_fn(ENV)
    engine = Engine(ENV, EPISODES, behaviour=behaviour)
    fused = engine.run(pairings)
    ref = Stepwise(ENV, EPISODES, behaviour=behaviour)
    for p, got in zip(pairings, fused):
        assert_same(got, ref.play(p))
    assert engine.compiles == 1  # one program for 24 pairings of 2 caregiver and 4 receiver networks
    returns = np.array([r["return"] for r in fused])
    assert returns.shape == (len(pairings), EPISODES) and np.ptp(returns.mean(1)) > 1e-3  # pairings differ


def test_episode_phases_split_eval_s_episodes_into_parts_that_add_up(runs):
    run = runs["td3-ltd3"]
    got = phases(run, EPISODES, parts=3)
    assert got["bounds"] == [[0, 3], [3, 7], [7, 10]] and got["episodes"] == 2 * EPISODES
    # eval.py's episodes: each caregiver seed with its own receiver on episode_key(0, seed)
    ref = Engine(ENV, EPISODES).run([Pairing(run, s, run, s, episode_key(0, s)) for s in range(2)])
    assert set(got["total"]) == set(ref[0]) - {"task_success"}
    for k, total in got["total"].items():
        assert total == pytest.approx(np.concatenate([r[k] for r in ref]).mean(), rel=1e-5, abs=1e-6), k
        assert sum(got["mean"][k]) == pytest.approx(total, rel=1e-5, abs=1e-6), k
    # one part per step: the first 3 steps are the first part of the split above
    each = phases(run, EPISODES, parts=ENV.episode_steps)["mean"]["return"]
    assert sum(each[:3]) == pytest.approx(got["mean"]["return"][0], rel=1e-5) and len(set(each)) > 1
    with pytest.raises(ValueError, match="--parts must be in"):
        phases(run, EPISODES, parts=ENV.episode_steps + 1)


def test_chunks_and_segments_give_the_same_numbers_and_reuse_one_program(runs):
    pairings = mixed_pairings(runs)[:7]
    whole = Engine(ENV, EPISODES).run(pairings, record=True)
    assert Engine(ENV, EPISODES).segment_steps == ENV.episode_steps  # the probe's 10 steps in one call
    # 4 chunks of 2 pairings (the last one padded), each played in 2 calls of 5 steps (7 asked: 5 divides 10)
    engine = Engine(ENV, EPISODES, chunk_envs=2 * EPISODES, segment_steps=7)
    seen = []
    chunked = engine.run(pairings, record=True, progress=lambda done, total: seen.append((done, total)))
    for a, b in zip(whole, chunked):
        assert_same({k: v for k, v in a.items() if k != "states"}, {k: v for k, v in b.items() if k != "states"})
        assert len(b["states"]) == ENV.episode_steps
        for fa, fb in zip(a["states"], b["states"]):  # the recorded episode, step by step
            jax.tree.map(lambda u, v: np.testing.assert_allclose(u, v, rtol=1e-5, atol=1e-6), fa, fb)
    env_steps = [d for d, _ in seen]
    total = 7 * EPISODES * ENV.episode_steps
    assert engine.compiles == 1 and len(seen) == 8 and seen[-1] == (total, total)
    assert env_steps == sorted(env_steps) and env_steps[0] == 2 * EPISODES * 5  # padding is not counted


def test_pairings_with_one_key_share_start_states_and_drawn_styles(runs):
    """A receiver that ignores its style and a caregiver fixed by the key: same key, same episodes."""
    care, recv = runs["ppo-ppo"], runs["ppo-lppo"]
    key = episode_key(0, 3)
    same = Engine(ENV, EPISODES).run([Pairing(care, 0, care, 0, key), Pairing(care, 0, care, 0, key),
                                      Pairing(care, 0, care, 0, episode_key(0, 4))])
    np.testing.assert_array_equal(same[0]["return"], same[1]["return"])
    assert not np.allclose(same[0]["return"], same[2]["return"])  # another key, other start states
    # drawn styles come from the key: a fixed style equal to the draw gives the same numbers
    drawn = Engine(ENV, 1).run([Pairing(care, 0, recv, 0, key)])[0]
    z = np.asarray(jax.random.uniform(jax.random.split(key, 3)[1], (1, 2), minval=-1.0, maxval=1.0))
    fixed = Engine(ENV, 1).run([Pairing(care, 0, recv, 0, key, z)])[0]
    np.testing.assert_allclose(drawn["return"], fixed["return"], rtol=1e-6)
    other = Engine(ENV, 1).run([Pairing(care, 0, recv, 0, key, -z)])[0]
    assert not np.allclose(drawn["return"], other["return"])  # the style reaches the receiver


def test_stochastic_actions_match_the_loop_and_clip_td3_noise(runs):
    pairings = [Pairing(runs["td3-td3"], 0, runs["ppo-lppo"], 1, episode_key(1, 0)),
                Pairing(runs["ppo-ppo"], 1, runs["td3-ltd3"], 0, episode_key(1, 1))]
    # in 2 calls of 5 steps: the second call's noise is drawn for steps 5..9, as the loop draws it
    fused = Engine(ENV, EPISODES, deterministic=False, segment_steps=5).run(pairings)
    ref = Stepwise(ENV, EPISODES, deterministic=False)
    for p, got in zip(pairings, fused):
        assert_same(got, ref.play(p))
    mean = Engine(ENV, EPISODES).run(pairings)
    assert not np.allclose(fused[0]["return"], mean[0]["return"])  # the noise acts
    # TD3's exploration: mu + noise, clipped to the action box, whatever the noise
    td3 = runs["td3-td3"].learners["robot"]
    params = jax.tree.map(lambda x: x[0], runs["td3-td3"].params["robot"])
    loud = dataclasses.replace(td3.cfg, act_noise=50.0)
    td3.cfg, old = loud, td3.cfg
    try:
        from mjx_assist.evaluation import policy_action

        a = policy_action(td3, params, jnp.ones((64, 3)), jnp.zeros((64, 0)), jax.random.PRNGKey(0), False)
    finally:
        td3.cfg = old
    assert float(jnp.abs(a).max()) <= 1.0 and float(jnp.abs(a).max()) > 0.99


def test_a_pairing_of_two_robots_or_a_missing_seed_is_refused(runs):
    other = init_run("ppo-ppo", 1)
    other.cfg = other.cfg.__class__.preset("fast", method="ppo-ppo", env=dataclasses.replace(other.cfg.env,
                                                                                              robot="pr2"))
    with pytest.raises(ValueError, match="trained with pr2"):
        Engine(ENV, 1).run([Pairing(runs["ppo-ppo"], 0, other, 0, episode_key(0, 0))])
    with pytest.raises(ValueError, match="has 2 seeds, asked for seed 2"):
        Engine(ENV, 1).run([Pairing(runs["ppo-ppo"], 2, runs["ppo-ppo"], 0, episode_key(0, 0))])


def test_env_fingerprint_changes_with_what_the_env_computes():
    class Weighted(ProbeEnv):
        fingerprint = "weights 2"

    assert env_fingerprint(ProbeEnv()) == env_fingerprint(ProbeEnv())
    assert env_fingerprint(Weighted()) != env_fingerprint(ProbeEnv())
    assert len(code_version()) == 20
