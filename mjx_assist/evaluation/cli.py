"""`python eval.py --checkpoint RUN_DIR [--receiver RUN_DIR2] [--episodes 10] [--z 0.9 -0.9] [--video out.mp4]`
reloads the policies of a run's latest checkpoint (the caregiver from RUN_DIR, the care-receiver from
RUN_DIR2 if given: the paper's cross-play; one that cannot be read is a one-line error naming it), plays the
episodes of every seed in one evaluation program with the policies' mean actions, prints mean ± std of the
return, task success and each reward term's episode sum, and writes them as JSON."""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from mjx_assist.evaluation.engine import Engine, Pairing, episode_key
from mjx_assist.evaluation.runs import LoadedRun
from mjx_assist.training import EPISODE_TERMS


def evaluate(run_dir, receiver_dir=None, episodes: int = 10, seed: int = 0, z=None, deterministic=True,
             video=None) -> dict:
    """Evaluate every caregiver seed i of run_dir with receiver seed i (modulo its seeds) of receiver_dir,
    or of the run itself; returns a JSON-able summary. Seed i plays the episodes of episode_key(seed, i)."""
    caregiver = LoadedRun(run_dir)
    receiver = LoadedRun(receiver_dir, env=caregiver.env) if receiver_dir else caregiver
    human = receiver.learners["human"]
    if z is not None and len(z) != human.latent_dim:
        raise ValueError(f"--z needs {human.latent_dim} values for this receiver, got {len(z)}")
    pairings = [Pairing(caregiver, s, receiver, s % receiver.num_seeds, episode_key(seed, s),
                        None if z is None else np.asarray(z, np.float32)) for s in range(caregiver.num_seeds)]
    results = Engine(caregiver.env, episodes, deterministic).run(pairings, record=bool(video))
    merged = {k: np.concatenate([r[k] for r in results]) for k in results[0] if k != "states"}
    summary = {
        "checkpoint": str(run_dir), "receiver": str(receiver_dir or run_dir),
        "env_steps": caregiver.meta["env_steps"], "method": caregiver.cfg.method,
        "receiver_method": receiver.cfg.method, "robot": caregiver.cfg.env.robot,
        "episodes_per_seed": episodes, "z": None if z is None else list(map(float, z)),
        "deterministic": deterministic,
        "mean": {k: float(np.mean(v)) for k, v in merged.items()},
        "std": {k: float(np.std(v)) for k, v in merged.items()},
        "seed_means": [{k: float(np.mean(v)) for k, v in r.items() if k != "states"} for r in results],
    }
    if video:
        _write_video(caregiver.env, results[0]["states"], video)
        summary["video"] = str(video)
    return summary


def _write_video(env, states, path):
    from mjx_assist.envs.render import StateRenderer, write_video

    renderer = StateRenderer(env)
    write_video([renderer(s) for s in states], path)
    renderer.close()


def main(argv=None):
    p = argparse.ArgumentParser(prog="eval.py", description="Evaluate a trained run: whole episodes of every seed, "
                                "mean actions, optionally with another run's care-receiver")
    p.add_argument("--checkpoint", required=True, metavar="RUN_DIR", help="run directory of the caregiver")
    p.add_argument("--receiver", metavar="RUN_DIR2", help="pair with this run's care-receiver (cross-play)")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed (one batch)")
    p.add_argument("--z", type=float, nargs="+", help="fix the receiver's latent style, e.g. --z 0.9 -0.9")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--stochastic", action="store_true",
                   help="sample actions (PPO: the Gaussian policy; TD3: the mean plus its action noise, clipped)")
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
