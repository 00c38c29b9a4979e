"""When in its episode a policy earns its return, eats and spills: eval.py's episodes split into equal parts.

    python -m mjx_assist.studies.episode_phases RUN_DIR [--actor average] [--episodes 10] [--parts 4] [--json F]

The episodes of `eval.py --checkpoint RUN_DIR` (its start states and styles, deterministic actions, each
caregiver seed with its own receiver), played by the reference loop of `stepwise_eval`, whose sums the tests
hold equal to the engine's on the probe task. On the feeding task, whose food is chaotic, the two programs'
float rounding moves the sums a little (one TD3-TD3 run's 30 episodes: 80.05 here, 80.57 by eval.py).
Reported per part of the 200 steps: the mean per episode of the return and of each reward term and count.
Two runs with one total can differ in where it comes from. In the run this was written for (2026-12-24:
16 384 envs, 2 M steps, so each env played 123 steps in all), the food was eaten in the first quarter, as by
the preset's run, and lost after it.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np


def phases(run, episodes: int = 10, parts: int = 4, seed: int = 0) -> dict:
    """{"bounds": [[first, end), ...] steps of each part, "mean": {term: [per part]}, "total": {term: ...}}:
    the means per episode over all seeds' episodes, each seed with its own receiver. `run` has LoadedRun's
    interface."""
    from mjx_assist.evaluation import Pairing, episode_key
    from mjx_assist.studies.stepwise_eval import Stepwise

    steps = run.env.episode_steps
    if not 1 <= parts <= steps:
        raise ValueError(f"--parts must be in [1, {steps}] (the episode's steps), got {parts}")
    play = Stepwise(run.env, episodes)
    by_step = [play.play(Pairing(run, s, run, s, episode_key(seed, s), None),
                         by_step=True)["by_step"] for s in range(run.num_seeds)]
    terms = {k: np.concatenate([b[k] for b in by_step], axis=1) for k in by_step[0]}  # [steps, episodes]
    edges = np.linspace(0, steps, parts + 1).round().astype(int)
    return {
        "bounds": [[int(a), int(b)] for a, b in zip(edges[:-1], edges[1:])],
        "episodes": int(terms["return"].shape[1]),
        "mean": {k: [float(v[a:b].sum(0).mean()) for a, b in zip(edges[:-1], edges[1:])] for k, v in terms.items()},
        "total": {k: float(v.sum(0).mean()) for k, v in terms.items()},
    }


def report(result: dict, keys=("return", "eaten", "spilled", "food", "distance")) -> str:
    head = "".join(f"{f'steps {a}-{b - 1}':>14}" for a, b in result["bounds"])
    lines = [f"{'per episode':<12}{head}{'total':>10}"]
    for k in keys:
        if k in result["mean"]:
            parts = "".join(f"{v:>14.2f}" for v in result["mean"][k])
            lines.append(f"{k:<12}{parts}{result['total'][k]:>10.2f}")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m mjx_assist.studies.episode_phases",
                                description=__doc__.split("\n")[0])
    p.add_argument("run_dir")
    p.add_argument("--actor", choices=["online", "average"], default="online",
                   help="a TD3 run's actor that plays (eval.py --actor)")
    p.add_argument("--episodes", type=int, default=10, help="deterministic episodes per seed")
    p.add_argument("--parts", type=int, default=4, help="equal parts of the episode")
    p.add_argument("--seed", type=int, default=0, help="the evaluation's seed (eval.py --seed)")
    p.add_argument("--json", help="write the result here")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be at least 1")
    if not (pathlib.Path(args.run_dir) / "config.json").is_file():
        p.error(f"{args.run_dir} is not a run directory (no config.json)")
    from mjx_assist.evaluation.runs import LoadedRun
    from mjx_assist.training.checkpoint import CheckpointError

    try:
        result = {"run": args.run_dir, "actor": args.actor,
                  **phases(LoadedRun(args.run_dir, actor=args.actor), args.episodes, args.parts, args.seed)}
    except (ValueError, CheckpointError) as e:
        p.error(str(e))
    print(report(result))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(result, indent=1))
        print(f"wrote {args.json}", file=sys.stderr)


if __name__ == "__main__":
    main()
