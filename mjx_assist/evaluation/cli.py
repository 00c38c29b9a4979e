"""`python eval.py --checkpoint RUN_DIR [--receiver RUN_DIR2] [--episodes 10] [--z 0.9 -0.9] [--video out.mp4]`
reloads the policies of a run's latest checkpoint (the caregiver from RUN_DIR, the care-receiver from
RUN_DIR2 if given: the paper's cross-play; one that cannot be read is a one-line error naming it), plays the
episodes of every seed in one evaluation program with the policies' mean actions, prints mean ± std of the
return, task success and each reward term's episode sum, and writes them as JSON.

Several caregivers and receivers (`--checkpoint A B --receiver C D`) give every caregiver with every receiver,
a cross-play matrix, still in one program: the JSON is then {"pairings": [one summary per pairing]}, in the
order A+C, A+D, B+C, B+D. `--step 150 200` or `--step all` plays older checkpoints too, each one more
caregiver of the same program (how far apart a run's snapshots are); `--actor average` plays a TD3 run's
slow average of its actor instead of the online one. `--diversity` also plays each caregiver with its own
latent receiver at the corner styles (±0.9, ...), on the seed's start states, in the same program, and
reports how far apart the styles' behaviour vectors are (the protocol's diversity measure)."""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from mjx_assist.envs import IMPLS, env_for
from mjx_assist.evaluation.behaviour import behaviour_fn, corners, over_seeds, spread
from mjx_assist.evaluation.engine import CHUNK_ENVS, Engine, Pairing, episode_key
from mjx_assist.evaluation.runs import ACTORS, LoadedRun
from mjx_assist.training.checkpoint import CheckpointError, Checkpoints
from mjx_assist.training import EPISODE_TERMS


def evaluate(run_dir, receiver_dir=None, episodes: int = 10, seed: int = 0, z=None, deterministic=True,
             video=None, impl=None, actor="online", step=None, diversity=None) -> dict:
    """Evaluate every caregiver seed i of run_dir with receiver seed i (modulo its seeds) of receiver_dir,
    or of the run itself; returns a JSON-able summary. Seed i plays the episodes of episode_key(seed, i)."""
    return evaluate_matrix([run_dir], [receiver_dir] if receiver_dir else None, episodes, seed, z,
                           deterministic, video, impl, actor, step, diversity)[0]


def evaluate_matrix(run_dirs, receiver_dirs=None, episodes: int = 10, seed: int = 0, z=None, deterministic=True,
                    video=None, impl=None, actor="online", step=None, diversity=None) -> list[dict]:
    """evaluate() for every caregiver of run_dirs with every receiver of receiver_dirs (None: each caregiver
    with its own receiver), all pairings in one evaluation program; one summary per pairing, caregiver-major.
    The video shows episode 0 of seed 0 of the first pairing. impl: the physics backend to play on (None:
    the first caregiver's own). actor: "average" plays the TD3 runs' averaged actors (`LoadedRun`). step: the
    caregivers' checkpoint (None: the newest), a list of them, or "all" (every kept checkpoint of each run):
    each checkpoint is one more caregiver, run-major, in the same program (a snapshot's spread); receivers
    from other runs play their newest. diversity: a corner c; each caregiver also plays with its own latent
    receiver at the corner styles (±c, ...), seed i on seed i's start states, and its summaries carry the
    styles' behaviour spread (behaviour.spread) per seed and over seeds."""
    loaded = {}

    def load(d, env=None, at=None):
        if (str(d), at) not in loaded:
            loaded[str(d), at] = LoadedRun(d, env=env, impl=impl, actor=actor, step=at)
        return loaded[str(d), at]

    def steps_of(d):
        if step == "all":
            if not pathlib.Path(d).is_dir():
                raise CheckpointError(f"no run directory {d}")
            store = Checkpoints(d)
            try:
                return store.steps()
            finally:
                store.close()
        return list(step) if isinstance(step, (list, tuple)) else [step]

    at = [(d, st) for d in run_dirs for st in steps_of(d)]
    if not at:
        raise ValueError(f"{run_dirs[0]} has no checkpoint")
    env = load(at[0][0], at=at[0][1]).env
    caregivers, run_dirs = [load(d, env, st) for d, st in at], [d for d, _ in at]
    for c in caregivers:  # one program steps one env
        if c.env is not env:
            raise ValueError(f"caregiver run {c.dir} was trained on another env ({c.cfg.env.robot}, "
                             f"{c.cfg.env.robot_angles}, {c.cfg.env.impl}) than {caregivers[0].dir}")
    pairs = [(c, d, load(rd, env) if rd else c, rd) for c, d in zip(caregivers, run_dirs)
             for rd in (receiver_dirs or [None])]
    fixed = None if z is None else np.asarray(z, np.float32)
    pairings, spans = [], []
    for caregiver, _, receiver, rd in pairs:
        d = receiver.learners["human"].latent_dim
        if z is not None and len(z) != d:
            raise ValueError(f"--z needs {d} values for the receiver {rd or receiver.dir}, got {len(z)}")
        start = len(pairings)
        pairings += [Pairing(caregiver, s, receiver, s % receiver.num_seeds, episode_key(seed, s), fixed)
                     for s in range(caregiver.num_seeds)]
        spans.append((start, len(pairings)))
    styled = {}  # caregiver index -> (first pairing, styles): its corner-style pairings, seed-major
    if diversity is not None:
        for i, c in enumerate(caregivers):
            d = c.learners["human"].latent_dim
            if not d:
                raise ValueError(f"--diversity needs a latent receiver (LPPO, LTD3); {c.dir} trains {c.cfg.method}")
            styles = corners(diversity, d)
            styled[i] = len(pairings), styles
            pairings += [Pairing(c, s, c, s, episode_key(seed, s), zs) for s in range(c.num_seeds) for zs in styles]
    if getattr(env, "impl", "jax") == "warp":
        # the runs' env has MuJoCo Warp's buffers sized for their training batch (a paper-preset TD3 run: one
        # env per seed); this evaluation steps its own batch, so it gets an env sized for that
        env = env_for(caregivers[0].env_cfg, min(len(pairings) * episodes, CHUNK_ENVS))
    name, fn = behaviour_fn(env) if styled else (None, None)
    results = Engine(env, episodes, deterministic, behaviour=fn).run(pairings, record=bool(video))
    spreads = {}
    for i, (a, styles) in styled.items():
        k = len(styles)
        per_seed = [spread([r["behaviour"] for r in results[a + s * k:a + (s + 1) * k]])
                    for s in range(caregivers[i].num_seeds)]
        spreads[i] = {"behaviour": name, "corner": float(diversity), "styles": styles.tolist(), **over_seeds(per_seed)}
    summaries = []
    for j, ((caregiver, run_dir, receiver, receiver_dir), (a, b)) in enumerate(zip(pairs, spans)):
        own = results[a:b]
        merged = {k: np.concatenate([r[k] for r in own]) for k in own[0] if k not in ("states", "behaviour")}
        summaries.append({
            "checkpoint": str(run_dir), "receiver": str(receiver_dir or run_dir),
            "env_steps": caregiver.meta["env_steps"], "method": caregiver.cfg.method,
            "receiver_method": receiver.cfg.method, "robot": caregiver.cfg.env.robot,
            "impl": getattr(env, "impl", "jax"), "trained_impl": caregiver.cfg.env.impl,
            "episodes_per_seed": episodes, "z": None if z is None else list(map(float, z)),
            "deterministic": deterministic, "actor": actor, "epoch": int(caregiver.meta["epoch"]),
            "mean": {k: float(np.mean(v)) for k, v in merged.items()},
            "std": {k: float(np.std(v)) for k, v in merged.items()},
            "seed_means": [{k: float(np.mean(v)) for k, v in r.items() if k not in ("states", "behaviour")}
                           for r in own],
        })
        if spreads:
            summaries[-1]["diversity"] = spreads[j // len(receiver_dirs or [None])]
    if video:
        _write_video(env, results[0]["states"], video)
        summaries[0]["video"] = str(video)
    return summaries


def _write_video(env, states, path):
    from mjx_assist.envs.render import StateRenderer, write_video

    renderer = StateRenderer(env)
    write_video([renderer(s) for s in states], path)
    renderer.close()


def main(argv=None):
    p = argparse.ArgumentParser(prog="eval.py", description="Evaluate a trained run: whole episodes of every seed, "
                                "mean actions, optionally with other runs' care-receivers")
    p.add_argument("--checkpoint", required=True, nargs="+", metavar="RUN_DIR",
                   help="run directory of the caregiver (several: each with every --receiver, in one program)")
    p.add_argument("--receiver", nargs="+", metavar="RUN_DIR2",
                   help="pair with this run's care-receiver (cross-play); several give a cross-play matrix")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed (one batch)")
    p.add_argument("--z", type=float, nargs="+", help="fix the receiver's latent style, e.g. --z 0.9 -0.9")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--stochastic", action="store_true",
                   help="sample actions (PPO: the Gaussian policy; TD3: the mean plus its action noise, clipped)")
    p.add_argument("--video", help="write episode 0 of seed 0 (of the first pairing) as an MP4 here")
    p.add_argument("--impl", choices=IMPLS, help="play on this physics backend (default: the one the caregiver "
                   "was trained on): a run trained on MuJoCo Warp evaluated on MJX-JAX, or the reverse")
    p.add_argument("--actor", choices=ACTORS, default="online", help="a TD3 run's actor that plays: the online "
                   "one (default) or the slow average of its iterates that train.py --average-polyak keeps")
    p.add_argument("--step", nargs="+", metavar="EPOCH", help="the caregiver runs' checkpoints (epochs) to play, "
                   "or 'all' (every kept one), each as one more caregiver in the program; default the newest")
    p.add_argument("--diversity", type=float, nargs="?", const=0.9, metavar="CORNER",
                   help="also play each caregiver with its own latent receiver at the corner styles (±CORNER, ...; "
                   "default 0.9) and report how far apart their behaviour is (the protocol's diversity)")
    p.add_argument("--json", help="write the summary here (default RUN_DIR/eval.json; needed for several pairings)")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be at least 1")
    if args.diversity is not None and not 0 < args.diversity <= 1:
        p.error(f"--diversity takes a corner in (0, 1], got {args.diversity}")
    if args.step == ["all"]:
        step = "all"
    elif args.step:
        if not all(x.isdigit() for x in args.step):
            p.error(f"--step takes checkpoint epochs or 'all', got {' '.join(args.step)}")
        step = [int(x) for x in args.step]
    else:
        step = None
    several = len(args.checkpoint) * len(args.receiver or [None]) * (2 if step == "all" else len(step or [0])) > 1
    if several and not args.json:
        p.error("--json is needed with several checkpoints or receivers (no run directory owns the matrix)")
    try:
        summaries = evaluate_matrix(args.checkpoint, args.receiver, args.episodes, args.seed, args.z,
                                    not args.stochastic, args.video, args.impl, args.actor, step, args.diversity)
    except ValueError as e:
        p.error(str(e))
    out = pathlib.Path(args.json or pathlib.Path(args.checkpoint[0]) / "eval.json")
    out.write_text(json.dumps({"pairings": summaries} if several else summaries[0], indent=1))
    for summary in summaries:
        mean, std = summary["mean"], summary["std"]
        print(f"{summary['robot']} {summary['method']} caregiver ({summary['checkpoint']}), "
              f"{summary['receiver_method']} receiver ({summary['receiver']}), {args.episodes} episodes x "
              f"{len(summary['seed_means'])} seeds, {summary['env_steps']} env steps, on {summary['impl']}:")
        for k in ("return", "task_success", *[k for k in EPISODE_TERMS if k in mean]):
            print(f"  {k:14s} {mean[k]:9.3f} ± {std[k]:.3f}")
        if "diversity" in summary:
            d = summary["diversity"]
            spread_ = "" if np.isnan(d["diversity_std"]) else f" ± {d['diversity_std']:.3f}"
            print(f"  {'diversity':14s} {d['diversity']:9.3f}{spread_} between the corner styles ±{d['corner']:g} "
                  f"(within one style {d['within']:.3f}; {d['behaviour']}; own receiver)")
    print(f"wrote {out}", file=sys.stderr)
