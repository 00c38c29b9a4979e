#!/usr/bin/env bash
# GPU job for one lease (issue 23): the fast preset's TD3 A/B on Jaco, 3 seeds an arm (vmapped in one process),
# 2 M steps, the arms side by side on one GPU, each then evaluated as the paper does (eval.py: 10 deterministic
# episodes per seed). Copy to .whl/ with the wheelhouse and gpu_ab.sh, and start with
#   bash .whl/gpu_lease.sh start .whl/gpu_td3_ab.sh 540   (then: bash /tmp/whl/gpu_lease.sh wait 540, back to back)
# ARMS picks the arms (names below; default: the preset, half its updates and TD3-LTD3; the others on request;
# ppowarp, a PPO arm on MuJoCo Warp, needs calls 2 and 3 to carry warp-lang's parts). Each arm's metrics.csv,
# config.json, eval.json and train log land in /tmp/res/ab/<arm>/; gpu_lease.sh returns its policies
# (pol-<arm>.tgz). The preset, ltd3 and ltd3adv arms are the protocol's TD3-TD3, TD3-LTD3 and TD3-LTD3-adv runs
# (the same configs, and so are wide64fuse, ltd3w64fuse and ltd3advw64fuse, measured before the preset was
# theirs): carried in .whl/runs/, gpu_protocol_jaco.sh (METHODS=...) finds them done.
set -u
LIVE=$PWD
rm -rf /tmp/code && mkdir -p /tmp/code && tar -C "$LIVE" --exclude=./.whl --exclude=./.wp --exclude=./.git -cf - . | tar -C /tmp/code -xf -
cd /tmp/code
export PYTHONPATH=/tmp/site:/tmp/code PYTHONUNBUFFERED=1 MUJOCO_GL=egl
R=/tmp/res; mkdir -p $R/ab
log() { echo "$(date +%T) $*" >> $R/queue.log; }
nvidia-smi > $R/nvidia-smi.txt 2>&1
# P: the fast preset as it is (1 024 envs x 8 steps, 1 024 unfused updates of batch 1 024 per epoch; on
# 2026-12-25 for a day it was wide64fuse's 4 096 x 2 with 128 fused updates of 4 096). J: the same spelled out,
# so that the arms below it train what they did whatever the preset (tests/test_protocol.py compares ratio8
# with the stored config of the A/B of 2026-12-21 that made it the preset); an arm's own flags come after it.
P="--robot jaco --num-seeds 3"
J="$P --num-envs 1024 --steps-per-env 8 --batch-size 1024 --update-ratio 0.125 --no-fused-agents"
# The A/B of 2026-12-21 (docs/results.md) ran landed (then batch 1024, 1/128 updates per transition), ratio8
# (1/8), tau05 (1/128, τ 0.05) and ltd3; ratio8 won and was the fast preset until 2026-12-25.
declare -A FLAGS=(
  [preset]="$P --method td3-td3"                              # the fast preset (the protocol's TD3-TD3 run)
  [ratio8]="$J --method td3-td3"                              # the fast preset before it: batch 1024, 1/8
  [ratio128]="$J --method td3-td3 --update-ratio 0.0078125"   # the preset before that A/B (16x fewer updates)
  [ratio16]="$J --method td3-td3 --update-ratio 0.0625"       # half the preset's updates: the wall-time arm
  [tau05]="$J --method td3-td3 --polyak 0.95"                 # the preset with targets 10x faster (τ 0.05)
  [wide4k]="$J --method td3-td3 --num-envs 4096"              # 4x the envs, same update ratio
  [b4k]="$J --method td3-td3 --batch-size 4096 --update-ratio 0.03125"  # 4x the batch, 1/4 the updates: the
                                                            # same ~128 draws per transition in 256 steps, not 1 024
  # b4k's updates with 4x the envs per epoch in 1/4 the steps (the same 8 192 transitions a seed), then with
  # half and a quarter of its updates: ~128, 64 and 32 draws per transition (issue 23's wall-time target)
  [wide]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125"
  [wide64]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625"
  [wide128]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.0078125"
  # wide64's 64 draws per transition in half and a quarter of the updates at 2x and 4x the batch (FastTD3's
  # direction: large batches, few updates), τ raised so that the targets move as far per epoch as wide64's
  # (64 actor steps of 0.005): an update is bound by its ~80 kernels' launches, not by its batch
  [wide64b8k]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 8192 --update-ratio 0.0078125 --polyak 0.99"
  [wide64b16k]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 16384 --update-ratio 0.00390625 --polyak 0.98"
  # wide64's transitions and updates from 8 192 envs × 1 step per epoch instead of 4 096 × 2: the env's batch
  # past its saturation (half the rollout's loop iterations and their idle); does it learn as wide64 does?
  [wide64e8k]="$J --method td3-td3 --num-envs 8192 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625"
  # wide64e8k's draws per transition from 16 384 envs x 1 step: twice the transitions and updates per epoch
  [wide64e16k]="$J --method td3-td3 --num-envs 16384 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625"
  # the same with both agents' updates in one program (td3.fused_agents: the same updates to float rounding)
  [wide64e8kfuse]="$J --method td3-td3 --num-envs 8192 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 --fused-agents --full-checkpoint-every 1000"
  # wide64e16k fused: the candidate for PPO's wall time (wide64e8kfuse took 1.03x PPO's on one H200)
  [wide64e16kfuse]="$J --method td3-td3 --num-envs 16384 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 --fused-agents --full-checkpoint-every 1000"
  # TD3-LTD3 (2 M) and TD3-LTD3-adv (6 M) with wide64e16kfuse's settings, the actor's average kept at the pace
  # of the preset's in env steps (0.9998 per actor step there: 5 000 actor steps, ~82 k env steps a seed; here
  # 640 actor steps): with it, the paper's three TD3 rows in the candidate preset. At 3 x 16 384 envs the
  # training state is ~8.3 GB in memory (mostly the envs' MJX data, by CPU's buffer assignment; on disk the env
  # state compresses, by how much at this size is unmeasured), so only the final checkpoint is full: no
  # mid-run writes of several GB from three runs at once (a run cannot resume across leases anyway)
  [ltd3e16kfuse]="$J --method td3-ltd3 --num-envs 16384 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  # the same three rows from 8 192 envs x 1 step (JOB=next11): at 16 384 envs a 2 M run gives each env 123
  # steps, fewer than one 200-step episode, and TD3-TD3 and TD3-LTD3 did not learn (28.4, -1.8; 2026-12-24);
  # here 246 steps an env (1.2 episodes), and the actor's average at the same pace in env steps
  [ltd3e8kfuse]="$J --method td3-ltd3 --num-envs 8192 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  [ltd3adve8kfuse]="$J --method td3-ltd3-adv --num-envs 8192 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  # the 2 M rows need more steps per env than 8 192 envs give (246: TD3-TD3 -24.4, TD3-LTD3 -14.7, JOB=next11), so
  # TD3-LTD3 in wide64's layout (4 096 x 2, 490 steps an env at 2 M; wide64 learned 83.5), fused, the average at
  # the e8k arms' pace (the same 64 actor steps per 8 192 transitions)
  [wide64fuse]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents --full-checkpoint-every 1000"
  [ltd3w64fuse]="$J --method td3-ltd3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  # JOB=next14 (2026-12-24: in wide64's layout, fused, TD3-TD3 74.4 and TD3-LTD3 72.0 at 1.08x PPO-LPPO-adv's
  # wall time): TD3-LTD3-adv's 6 M in the same layout, and TD3-TD3 with 96 and 80 updates per epoch (ratios 3/256
  # and 5/512), the counts that fit PPO's wall time by the fused update's ~0.85 ms (wide128's 64 did not learn)
  [ltd3advw64fuse]="$J --method td3-ltd3-adv --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  [wide96fuse]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.01171875 --fused-agents --full-checkpoint-every 1000"
  [wide80fuse]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.009765625 --fused-agents --full-checkpoint-every 1000"
  # JOB=next15: two more seeds of each 2 M row in wide64fuse's layout (another base seed: seeds 0 and 1 of base 1
  # are none of base 0's), for five per row with next13's three (TD3-LTD3 was 0.8 under the paper's row there)
  [wide64fuse2]="--robot jaco --num-seeds 2 --seed 1 --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents --full-checkpoint-every 1000"
  [ltd3w64fuse2]="--robot jaco --num-seeds 2 --seed 1 --method td3-ltd3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  [ltd3adve16kfuse]="$J --method td3-ltd3-adv --num-envs 16384 --steps-per-env 1 --batch-size 4096 --update-ratio 0.015625 --fused-agents --average-polyak 0.9984 --full-checkpoint-every 1000"
  # wide128 (which did not learn: 32 draws per transition) with τ doubled, so that its targets move as far per
  # epoch as wide64's: was it the draws or the targets' pace?
  [wide128tau]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.0078125 --polyak 0.99"
  # wide64b16k with the twin critics stacked (td3.stacked_critics: the same updates in fewer kernels; a seed's
  # critics start from other draws)
  [wide64b16kstack]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 16384 --update-ratio 0.00390625 --polyak 0.98 --stacked-critics"
  # wide64 with the updates' matrix products in bfloat16 (float32 sums): does the cheaper update learn as well?
  [wide64bf]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --matmul-precision bf16"
  # wide64 on MuJoCo Warp (issues 22 and 23: its env part is the larger share of a wide epoch)
  [wide64warp]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --impl warp"
  # the same with Warp's run-to-run deterministic kernels (on a GPU a Warp run does not repeat its seed otherwise)
  [wide64warpdet]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --impl warp --warp-deterministic"
  # wide64 with the networks computing in bfloat16 (mixed precision: parameters and losses stay float32)
  [wide64bfc]="$J --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --compute-dtype bfloat16"
  # JOB=next17: five fresh seeds (base 2000) of TD3-TD3 at 2 M in wide64fuse's layout (the fast preset on
  # 2026-12-25) and in the fast preset (ratio8's), side by side: in next16 that layout's five TD3-TD3 partners gave
  # the table's caregivers 25-63 a partner where the preset's gave 71-99; is the layout less reliable, seed for seed?
  [w64fuse5]="--robot jaco --num-seeds 5 --seed 2000 --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.015625 --fused-agents"
  [ratio8x5]="--robot jaco --num-seeds 5 --seed 2000 --num-envs 1024 --steps-per-env 8 --batch-size 1024 --update-ratio 0.125 --no-fused-agents --method td3-td3"
  # JOB=next18: the same five seeds in `wide`'s layout with fused updates (4 096 x 2, 256 of batch 4 096: twice
  # w64fuse5's updates), the layout that learned 3 of 3 seeds unfused in 1.5x PPO's wall time
  [widefuse5]="--robot jaco --num-seeds 5 --seed 2000 --method td3-td3 --num-envs 4096 --steps-per-env 2 --batch-size 4096 --update-ratio 0.03125 --fused-agents"
  [ltd3]="$P --method td3-ltd3"                               # the paper's TD3-LTD3 row at 2 M
  # TD3-LTD3 with the information step as strong beside the actor's as in the LTD3 reference code (there
  # both at 3e-4, every 4th and 2nd update: half; the preset's 3e-4 every 5th against 1e-3 every 2nd: 0.12):
  # do its receiver's styles then differ (the protocol's diversity: 0.26 rad, PPO-LPPO's 1.74)?
  [ltd3info]="$J --method td3-ltd3 --info-lr 1e-3 --info-every 4"
  [ltd3adv]="$P --method td3-ltd3-adv"                        # the paper's TD3-LTD3-adv row at 6 M
  [ppowarp]="$P --method ppo-lppo-adv --impl warp"            # issue 22: PPO-LPPO-adv (6 M) on MuJoCo Warp,
                                                            # against the protocol's JAX run of it
)
ARMS=${ARMS:-preset ratio16 ltd3}
# EXTRA: flags added to every arm (a CPU smoke run: EXTRA="--total-steps 64 --num-envs 2 ..." ARMS=tau05)
args=(); for a in $ARMS; do args+=("$a" "${FLAGS[$a]} ${EXTRA:-}"); done
log "arms: $ARMS"
# an arm on MuJoCo Warp needs warp-lang, carried in two parts by calls 2 and 3 (gpu_warp.sh waits for them)
case " ${args[*]} " in *" --impl warp "*) . /tmp/whl/gpu_warp.sh; export PYTHONPATH=/tmp/site-warp:$PYTHONPATH ;; esac
T0=$SECONDS
( while [ ! -f $R/TRAINED ]; do sleep 60; for a in $ARMS; do
    log "$a: $(tail -c 300 /tmp/logs/$a/train.log 2>/dev/null | tr '\r' '\n' | tail -n 1)"; done; done ) &
OUT=$R/ab bash scripts/gpu_ab.sh "${args[@]}" > $R/ab.log 2>&1; log "arms rc=$? after $((SECONDS - T0)) s"
touch $R/TRAINED
for a in $ARMS; do cp /tmp/logs/$a/*.log $R/ab/$a/ 2>/dev/null; done
[ -n "${NO_DONE:-}" ] || touch $R/DONE  # a combined job (gpu_combo.sh JOB=td3ab) goes on
