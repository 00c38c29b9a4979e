#!/usr/bin/env bash
# One lease for two jobs: the Jaco protocol (issue 20) and the Warp-vs-JAX env benchmark (issue 22, SPECS below,
# about 4 min). By default the benchmark runs between the protocol's training and its evaluation: the runs'
# checkpoints and the benchmark come back first, and the evaluation can be redone on CPU from the checkpoints.
# FIRST=bench runs the benchmark before everything (a short lease: its bounded minutes first, then what
# training finishes in the rest; a run cut off is trained again by a later lease).
# Copy the job files and this one to .whl/ (the code to benchmark in .whl/warpcode; scripts/gpu_prepare.sh does
# both and checks the size) and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_combo.sh 5   (then the calls gpu_impl_bench.sh names: .wp/w1 .. .wp/w4)
# JOB=td3ab: issue 23's TD3 A/B (gpu_td3_ab.sh) instead of training the protocol's runs, then the benchmark,
# then the protocol on its TD3-TD3 and TD3-LTD3 rows, which the A/B's preset and ltd3 arms are (carry the
# partners' policies in .whl/runs/: docs/robustness.md says where git keeps them), with only the per-pairing
# half of the evaluation benchmark.
# JOB=td3rows: the TD3 rows in the preset that A/B chose (one update per 8 transitions): new TD3-TD3 partners and
# TD3-LTD3 trained side by side, the A/B's ratio8 arm reused as the TD3-TD3 caregivers (carry pol-ratio8.tgz in
# .whl/runs/) and PPO-LPPO-adv's committed policies, all three rows evaluated against the new partners; beside
# the training, issue 22's 10^7-step soak of every robot on MuJoCo Warp (fault counts only: its wall time,
# shared with the training, is no claim); then the Warp-vs-JAX env benchmark of Jaco (up to 65 536 envs),
# training steps/s (PPO-LPPO-adv on both backends, the new TD3 preset on JAX) and the other robots' env
# benchmark at 16 384 envs.
# JOB=benchonly: training speed alone: TD3-TD3 and PPO-LPPO-adv at 3 seeds on JAX, then TD3-TD3's b4k setting.
# JOB=warponly: the shortest lease: the Warp arm alone (train, eval.py), then TD3's and PPO's training speed.
# JOB=advonly: a short lease's share of advrow: TD3-LTD3-adv alone (the ltd3adv arm of gpu_td3_ab.sh, its
# eval.py), then the Warp arm (NO_PPOWARP=1: not), then TD3's and PPO's training speed alone.
# JOB=advrow: the lease after the policies of 2026-12-21 were lost with their machine (TD3 policies now fit
# in git: the actor and posterior only). TD3-LTD3-adv (issue 23's last row, 6 M, 3 seeds) and five new TD3-TD3
# partners trained side by side (the protocol's runs); when the partners are done, issue 22's ppowarp arm
# (PPO-LPPO-adv, 3 seeds, 6 M, MuJoCo Warp) takes their place on the GPU; then the protocol on PPO-LPPO-adv
# (committed policies) and TD3-LTD3-adv against the partners, eval.py on the new row, on the Warp arm and on
# the JAX run of PPO-LPPO-adv (the Warp arm's same-card counterpart), then TD3's training speed alone, then
# Baxter's 10^7-step soak on both backends.
# METHODS=td3-ltd3-adv NO_PPOWARP=1 JOB=advrow: what 2026-12-22's lease left (TD3-LTD3-adv stopped at 3.6 M):
# TD3-LTD3-adv alone, then its protocol row against the committed partners, then the same later stages.
R=/tmp/res; mkdir -p $R; log() { echo "$(date +%T) $*" >> $R/queue.log; }
# the soaks beside the training run from their own snapshot of the code (warpcode, HEAD when prepared)
# training speed alone on the GPU, 3 seeds each, from the current dir and PYTHONPATH: td3ppo (the fast preset's
# TD3-TD3 and PPO-LPPO-adv, issue 23's same-card pair), b4k (TD3-TD3 with 4x the batch in 1/4 of the updates), ltd3adv
# SPEED_EXTRA: more bench_train flags for every arm of speed() (--no-deterministic-ops: the programs timed before
# 2026-12-25)
speed() {
  local B="python -m mjx_assist.studies.bench_train --robot jaco --num-seeds 3 --repeats 2 --epochs 2 --out $R/bench_train.jsonl"
  B="$B ${SPEED_EXTRA:-}"
  # the arms made before 2026-12-25 time what they timed then: O, the fast preset's TD3 layout of 2026-12-21 to
  # then (1 024 envs x 8 steps, 1 024 updates of batch 1 024), U its unfused updates (the fast preset fuses now)
  local O="--num-envs 1024 --steps-per-env 8 --batch-size 1024 --update-ratio 0.125" U="--no-fused-agents"
  for part; do
    case $part in
      td3ppo) $B --method td3-td3 ppo-lppo-adv > $R/bench_train_td3.log 2>&1 ;;
      b4k) $B $O $U --method td3-td3 --batch-size 4096 --update-ratio 0.03125 > $R/bench_train_b4k.log 2>&1 ;;
      ltd3adv) $B --method td3-ltd3-adv > $R/bench_train_ltd3adv.log 2>&1 ;;
      # the 2026-12-21 preset's TD3-LTD3-adv with both agents' updates in one program (td3.fused_agents; 1 024 updates)
      ltd3advfuse) $B $O --method td3-ltd3-adv --fused-agents > $R/bench_train_ltd3advfuse.log 2>&1 ;;
      # the 2026-12-21 preset's TD3-TD3 with the loops and branches of the update scan as CUDA graphs too, and with no CUDA
      # graphs at all: do its 1 024 small sequential updates per epoch pay for launches and host syncs?
      cmdbuf) XLA_FLAGS="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL" $B $O $U --method td3-td3 > $R/bench_train_cmdbuf.log 2>&1 ;;
      nocmdbuf) XLA_FLAGS="--xla_gpu_enable_command_buffer=" $B $O $U --method td3-td3 > $R/bench_train_nocmdbuf.log 2>&1 ;;
      # b4k's updates with 4x the envs in 1/4 the steps per epoch (the same transitions): a wider env batch
      wide) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125 \
        > $R/bench_train_wide.log 2>&1 ;;
      # wide with half and a quarter of its updates (gpu_td3_ab.sh's wide64 and wide128 arms)
      wide64) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 \
        > $R/bench_train_wide64.log 2>&1 ;;
      wide128) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.0078125 \
        > $R/bench_train_wide128.log 2>&1 ;;
      # wide64's 64 draws per transition in half and a quarter of its updates at 2x and 4x the batch, the
      # targets as fast per epoch (gpu_td3_ab.sh's wide64b8k and wide64b16k): does an update's cost grow slower
      # than its batch?
      wide64b8k) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 8192 --update-ratio 0.0078125 \
        --polyak 0.99 > $R/bench_train_wide64b8k.log 2>&1 ;;
      wide64b16k) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 16384 --update-ratio 0.00390625 \
        --polyak 0.98 > $R/bench_train_wide64b16k.log 2>&1 ;;
      # wide64 from 8 192 envs x 1 step per epoch (the same transitions and updates; gpu_td3_ab.sh's wide64e8k)
      wide64e8k) $B $U --method td3-td3 --num-envs 8192 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 \
        > $R/bench_train_wide64e8k.log 2>&1 ;;
      # wide64e8k's draws per transition from 16 384 envs x 1 step (twice the transitions and updates per epoch):
      # the rollout's idle per step (kernel gaps) spread over twice the envs again
      wide64e16k) $B $U --method td3-td3 --num-envs 16384 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 \
        > $R/bench_train_wide64e16k.log 2>&1 ;;
      wide64e16kfuse) $B --method td3-td3 --num-envs 16384 --steps-per-env 1 --batch-size 4096 \
        --update-ratio 0.015625 --fused-agents > $R/bench_train_wide64e16kfuse.log 2>&1 ;;
      # TD3-LTD3-adv as gpu_td3_ab.sh trains it in wide64e8kfuse's settings (its actor's average included),
      # beside PPO-LPPO-adv, and PPO-PPO (TD3-TD3's own PPO row)
      ltd3adve8kfuse) $B --method td3-ltd3-adv --num-envs 8192 --steps-per-env 1 --batch-size 4096 \
        --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 > $R/bench_train_ltd3adve8kfuse.log 2>&1 ;;
      ppoppo) $B --method ppo-ppo > $R/bench_train_ppoppo.log 2>&1 ;;
      # wide64 and wide64e8k with both agents' updates fused into one program (td3.fused_agents)
      wide64fuse) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 \
        --fused-agents > $R/bench_train_wide64fuse.log 2>&1 ;;
      wide64e8kfuse) $B --method td3-td3 --num-envs 8192 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 \
        --fused-agents > $R/bench_train_wide64e8kfuse.log 2>&1 ;;
      # wide64fuse with every bias gradient a matrix product (td3.gemm_bias_grads): the update's column reductions
      # over the batch were a third of its kernel time in wide64's profiles
      wide64fusegemm) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 \
        --fused-agents --gemm-bias-grads > $R/bench_train_wide64fusegemm.log 2>&1 ;;
      # JOB=next14's trained arms (gpu_td3_ab.sh): 96 and 80 fused updates per epoch, TD3-LTD3-adv in wide64's layout
      wide96fuse) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.01171875 \
        --fused-agents > $R/bench_train_wide96fuse.log 2>&1 ;;
      wide80fuse) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.009765625 \
        --fused-agents > $R/bench_train_wide80fuse.log 2>&1 ;;
      ltd3advw64fuse) $B --method td3-ltd3-adv --num-envs 4096 --steps-per-env 2 --batch-size 4096 \
        --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 > $R/bench_train_ltd3advw64fuse.log 2>&1 ;;
      # JOB=next15: the rows' PPO pairs and wide64fuse's layout for each TD3 row (its arms with td3.predraw, the
      # epoch's draws for its updates made before the update loop, went with the switch: 0.1-0.4 % off an epoch)
      ppolppo) $B --method ppo-lppo > $R/bench_train_ppolppo.log 2>&1 ;;
      # wide64fuse with the update scan's loop and branches in CUDA graphs too, and with no CUDA graphs: in its
      # profile (docs/bench/h100_profile_predraw_20261224) a kernel taken out saved 2.9 us of the 7.4 us that the
      # updates wait per kernel, so most of their wait may be per loop step (a graph's launch or update)
      wide64fusecmd) XLA_FLAGS="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL" $B --method td3-td3 \
        --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents \
        > $R/bench_train_wide64fusecmd.log 2>&1 ;;
      wide64fusenocmd) XLA_FLAGS="--xla_gpu_enable_command_buffer=" $B --method td3-td3 --num-envs 4096 \
        --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents > $R/bench_train_wide64fusenocmd.log 2>&1 ;;
      ltd3w64fuse) $B --method td3-ltd3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 \
        --fused-agents --average-polyak 0.9984 > $R/bench_train_ltd3w64fuse.log 2>&1 ;;
      # (next16's ltd3advpack and ltd3pack arms timed td3.packed_info, dropped after them: docs/benchmarks.md)
      ltd3) $B --method td3-ltd3 > $R/bench_train_ltd3.log 2>&1 ;;
      # wide64 and wide64b16k with the twin critics stacked (td3.stacked_critics): fewer matrix products per update
      wide64stack) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 \
        --stacked-critics > $R/bench_train_wide64stack.log 2>&1 ;;
      wide64b16kstack) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 16384 \
        --update-ratio 0.00390625 --polyak 0.98 --stacked-critics > $R/bench_train_wide64b16kstack.log 2>&1 ;;
      # wide64b16k with the networks computing in bfloat16: at 4x the batch an update is no longer bound by its
      # launches, and its activations' memory traffic (a third of an update at batch 4 096) may then count
      wide64b16kbfc) $B $U --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 16384 \
        --update-ratio 0.00390625 --polyak 0.98 --compute-dtype bfloat16 > $R/bench_train_wide64b16kbfc.log 2>&1 ;;
      ppo) $B --method ppo-lppo-adv > $R/bench_train_ppo.log 2>&1 ;;
      td3) $B --method td3-td3 > $R/bench_train_td3only.log 2>&1 ;;
      # `wide` (4 096 x 2, 256 updates of batch 4 096: learned 3 of 3 seeds unfused) with fused updates
      widefuse) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125 \
        --fused-agents > $R/bench_train_widefuse.log 2>&1 ;;
      # widefuse with its bias gradients as matrix products: XLA's deterministic column reductions may cost more
      # than the autotuned ones that wide64fusegemm was timed against (0.5 % then)
      # TD3-LTD3-adv in widefuse's layout: the method the issue's target names beside PPO-LPPO-adv
      ltd3advwidefuse) $B --method td3-ltd3-adv --num-envs 4096 --steps-per-env 2 --batch-size 4096 \
        --update-ratio 0.03125 --fused-agents > $R/bench_train_ltd3advwidefuse.log 2>&1 ;;
      # widefuse with the networks computing in bfloat16 (td3.compute_dtype): at 256 updates of 4 096 with the
      # deterministic ops, does the update's memory traffic count where at 4 096 unfused it did not (next4)?
      widefusebfc) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125 \
        --fused-agents --compute-dtype bfloat16 > $R/bench_train_widefusebfc.log 2>&1 ;;
      widefusegemm) $B --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125 \
        --fused-agents --gemm-bias-grads > $R/bench_train_widefusegemm.log 2>&1 ;;
      # (the td3cc, td3cclhs, widefusecc, ltd3advcc and ltd3advcccond arms of next18-19 timed td3.concurrent_updates,
      # dropped after next19: docs/benchmarks.md)
      # TD3-LTD3-adv at 1 000 updates per epoch, a multiple of lcm(policy_delay, info_every): its information
      # steps at fixed places, no branch (td3.branchless_info), against the branch
      ltd3adv1000) $B --method td3-ltd3-adv --update-ratio 0.1220703125 > $R/bench_train_ltd3adv1000.log 2>&1 ;;
      ltd3adv1000br) $B --method td3-ltd3-adv --update-ratio 0.1220703125 --branch-info \
        > $R/bench_train_ltd3adv1000br.log 2>&1 ;;
      # PPO-LPPO-adv on MuJoCo Warp (warp-lang on PYTHONPATH), with Warp's default kernels and its deterministic ones
      ppowarp) $B --method ppo-lppo-adv --impl warp > $R/bench_train_ppowarp.log 2>&1 ;;
      ppowarpdet) $B --method ppo-lppo-adv --impl warp --warp-deterministic > $R/bench_train_ppowarpdet.log 2>&1 ;;
    esac
    log "bench_train $part rc=$?"
  done
}
# speed's parts compiled all at once, each in its own process, into one persistent cache (bench_train's
# docstring: compiling is single-threaded and the host has 16 cores), then timed one at a time as speed does,
# each loading its program from the cache: about 100 s of compile a part saved. Their compile_s is then the
# cache's load time, not a compile.
# speed_warm compiles (WARM_MEM: each process's GPU share), speed_cached compiles and then times
speed_warm() {
  export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
  local part
  for part; do
    ( mkdir -p /tmp/warm/$part && R=/tmp/warm/$part XLA_PYTHON_CLIENT_MEM_FRACTION=${WARM_MEM:-0.12} speed $part ) &
  done
  wait
  log "speed_warm: compiled $*"
}
speed_cached() {
  speed_warm "$@"
  speed "$@"
}
# where a training epoch's device time goes (bench_train --profile: rollout, replay insertion, updates), each
# part's configurations alone on the GPU, one traced epoch each (the traces stay in /tmp: tens of MB; the
# summaries go to bench_profile.jsonl)
profiles() {
  local B="python -m mjx_assist.studies.bench_train --robot jaco --num-seeds 3 --repeats 1 --epochs 1 --out $R/bench_profile.jsonl"
  local W="--method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --no-fused-agents" T=${TRACE:-/tmp/trace}
  for part; do
    case $part in
      td3ppo) $B --method td3-td3 ppo-lppo-adv --profile $T/td3ppo > $R/bench_profile_td3ppo.log 2>&1 ;;
      wide64) $B $W --profile $T/wide64 > $R/bench_profile_wide64.log 2>&1 ;;
      # the same with true float32 dot products everywhere (env and learners; JAX's default lets the GPU use
      # TF32): what the reduced precision buys in each part of the epoch
      wide64hi) JAX_DEFAULT_MATMUL_PRECISION=highest $B $W --profile $T/wide64hi > $R/bench_profile_wide64hi.log 2>&1 ;;
      # the learners' updates alone in TF32 and in bfloat16 (float32 sums): td3.matmul_precision
      wide64tf) $B $W --matmul-precision tensorfloat32 --profile $T/wide64tf > $R/bench_profile_wide64tf.log 2>&1 ;;
      wide64bf) $B $W --matmul-precision bf16 --profile $T/wide64bf > $R/bench_profile_wide64bf.log 2>&1 ;;
      ppo) $B --method ppo-lppo-adv --profile $T/ppo > $R/bench_profile_ppo.log 2>&1 ;;
      # mixed precision: the networks compute in bfloat16 (activations too), parameters and losses float32
      wide64bfc) $B $W --compute-dtype bfloat16 --profile $T/wide64bfc > $R/bench_profile_wide64bfc.log 2>&1 ;;
      # the update scan with its branch on the update count (td3.branchless_delay false; the default has none)
      wide64br) $B $W --branch-delay --profile $T/wide64br > $R/bench_profile_wide64br.log 2>&1 ;;
      # on MuJoCo Warp (needs warp-lang on PYTHONPATH): which kernels, and how much idle, in its epochs
      wide64warp) $B $W --impl warp --profile $T/wide64warp > $R/bench_profile_wide64warp.log 2>&1 ;;
      ppowarp) $B --method ppo-lppo-adv --impl warp --profile $T/ppowarp > $R/bench_profile_ppowarp.log 2>&1 ;;
      # wide64 on Warp with Warp's run-to-run deterministic kernels (env.warp_deterministic)
      wide64warpdet) $B $W --impl warp --warp-deterministic --profile $T/wide64warpdet \
        > $R/bench_profile_wide64warpdet.log 2>&1 ;;
      # the twin critics stacked (td3.stacked_critics): does the GPU program run fewer kernels, and is it idle less?
      wide64stack) $B $W --stacked-critics --profile $T/wide64stack > $R/bench_profile_wide64stack.log 2>&1 ;;
      # both agents' updates in one program (td3.fused_agents): half the update kernels, and less idle?
      wide64fuse) $B $W --fused-agents --profile $T/wide64fuse > $R/bench_profile_wide64fuse.log 2>&1 ;;
      # TD3-LTD3-adv's fused update (its twin with td3.predraw went with the switch)
      ltd3advw64fuse) $B --method td3-ltd3-adv --num-envs 4096 --steps-per-env 2 --batch-size 4096 \
        --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --profile $T/ltd3advw64fuse \
        > $R/bench_profile_ltd3advw64fuse.log 2>&1 ;;
      # the update scan unrolled 4 steps per loop iteration (td3.update_unroll): fewer host round trips
      wide64u4) $B $W --update-unroll 4 --profile $T/wide64u4 > $R/bench_profile_wide64u4.log 2>&1 ;;
      wide64warpu4) $B $W --impl warp --update-unroll 4 --profile $T/wide64warpu4 \
        > $R/bench_profile_wide64warpu4.log 2>&1 ;;
    esac
    log "bench_train --profile $part rc=$?"
  done
}
# profiles' parts compiled all at once, each in its own process, into one persistent cache (as speed_cached),
# then profiled one at a time with nothing else on the GPU
# the arms' programs into the persistent cache: each arm's profile run once in the background, side by side
profiles_warm() {
  export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
  local part
  for part; do
    ( mkdir -p /tmp/warm/$part && R=/tmp/warm/$part TRACE=/tmp/warmtrace XLA_PYTHON_CLIENT_MEM_FRACTION=0.1 profiles $part ) &
  done
}
profiles_cached() {
  profiles_warm "$@"
  wait  # and whatever else the caller started beside the compiles
  log "profiles_cached: compiled $*"
  profiles "$@"
}
# the next5/next6 jobs' start: ROOT (the checkout, which gpu_td3_ab.sh copies), the code snapshot in /tmp/wcode
# as the current dir, warp-lang on PYTHONPATH (gpu_warp.sh waits for its parts), one persistent compile cache
warp_studies_setup() {
  ROOT=$PWD
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  nvidia-smi > $R/nvidia-smi.txt 2>&1
  . /tmp/whl/gpu_warp.sh
  cd /tmp/wcode
  export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1
  export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
}
# issue 22: Baxter's 10^7-step soak on both backends (are its deep contacts Warp's or the scene's: the soak names
# their geom pairs); run where warp-lang is on PYTHONPATH (gpu_warp.sh)
soak_baxter() {
  for impl in warp jax; do
    python -m mjx_assist.studies.soak --impl $impl --robot baxter --steps 10000000 --batch 8192 \
      --out $R/soak.jsonl > $R/soak_$impl.log 2>&1; log "soak $impl rc=$?"
  done
}
case "${JOB:-}" in td3rows) rm -rf /tmp/scode && cp -r /tmp/whl/warpcode /tmp/scode ;; esac
# MJX-JAX studies alone: the code snapshot in /tmp/wcode as the current dir, no warp-lang
jax_studies_setup() {
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1
  nvidia-smi > $R/nvidia-smi.txt 2>&1
}
if [ "${JOB:-}" = benchonly ]; then
  jax_studies_setup
  export XLA_PYTHON_CLIENT_MEM_FRACTION=0.8
  speed td3ppo b4k
  touch $R/DONE
  exit 0
fi
if [ "${JOB:-}" = warponly ]; then
  PPOWARP_MEM=0.8 bash /tmp/whl/gpu_ppowarp.sh
  cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.6
  speed td3ppo
  touch $R/DONE
  exit 0
fi
if [ "${JOB:-}" = advonly ]; then
  ARMS=ltd3adv AB_MEM=0.75 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh
  cd /tmp/code && export PYTHONPATH=/tmp/site:/tmp/code PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.4
  [ -n "${NO_PPOWARP:-}" ] || PPOWARP_MEM=0.5 bash /tmp/whl/gpu_ppowarp.sh
  speed td3ppo b4k
  touch $R/DONE
  exit 0
fi
# JOB=table: issue 20's Jaco table with all six methods against the committed partners, twice: the TD3 rows
# with their online actors (the paper's, first) and with their averaged actors (--actor average). The committed policies
# (docs/bench/protocol/jaco/policies/: PPO-LPPO-adv, the partners, TD3-LTD3 and TD3-LTD3-adv of JOB=avgab, which
# kept the average) are restored as done runs; runs 0, 1 and 3 of the plan (PPO-PPO, PPO-LPPO: 3 x 6 M;
# TD3-TD3 with the average: 3 x 2 M) train side by side; the protocol evaluates all six rows with the online
# actors (protocol_online/), then again with the averaged ones (protocol/, the PPO cells from the cache); eval.py and
# studies.snapshots of the new TD3-TD3 row (both actors) run on the CPU afterwards, from its returned policies.
# Then issue 23's training speed of b4k (4x the batch in 1/4 of the updates) beside the preset's and PPO's, the
# preset's under XLA flags with more CUDA graphs and with none, b4k with 4x the envs per epoch; last, the b4k arm
# trained alone and evaluated (does it learn as the preset does, at what wall time).
# Since 2026-12-22 all seven runs are committed (the three of that day's lease too), so the training stage
# finds them done and the lease goes to the protocol with its z audits and diversity (about 4 GPU-minutes),
# the speed parts and b4k. The checkout then leaves no room for the mujoco wheel in call 1: gpu_prepare.sh
# stages it in .whl0, carried by a call 0 (`cp -r .whl0 /tmp/whl0`) just before call 1.
if [ "${JOB:-}" = table ]; then
  SIX="ppo-ppo ppo-lppo ppo-lppo-adv td3-td3 td3-ltd3 td3-ltd3-adv"
  METHODS="$SIX" RUNS="0 1 3" EXTRA="--actor average" EVAL=0 NO_DONE=1 bash /tmp/whl/gpu_protocol_jaco.sh
  ( cd /tmp/code && export PYTHONPATH=/tmp/site:/tmp/code PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.75
    P="python -m mjx_assist.protocol --robots jaco --methods $SIX --seeds 3 --partners 5 --run-root /tmp/runs"
    # the paper's actors first (the -avg runs serve it with their online actors), then the averaged ones,
    # whose PPO cells come from the first pass's cache
    T1=$SECONDS; $P --out $R/protocol_online > $R/protocol_online.log 2>&1; log "protocol online rc=$? in $((SECONDS - T1)) s"
    mkdir -p $R/protocol/evals && cp -r $R/protocol_online/evals/. $R/protocol/evals/
    T1=$SECONDS; $P --actor average --out $R/protocol > $R/protocol.log 2>&1; log "protocol average rc=$? in $((SECONDS - T1)) s" )
  # the speed parts (a few minutes) before the b4k arm's training (3 x 2 M): a lease cut short loses the last
  ( rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
    cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.8
    speed td3ppo b4k cmdbuf wide nocmdbuf )
  rm -f $R/TRAINED  # gpu_td3_ab.sh's own marker
  ARMS=b4k AB_MEM=0.75 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh
  touch $R/DONE
  exit 0
fi
# JOB=next: the lease after 2026-12-22's. Issue 23's wall-time target first: TD3-TD3 with 4 096 envs x 2 steps
# per epoch and batch 4 096 at ~128, 64 and 32 draws per transition (gpu_td3_ab.sh's wide, wide64, wide128),
# 3 seeds x 2 M each, and TD3-LTD3 with a stronger information step (ltd3info: are its styles more diverse?),
# side by side, each evaluated by eval.py (diversity: on the CPU, eval.py --diversity, from the returned
# policies); beside them Baxter's 10^7-step soak on both
# backends (issue 22; not a speed figure). Then the same-card training speed of those three and of the
# preset and PPO-LPPO-adv, compiled at once (speed_cached). (It then ran JOB=warp22, dropped in aecc373.)
# warp-lang: calls 2-5 carry .wp/w1 .. .wp/w4 right after call 1 (gpu_warp.sh waits 3 minutes for them).
if [ "${JOB:-}" = next ]; then
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  nvidia-smi > $R/nvidia-smi.txt 2>&1
  ( . /tmp/whl/gpu_warp.sh; cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode \
      PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.15; soak_baxter ) &
  ARMS="wide wide64 wide128 ltd3info" AB_MEM=0.75 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh
  wait  # the soak
  ( cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.8
    speed_cached td3ppo wide wide64 wide128 )
  touch $R/DONE
  exit 0
fi
# JOB=next7: what issues 22 and 23 still lack after next6 (which found Warp's deterministic kernels unusable and the
# update scan's unroll without effect), most decisive first:
# (A) issue 22's 300k target: Jaco's faithful scene on Warp past 32 768 envs (65 536, 131 072; Warp's lead grew
#     with the batch up to there), 32 768 again as the same-card baseline, and MJX-JAX at 65 536 (~3 min);
#     then why Warp's deterministic kernels went non-finite: Warp checks their per-thread record buffers for
#     overflow only outside a CUDA graph capture, and MJX runs MuJoCo Warp captured. warp_profile at 8 192 envs
#     steps Warp uncaptured first, and its JAX layers here launch kernel by kernel ("none"), so an overflow
#     is raised there, naming its kernel (~1 min);
# (B) issue 23: the training speed of wide64 at 2x and 4x the batch in 1/2 and 1/4 of the updates (the same draws
#     per transition) beside wide64 and PPO-LPPO-adv on the same card, and wide64 and wide64b16k with the twin
#     critics stacked (td3.stacked_critics), and wide64b16k in bfloat16 (td3.compute_dtype), compiled at once,
#     timed alone (~6 min);
# (C) wide64b8k and wide128tau (wide128's 32 draws per transition, its targets as fast per epoch as wide64's)
#     trained (3 seeds x 2 M) and evaluated by eval.py, side by side (~5 min); wide64b16k was trained by
#     JOB=short7 on 2026-12-24 (-27.6: it learned as wide128 did); stacking the critics changes no update
#     (tests/test_td3.py), so wide64b16kstack is timed in (B), not trained;
# (D) ltd3info (TD3-LTD3 at the reference code's information-step pace) trained whole, 3 seeds x 2 M, and
#     evaluated with its styles' diversity (~5 min; next's run of it was stopped at 418 k).
# A short lease loses (D), then (C); PARTS="B A C D" (any order of A-D) puts the training speed first; C_ARMS
# trains fewer of (C)'s arms (side by side, each arm then trains faster).
next7_A() {
  BE="python -m mjx_assist.studies.bench --robot jaco --steps 25 --repeats 2 --out $R/bench_big.jsonl"
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.85 $BE --impl warp --batch 32768 65536 131072 > $R/bench_big_warp.log 2>&1
  log "bench warp big rc=$?"
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.85 $BE --impl jax --batch 65536 > $R/bench_big_jax.log 2>&1
  log "bench jax big rc=$?"
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 python -m mjx_assist.studies.warp_profile --robot jaco --batch 8192 \
    --warp-deterministic --warp-graph none --out $R/warp_profile_det_none.jsonl > $R/warp_profile_det_none.log 2>&1
  log "warp_profile deterministic none rc=$?"
}
next7_B() {
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 speed_cached ppo wide64 wide64b8k wide64b16k wide64stack wide64b16kstack \
      wide64b16kbfc )
}
next7_C() {
  rm -f $R/TRAINED
  ( cd $ROOT && ARMS="${C_ARMS:-wide64b8k wide128tau}" AB_MEM=0.8 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
}
next7_D() {
  rm -f $R/TRAINED
  ( cd $ROOT && ARMS=ltd3info AB_MEM=0.8 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
}
# JOB=next8: what issues 22 and 23 still lack after next7 (2026-12-24), most decisive first:
# (A) issue 22: warp_profile at 32 768 and 65 536 envs with its layer 1 fixed (each timed call from the resets;
#     until 2026-12-24 it timed contact-free states), with the kernels of each layer (--device-trace): what
#     Warp's physics costs with the env's contacts, alone and through JAX (~4 min);
# (B) issue 23: where wide64's epoch goes with and without stacked critics, and with both agents' updates fused
#     (bench_train --profile, compiled at once, profiled alone): next7 timed the first two equal; does either
#     program run fewer kernels, and idle less (~4 min)?
# (C) issue 23: ltd3info (next7's part D, which the device time cut off) trained and evaluated (~6 min).
# (D) the Warp env at 32 768 envs, HEAD's code against another commit's (.whl/basecode: gpu_prepare.sh with
#     BASE_COMMIT), alternating processes, two rounds (~3 min on a fresh machine). 2026-12-24 timed 0631d95 (the
#     servo's inertia blocks gathered from M) against 35693c7 (the dense matrix by a scatter): no faster, reverted.
# PARTS: which, in which order (default "A B C"; D only with BASE_COMMIT).
next8_A() {
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.85 python -m mjx_assist.studies.warp_profile --robot jaco --batch 32768 65536 \
    --device-trace /tmp/trace/warp_profile --out $R/warp_profile.jsonl > $R/warp_profile.log 2>&1
  log "warp_profile rc=$?"
}
next8_B() {
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 profiles_cached wide64 wide64stack wide64fuse )
}
next8_D() {
  [ -d /tmp/whl/basecode ] || { log "next8 D: no .whl/basecode (gpu_prepare.sh with BASE_COMMIT)"; return; }
  rm -rf /tmp/bcode && cp -r /tmp/whl/basecode /tmp/bcode
  local be="python -m mjx_assist.studies.bench --robot jaco --impl warp --batch 32768 --steps 25 --repeats 3"
  for round in 1 2; do
    ( cd /tmp/bcode && PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/bcode XLA_PYTHON_CLIENT_MEM_FRACTION=0.85 \
      $be --out $R/bench_base.jsonl > $R/bench_base_$round.log 2>&1 )
    log "bench base code round $round rc=$?"
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.85 $be --out $R/bench_head.jsonl > $R/bench_head_$round.log 2>&1
    log "bench head code round $round rc=$?"
  done
}
# JOB=next9: next8's parts and issue 23's cheapest remaining lever, most decisive first (PARTS, default "E F A B";
# all of them take about 25 min, past one lease once the machine's start is paid):
# (E) issue 23: PPO-LPPO-adv, wide64 and wide64e8k (wide64's transitions from 8 192 envs x 1 step per epoch)
#     compiled at once, then timed one after another on one card (~4 min): does the wider env batch bring
#     wide64 to PPO's wall time (next7: 1.14x)? And both agents' updates fused (wide64fuse, wide64e8kfuse,
#     and TD3-LTD3-adv's fast preset, ltd3adv and ltd3advfuse: td3.fused_agents, the same updates)?
#     E_ARMS="ppo wide64e8k wide64e8kfuse" for a short lease (~8 min for all seven); wide64e16k and
#     wide64e16kfuse (16 384 envs x 1 step) on request, trained as F_ARMS=wide64e16k
# (F) issue 23: wide64e8k trained (3 seeds x 2 M) and evaluated (~5 min): does it learn as wide64 does (83.5)?
#     F_ARMS="wide64e8k wide64e8kfuse" trains the fused arm beside it, on the same seeds
# (A), (B), (C): next8's (warp_profile with layer 1 fixed; wide64's kernels with and without stacked critics and
#     fused updates; ltd3info), (D) next8's code A/B (BASE_COMMIT).
# JOB=next10: next9 after its part E (2026-12-24: wide64e8k fused took 1.03x PPO's wall time, unfused 1.12x on
# the same H200), the same parts with other arms and a part G, most decisive first (PARTS, default "E F G A B";
# ~30 min, so a lease may end in A or B):
# (E) PPO-LPPO-adv, wide64e8kfuse, wide64e16k and wide64e16kfuse (16 384 envs x 1 step, 256 updates per epoch:
#     the same draws per transition, half the rollout's launches per transition) compiled at once, then timed
#     one after another (~7 min): does the wider batch with fused updates come under PPO's wall time?
# (F) the paper's three TD3 rows in wide64e16kfuse's settings, trained side by side (3 seeds each: TD3-TD3 and
#     TD3-LTD3 2 M, TD3-LTD3-adv 6 M; each ~19 GB by CPU's buffer assignment, 8.3 GB state and 10.4 GB
#     temporaries) and evaluated (~12 min): do they learn at the
#     paper's level (66.6, 72.8, 77.4) as the fast preset's do (119.0, 102.4, 101.3)?
# (G) issue 22: Jaco's Warp env with 3 and 2 Newton iterations beside the shipped 4, at 32 768 and 65 536 envs,
#     one process per variant (a fourth env in one process once failed to capture Warp's graph; ~4 min): what
#     fewer iterations buy (what they cost the task: studies/variant_fidelity.py, docs/fidelity.md)
# (A), (B): next8's (warp_profile with layer 1 fixed, issue 22; the kernels of wide64, wide64stack, wide64fuse).
# E_ARMS and F_ARMS override each part's arms, as in next9. Default PARTS for next10: "E F G A B".
# JOB=next11: next10 after its parts E and F (2026-12-24, one H200: wide64e16kfuse took 1.03x PPO's wall time,
# wide64e8kfuse 1.01x; the 2 M rows from 16 384 envs did not learn, each env playing 123 steps, fewer than one
# episode), default PARTS "E F G" (~27 min):
# (E) PPO-LPPO-adv, PPO-PPO, wide64e8kfuse, wide64fuse (4 096 x 2, wide64 learned 83.5; its fused timing was
#     lost with a machine) and TD3-LTD3-adv in wide64e8kfuse's settings, compiled at once, then timed (~8 min);
# (F) the three TD3 rows from 8 192 envs x 1 step (246 steps an env at 2 M), trained and evaluated (~12 min);
# (G) next10's (its iterations_3 at 65 536 envs and iterations_2 were not reached).
# JOB=next12: next11 after its part F (2026-12-24, one H200, the first machine taken back in part E): from 8 192
# envs x 1 step the 2 M rows did not learn (TD3-TD3 -24.4, TD3-LTD3 -14.7; 246 steps an env). Default PARTS
# "F E G" (~27 min):
# (F) TD3-TD3 and TD3-LTD3 in wide64's layout, fused (wide64fuse, ltd3w64fuse, 2 M), and TD3-LTD3-adv from
#     8 192 envs (ltd3adve8kfuse, 6 M: 732 steps an env), trained side by side and evaluated (~12 min);
# (E) PPO-LPPO-adv, PPO-PPO, wide64, wide64fuse, wide64fusegemm (its bias gradients as matrix products) and
#     ltd3adve8kfuse compiled at once, then timed (~9 min);
# (G) next10's.
next10_G() {
  # one process per variant and batch: a second Warp env in a process may fail its graph capture (next16)
  local be="python -m mjx_assist.studies.bench --robot jaco --impl warp --steps 25 --repeats 3"
  for b in ${G_BATCHES:-32768 65536}; do for v in ${G_VARIANTS:-faithful iterations_3 iterations_2}; do
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.85 $be --batch $b --variant $v --out $R/bench_iterations.jsonl \
      > $R/bench_iterations_${v}_$b.log 2>&1
    log "bench warp $v $b rc=$?"
  done; done
}
next9_E() {
  local arms="ppo wide64 wide64e8k wide64fuse wide64e8kfuse ltd3adv ltd3advfuse"
  [ $JOB = next10 ] && arms="ppo wide64e8kfuse wide64e16k wide64e16kfuse"
  [ $JOB = next11 ] && arms="ppo ppoppo wide64e8kfuse wide64fuse ltd3adve8kfuse"
  [ $JOB = next12 ] && arms="ppo ppoppo wide64 wide64fuse wide64fusegemm ltd3adve8kfuse"
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 speed_cached ${E_ARMS:-$arms} )
}
next9_F() {
  local arms=wide64e8k
  local mem=0.8
  [ $JOB = next10 ] && arms="wide64e16kfuse ltd3e16kfuse ltd3adve16kfuse" mem=0.93
  [ $JOB = next11 ] && arms="wide64e8kfuse ltd3e8kfuse ltd3adve8kfuse" mem=0.93
  [ $JOB = next12 ] && arms="wide64fuse ltd3w64fuse ltd3adve8kfuse" mem=0.93
  rm -f $R/TRAINED
  ( cd $ROOT && ARMS="${F_ARMS:-$arms}" AB_MEM=$mem NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
}
# next8, next9 and next10 share their parts (next9's E and F added); each job has its default order
case "${JOB:-}" in next8|next9|next10|next11|next12)
  case $JOB in next8) default="A B C" ;; next9) default="E F A B" ;; next10) default="E F G A B" ;;
    next11) default="E F G" ;; *) default="F E G" ;; esac
  # parts A, D and G need warp-lang (calls 2-5 carry it); the others run on MJX-JAX and start at once
  case " ${PARTS:-$default} " in
    *" A "*|*" D "*|*" G "*) warp_studies_setup ;;
    *) ROOT=$PWD; jax_studies_setup
       export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0 ;;
  esac
  for part in ${PARTS:-$default}; do
    log "$JOB part $part"
    case $part in
      A) next8_A ;; B) next8_B ;; C) next7_D ;; D) next8_D ;; E) next9_E ;; F) next9_F ;; G) next10_G ;;
      *) log "$JOB: no part $part (A-G)" ;;
    esac
  done
  touch $R/DONE
  exit 0
esac
# JOB=next13: next12's parts F and E in one short lease (2026-12-24: 25 min of device time left after refused
# starts, too little for F, then E's compiles, then E's timing, then G): F's three trained arms (AB_MEM 0.5 of
# the GPU) with E's arms compiling into the persistent cache beside them (WARM_MEM each: their warm-up runs
# execute a few epochs too, which slows F's training a little; F's wall time is then not a speed figure), then
# E's arms timed one at a time on the idle GPU from the cache. MJX-JAX only (no warp-lang to carry); G is owed.
# JOB=next14: next13's shape with the arms that decide issue 23's preset: TD3-LTD3-adv (6 M) in wide64fuse's
# layout, and TD3-TD3 with 96 and 80 fused updates per epoch (next13: wide64fuse took 1.08x PPO-LPPO-adv's wall
# time; --gemm-bias-grads saved 0.5 %), trained (~15 min: the 6 M arm alone after the others end); timed beside
# PPO-LPPO-adv and PPO-PPO (~4 min); with G=1 then part G (the Warp iterations, ~8 min more: calls 2-5 carry
# warp-lang while F trains). ~22 min after the start without G.
# JOB=next15: next14's shape for what issue 23 still lacks (2026-12-24: fewer updates did not learn; 128 fused
# updates take 1.08-1.09x PPO-LPPO-adv's wall time, TD3-LTD3-adv in that layout 1.21x): two more seeds of each 2 M
# row in wide64fuse's layout, trained (~9 min); timed beside PPO-LPPO-adv and PPO-PPO, each with and without
# td3.predraw (~5 min); then TD3-LTD3-adv's profiles with and without it (~2 min; wide64fuse's were taken on
# 2026-12-24: docs/bench/h100_profile_predraw_20261224), then TD3-LTD3, PPO-LPPO and wide64fuse with and without
# CUDA graphs for its loops, compiled then (~7 min). ~25 min after the start; G=1 adds part G as in next14.
# AB_MEM 0.4 and WARM_MEM 0.08: next14's five compiling arms beside three trained ones filled 76 of the H100's 80 GB.
case "${JOB:-}" in next13|next14|next15)
  ROOT=$PWD
  jax_studies_setup
  case $JOB in
    next13) EA="ppo ppoppo wide64 wide64fuse wide64fusegemm ltd3adve8kfuse" FA="wide64fuse ltd3w64fuse ltd3adve8kfuse" ;;
    next14) EA="ppo ppoppo wide96fuse wide80fuse ltd3advw64fuse" FA="ltd3advw64fuse wide96fuse wide80fuse" ;;
    next15) EA="ppo wide64fuse ltd3advw64fuse ppoppo" FA="ltd3w64fuse2 wide64fuse2"  # its predraw arms: gone
      PA="ltd3advw64fuse" LA="ppolppo ltd3w64fuse wide64fusecmd wide64fusenocmd" ;;
  esac
  EA=${E_ARMS:-$EA}
  [ $JOB = next15 ] && : "${AB_MEM:=0.4}" "${WARM_MEM:=0.08}"
  # the compiling arms allocate on demand (no preallocation) up to WARM_MEM each: beside the trained arms' share
  # they take only what their warm-up epochs use, so an H100 (78 GB) holds them as an H200 does
  ( export XLA_PYTHON_CLIENT_PREALLOCATE=false; WARM_MEM=${WARM_MEM:-0.09} speed_warm $EA ) &
  ( cd $ROOT && ARMS="${F_ARMS:-$FA}" AB_MEM=${AB_MEM:-0.5} NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
  wait  # the compiles
  log "$JOB: timing $EA"
  ( export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 speed $EA )
  if [ $JOB = next15 ]; then  # the profiles load the timed arms' programs from the cache; LA's are compiled here
    log "$JOB: profiles ${P_ARMS:-$PA}, then timing ${L_ARMS:-$LA}"
    ( export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
      XLA_PYTHON_CLIENT_MEM_FRACTION=0.8; profiles ${P_ARMS:-$PA}; speed ${L_ARMS:-$LA} )
  fi
  if [ $JOB != next13 ] && [ "${G:-0}" = 1 ]; then
    log "$JOB part G"
    ( warp_studies_setup; next10_G )
  fi
  touch $R/DONE
  exit 0
esac
# JOB=short21 (~9 min; ran 2026-12-25 on one H100 up to its timing stage): next21 (now next22) without
# widefuse5's training, for a lease of about ten minutes: the two repeat pairs of autotuning off beside the
# compiles of PPO-LPPO-adv and widefuse with and without the scatter-free MJX (into a persistent cache, six
# processes at once), then those four arms timed alone, then the at0 arms.
if [ "${JOB:-}" = short21 ]; then
  ( jax_studies_setup
    T="python -m mjx_assist.studies.repeat_train --xla-flags=" U="--no-deterministic-ops --no-autotune"
    ( export XLA_PYTHON_CLIENT_MEM_FRACTION=0.15
      $T --out $R/repeat_train_ppo_at0.jsonl -- --robot jaco --method ppo-lppo-adv --num-seeds 3 \
        --total-steps 102400 $U > $R/repeat_ppo_at0.log 2>&1; log "repeat_train ppo-lppo-adv at0 rc=$?" ) &
    ( export XLA_PYTHON_CLIENT_MEM_FRACTION=0.15
      $T --out $R/repeat_train_ltd3adv_at0.jsonl -- --robot jaco --method td3-ltd3-adv --num-seeds 3 \
        --total-steps 40960 $U > $R/repeat_ltd3adv_at0.log 2>&1; log "repeat_train td3-ltd3-adv at0 rc=$?" ) &
    ( export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
      export XLA_PYTHON_CLIENT_MEM_FRACTION=0.14; mkdir -p /tmp/warm/p /tmp/warm/p0 /tmp/warm/w /tmp/warm/w0
      ( R=/tmp/warm/p speed ppo ) & ( R=/tmp/warm/w speed widefuse ) &
      ( export MJX_ASSIST_SCATTER_FREE=0; ( R=/tmp/warm/p0 speed ppo ) & ( R=/tmp/warm/w0 speed widefuse ) & wait ) &
      wait; log "short21 warmed ppo widefuse (sf, sf0)" ) &
    wait
    log "short21 timing"
    export XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
    mkdir -p $R/sf0 $R/at0
    for arm in ppo widefuse; do
      speed $arm; ( export MJX_ASSIST_SCATTER_FREE=0; R=$R/sf0 speed $arm )
    done
    ( R=$R/at0 SPEED_EXTRA="--no-deterministic-ops --no-autotune" speed widefuse ppo )
    log "short21 timing done" )
  touch $R/DONE
  exit 0
fi
# JOB=next22 (~20 min; next21 without its repeat pairs, which short21 ran: with the autotuner off PPO-LPPO-adv
# and TD3-LTD3-adv repeat bit for bit). Is the autotuner off (run.autotune false: 5.6 % on PPO-LPPO-adv's epoch
# where the deterministic ops cost 62 %, next20) as cheap for the TD3 layouts, so that it can be the default
# route to a repeatable seed? What do MJX's scatters cost with the deterministic ops? Does widefuse learn?
# (A) widefuse5's training (widefuse's layout, 5 seeds, base 2000; then eval.py) at 0.4 of the card, beside
#     part B's arms compiled into a persistent cache in three waves of at most four processes (0.13 each);
# (B) then each arm timed alone from the cache, most wanted first: PPO-LPPO-adv and widefuse with the
#     deterministic ops and with the autotuner off (at0/); the same two without envs/mjx_patch.py's
#     scatter-free MJX (sf0/, MJX_ASSIST_SCATTER_FREE=0; the deterministic ops); TD3-LTD3-adv in widefuse's
#     layout (ltd3advwidefuse) and TD3-TD3's fast preset (td3), each at0 and with the ops; widefuse in
#     bfloat16 (widefusebfc).
if [ "${JOB:-}" = next22 ]; then
  ( ARMS="${AB_ARMS:-widefuse5}" AB_MEM=0.4 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh ) & ab=$!
  A="--no-deterministic-ops --no-autotune"
  ( jax_studies_setup
    export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
    export XLA_PYTHON_CLIENT_MEM_FRACTION=0.13
    w() { mkdir -p /tmp/warm/$1; }
    w p; w w; w pa; w wa; w p0; w w0; w la; w l; w ta; w t; w wb
    ( R=/tmp/warm/p speed ppo ) & ( R=/tmp/warm/w speed widefuse ) &
    ( R=/tmp/warm/pa SPEED_EXTRA="$A" speed ppo ) & ( R=/tmp/warm/wa SPEED_EXTRA="$A" speed widefuse ) &
    wait; log "next22 warmed wave 1"
    ( export MJX_ASSIST_SCATTER_FREE=0; ( R=/tmp/warm/p0 speed ppo ) & ( R=/tmp/warm/w0 speed widefuse ) & wait ) &
    ( R=/tmp/warm/la SPEED_EXTRA="$A" speed ltd3advwidefuse ) & ( R=/tmp/warm/l speed ltd3advwidefuse ) &
    wait; log "next22 warmed wave 2"
    ( R=/tmp/warm/ta SPEED_EXTRA="$A" speed td3 ) & ( R=/tmp/warm/t speed td3 ) & ( R=/tmp/warm/wb speed widefusebfc ) &
    wait; log "next22 warmed wave 3" )
  wait $ab
  log "next22 timing"
  ( jax_studies_setup; export XLA_PYTHON_CLIENT_MEM_FRACTION=0.8; mkdir -p $R/sf0 $R/at0
    export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
    for arm in ppo widefuse; do speed $arm; ( R=$R/at0 SPEED_EXTRA="$A" speed $arm ); done
    ( export MJX_ASSIST_SCATTER_FREE=0; R=$R/sf0 speed ppo widefuse )
    for arm in ltd3advwidefuse td3; do ( R=$R/at0 SPEED_EXTRA="$A" speed $arm ); speed $arm; done
    speed widefusebfc
    log "next22 timing done" )
  touch $R/DONE
  exit 0
fi
# JOB=next17 (2026-12-25): two questions next16 raised, side by side on the GPU (~14 min), then part G.
# (1) Does a training run repeat its seed on the GPU? next16's protocol run of TD3-LTD3 (the config, seeds and
# kind of card of next13's ltd3w64fuse) parted from that run in epoch 1's losses at the 7th digit and ended
# elsewhere (seed 1: -31.6 against 76.6). studies/repeat_train trains one short run twice, each in a fresh
# process without a compilation cache, per XLA_FLAGS setting (none; XLA's deterministic ops; no autotuning,
# TD3-TD3 only) and compares the metrics and last policies exactly: TD3-TD3 and TD3-LTD3-adv of the fast preset
# (5 epochs, 3 seeds) and PPO-LPPO-adv (2 epochs), the three side by side at 0.14 of the GPU each.
# (2) Is wide64fuse's layout (the fast preset on 2026-12-25) less reliable than the fast preset? next16's five
# TD3-TD3 partners in it gave the table's caregivers 25-63 a partner where the preset's gave 71-99.
# gpu_td3_ab.sh's w64fuse5 and ratio8x5: five fresh seeds of TD3-TD3 at 2 M in each (base 2000), trained
# beside (1), then eval.py.
# Then PPO-LPPO-adv and TD3-LTD3-adv timed without and with the deterministic ops, each alone (~4 min), then
# part G on this card (faithful and iterations_3 at 32 768 and 65 536 envs, a process each, ~5 min; calls 2-5
# carry warp-lang). ~25 min after the start; a lease cut short loses part G first.
if [ "${JOB:-}" = next17 ]; then
  ( ARMS="${AB_ARMS:-w64fuse5 ratio8x5}" AB_MEM=0.45 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh ) &
  # the three methods' pairs side by side (each pair's two runs one after the other): ~10 min, mostly compiles
  ( jax_studies_setup; export XLA_PYTHON_CLIENT_MEM_FRACTION=0.14
    T="python -m mjx_assist.studies.repeat_train --xla-flags="
    D="--xla-flags=--xla_gpu_deterministic_ops=true"
    ( $T $D --xla-flags=--xla_gpu_autotune_level=0 --out $R/repeat_train_td3.jsonl -- --robot jaco \
        --method td3-td3 --num-seeds 3 --total-steps 40960 > $R/repeat_td3.log 2>&1
      log "repeat_train td3-td3 rc=$?" ) &
    ( $T $D --out $R/repeat_train_ltd3adv.jsonl -- --robot jaco --method td3-ltd3-adv --num-seeds 3 \
        --total-steps 40960 > $R/repeat_ltd3adv.log 2>&1; log "repeat_train td3-ltd3-adv rc=$?" ) &
    ( $T $D --out $R/repeat_train_ppo.jsonl -- --robot jaco --method ppo-lppo-adv --num-seeds 3 \
        --total-steps 102400 > $R/repeat_ppo.log 2>&1; log "repeat_train ppo-lppo-adv rc=$?" ) &
    wait )
  wait
  ( jax_studies_setup; export XLA_PYTHON_CLIENT_MEM_FRACTION=0.8
    speed ppo ltd3adv
    export XLA_FLAGS=--xla_gpu_deterministic_ops=true
    R=$R/det; mkdir -p $R; speed ppo ltd3adv )
  log "next17 part G"
  ( warp_studies_setup; G_VARIANTS=${G_VARIANTS:-faithful iterations_3} next10_G )
  touch $R/DONE
  exit 0
fi
# JOB=speed7: the last minutes of a lease: part B's training speed alone, on MJX-JAX only (no warp-lang to carry)
if [ "${JOB:-}" = speed7 ]; then
  jax_studies_setup
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 speed_cached ${SPEED_ARMS:-ppo wide64 wide64stack wide64b16kstack} )
  touch $R/DONE
  exit 0
fi
# JOB=short7: a lease of under ten minutes: one trained arm alone (C_ARMS, 3 seeds x 2 M) evaluated by eval.py,
# and beside its training the speed arms (SPEED_ARMS) compile into the cache (a tenth of the GPU each), then are
# timed alone on one card. MJX-JAX only. 2026-12-24 ran it with wide64b16k and "ppo wide64 wide64b16k" (the
# device time ended in its eval.py). Its defaults now: wide128tau, and wide64 with and without stacked critics
# beside PPO-LPPO-adv (can fewer kernels per update bring wide64 to PPO's wall time?).
if [ "${JOB:-}" = short7 ]; then
  ROOT=$PWD
  jax_studies_setup
  SHORT_ARMS=${SPEED_ARMS:-ppo wide64 wide64stack}
  ( WARM_MEM=0.1 speed_warm $SHORT_ARMS ) &
  ( cd $ROOT && ARMS=${C_ARMS:-wide128tau} AB_MEM=0.6 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
  wait  # the compiles
  ( export JAX_COMPILATION_CACHE_DIR=/tmp/jaxcache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.8 speed $SHORT_ARMS )
  touch $R/DONE
  exit 0
fi
# PARTS: which parts, in which order (a short lease: PARTS="B A C D")
if [ "${JOB:-}" = next7 ]; then
  warp_studies_setup
  for part in ${PARTS:-A B C D}; do log "next7 part $part"; next7_$part; done
  touch $R/DONE
  exit 0
fi
# JOB=next6: what decides MuJoCo Warp as the default and TD3's wall time, after next5 found that a seed does not
# repeat on Warp and that the TD3 update loop waits on the host as long as it computes, most decisive first:
# (A) studies/repeat.py on Warp with Warp's run-to-run deterministic kernels (env.warp_deterministic) and
#     without (with the divergence by step, MJX-JAX beside it), two processes run while (B)'s arms compile;
# (C) the env on Warp with and without them, 8 192 and 32 768 envs, one process each (~3 min);
# (D) warp_profile at 32 768 envs, counting the graphs Warp captures per substep (the idle's suspect), with MJX's
#     graph mode and with the two staged ones (one graph per call, JAX's buffers copied in and out) (~4 min);
# (B) wide64's epochs profiled alone, with the update scan unrolled 4 steps per iteration (td3.update_unroll) and
#     without, on both backends (~4 min);
# (E) PPO-LPPO-adv's training speed on Warp with and without the deterministic kernels (~2 min), then
#     warp_profile with them (~2 min);
# (F) the precision study that next5 lost (~3 min);
# (G) wide64 trained on Warp with the deterministic kernels (3 seeds x 2 M) and evaluated (~4 min).
# A short lease loses (G), (F), then (E); SHORT=1 (a lease of under 10 minutes) also leaves (B) out.
if [ "${JOB:-}" = next6 ]; then
  warp_studies_setup
  RP="python -m mjx_assist.studies.repeat --robot jaco --batch 8192 --steps 50 --out $R/repeat.jsonl"
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.15 $RP --impl warp --warp-deterministic > $R/repeat_det.log 2>&1
    log "repeat warp deterministic rc=$?" ) &
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.15 $RP --impl warp jax > $R/repeat.log 2>&1; log "repeat warp jax rc=$?" ) &
  ARMS6="wide64 wide64u4 wide64warp wide64warpu4"
  [ -n "${SHORT:-}" ] || profiles_warm $ARMS6
  wait
  log "next6: repeats done, compiled $ARMS6"
  BE="python -m mjx_assist.studies.bench --robot jaco --batch 8192 32768 --steps 50 --repeats 2 --impl warp"
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 $BE --out $R/bench_det.jsonl > $R/bench_warp.log 2>&1; log "bench warp rc=$?"
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 $BE --warp-deterministic --out $R/bench_det.jsonl > $R/bench_warp_det.log 2>&1
  log "bench warp deterministic rc=$?"
  WP="python -m mjx_assist.studies.warp_profile --robot jaco --batch 32768 --out $R/warp_profile.jsonl"
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 $WP --warp-graph default warp_staged warp_staged_ex > $R/warp_profile.log 2>&1
  log "warp_profile rc=$?"
  [ -n "${SHORT:-}" ] || XLA_PYTHON_CLIENT_MEM_FRACTION=0.5 profiles $ARMS6
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.5 speed ppowarp ppowarpdet
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 $WP --warp-deterministic > $R/warp_profile_det.log 2>&1
  log "warp_profile deterministic rc=$?"
  python -m mjx_assist.studies.precision --robot jaco --batch 8192 --steps 50 --precisions highest default \
    --out $R/precision.jsonl > $R/precision.log 2>&1; log "precision rc=$?"
  rm -f $R/TRAINED
  ( cd $ROOT && unset JAX_COMPILATION_CACHE_DIR && ARMS=wide64warpdet AB_MEM=0.8 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
  touch $R/DONE
  exit 0
fi
# JOB=next5: what 2026-12-23's H200 lease (next4) left, and what it raised, in the order of what decides the most:
# (A) does a seed repeat on each backend (studies/repeat.py: Warp's atomic contact slots; JAX's scatters), run
#     while (B) compiles; (B) where the epochs' time and idle go: wide64 without the update's branch (the new
#     default) and with it (--branch-delay), wide64 and PPO-LPPO-adv on MuJoCo Warp, compiled at once, profiled
#     alone (~6 min); (C) warp_profile at 32 768 envs with --device-trace: the kernels of Warp's own step, of
#     mjx.step through JAX and of the env, with each way of launching Warp's kernels from JAX (~5 min);
#     (D) wide64 trained on Warp (3 seeds x 2 M) and evaluated, while (E)'s 24 programs compile (~5 min); (E) issue 22's sweep in one process: all four robots, 1 024,
#     4 096 and 32 768 envs (16 384: next4), both backends, 25 steps a run, the programs from the cache
#     (~6 min); (F) Jaco's no_contacts variant on Warp in its own process (next4's failed as the fourth env of
#     one process; ~1 min); (G) the env at full float32 against JAX's default, alone (~3 min). A short lease
#     loses (G), (F), then (E).
if [ "${JOB:-}" = next5 ]; then
  warp_studies_setup
  ( XLA_PYTHON_CLIENT_MEM_FRACTION=0.2 python -m mjx_assist.studies.repeat --robot jaco --impl warp jax --batch 8192 \
      --steps 50 --out $R/repeat.jsonl > $R/repeat.log 2>&1; log "repeat rc=$?" ) &
  # the JAX env again with XLA's deterministic scatters, should its default not repeat
  ( XLA_FLAGS=--xla_gpu_deterministic_ops=true XLA_PYTHON_CLIENT_MEM_FRACTION=0.2 python -m mjx_assist.studies.repeat \
      --robot jaco --impl jax --batch 8192 --steps 50 --out $R/repeat.jsonl > $R/repeat_det.log 2>&1
    log "repeat deterministic ops rc=$?" ) &
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.5 profiles_cached wide64 wide64br wide64warp ppowarp
  # each way of launching Warp's kernels from JAX: MJX's default (a Warp CUDA graph), one by one, XLA's capture
  XLA_PYTHON_CLIENT_MEM_FRACTION=0.5 python -m mjx_assist.studies.warp_profile --robot jaco --batch 32768 \
    --warp-graph default none jax --device-trace /tmp/wtrace --out $R/warp_profile.jsonl > $R/warp_profile.log 2>&1
  log "warp_profile --device-trace rc=$?"
  SWEEP="--robot jaco pr2 baxter sawyer --batch 1024 4096 32768 --steps 25"
  mkdir -p /tmp/warm/sweep
  # both backends' programs, 8 compiles at a time (each takes a few GB of host memory), niced under the
  # training beside them
  ( for r in jaco pr2 baxter sawyer; do for b in 1024 4096 32768; do for i in jax warp; do echo "$r $b $i"; done
    done; done | XLA_PYTHON_CLIENT_MEM_FRACTION=0.02 xargs -P 8 -L 1 sh -c 'nice -n 10 python -m \
      mjx_assist.studies.bench --compile-only --robot $0 --batch $1 --steps 25 --impl $2 \
      > /tmp/warm/sweep/$0-$1-$2.log 2>&1' ) &
  rm -f $R/TRAINED
  ( cd $ROOT && unset JAX_COMPILATION_CACHE_DIR && ARMS=wide64warp AB_MEM=0.6 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh )
  wait; log "sweep compiled: $(grep -l compiled /tmp/warm/sweep/*.log | wc -l) of 24"
  python -m mjx_assist.studies.bench $SWEEP --impl jax warp --repeats 2 --out $R/bench_sweep.jsonl \
    > $R/bench_sweep.log 2>&1; log "sweep rc=$?"
  python -m mjx_assist.studies.bench --robot jaco --batch 32768 --steps 50 --repeats 2 --impl warp \
    --variant no_contacts --out $R/bench_variant.jsonl > $R/bench_variant.log 2>&1; log "no_contacts warp rc=$?"
  python -m mjx_assist.studies.precision --robot jaco --batch 8192 --steps 50 --precisions highest default \
    --out $R/precision.jsonl > $R/precision.log 2>&1; log "precision rc=$?"
  touch $R/DONE
  exit 0
fi
# JOB=bfonly: a short lease for issue 23's cheaper update: wide64 at JAX's default, with the updates' dot products
# in bfloat16 (td3.matmul_precision) and with the networks computing in bfloat16 (td3.compute_dtype), compiled at
# once into a cache, then profiled one at a time alone on the GPU (~4 min); then the faster of the two bf16 arms,
# if it beats wide64 by 10 %, trained (3 seeds x 2 M) and evaluated (~5 min), which a short lease loses.
# BF_PARTS: the arms to profile; NO_TRAIN=1: profiles only.
if [ "${JOB:-}" = bfonly ]; then
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  nvidia-smi > $R/nvidia-smi.txt 2>&1
  ( cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1
    XLA_PYTHON_CLIENT_MEM_FRACTION=0.6 profiles_cached ${BF_PARTS:-wide64 wide64bf wide64bfc} )
  arm=$(python3 - $R/bench_profile.jsonl <<'PY'
import json, sys
t = {}
for line in open(sys.argv[1]):
    d = json.loads(line)
    key = "wide64bfc" if d.get("td3_compute_dtype") == "bfloat16" else "wide64bf" if d.get("td3_matmul_precision") else "wide64"
    t[key] = d["s_per_epoch"]
best = min((k for k in ("wide64bf", "wide64bfc") if k in t), key=t.get, default=None)
print(best if best and "wide64" in t and t[best] < 0.9 * t["wide64"] else "")
PY
)
  log "arm to train: ${arm:-none}"
  [ -z "$arm" ] || [ -n "${NO_TRAIN:-}" ] || ARMS=$arm AB_MEM=0.75 NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh
  touch $R/DONE
  exit 0
fi
# JOB=avgab: issue 23's snapshot question (docs/results.md: one checkpoint of TD3's online actor can be far from
# the policy its training return shows): each of AVG_METHODS (default TD3-LTD3-adv, then TD3-LTD3; Jaco, 3
# seeds, the preset's evaluation point: 6 M and 2 M) trained alone with the slow average of the actor kept
# beside it (--average-polyak), its last 4 checkpoints kept (50 or 25 epochs apart), which gpu_lease.sh
# returns in two files per run; then the same-card training speed and Baxter's soak
# (speedsoak's stages). Both actors of every returned checkpoint are evaluated on the CPU afterwards
# (eval.py --actor, --step), which leaves the GPU's minutes to training.
if [ "${JOB:-}" = avgab ]; then
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.8
  nvidia-smi > $R/nvidia-smi.txt 2>&1
  for m in ${AVG_METHODS:-td3-ltd3-adv td3-ltd3}; do
    case $m in td3-ltd3-adv) steps=6000000 every=50 ;; *) steps=2000000 every=25 ;; esac
    run=/tmp/runs/jaco-$m-avg-s0x3-$steps
    mkdir -p $run && touch $run/.older  # gpu_lease.sh returns every kept checkpoint of this run
    python train.py --robot jaco --method $m --num-seeds 3 --average-polyak ${AVG:-0.9998} \
      --checkpoint-every $every --keep-checkpoints 4 --run-dir $run > $R/train_avg_$m.log 2>&1
    log "train $m avg rc=$?"
    mkdir -p $R/runs/$m-avg && cp $run/config.json $run/metrics.csv $R/runs/$m-avg/ 2>/dev/null
  done
  JOB=speedsoak bash /tmp/whl/gpu_combo.sh
  exit 0
fi
# JOB=speedsoak: a lease too short for a 6 M run: issue 23's same-card training speed, TD3-TD3's on both
# backends (issue 22), then Baxter's soak on both backends (the last stages of advrow, alone)
if [ "${JOB:-}" = speedsoak ]; then
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  cd /tmp/wcode && export PYTHONPATH=/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.8
  nvidia-smi > $R/nvidia-smi.txt 2>&1
  speed td3ppo ltd3adv b4k
  ( . /tmp/whl/gpu_warp.sh; cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode
    # issue 22: a TD3 method's training speed on both backends, one process
    python -m mjx_assist.studies.bench_train --robot jaco --method td3-td3 --impl warp jax --num-seeds 3 \
      --repeats 2 --epochs 2 --out $R/bench_train.jsonl > $R/bench_train_td3_warp.log 2>&1
    log "bench_train td3-td3 warp jax rc=$?"
    soak_baxter )
  touch $R/DONE
  exit 0
fi
if [ "${JOB:-}" = advrow ]; then
  rm -rf /tmp/wcode && cp -r /tmp/whl/warpcode /tmp/wcode
  # METHODS="ppo-lppo-adv": the partners alone (the last run of the plan), the Warp arm beside them at once
  METHODS=${METHODS:-ppo-lppo-adv td3-ltd3-adv}; last=$(echo $METHODS | wc -w)
  [ "$last" = 1 ] || wait_for="run $last rc="
  if [ -z "${NO_PPOWARP:-}" ]; then
    ( if [ -n "${wait_for:-}" ]; then
        for i in $(seq 720); do grep -q "$wait_for" $R/queue.log 2>/dev/null && break; sleep 5; done
      fi
      bash /tmp/whl/gpu_ppowarp.sh ) &
  fi
  METHODS=$METHODS BENCH=0 NO_DONE=1 bash /tmp/whl/gpu_protocol_jaco.sh
  cd /tmp/code && export PYTHONPATH=/tmp/site:/tmp/code PYTHONUNBUFFERED=1 XLA_PYTHON_CLIENT_MEM_FRACTION=0.4
  for run in jaco-td3-ltd3-adv-s0x3-6000000 jaco-ppo-lppo-adv-s0x3-6000000; do
    [ -d /tmp/runs/$run ] || continue
    # a run restored from git was evaluated when it was trained (the Warp arm's JAX counterpart: on the CPU,
    # docs/benchmarks.md), unless the Warp arm runs beside this lease's and wants it on the same card
    [ -n "${NO_PPOWARP:-}" ] && grep -qx "pol-$run" /tmp/restored.txt && continue
    mkdir -p $R/runs/$run
    python eval.py --checkpoint /tmp/runs/$run --episodes 10 --json $R/runs/$run/eval.json > $R/eval_$run.log 2>&1
    log "eval $run rc=$?"
  done
  wait  # the Warp arm, if it runs
  speed td3ppo b4k ltd3adv
  ( . /tmp/whl/gpu_warp.sh; cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode; soak_baxter )
  touch $R/DONE
  exit 0
fi
if [ "${JOB:-}" = td3rows ]; then
  ( . /tmp/whl/gpu_warp.sh; cd /tmp/scode && PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/scode PYTHONUNBUFFERED=1 \
      XLA_PYTHON_CLIENT_MEM_FRACTION=0.12 python -m mjx_assist.studies.soak --impl warp --robot all \
      --steps 10000000 --batch 8192 --out $R/soak_warp.jsonl > $R/soak.log 2>&1; log "soak warp rc=$?" ) &
  METHODS=${METHODS:-ppo-lppo-adv td3-td3 td3-ltd3} BENCH=0 NO_DONE=1 bash /tmp/whl/gpu_protocol_jaco.sh
  wait  # the soak
  # in the order of what the issues still lack, so that a lease cut short loses the least: Jaco's env speed on
  # both backends, training speed of PPO-LPPO-adv on both and of the new TD3 preset, then the other robots
  ROBOTS=jaco SPECS="jax warp:8192;warp:32768;warp:65536" ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh
  (cd /tmp/wcode && export PYTHONPATH=/tmp/site-warp:/tmp/site:/tmp/wcode PYTHONUNBUFFERED=1
   python -m mjx_assist.studies.bench_train --robot jaco --method ppo-lppo-adv --impl warp jax --epochs 2 \
     --repeats 2 --out $R/bench_train.jsonl > $R/bench_train_ppo.log 2>&1; log "bench_train ppo-lppo-adv rc=$?"
   python -m mjx_assist.studies.bench_train --robot jaco --method td3-td3 --impl jax --epochs 4 --repeats 2 \
     --out $R/bench_train.jsonl > $R/bench_train_td3.log 2>&1; log "bench_train td3-td3 rc=$?")
  ROBOTS="pr2 baxter sawyer" SPECS="jax warp:16384" ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh
  touch $R/DONE
  exit 0
fi
export SPECS=${SPECS:-jax warp:8192}
if [ "${JOB:-}" = td3ab ]; then
  NO_DONE=1 bash /tmp/whl/gpu_td3_ab.sh
  ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh
  METHODS=${METHODS:-td3-td3 td3-ltd3} BENCH_ARGS=--no-all bash /tmp/whl/gpu_protocol_jaco.sh
elif [ "${FIRST:-}" = bench ]; then
  ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh
  bash /tmp/whl/gpu_protocol_jaco.sh
else
  MID="ENV_ONLY=1 NO_DONE=1 bash /tmp/whl/gpu_impl_bench.sh" bash /tmp/whl/gpu_protocol_jaco.sh
fi
