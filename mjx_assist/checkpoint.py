"""Checkpoints with orbax: the whole training carry (both agents' parameters and optimiser states, env
states, latents, keys), the policies alone (for evaluation) and the config, under RUN_DIR/checkpoints/<epoch>.

Orbax writes each checkpoint into a temporary directory and renames it when complete, so an interrupted
save leaves the previous checkpoint intact. The config is also kept as RUN_DIR/config.json, written through
a temporary file and a rename.
"""

from __future__ import annotations

import json
import os
import pathlib

import jax
import numpy as np
import orbax.checkpoint as ocp

from mjx_assist.config import TrainConfig


class CheckpointError(ValueError):
    """A missing, incomplete or unreadable checkpoint (one-line message)."""


class Checkpoints:
    def __init__(self, run_dir, max_to_keep: int = 2):
        self.dir = pathlib.Path(run_dir).absolute() / "checkpoints"
        self.max_to_keep = max_to_keep
        self._manager = None

    def _mgr(self):
        if self._manager is None:
            options = ocp.CheckpointManagerOptions(max_to_keep=self.max_to_keep, create=True,
                                                   enable_async_checkpointing=False)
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

    def path(self, step) -> pathlib.Path:
        return self.dir / str(step)

    def save(self, epoch: int, carry, cfg: TrainConfig):
        policies = {agent: state.params for agent, state in carry.agents.items()}
        meta = {"epoch": int(epoch), "env_steps": int(epoch) * cfg.steps_per_epoch, "config": json.loads(cfg.to_json())}
        self._mgr().save(epoch, args=ocp.args.Composite(
            carry=ocp.args.StandardSave(_nonempty(carry)),
            policies=ocp.args.StandardSave(_nonempty(policies)),
            meta=ocp.args.JsonSave(meta),
        ))
        self._mgr().wait_until_finished()

    def restore(self, like_carry, step=None):
        """The carry saved at `step` (default: the latest), shaped like `like_carry`."""
        step = self._step(step)
        out = self._read(step, carry=ocp.args.StandardRestore(_abstract(_nonempty(like_carry))))
        return _fill(like_carry, out["carry"])

    def restore_policies(self, like_policies, step=None):
        step = self._step(step)
        out = self._read(step, policies=ocp.args.StandardRestore(_abstract(_nonempty(like_policies))),
                         meta=ocp.args.JsonRestore())
        return _fill(like_policies, out["policies"]), out["meta"]

    def _step(self, step):
        latest = self.latest_step()
        if latest is None:
            raise CheckpointError(f"no checkpoint in {self.dir.parent}")
        return latest if step is None else step

    def _read(self, step, **items):
        try:
            return self._mgr().restore(step, args=ocp.args.Composite(**items))
        except Exception as e:  # noqa: BLE001  orbax raises many types for truncated or foreign files
            first = str(e).strip().splitlines()[0][:200] if str(e).strip() else type(e).__name__
            raise CheckpointError(f"cannot read checkpoint {self.path(step)}: {first}") from None


def _abstract(tree):
    """Shapes, dtypes and shardings: orbax restores each array straight into its place on the devices
    (sharded over several hosts, too), whatever device count wrote it."""
    return jax.tree.map(lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=getattr(x, "sharding", None)), tree)


def _nonempty(tree) -> dict:
    """The tree's non-empty leaves by position: orbax refuses zero-size arrays (plain PPO's empty latent,
    MJX's empty activation state), which the template restores."""
    return {str(i): x for i, x in enumerate(jax.tree.leaves(tree)) if x.size > 0}


def _fill(like, saved: dict):
    leaves, treedef = jax.tree.flatten(like)
    # host zeros: the caller places them (device_put) with the rest of its tree
    leaves = [saved[str(i)] if str(i) in saved else np.zeros(x.shape, x.dtype) for i, x in enumerate(leaves)]
    return jax.tree.unflatten(treedef, leaves)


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
