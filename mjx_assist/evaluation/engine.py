"""The one evaluation program: any set of caregiver-receiver pairings of one env, played as one jitted
batch of pairings × episodes envs.

A pairing is (caregiver run, seed i, receiver run, seed j, key, styles). Its episodes start from
`jax.random.split(key_reset, E)` and, unless its styles are given, draw z ~ U(-1, 1)^d from `key_z`
(`key_reset, key_z, key_act = split(key, 3)`), so pairings that share a key share start states and styles:
the protocol keys every pairing of caregiver seed i by `episode_key(eval_seed, i)`, which pairs its training
and test columns and every z of its audit grid on the same start states.

The program: one `vmap(env.reset)` over the batch, a `lax.scan` over the env's episode steps, each agent's
networks applied to the pairings that use them (the parameters of every seed of every run with the same
networks stacked into one group and gathered per pairing), one `vmap(env.step)` over the whole batch, and
the return, each reward term, the behaviour vector and (at the end) task success accumulated in the scan's
carry. The scan is called in segments of `segment_steps` steps, the batch's states staying on the device
between them, so that progress reaches the host during an episode. Batches larger than `chunk_envs` run in
equal chunks (the last padded), so one program serves them."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.agents.adversary import uniform_latents
from mjx_assist.agents.methods import METHODS
from mjx_assist.envs import EPISODE_STEPS
from mjx_assist.training import EPISODE_TERMS
from mjx_assist.training.compile_options import compiler_options

CHUNK_ENVS = 16_384  # the most envs one evaluation program steps at once, by default
# steps per call of the program: progress reaches the host this often (every 12 min of a 1-chunk CPU run)
SEGMENT_STEPS = 50

AGENTS = ("robot", "human")


def episode_key(eval_seed: int, caregiver_seed: int):
    """The key of every pairing of caregiver seed i: its start states and style draws."""
    return jax.random.fold_in(jax.random.PRNGKey(eval_seed), caregiver_seed)


@dataclass(frozen=True, eq=False)
class Pairing:
    caregiver: Any
    """A run (LoadedRun's interface: cfg, learners, params with a leading seed axis) whose robot acts."""
    i: int
    """The caregiver's seed."""
    receiver: Any
    """The run whose care-receiver acts."""
    j: int
    """The receiver's seed."""
    key: Any
    """Start states, style draws and (stochastic evaluation) action noise of the pairing's episodes."""
    z: Any = None
    """Fixed styles, [d] or one row per episode [E, d]; None: each episode draws z ~ U(-1, 1)^d from the key."""


def policy_action(learner, params, obs, z, key, deterministic: bool):
    """The action an evaluation takes: the policy's mean, or a draw from its exploration distribution (TD3:
    the mean plus its action noise, clipped to the action box)."""
    if deterministic:
        return learner.distribution(params, obs, z)[0]
    if hasattr(learner, "explore"):
        return learner.explore(params, obs, z, key, False)
    return learner.sample(params, obs, z, key)[0]


def network_ident(run, agent: str):
    """What decides an agent's networks (runs with equal idents share a group): the learner and the config
    parts that size and apply them, conservatively all of a family's settings."""
    method = METHODS[run.cfg.method]
    name = method.robot if agent == "robot" else method.human
    learner = run.learners[agent]
    family = run.cfg.td3 if method.off_policy else run.cfg.ppo
    latent = run.cfg.latent if learner.latent_dim else None
    return type(learner).__qualname__, name, family, latent, run.env.obs_size[agent], run.env.action_size[agent]


def _warp(env) -> bool:
    return getattr(env, "impl", "jax") == "warp"


class Frame:
    """One recorded step of an episode, as much of a FeedingState as rendering reads (`data.qpos`, `info`)."""

    def __init__(self, qpos, info):
        self.data = _Positions(qpos)
        self.info = info


@dataclass(frozen=True)
class _Positions:
    qpos: Any


class Engine:
    """Evaluates pairings on one env. `run(pairings)` -> one dict per pairing of per-episode numpy arrays:
    "return", each reward term of the env's metrics, "task_success" (at the end) and, with a behaviour
    function, "behaviour" [E, D]; with record=True also "states" (episode 0 of the pairing at every step).

    One compiled program per set of network groups and batch size; the parameters are arguments, so the
    same networks with other weights (another checkpoint, another run) reuse it."""

    def __init__(self, env, episodes: int, deterministic: bool = True, behaviour=None, chunk_envs: int = CHUNK_ENVS,
                 segment_steps: int = SEGMENT_STEPS):
        if episodes < 1:
            raise ValueError(f"episodes must be at least 1, got {episodes}")
        if segment_steps < 1:
            raise ValueError(f"segment steps must be at least 1, got {segment_steps}")
        self.env, self.episodes, self.deterministic = env, episodes, deterministic
        self.behaviour, self.chunk_envs = behaviour, chunk_envs
        self.steps = getattr(env, "episode_steps", EPISODE_STEPS)
        # the largest divisor of the episode not above the asked length, so every segment is the same program
        self.segment_steps = max(d for d in range(1, min(segment_steps, self.steps) + 1) if self.steps % d == 0)
        self._programs = {}
        self.compiles = 0  # programs built (the tests count them)

    # ---------------------------------------------------------------------------------------------- host side
    def run(self, pairings: list[Pairing], record: bool = False, progress=None) -> list[dict[str, np.ndarray]]:
        """progress(done_env_steps, total_env_steps), after each segment of each chunk."""
        if not pairings:
            return []
        for p in pairings:
            if p.caregiver.cfg.env.robot != p.receiver.cfg.env.robot:
                raise ValueError(f"receiver run {p.receiver.dir} was trained with {p.receiver.cfg.env.robot}, "
                                 f"the caregiver {p.caregiver.dir} with {p.caregiver.cfg.env.robot}")
        groups = {a: _Groups(a) for a in AGENTS}
        members = [(groups["robot"].add(p.caregiver, p.i), groups["human"].add(p.receiver, p.j)) for p in pairings]
        z_dim = max([0, *(lrn.latent_dim for lrn in groups["human"].learners)])
        inputs = [self._inputs(p, z_dim) for p in pairings]
        arrays = {
            "robot_group": np.array([m[0][0] for m in members], np.int32),
            "robot_member": np.array([m[0][1] for m in members], np.int32),
            "human_group": np.array([m[1][0] for m in members], np.int32),
            "human_member": np.array([m[1][1] for m in members], np.int32),
            "resets": np.stack([x[0] for x in inputs]), "z": np.stack([x[1] for x in inputs]),
            "act_keys": np.stack([x[2] for x in inputs]),
        }
        start, segment = self._program(groups, z_dim, record)
        params = {a: groups[a].stacked() for a in AGENTS}
        total = len(pairings)
        # a MuJoCo Warp env steps at most `worlds` envs together (its shared contact buffer)
        limit = min(self.chunk_envs, getattr(self.env, "worlds", None) or self.chunk_envs)
        if self.episodes > limit:
            raise ValueError(f"{self.episodes} episodes per pairing exceed the {limit} envs one batch can step")
        per_chunk = min(total, max(1, limit // self.episodes))
        chunks = math.ceil(total / per_chunk)
        pad = np.concatenate([np.arange(total), np.full(chunks * per_chunk - total, total - 1)])
        outs, done, all_steps = [], 0, total * self.episodes * self.steps
        for c in range(chunks):
            idx = pad[c * per_chunk:(c + 1) * per_chunk]
            x = {k: jnp.asarray(v[idx]) for k, v in arrays.items()}
            real = (min((c + 1) * per_chunk, total) - c * per_chunk) * self.episodes  # the chunk's unpadded envs
            carry, frames = start(x), []
            for t0 in range(0, self.steps, self.segment_steps):
                carry, f = segment(params["robot"], params["human"], x, carry, jnp.int32(t0))
                frames.append(f)
                if progress is not None:
                    jax.block_until_ready(carry)
                    done += real * self.segment_steps
                    progress(done, all_steps)
            state, sums = carry
            split = lambda v: np.asarray(v).reshape(per_chunk, self.episodes, *np.shape(v)[1:])
            out = {k: split(v) for k, v in jax.device_get(sums).items()}
            out["task_success"] = split(np.asarray(state.info["task_success"], np.float32))
            if record:  # [T, P, ...]: episode 0 of each pairing at every step
                out["states"] = jax.device_get(jax.tree.map(lambda *v: jnp.concatenate(v), *frames))
            outs.append(out)
        sums = {name: np.concatenate([o[name] for o in outs]) for name in outs[0] if name != "states"}
        if sums.pop("overflow", np.zeros(1)).any():
            raise RuntimeError("the physics lost contacts or constraint rows (MuJoCo Warp's buffers too small); "
                               "no results from this evaluation")
        results = [{name: v[k] for name, v in sums.items()} for k in range(total)]
        if record:  # episode 0 of each pairing at every step, chunks joined on the pairing axis
            states = jax.tree.map(lambda *x: np.concatenate(x, axis=1), *[o["states"] for o in outs])
            for k, r in enumerate(results):
                frames = [jax.tree.map(lambda x, k=k, t=t: x[t, k], states) for t in range(self.steps)]
                r["states"] = [Frame(*f) for f in frames] if _warp(self.env) else frames
        return results

    def _inputs(self, p: Pairing, z_dim: int):
        key_reset, key_z, key_act = jax.random.split(p.key, 3)
        resets = np.asarray(jax.random.split(key_reset, self.episodes))
        d = p.receiver.learners["human"].latent_dim
        if p.z is None:
            z = np.asarray(uniform_latents(key_z, (self.episodes, d)), np.float32)
        else:
            z = np.broadcast_to(np.asarray(p.z, np.float32), (self.episodes, d))
        z = np.concatenate([z, np.zeros((self.episodes, z_dim - d), np.float32)], axis=1)
        return resets, z, np.asarray(key_act)

    # -------------------------------------------------------------------------------------------- the program
    def _program(self, groups: dict, z_dim: int, record: bool):
        ident = (groups["robot"].idents, groups["human"].idents, z_dim, record)
        if ident not in self._programs:
            self._programs[ident] = self._make_program(groups["robot"].learners, groups["human"].learners, record)
            self.compiles += 1
        return self._programs[ident]

    def _make_program(self, robot_learners, human_learners, record: bool):
        """(start, segment): start(x) -> the batch's reset states and zero sums; segment(params_r, params_h, x,
        carry, t0) -> the carry after steps t0 .. t0 + segment_steps - 1, and (record) their frames."""
        env, seg, deterministic, behaviour = self.env, self.segment_steps, self.deterministic, self.behaviour
        reset, step = jax.vmap(env.reset), jax.vmap(env.step)

        def gather(group_params, member):
            # each pairing's own seed of every group (indices of other groups are clipped, then masked away)
            return [jax.tree.map(lambda x: x[jnp.clip(member, 0, x.shape[0] - 1)], p) for p in group_params]

        def act(learners, params, group, obs, z, keys):
            """obs [P, E, o], z [P, E, d], keys [P] -> actions [P, E, a] of each pairing's own networks."""
            out = None
            for g, (lrn, p) in enumerate(zip(learners, params)):
                a = jax.vmap(lambda pp, o, zz, k, lrn=lrn: policy_action(lrn, pp, o, zz, k, deterministic))(
                    p, obs, z[..., :lrn.latent_dim], keys)
                out = a if out is None else jnp.where((group == g)[:, None, None], a, out)
            return out

        def start(x):
            pairs, episodes = x["resets"].shape[:2]
            state = reset(x["resets"].reshape(pairs * episodes, *x["resets"].shape[2:]))
            n = pairs * episodes
            zeros = {"return": jnp.zeros(n),
                     **{k: jnp.zeros(n) for k in (*EPISODE_TERMS, "overflow") if k in state.metrics}}
            if behaviour is not None:
                act0 = {a: jnp.zeros((n, env.action_size[a])) for a in AGENTS}
                zeros.update(jax.tree.map(lambda s: jnp.zeros(s.shape, jnp.float32),
                                          jax.eval_shape(behaviour, state, act0)))
            return state, zeros

        def segment(params_r, params_h, x, carry, t0):
            pairs, episodes = x["resets"].shape[:2]
            flat = lambda v: v.reshape(pairs * episodes, *v.shape[2:])
            split = lambda v: v.reshape(pairs, episodes, *v.shape[1:])
            p_r, p_h = gather(params_r, x["robot_member"]), gather(params_h, x["human_member"])
            no_z = jnp.zeros((pairs, episodes, 0))

            def body(carry, t):
                state, sums = carry
                keys = jax.vmap(lambda k: jax.random.split(jax.random.fold_in(k, t)))(x["act_keys"])
                action = {
                    "robot": flat(act(robot_learners, p_r, x["robot_group"], split(state.obs["robot"]), no_z,
                                      keys[:, 0])),
                    "human": flat(act(human_learners, p_h, x["human_group"], split(state.obs["human"]), x["z"],
                                      keys[:, 1])),
                }
                state = step(state, action)
                new = {"return": state.reward, **{k: state.metrics[k] for k in sums if k in state.metrics}}
                if behaviour is not None:
                    new.update(behaviour(state, action))
                sums = {k: v + new[k] for k, v in sums.items()}
                # under MuJoCo Warp, what a renderer reads (positions, the episode's person and robot base): the
                # state's contact buffer is shared by all envs and cannot be cut per env
                kept = (state.data.qpos, state.info) if _warp(env) else state
                frame = jax.tree.map(lambda v: split(v)[:, 0], kept) if record else None
                return (state, sums), frame

            return jax.lax.scan(body, carry, t0 + jnp.arange(seg))

        # the carry is donated: a segment updates the batch's states in place, as one scan over the episode would;
        # on a GPU with XLA's deterministic ops, so that a table repeats in another process
        opts = compiler_options(True)
        return jax.jit(start, compiler_options=opts), jax.jit(segment, donate_argnums=3, compiler_options=opts)


class _Groups:
    """One agent's network groups: each group stacks the seeds of every run with the same networks."""

    def __init__(self, agent: str):
        self.agent = agent
        self.idents, self.learners, self._runs, self._offsets = (), [], [], {}

    def add(self, run, seed: int) -> tuple[int, int]:
        """(group, member) of a run's seed, adding the run to its group."""
        if not 0 <= seed < run.cfg.run.num_seeds:
            raise ValueError(f"{run.dir} has {run.cfg.run.num_seeds} seeds, asked for seed {seed}")
        if id(run) not in self._offsets:
            ident = network_ident(run, self.agent)
            if ident not in self.idents:
                self.idents += (ident,)
                self.learners.append(run.learners[self.agent])
                self._runs.append([])
            g = self.idents.index(ident)
            offset = sum(r.cfg.run.num_seeds for r in self._runs[g])
            self._runs[g].append(run)
            self._offsets[id(run)] = (g, offset)
        g, offset = self._offsets[id(run)]
        return g, offset + seed

    def stacked(self) -> list:
        return [jax.tree.map(lambda *x: jnp.concatenate(x), *[r.params[self.agent] for r in runs])
                for runs in self._runs]
