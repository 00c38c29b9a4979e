"""`train(cfg)`: the Python driver around a jitted training loop, the same for every method.

The driver calls the loop's jitted `run(carry, n)` repeatedly and, on the host between calls, reports
progress, appends metrics to CSV and writes checkpoints. Which loop a method uses is its family's: the
on-policy loop (`training/on_policy.py`) for PPO and LPPO, the off-policy loop (`training/off_policy.py`)
for TD3 and LTD3.
"""

from __future__ import annotations

import pathlib
import sys
import time
from collections.abc import Callable

import jax
import numpy as np

from mjx_assist.agents.methods import METHODS
from mjx_assist.config import TrainConfig, kernel_args
from mjx_assist.training import checkpoint as ckpt_lib
from mjx_assist.training import sharding


def make_trainer(cfg: TrainConfig, env=None):
    """The training loop of cfg.method's family, compiled for cfg (and `env`, if given)."""
    if METHODS[cfg.method].off_policy:
        from mjx_assist.training.off_policy import OffPolicyTrainer

        return OffPolicyTrainer(cfg, env)
    from mjx_assist.training.on_policy import Trainer

    return Trainer(cfg, env)


# The last trainer `train` built, for a next run of the same program: runs that differ only in their base
# seed, budget or directory (the protocol's seeds and partners, a sweep over seeds) compile once. A fresh
# trainer would trace the same program anew, and a second trace in one process need not give the module
# the compilation cache holds (its private function names depend on what was traced before).
_last_trainer: tuple = (None, None)


def _program_key(cfg: TrainConfig, env) -> tuple:
    return cfg.with_run(seed=0, total_steps=1, run_dir="", keep_checkpoints=1), id(env)


def _trainer_for(cfg: TrainConfig, env):
    global _last_trainer
    key = _program_key(cfg, env)
    if _last_trainer[0] != key:
        _last_trainer = (key, make_trainer(cfg, env))  # the trainer holds env: its id stays its own
    return _last_trainer[1]


def train(cfg: TrainConfig, env=None, progress_fn: Callable | None = None, resume: bool = False) -> dict:
    """Run a whole training run; return {"metrics": final epoch's metrics (mean over seeds), "checkpoint":
    path of the last checkpoint, "run_dir": ..., "epochs": ...}.

    cfg.run.run_dir receives config.json, metrics.csv, learning_curve.png and checkpoints/. A run dir that
    already holds a run is never overwritten: pass resume=True (then cfg must equal the stored config,
    except for run.total_steps, which may grow, run.keep_checkpoints, run.full_checkpoint_every and
    run.devices: a checkpoint restores onto any number of devices, and the kernel fields, config.KERNEL_FIELDS)
    or choose another. A resumed run continues from the newest full checkpoint that reads, naming on stderr
    each newer one it sets aside (`Checkpoints.restore_readable`). Every `run.checkpoint_every` epochs a
    checkpoint of the policies is written, holding the whole training state at the epochs
    `cfg.is_full_checkpoint` picks and at the end.
    progress_fn(env_steps, metrics) is called on the host (process 0 of a multi-host run) after every
    jitted call. `env` replaces the feeding env by any env with its interface
    (reset, step, obs_size, action_size); used by the tests' probe task.
    """
    from mjx_assist.training import run_log

    run_dir = pathlib.Path(cfg.run.run_dir)
    store = ckpt_lib.Checkpoints(run_dir, keep=cfg.run.keep_checkpoints)
    try:
        if resume:
            stored = ckpt_lib.read_config(run_dir)
            # the kernels too may change (float rounding only, as the device count): train.py --resume's flags
            if stored.with_run(total_steps=cfg.run.total_steps, devices=cfg.run.devices,
                               keep_checkpoints=cfg.run.keep_checkpoints,
                               full_checkpoint_every=cfg.run.full_checkpoint_every,
                               **kernel_args(cfg.run)) != cfg:
                raise ValueError(f"config differs from the one stored in {run_dir}; resume with the stored config")
            if not store.full_steps():
                raise ValueError(f"no full checkpoint in {run_dir} to resume from")
        elif store.latest_step() is not None or (run_dir / "config.json").exists():
            raise ValueError(f"{run_dir} already holds a run; resume it (--resume {run_dir}) or choose another run dir")
        sharding.barrier("run dir checked")  # every host has looked before process 0 writes
        primary = sharding.is_primary()

        trainer = _trainer_for(cfg, env)
        if primary and (short := run_log.short_run_note(cfg.num_epochs, cfg.run.steps_per_env,
                                                        trainer.env.episode_steps)):
            run_log.note(short)
        carry = trainer.init(cfg.run.seed)
        if resume:  # from the newest checkpoint that reads; newer, unreadable ones are set aside and named
            carry = store.restore_readable(carry, log=run_log.note if primary else None,
                                           like_policies=trainer.policies(carry.agents))[0]
            carry = jax.device_put(carry, trainer.shardings)
        elif primary:
            ckpt_lib.write_config(run_dir, cfg)
        epoch = int(carry.epoch)
        log = run_log.RunLog(run_dir, keep_epochs=epoch) if primary else None
        steps_per_epoch = cfg.steps_per_epoch
        compile_s = None
        estimate = primary and jax.default_backend() == "cpu"
        last = None
        reported = np.flatnonzero(np.asarray(carry.stopped))  # seeds stopped before a resume
        while epoch < cfg.num_epochs:
            n = min(cfg.run.log_every, cfg.num_epochs - epoch)
            t0 = time.perf_counter()
            if compile_s is None:
                compiled = trainer.compiled_run(carry)
                compile_s = time.perf_counter() - t0
                t0 = time.perf_counter()
            carry, metrics = compiled(carry, np.int32(n))  # a host value: the same on every host
            metrics = jax.device_get(metrics)
            seconds = time.perf_counter() - t0
            rows = {k: np.asarray(v)[:n] for k, v in metrics.items()}
            if "perf/physics_overflow" in rows and rows["perf/physics_overflow"].any():
                raise RuntimeError(f"the physics lost contacts or constraint rows in epochs {epoch + 1}-{epoch + n} "
                                   f"(MuJoCo Warp's buffers, sized for {getattr(trainer.env, 'worlds', None)} envs, "
                                   "were too small); no results from this run")
            sps = n * steps_per_epoch * cfg.run.num_seeds / seconds
            if estimate and epoch + n < cfg.num_epochs:  # after the first timed call: the rest's cost on this CPU
                run_log.note(run_log.cpu_estimate(sps, cfg.run.num_seeds,
                                                  (cfg.num_epochs - epoch - n) * steps_per_epoch, steps_per_epoch))
            estimate = False
            if log is not None:
                log.append(epoch, steps_per_epoch, rows, sps)
            last = seed_means({k: v[-1] for k, v in rows.items()})
            stopped = np.flatnonzero(rows["train/stopped"][-1] > 0)
            for s in np.setdiff1d(stopped, reported):
                first = epoch + 1 + int(np.argmax(rows["train/stopped"][:, s] > 0))
                print(f"train: seed {s} stopped updating at epoch {first}: its losses or parameters became "
                      "non-finite (metrics.csv: train/stopped)", file=sys.stderr)
            reported = stopped
            epoch += n
            last.update({"perf/sps": sps, "perf/compile_s": compile_s, "train/stopped_seeds": stopped.tolist()})
            if epoch % cfg.run.checkpoint_every == 0 or epoch == cfg.num_epochs:
                store.save(epoch, carry, cfg, full=cfg.is_full_checkpoint(epoch), policies=trainer.policies(carry.agents))
            if progress_fn is not None and primary:
                progress_fn(epoch * steps_per_epoch, last)
        if log is not None:
            log.close()
            log.plot()
        checkpoint = str(store.path(store.latest_step()))
    finally:
        store.close()
    return {"metrics": last, "checkpoint": checkpoint, "run_dir": str(run_dir), "epochs": epoch}


def seed_means(row: dict) -> dict:
    """Means over seeds of one epoch's metrics (each [S]). Episode metrics skip the seeds in which no
    episode ended that epoch; every other NaN (a stopped seed's losses) makes its mean NaN."""
    has_episodes = np.asarray(row["train/episodes"]) > 0
    out = {}
    for k, v in row.items():
        v = np.asarray(v, np.float64)
        if k.startswith("train/episode_"):
            v = v[has_episodes]
        out[k] = float(v.mean()) if v.size else float("nan")
    return out
