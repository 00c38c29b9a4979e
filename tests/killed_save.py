"""Run by test_checkpoint_hygiene.py in a child process: `killed_save.py CONFIG_JSON EPOCH MARKER` trains the
probe task with the config in CONFIG_JSON and, once the checkpoint of EPOCH is being written (its temporary
directory exists, nothing is committed), creates the file MARKER and waits to be killed.

The wait comes from this script wrapping orbax's JSON item handler (the checkpoint's `meta` item); mjx_assist
itself has no test hook.
"""

from __future__ import annotations

import pathlib
import sys
import time

import orbax.checkpoint as ocp
from probe_env import ProbeEnv

from mjx_assist.config import TrainConfig
from mjx_assist.training import train

config, epoch, marker = pathlib.Path(sys.argv[1]), int(sys.argv[2]), pathlib.Path(sys.argv[3])
handler = ocp.handlers.JsonCheckpointHandler
write = handler.async_save


async def async_save(self, directory, *args, **kwargs):
    futures = await write(self, directory, *args, **kwargs)
    if f"{epoch}.orbax-checkpoint-tmp" in str(directory):
        marker.touch()
        time.sleep(600)  # noqa: ASYNC251  meant to block the whole save until the parent's SIGKILL
    return futures


handler.async_save = async_save
train(TrainConfig.from_json(config.read_text()), env=ProbeEnv())
sys.exit("killed_save.py: the save of the epoch to kill at never started")
