"""Per-epoch metrics of a run: RUN_DIR/metrics.csv (one row per epoch and seed), TensorBoard scalars if
tensorboardX is installed, and RUN_DIR/learning_curve.png."""

from __future__ import annotations

import csv
import math
import os
import pathlib
import sys

import numpy as np

FIXED = ("epoch", "env_steps", "seed", "perf/sps")


class RunLog:
    def __init__(self, run_dir, keep_epochs: int = 0):
        """Rows of epochs after `keep_epochs` (logged after the checkpoint a run resumes from) are dropped."""
        self.dir = pathlib.Path(run_dir)
        self.csv = self.dir / "metrics.csv"
        self.columns = None
        if self.csv.exists():
            with open(self.csv, newline="") as f:
                reader = csv.DictReader(f)
                self.columns = reader.fieldnames
                rows = [r for r in reader if int(r["epoch"]) <= keep_epochs]
            tmp = self.csv.with_suffix(".csv.tmp")
            with open(tmp, "w", newline="") as f:
                w = csv.DictWriter(f, self.columns)
                w.writeheader()
                w.writerows(rows)
            os.replace(tmp, self.csv)
        self.tb = _tensorboard(self.dir)

    def append(self, first_epoch: int, steps_per_epoch: int, rows: dict, sps: float):
        """rows: metric -> [n, S] for epochs first_epoch + 1 .. first_epoch + n."""
        names = sorted(rows)
        if self.columns is None:
            self.columns = [*FIXED, *names]
            with open(self.csv, "w", newline="") as f:
                csv.writer(f).writerow(self.columns)
        n, seeds = next(iter(rows.values())).shape
        with open(self.csv, "a", newline="") as f:
            w = csv.writer(f)
            for i in range(n):
                epoch = first_epoch + i + 1
                for s in range(seeds):
                    values = {k: float(rows[k][i, s]) for k in names}
                    values.update(epoch=epoch, env_steps=epoch * steps_per_epoch, seed=s, **{"perf/sps": sps})
                    w.writerow([_fmt(values.get(c, float("nan"))) for c in self.columns])
                if self.tb is not None:
                    for k in names:
                        self.tb.add_scalar(k, float(np.nanmean(rows[k][i])), epoch * steps_per_epoch)
                    self.tb.add_scalar("perf/sps", sps, epoch * steps_per_epoch)

    def close(self):
        if self.tb is not None:
            self.tb.close()

    def plot(self, metric: str = "train/episode_return"):
        plot_learning_curve(self.csv, self.dir / "learning_curve.png", metric)


def read_metrics(path) -> dict[str, np.ndarray]:
    """metrics.csv as column arrays."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in (rows[0] if rows else {})}


def plot_learning_curve(csv_path, png_path, metric: str = "train/episode_return", label: str | None = None):
    """Mean over seeds of `metric` against env steps, with the seeds' range shaded; epochs in which no
    episode ended are skipped."""
    try:
        import matplotlib
    except ImportError:  # a partial install (e.g. a GPU host with only the wheels it needs)
        print(f"matplotlib is not installed: no {png_path}", file=sys.stderr)
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = read_metrics(csv_path)
    if not data:
        return
    ok = data["train/episodes"] > 0
    steps = np.unique(data["env_steps"][ok])
    values = [data[metric][ok & (data["env_steps"] == s)] for s in steps]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(steps, [v.mean() for v in values], label=label)
    if data["seed"].max() > 0:
        ax.fill_between(steps, [v.min() for v in values], [v.max() for v in values], alpha=0.3)
    ax.set_xlabel("env steps (per seed)")
    ax.set_ylabel(metric)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)


def _fmt(x):
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return "nan" if math.isnan(x) else f"{x:.6g}"


def _tensorboard(run_dir):
    try:
        from tensorboardX import SummaryWriter
    except ImportError:
        return None
    return SummaryWriter(str(run_dir / "tensorboard"))


class ProgressBar:
    """A one-line progress bar on stderr: env steps, steps/s, the latest mean episode return and the seeds
    that stopped updating (non-finite losses or parameters)."""

    def __init__(self, total_steps: int, width: int = 30, stream=None):
        import sys

        self.total, self.width = total_steps, width
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.last_return = float("nan")

    def __call__(self, steps: int, metrics: dict):
        r = metrics.get("train/episode_return", float("nan"))
        if metrics.get("train/episodes", 0) > 0 and not math.isnan(r):
            self.last_return = r
        frac = min(steps / self.total, 1.0)
        bar = "#" * int(frac * self.width) + "-" * (self.width - int(frac * self.width))
        line = (f"[{bar}] {100 * frac:5.1f}% {steps:,}/{self.total:,} steps | "
                f"{metrics.get('perf/sps', float('nan')):,.0f} steps/s | return {self.last_return:.2f}")
        stopped = metrics.get("train/stopped_seeds")
        if stopped:
            line += f" | stopped (non-finite): seed {', '.join(map(str, stopped))}"
        self.stream.write(("\r" + line) if self.tty else (line + "\n"))
        if self.tty and frac >= 1.0:
            self.stream.write("\n")
        self.stream.flush()


def note(line: str):
    """A message for the person running the job, on stderr beside the progress bar."""
    print(line, file=sys.stderr, flush=True)


def short_run_note(epochs: int, steps_per_env: int, episode_steps: int) -> str | None:
    """A warning for a run whose envs each play fewer steps than two episodes. Under one (2026-12-24: 16 384
    envs for 2 M steps are 123 steps an env, and TD3 did not learn) no episode that began at a reset ends, so
    the training return is never logged, and the later steps of an episode are never trained on. Under two
    (8 192 envs: 246 steps an env, and TD3 did not learn either; 4 096 envs, 490 steps, learned) the later
    steps enter the data late and are trained on least."""
    per_env = epochs * steps_per_env
    if per_env >= 2 * episode_steps:
        return None
    if per_env >= episode_steps:
        return (f"note: each env plays {per_env} steps in this run, fewer than two {episode_steps}-step episodes: "
                f"the later steps of an episode enter the data late and are trained on least (TD3 did not learn "
                f"Jaco so, docs/results.md); fewer --num-envs give each env more steps")
    return (f"note: each env plays {per_env} steps in this run, fewer than one {episode_steps}-step episode: no "
            f"episode from a reset ends, so no training return is logged (nan), and no state more than {per_env} "
            f"steps past a reset is trained on; fewer --num-envs give each env more steps")


def cpu_estimate(sps: float, num_seeds: int, steps_left: int, steps_per_epoch: int) -> str:
    """What the rest of a run costs on this CPU, from the measured env steps/s (all seeds together), and, when
    that is over an hour, the --total-steps (per seed, whole epochs) that takes at most about an hour."""
    per_seed = sps / num_seeds
    text = (f"no GPU: {sps:,.0f} env steps/s measured ({num_seeds} seed{'s' if num_seeds > 1 else ''}); the remaining "
            f"{steps_left:,} steps per seed take {duration(steps_left / per_seed)} here")
    if steps_left / per_seed > 3600:
        budget = max(int(per_seed * 3600 // steps_per_epoch), 1) * steps_per_epoch
        text += (f"\nfor a shorter run pass a smaller --total-steps (env steps per seed, whole epochs of "
                 f"{steps_per_epoch:,}): --total-steps {budget} takes {duration(budget / per_seed)} here")
    return text


def duration(seconds: float) -> str:
    """'about 40 seconds', 'about 12 minutes', 'about 3.2 hours', 'about 4.5 days'."""
    if seconds < 90:
        n = max(round(seconds), 1)
        return f"about {n} second{'s' if n > 1 else ''}"
    if seconds < 90 * 60:
        return f"about {seconds / 60:.0f} minutes"
    if seconds < 36 * 3600:
        return f"about {seconds / 3600:.1f} hours"
    return f"about {seconds / 86400:.1f} days"
