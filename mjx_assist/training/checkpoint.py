"""Checkpoints with orbax under RUN_DIR/checkpoints/<epoch>: every one holds the policies (what evaluation
reads: all of a PPO method's parameters, a TD3 method's actors and LTD3's posterior) and the config (`meta`);
a full one also holds the whole training carry (both agents' parameters and optimiser states, env states,
latents, keys, the TD3 methods' replay buffers), which a resume needs. A policies-only
checkpoint is small (MBs); a full one of a TD3 method is dominated by its buffers (GBs at 5 seeds), so the
driver writes the state only at the epochs cfg.is_full_checkpoint picks.

Orbax writes each checkpoint into a temporary directory (<epoch>.orbax-checkpoint-tmp) and renames it when
complete, so a save that is interrupted, even by SIGKILL, leaves the previous checkpoints intact; `latest_step`
and `steps` ignore the temporary directory, and saving that epoch again replaces it. A writer keeps
the newest `keep` checkpoints and, beyond them, the newest full one (what a resume needs); older ones are
deleted only once a newer one is complete. A checkpoint that cannot be read gives a one-line CheckpointError
naming it; `restore_readable` (resume) falls back to the newest full one that reads and moves the unreadable
ones to RUN_DIR/unreadable_checkpoints/, never deleting them. The config is also kept as RUN_DIR/config.json,
written through a temporary file and a rename.
"""

from __future__ import annotations

import json
import logging
import os
import pathlib

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp

from mjx_assist.config import TrainConfig
from mjx_assist.training import sharding


class CheckpointError(ValueError):
    """A missing, incomplete or unreadable checkpoint (one-line message)."""


class Checkpoints:
    def __init__(self, run_dir, keep: int | None = None):
        """keep: the newest checkpoints that saves leave (None: all; readers need not say)."""
        self.dir = pathlib.Path(run_dir).absolute() / "checkpoints"
        self.keep = keep
        self._manager = None

    def _mgr(self):
        if self._manager is None:
            # retention is ours (`_prune`): orbax's max_to_keep could delete the newest full checkpoint
            options = ocp.CheckpointManagerOptions(max_to_keep=None, create=True, enable_async_checkpointing=False)
            self._manager = ocp.CheckpointManager(self.dir, options=options)
        return self._manager

    def close(self):
        """Stop orbax's background threads (left running, they complain at interpreter exit)."""
        if self._manager is not None:
            self._manager.close()
            self._manager = None

    def latest_step(self):
        if not self.dir.is_dir():
            return None
        return self._mgr().latest_step()

    def steps(self) -> list[int]:
        """Epochs of the complete checkpoints, oldest first."""
        return sorted(self._mgr().all_steps()) if self.dir.is_dir() else []

    def path(self, step) -> pathlib.Path:
        return self.dir / str(step)

    def is_full(self, step) -> bool:
        """Whether checkpoint `step` holds the training state (its `carry` item), not the policies only."""
        return (self.path(step) / "carry").is_dir()

    def full_steps(self) -> list[int]:
        """Epochs of the complete full checkpoints (those a run can resume from), oldest first."""
        return [s for s in self.steps() if self.is_full(s)]

    def save(self, epoch: int, carry, cfg: TrainConfig, full: bool = True, policies=None):
        """The policies and meta of `carry` at `epoch`, and with `full` the whole carry; then the checkpoints
        beyond `keep` are deleted, except the newest full one. policies: what the policies item holds
        (the trainer's `policies(carry.agents)`: a TD3 method keeps no critics); None: every parameter."""
        if policies is None:
            policies = {agent: state.params for agent, state in carry.agents.items()}
        meta = {"epoch": int(epoch), "env_steps": int(epoch) * cfg.steps_per_epoch, "full": bool(full),
                "config": json.loads(cfg.to_json())}
        items = {"carry": ocp.args.StandardSave(_nonempty(carry))} if full else {}
        saved = self._mgr().save(epoch, args=ocp.args.Composite(
            **items,
            policies=ocp.args.StandardSave(_nonempty(policies)),
            meta=ocp.args.JsonSave(meta),
        ))
        self._mgr().wait_until_finished()
        if not saved:  # orbax skips a step at or before its latest instead of failing
            raise CheckpointError(f"checkpoint {self.path(epoch)} not written: {self.path(self.latest_step())} is newer")
        self._prune()

    def _prune(self):
        """Keep the newest `keep` checkpoints and the newest full one (a resume's starting point)."""
        if self.keep is None:
            return
        steps, full = self.steps(), self.full_steps()
        kept = set(steps[-self.keep:]) | set(full[-1:])
        for step in steps:
            if step not in kept:
                self._mgr().delete(step)

    def restore(self, like_carry, step=None):
        """The carry saved at `step` (default: the latest full checkpoint), shaped like `like_carry`."""
        if step is None:
            full = self.full_steps()
            if not full:
                raise CheckpointError(f"no full checkpoint (training state) in {self.dir.parent}")
            step = full[-1]
        step = self._step(step)
        if not self.is_full(step):
            raise CheckpointError(f"checkpoint {self.path(step)} holds the policies only, not the training state")
        out = self._read(step, carry=ocp.args.StandardRestore(_abstract(_nonempty(like_carry))))
        return _fill(like_carry, out["carry"])

    def restore_policies(self, like_policies, step=None):
        step = self._step(step)
        out = self._read(step, policies=ocp.args.StandardRestore(_abstract(_nonempty(like_policies))),
                         meta=ocp.args.JsonRestore())
        return _fill(like_policies, out["policies"]), out["meta"]

    def restore_readable(self, like_carry, log=None, like_policies=None):
        """(carry, epoch) of the newest full checkpoint whose every item (carry, policies, meta) reads, for
        resuming.

        Each newer, unreadable full checkpoint is moved to RUN_DIR/unreadable_checkpoints/ (so that the resumed
        run can write its epoch again; nothing is deleted) and reported by one line through log(str), a
        callable (None: silent, as on the processes of a multi-host run other than 0). The policies-only
        checkpoints after the epoch resumed from are deleted: the resumed run writes them again, the same
        (it continues exactly), and orbax writes no epoch before its latest. If none reads, a one-line
        CheckpointError lists them and nothing is moved. like_policies: the policies item's template, as
        `save` was given it (None: every parameter)."""
        if like_policies is None:
            like_policies = {agent: state.params for agent, state in like_carry.agents.items()}
        failed = []
        for step in reversed(self.full_steps()):
            try:
                out = self._read(step, carry=ocp.args.StandardRestore(_abstract(_nonempty(like_carry))),
                                 policies=ocp.args.StandardRestore(_abstract(_nonempty(like_policies))),
                                 meta=ocp.args.JsonRestore())
            except CheckpointError as e:
                failed.append((step, e))
                continue
            for bad, error in failed:
                moved = self._set_aside(bad)
                if log is not None:
                    log(f"warning: {error}; moved it to {moved}; resuming from {self.path(step)}")
            later = [s for s in self.steps() if s > step]
            for s in later:
                self._mgr().delete(s)
            if later and log is not None:
                log(f"resuming from {self.path(step)}, the newest full checkpoint: deleted the policies-only "
                    f"checkpoints {', '.join(map(str, later))}, which the resumed run writes again")
            return _fill(like_carry, out["carry"]), step
        if not failed:
            raise CheckpointError(f"no full checkpoint in {self.dir.parent}" if self.steps()
                                  else f"no checkpoint in {self.dir.parent}")
        raise CheckpointError(f"no readable checkpoint in {self.dir.parent}: "
                              + "; ".join(str(e).removeprefix("cannot read checkpoint ") for _, e in failed))

    def _set_aside(self, step) -> pathlib.Path | None:
        """Move checkpoint `step` out of orbax's sight, to RUN_DIR/unreadable_checkpoints/<step>[-i]; process
        0 moves it (every process of a multi-host run sees the same files) and returns where."""
        target = None
        if sharding.is_primary():
            aside = self.dir.parent / "unreadable_checkpoints"
            target, i = aside / str(step), 1
            while target.exists():
                target, i = aside / f"{step}-{i}", i + 1
            aside.mkdir(exist_ok=True)
            os.replace(self.path(step), target)
        sharding.barrier(f"checkpoint {step} set aside")
        self._mgr().reload()
        return target

    def _step(self, step):
        latest = self.latest_step()
        if latest is None:
            raise CheckpointError(f"no checkpoint in {self.dir.parent}")
        if step is None:
            return latest
        if step not in self.steps():
            raise CheckpointError(f"no checkpoint {step} in {self.dir.parent} (it has {', '.join(map(str, self.steps()))})")
        return step

    def _read(self, step, **items):
        try:
            return self._mgr().restore(step, args=ocp.args.Composite(**items))
        except Exception as e:  # noqa: BLE001  orbax raises many types for truncated or foreign files
            # orbax reads the arrays in concurrent asyncio tasks; when several fail, the ones it did not await
            # are printed with their tracebacks by asyncio's logger when collected (at exit): the one-line
            # error below already says what failed
            logging.getLogger("asyncio").setLevel(logging.CRITICAL)
            raise CheckpointError(f"cannot read checkpoint {self.path(step)}: {_reason(e)}") from None


def _reason(error: BaseException) -> str:
    """The first line of the innermost error: tensorstore's says which file and byte range failed, orbax's
    wrapper only which array."""
    for _ in range(10):  # a chain, not a cycle
        inner = error.__cause__ or (None if error.__suppress_context__ else error.__context__)
        if inner is None:
            break
        error = inner
    text = str(error).strip()
    return text.splitlines()[0][:200] if text else type(error).__name__


def _abstract(tree):
    """Shapes, dtypes and shardings: orbax restores each array straight into its place on the devices
    (sharded over several hosts, too), whatever device count wrote it. A leaf without a sharding (a
    template from `jax.eval_shape`) goes to this process's default device: left unnamed, orbax would place it
    on the device that wrote it, and a GPU run's checkpoint would not read on a CPU ("cuda:0 not found")."""
    here = jax.sharding.SingleDeviceSharding(jax.devices()[0])
    return jax.tree.map(lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=getattr(x, "sharding", None) or here),
                        tree)


def _nonempty(tree) -> dict:
    """The tree's non-empty leaves by position: orbax refuses zero-size arrays (plain PPO's empty latent,
    MJX's empty activation state), which the template restores."""
    return {str(i): x for i, x in enumerate(jax.tree.leaves(tree)) if x.size > 0}


def _fill(like, saved: dict):
    leaves, treedef = jax.tree.flatten(like)
    # host zeros: the caller places them (device_put) with the rest of its tree
    leaves = [_as_fresh(saved[str(i)]) if str(i) in saved else np.zeros(x.shape, x.dtype)
              for i, x in enumerate(leaves)]
    return jax.tree.unflatten(treedef, leaves)


def _as_fresh(x):
    """A restored single-device array as a fresh one is placed: uncommitted. orbax returns committed
    arrays, and a program fed one is lowered with sharding annotations: another program, and another
    persistent-cache key, than the one fresh state compiles, so a resumed run would compile its training
    program again and an evaluation its env step twice (once for the reset state, once for a stepped one).
    Arrays over several devices (--devices, several hosts) stay where orbax put them."""
    if (isinstance(x, jax.Array) and x.is_fully_addressable and len(x.sharding.device_set) == 1
            and not jax.dtypes.issubdtype(x.dtype, jax.dtypes.prng_key)):
        return jnp.asarray(np.asarray(x))
    return x


def write_config(run_dir, cfg: TrainConfig):
    run_dir = pathlib.Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    tmp = run_dir / "config.json.tmp"
    tmp.write_text(cfg.to_json())
    os.replace(tmp, run_dir / "config.json")


def read_config(run_dir) -> TrainConfig:
    path = pathlib.Path(run_dir) / "config.json"
    if not path.is_file():
        raise CheckpointError(f"{run_dir} is not a run directory (no config.json)")
    try:
        return TrainConfig.from_json(path.read_text())
    except (ValueError, KeyError, TypeError) as e:
        raise CheckpointError(f"cannot read {path}: {str(e).splitlines()[0] if str(e) else type(e).__name__}") from None
