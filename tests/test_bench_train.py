"""studies/bench_train.py on the probe task: the TD3 overrides reach the timed config, and env steps/s count
every vmapped seed."""

from __future__ import annotations

import pytest
from probe_env import ProbeEnv

from mjx_assist.studies import bench_train


def test_td3_overrides_and_seeds_reach_the_timed_run():
    cfg, compiled, carry, _ = bench_train.prepare("jaco", "td3-td3", "fast", 8, 4, 1, num_seeds=2,
                                                  td3={"batch_size": 16, "update_ratio": 0.25}, env=ProbeEnv())
    assert (cfg.run.num_seeds, cfg.td3.batch_size, cfg.updates_per_epoch) == (2, 16, 8)
    assert cfg.td3.replay_size == bench_train.TrainConfig.preset("fast", method="td3-td3").td3.replay_size
    sps, per_epoch = bench_train.measure(cfg, compiled, carry, 1, 1)
    assert sps == pytest.approx(2 * 8 * 4 / per_epoch)  # both seeds' 32 env steps per epoch
    # the PPO methods take no TD3 settings: the override is ignored for them
    ppo = bench_train.prepare("jaco", "ppo-ppo", "fast", 8, 4, 1, td3={"batch_size": 16}, env=ProbeEnv())[0]
    assert ppo.td3 == bench_train.TrainConfig.preset("fast", method="ppo-ppo").td3


def test_profile_splits_an_epoch_into_its_parts(tmp_path):
    """--profile: every part of a TD3 epoch gets device time, and twice the updates per epoch give about
    twice the updates' events while the rollout's stay as they were."""
    parts = {}
    for ratio in (0.25, 0.5):
        cfg, compiled, carry, _ = bench_train.prepare("jaco", "td3-td3", "fast", 8, 4, 1, num_seeds=2,
                                                      td3={"batch_size": 16, "update_ratio": ratio, "update_after": 16},
                                                      env=ProbeEnv())
        *_, prof = bench_train.measure(cfg, compiled, carry, 2, 1, tmp_path / str(ratio))
        parts[ratio] = prof["scopes"]
        assert all(prof["scopes"][s]["ms_per_epoch"] > 0 for s in bench_train.SCOPES)
        assert prof["busy_ms_per_epoch"] > 0 and prof["top"]
    up = parts[0.5]["updates"]["events_per_epoch"] / parts[0.25]["updates"]["events_per_epoch"]
    assert 1.6 < up < 2.2
    assert parts[0.5]["rollout"]["events_per_epoch"] == parts[0.25]["rollout"]["events_per_epoch"]


def test_kernels_replayed_from_a_command_buffer_count_in_their_fusions_scope(monkeypatch):
    # a GPU trace names a CUDA graph's kernels by the buffer; each kernel's name is its fusion's instruction
    from mjx_assist.studies import trace_summary

    hlo = "\n".join([
        "ENTRY %main (p: f32[4]) -> f32[4] {",
        '  %loop_add_fusion.3 = f32[4] fusion(%p), kind=kLoop, metadata={op_name="jit(run)/while/body/updates/add"}',
        '  %input_reduce_fusion.7 = f32[] fusion(%p), kind=kInput, metadata={op_name="jit(run)/rollout/reduce"}',
        '  %copy-start.2 = f32[4] copy(%p)',
        "}"])
    events = [("command_buffer_9", 0, 3_000_000, "loop_add_fusion_3"),
              ("command_buffer_9", 3_000_000, 1_000_000, "input_reduce_fusion_7"),
              ("command_buffer_9", 4_000_000, 500_000, "sm90_xmma_gemm_f32f32_tf32f32_f32_nn"),
              ("input_reduce_fusion.7", 5_000_000, 2_000_000, "input_reduce_fusion_7"),  # after 0.5 ms idle
              ("command_buffer_9", 6_000_000, 100_000, "loop_add_fusion_3"),  # inside the one before: no idle
              ("command_buffer_4", 7_000_000, 250_000, "memcpy32_post"),
              ("command_buffer_4", 7_500_000, 100_000, "memcpy32_post")]  # after 0.25 ms idle
    monkeypatch.setattr(trace_summary, "device_events", lambda _: events)
    out = trace_summary.summarize("unused", hlo)
    # the GEMM (no instruction of its own) takes the scope of most of its buffer's named time; a buffer with no
    # named kernel stays "other"
    # idle time counts for the scope whose kernel ends the gap, measured from the latest end before it
    assert out["scopes"]["updates"] == {"ms": 3.6, "events": 3, "idle_before_ms": 0.0}
    assert out["scopes"]["rollout"] == {"ms": 3.0, "events": 2, "idle_before_ms": 0.5}
    assert out["scopes"]["other"] == {"ms": 0.35, "events": 2, "idle_before_ms": 0.25}
    assert {t["op"]: t["scope"] for t in out["top"]}["loop_add_fusion_3"] == "updates"


def test_every_timed_arm_of_the_gpu_jobs_parses_and_times_the_run_it_is_named_after():
    """Each bench_train line of scripts/gpu_combo.sh's speed() and profiles() parses (a flag bench_train lacks
    would end that arm on the GPU, after its compile), and an arm named after one of gpu_td3_ab.sh's trained
    arms times that arm's config: the same envs, steps and TD3 settings, bar what only a run of its own sets."""
    import os
    import re
    import shlex

    from cli_scripts import script

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    text = open(os.path.join(root, "scripts", "gpu_combo.sh")).read().replace("\\\n", " ")
    speed = re.search(r'^speed\(\) \{\n\s+local B="python -m mjx_assist.studies.bench_train ([^"]*)"', text, re.M)
    legacy = re.search(r'^\s+local O="([^"]*)" U="([^"]*)"', text[speed.end():], re.M)  # the 2026-12-21 preset
    prof = re.search(r'^profiles\(\) \{\n\s+local B="python -m mjx_assist.studies.bench_train ([^"]*)"\n'
                     r'\s+local W="([^"]*)"', text, re.M)
    drop_out = lambda flags: re.sub(r"--(out|profile) \S+", "", flags)
    arms = []
    for base, body in ((speed.group(1), text[speed.end():text.index("\n}\n", speed.end())]),
                       (prof.group(1), text[prof.end():text.index("\n}\n", prof.end())])):
        for name, flags in re.findall(r'^\s+(\w+)\) (?:XLA_FLAGS="[^"]*" |\w+=\S+ )?\$B (.*?) >', body, re.M):
            flags = drop_out(flags.replace("$W", prof.group(2)).replace("$O", legacy.group(1))
                             .replace("$U", legacy.group(2)))
            arms.append((name, shlex.split(drop_out(base)) + shlex.split(flags)))
    assert {"wide64", "wide64b8k", "wide64b16k", "wide64b16kstack", "wide64b16kbfc", "ppo"} <= {n for n, _ in arms}
    ab = open(os.path.join(root, "scripts", "gpu_td3_ab.sh")).read()
    p_ = re.search(r'^P="([^"]*)"', ab, re.M).group(1)
    j = re.search(r'^J="([^"]*)"', ab, re.M).group(1).replace("$P", p_)
    trained = {n: f.replace("$J", j).replace("$P", p_).split()
               for n, f in re.findall(r'^\s+\[(\w+)\]="([^"]*)"', ab, re.M)}
    train_cli, compared = script("train"), []
    for name, argv in arms:
        args, td3 = bench_train.parse(argv)
        if name not in trained:
            continue
        cfg = bench_train.timed_config(args.robot, args.method[0], args.preset, args.num_envs[0], args.steps_per_env,
                                       args.epochs, None, args.impl[0], args.num_seeds, td3,
                                       args.warp_deterministic, args.warp_graph)
        want = train_cli.parse([*trained[name], "--run-dir", "/tmp/x"])[0]
        assert cfg.td3 == want.td3 and cfg.env == want.env and cfg.method == want.method, name
        assert (cfg.run.num_envs, cfg.run.steps_per_env, cfg.run.num_seeds) == (
            want.run.num_envs, want.run.steps_per_env, want.run.num_seeds), name
        compared.append(name)
    assert {"wide64", "wide64b8k", "wide64b16k", "wide64b16kstack", "b4k", "wide128", "ltd3adv",
            "wide64fuse", "ltd3advw64fuse"} <= set(compared)
    # a fused arm times its unfused twin's run with both agents' updates in one program, nothing else changed
    parsed = {n: bench_train.parse(a) for n, a in arms}
    for fused in ("wide64fuse", "wide64e8kfuse", "wide64e16kfuse"):
        (a, td3), (b, td3_b) = parsed[fused], parsed[fused.removesuffix("fuse")]
        assert td3 == {**td3_b, "fused_agents": True}, fused
        assert (a.num_envs, a.steps_per_env, a.method) == (b.num_envs, b.steps_per_env, b.method), fused
