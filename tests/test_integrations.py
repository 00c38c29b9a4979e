"""The integrations: Assistive Gym's ids, the Gymnasium envs and the JaxMARL adapter (mjx_assist/integrations).

What compiles, to keep CPU time down: the single-env Gymnasium tests share one jitted reset/step per person
mode (gym_env.jitted_env), on Jaco: FeedingJaco-v1 (robot only, still person) and FeedingJacoHuman-v1 (both
agents) cover both code paths of the wrappers, and check_env runs on those two; the other robots differ only
in their scene, which the resolve test builds for every id without compiling. The two-agent wrappers are
compared with conftest's batched Jaco env (batch 2, the program test_env compiles, so the compilation cache
holds it), not with their own jitted functions; the robot-only wrapper, whose person's physics the static
test checks on its own programs, with the static env's step on the actions it packs. The IPPO learner runs
on the adapter around the probe task, whose optimum is known."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import jax
import jax.numpy as jnp
import numpy as np
import optax
import pytest
from conftest import BATCH, compiled
from probe_env import LENGTH, ProbeEnv

from mjx_assist import ENV_IDS, make_env

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env

from mjx_assist.integrations.gym_env import FeedingGymEnv, jitted_env
from mjx_assist.integrations.jaxmarl_env import FeedingMARL

ROBOT_ONLY, TWO_AGENTS = "FeedingJaco-v1", "FeedingJacoHuman-v1"


def _actions(t: int, shape, scale=0.6):
    """A fixed, varied action sequence (the same for the wrapper and the native env)."""
    return (scale * np.sin(np.arange(np.prod(shape)).reshape(shape) + 1.7 * t)).astype(np.float32)


def _native_action(t, batch=()):
    """The two agents' actions at step t (the same for the wrapper and the native env)."""
    return {"robot": _actions(t, batch + (7,)), "human": _actions(t + 5, batch + (4,))}


def _tree_close(a, b, **tol):
    for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), **tol)


# ------------------------------------------------------------------------------------------------------ ids
def test_assistive_gym_ids_resolve_to_their_person_mode():
    assert len(ENV_IDS) == 8
    upstream = {"pr2": "PR2", "jaco": "Jaco", "baxter": "Baxter", "sawyer": "Sawyer"}
    for env_id, (robot, human) in ENV_IDS.items():
        assert env_id == f"Feeding{upstream[robot]}{'Human' if human == 'active' else ''}-v1"
        env = gym.make(f"mjx_assist/{env_id}")
        u = env.unwrapped
        assert (u.env.robot, u.env.human_active) == (robot, human == "active")
        assert env.spec.max_episode_steps == 200
        if human == "active":  # the cooperative ids expose both agents
            assert set(env.observation_space.spaces) == set(env.action_space.spaces) == {"robot", "human"}
            assert env.action_space["human"].shape == (4,)
        else:  # the robot-only ids: the robot's spaces alone
            assert isinstance(env.action_space, gym.spaces.Box) and env.action_space.shape == (7,)
            assert env.observation_space.shape == (25,) and env.observation_space.dtype == np.float32
        env.close()
    # the short forms keep working, and make_env reads the ids the same way
    assert make_env("jaco").human_active and not make_env("jaco", human="static").human_active
    assert not make_env("FeedingSawyer-v1").human_active and make_env("FeedingSawyerHuman-v1").human_active


def test_import_registers_lazily_and_works_without_gymnasium():
    # registered by `import mjx_assist`, as strings: nothing is imported or built until gymnasium.make
    for env_id in ENV_IDS:
        spec = gym.spec(f"mjx_assist/{env_id}")
        assert spec.entry_point == "mjx_assist.integrations.gym_env:FeedingGymEnv"
        assert spec.vector_entry_point == "mjx_assist.integrations.gym_env:FeedingVectorEnv"
    code = (
        "import sys; sys.modules['gymnasium'] = None; import mjx_assist; "
        "assert 'mjx_assist.integrations.gym_registration' not in sys.modules"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-2000:]


def test_unknown_ids_give_one_line_errors():
    for make in (make_env, FeedingGymEnv, FeedingMARL):
        with pytest.raises(ValueError) as err:
            make("FeedingKuka-v1")
        msg = str(err.value)
        assert "\n" not in msg and "unknown env 'FeedingKuka-v1'" in msg
        assert "FeedingJaco-v1" in msg and "FeedingSawyerHuman-v1" in msg and "valid robots: pr2, jaco" in msg
    with pytest.raises(ValueError, match=r"^FeedingJaco-v1 has human='static', not 'active'; use FeedingJacoHuman-v1$"):
        make_env("FeedingJaco-v1", human="active")


def test_bad_action_shapes_give_one_line_errors():
    single, pair = FeedingGymEnv(ROBOT_ONLY), FeedingGymEnv(TWO_AGENTS)
    cases = [
        (lambda: single.step(np.zeros(6)), r"^FeedingJaco-v1 action must have shape \(7,\), got \(6,\)$"),
        (lambda: pair.step(np.zeros(11)), r'must be a dict \{"robot": shape \(7,\), "human": shape \(4,\)\}, got ndarray'),
        (lambda: pair.step({"robot": np.zeros(7)}), r"got dict with keys \['robot'\]$"),
        (lambda: pair.step({"robot": np.zeros(7), "human": np.zeros(3)}), r"got 'human' of shape \(3,\)$"),
    ]
    vec = gym.make_vec(f"mjx_assist/{ROBOT_ONLY}", num_envs=BATCH)
    cases.append((lambda: vec.step(np.zeros(7)), r"action must have shape \(2, 7\), got \(7,\)$"))
    marl = FeedingMARL(TWO_AGENTS)
    state = None  # the actions are checked before the state is touched: nothing traces or compiles
    cases.append((lambda: marl.step(jax.random.PRNGKey(0), state, {"robot": jnp.zeros(7)}),
                  r"^actions must be a dict keyed by \['robot', 'human'\], got \['robot'\]$"))
    cases.append((lambda: marl.step(jax.random.PRNGKey(0), state, {"robot": jnp.zeros(6), "human": jnp.zeros(4)}),
                  r"^robot action must have shape \(7,\) per env, got \(6,\)$"))
    for call, pattern in cases:
        with pytest.raises(ValueError, match=pattern) as err:
            call()
        assert "\n" not in str(err.value)


# ------------------------------------------------------------------------------------------------ gymnasium
@pytest.mark.parametrize("env_id", [ROBOT_ONLY, TWO_AGENTS])
def test_check_env_passes(env_id):
    env = gym.make(f"mjx_assist/{env_id}", render_mode="rgb_array", width=64, height=48)
    check_env(env.unwrapped)
    env.close()


def test_static_human_ignores_human_action():
    """The person of the robot-only ids (human="static") holds the head where the episode started whatever
    the human action. On the single-env programs FeedingJaco-v1 compiles (gym_env.jitted_env)."""
    fns = jitted_env("jaco", "static")
    state = fns.reset(jax.random.PRNGKey(17))
    h0 = np.asarray(state.data.qpos[fns.env.h_qadr])
    robot = jnp.asarray(_actions(0, (7,), scale=0.3))
    pushed, still = state, state
    for _ in range(3):
        pushed = fns.step(pushed, {"robot": robot, "human": jnp.ones(4)})
        still = fns.step(still, {"robot": robot, "human": jnp.zeros(4)})
    np.testing.assert_allclose(np.asarray(pushed.data.qpos[fns.env.h_qadr]), h0, atol=2e-3)
    assert not np.allclose(np.asarray(pushed.data.qpos[fns.env.r_qadr]), np.asarray(state.data.qpos[fns.env.r_qadr]))
    _tree_close(pushed, still, rtol=0, atol=0)  # the human action changes nothing
    # the action penalty counts only the robot's action
    assert float(pushed.metrics["action"]) == pytest.approx(-fns.env.weights.action * float(jnp.linalg.norm(robot)),
                                                            rel=1e-5)


def test_gym_rollout_equals_native():
    """reset(seed=s) is env.reset(PRNGKey(s)); each step is env.step on the same actions; later unseeded resets
    use fold_in(PRNGKey(s), n). The native side is conftest's batched program (another compilation than the
    wrapper's own single-env one), both envs of the batch given the wrapper's key."""
    env = gym.make(f"mjx_assist/{TWO_AGENTS}")
    native = compiled("jaco")
    agents = ["robot", "human"]
    both = lambda key: jnp.stack([key] * BATCH)
    tol = {"rel": 1e-4, "abs": 1e-4}  # single and batched programs round float32 differently

    def same_obs(obs, state):
        assert set(obs) == set(agents)
        for a in agents:
            assert obs[a].dtype == np.float32
            for b in range(BATCH):
                np.testing.assert_allclose(obs[a], np.asarray(state.obs[a][b]), rtol=tol["rel"], atol=tol["abs"])

    obs, _ = env.reset(seed=7)
    state = native.reset(both(jax.random.PRNGKey(7)))
    same_obs(obs, state)
    for t in range(3):
        action = _native_action(t)
        obs, reward, terminated, truncated, info = env.step(action)
        state = native.step(state, jax.tree.map(lambda x: np.stack([x] * BATCH), action))
        same_obs(obs, state)
        assert isinstance(reward, float) and reward == pytest.approx(float(state.reward[0]), **tol)
        assert terminated is False and truncated is False
        assert info["task_success"] == 0.0
        for k, v in state.metrics.items():
            assert info[k] == pytest.approx(float(v[0]), **tol), k
    assert info["distance"] < -0.05 and info["action"] < 0.0  # the terms are there, not zeros
    for n in (1, 2):
        obs, _ = env.reset()
        same_obs(obs, native.reset(both(jax.random.fold_in(jax.random.PRNGKey(7), n))))


def test_robot_only_wrapper_packs_the_robot_action_for_a_still_person():
    """FeedingJaco-v1 takes the robot's array and steps the static env with zeros for the person: its
    observations, rewards and infos are those of that env's step (the physics of the static person is
    test_static_human_ignores_human_action's; the wrapper's against a separately compiled program is
    test_gym_rollout_equals_native's). Its first observation is the two-agent env's robot observation."""
    env = gym.make(f"mjx_assist/{ROBOT_ONLY}")
    fns = jitted_env("jaco", "static")
    obs, _ = env.reset(seed=7)
    assert obs.shape == (25,) and obs.dtype == np.float32
    start = compiled("jaco").reset(jnp.stack([jax.random.PRNGKey(7)] * BATCH))
    np.testing.assert_allclose(obs, np.asarray(start.obs["robot"][0]), rtol=1e-4, atol=1e-4)
    state = fns.reset(jax.random.PRNGKey(7))
    for t in range(3):
        action = _actions(t, (7,))
        obs, reward, terminated, truncated, info = env.step(action)
        state = fns.step(state, {"robot": jnp.asarray(action), "human": jnp.zeros(4)})
        np.testing.assert_array_equal(obs, np.asarray(state.obs["robot"]))
        assert reward == float(state.reward) and (terminated, truncated) == (False, False)
        assert {k: info[k] for k in state.metrics} == {k: float(v) for k, v in state.metrics.items()}
    assert info["distance"] < -0.05 and info["action"] < 0.0


def test_gym_episode_truncates_at_step_200_and_never_terminates():
    env = gym.make(f"mjx_assist/{ROBOT_ONLY}")
    env.reset(seed=1)
    flags = [env.step(np.zeros(7, np.float32))[2:4] for _ in range(200)]
    assert [t for t, _ in flags] == [False] * 200
    assert [tr for _, tr in flags] == [False] * 199 + [True]


def test_gym_renders_rgb_frames():
    env = gym.make(f"mjx_assist/{TWO_AGENTS}", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=2)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50  # a scene, not a blank buffer
    env.close()


def test_vector_env_matches_native_batch_and_restarts_on_the_next_step(jaco):
    envs = gym.make_vec(f"mjx_assist/{TWO_AGENTS}", num_envs=BATCH)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert envs.observation_space["robot"].shape == (BATCH, 25) and envs.action_space["human"].shape == (BATCH, 4)
    obs, _ = envs.reset(seed=3)
    state = jaco.start(seed=3)  # jax.vmap(env.reset)(jax.random.split(PRNGKey(3), BATCH))
    _tree_close(obs, state.obs, rtol=1e-6, atol=1e-6)
    assert obs in envs.observation_space
    for t in range(2):
        action = _native_action(t, (BATCH,))
        obs, reward, terminated, truncated, info = envs.step(action)
        state = jaco.step(state, action)
        _tree_close((obs, reward, info["distance"]), (state.obs, state.reward, state.metrics["distance"]),
                    rtol=1e-5, atol=1e-6)
        assert not terminated.any() and not truncated.any() and info["_distance"].all()

    # env 0 reaches its last step while env 1 is mid-episode
    steps = jnp.array([199, 50], jnp.int32)
    inner = envs.unwrapped
    inner._state = inner._state.replace(info={**inner._state.info, "step": steps})
    state = state.replace(info={**state.info, "step": steps})
    action = _native_action(2, (BATCH,))
    obs, reward, terminated, truncated, _ = envs.step(action)
    state = jaco.step(state, action)
    assert list(truncated) == [True, False] and not terminated.any()
    _tree_close(obs, state.obs, rtol=1e-5, atol=1e-6)  # the last observation of env 0's episode
    # next step: env 0 restarts (its action ignored, reward 0) from a key drawn from its finished state
    action = _native_action(3, (BATCH,))
    obs, reward, terminated, truncated, _ = envs.step(action)
    fresh = jaco.reset(jax.vmap(jax.random.fold_in)(state.info["key"], state.info["step"]))
    stepped = jaco.step(state, action)
    np.testing.assert_allclose(obs["robot"][0], fresh.obs["robot"][0], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(obs["human"][1], stepped.obs["human"][1], rtol=1e-5, atol=1e-6)
    assert reward[0] == 0.0 and reward[1] == pytest.approx(float(stepped.reward[1]), rel=1e-5)
    assert not truncated.any() and int(inner._state.info["step"][0]) == 0
    envs.close()


# -------------------------------------------------------------------------------------------------- jaxmarl
_VMAPPED: dict = {}


def vmapped(env):
    """jit(vmap(reset)), jit(vmap(step)) of a MultiAgentEnv, compiled once for every test here."""
    if env.name not in _VMAPPED:
        _VMAPPED[env.name] = (env, jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step)))
    return _VMAPPED[env.name]


@pytest.fixture(scope="module")
def marl():
    # While these programs compile, nothing is written to the persistent compilation cache: in the full
    # suite (never alone) jaxlib 0.10.2 has twice segfaulted inside executable.serialize() writing the
    # jitted JaxMARL step to the cache. They compile anew on each run instead.
    key = "jax_persistent_cache_min_compile_time_secs"
    before = getattr(jax.config, key)
    jax.config.update(key, 1e9)
    yield vmapped(FeedingMARL(TWO_AGENTS))
    jax.config.update(key, before)


def test_jaxmarl_spaces_and_agents():
    env = FeedingMARL(TWO_AGENTS)
    assert env.agents == ["robot", "human"] and env.num_agents == 2 and env.name == TWO_AGENTS
    assert [env.observation_space(a).shape for a in env.agents] == [(25,), (23,)]
    assert [env.action_space(a).shape for a in env.agents] == [(7,), (4,)]
    a = env.action_space("robot").sample(jax.random.PRNGKey(0))
    assert a.shape == (7,) and bool(env.action_space("robot").contains(a)) and not env.action_space("robot").contains(a + 2)
    assert FeedingMARL(ROBOT_ONLY).agents == ["robot"]
    if importlib.util.find_spec("jaxmarl") is not None:  # JaxMARL's own classes where the extra is installed
        from jaxmarl.environments import spaces
        from jaxmarl.environments.multi_agent_env import MultiAgentEnv

        assert isinstance(env, MultiAgentEnv) and isinstance(env.action_space("human"), spaces.Box)


def test_jaxmarl_protocol_without_jaxmarl(monkeypatch):
    """Without the extra the adapter falls back to its own Box and base class, with the same protocol."""
    import mjx_assist.integrations.jaxmarl_env as module

    for name in ("jaxmarl", "jaxmarl.environments.multi_agent_env", "jaxmarl.environments.spaces"):
        monkeypatch.setitem(sys.modules, name, None)
    spec = importlib.util.spec_from_file_location("jaxmarl_env_fallback", module.__file__)
    fallback = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fallback)
    assert not fallback.HAVE_JAXMARL
    env = fallback.FeedingMARL(FeedingMARL(TWO_AGENTS).env)
    space = env.action_space("human")
    x = space.sample(jax.random.PRNGKey(1))
    assert x.shape == (4,) and x.dtype == jnp.float32 and bool(space.contains(x)) and not bool(space.contains(x - 2))
    assert env.observation_space("robot").shape == (25,) and env.agents == ["robot", "human"]


def test_jaxmarl_jit_vmap_rollout_equals_native(marl, jaco):
    env, reset, step = marl
    keys = jax.random.split(jax.random.PRNGKey(4), BATCH)
    obs, state = reset(keys)
    native = jaco.reset(keys)
    _tree_close(obs, native.obs, rtol=1e-6, atol=1e-6)
    key = jax.random.PRNGKey(5)
    for t in range(3):
        key, key_act, key_step = jax.random.split(key, 3)
        actions = {a: jax.vmap(env.action_space(a).sample)(jax.random.split(jax.random.fold_in(key_act, i), BATCH))
                   for i, a in enumerate(env.agents)}
        obs, state, rewards, dones, infos = step(jax.random.split(key_step, BATCH), state, actions)
        native = jaco.step(native, actions)
        _tree_close(obs, native.obs, rtol=1e-5, atol=1e-6)
        for a in env.agents:  # one shared reward
            np.testing.assert_allclose(rewards[a], native.reward, rtol=1e-5, atol=1e-6)
        assert set(dones) == {"robot", "human", "__all__"} and not dones["__all__"].any()
        np.testing.assert_allclose(infos["food"], native.metrics["food"], rtol=1e-5, atol=1e-6)


def test_jaxmarl_step_restarts_finished_episodes(marl, jaco):
    env, reset, step = marl
    _, state = reset(jax.random.split(jax.random.PRNGKey(6), BATCH))
    state = state.replace(info={**state.info, "step": jnp.array([199, 10], jnp.int32)})
    # float32 as the spaces say: a weakly typed array (jnp.full(..., 0.3)) would be a new program to compile
    actions = {a: np.full((BATCH, *env.action_space(a).shape), 0.3, np.float32) for a in env.agents}
    step_keys = jax.random.split(jax.random.PRNGKey(7), BATCH)
    obs, new, rewards, dones, _ = step(step_keys, state, actions)
    finished, fresh = jaco.step(state, actions), jaco.reset(step_keys)
    assert list(dones["__all__"]) == [True, False]
    np.testing.assert_allclose(rewards["robot"], finished.reward, rtol=1e-5, atol=1e-6)  # the finished step's
    np.testing.assert_allclose(obs["robot"][0], fresh.obs["robot"][0], rtol=1e-6, atol=1e-6)  # a new episode
    np.testing.assert_allclose(obs["robot"][1], finished.obs["robot"][1], rtol=1e-5, atol=1e-6)
    assert list(np.asarray(new.info["step"])) == [0, 11]


# An IPPO-style learner written against the MultiAgentEnv interface alone (agents, spaces, reset, step): a
# linear Gaussian policy and a linear value per agent, GAE, PPO's clipped objective, Adam.
def ippo(env, reset, step, key, num_envs=BATCH, horizon=8, iterations=2, epochs=16, lr=1e-2, gamma=0.99, lam=0.95,
         clip=0.2):
    def init(agent):
        n_obs, n_act = env.observation_space(agent).shape[0], env.action_space(agent).shape[0]
        return {"w": jnp.zeros((n_obs, n_act)), "b": jnp.zeros(n_act), "log_std": jnp.full(n_act, -0.5),
                "v_w": jnp.zeros(n_obs), "v_b": jnp.zeros(())}

    def log_prob(p, obs, act):
        mean, std = obs @ p["w"] + p["b"], jnp.exp(p["log_std"])
        return jnp.sum(-0.5 * ((act - mean) / std) ** 2 - p["log_std"] - 0.5 * jnp.log(2 * jnp.pi), axis=-1)

    def value(p, obs):
        return obs @ p["v_w"] + p["v_b"]

    @jax.jit
    def act(params, obs, key):
        out = {}
        for i, a in enumerate(env.agents):
            p = params[a]
            mean = obs[a] @ p["w"] + p["b"]
            out[a] = mean + jnp.exp(p["log_std"]) * jax.random.normal(jax.random.fold_in(key, i), mean.shape)
        return out

    def losses(p, batch):
        ratio = jnp.exp(log_prob(p, batch["obs"], batch["act"]) - batch["logp"])
        adv = batch["adv"]
        surrogate = jnp.mean(jnp.minimum(ratio * adv, jnp.clip(ratio, 1 - clip, 1 + clip) * adv))
        value_loss = jnp.mean((value(p, batch["obs"]) - batch["ret"]) ** 2)
        return -surrogate + 0.5 * value_loss, (surrogate, value_loss)

    opt = optax.adam(lr)

    @jax.jit
    def update(p, state, batch):
        def epoch(carry, _):
            p, state = carry
            grads, _ = jax.grad(losses, has_aux=True)(p, batch)
            updates, state = opt.update(grads, state)
            return (optax.apply_updates(p, updates), state), None

        before = losses(p, batch)[1]
        (p, state), _ = jax.lax.scan(epoch, (p, state), None, length=epochs)
        return p, state, before, losses(p, batch)[1]

    def gae(rewards, values, last_value, dones):
        adv, running = [], 0.0
        for t in reversed(range(len(rewards))):
            nxt = last_value if t == len(rewards) - 1 else values[t + 1]
            delta = rewards[t] + gamma * nxt * (1 - dones[t]) - values[t]
            running = delta + gamma * lam * (1 - dones[t]) * running
            adv.append(running)
        adv = jnp.stack(adv[::-1])
        return adv, adv + values

    params = {a: init(a) for a in env.agents}
    opt_states = {a: opt.init(params[a]) for a in env.agents}
    key, key_reset = jax.random.split(key)
    obs, state = reset(jax.random.split(key_reset, num_envs))
    history = []
    for _ in range(iterations):
        traj = {"obs": [], "act": [], "reward": [], "done": []}
        for _ in range(horizon):
            key, key_act, key_step = jax.random.split(key, 3)
            actions = act(params, obs, key_act)
            traj["obs"].append(obs)
            traj["act"].append(actions)
            obs, state, rewards, dones, _ = step(jax.random.split(key_step, num_envs), state, actions)
            traj["reward"].append(rewards)
            traj["done"].append(dones["__all__"].astype(jnp.float32))
        record = {}
        for a in env.agents:
            o = jnp.stack([x[a] for x in traj["obs"]])  # [T, B, n]
            u = jnp.stack([x[a] for x in traj["act"]])
            r = jnp.stack([x[a] for x in traj["reward"]])
            values = value(params[a], o)
            adv, ret = gae(r, values, value(params[a], obs[a]), jnp.stack(traj["done"]))
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
            batch = {"obs": o.reshape(-1, o.shape[-1]), "act": u.reshape(-1, u.shape[-1]), "adv": adv.reshape(-1),
                     "ret": ret.reshape(-1), "logp": log_prob(params[a], o, u).reshape(-1)}
            params[a], opt_states[a], before, after = update(params[a], opt_states[a], batch)
            record[a] = {"before": before, "after": after, "return": float(r.sum(0).mean())}
        history.append(record)
    return params, history


class _ProbeFeeding(ProbeEnv):
    """The probe task (tests/probe_env.py) where the adapter expects a FeedingEnv: its optimum is known."""

    human_active, robot = True, "jaco"


def test_ippo_loop_on_the_adapter_learns_the_probe_optimum():
    """The IPPO learner, through the adapter's reset, step and auto-reset, finds the probe's optimum: the
    caregiver's mean action goes from 0 to 0.5 and the return from about -15 to near 0 (no MJX: cheap)."""
    env = FeedingMARL(_ProbeFeeding())
    reset, step = jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step))
    params, history = ippo(env, reset, step, jax.random.PRNGKey(8), num_envs=16, horizon=LENGTH, iterations=20)
    first, last = history[0]["robot"]["return"], history[-1]["robot"]["return"]
    assert first < -10 and last > -3, (first, last)
    p = params["robot"]
    mean = np.asarray(jnp.array([0.5, 0.0, 0.0]) @ p["w"] + p["b"])  # mid-episode, no noise
    np.testing.assert_allclose(mean, 0.5, atol=0.15)
