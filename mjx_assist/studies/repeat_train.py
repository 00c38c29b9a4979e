"""Does a training run repeat its seed? The same train.py command run twice, each in a fresh process, compared
metric by metric and bit for bit in its last policies, under each XLA_FLAGS setting given.

    python -m mjx_assist.studies.repeat_train --xla-flags= --xla-flags=--xla_gpu_deterministic_ops=true \\
        --out repeat_train.jsonl -- --robot jaco --method td3-td3 --num-seeds 1 --total-steps 32768

studies/repeat.py shows that the env repeats a seed bit for bit on a GPU (MJX-JAX); this asks the same of a
whole run, learners included. Two fresh processes, not one program called twice: each compiles and
autotunes its own kernels (no persistent compilation cache), as two users' runs do. One JSON line per
setting: whether the two runs' logged metrics (every column but perf/*) and last policies are identical, the
first epoch, seed and columns where the metrics part, their relative difference there, and the largest |Δ|
of any policy parameter.
"""

from __future__ import annotations

import argparse
import csv
import os
import pathlib
import subprocess
import sys
import tempfile

import jax
import numpy as np

from mjx_assist.studies.jsonl import emit

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _rows(run_dir) -> list[dict]:
    with open(pathlib.Path(run_dir) / "metrics.csv", newline="") as f:
        return [{k: v for k, v in r.items() if not k.startswith("perf/")} for r in csv.DictReader(f)]


def _rel(a: str, b: str) -> float | None:
    try:
        x, y = float(a), float(b)
    except ValueError:
        return None
    if np.isnan(x) and np.isnan(y):
        return 0.0
    return abs(x - y) / max(abs(x), abs(y), 1e-30)


def compare_metrics(a, b) -> dict:
    """Two runs' metrics.csv rows against each other, as written (the text of each value, so exact)."""
    ra, rb = _rows(a), _rows(b)
    first = next(((x, y) for x, y in zip(ra, rb) if x != y), None)
    out = {"metrics_identical": first is None and len(ra) == len(rb), "metric_rows": [len(ra), len(rb)],
           "first_epoch_differing": None, "first_seed_differing": None, "columns_differing": [],
           "largest_relative_difference": None}
    if first is not None:
        x, y = first
        cols = sorted(k for k in set(x) | set(y) if x.get(k) != y.get(k))
        rels = [r for r in (_rel(x.get(k, ""), y.get(k, "")) for k in cols) if r is not None]
        out.update(first_epoch_differing=int(x["epoch"]), first_seed_differing=int(x.get("seed", 0)),
                   columns_differing=cols, largest_relative_difference=max(rels) if rels else None)
    return out


def compare_policies(a, b, env=None) -> dict:
    """Two runs' last policies (LoadedRun: the newest checkpoint), leaf by leaf and bit for bit."""
    from mjx_assist.evaluation.runs import LoadedRun

    pa, pb = (jax.tree.map(np.asarray, LoadedRun(d, env=env).params) for d in (a, b))
    la, lb = jax.tree.leaves(pa), jax.tree.leaves(pb)
    if jax.tree.structure(pa) != jax.tree.structure(pb) or any(x.shape != y.shape for x, y in zip(la, lb)):
        return {"policies_identical": False, "max_abs_dparam": None}
    same = all(np.array_equal(x.view(np.uint8), y.view(np.uint8)) for x, y in zip(la, lb))
    return {"policies_identical": same,
            "max_abs_dparam": max((float(np.max(np.abs(x - y))) for x, y in zip(la, lb) if x.size), default=0.0)}


def compare_runs(a, b, env=None) -> dict:
    return {**compare_metrics(a, b), **compare_policies(a, b, env)}


def train_twice(train_args: list[str], flags: str, work: pathlib.Path) -> list[pathlib.Path]:
    """train.py with `train_args` twice, each in its own process, XLA_FLAGS extended by `flags`."""
    env = dict(os.environ)
    env.pop("JAX_COMPILATION_CACHE_DIR", None)  # each compiles (and autotunes) afresh, as two users' runs do
    env["XLA_FLAGS"] = " ".join(f for f in (env.get("XLA_FLAGS", ""), flags) if f)
    dirs = []
    for i in range(2):
        run_dir = work / f"run{i}"
        subprocess.run([sys.executable, str(ROOT / "train.py"), *train_args, "--run-dir", str(run_dir)],
                       env=env, check=True, stdout=subprocess.DEVNULL)
        dirs.append(run_dir)
    return dirs


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--xla-flags", action="append", metavar="=FLAGS",
                   help="an XLA_FLAGS setting, measured by its own pair of runs; repeat for several, spelled "
                        "--xla-flags=SETTING ('--xla-flags=' for none; the default)")
    p.add_argument("--out", help="append JSON lines here")
    p.add_argument("train_args", nargs=argparse.REMAINDER, help="-- then train.py's arguments (no --run-dir)")
    args = p.parse_args(argv)
    train_args = args.train_args[1:] if args.train_args[:1] == ["--"] else args.train_args
    if not train_args:
        p.error("give train.py's arguments after --, e.g. -- --robot jaco --method td3-td3 --total-steps 32768")
    if any(a == "--run-dir" or a.startswith("--run-dir=") or a == "--resume" for a in train_args):
        p.error("the study names each run's directory itself: leave out --run-dir and --resume")
    # this process only reads the checkpoints: on the CPU, leaving the accelerator to the runs
    jax.config.update("jax_platforms", "cpu")
    device = subprocess.run([sys.executable, "-c", "import jax; print(jax.devices()[0].device_kind)"],
                            capture_output=True, text=True).stdout.strip()
    for flags in args.xla_flags or [""]:
        with tempfile.TemporaryDirectory() as work:
            try:
                a, b = train_twice(train_args, flags, pathlib.Path(work))
            except subprocess.CalledProcessError as e:
                sys.exit(f"repeat_train: train.py failed (exit {e.returncode}) with XLA_FLAGS {flags!r}")
            emit({"train_args": " ".join(train_args), "xla_flags": flags, "device": device,
                  **compare_runs(a, b)}, args.out)


if __name__ == "__main__":
    main()
