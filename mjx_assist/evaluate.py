"""Evaluation of trained policies: whole episodes (vmapped), cross-play pairing, fixed styles, video.

`python eval.py --checkpoint RUN_DIR [--receiver RUN_DIR2] [--episodes 10] [--z 0.9 -0.9] [--video out.mp4]`
reloads the policies of a run's latest checkpoint (the caregiver from RUN_DIR, the care-receiver from
RUN_DIR2 if given: the paper's cross-play; one that cannot be read is a one-line error naming it), runs the
episodes with the policies' mean actions, prints mean ± std of the return, task success and each reward
term's episode sum, and writes them as JSON.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import jax
import jax.numpy as jnp
import numpy as np

from mjx_assist.agents.adversary import uniform_latents
from mjx_assist.agents.methods import make_learners
from mjx_assist.envs import EPISODE_STEPS, make_env
from mjx_assist.training import EPISODE_TERMS
from mjx_assist.training import checkpoint as ckpt_lib


class LoadedRun:
    """A run's config, learners and policy parameters (leading seed axis) from its latest checkpoint."""

    def __init__(self, run_dir, env=None):
        self.dir = pathlib.Path(run_dir)
        if not self.dir.is_dir():
            raise ckpt_lib.CheckpointError(f"no run directory {run_dir}")
        self.cfg = ckpt_lib.read_config(self.dir)
        # a shared env serves only a run that observes as it does (the checkpoint holds both agents' inputs);
        # an env that names no robot (the tests' probe task) is the caller's choice
        wanted = (self.cfg.env.robot, self.cfg.env.robot_angles)
        if env is None or (getattr(env, "robot", wanted[0]), getattr(env, "robot_angles", wanted[1])) != wanted:
            env = make_env(self.cfg.env.robot, human=self.cfg.env.human, robot_angles=self.cfg.env.robot_angles)
        self.env = env
        self.learners = make_learners(self.cfg, self.env.obs_size, self.env.action_size)
        like = jax.eval_shape(self._init_policies)
        store = ckpt_lib.Checkpoints(self.dir)
        try:
            self.params, self.meta = store.restore_policies(like)
        except ckpt_lib.CheckpointError as e:
            # no silent fallback: results must belong to the checkpoint they are reported for
            if str(e).startswith("cannot read") and len(store.steps()) > 1:
                e = ckpt_lib.CheckpointError(f"{e} (train.py --resume {run_dir} sets it aside and trains again "
                                             "from the newest readable checkpoint)")
            raise e from None
        finally:
            store.close()

    def _init_policies(self):
        keys = jax.random.split(jax.random.PRNGKey(0), self.cfg.run.num_seeds)
        return {a: jax.vmap(lrn.init)(keys).params for a, lrn in self.learners.items()}

    @property
    def num_seeds(self):
        return self.cfg.run.num_seeds


def make_episodes(env, robot, human, num_episodes: int, deterministic: bool = True, extra_sums=None):
    """fn(params_robot, params_human, key, z_fixed, record=False) -> (per-episode sums, the states of
    episode 0 at every step if record, else None).

    Each episode draws the receiver's style z ~ U(−1, 1)^d at its start, unless z_fixed ([d], or one row
    per episode [num_episodes, d]; not NaN) is given. Sums: return, each reward term, counts, task success
    (at the end), and the episode sums of `extra_sums(state, action) -> {name: [num_episodes, ...]}` if
    given (the state after each step, the action that led to it). The env's episode_steps (200) run as a
    host loop over the jitted batched env step, the same program the benchmarks and tests compile, so an
    evaluation compiles little of its own (the persistent compilation cache holds the env step)."""
    reset, step = jax.jit(jax.vmap(env.reset)), jax.jit(jax.vmap(env.step))

    @jax.jit
    def act(params_r, params_h, obs, z, key):
        def one(learner, params, o, zz, k):
            mean, log_std = learner.distribution(params, o, zz)
            return mean if deterministic else mean + jnp.exp(log_std) * jax.random.normal(k, mean.shape)

        key_r, key_h = jax.random.split(key)
        no_z = jnp.zeros((obs["robot"].shape[0], 0))
        return {"robot": one(robot, params_r, obs["robot"], no_z, key_r),
                "human": one(human, params_h, obs["human"], z, key_h)}

    def run(params_r, params_h, key, z_fixed, record=False):
        key_reset, key_z, key_act = jax.random.split(key, 3)
        state = reset(jax.random.split(key_reset, num_episodes))
        z = uniform_latents(key_z, (num_episodes, human.latent_dim))
        if human.latent_dim:
            z = jnp.where(jnp.isnan(z_fixed).any(), z, jnp.broadcast_to(z_fixed, z.shape))
        rewards, metrics, extras, frames = [], [], [], []
        for t in range(getattr(env, "episode_steps", EPISODE_STEPS)):
            action = act(params_r, params_h, state.obs, z, jax.random.fold_in(key_act, t))
            state = step(state, action)
            rewards.append(state.reward)
            metrics.append(state.metrics)
            if extra_sums is not None:
                extras.append(extra_sums(state, action))
            if record:
                frames.append(jax.tree.map(lambda x: x[0], state))
        metrics = jax.tree.map(lambda *x: jnp.stack(x), *metrics)
        sums = {"return": jnp.stack(rewards).sum(0),
                **{k: metrics[k].sum(0) for k in EPISODE_TERMS if k in metrics}}
        if extras:
            sums.update(jax.tree.map(lambda *x: jnp.stack(x).sum(0), *extras))
        sums["task_success"] = state.info["task_success"]
        return sums, frames if record else None

    return run


def evaluate(run_dir, receiver_dir=None, episodes: int = 10, seed: int = 0, z=None, deterministic=True,
             video=None) -> dict:
    """Evaluate every caregiver seed of run_dir (its receiver: seed i of receiver_dir, modulo its seeds,
    or the run's own); returns a JSON-able summary."""
    caregiver = LoadedRun(run_dir)
    receiver = LoadedRun(receiver_dir, env=caregiver.env) if receiver_dir else caregiver
    if receiver.cfg.env.robot != caregiver.cfg.env.robot:
        raise ValueError(f"receiver run {receiver_dir} was trained with {receiver.cfg.env.robot}, "
                         f"the caregiver with {caregiver.cfg.env.robot}")
    human = receiver.learners["human"]
    if z is not None and len(z) != human.latent_dim:
        raise ValueError(f"--z needs {human.latent_dim} values for this receiver, got {len(z)}")
    z_fixed = jnp.full((human.latent_dim,), jnp.nan) if z is None else jnp.asarray(z, jnp.float32)
    fn = make_episodes(caregiver.env, caregiver.learners["robot"], human, episodes, deterministic)
    per_seed, all_sums, frames = [], [], None
    for s in range(caregiver.num_seeds):
        params_r = jax.tree.map(lambda x, s=s: x[s], caregiver.params["robot"])
        params_h = jax.tree.map(lambda x, s=s: x[s % receiver.num_seeds], receiver.params["human"])
        sums, recorded = fn(params_r, params_h, jax.random.fold_in(jax.random.PRNGKey(seed), s), z_fixed,
                            record=bool(video) and s == 0)
        sums = jax.device_get(sums)
        all_sums.append(sums)
        per_seed.append({k: float(np.mean(v)) for k, v in sums.items()})
        if recorded is not None:
            frames = recorded
    merged = {k: np.concatenate([s[k] for s in all_sums]) for k in all_sums[0]}
    summary = {
        "checkpoint": str(run_dir), "receiver": str(receiver_dir or run_dir),
        "env_steps": caregiver.meta["env_steps"], "method": caregiver.cfg.method,
        "receiver_method": receiver.cfg.method, "robot": caregiver.cfg.env.robot,
        "episodes_per_seed": episodes, "z": None if z is None else list(map(float, z)),
        "deterministic": deterministic,
        "mean": {k: float(np.mean(v)) for k, v in merged.items()},
        "std": {k: float(np.std(v)) for k, v in merged.items()},
        "seed_means": per_seed,
    }
    if video:
        _write_video(caregiver.env, frames, video)
        summary["video"] = str(video)
    return summary


def _write_video(env, states, path):
    from mjx_assist.envs.render import StateRenderer, write_video

    renderer = StateRenderer(env)
    write_video([renderer(s) for s in states], path)
    renderer.close()


def main(argv=None):
    p = argparse.ArgumentParser(description="Evaluate a trained run: " + __doc__.splitlines()[0])
    p.add_argument("--checkpoint", required=True, metavar="RUN_DIR", help="run directory of the caregiver")
    p.add_argument("--receiver", metavar="RUN_DIR2", help="pair with this run's care-receiver (cross-play)")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed (vmapped)")
    p.add_argument("--z", type=float, nargs="+", help="fix the receiver's latent style, e.g. --z 0.9 -0.9")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of the policy means")
    p.add_argument("--video", help="write episode 0 of seed 0 as an MP4 here")
    p.add_argument("--json", help="write the summary here (default RUN_DIR/eval.json)")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be at least 1")
    try:
        summary = evaluate(args.checkpoint, args.receiver, args.episodes, args.seed, args.z,
                           not args.stochastic, args.video)
    except ValueError as e:
        p.error(str(e))
    out = pathlib.Path(args.json or pathlib.Path(args.checkpoint) / "eval.json")
    out.write_text(json.dumps(summary, indent=1))
    mean, std = summary["mean"], summary["std"]
    print(f"{summary['robot']} {summary['method']} caregiver, {summary['receiver_method']} receiver, "
          f"{args.episodes} episodes x {len(summary['seed_means'])} seeds, {summary['env_steps']} env steps:")
    for k in ("return", "task_success", *[k for k in EPISODE_TERMS if k in mean]):
        print(f"  {k:14s} {mean[k]:9.3f} ± {std[k]:.3f}")
    print(f"wrote {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
