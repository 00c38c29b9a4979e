"""How far apart a run's checkpoints are, and whether a TD3 run's averaged actor beats its online one.

    python -m mjx_assist.studies.snapshots RUN_DIR [--episodes 10] [--actors online average] [--json out.json]

Every kept checkpoint of the run plays its own receiver, 10 deterministic episodes per seed (`eval.py
--step all`), once per actor (`--actors`; the averaged actor exists where train.py ran with
--average-polyak). One checkpoint per seed is what a row of the paper's table reads, so the spread between
checkpoints is noise that the seeds' spread does not show. Reported per actor: the seed means of every
checkpoint; the spread between checkpoints within a seed beside the spread between seeds; and the
averaged-minus-online difference, paired by seed and checkpoint (one score per seed, the mean over its
checkpoints, so that checkpoints of one seed are not counted as independent samples).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from mjx_assist.evaluation.cli import evaluate_matrix
from mjx_assist.evaluation.runs import ACTORS
from mjx_assist.protocol.stats import paired_ttest


def spread(returns) -> dict:
    """returns [checkpoints, seeds] (each a seed's mean return at one checkpoint) -> the mean, the spread
    between checkpoints within a seed (the root mean of each seed's variance over its checkpoints, ddof 1)
    and the spread between seeds of their means over checkpoints (ddof 1)."""
    r = np.asarray(returns, np.float64)
    within = float(np.sqrt(np.mean(r.var(axis=0, ddof=1)))) if r.shape[0] > 1 else float("nan")
    between = float(r.mean(axis=0).std(ddof=1)) if r.shape[1] > 1 else float("nan")
    return {"mean": float(r.mean()), "between_checkpoints": within, "between_seeds": between,
            "checkpoints": r.shape[0], "seeds": r.shape[1]}


def compare(online, average) -> dict:
    """The averaged actor against the online one: [checkpoints, seeds] each, same checkpoints and seeds.
    Paired over seeds, each seed's score its mean over the checkpoints."""
    a, b = np.asarray(average, np.float64), np.asarray(online, np.float64)
    if a.shape != b.shape:
        raise ValueError(f"the two actors' tables differ in shape: online {b.shape}, average {a.shape}")
    return {"difference": float((a - b).mean()), "per_checkpoint": (a - b).mean(axis=1).tolist(),
            **paired_ttest(a.mean(axis=0), b.mean(axis=0))}


def measure(run_dir, actors, episodes: int = 10) -> dict:
    out = {"run": str(run_dir), "episodes_per_seed": episodes, "actors": {}}
    for actor in actors:
        summaries = evaluate_matrix([run_dir], episodes=episodes, actor=actor, step="all")
        table = [[s["return"] for s in summary["seed_means"]] for summary in summaries]
        out["actors"][actor] = {"epochs": [s["epoch"] for s in summaries],
                                "env_steps": [s["env_steps"] for s in summaries],
                                "seed_means": table, **spread(table)}
    if {"online", "average"} <= set(actors):
        out["average_minus_online"] = compare(out["actors"]["online"]["seed_means"],
                                              out["actors"]["average"]["seed_means"])
    return out


def report(result) -> str:
    lines = [f"{result['run']}: every kept checkpoint, {result['episodes_per_seed']} deterministic episodes per seed",
             "", "| actor | epoch | env steps | seed means | mean |", "|---|---|---|---|---|"]
    for actor, r in result["actors"].items():
        for epoch, steps, row in zip(r["epochs"], r["env_steps"], r["seed_means"]):
            lines.append(f"| {actor} | {epoch} | {steps} | {', '.join(f'{x:.1f}' for x in row)} | {np.mean(row):.1f} |")
    lines.append("")
    for actor, r in result["actors"].items():
        lines.append(f"{actor}: mean {r['mean']:.1f}; spread between checkpoints within a seed "
                     f"{r['between_checkpoints']:.1f}, between seeds {r['between_seeds']:.1f}")
    if "average_minus_online" in result:
        c = result["average_minus_online"]
        lines.append(f"average - online: {c['difference']:+.1f} (paired over seeds: t = {c['t']:.2f}, "
                     f"p = {c['p']:.3f})")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m mjx_assist.studies.snapshots", description=__doc__.split("\n")[0])
    p.add_argument("run_dir")
    p.add_argument("--episodes", type=int, default=10, help="deterministic episodes per seed and checkpoint")
    p.add_argument("--actors", nargs="+", choices=ACTORS, help="default: both where the run kept the average")
    p.add_argument("--json", help="write the result here")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be at least 1")
    if not (pathlib.Path(args.run_dir) / "config.json").is_file():
        p.error(f"{args.run_dir} is not a run directory (no config.json)")
    if args.actors is None:
        from mjx_assist.training.checkpoint import read_config

        args.actors = ["online", "average"] if read_config(args.run_dir).td3.average_polyak > 0 else ["online"]
    try:
        result = measure(args.run_dir, args.actors, args.episodes)
    except ValueError as e:
        p.error(str(e))
    print(report(result))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(result, indent=1))
        print(f"wrote {args.json}", file=sys.stderr)


if __name__ == "__main__":
    main()
